"""The dataset card: a summary of a LeRobotDataset v3.0 folder, rendered from dataset_cards/.

`summarize_dataset(root)` reads only LeRobot's metadata files (meta/info.json, meta/tasks.parquet,
meta/episodes/*.parquet) plus, when the data files are present, one integer column of them, so
it works on a full local dataset and on the `meta/` folder of a remote one alike. Scene seeds
and splits come from the per-episode statistics LeRobot stores for the SCENE_SEED / SCENE_SPLIT
features (min/max per episode), so no frame has to be decoded.

`render_card(summary, ...)` fills `dataset_cards/val_dataset_card.md.j2` (Jinja2, installed with
LeRobot): YAML front matter like LeRobot's own cards (license, task_categories: robotics, tags
incl. LeRobot, configs.data_files) and a body with counts, tasks, scenes, features, loading
instructions and the VAL citation.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from val_lerobot.constants import (
    ACTION,
    ACTION_SCALE,
    CONTROL_HZ,
    DONE,
    OBS_ENV_STATE,
    OBS_STATE,
    REWARD,
    SCENE_SEED,
    SCENE_SPLIT,
    SPLIT_IDS,
)
from val_lerobot.errors import UserError

CARD_TEMPLATE = Path(__file__).resolve().parents[2] / "dataset_cards" / "val_dataset_card.md.j2"
"""The card template in the source tree (dataset_cards/ at the repository root)."""
DATA_FILES_GLOB = "data/*/*.parquet"
"""The `configs.data_files` pattern of LeRobot v3.0 cards (what the Hub's viewer reads)."""
DEFAULT_LICENSE = None
"""No default licence: whoever pushes or renders a card chooses one (`license=`), and the card shows it."""
LICENSE_EXAMPLES = "apache-2.0, mit, cc-by-4.0, cc-by-sa-4.0, cc0-1.0, other"
COLLECT_MANIFEST = "meta/val_collect.json"
"""Written by val-collect (datasets/collect.py): its options, among them the scripted policy."""
RECORD_MANIFEST = "meta/val_record.json"
"""Written by val-record: the teleoperator type the episodes were recorded with."""
SCRIPTED_TELEOPS = ("val_scripted",)
"""Teleoperator types that are programs, not a person at a device."""
PAPER_URL = "https://arxiv.org/abs/2106.00671"
PROJECT_URL = "https://sites.google.com/view/val-rl"
"""The VAL paper and its project page (videos, the authors' real-robot data)."""
LEROBOT_URL = "https://github.com/huggingface/lerobot"
TEMP_SUFFIXES = (".tmp", ".incomplete")
"""Names of files still being written (val_lerobot's dataset writer, huggingface_hub downloads)."""
TASK_INDEX = "task_index"
"""LeRobot's per-frame task index column (a LeRobot name, not one of ours)."""


@dataclass
class FeatureSummary:
    key: str
    dtype: str
    shape: list[int]
    names: Any

    @property
    def shape_text(self) -> str:
        return "(" + ", ".join(str(d) for d in self.shape) + ("," if len(self.shape) == 1 else "") + ")"

    @property
    def names_text(self) -> str:
        if isinstance(self.names, dict):
            self_names = [f"{k}: {', '.join(map(str, v))}" for k, v in self.names.items()]
            return "; ".join(self_names)
        if isinstance(self.names, (list, tuple)):
            return ", ".join(str(n) for n in self.names)
        return ""


@dataclass
class TaskSummary:
    task: str
    episodes: int
    frames: int


@dataclass
class SplitSummary:
    name: str
    """Split name (train, heldout) or `code <n>` for a code not in SPLIT_IDS."""
    episodes: int
    seeds: list[int]
    """Sorted distinct scene seeds of this split's episodes."""

    @property
    def n_seeds(self) -> int:
        return len(self.seeds)

    @property
    def ranges(self) -> list[tuple[int, int]]:
        return seed_ranges(self.seeds)

    @property
    def ranges_text(self) -> str:
        return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in self.ranges)


