"""Procedurally generated graspable objects: compounds of boxes, cylinders, capsules and spheres.

Geometry `i` (0 <= i < N_GEOMETRIES) is generated from its id alone, so the set is fixed without
storing any asset. Every geometry fits the gripper: its horizontal footprint lies within a circle
of radius MAX_FOOTPRINT_RADIUS (so any yaw leaves it narrower than the open fingers), it is at least
MIN_GRASP_WIDTH wide, and its height is between MIN_HEIGHT and MAX_HEIGHT. The object frame has
its origin at the centre of its footprint on its bottom face, so an object at rest on the table has
z = table height.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

N_GEOMETRIES = 120
"""Number of procedurally generated object geometries (ids 0 .. N_GEOMETRIES - 1)."""

MAX_FOOTPRINT_RADIUS = 0.034
"""Every part lies within this horizontal radius of the object's axis (m)."""
MIN_GRASP_WIDTH = 0.024
MIN_HEIGHT = 0.03
MAX_HEIGHT = 0.07

PART_TYPES = ("box", "cylinder", "capsule", "sphere")


@dataclass(frozen=True)
class Part:
    """One primitive of a compound object, in the object frame."""

    type: str
    """MuJoCo geom type: box, cylinder, capsule or sphere."""
    size: tuple[float, ...]
    """MuJoCo geom size (box: half extents; cylinder/capsule: radius, half length; sphere: radius)."""
    pos: tuple[float, float, float]
    """Centre of the part in the object frame (m)."""
    quat: tuple[float, float, float, float]
    """Orientation of the part in the object frame (w, x, y, z)."""
    top: float
    """Height of the part's highest point above the object's bottom (m)."""
    radius: float
    """Horizontal reach of the part from the object's axis (m)."""
    width: float
    """Smallest horizontal width of the part (m): what the fingers close on."""


@dataclass(frozen=True)
class Geometry:
    """A compound object geometry."""

    id: int
    parts: tuple[Part, ...]
    height: float
    """Height of the object's top above its bottom face (m)."""
    grasp_z: float
    """Suggested grasp height above the bottom (m): the middle of the base part."""


