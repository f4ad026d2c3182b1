"""Check a LeRobotDataset v3.0 folder before anything reads it: one line naming what is wrong.

`validate_dataset` is the one check every reader runs first (val-dataset info, val-viz, the
training phases through `open.check_dataset_root`): the metadata's schema, its paths (inside the
folder), that every parquet file is readable, that the episode index agrees with the data, and that
stored frames have the declared shapes. It reads the episode index, parquet footers and the first
data file's first frames, not the frames themselves: about 1 s for a 1,000-episode (64k-frame)
play dataset and 6 s for 4,000 episodes (254k frames, 496 data files) on a busy 2-core machine,
against the minutes a training phase spends on such data.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from val_lerobot.datasets.layout import check_metadata_paths
from val_lerobot.errors import UserError

INFO_KEYS = ("codebase_version", "fps", "total_episodes", "total_frames", "features", "data_path")
"""Keys every v3.0 meta/info.json has."""
EPISODE_COLUMNS = ("episode_index", "length", "dataset_from_index", "dataset_to_index", "data/chunk_index",
                   "data/file_index")
"""Columns of meta/episodes/*.parquet this check reads."""


def _parquet_file(path: Path):
    import pyarrow.parquet as pq

    try:
        return pq.ParquetFile(path)
    except Exception as e:  # pyarrow raises ArrowInvalid, OSError, ... for damaged files
        raise UserError(f"{path} is not a readable parquet file ({type(e).__name__}: {' '.join(str(e).split())[:200]})") from e


def read_info(root: Path) -> dict:
    """meta/info.json of the v3.0 dataset at `root`, its keys and paths checked; UserError otherwise."""
    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not info_path.is_file():
        raise UserError(f"{root} is not a LeRobot dataset: {info_path} is missing "
                        "(expected a LeRobotDataset v3.0 folder with meta/info.json"
                        + ("; the folder does not exist)" if not root.exists() else ")"))
    try:
        info = json.loads(info_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise UserError(f"{info_path} is not valid JSON ({e})") from e
    if not isinstance(info, dict):
        raise UserError(f"{info_path} holds {type(info).__name__}; expected a JSON object")
    version = str(info.get("codebase_version", ""))
    if not version.startswith("v3"):
        raise UserError(f"{root} is a LeRobot dataset of version {version or '?'}; expected v3.0")
    for key in INFO_KEYS:
        if key not in info:
            raise UserError(f"{info_path} has no '{key}': not a LeRobotDataset v3.0 info file")
    for key in ("total_episodes", "total_frames", "fps"):
        v = info[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0 or v != int(v):
            raise UserError(f"{info_path}: '{key}' is {v!r}; expected a whole number >= 0")
    if not isinstance(info["features"], dict) or not info["features"]:
        raise UserError(f"{info_path}: 'features' must be a non-empty object of feature specs")
    for name, ft in info["features"].items():
        if not isinstance(ft, dict) or "dtype" not in ft or not isinstance(ft.get("shape"), (list, tuple)) \
                or not all(isinstance(s, int) and s >= 0 for s in ft["shape"]):
            raise UserError(f"{info_path}: feature '{name}' needs a 'dtype' and a 'shape' list of sizes, got {ft!r}")
    check_metadata_paths(root, info)
    return info


def _png_size(data: bytes) -> tuple[int, int] | None:
    """(height, width) from a PNG header, or None if `data` is not a PNG."""
    if len(data) < 24 or data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    return int.from_bytes(data[20:24], "big"), int.from_bytes(data[16:20], "big")


def _check_data_file(path: Path, info: dict, frames: bool) -> int:
    """Rows of one data parquet file, after checking its columns (and with `frames` its first frame's
    size); UserError otherwise."""
    import pyarrow as pa

    pf = _parquet_file(path)
    schema = pf.schema_arrow
    features = info["features"]
    for name, ft in features.items():
        if ft["dtype"] == "video":
            continue
        if name not in schema.names:
            raise UserError(f"{path} has no column '{name}' that meta/info.json declares")
        typ = schema.field(name).type
        if pa.types.is_fixed_size_list(typ) and math.prod(ft["shape"]) != typ.list_size:
            raise UserError(f"{path}: column '{name}' stores {typ.list_size} values per frame; meta/info.json "
                            f"declares shape {list(ft['shape'])}")
    images = [k for k, ft in features.items() if ft["dtype"] == "image"]
    if frames and images and pf.metadata.num_rows > 0:
        try:
            first = pf.read_row_group(0, columns=images)
        except Exception as e:
            raise UserError(f"{path} is not a readable parquet file ({type(e).__name__}: {e})") from e
        for key in images:
            cell = first.column(key)[0].as_py()
            data = cell.get("bytes") if isinstance(cell, dict) else None
            size = _png_size(data) if data else None
            if size is None:
                continue  # not PNG (another encoder): decoding reports it
            want = tuple(features[key]["shape"])
            hw = want[:2] if len(want) == 3 and want[-1] in (1, 3, 4) else want[-2:]
            if tuple(hw) != size:
                raise UserError(f"{path}: frames of '{key}' are {size[0]}x{size[1]} pixels; meta/info.json "
                                f"declares shape {list(want)}")
    return pf.metadata.num_rows


def validate_dataset(root: Path) -> dict:
    """Check the dataset at `root` (see the module doc) and return its meta/info.json; UserError otherwise."""
    root = Path(root)
    info = read_info(root)
    episodes_dir = root / "meta" / "episodes"
    if not episodes_dir.is_dir():
        raise UserError(f"{root} has no finalized episodes (meta/episodes/ is missing): it was interrupted "
                        "before its first episode was saved, or is still being written")
    n_eps, n_frames = int(info["total_episodes"]), int(info["total_frames"])
    rows: list[dict] = []
    for path in sorted(episodes_dir.glob("*/*.parquet")):
        pf = _parquet_file(path)
        missing = [c for c in EPISODE_COLUMNS if c not in pf.schema_arrow.names]
        if missing:
            raise UserError(f"{path} lacks the episode columns {', '.join(missing)}")
        try:
            rows += pf.read(columns=list(EPISODE_COLUMNS)).to_pylist()
        except Exception as e:
            raise UserError(f"{path} is not a readable parquet file ({type(e).__name__}: {e})") from e
    rows.sort(key=lambda r: int(r["episode_index"]))
    indices = [int(r["episode_index"]) for r in rows]
    if indices != list(range(n_eps)):
        raise UserError(f"{root / 'meta' / 'info.json'} announces {n_eps} episodes but {episodes_dir} lists "
                        f"{len(indices)} (episodes {_span(indices)}); expected episodes 0..{n_eps - 1}")
    start = 0
    for r in rows:
        lo, hi, n = int(r["dataset_from_index"]), int(r["dataset_to_index"]), int(r["length"])
        if lo != start or hi - lo != n:
            raise UserError(f"{episodes_dir}: episode {r['episode_index']} spans frames {lo}..{hi} with length {n}; "
                            f"expected it to start at frame {start}")
        start = hi
    if start != n_frames:
        raise UserError(f"{root / 'meta' / 'info.json'} announces {n_frames} frames but the episodes in "
                        f"{episodes_dir} add up to {start}")

    data_files = sorted((root / "data").glob("*/*.parquet"))
    if n_eps and not data_files:
        raise UserError(f"{root / 'data'} holds no parquet files but meta/info.json announces {n_eps} episodes")
    needed = {root / info["data_path"].format(chunk_index=int(r["data/chunk_index"]), file_index=int(r["data/file_index"]))
              for r in rows}
    for path in sorted(needed):
        if not path.is_file():
            raise UserError(f"{path} is missing: meta/episodes/ places episodes in it")
    # Footers and columns of every file; the frame size in the first file only (reading a frame reads its
    # whole column chunk: doing it for every file would read the whole dataset).
    stored = sum(_check_data_file(p, info, frames=i == 0) for i, p in enumerate(data_files))
    if stored != n_frames:
        raise UserError(f"{root / 'data'} holds {stored} frames but meta/info.json announces {n_frames}")
    tasks = root / "meta" / "tasks.parquet"
    if tasks.is_file():
        _parquet_file(tasks)
    return info


def _span(indices: list[int]) -> str:
    if not indices:
        return "none"
    return f"{indices[0]}..{indices[-1]}" if indices == list(range(indices[0], indices[-1] + 1)) else \
        ", ".join(map(str, indices[:6])) + (" ..." if len(indices) > 6 else "")
