"""A recording session: episodes from a Robot driven by a Teleoperator into a LeRobotDataset v3.0.

Each episode is held in memory while it runs and committed atomically when it ends
(datasets/writer.py, the writer val-collect uses): a process killed mid-episode loses that
episode only, and the folder keeps opening with LeRobot's loader. Ctrl-C (or SIGTERM)
discards the episode in progress and leaves every finished one on disk.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from val_lerobot.constants import ACTION, OBS_ENV_STATE, OBS_STATE, SCENE_SEED, SPLIT_IDS
from val_lerobot.datasets.open import local_repo_id
from val_lerobot.errors import UserError
from val_lerobot.record.config import RecordConfig
from val_lerobot.record.controls import EpisodeControls
from val_lerobot.envs.devices import make_devices
from val_lerobot.record.goals import save_goal
from val_lerobot.robots.scheduler import RateScheduler
from val_lerobot.record.schema import IMAGES_PREFIX, FrameSchema
from val_lerobot.record.view import LiveView
from val_lerobot.teleoperators.events import EpisodeEvent

log = logging.getLogger(__name__)

EXIT_INTERRUPTED = 130
"""Exit status after Ctrl-C / SIGTERM (128 + SIGINT), as shells report it."""
DEFAULT_TASK = "teleop"
MAX_SCENES_SKIPPED = 1000
"""Consecutive scene seeds tried for one episode before giving up (a task no scene affords)."""


@dataclass
class RecordSummary:
    """What a session did."""

    root: Path
    episodes: list[int] = field(default_factory=list)
    """Indices of the episodes committed by this recording."""
    scene_seeds: list[int] = field(default_factory=list)
    rerecorded: int = 0
    discarded_frames: int = 0
    """Frames of an episode in progress that was interrupted or re-recorded."""
    ended_by: str = "done"
    """"done", "stop" (the stop key) or "interrupted" (Ctrl-C / SIGTERM)."""
    total_episodes: int = 0
    timing: list[dict[str, float]] = field(default_factory=list)
    """Per committed episode: the scheduler's rate and jitter statistics."""
    commit_s: list[float] = field(default_factory=list)
    """Per committed episode: seconds to encode and commit it (between episodes)."""
    rrd_path: Path | None = None
    goal_files: list[Path] = field(default_factory=list)


class _Interrupt(Exception):
    """SIGINT/SIGTERM arrived; raised at a safe point of the loop."""


class _Signals:
    """Turn SIGINT/SIGTERM into a flag checked once per control tick (never mid-commit)."""

    def __init__(self) -> None:
        self.requested = False
        self._old: dict[int, Any] = {}

    def __enter__(self) -> "_Signals":
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handle)
            except ValueError:  # not the main thread: leave signals alone
                pass
        return self

    def _handle(self, signum, frame) -> None:
        if self.requested:  # a second Ctrl-C: the loop may be stuck in a device call; stop right here
            raise KeyboardInterrupt
        self.requested = True

    def check(self) -> None:
        if self.requested:
            raise _Interrupt

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)