def _yaw_q(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def _qmul(a, b) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _part(rng: np.random.Generator, z0: float, h: float, base: bool) -> Part:
    """One part about h tall standing on height z0. A base part is a box or an upright cylinder
    (flat bottom, wide enough to grasp); upper parts may also be spheres, upright capsules or a
    capsule lying across the top (a "bar"), and may sit off the axis within the footprint."""
    kinds = ("box", "cylinder") if base else ("box", "cylinder", "capsule", "sphere", "bar")
    kind = kinds[int(rng.integers(len(kinds)))]
    max_r = MAX_FOOTPRINT_RADIUS
    yaw = float(rng.uniform(-math.pi, math.pi))
    up = (1.0, 0.0, 0.0, 0.0)
    if kind == "box":
        hx = float(rng.uniform(MIN_GRASP_WIDTH / 2, max_r * 0.7))
        hy = float(rng.uniform(MIN_GRASP_WIDTH / 2, min(math.sqrt(max_r**2 - hx**2), max_r * 0.7)))
        return Part("box", (hx, hy, h / 2), (0.0, 0.0, z0 + h / 2), _yaw_q(yaw), z0 + h, math.hypot(hx, hy),
                    2 * min(hx, hy))
    if kind == "cylinder":
        r = float(rng.uniform(MIN_GRASP_WIDTH / 2 if base else 0.008, max_r * 0.85))
        off = 0.0 if base else float(rng.uniform(0, max_r - r))
        x, y = off * math.cos(yaw), off * math.sin(yaw)
        return Part("cylinder", (r, h / 2), (x, y, z0 + h / 2), up, z0 + h, off + r, 2 * r)
    if kind == "sphere":
        r = float(np.clip(h / 2, 0.01, max_r * 0.75))
        off = float(rng.uniform(0, max_r - r))
        x, y = off * math.cos(yaw), off * math.sin(yaw)
        return Part("sphere", (r,), (x, y, z0 + r), up, z0 + 2 * r, off + r, 2 * r)
    if kind == "capsule":
        r = float(rng.uniform(0.008, max(0.0081, min(h / 2, max_r * 0.6))))
        half = max(h / 2 - r, 0.002)
        off = float(rng.uniform(0, max_r - r))
        x, y = off * math.cos(yaw), off * math.sin(yaw)
        return Part("capsule", (r, half), (x, y, z0 + r + half), up, z0 + 2 * (r + half), off + r, 2 * r)
    r = float(np.clip(h / 2, 0.006, 0.012))  # "bar": a capsule on its side, like a handle
    half = float(rng.uniform(0.008, max_r - r))
    tilt = (math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0)  # capsule axis z -> x
    return Part("capsule", (r, half), (0.0, 0.0, z0 + r), _qmul(_yaw_q(yaw), tilt), z0 + 2 * r, half + r, 2 * r)


def _generate(geometry_id: int) -> Geometry:
    rng = np.random.default_rng(np.random.SeedSequence([0x0B1EC7, geometry_id]))
    n_parts = int(rng.choice([1, 2, 3], p=[0.1, 0.5, 0.4]))
    total = float(rng.uniform(MIN_HEIGHT + 0.005, MAX_HEIGHT))
    heights = rng.dirichlet(np.full(n_parts, 2.0)) * total
    heights[0] = max(heights[0], 0.02)  # a base tall enough to grasp
    parts: list[Part] = []
    z = 0.0
    for k in range(n_parts):
        part = _part(rng, z, float(np.clip(heights[k], 0.012, MAX_HEIGHT - z)), base=k == 0)
        if part.top > MAX_HEIGHT:
            break
        parts.append(part)
        z = part.top - 0.003  # parts overlap a little: one rigid piece, no visible gaps
    if max(p.top for p in parts) < MIN_HEIGHT:  # too flat: one taller base part instead
        parts = [_part(rng, 0.0, MIN_HEIGHT, base=True)]
    height = max(p.top for p in parts)
    return Geometry(geometry_id, tuple(parts), float(height), float(parts[0].pos[2]))


@functools.lru_cache(maxsize=None)
def geometry(geometry_id: int) -> Geometry:
    """The compound geometry with this id (deterministic, cached)."""
    if not 0 <= geometry_id < N_GEOMETRIES:
        raise ValueError(f"geometry id {geometry_id} out of range [0, {N_GEOMETRIES})")
    return _generate(int(geometry_id))


def geometry_mjcf(g: Geometry, rgba: tuple[float, float, float, float], mass: float = 0.08) -> str:
    """The geoms of an object (children of its free body); density set so the total mass is `mass`."""
    vol = sum(_volume(p) for p in g.parts)
    density = mass / max(vol, 1e-6)
    colour = " ".join(f"{c:.3f}" for c in rgba)
    out = []
    for k, p in enumerate(g.parts):
        size = " ".join(f"{s:.5f}" for s in p.size)
        pos = " ".join(f"{x:.5f}" for x in p.pos)
        quat = " ".join(f"{q:.6f}" for q in p.quat)
        out.append(
            f'<geom name="object_g{k}" class="object" type="{p.type}" size="{size}" pos="{pos}" quat="{quat}" '
            f'density="{density:.2f}" rgba="{colour}"/>'
        )
    return "\n".join(out)


def _volume(p: Part) -> float:
    if p.type == "box":
        return 8 * p.size[0] * p.size[1] * p.size[2]
    if p.type == "cylinder":
        return math.pi * p.size[0] ** 2 * 2 * p.size[1]
    if p.type == "capsule":
        r, h = p.size
        return math.pi * r**2 * 2 * h + 4 / 3 * math.pi * r**3
    return 4 / 3 * math.pi * p.size[0] ** 3
