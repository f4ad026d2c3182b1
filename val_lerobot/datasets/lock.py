"""One writer per dataset folder: an advisory lock held while a process writes it.

Two writers on one folder would interleave their commits (and did: one crashed, the other's
val_collect.json disagreed with the episodes). The lock is a file beside the folder,
`<parent>/.<name>.lock`, not inside it: overwrite=true may delete the folder itself. The kernel
releases it when the process ends however it ends, so a SIGKILLed writer can be rerun at once. The
file holds the pid of the holder, named in the refusal.
"""

from __future__ import annotations

import contextlib
import logging
import os
from pathlib import Path
from typing import Iterator

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)


def lock_path(root: Path) -> Path:
    """The lock file of the dataset folder `root`."""
    root = Path(root).absolute()
    return root.parent / f".{root.name}.lock"


@contextlib.contextmanager
def dataset_lock(root: Path, tool: str) -> Iterator[None]:
    """Hold the lock of dataset folder `root` for `tool` (e.g. 'val-collect'), or raise UserError naming its holder."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    path = lock_path(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    f = open(path, "a+")
    try:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "pid unknown"
            raise UserError(f"dataset {root} is in use by {holder}: wait for it to end or stop it, "
                            "or choose another root") from None
        except OSError as e:  # e.g. a filesystem without flock
            log.warning("%s: could not lock the dataset (%s); nothing stops a second writer", root, e)
        f.seek(0)
        f.truncate()
        f.write(f"{tool} pid {os.getpid()}\n")
        f.flush()
        yield
    finally:
        f.close()