class _RealtimePriority:
    """SCHED_FIFO for the calling thread while recording (restored after); a warning if not allowed."""

    PRIORITY = 10
    """Low among real-time priorities (1-99): above every normal process, below kernel threads."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and hasattr(os, "sched_setscheduler")
        self._old = None

    def __enter__(self) -> "_RealtimePriority":
        if self.enabled:
            try:
                self._old = (os.sched_getscheduler(0), os.sched_getparam(0))
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(self.PRIORITY))
                log.info("control loop runs under SCHED_FIFO priority %d", self.PRIORITY)
            except (PermissionError, OSError) as e:
                self._old = None
                log.warning("realtime=true: cannot switch to the real-time scheduler (%s); recording at normal priority", e)
        return self

    def __exit__(self, *exc) -> None:
        if self._old is not None:
            os.sched_setscheduler(0, self._old[0], self._old[1])


# --------------------------------------------------------------------------- dataset checks


def _comparable(features: dict[str, dict]) -> dict[str, dict]:
    from lerobot.datasets.utils import DEFAULT_FEATURES

    out = {}
    for key, ft in features.items():
        if key in DEFAULT_FEATURES:
            continue
        out[key] = {"dtype": ft["dtype"], "shape": list(ft["shape"]), "names": ft.get("names")}
    return out


def check_resume_compatible(info: dict, root: Path, schema: FrameSchema, fps: int, robot_type: str) -> None:
    """UserError naming the first difference between an existing dataset and this recording."""
    if info.get("fps") != fps:
        raise UserError(f"cannot resume {root}: it was recorded at fps={info.get('fps')}, this recording uses dataset.fps={fps}")
    if info.get("robot_type") != robot_type:
        raise UserError(f"cannot resume {root}: it holds robot type {info.get('robot_type')!r}, this recording records {robot_type!r}")
    have, want = _comparable(info["features"]), _comparable(schema.features)
    for key in sorted(set(have) | set(want)):
        if key not in want:
            raise UserError(f"cannot resume {root}: it has feature '{key}' that this robot does not record")
        if key not in have:
            raise UserError(f"cannot resume {root}: this recording records feature '{key}' that the dataset lacks")
        if have[key] != want[key]:
            raise UserError(f"cannot resume {root}: feature '{key}' is {have[key]} in the dataset but {want[key]} now")


def check_action_features(robot, teleop) -> None:
    """The teleoperator's action keys must be the robot's (no processor maps between them here)."""
    try:
        produced, expected = set(teleop.action_features), set(robot.action_features)
    except Exception as e:  # noqa: BLE001 - some LeRobot teleoperators cannot describe their actions
        log.warning("cannot compare the action features of %s and %s (%s)", teleop.name, robot.name, e)
        return
    if produced != expected:
        raise UserError(
            f"teleoperator {teleop.name!r} produces actions {sorted(produced)} but robot {robot.name!r} expects "
            f"{sorted(expected)}; choose a teleoperator made for this robot (val_* teleoperators drive "
            "end-effector robots such as val_sim_sawyer)"
        )


def _is_empty_dir(path: Path) -> bool:
    return path.is_dir() and not any(path.iterdir())


def prepare_dataset(cfg: RecordConfig, schema: FrameSchema, robot_type: str):
    """Check the dataset folder against the session; returns a function that opens the writer."""
    from val_lerobot.datasets.writer import DatasetWriter

    root = Path(cfg.dataset.root)
    info_path = root / "meta" / "info.json"
    if cfg.resume and root.exists() and not _is_empty_dir(root):
        if not info_path.is_file():
            raise UserError(f"cannot resume {root}: {info_path} is missing (not a LeRobot dataset)")
        try:
            info = json.loads(info_path.read_text())
        except json.JSONDecodeError as e:
            raise UserError(f"cannot resume {root}: {info_path} is not valid JSON ({e})") from e
        check_resume_compatible(info, root, schema, cfg.dataset.fps, robot_type)
        return lambda: DatasetWriter.open(root)
    if root.exists() and not _is_empty_dir(root):
        raise UserError(f"dataset folder {root} already exists; pass resume=true to append to it, or choose another dataset.root")

    def create():
        if _is_empty_dir(root):  # left by a session killed before its first episode was committed
            root.rmdir()
        return DatasetWriter.create(root, schema.features, cfg.dataset.fps, robot_type=robot_type)

    return create


# --------------------------------------------------------------------------- the session


def _task_of(cfg: RecordConfig, teleop) -> str:
    if cfg.dataset.task:
        return cfg.dataset.task
    return getattr(teleop, "task", None) or DEFAULT_TASK


class _EpisodeBuffer:
    def __init__(self) -> None:
        self.columns: dict[str, list] = {}

    def add(self, frame: dict[str, Any]) -> None:
        for key, value in frame.items():
            if key != "task":
                self.columns.setdefault(key, []).append(value)

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()), []))

    def stacked(self) -> dict[str, np.ndarray]:
        return {k: np.stack(v) for k, v in self.columns.items()}


class Recorder:
    """Runs the episodes of one session with connected devices and an open dataset writer."""

    def __init__(self, cfg: RecordConfig, robot, teleop, schema: FrameSchema, writer, controls, view, signals) -> None:
        self.cfg, self.robot, self.teleop, self.schema = cfg, robot, teleop, schema
        self.writer, self.controls, self.view, self.signals = writer, controls, view, signals
        self.task = _task_of(cfg, teleop)
        self.fps = cfg.dataset.fps
        self.image_keys = [k for k, ft in schema.features.items() if ft["dtype"] in ("image", "video")]
        self.vector_keys = [k for k in (ACTION, OBS_STATE) if k in schema.features]

    def _note_collector(self) -> None:
        """Write what made the episodes (the teleoperator type) beside the dataset's metadata, once the
        dataset exists: the dataset card says from it whether they were scripted or teleoperated."""
        from val_lerobot.datasets.card import RECORD_MANIFEST
        from val_lerobot.datasets.writer import write_json_atomic

        path = Path(self.cfg.dataset.root) / RECORD_MANIFEST
        if not path.is_file() and path.parent.is_dir():
            write_json_atomic(path, {"tool": "val-record", "teleop": self.cfg.teleop.type})

    def first_scene_seed(self) -> int:
        """scene.seed if given; else after the highest seed already in the dataset; else robot.scene_seed."""
        if self.cfg.scene.seed is not None:
            return self.cfg.scene.seed
        stats = self.writer.stats or {}
        if self.writer.num_episodes > 0 and SCENE_SEED in stats:
            return int(np.max(stats[SCENE_SEED]["max"])) + 1
        return int(self.robot.config.scene_seed)

    def start_scene(self, seed: int) -> int:
        """Reset the sim robot to `seed`, or to the next seed whose scene the teleoperator can drive in
        (a task expert needs its task to be possible there); returns the seed used."""
        supports = getattr(self.teleop, "supports_scene", None)
        for _ in range(MAX_SCENES_SKIPPED):
            info = self.robot.start_episode(seed)
            if supports is None or supports(info):
                return seed
            if not self.cfg.scene.new_per_episode:
                raise UserError(
                    f"teleoperator {self.teleop.name!r} cannot act in scene {seed} (possible tasks there: "
                    f"{', '.join(info.get('tasks', [])) or 'none'}); choose another scene.seed"
                )
            log.info("scene %d does not afford %s; trying scene %d", seed, getattr(self.teleop, "task", "it"), seed + 1)
            seed += 1
        raise UserError(f"no scene in {MAX_SCENES_SKIPPED} seeds up to {seed} suits teleoperator {self.teleop.name!r}")

    def _step(self, buffer: _EpisodeBuffer | None, frame_index: int, episode: int, stats=None) -> set[EpisodeEvent]:
        obs = self.robot.get_observation()
        sent = self.robot.send_action(self.teleop.get_action())
        if buffer is not None:
            t0 = time.perf_counter()
            frame = self.schema.frame(self.robot, obs, self.schema.action_of(sent), self.task, done=False)
            buffer.add(frame)
            t1 = time.perf_counter()
            self.view.log(episode, frame_index, self.fps, frame, self.image_keys, self.vector_keys)
            if stats is not None:
                stats.write_s.append(t1 - t0)
                stats.view_s.append(time.perf_counter() - t1)
        return self.controls.poll()

    def run_episode(self, seed: int | None):
        """Record one episode in scene `seed` (sim) or the next one that suits the teleoperator:
        (frames, scheduler stats, ending event or None, scene seed used, final frame)."""
        episode = self.writer.num_episodes
        if self.schema.sim:
            seed = self.start_scene(seed)
        if hasattr(self.teleop, "start_episode"):
            self.teleop.start_episode()
        self.controls.poll()  # drop events typed before the episode started
        n_steps = max(1, int(round(self.cfg.dataset.episode_time_s * self.fps)))
        buffer = _EpisodeBuffer()
        sched = RateScheduler(self.fps)
        ending: EpisodeEvent | None = None
        bar = self._progress(episode, seed, n_steps)
        try:
            for t in range(n_steps):
                sched.wait()
                self.signals.check()
                events = self._step(buffer, t, episode, sched.stats)
                sched.done()
                if bar is not None:
                    bar.update(1)
                for ev in (EpisodeEvent.RERECORD, EpisodeEvent.STOP, EpisodeEvent.END_EPISODE):
                    if ev in events:
                        ending = ev
                        break
                if ending is not None:
                    break
            # The final observation o_T, with a zero placeholder action (never executed).
            sched.wait()
            obs = self.robot.get_observation()
            final = self.schema.frame(self.robot, obs, self.schema.zero_action(), self.task, done=True)
            buffer.add(final)
            self.view.log(episode, len(buffer) - 1, self.fps, final, self.image_keys, self.vector_keys)
        finally:
            if bar is not None:
                bar.close()
        return buffer, sched.stats, ending, seed, final

    def _progress(self, episode: int, seed: int | None, n_steps: int):
        if not self.cfg.progress:
            return None
        from tqdm import tqdm

        scene = f" scene {seed}" if seed is not None else ""
        return tqdm(total=n_steps, desc=f"episode {episode}{scene}", unit="step", leave=True, dynamic_ncols=True)

    def reset_period(self) -> set[EpisodeEvent]:
        """Teleoperate without recording for reset_time_s (a real scene is reset by hand)."""
        seconds = self.cfg.dataset.reset_time_s
        if seconds <= 0:
            return set()
        log.info("reset: %.1f s without recording (end it early with the episode key)", seconds)
        sched = RateScheduler(self.fps)
        for _ in range(int(round(seconds * self.fps))):
            sched.wait()
            self.signals.check()
            events = self._step(None, 0, -1)
            if events & {EpisodeEvent.STOP, EpisodeEvent.END_EPISODE}:
                return events
        return set()

    def commit(self, buffer: _EpisodeBuffer, seed: int | None, final: dict, summary: RecordSummary) -> int:
        from val_lerobot.datasets.writer import pack_episode

        t0 = time.perf_counter()
        packed = pack_episode(buffer.stacked(), self.schema.features, self.task, self.fps)
        index = self.writer.append(packed)
        self._note_collector()
        summary.commit_s.append(time.perf_counter() - t0)
        if self.cfg.goal_image:
            images = {k.removeprefix(IMAGES_PREFIX): final[k] for k in self.image_keys}
            record: dict[str, Any] = {"task": self.task, "frame_index": len(buffer) - 1}
            if OBS_STATE in final:
                record["state"] = dict(zip(self.schema.state_names, map(float, final[OBS_STATE])))
            if self.schema.sim:
                split = self.robot.scene_split
                record.update(scene_seed=seed, scene_split=split, split_id=SPLIT_IDS[split])
                record["environment_state"] = dict(
                    zip(self.robot.environment_state_names, map(float, final[OBS_ENV_STATE]))
                )
            summary.goal_files += save_goal(self.cfg.dataset.root, index, images, record)
        return index

    def run(self, summary: RecordSummary) -> None:
        seed = self.first_scene_seed() if self.schema.sim else None
        while len(summary.episodes) < self.cfg.dataset.num_episodes:
            buffer, stats, ending, seed, final = self.run_episode(seed)
            if ending is EpisodeEvent.RERECORD:
                summary.rerecorded += 1
                summary.discarded_frames += len(buffer)
                log.info("re-recording episode %d (%d frames discarded)", self.writer.num_episodes, len(buffer))
                continue  # the same scene again
            index = self.commit(buffer, seed, final, summary)
            summary.episodes.append(index)
            summary.timing.append(stats.summary())
            if seed is not None:
                summary.scene_seeds.append(seed)
                if self.cfg.scene.new_per_episode:
                    seed += 1
            if ending is EpisodeEvent.STOP:
                summary.ended_by = "stop"
                return
            if len(summary.episodes) < self.cfg.dataset.num_episodes:
                if EpisodeEvent.STOP in self.reset_period():
                    summary.ended_by = "stop"
                    return


def record(cfg: RecordConfig, robot_options: dict[str, str] | None = None, teleop_options: dict[str, str] | None = None) -> RecordSummary:
    """Record `cfg.dataset.num_episodes` episodes; see the module docstring for crash behaviour."""
    robot, teleop = make_devices(cfg.robot.type, dict(robot_options or {}), cfg.teleop.type, dict(teleop_options or {}))
    check_action_features(robot, teleop)
    schema = FrameSchema(robot, video=cfg.dataset.video)
    from val_lerobot.datasets.lock import dataset_lock

    with dataset_lock(Path(cfg.dataset.root), "val-record"):  # one writer per dataset
        return _record_locked(cfg, robot, teleop, schema)


def _record_locked(cfg: RecordConfig, robot: Any, teleop: Any, schema: FrameSchema) -> RecordSummary:
    open_writer = prepare_dataset(cfg, schema, robot.name)  # every check before anything is written
    root = Path(cfg.dataset.root)
    fresh = not root.exists()
    summary = RecordSummary(root=root)
    controls = EpisodeControls(teleop, cfg.keys)
    view = None
    with _Signals() as signals, _RealtimePriority(cfg.realtime):
        try:
            robot.connect()
            if schema.sim and hasattr(teleop, "attach"):
                teleop.attach(robot)
            teleop.connect()
            writer = open_writer()
            rrd = cfg.view.path or root.parent / f"{root.name}.rrd"
            view = LiveView(cfg.view.mode, rrd)
            summary.rrd_path = view.rrd_path
            controls.open()
            log.info("recording into %s (open it as %s); %s", root, local_repo_id(root), controls.help)
            Recorder(cfg, robot, teleop, schema, writer, controls, view, signals).run(summary)
        except (_Interrupt, KeyboardInterrupt):  # committed episodes are safe: commits are atomic
            summary.ended_by = "interrupted"
            log.warning("interrupted: the episode in progress was discarded; finished episodes are saved")
        finally:
            controls.close()
            if view is not None:
                view.close()
            if teleop.is_connected:
                teleop.disconnect()
            if robot.is_connected:
                robot.disconnect()
            if fresh and _is_empty_dir(root):  # nothing was committed: leave no empty dataset folder behind
                root.rmdir()
                if summary.rrd_path is not None and summary.rrd_path.is_file():
                    summary.rrd_path.unlink()
                    summary.rrd_path = None
    if (root / "meta" / "info.json").is_file():
        summary.total_episodes = int(json.loads((root / "meta" / "info.json").read_text())["total_episodes"])
    return summary
