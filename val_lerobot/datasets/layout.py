"""The files of a LeRobotDataset v3.0 folder, and paths from its metadata kept inside it.

A dataset's `meta/info.json` names where its data and videos live (`data_path`, `video_path`
templates). A copied or downloaded dataset is input like any other: a template that leads out of
the folder (an absolute path, `..`, or a symlink pointing elsewhere) must never decide where a
writer writes or what a reader reads.
"""

from __future__ import annotations

import re
from pathlib import Path

from val_lerobot.errors import UserError

LAYOUT_PATTERNS = (
    r"meta/info\.json",
    r"meta/stats\.json",
    r"meta/tasks\.parquet",
    r"meta/subtasks\.parquet",
    r"meta/episodes/chunk-\d+/file-\d+\.parquet",
    r"data/chunk-\d+/file-\d+\.parquet",
    r"videos/[^/]+/chunk-\d+/file-\d+\.mp4",
    r"meta/val_collect\.json",
    r"goals/episode_\d+(?:\.[A-Za-z0-9_-]+)?\.(?:json|png)",
)
"""Relative paths of the files LeRobot's v3.0 layout defines, plus val_lerobot's own: val-collect's options
file and val-record's goal images."""
_LAYOUT = re.compile("|".join(f"(?:{p})" for p in LAYOUT_PATTERNS))


def is_layout_file(rel: str) -> bool:
    """Whether `rel` (posix, relative to the dataset root) is one of the layout's own files."""
    return _LAYOUT.fullmatch(rel) is not None


def inside(root: Path, path: Path) -> bool:
    """Whether `path`, symlinks resolved, is `root` or lies under it (symlinks in root resolved too)."""
    real_root = Path(root).resolve()
    real = Path(path).resolve()
    return real == real_root or real_root in real.parents


def check_metadata_paths(root: Path, info: dict) -> None:
    """UserError unless every path template of `info` (data_path, video_path) stays inside `root`."""
    info_path = Path(root) / "meta" / "info.json"
    keys = [k for k in info.get("features", {}) if isinstance(info.get("features"), dict)] or ["camera"]
    for name in ("data_path", "video_path"):
        template = info.get(name)
        if template is None:
            continue
        if not isinstance(template, str) or not template:
            raise UserError(f"{info_path}: '{name}' must be a relative path template, got {template!r}")
        for key in keys[:1] + keys[-1:]:
            try:
                rel = template.format(chunk_index=0, file_index=0, video_key=key, episode_index=0)
            except (KeyError, IndexError, ValueError) as e:
                raise UserError(f"{info_path}: '{name}' {template!r} is not a valid path template ({e})") from e
            p = Path(rel)
            if p.is_absolute() or ".." in p.parts or not inside(root, Path(root) / p):
                raise UserError(
                    f"{info_path}: '{name}' {template!r} leads outside the dataset folder {root}; "
                    "expected a path inside it such as 'data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet'"
                )


def upload_files(root: Path, push_videos: bool = True) -> tuple[list[Path], list[str]]:
    """(files to upload, relative paths left out) of a dataset folder.

    Only the layout's own files go up; anything else (notes, caches, temp files) is left out and
    listed. A layout file that is a symlink leading out of the folder is refused: pushing it would
    publish whatever it points to.
    """
    root = Path(root)
    files: list[Path] = []
    left_out: list[str] = []
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if p.is_dir() and not p.is_symlink():
            continue
        if not is_layout_file(rel) or (rel.startswith("videos/") and not push_videos):
            if rel != "README.md" and not any(part == ".cache" for part in p.relative_to(root).parts):
                left_out.append(rel)  # README.md: the card is rendered again; .cache/: a pull's bookkeeping
            continue
        if not inside(root, p) or (p.is_symlink() and not inside(root, p)):
            raise UserError(f"{p} is a symlink to {p.resolve()}, outside the dataset folder {root}; "
                            "refusing to upload it (replace the link with the file itself)")
        if not p.is_file():
            left_out.append(rel)
            continue
        files.append(p)
    return files, left_out
