"""Delete only what this tool made: the one gate before any folder is removed.

`overwrite=true`, `force=true` and a training phase starting its dataset again all end in deleting
a folder the user named (or a folder inside a run). A typo (`root=~`, `root=.`) must not cost a home
directory, so a folder is removed only when it is empty or carries the marker of what wrote it, and
never when it is `/`, the home folder, the working directory, or a folder holding one of these or
a `protect`ed path (e.g. the run directory).
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

COLLECT_MARKER = "meta/val_collect.json"
"""Written by val-collect into every dataset it makes."""
PULL_MARKER = ".cache/huggingface"
"""Left by huggingface_hub's snapshot_download in every folder val-dataset pull fills."""


def _never(p: Path, protect: tuple[Path, ...]) -> str | None:
    """Why `p` (resolved) must never be removed, or None."""
    home, cwd = Path.home().resolve(), Path.cwd().resolve()
    if p == Path(p.anchor):
        return "it is the filesystem root"
    if p == home or p in home.parents:
        return "it is your home folder" if p == home else f"it holds your home folder {home}"
    if p == cwd or p in cwd.parents:
        return "it is the working directory" if p == cwd else f"it holds the working directory {cwd}"
    for q in protect:
        q = Path(q).resolve()
        if p == q or p in q.parents:
            return f"it holds {q}"
    return None


def check_removable(path: Path, markers: tuple[str, ...], why: str, protect: tuple[Path, ...] = ()) -> None:
    """UserError unless `path` may be deleted for `why` (e.g. 'overwrite=true'): see the module doc."""
    path = Path(path).expanduser()
    if path.is_symlink():
        raise UserError(f"{why}: {path} is a symlink; not deleting it or what it points to (remove the link yourself)")
    if not path.exists():
        return
    if not path.is_dir():
        raise UserError(f"{why}: {path} is not a folder; not deleting it (remove it yourself or choose another path)")
    p = path.resolve()
    reason = _never(p, protect)
    if reason is not None:
        raise UserError(f"{why}: refusing to delete {path}: {reason}; choose another folder")
    entries = sorted(e.name for e in path.iterdir())
    if entries and not any((path / m).exists() for m in markers):
        shown = ", ".join(entries[:3]) + (" ..." if len(entries) > 3 else "")
        raise UserError(f"{why}: {path} holds files this tool did not write ({shown}) and none of its markers "
                        f"({', '.join(markers)}); not deleting it: remove it yourself or choose another folder")


def remove_tree(path: Path, markers: tuple[str, ...], why: str, protect: tuple[Path, ...] = ()) -> None:
    """Delete the folder `path` after `check_removable`; nothing is removed if it refuses."""
    check_removable(path, markers, why, protect)
    path = Path(path).expanduser()
    if path.exists():
        log.warning("%s: deleting %s", why, path)
        shutil.rmtree(path)
