"""Task predicates: pure functions of (goal environment state, current environment state).

Each task has `is_possible(env_state)` (can it be attempted from this state?) and
`success(goal_env_state, env_state)`. Success is a condition on the current state (the drawer is
open, the object is in the box, ...) and, where the goal state itself satisfies that condition,
closeness to the goal within the original env's thresholds:

- object tasks: within OBJECT_THRESHOLD = 0.08 m of the goal's object position (the original
  env's object threshold);
- drawer tasks: within DRAWER_THRESHOLD = 0.065 m of the goal's drawer opening (original: 0.065 m);
- the button: pressed at least BUTTON_PRESS_DEPTH = 0.008 m deep (original: 0.008 m); the press
  latches (the button opens its drawer), so the latch flag is what is compared.

The state layout is `sim/state.py: ENV_STATE_NAMES`; item dimensions come from `sim/scene.py`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from val_lerobot.sim.scene import (
    BOX_INNER_HALF,
    BOX_WALL_HEIGHT,
    BUTTON_PRESS_DEPTH,
    DRAWER_FLOOR_TOP,
    DRAWER_FLOOR_X,
    DRAWER_INNER_HALF,
)
from val_lerobot.sim.state import IDX

OBJECT_THRESHOLD = 0.08
"""Object position tolerance to the goal (m); the original env's value."""
DRAWER_THRESHOLD = 0.065
"""Drawer opening tolerance to the goal (m); the original env's value."""
BUTTON_THRESHOLD = BUTTON_PRESS_DEPTH
"""Button depth counted as a press (m); the original env's value (0.008)."""

DRAWER_OPEN = 0.065
"""A drawer counts as open from this opening on (m; travel is 0.12)."""
DRAWER_CLOSED = 0.02
"""A drawer counts as closed up to this opening (m)."""
LIFT_HEIGHT = 0.06
"""The object counts as lifted when its bottom is this far above the table (m)."""
IN_CONTAINER_MAX_Z = 0.05
"""The object is 'in' a drawer or box only if its bottom is at most this far above the container's floor."""


def _get(s, name: str) -> float:
    return float(s[IDX[name]])


def _obj(s) -> np.ndarray:
    return np.array([s[IDX["object_x"]], s[IDX["object_y"]], s[IDX["object_z"]]], dtype=np.float64)


def _local_xy(s, prefix: str) -> tuple[float, float]:
    """Object (x, y) in the frame of item `prefix` (its x, y, yaw entries)."""
    dx = _get(s, "object_x") - _get(s, f"{prefix}_x")
    dy = _get(s, "object_y") - _get(s, f"{prefix}_y")
    yaw = _get(s, f"{prefix}_yaw")
    c, si = math.cos(yaw), math.sin(yaw)
    return c * dx + si * dy, -si * dx + c * dy


def drawer_open(s) -> bool:
    return _get(s, "handle_drawer_present") > 0.5 and _get(s, "handle_drawer_opening") >= DRAWER_OPEN


def drawer_closed(s) -> bool:
    return _get(s, "handle_drawer_present") > 0.5 and _get(s, "handle_drawer_opening") <= DRAWER_CLOSED


def button_pressed(s) -> bool:
    return _get(s, "button_present") > 0.5 and _get(s, "button_pressed") > 0.5


def object_lifted(s) -> bool:
    return _get(s, "object_present") > 0.5 and _get(s, "object_z") >= LIFT_HEIGHT


def object_in_box(s) -> bool:
    if _get(s, "object_present") < 0.5 or _get(s, "box_present") < 0.5:
        return False
    lx, ly = _local_xy(s, "box")
    return abs(lx) <= BOX_INNER_HALF and abs(ly) <= BOX_INNER_HALF and _get(s, "object_z") <= BOX_WALL_HEIGHT


def object_in_drawer(s, drawer: str) -> bool:
    """Object resting in the interior of `drawer` ("handle_drawer" or "button_drawer")."""
    if _get(s, "object_present") < 0.5 or _get(s, f"{drawer}_present") < 0.5:
        return False
    lx, ly = _local_xy(s, drawer)
    cx = DRAWER_FLOOR_X + _get(s, f"{drawer}_opening")
    return (
        abs(lx - cx) <= DRAWER_INNER_HALF[0]
        and abs(ly) <= DRAWER_INNER_HALF[1]
        and _get(s, "object_z") <= DRAWER_FLOOR_TOP + IN_CONTAINER_MAX_Z
    )