@dataclass
class DatasetSummary:
    """What `val-dataset info` prints and what the card shows."""

    repo_id: str
    codebase_version: str
    robot_type: str | None
    fps: int
    total_episodes: int
    total_frames: int
    features: list[FeatureSummary]
    tasks: list[TaskSummary]
    scene_splits: list[SplitSummary] = field(default_factory=list)
    """Empty when the dataset has no SCENE_SEED feature."""
    files_bytes: int | None = None
    """Total size of the files on disk (None for a remote summary made from meta/ only)."""
    frames_per_task_exact: bool = True
    """False when frames per task were inferred from episode metadata (data not present)."""
    collector: dict[str, Any] | None = None
    """What the collecting tool recorded about itself (meta/val_collect.json or meta/val_record.json); None:
    the dataset does not say (e.g. recorded by lerobot-record)."""

    def as_dict(self) -> dict[str, Any]:
        return {
            "repo_id": self.repo_id, "codebase_version": self.codebase_version,
            "robot_type": self.robot_type, "fps": self.fps, "total_episodes": self.total_episodes,
            "total_frames": self.total_frames,
            "features": {f.key: {"dtype": f.dtype, "shape": f.shape, "names": f.names} for f in self.features},
            "tasks": [{"task": t.task, "episodes": t.episodes, "frames": t.frames} for t in self.tasks],
            "scene_splits": [{"split": s.name, "episodes": s.episodes, "n_seeds": s.n_seeds,
                              "seed_ranges": [list(r) for r in s.ranges]} for s in self.scene_splits],
            "files_bytes": self.files_bytes, "collected_by": collected_by(self),
        }

    def text(self) -> str:
        """A human-readable multi-line summary."""
        lines = [
            f"dataset      {self.repo_id}  (LeRobotDataset {self.codebase_version})",
            f"robot type   {self.robot_type or 'unknown'}",
            f"fps          {self.fps}",
            f"episodes     {self.total_episodes}",
            f"frames       {self.total_frames}",
        ]
        if self.files_bytes is not None:
            lines.append(f"size         {self.files_bytes / 1e6:.2f} MB")
        lines.append(f"tasks        {len(self.tasks)}")
        for t in self.tasks:
            approx = "" if self.frames_per_task_exact else " (from episode metadata)"
            lines.append(f"  {t.task!r}: {plural(t.episodes, 'episode')}, {plural(t.frames, 'frame')}{approx}")
        if self.scene_splits:
            lines.append("scenes")
            for s in self.scene_splits:
                lines.append(f"  {s.name}: {plural(s.episodes, 'episode')}, {plural(s.n_seeds, 'seed')} ({s.ranges_text})")
        else:
            lines.append(f"scenes       no {SCENE_SEED} feature")
        lines.append("features")
        for f in self.features:
            lines.append(f"  {f.key}: {f.dtype} {f.shape_text}")
        return "\n".join(lines)


