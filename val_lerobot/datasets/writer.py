"""A crash-consistent, append-only writer of LeRobotDataset v3.0 folders.

Why not LeRobot's own `add_frame`/`save_episode`: it keeps parquet writers open and writes their
footers only in `finalize()`, so a killed process leaves files LeRobot cannot read (and it then
silently tries the Hub). Calling `finalize()` after every episode is not an option either: its
next `save_episode` reopens the same file name and overwrites the previous episodes.

This writer keeps LeRobot's on-disk format (same paths, schema, metadata columns and stats,
built with LeRobot's own helpers) but commits each episode as a sequence of atomic renames:

    videos (video mode) -> data file -> episodes-metadata file -> tasks -> stats -> info.json

`meta/info.json` (total_episodes / total_frames) is the commit point. The current data and
metadata files are rewritten whole (temp name, then rename) on each commit, and a new file is
started when the current one would pass `data_files_size_in_mb`, so a rewrite costs at most
that many MB. A process killed at any moment leaves a folder that `LeRobotDataset(repo_id,
root=...)` opens with every committed episode. If it dies between two renames of one commit,
the files hold one episode more than info.json announces (LeRobot still opens it, reading the
announced ones); `DatasetWriter.open` trims that leftover before appending.

Work that parallelises (PNG or video encoding, per-episode stats) happens in `pack_episode`,
which collection workers call; the writer itself only concatenates and renames.
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from val_lerobot.datasets.layout import check_metadata_paths
from val_lerobot.datasets.stats import episode_stats
from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

DATA_FILE_MB = 1
"""Default cap on one data parquet file (MB). Each commit rewrites the current file whole, so
the cap bounds that cost (LeRobot's default is 100 MB; 5 MB holds ~20-50 episodes here)."""
VIDEO_CODEC = "h264"
"""Codec of video mode (libsvtav1, LeRobot's default, needs frames of at least 64 pixels)."""
TMP_SUFFIX = ".tmp"
"""Suffix of files being written; LeRobot only reads `*.parquet`, `*.mp4` and `*.json` names."""


# --------------------------------------------------------------------------- packing (workers)


@dataclass
class PackedEpisode:
    """One episode ready to commit: encoded frame columns, its task label and its stats."""

    length: int
    """Number of frames."""
    task: str
    """LeRobot task string of every frame (our episode label: "play", "expert:<task>")."""
    columns: dict[str, Any]
    """Per non-video feature: numpy array (frames first), or a list of PNG bytes for images."""
    stats: dict[str, dict[str, np.ndarray]]
    """LeRobot per-episode stats of every feature except LeRobot's default ones."""
    videos: dict[str, bytes] = field(default_factory=dict)
    """Per video feature: the encoded mp4 of the episode."""
    cpu_seconds: float = 0.0
    """CPU time the worker spent on this episode (simulation, rendering, encoding, stats)."""


def _png_bytes(frame: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(frame).save(buf, format="PNG", compress_level=1)
    return buf.getvalue()


def _encode_mp4(frames: np.ndarray, fps: int, vcodec: str) -> bytes:
    """An mp4 of the frames (yuv420p, a keyframe every 2 frames and crf 30, as LeRobot encodes)."""
    import av

    buf = io.BytesIO()
    with av.open(buf, "w", format="mp4") as out:
        stream = out.add_stream(vcodec, rate=fps, options={"g": "2", "crf": "30"})
        stream.pix_fmt = "yuv420p"
        stream.height, stream.width = frames.shape[1:3]
        for frame in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(frame, format="rgb24")):
                out.mux(packet)
        for packet in stream.encode():
            out.mux(packet)
    return buf.getvalue()


def pack_episode(
    columns: dict[str, np.ndarray], features: dict[str, dict], task: str, fps: int, vcodec: str = VIDEO_CODEC
) -> PackedEpisode:
    """Encode images (PNG) or videos (mp4) and compute stats of one episode's frame columns."""
    length = len(next(iter(columns.values())))
    packed: dict[str, Any] = {}
    videos: dict[str, bytes] = {}
    for key, col in columns.items():
        if len(col) != length:
            raise UserError(f"feature '{key}' has {len(col)} frames; expected {length} like the others")
        dtype = features[key]["dtype"]
        if dtype == "image":
            packed[key] = [_png_bytes(f) for f in col]
        elif dtype == "video":
            videos[key] = _encode_mp4(col, fps, vcodec)
        else:
            packed[key] = col
    return PackedEpisode(length=length, task=task, columns=packed, stats=episode_stats(columns, features), videos=videos)


# --------------------------------------------------------------------------- atomic files


def _tmp_path(path: Path) -> Path:
    """A temporary name beside `path`, unique to this process (two writers never share one)."""
    return path.with_name(f".{path.name}.{os.getpid()}{TMP_SUFFIX}")


def _replace(tmp: Path, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    os.replace(tmp, path)


def _failed_write(err: OSError, tmp: Path, path: Path, needed: int) -> UserError:
    """Remove the partial temp file of a failed write; the one-line error to raise (full disk: the free space)."""
    from val_lerobot.errors import os_error

    with contextlib.suppress(OSError):
        tmp.unlink()
    return os_error(err, path, needed)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write `data` to `path` through a temp name and a rename (an OSError: UserError, no temp file left)."""
    tmp = _tmp_path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_bytes(data)
        _replace(tmp, path)
    except OSError as e:
        raise _failed_write(e, tmp, path, len(data)) from e


def write_json_atomic(path: Path, obj: Any) -> None:
    write_bytes_atomic(path, json.dumps(obj, indent=4, ensure_ascii=False).encode())


def write_parquet_atomic(path: Path, table: pa.Table, **options: Any) -> None:
    tmp = _tmp_path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(table, tmp, **{"compression": "snappy", "use_dictionary": True, **options})
        _replace(tmp, path)
    except OSError as e:
        raise _failed_write(e, tmp, path, table.nbytes) from e


# --------------------------------------------------------------------------- the writer


def _chunk_file(n: int, chunks_size: int) -> tuple[int, int]:
    """(chunk_index, file_index) of the n-th file, as LeRobot's update_chunk_file_indices counts."""
    return n // chunks_size, n % chunks_size


def _to_meta_value(v: Any) -> Any:
    return v.tolist() if isinstance(v, np.ndarray) else v


class DatasetWriter:
    """Appends episodes to a LeRobotDataset v3.0 folder, committing each one atomically."""

    def __init__(self, root: Path, info: dict, tasks: pd.DataFrame | None, stats: dict | None):
        from lerobot.datasets.utils import get_hf_features_from_features

        self.root = Path(root)
        self.info = info
        self.tasks = tasks
        self.stats = stats
        self.features: dict[str, dict] = info["features"]
        self.hf_features = get_hf_features_from_features(self.features)
        self.video_keys = [k for k, ft in self.features.items() if ft["dtype"] == "video"]
        self._data_table: pa.Table | None = None
        """Rows of the current (last) data file."""
        self._meta_rows: list[dict[str, Any]] = []
        """Episode-metadata rows of the current (last) metadata file."""
        self._meta_table: pa.Table | None = None
        """The same rows as a table (grown a row at a time: rebuilding it costs ms per commit)."""
        self._file_n = 0
        """Running number of the current data/metadata file (chunk and file index derive from it)."""

    # ------------------------------------------------------------------ create / open

    @classmethod
    def create(
        cls,
        root: Path,
        features: dict[str, dict],
        fps: int,
        robot_type: str | None = None,
        data_files_size_in_mb: int = DATA_FILE_MB,
    ) -> "DatasetWriter":
        """A new, empty dataset at `root` (which must not exist); files appear with the first commit."""
        from lerobot.datasets.lerobot_dataset import CODEBASE_VERSION
        from lerobot.datasets.utils import DEFAULT_FEATURES, _validate_feature_names, create_empty_dataset_info

        root = Path(root)
        if root.exists():
            raise UserError(f"{root} already exists")
        all_features = {**features, **DEFAULT_FEATURES}
        _validate_feature_names(all_features)
        use_videos = any(ft["dtype"] == "video" for ft in features.values())
        info = create_empty_dataset_info(
            CODEBASE_VERSION, fps, all_features, use_videos, robot_type, None, data_files_size_in_mb, None
        )
        info = json.loads(json.dumps(info))  # shapes as lists, exactly as LeRobot reads them back
        for ft in info["features"].values():
            ft["shape"] = tuple(ft["shape"])
        root.mkdir(parents=True)
        return cls(root, info, None, None)

    @classmethod
    def open(cls, root: Path) -> "DatasetWriter":
        """Reopen a dataset written by this class to append to it, trimming an unfinished commit."""
        from lerobot.datasets.utils import load_info, load_stats, load_tasks

        root = Path(root)
        try:
            info = load_info(root)
        except (OSError, json.JSONDecodeError, KeyError) as e:
            raise UserError(f"cannot resume {root}: meta/info.json is missing or unreadable ({e})") from e
        check_metadata_paths(root, info)  # info.json must not decide to write outside the folder
        tasks_path = root / "meta" / "tasks.parquet"
        tasks = load_tasks(root) if tasks_path.exists() else None
        writer = cls(root, info, tasks, load_stats(root))
        writer._reload()  # may trim an unfinished commit and recompute the stats
        return writer

    def _meta_files(self) -> list[Path]:
        return sorted((self.root / "meta" / "episodes").glob("*/*.parquet"))

    def _reload(self) -> None:
        """Load the last data/metadata file of the committed episodes; drop anything beyond."""
        n_eps = self.info["total_episodes"]
        chunks_size = self.info["chunks_size"]
        self._remove_temp_files()
        meta_files = self._meta_files()
        meta = sorted(
            (row for p in meta_files for row in pq.read_table(p).to_pylist()), key=lambda r: int(r["episode_index"])
        )
        if len(meta) < n_eps:
            raise UserError(
                f"cannot resume {self.root}: meta/info.json announces {n_eps} episodes but "
                f"meta/episodes/ lists {len(meta)}; the folder was not written by val-collect or is damaged"
            )
        if [int(r["episode_index"]) for r in meta[:n_eps]] != list(range(n_eps)):
            raise UserError(f"cannot resume {self.root}: meta/episodes/ rows are not episodes 0..{n_eps - 1} in order")
        trimmed = len(meta) > n_eps
        meta = meta[:n_eps]
        if n_eps == 0:
            self._file_n, self._meta_rows, self._data_table = 0, [], None
            keep_data, keep_meta = set(), set()
        else:
            last = meta[-1]
            chunk, file = int(last["data/chunk_index"]), int(last["data/file_index"])
            self._file_n = chunk * chunks_size + file
            self._meta_rows = [
                r for r in meta if (r["data/chunk_index"], r["data/file_index"]) == (chunk, file)
            ]
            data_path = self.root / self.info["data_path"].format(chunk_index=chunk, file_index=file)
            table = pq.read_table(data_path)
            n_rows = int(last["dataset_to_index"]) - int(self._meta_rows[0]["dataset_from_index"])
            if table.num_rows > n_rows:
                trimmed = True
                table = table.slice(0, n_rows)
            elif table.num_rows < n_rows:
                raise UserError(f"cannot resume {self.root}: {data_path} holds {table.num_rows} frames, expected {n_rows}")
            self._data_table = table
            keep_data = {self.root / self.info["data_path"].format(chunk_index=int(r["data/chunk_index"]), file_index=int(r["data/file_index"])) for r in meta}
            keep_meta = {self.root / "meta" / "episodes" / f"chunk-{int(r['meta/episodes/chunk_index']):03d}" / f"file-{int(r['meta/episodes/file_index']):03d}.parquet" for r in meta}
        # Files of an unfinished commit: beyond what info.json announces.
        for p in sorted((self.root / "data").glob("*/*.parquet")):
            if p not in keep_data:
                log.warning("removing %s: left by an interrupted commit", p)
                p.unlink()
                trimmed = True
        for p in meta_files:
            if p not in keep_meta:
                log.warning("removing %s: left by an interrupted commit", p)
                p.unlink()
                trimmed = True
        for key in self.video_keys:
            for p in sorted((self.root / "videos" / key).glob("*/*.mp4")):
                c, f = int(p.parent.name.split("-")[1]), int(p.stem.split("-")[1])
                if c * chunks_size + f >= n_eps:
                    log.warning("removing %s: left by an interrupted commit", p)
                    p.unlink()
        if trimmed and n_eps > 0:
            log.warning("%s: trimmed an unfinished commit; keeping %d episodes", self.root, n_eps)
            self._write_current_files()
            self._recompute_stats()

    def _recompute_stats(self) -> None:
        """Aggregate stats.json again from the per-episode stats of the committed episodes."""
        from lerobot.datasets.compute_stats import aggregate_stats
        from lerobot.datasets.utils import cast_stats_to_numpy, serialize_dict, unflatten_dict

        per_episode = []
        for p in self._meta_files():
            for row in pq.read_table(p).to_pylist():
                if row["episode_index"] < self.num_episodes:
                    flat = {k[len("stats/"):]: np.array(v) for k, v in row.items() if k.startswith("stats/")}
                    per_episode.append(unflatten_dict(flat))
        self.stats = cast_stats_to_numpy(serialize_dict(aggregate_stats(per_episode)))
        write_json_atomic(self.root / "meta" / "stats.json", serialize_dict(self.stats))

    def _remove_temp_files(self) -> None:
        for p in self.root.rglob(f".*{TMP_SUFFIX}"):
            p.unlink()

    # ------------------------------------------------------------------ properties

    @property
    def num_episodes(self) -> int:
        return int(self.info["total_episodes"])

    @property
    def num_frames(self) -> int:
        return int(self.info["total_frames"])

    # ------------------------------------------------------------------ append

    def _task_index(self, task: str) -> tuple[int, bool]:
        if self.tasks is not None and task in self.tasks.index:
            return int(self.tasks.loc[task].task_index), False
        idx = 0 if self.tasks is None else len(self.tasks)
        new = pd.DataFrame({"task_index": [idx]}, index=pd.Index([task], name=None))
        self.tasks = new if self.tasks is None else pd.concat([self.tasks, new])
        return idx, True

    def _meta_table_now(self) -> pa.Table:
        if self._meta_table is None or self._meta_table.num_rows != len(self._meta_rows):
            self._meta_table = pa.Table.from_pylist(self._meta_rows)
        return self._meta_table

    def _write_current_files(self) -> None:
        chunk, file = _chunk_file(self._file_n, self.info["chunks_size"])
        write_parquet_atomic(
            self.root / self.info["data_path"].format(chunk_index=chunk, file_index=file), self._data_table
        )
        write_parquet_atomic(
            self.root / "meta" / "episodes" / f"chunk-{chunk:03d}" / f"file-{file:03d}.parquet",
            self._meta_table_now(),
            write_statistics=False,  # ~140 columns: per-column statistics are most of the write time
        )

    def _episode_table(self, episode: PackedEpisode, default_cols: dict[str, np.ndarray]) -> pa.Table:
        """The episode's rows in the arrow schema `datasets` gives LeRobot's features."""
        schema = self.hf_features.arrow_schema
        n = episode.length
        arrays = []
        for fld in schema:
            key = fld.name
            if key in default_cols:
                col = default_cols[key]
            elif key in episode.columns:
                col = episode.columns[key]
            else:
                raise UserError(f"episode lacks feature '{key}'")
            if self.features[key]["dtype"] == "image":
                arrays.append(pa.array([{"bytes": b, "path": None} for b in col], type=fld.type))
            elif pa.types.is_fixed_size_list(fld.type):
                values = pa.array(np.ascontiguousarray(col).reshape(-1), type=fld.type.value_type)
                arrays.append(pa.FixedSizeListArray.from_arrays(values, type=fld.type))
            elif tuple(self.features[key]["shape"]) == (1,) or len(self.features[key]["shape"]) == 0:
                arrays.append(pa.array(np.asarray(col).reshape(n), type=fld.type))
            else:  # 2-D and larger features: let `datasets` encode its ArrayND extension type
                import datasets

                one = datasets.Features({key: self.hf_features[key]})
                arrays.append(datasets.Dataset.from_dict({key: list(col)}, features=one).data.column(key).combine_chunks())
        return pa.Table.from_arrays(arrays, schema=schema)

    def append(self, episode: PackedEpisode) -> int:
        """Commit one episode; returns its episode index. On return it is on disk for good."""
        return self.append_many([episode])[0]

    def append_many(self, episodes: list[PackedEpisode]) -> list[int]:
        """Commit episodes together (one rewrite of the current files); returns their indices.

        The result on disk does not depend on how episodes are grouped into calls.
        """
        from lerobot.datasets.compute_stats import aggregate_stats
        from lerobot.datasets.utils import cast_stats_to_numpy, flatten_dict, serialize_dict
        from lerobot.datasets.video_utils import get_video_info

        fps = self.info["fps"]
        chunks_size = self.info["chunks_size"]
        ep_index = self.num_episodes
        start = self.num_frames
        stats = self.stats
        new_task = False
        indices = []
        for episode in episodes:
            n = episode.length
            task_index, is_new = self._task_index(episode.task)
            new_task |= is_new
            default_cols = {
                "timestamp": (np.arange(n, dtype=np.float32) / np.float32(fps)).astype(np.float32),
                "frame_index": np.arange(n, dtype=np.int64),
                "episode_index": np.full(n, ep_index, dtype=np.int64),
                "index": np.arange(start, start + n, dtype=np.int64),
                "task_index": np.full(n, task_index, dtype=np.int64),
            }
            ep_stats = dict(episode.stats)
            ep_stats.update(episode_stats(default_cols, self.features))
            ep_table = self._episode_table(episode, default_cols)

            # A new file when the current one would grow past the size cap (LeRobot's rule).
            if self._data_table is not None and self._data_table.num_rows > 0:
                cur_mb = self._data_table.nbytes / 2**20
                if cur_mb + ep_table.nbytes / 2**20 >= self.info["data_files_size_in_mb"]:
                    self._write_current_files()  # the full file, complete
                    self._file_n += 1
                    self._data_table, self._meta_rows, self._meta_table = None, [], None
            chunk, file = _chunk_file(self._file_n, chunks_size)

            row: dict[str, Any] = {
                "episode_index": ep_index,
                "tasks": [episode.task],
                "length": n,
                "data/chunk_index": chunk,
                "data/file_index": file,
                "dataset_from_index": start,
                "dataset_to_index": start + n,
            }
            for key in self.video_keys:
                v_chunk, v_file = _chunk_file(ep_index, chunks_size)  # one video file per episode
                path = self.root / self.info["video_path"].format(video_key=key, chunk_index=v_chunk, file_index=v_file)
                write_bytes_atomic(path, episode.videos[key])
                if not self.features[key].get("info"):
                    self.features[key]["info"] = get_video_info(path)
                row[f"videos/{key}/chunk_index"] = v_chunk
                row[f"videos/{key}/file_index"] = v_file
                row[f"videos/{key}/from_timestamp"] = 0.0
                row[f"videos/{key}/to_timestamp"] = n / fps
            row.update({k: _to_meta_value(v) for k, v in flatten_dict({"stats": ep_stats}).items()})
            row["meta/episodes/chunk_index"] = chunk  # last, in LeRobot's column order
            row["meta/episodes/file_index"] = file

            self._data_table = ep_table if self._data_table is None else pa.concat_tables([self._data_table, ep_table])
            self._meta_rows.append(row)
            row_table = pa.Table.from_pylist([row])
            if self._meta_table is not None and self._meta_table.schema.equals(row_table.schema):
                self._meta_table = pa.concat_tables([self._meta_table, row_table]).combine_chunks()
            else:
                self._meta_table = None  # rebuilt from the rows when written
            stats = aggregate_stats([stats, ep_stats]) if stats is not None else ep_stats
            indices.append(ep_index)
            ep_index += 1
            start += n
        if not episodes:
            return indices

        self._write_current_files()
        if new_task:
            tasks_path = self.root / "meta" / "tasks.parquet"
            tmp = _tmp_path(tasks_path)
            try:
                self.tasks.to_parquet(tmp)
                _replace(tmp, tasks_path)
            except OSError as e:
                raise _failed_write(e, tmp, tasks_path, 1 << 16) from e
        # Keep what stats.json holds (float64 survives JSON exactly), so that the numbers do not
        # depend on how episodes were grouped into commits or on a resume reading the file back.
        self.stats = cast_stats_to_numpy(serialize_dict(stats))
        write_json_atomic(self.root / "meta" / "stats.json", serialize_dict(self.stats))
        self.info["total_episodes"] = ep_index
        self.info["total_frames"] = start
        self.info["total_tasks"] = len(self.tasks)
        self.info["splits"] = {"train": f"0:{ep_index}"}
        write_json_atomic(self.root / "meta" / "info.json", self.info)  # the commit point
        return indices


def remove_dataset(root: Path, why: str, protect: tuple[Path, ...] = ()) -> None:
    """Delete a dataset folder this package wrote (meta/info.json inside) or an empty one; see datasets/remove.py."""
    from val_lerobot.datasets.remove import remove_tree

    remove_tree(root, ("meta/info.json",), why, protect)