def object_in_any_drawer(s) -> bool:
    return object_in_drawer(s, "handle_drawer") or object_in_drawer(s, "button_drawer")


def _drawer_is_open(s, drawer: str) -> bool:
    return _get(s, f"{drawer}_present") > 0.5 and _get(s, f"{drawer}_opening") >= DRAWER_OPEN


def _near_object(g, s, dims: int = 3) -> bool:
    return float(np.linalg.norm(_obj(s)[:dims] - _obj(g)[:dims])) < OBJECT_THRESHOLD


def _near_drawer(g, s) -> bool:
    return abs(_get(s, "handle_drawer_opening") - _get(g, "handle_drawer_opening")) < DRAWER_THRESHOLD


@dataclass(frozen=True)
class Task:
    """A task: when it can be attempted and when it is achieved."""

    name: str
    description: str
    is_possible: Callable[[np.ndarray], bool]
    """is_possible(env_state) -> bool"""
    success: Callable[[np.ndarray, np.ndarray], bool]
    """success(goal_env_state, env_state) -> bool"""
    effect: Callable[[np.ndarray], bool]
    """effect(env_state) -> bool: the condition success requires of the state (the drawer open, the
    object in the box, ...) wherever the hand is; what a frame must show for the task to be done."""


def _goal_cond(cond, near):
    """Success = cond(s), and near(g, s) whenever the goal satisfies cond too."""
    # Note: the original env judges distance to the goal only; the condition is added here
    # (docs/paper_deviations.md, "task success").

    def success(g, s) -> bool:
        return bool(cond(s) and (not cond(g) or near(g, s)))

    return success


TASKS: dict[str, Task] = {
    "open_drawer": Task(
        "open_drawer",
        "pull the handle drawer open",
        lambda s: drawer_closed(s),
        _goal_cond(drawer_open, _near_drawer),
        drawer_open,
    ),
    "close_drawer": Task(
        "close_drawer",
        "push the handle drawer closed",
        lambda s: drawer_open(s),
        _goal_cond(drawer_closed, _near_drawer),
        drawer_closed,
    ),
    "press_button": Task(
        "press_button",
        "press the button (it opens the second drawer)",
        # Only with the button's drawer: the button springs back after a press, so without the drawer a
        # press leaves no trace in any image and no goal image can ask for it (lab/notes/headline-history.md, 2026-12-20).
        lambda s: _get(s, "button_present") > 0.5 and _get(s, "button_drawer_present") > 0.5 and not button_pressed(s),
        _goal_cond(button_pressed, lambda g, s: True),
        button_pressed,
    ),
    "lift_object": Task(
        "lift_object",
        "pick the object up and hold it in the air",
        lambda s: _get(s, "object_present") > 0.5 and not object_lifted(s),
        _goal_cond(object_lifted, _near_object),
        object_lifted,
    ),
    "place_in_box": Task(
        "place_in_box",
        "put the object into the box",
        lambda s: _get(s, "box_present") > 0.5 and _get(s, "object_present") > 0.5 and not object_in_box(s),
        _goal_cond(object_in_box, lambda g, s: _near_object(g, s, dims=2)),
        object_in_box,
    ),
    "place_in_drawer": Task(
        "place_in_drawer",
        "put the object into an open drawer",
        lambda s: _get(s, "object_present") > 0.5
        and not object_in_any_drawer(s)
        and (_drawer_is_open(s, "handle_drawer") or _drawer_is_open(s, "button_drawer")),
        _goal_cond(object_in_any_drawer, lambda g, s: _near_object(g, s, dims=2)),
        object_in_any_drawer,
    ),
}
"""Every task by name."""

TASK_NAMES: list[str] = list(TASKS)

TASK_ITEMS: dict[str, tuple[str, ...]] = {
    "open_drawer": ("handle_drawer",),
    "close_drawer": ("handle_drawer",),
    "press_button": ("button", "button_drawer"),
    "lift_object": ("object",),
    "place_in_box": ("object",),
    "place_in_drawer": ("object",),
}
"""The items whose state a task changes (what undoing its effect puts back; env.restore_items)."""
assert set(TASK_ITEMS) == set(TASKS)


def possible_tasks(env_state) -> list[str]:
    """Names of the tasks that can be attempted from this state."""
    return [name for name, t in TASKS.items() if t.is_possible(env_state)]
