"""Layout of the ground-truth environment state vector (`observation.environment_state`).

Everything a task predicate needs is in this vector, so predicates are pure functions of it:
presence flags, the pose of each item (x, y and yaw on the table; items do not move), drawer
openings, the button's depth and latch, and the object's pose. Absent items have all zeros.
Units: metres and radians; quaternions are (w, x, y, z).
"""

from __future__ import annotations

ENV_STATE_NAMES: list[str] = [
    # handle drawer: the drawer opened by pulling its handle
    "handle_drawer_present",
    "handle_drawer_x",
    "handle_drawer_y",
    "handle_drawer_yaw",
    "handle_drawer_opening",
    # button and the drawer it opens
    "button_present",
    "button_x",
    "button_y",
    "button_depth",
    "button_pressed",
    "button_drawer_present",
    "button_drawer_x",
    "button_drawer_y",
    "button_drawer_yaw",
    "button_drawer_opening",
    # box / tray
    "box_present",
    "box_x",
    "box_y",
    "box_yaw",
    # the graspable object
    "object_present",
    "object_x",
    "object_y",
    "object_z",
    "object_qw",
    "object_qx",
    "object_qy",
    "object_qz",
]
"""Names of the entries of the environment state vector, in order."""

ENV_STATE_DIM = len(ENV_STATE_NAMES)
IDX: dict[str, int] = {n: i for i, n in enumerate(ENV_STATE_NAMES)}
"""Index of each named entry."""

OBJECT_POS = slice(IDX["object_x"], IDX["object_z"] + 1)
OBJECT_QUAT = slice(IDX["object_qw"], IDX["object_qz"] + 1)