def plural(n: int, word: str) -> str:
    """`plural(1, "episode")` -> "1 episode"; `plural(2, "episode")` -> "2 episodes"."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def seed_ranges(seeds: list[int]) -> list[tuple[int, int]]:
    """Sorted integers -> maximal runs of consecutive values: [1,2,3,7] -> [(1,3),(7,7)]."""
    out: list[tuple[int, int]] = []
    for s in sorted(set(int(x) for x in seeds)):
        if out and s == out[-1][1] + 1:
            out[-1] = (out[-1][0], s)
        else:
            out.append((s, s))
    return out


def _scalar(v: Any) -> Any:
    while isinstance(v, (list, tuple)) and len(v) == 1:
        v = v[0]
    return v.as_py() if hasattr(v, "as_py") else v


def summarize_dataset(root: str | Path, repo_id: str | None = None) -> DatasetSummary:
    """Summarize the LeRobotDataset v3.0 in `root` (a full dataset or just its meta/ folder)."""
    import pyarrow.parquet as pq

    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not info_path.is_file():
        raise UserError(f"{root} is not a LeRobot dataset: {info_path} is missing")
    try:
        info = json.loads(info_path.read_text())
    except json.JSONDecodeError as e:
        raise UserError(f"{info_path} is not valid JSON: {e}") from e
    for key in ("codebase_version", "fps", "total_episodes", "total_frames", "features"):
        if key not in info:
            raise UserError(f"{info_path} has no '{key}': not a LeRobotDataset v3.0 info file")

    features = [FeatureSummary(k, v.get("dtype", "?"), list(v.get("shape", [])), v.get("names"))
                for k, v in info["features"].items()]

    # Tasks: meta/tasks.parquet has the task string as its (pandas) index and a task_index column.
    tasks_path = root / "meta" / "tasks.parquet"
    task_names: dict[int, str] = {}
    if tasks_path.is_file():
        df = pq.read_table(tasks_path).to_pandas()
        task_names = {int(i): str(t) for t, i in zip(df.index, df[TASK_INDEX])}

    # Episodes: meta/episodes/chunk-*/file-*.parquet, one row per episode.
    ep_files = sorted((root / "meta" / "episodes").glob("*/*.parquet"))
    if not ep_files:
        raise UserError(f"{root / 'meta' / 'episodes'} has no episode metadata: was the dataset finalized?")
    wanted = ["episode_index", "tasks", "length"]
    seed_cols = [f"stats/{SCENE_SEED}/min", f"stats/{SCENE_SEED}/max", f"stats/{SCENE_SPLIT}/min",
                 f"stats/{SCENE_SPLIT}/max"]
    episodes: list[dict] = []
    for path in ep_files:
        table = pq.read_table(path)
        cols = [c for c in wanted + seed_cols if c in table.column_names]
        episodes += table.select(cols).to_pylist()
    episodes.sort(key=lambda e: e["episode_index"])

    # Frames and episodes per task.
    ep_count: dict[str, int] = {}
    frame_count: dict[str, int] = {}
    for ep in episodes:
        for t in ep.get("tasks") or []:
            ep_count[t] = ep_count.get(t, 0) + 1
            frame_count[t] = frame_count.get(t, 0) + int(ep["length"]) // max(1, len(ep["tasks"]))
    data_files = sorted((root / "data").glob("*/*.parquet"))
    exact = all(len(ep.get("tasks") or []) <= 1 for ep in episodes)
    if data_files and task_names:
        frame_count = {}
        for path in data_files:
            col = pq.read_table(path, columns=[TASK_INDEX]).column(TASK_INDEX).to_pylist()
            for idx in col:
                name = task_names.get(int(_scalar(idx)), f"task {int(_scalar(idx))}")
                frame_count[name] = frame_count.get(name, 0) + 1
        exact = True
    order = list(task_names.values()) + [t for t in ep_count if t not in task_names.values()]
    tasks = [TaskSummary(t, ep_count.get(t, 0), frame_count.get(t, 0)) for t in order]

    # Scene seeds and splits per episode, from the per-episode feature statistics.
    splits: list[SplitSummary] = []
    if SCENE_SEED in info["features"] and episodes and f"stats/{SCENE_SEED}/min" in episodes[0]:
        code_names = {v: k for k, v in SPLIT_IDS.items()}
        by_split: dict[int, tuple[int, set[int]]] = {}
        for ep in episodes:
            lo, hi = int(_scalar(ep[f"stats/{SCENE_SEED}/min"])), int(_scalar(ep[f"stats/{SCENE_SEED}/max"]))
            code = int(_scalar(ep.get(f"stats/{SCENE_SPLIT}/min", -1))) if SCENE_SPLIT in info["features"] else -1
            n, seeds = by_split.get(code, (0, set()))
            seeds.update({lo, hi})
            by_split[code] = (n + 1, seeds)
        for code in sorted(by_split):
            n, seeds = by_split[code]
            name = code_names.get(code, "unknown" if code == -1 else f"code {code}")
            splits.append(SplitSummary(name, n, sorted(seeds)))

    files_bytes = None
    if data_files:
        files_bytes = sum(p.stat().st_size for p in dataset_files(root))
    collector = None
    for name in (COLLECT_MANIFEST, RECORD_MANIFEST):
        if (root / name).is_file():
            try:
                collector = json.loads((root / name).read_text())
            except json.JSONDecodeError as e:
                raise UserError(f"{root / name} is not valid JSON: {e}") from e
            break
    return DatasetSummary(
        repo_id=repo_id or root.name, codebase_version=str(info["codebase_version"]),
        robot_type=info.get("robot_type"), fps=int(info["fps"]),
        total_episodes=int(info["total_episodes"]), total_frames=int(info["total_frames"]),
        features=features, tasks=tasks, scene_splits=splits, files_bytes=files_bytes,
        frames_per_task_exact=exact, collector=collector,
    )


def dataset_files(root: Path, push_videos: bool = True) -> list[Path]:
    """The files of a dataset folder that belong on the Hub (as LeRobot's push_to_hub selects them).

    Skipped: `images/` (LeRobot's temporary frame folder), `.cache/` (huggingface_hub's download
    metadata), a previous README.md (the card is re-rendered), `videos/` if not push_videos,
    dot-files, and files still being written (`*.tmp`, `*.incomplete`: a writer's or a
    download's temporary names, never read by LeRobot).
    """
    out = []
    for p in sorted(root.rglob("*")):
        if not p.is_file():
            continue
        rel = p.relative_to(root)
        top = rel.parts[0]
        if top in ("images", ".cache") or any(part.startswith(".") for part in rel.parts):
            continue
        if rel.as_posix() == "README.md" or (top == "videos" and not push_videos):
            continue
        if p.name.endswith(TEMP_SUFFIXES):
            continue
        out.append(p)
    return out


def collected_by(s: DatasetSummary) -> str:
    """Who made the episodes, as far as the dataset says: "scripted (...)", "teleoperated (...)" or "unknown"."""
    c = s.collector or {}
    if c.get("tool") == "val-collect":
        policy = (c.get("options") or {}).get("policy", "?")
        return f"scripted (val-collect, policy {policy}, acting on the simulator's ground truth)"
    if c.get("tool") == "val-record":
        teleop = c.get("teleop", "?")
        if teleop in SCRIPTED_TELEOPS:
            return f"scripted (val-record with the {teleop} teleoperator)"
        return f"teleoperated (val-record, a person at the {teleop} teleoperator)"
    return "unknown"


def default_collection_text(s: DatasetSummary) -> str:
    """A 'how it was collected' paragraph from the episode labels and what the collector recorded."""
    by = collected_by(s)
    how = {"scripted": "scripted", "teleoperated": "teleoperated"}.get(by.split(" ", 1)[0])
    play = sum(t.episodes for t in s.tasks if t.task == "play")
    expert = [t for t in s.tasks if t.task.startswith("expert:")]
    other = [t for t in s.tasks if t.task != "play" and not t.task.startswith("expert:")]
    parts = []
    if play:
        kind = how or "scripted or teleoperated (the dataset does not record which)"
        parts.append(f"{plural(play, 'episode')} of {kind} *play* (task label `play`)")
    if expert:
        parts.append(f"{plural(sum(t.episodes for t in expert), 'expert demonstration')} of "
                     + ", ".join(f"`{t.task.split(':', 1)[1]}`" for t in expert))
    if other:
        parts.append(f"{plural(sum(t.episodes for t in other), 'episode')} labelled "
                     + ", ".join(f"`{t.task}`" for t in other))
    robot = f"`{s.robot_type}`" if s.robot_type else "the robot"
    text = (f"Recorded with {robot} at {s.fps} Hz: " + "; ".join(parts) + "." if parts
            else f"Recorded with {robot} at {s.fps} Hz.")
    text += f" Collected by: {by}."
    if s.scene_splits:
        text += (" Each episode ran in a scene built from its seed, stored per frame, so the scene can be"
                 " rebuilt exactly.")
    return text


def render_card(
    summary: DatasetSummary,
    repo_id: str,
    license: str | None = DEFAULT_LICENSE,
    tags: list[str] | None = None,
    collection: str | None = None,
    template: str | Path | None = None,
) -> str:
    """The README.md (dataset card) text for `summary`, pushed as `repo_id`; `license` must be chosen."""
    import jinja2

    if not license or not str(license).strip():
        raise UserError(f"choose the dataset's licence: license=<Hub licence id>, e.g. {LICENSE_EXAMPLES} "
                        "(it is written into the card; there is no default)")
    features = {f.key for f in summary.features}

    path = Path(template) if template is not None else CARD_TEMPLATE
    if not path.is_file():
        raise UserError(f"dataset card template {path} not found (give card.template=PATH)")
    card_tags = ["LeRobot", "val_lerobot"]
    if summary.robot_type:
        card_tags.append(summary.robot_type)
    for t in tags or []:
        if t not in card_tags:
            card_tags.append(t)
    front = {
        "license": license,
        "task_categories": ["robotics"],
        "tags": card_tags,
        "configs": [{"config_name": "default", "data_files": DATA_FILES_GLOB}],
    }
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(path.parent)), undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, autoescape=False)
    split_codes = ", ".join(f"{v} = {k}" for k, v in SPLIT_IDS.items())
    return env.get_template(path.name).render(
        front_matter=yaml.safe_dump(front, sort_keys=False),
        title=repo_id.split("/")[-1],
        repo_id=repo_id,
        s=summary,
        license=license,
        collection=(collection or default_collection_text(summary)).strip(),
        size_mb=f"{(summary.files_bytes or 0) / 1e6:.2f}",
        seed_key=SCENE_SEED,
        split_key=SCENE_SPLIT,
        split_codes=split_codes,
        layout=ours_layout(summary),
        env_state_key=OBS_ENV_STATE if OBS_ENV_STATE in features else None,
        units=feature_units(summary),
        collected_by=collected_by(summary),
        paper_url=PAPER_URL,
        project_url=PROJECT_URL,
        lerobot_url=LEROBOT_URL,
    )


def ours_layout(s: DatasetSummary) -> bool:
    """Episodes written by val_lerobot's own writer (val-collect, val-record, online experience): T+1 frames."""
    return (s.collector or {}).get("tool") in ("val-collect", "val-record") or any(
        f.key == DONE for f in s.features)


def feature_units(s: DatasetSummary) -> list[tuple[str, str]]:
    """(feature, units and meaning) for the features val_lerobot writes; others are left out."""
    known = {
        OBS_STATE: "end-effector x, y, z in metres (world frame), gripper opening in [0, 1] (1 = open)",
        ACTION: (f"dx, dy, dz in [-1, 1], each x {ACTION_SCALE} m of end-effector motion per step "
                 f"({CONTROL_HZ} Hz); gripper in [-1, 1] (-1 fully open, +1 fully closed)"),
        OBS_ENV_STATE: "simulator ground truth: positions in metres, angles in radians, flags 0/1, quaternions",
        REWARD: "reward of the step's action (0 where the collector has no task)",
        DONE: "true on the episode's last frame",
        SCENE_SEED: "integer seed that rebuilds the episode's scene",
        SCENE_SPLIT: "split of that seed (" + ", ".join(f"{v} = {k}" for k, v in SPLIT_IDS.items()) + ")",
    }
    out = [(f.key, known[f.key]) for f in s.features if f.key in known]
    out += [(f.key, "RGB camera frame, uint8, height x width x channel") for f in s.features
            if f.key.startswith("observation.images.") and f.dtype in ("image", "video")]
    return out
