"""Scripted manipulation skills on ground-truth state: the building blocks of experts and play.

A skill is a Python generator that yields one action (float32 (4,) in [-1, 1]) per control
step and reads the simulator's privileged ground truth (`env.unwrapped.privileged()`) before
each one, so every move is closed-loop. Skills compose with `yield from`: an expert is a short
script ("go above the handle, drop into the gap behind it, pull"), and the play policy chains
the same scripts in a random order with noise. Nothing here is ever shown to a learner.

Geometry the scripts rely on (see `sim/scene.py` and `sim/arm.py`): the gripper points down
with its fingers closing along world y; the end-effector point is 1 cm above the fingertips;
the handle bar stands HANDLE_GAP in front of the drawer front and runs across the slide axis,
so the closed fingers hook into that gap and pull (the bar cannot be pinched: the fingers
close along it, not across it).
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass

import numpy as np

from val_lerobot.constants import ACTION_SCALE
from val_lerobot.sim.scene import (
    BOX_INNER_HALF,
    BUTTON_PRESS_DEPTH,
    CABINET_HALF,
    DRAWER_TRAVEL,
    DRAWER_FLOOR_X,
    DRAWER_INNER_HALF,
    HANDLE_GAP,
    HANDLE_HALF_THICKNESS,
    HANDLE_Z,
    WORKSPACE_HIGH,
    WORKSPACE_LOW,
)

Action = np.ndarray
Skill = Generator[Action, None, bool]
"""A skill yields actions and returns True when it reached its end condition."""

GRIP_OPEN = -1.0
"""Gripper action component that opens the fingers fully."""
GRIP_CLOSE = 1.0
"""Gripper action component that closes the fingers fully."""

TRAVEL_Z = 0.17
"""End-effector height for moves across the table (clears cabinets, the button on its cabinet, walls and
a held object)."""
FINGER_HALF_THICKNESS = 0.012
"""Half thickness of a finger along the hand's x axis (world x) (m)."""
HOOK_Z = HANDLE_Z - 0.008
"""End-effector height when hooked behind the handle: the fingertips below the bar's bottom."""
GRASP_DZ = 0.02
"""End-effector height above the object's bottom when grasping (the fingertips 1 cm above it)."""
PUSH_Z = HANDLE_Z - 0.005
"""End-effector height when pushing a drawer closed by its handle bar."""


def item_centre(p) -> np.ndarray:
    """Geometric centre of the object (its frame origin is the bottom of its footprint)."""
    w, x, y, z = np.asarray(p.object_quat, dtype=np.float64)
    # third column of the rotation matrix: the object's up axis in world coordinates
    up = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    return np.asarray(p.object_pos, dtype=np.float64) + up * p.object_height / 2


def drawer_info(p, drawer: str) -> tuple[np.ndarray, float, np.ndarray]:
    """(slide axis, opening, interior floor centre) of "handle_drawer" or "button_drawer"."""
    return (
        np.asarray(getattr(p, f"{drawer}_axis"), dtype=np.float64),
        float(getattr(p, f"{drawer}_opening")),
        np.asarray(getattr(p, f"{drawer}_interior"), dtype=np.float64),
    )


def drawer_drop_point(p, drawer: str) -> np.ndarray:
    """Centre of the part of an open drawer's floor that sticks out of its cabinet."""
    axis, opening, interior = drawer_info(p, drawer)
    # interior spans floor centre +- 0.066 along the axis; the cabinet front covers the part
    # behind CABINET_HALF from the cabinet centre (= interior - axis * (0.004 + opening)).
    cabinet_front = interior - axis * (interior_offset(opening) - CABINET_HALF)
    drawer_front = interior + axis * DRAWER_INNER_HALF[0]
    return (cabinet_front + drawer_front) / 2


def interior_offset(opening: float) -> float:
    """Distance along the axis from the cabinet centre to the drawer floor centre."""
    return DRAWER_FLOOR_X + opening


@dataclass
class SkillParams:
    """Gains, tolerances and noise shared by every skill."""

    gain: float = 1.0
    """Proportional gain: fraction of the remaining distance commanded per control step."""
    tol: float = 0.01
    """Default distance (m) at which a move counts as arrived."""
    noise: float = 0.0
    """Std of Gaussian noise added to the translation components (action units, before clipping)."""


