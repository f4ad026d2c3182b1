"""Task predicates on hand-built environment states."""

import math

import numpy as np
import pytest

from val_lerobot.sim.scene import BOX_INNER_HALF, DRAWER_FLOOR_TOP, DRAWER_FLOOR_X
from val_lerobot.sim.state import ENV_STATE_DIM, ENV_STATE_NAMES, IDX
from val_lerobot.sim.tasks import (
    BUTTON_THRESHOLD,
    DRAWER_THRESHOLD,
    OBJECT_THRESHOLD,
    TASK_NAMES,
    TASKS,
    possible_tasks,
)


def state(**values) -> np.ndarray:
    s = np.zeros(ENV_STATE_DIM, dtype=np.float32)
    s[IDX["object_qw"]] = 1.0
    for k, v in values.items():
        s[IDX[k]] = v
    return s


def full_scene(**over) -> np.ndarray:
    base = dict(
        handle_drawer_present=1, handle_drawer_x=0.78, handle_drawer_y=0.2, handle_drawer_yaw=math.pi,
        button_present=1, button_x=0.5, button_y=-0.2,
        button_drawer_present=1, button_drawer_x=0.78, button_drawer_y=-0.2, button_drawer_yaw=math.pi,
        box_present=1, box_x=0.55, box_y=0.0, box_yaw=0.3,
        object_present=1, object_x=0.6, object_y=-0.05, object_z=0.0,
    )
    base.update(over)
    return state(**base)


def test_names_and_thresholds_match_the_original_env():
    assert TASK_NAMES == ["open_drawer", "close_drawer", "press_button", "lift_object", "place_in_box",
                          "place_in_drawer"]
    assert (OBJECT_THRESHOLD, DRAWER_THRESHOLD, BUTTON_THRESHOLD) == (0.08, 0.065, 0.008)
    assert len(ENV_STATE_NAMES) == len(set(ENV_STATE_NAMES)) == ENV_STATE_DIM


def test_open_and_close_drawer():
    closed, half, wide = full_scene(), full_scene(handle_drawer_opening=0.05), full_scene(handle_drawer_opening=0.12)
    t_open, t_close = TASKS["open_drawer"], TASKS["close_drawer"]
    assert t_open.is_possible(closed) and not t_open.is_possible(wide)
    assert t_close.is_possible(wide) and not t_close.is_possible(closed)
    assert t_open.success(wide, wide)
    assert t_open.success(wide, full_scene(handle_drawer_opening=0.07))  # within 0.065 of the goal, open
    assert not t_open.success(wide, half)  # not open enough
    assert not t_open.success(wide, closed)
    assert t_close.success(closed, closed) and t_close.success(closed, full_scene(handle_drawer_opening=0.015))
    assert not t_close.success(closed, half) and not t_close.success(closed, wide)
    # No drawer: never possible, never achieved.
    absent = full_scene(handle_drawer_present=0)
    assert not t_open.is_possible(absent) and not t_close.is_possible(absent)
    assert not t_close.success(absent, absent)


def test_press_button_latches():
    up = full_scene()
    pressed = full_scene(button_pressed=1, button_depth=0.0)  # released again after the press: still pressed
    t = TASKS["press_button"]
    assert t.is_possible(up) and not t.is_possible(pressed)
    assert t.success(pressed, pressed) and not t.success(pressed, up)
    assert not t.is_possible(full_scene(button_present=0))
    # Without its drawer a press shows in no image (the button springs back): no goal image can ask for it.
    assert not t.is_possible(full_scene(button_drawer_present=0))


def test_lift_object_uses_the_object_threshold():
    on_table = full_scene()
    held = full_scene(object_x=0.6, object_y=-0.05, object_z=0.15)
    t = TASKS["lift_object"]
    assert t.is_possible(on_table) and not t.is_possible(held)
    assert t.success(held, held)
    assert t.success(held, full_scene(object_x=0.6 + 0.07, object_y=-0.05, object_z=0.15))
    assert not t.success(held, full_scene(object_x=0.6 + 0.09, object_y=-0.05, object_z=0.15))  # > 0.08 away
    assert not t.success(held, on_table)
    assert not t.success(held, full_scene(object_present=0, object_z=0.15))


def test_place_in_box_in_the_box_frame():
    yaw = 0.3
    c, s = math.cos(yaw), math.sin(yaw)

    def at(lx, ly, z=0.006):  # a point given in the box frame
        return full_scene(object_x=0.55 + c * lx - s * ly, object_y=0.0 + s * lx + c * ly, object_z=z)

    t = TASKS["place_in_box"]
    inside, near_corner = at(0.0, 0.0), at(0.05, 0.05)
    assert t.is_possible(full_scene()) and not t.is_possible(inside)
    assert t.success(inside, inside) and t.success(inside, near_corner)
    # In the box but more than OBJECT_THRESHOLD from where the goal has it: not the goal.
    corner = at(-(BOX_INNER_HALF - 0.002), -(BOX_INNER_HALF - 0.002))
    far_corner = at(BOX_INNER_HALF - 0.002, BOX_INNER_HALF - 0.002)
    assert not t.success(corner, far_corner)
    assert t.success(far_corner, far_corner)
    assert not t.success(inside, at(BOX_INNER_HALF + 0.01, 0.0))  # outside the walls
    assert not t.success(inside, at(0.0, 0.0, z=0.1))  # hovering above the box
    assert not t.success(inside, full_scene())
    assert not t.is_possible(full_scene(box_present=0))


def test_place_in_drawer_follows_the_drawer_opening():
    opening = 0.12
    # Cabinet at (0.78, 0.2) facing the robot (yaw pi): the interior centre moves to -x as it opens.
    cx = 0.78 - (DRAWER_FLOOR_X + opening)
    inside = full_scene(handle_drawer_opening=opening, object_x=cx, object_y=0.2, object_z=DRAWER_FLOOR_TOP)
    t = TASKS["place_in_drawer"]
    assert t.is_possible(full_scene(handle_drawer_opening=opening))
    assert not t.is_possible(full_scene())  # both drawers closed: nowhere to put it
    assert t.success(inside, inside)
    assert not t.is_possible(inside)
    on_table = full_scene(handle_drawer_opening=opening, object_x=cx - 0.1, object_y=0.2, object_z=0.0)
    assert not t.success(inside, on_table)
    # The open button drawer counts too.
    cx_b = 0.78 - (DRAWER_FLOOR_X + opening)
    in_b = full_scene(button_drawer_opening=opening, object_x=cx_b, object_y=-0.2, object_z=DRAWER_FLOOR_TOP)
    assert t.success(in_b, in_b)


def test_possible_tasks_of_a_full_scene():
    assert possible_tasks(full_scene()) == ["open_drawer", "press_button", "lift_object", "place_in_box"]
    assert possible_tasks(state()) == []


@pytest.mark.parametrize("name", TASK_NAMES)
def test_predicates_are_pure_functions(name):
    g, s = full_scene(handle_drawer_opening=0.1), full_scene()
    g0, s0 = g.copy(), s.copy()
    r1 = TASKS[name].success(g, s)
    assert TASKS[name].success(g, s) == r1 and isinstance(r1, bool)
    np.testing.assert_array_equal(g, g0)
    np.testing.assert_array_equal(s, s0)
