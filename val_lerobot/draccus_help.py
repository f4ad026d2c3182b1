"""Faster start for LeRobot's CLIs: draccus's help-text lookup reads each config class's source once.

LeRobot's CLIs (`lerobot-train`, `lerobot-record`, `lerobot-eval`) build their argument parser with
draccus before reading any argument. For every option it looks up the help text in the source of the
config class that declares it, with `inspect.getsource(cls)`, and on Python 3.11 that call parses the
class's whole module file. With every registered policy, env, robot and teleoperator that is thousands
of parses of the same files: on a 2-core CPU 3 s of each `lerobot-train` start, 14-16 s of
`lerobot-record` and `lerobot-eval` (`benchmarks/bench_lerobot_cli.py`). A class's source cannot change
while the process runs, so `cache_help_sources()` makes draccus's module keep it per class: the same
parser and the same help texts, built 10-22x faster. Nothing else in draccus or `inspect` changes.

Importing a val_lerobot plugin does this (LeRobot imports them before it parses), and only when
draccus looks the way this was written for; otherwise it leaves draccus alone.
"""

from __future__ import annotations

import functools
import inspect
from typing import Any


class _SourceCachingInspect:
    """`inspect`, except that `getsource` remembers its answer per object."""

    def __init__(self) -> None:
        self.getsource = functools.lru_cache(maxsize=None)(inspect.getsource)

    def __getattr__(self, name: str) -> Any:
        return getattr(inspect, name)


def cache_help_sources() -> bool:
    """Give draccus's docstring lookup a per-class source cache; True when it is in place."""
    try:
        from draccus.wrappers import docstring
    except ImportError:
        return False
    current = getattr(docstring, "inspect", None)
    if isinstance(current, _SourceCachingInspect):
        return True
    if current is not inspect or not callable(getattr(docstring, "get_attribute_docstring", None)):
        return False  # not the draccus this was written for: leave it as it is
    docstring.inspect = _SourceCachingInspect()
    return True