class SkillRunner:
    """Turns targets read from `env.unwrapped.privileged()` into actions, one step at a time.

    Args:
        env: the gymnasium env (wrapped or not); only `unwrapped.privileged()` is read.
        rng: the policy's random generator (noise, random choices).
        params: gains, tolerances and action noise.
    """

    def __init__(self, env, rng: np.random.Generator, params: SkillParams | None = None):
        self.env = env.unwrapped
        self.rng = rng
        self.params = params or SkillParams()
        self.grip = GRIP_OPEN

    # --- state ----------------------------------------------------------------------------
    def priv(self):
        """Ground truth of the current step (ee pos, handle pos, object pos, ...)."""
        return self.env.privileged()

    # --- actions --------------------------------------------------------------------------
    def action(self, delta, grip: float, noisy: bool = True) -> Action:
        """Action that moves the end effector by `delta` metres (clipped to one step)."""
        a = np.zeros(4, dtype=np.float64)
        a[:3] = np.asarray(delta, dtype=np.float64) / ACTION_SCALE
        if noisy and self.params.noise > 0:
            a[:3] += self.rng.normal(0.0, self.params.noise, size=3)
        a[3] = grip
        self.grip = grip
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def still(self) -> Action:
        """Zero translation with the current grip, no noise."""
        return self.action(np.zeros(3), self.grip, noisy=False)

    # --- primitives -----------------------------------------------------------------------
    def move_to(
        self,
        target: Callable[[object], np.ndarray] | np.ndarray,
        grip: float | None = None,
        tol: float | None = None,
        max_steps: int = 20,
        gain: float | None = None,
        until: Callable[[object], bool] | None = None,
    ) -> Skill:
        """Servo the end effector to `target` (a point, or a function of the privileged state).

        Returns True when within `tol` of the target (or, if given, once `until(priv)` holds),
        False after `max_steps` steps.
        """
        grip = self.grip if grip is None else grip
        tol = self.params.tol if tol is None else tol
        gain = self.params.gain if gain is None else gain
        for _ in range(max_steps):
            p = self.priv()
            goal = np.asarray(target(p) if callable(target) else target, dtype=np.float64)
            goal = np.clip(goal, WORKSPACE_LOW, WORKSPACE_HIGH)
            delta = goal - np.asarray(p.ee_pos, dtype=np.float64)
            if until is not None:
                if until(p):
                    return True
            elif np.linalg.norm(delta) < tol:
                return True
            yield self.action(gain * delta, grip)
        return False

    def set_grip(self, grip: float, steps: int = 2) -> Skill:
        """Hold the arm still while opening or closing the fingers for `steps` steps."""
        for _ in range(steps):
            yield self.action(np.zeros(3), grip, noisy=False)
        return True

    def hold(self, steps: int | None = None) -> Skill:
        """Zero translation with the current grip, for `steps` steps (forever if None)."""
        n = 0
        while steps is None or n < steps:
            n += 1
            yield self.still()
        return True

    def travel_to(self, xy_fn: Callable[[object], np.ndarray], grip: float | None = None, z: float = TRAVEL_Z) -> Skill:
        """Rise to travel height (if lower), then move above the point `xy_fn(priv)`."""
        grip = self.grip if grip is None else grip
        p = self.priv()
        if p.ee_pos[2] < z - 0.03:
            yield from self.move_to(lambda q: np.array([q.ee_pos[0], q.ee_pos[1], z]), grip, tol=0.02, max_steps=6)

        def above(q):
            x, y = np.asarray(xy_fn(q), dtype=np.float64)[:2]
            return np.array([x, y, z])

        return (yield from self.move_to(above, grip, tol=0.015, max_steps=15))

    def rise(self, z: float = TRAVEL_Z, grip: float | None = None) -> Skill:
        """Move straight up to height z."""
        return (yield from self.move_to(lambda q: np.array([q.ee_pos[0], q.ee_pos[1], z]), grip, tol=0.015, max_steps=6))

    # --- drawers --------------------------------------------------------------------------
    def _hook_point(self, p, opening: float | None = None) -> np.ndarray:
        """Where the end effector hooks behind the handle bar (in the gap), for a drawer opening."""
        axis, current, _ = drawer_info(p, "handle_drawer")
        handle = np.asarray(p.handle_pos, dtype=np.float64)
        if opening is not None:
            handle = handle + axis * (opening - current)
        inset = HANDLE_HALF_THICKNESS + HANDLE_GAP / 2  # middle of the gap behind the bar
        point = handle - axis * inset
        point[2] = HOOK_Z
        return point

    def open_drawer(self, opening: float = DRAWER_TRAVEL) -> Skill:
        """Hook the closed fingers behind the handle bar and pull the drawer out to `opening` (m)."""
        yield from self.travel_to(lambda q: self._hook_point(q), GRIP_CLOSE)
        ok = yield from self.move_to(lambda q: self._hook_point(q), GRIP_CLOSE, tol=0.012, max_steps=8)
        if not ok:
            return False
        axis = drawer_info(self.priv(), "handle_drawer")[0]

        def pulled(q):
            # lead a little beyond the target so the fingers keep pressing on the bar
            point = self._hook_point(q, opening) + axis * (HANDLE_GAP / 2 - FINGER_HALF_THICKNESS)
            return point

        ok = yield from self.move_to(
            pulled, GRIP_CLOSE, max_steps=10, until=lambda q: q.handle_drawer_opening >= opening - 0.006
        )
        yield from self.rise(TRAVEL_Z)
        return ok

    def _push_point(self, p, opening: float) -> np.ndarray:
        """End-effector point touching the outer face of the handle bar, for a drawer opening."""
        axis, current, _ = drawer_info(p, "handle_drawer")
        handle = np.asarray(p.handle_pos, dtype=np.float64) + axis * (opening - current)
        point = handle + axis * (HANDLE_HALF_THICKNESS + FINGER_HALF_THICKNESS)
        point[2] = PUSH_Z
        return point

    def close_drawer(self, opening: float = 0.0) -> Skill:
        """Push the handle bar with the closed fingers until the drawer is at `opening` (m)."""
        p = self.priv()
        start = p.handle_drawer_opening

        def approach(q):
            return self._push_point(q, start) + drawer_info(q, "handle_drawer")[0] * 0.03

        yield from self.travel_to(approach, GRIP_CLOSE)
        ok = yield from self.move_to(approach, GRIP_CLOSE, tol=0.012, max_steps=8)
        if not ok:
            return False
        axis = drawer_info(self.priv(), "handle_drawer")[0]
        ok = yield from self.move_to(
            lambda q: self._push_point(q, opening) - axis * 0.015,
            GRIP_CLOSE,
            max_steps=10,
            until=lambda q: q.handle_drawer_opening <= opening + 0.006,
        )
        # back off the bar before rising, so the fingers do not drag it
        yield from self.move_to(lambda q: self._push_point(q, q.handle_drawer_opening) + axis * 0.03, tol=0.015, max_steps=3)
        yield from self.rise(TRAVEL_Z)
        return ok

    # --- button ---------------------------------------------------------------------------
    def press_button(self) -> Skill:
        """Push the button down with the closed fingers until it latches, then rise."""
        yield from self.travel_to(lambda q: q.button_pos, GRIP_CLOSE, z=TRAVEL_Z)

        def above(q):
            return np.asarray(q.button_pos, dtype=np.float64) + np.array([0.0, 0.0, 0.03])

        yield from self.move_to(above, GRIP_CLOSE, tol=0.012, max_steps=6)

        def down(q):
            b = np.asarray(q.button_pos, dtype=np.float64)
            return np.array([b[0], b[1], b[2] - 2 * BUTTON_PRESS_DEPTH])

        ok = yield from self.move_to(down, GRIP_CLOSE, max_steps=6, until=lambda q: bool(q.button_pressed))
        yield from self.rise(TRAVEL_Z)
        return ok

    # --- the object -----------------------------------------------------------------------
    def grasp_point(self, p) -> np.ndarray:
        c = item_centre(p)
        z = max(float(np.asarray(p.object_pos)[2]) + GRASP_DZ, WORKSPACE_LOW[2])
        return np.array([c[0], c[1], min(z, c[2])])

    def pick(self, lift_z: float = TRAVEL_Z) -> Skill:
        """Grasp the object from above with open fingers and lift it to `lift_z`."""
        yield from self.travel_to(lambda q: self.grasp_point(q), GRIP_OPEN)
        yield from self.move_to(lambda q: self.grasp_point(q) + np.array([0, 0, 0.04]), GRIP_OPEN, tol=0.012, max_steps=6)
        ok = yield from self.move_to(lambda q: self.grasp_point(q), GRIP_OPEN, tol=0.008, max_steps=6)
        yield from self.set_grip(GRIP_CLOSE, steps=2)
        yield from self.rise(lift_z, GRIP_CLOSE)
        return ok and self.holding()

    def holding(self) -> bool:
        """The object is between the fingers (near the end effector and the fingers not shut)."""
        p = self.priv()
        if not p.object_present:
            return False
        d = item_centre(p) - np.asarray(p.ee_pos)
        return bool(np.linalg.norm(d[:2]) < 0.04 and abs(d[2]) < 0.06 and p.gripper > 0.1)

    def place_at(self, point_fn: Callable[[object], np.ndarray], release_height: float = 0.03) -> Skill:
        """Carry the held object above `point_fn(priv)` (a floor point), lower it, let go, rise."""
        yield from self.travel_to(point_fn, GRIP_CLOSE)

        def down(q):
            f = np.asarray(point_fn(q), dtype=np.float64)
            return np.array([f[0], f[1], f[2] + GRASP_DZ + release_height])

        yield from self.move_to(down, GRIP_CLOSE, tol=0.012, max_steps=6)
        yield from self.set_grip(GRIP_OPEN, steps=2)
        yield from self.rise(TRAVEL_Z, GRIP_OPEN)
        return True

    def box_point(self, p, jitter: np.ndarray | None = None) -> np.ndarray:
        """A floor point inside the box (its centre, plus a small offset in the box frame)."""
        c = np.asarray(p.box_centre, dtype=np.float64).copy()
        if jitter is not None:
            cy, sy = np.cos(p.box_yaw), np.sin(p.box_yaw)
            c[:2] += np.array([[cy, -sy], [sy, cy]]) @ np.clip(jitter, -BOX_INNER_HALF / 2, BOX_INNER_HALF / 2)
        return c
