"""Open a dataset on disk with LeRobot's own loader, or fail with a message that says why.

LeRobot falls back to downloading from the Hub when a local dataset is incomplete or damaged (a
missing file, an episode index that does not match the data). For a local folder that is never
what a user wants: the folder is checked first (`validate.validate_dataset`), and LeRobot's
download path is closed while it opens, so no state of the folder ever makes a network call.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Iterator

from val_lerobot.errors import UserError


def local_repo_id(root: Path) -> str:
    """The repo id we use for a dataset known only by its folder: 'local/<folder name>'."""
    return f"local/{Path(root).name}"


def check_dataset_root(root: Path) -> dict:
    """Return `meta/info.json` of a LeRobot v3.0 dataset at `root` after `validate_dataset`, or raise UserError."""
    from val_lerobot.datasets.validate import validate_dataset

    return validate_dataset(root)


@contextlib.contextmanager
def no_hub_fallback(root: Path) -> Iterator[None]:
    """While LeRobot opens the local folder `root`, its Hub fallbacks raise UserError instead of downloading."""
    import lerobot.datasets.lerobot_dataset as lds

    def refuse(*args, **kwargs):
        raise UserError(f"{root} is incomplete or damaged: LeRobot could not read it and would download it from "
                        "the Hub instead; recollect or re-pull it (nothing was downloaded)")

    saved = {name: getattr(lds, name) for name in ("get_safe_version", "snapshot_download")}
    saved_methods = [(cls, cls.__dict__["pull_from_repo"]) for cls in (lds.LeRobotDataset, lds.LeRobotDatasetMetadata)
                     if "pull_from_repo" in cls.__dict__]
    try:
        for name in saved:
            setattr(lds, name, refuse)
        for cls, _ in saved_methods:
            cls.pull_from_repo = refuse
        yield
    finally:
        for name, fn in saved.items():
            setattr(lds, name, fn)
        for cls, fn in saved_methods:
            cls.pull_from_repo = fn


def open_dataset(root: Path, repo_id: str | None = None, **kwargs):
    """`LeRobotDataset` for a local folder, after `check_dataset_root`; video decoding via pyav; never the Hub."""
    check_dataset_root(root)  # first: a wrong folder is reported before seconds of importing LeRobot
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    kwargs.setdefault("video_backend", "pyav")  # torchcodec cannot load without system FFmpeg
    with no_hub_fallback(root):
        try:
            return LeRobotDataset(repo_id or local_repo_id(root), root=Path(root), **kwargs)
        except UserError:
            raise
        except (OSError, ValueError, KeyError, IndexError, AssertionError) as e:  # what the checks did not foresee: still one line, still no download
            raise UserError(f"{root} does not open with LeRobotDataset ({type(e).__name__}: "
                            f"{' '.join(str(e).split())[:300]})") from e
