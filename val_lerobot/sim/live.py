"""The connected sim robots of this process, so a scripted teleoperator can find the simulator."""

from __future__ import annotations

import weakref

_LIVE: "weakref.WeakValueDictionary[int, object]" = weakref.WeakValueDictionary()


def register(robot) -> None:
    _LIVE[id(robot)] = robot


def unregister(robot) -> None:
    _LIVE.pop(id(robot), None)


def find_live_robot(robot_id: str | None):
    """The connected sim robot with this `id` (None: the only connected one); None if not exactly one."""
    robots = [r for r in list(_LIVE.values()) if r.is_connected and (robot_id is None or r.id == robot_id)]
    return robots[0] if len(robots) == 1 else None
