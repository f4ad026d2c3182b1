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
    yaw: float
    """Rotation of the part about the object's z axis (rad)."""


@dataclass(frozen=True)
class Geometry:
    """A compound object geometry."""

    id: int
    parts: tuple[Part, ...]
    height: float
    """Height of the object's top above its bottom face (m)."""


def _primitive(rng: np.random.Generator, z0: float, max_r: float, base: bool) -> tuple[Part, float]:
    """One part standing on height z0 whose footprint fits radius max_r; returns it and its top z.

    A base part is a box or an upright cylinder (flat bottom: it stands still on the table).
    """
    kinds = PART_TYPES[:2] if base else PART_TYPES
    kind = kinds[int(rng.integers(len(kinds)))]
    yaw = float(rng.uniform(-math.pi, math.pi))
    if kind == "box":
        hx = float(rng.uniform(MIN_GRASP_WIDTH / 2, max_r * 0.7))
        hy_max = math.sqrt(max(max_r**2 - hx**2, (MIN_GRASP_WIDTH / 2) ** 2))
        hy = float(rng.uniform(MIN_GRASP_WIDTH / 2, max(MIN_GRASP_WIDTH / 2 + 1e-4, min(hy_max, max_r * 0.7))))
        hz = float(rng.uniform(0.012, 0.03))
        return Part("box", (hx, hy, hz), (0.0, 0.0, z0 + hz), yaw), z0 + 2 * hz
    if kind == "cylinder":
        r = float(rng.uniform(MIN_GRASP_WIDTH / 2, max_r * 0.85))
        hz = float(rng.uniform(0.012, 0.03))
        return Part("cylinder", (r, hz), (0.0, 0.0, z0 + hz), 0.0), z0 + 2 * hz
    if kind == "capsule":
        r = float(rng.uniform(MIN_GRASP_WIDTH / 2, max_r * 0.6))
        hz = float(rng.uniform(0.004, 0.018))
        return Part("capsule", (r, hz), (0.0, 0.0, z0 + r + hz), 0.0), z0 + 2 * (r + hz)
    r = float(rng.uniform(MIN_GRASP_WIDTH / 2 + 0.002, max_r * 0.75))
    return Part("sphere", (r,), (0.0, 0.0, z0 + r), 0.0), z0 + 2 * r


def _generate(geometry_id: int) -> Geometry:
    rng = np.random.default_rng(np.random.SeedSequence([0x0B1EC7, geometry_id]))
    n_parts = int(rng.choice([1, 2, 2, 3]))
    parts: list[Part] = []
    z = 0.0
    for k in range(n_parts):
        # Stack parts (a base, then narrower parts on top) until the height budget is spent.
        part, top = _primitive(rng, z, MAX_FOOTPRINT_RADIUS if k == 0 else MAX_FOOTPRINT_RADIUS * 0.8, base=k == 0)
        if top > MAX_HEIGHT and parts:
            break
        parts.append(part)
        # Parts overlap a little so the compound is one rigid piece with no visible gaps.
        z = top - 0.004
    height = max(_top(p) for p in parts)
    if height < MIN_HEIGHT:  # pad very flat objects with a taller central box
        hz = MIN_HEIGHT / 2
        half = MIN_GRASP_WIDTH / 2
        parts.append(Part("box", (half, half, hz), (0.0, 0.0, hz), float(rng.uniform(-math.pi, math.pi))))
        height = max(height, MIN_HEIGHT)
    return Geometry(geometry_id, tuple(parts), float(height))


def _top(p: Part) -> float:
    if p.type == "box":
        return p.pos[2] + p.size[2]
    if p.type == "capsule":
        return p.pos[2] + p.size[0] + p.size[1]
    if p.type == "cylinder":
        return p.pos[2] + p.size[1]
    return p.pos[2] + p.size[0]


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
        quat = f"{math.cos(p.yaw / 2):.6f} 0 0 {math.sin(p.yaw / 2):.6f}"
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
