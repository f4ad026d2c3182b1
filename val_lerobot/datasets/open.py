"""Open a dataset on disk with LeRobot's own loader, or fail with a message that says why."""

from __future__ import annotations

import json
from pathlib import Path

from val_lerobot.errors import UserError


def local_repo_id(root: Path) -> str:
    """The repo id we use for a dataset known only by its folder: 'local/<folder name>'."""
    return f"local/{Path(root).name}"


def check_dataset_root(root: Path) -> dict:
    """Return `meta/info.json` of a LeRobot v3.0 dataset at `root`, or raise UserError.

    LeRobot falls back to the Hub when a local dataset is incomplete; checking first turns that
    surprise network call into a clear message.
    """
    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not root.exists():
        raise UserError(f"dataset folder {root} does not exist")
    if not info_path.is_file():
        raise UserError(
            f"{root} is not a LeRobot dataset: {info_path} is missing "
            "(expected a LeRobotDataset v3.0 folder with meta/info.json)"
        )
    try:
        info = json.loads(info_path.read_text())
    except json.JSONDecodeError as e:
        raise UserError(f"{info_path} is not valid JSON ({e})") from e
    version = str(info.get("codebase_version", ""))
    if not version.startswith("v3"):
        raise UserError(f"{root} is a LeRobot dataset of version {version or '?'}; expected v3.0")
    if not (root / "meta" / "episodes").is_dir():
        raise UserError(
            f"{root} has no finalized episodes (meta/episodes/ is missing): it was interrupted "
            "before its first episode was saved, or is still being written"
        )
    return info


def open_dataset(root: Path, repo_id: str | None = None, **kwargs):
    """`LeRobotDataset` for a local folder, after `check_dataset_root`; video decoding via pyav."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    check_dataset_root(root)
    kwargs.setdefault("video_backend", "pyav")  # torchcodec cannot load without system FFmpeg
    return LeRobotDataset(repo_id or local_repo_id(root), root=Path(root), **kwargs)
