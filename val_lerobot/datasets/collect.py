"""Generate scripted trajectories in parallel workers into a LeRobotDataset v3.0 (`val-collect`).

One scene per episode: episode i runs in scene seed `seed_start + i` (policies that skip scenes,
e.g. an expert whose task a scene does not afford, take the next seeds in order). Each worker
process owns one env (and so one renderer) and turns finished episodes into encoded frames; the
parent is the only writer and commits episodes in seed order, so the same command always writes
the same dataset. Every committed episode survives Ctrl-C or SIGKILL (see writer.py), and
rerunning the command resumes after the last committed episode.
"""

from __future__ import annotations

import json
import logging
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from val_lerobot.constants import GYM_ENV_ID, IMAGE_SIZE
from val_lerobot.errors import ArgsError, UserError

log = logging.getLogger(__name__)

MANIFEST = "meta/val_collect.json"
"""Options a dataset was collected with; a rerun resumes only when they match."""
ROBOT_TYPE = "val_sim_sawyer"
"""info.json robot_type: the name of the simulated Sawyer robot plugin (robots/sim_sawyer), as val-record writes."""
RESUME_KEYS = ("env_id", "split", "seed_start", "policy", "noise", "seed", "max_steps", "image_size", "video")
"""Options that define the content of a dataset (num_episodes may grow; workers do not matter)."""


@dataclass
class CollectConfig:
    """Options of val-collect."""

    num_episodes: int = 100
    """Number of episodes the dataset should hold when done."""
    split: Literal["train", "heldout"] = "train"
    """Scene-seed split the scenes come from (sim/splits.py)."""
    seed_start: int | None = None
    """First scene seed; default: the first seed of the split. Episode i uses seed seed_start + i."""
    policy: str = "play"
    """Behaviour: 'play' (scripted play), 'expert:<task>' (scripted expert; scenes that do not afford the task are skipped) or 'random' (smoothed random actions)."""
    noise: float | None = None
    """Action noise of the play/expert policy; none = the policy's default."""
    seed: int = 0
    """Base seed of the policies' randomness; the policy of each episode is seeded from (seed, scene seed)."""
    max_steps: int = 75
    """Control steps per episode at most (T steps give T + 1 frames); the play policy draws its own length in 50..75 within this cap."""
    repo_id: str = "local/val_play"
    """Dataset repo id (as LeRobotDataset(repo_id, root=...) takes it)."""
    root: Path | None = None
    """Dataset folder; default: $HF_LEROBOT_HOME/<repo_id> (LeRobot's default location)."""
    workers: int = 2
    """Worker processes; each owns one env and renderer. The parent process only writes."""
    image_size: int = IMAGE_SIZE
    """Camera image height and width in pixels."""
    video: bool = False
    """Store frames as mp4 video (lossy, needs pyav to decode) instead of lossless PNG images."""
    overwrite: bool = False
    """Delete an existing dataset at root collected with other options and start again (only a folder val-collect made, holding its meta/val_collect.json; never ~, the working directory or a folder holding them)."""
    commit_every_s: float = 0.0
    """0 (default): commit every episode the moment it arrives, so a SIGKILL loses no finished episode (~20 ms of writer CPU each). > 0: group commits at most this often (seconds) for throughput; a SIGKILL then loses the episodes finished within that window (never a committed one; Ctrl-C loses none)."""
    env_id: str = GYM_ENV_ID
    """Gymnasium id of the env (any env following the sim contract)."""

    def __post_init__(self) -> None:
        if self.num_episodes < 1:
            raise ArgsError(f"num_episodes must be >= 1, got {self.num_episodes}")
        if self.workers < 1:
            raise ArgsError(f"workers must be >= 1, got {self.workers}")
        if self.max_steps < 1:
            raise ArgsError(f"max_steps must be >= 1, got {self.max_steps}")
        if self.image_size < 8 or self.image_size > 1024:
            raise ArgsError(f"image_size must be in 8..1024, got {self.image_size}")
        if self.video and self.image_size % 2:
            raise ArgsError(f"video=true needs an even image_size (yuv420p video), got {self.image_size}")
        if not (0.0 <= self.commit_every_s <= 3600.0):
            raise ArgsError(f"commit_every_s must be in [0, 3600], got {self.commit_every_s}")
        if self.noise is not None and not (0.0 <= self.noise <= 10.0):
            raise ArgsError(f"noise must be in [0, 10], got {self.noise}")
        if "/" not in self.repo_id or self.repo_id.startswith("/") or self.repo_id.endswith("/"):
            raise ArgsError(f"repo_id must look like 'namespace/name', got {self.repo_id!r}")
        check_policy_name(self.policy)


@dataclass
class CollectResult:
    """What a collection run did."""

    root: Path
    num_episodes: int
    """Episodes in the dataset now."""
    new_episodes: int
    """Episodes this run added."""
    num_frames: int
    seconds: float
    """Wall time from starting the workers to the last commit."""
    new_frames: int = 0
    """Frames this run added."""
    loop_seconds: float = 0.0
    """Wall time from workers ready (and the writer open) to the last commit."""
    worker_cpu_seconds: float = 0.0
    """CPU time the workers spent on the added episodes."""
    parent_cpu_seconds: float = 0.0
    """CPU time of this (writing) process from workers ready to the last commit."""


# --------------------------------------------------------------------------- options


def check_policy_name(name: str) -> None:
    """ArgsError unless `name` is play, random or expert:<known task>."""
    if name in ("play", "random"):
        return
    if name.startswith("expert:"):
        task = name.split(":", 1)[1]
        try:
            from val_lerobot.sim.tasks import TASKS
        except ImportError:  # tasks not importable: the worker will report a bad task name
            return
        if task not in TASKS:
            raise ArgsError(f"invalid value {name!r} for 'policy': unknown task {task!r}; tasks are {', '.join(TASKS)}")
        return
    raise ArgsError(f"invalid value {name!r} for 'policy': accepted values are play, random, expert:<task>")


def episode_label(policy: str) -> str:
    """The per-episode label stored as LeRobot's task string."""
    return policy


def split_range(split: str) -> range:
    from val_lerobot.sim.splits import HELDOUT_SEEDS, TRAIN_SEEDS

    return {"train": TRAIN_SEEDS, "heldout": HELDOUT_SEEDS}[split]


def resolve_seed_start(cfg: CollectConfig) -> int:
    """The first scene seed; ArgsError if the seeds of the episodes leave the split."""
    seeds = split_range(cfg.split)
    start = seeds.start if cfg.seed_start is None else cfg.seed_start
    last = start + cfg.num_episodes - 1
    if start not in seeds or last not in seeds:
        raise ArgsError(
            f"scene seeds {start}..{last} are outside split '{cfg.split}' "
            f"(seeds {seeds.start}..{seeds.stop - 1}); change seed_start or num_episodes"
        )
    return start


def default_root(repo_id: str) -> Path:
    from lerobot.utils.constants import HF_LEROBOT_HOME

    return Path(HF_LEROBOT_HOME) / repo_id


def manifest_of(cfg: CollectConfig, seed_start: int) -> dict[str, Any]:
    opts = {k: getattr(cfg, k) for k in RESUME_KEYS}
    opts["seed_start"] = seed_start
    from val_lerobot.datasets.scene_version import VERSION_KEY
    from val_lerobot.sim.scene import SCENE_VERSION

    opts[VERSION_KEY] = SCENE_VERSION  # a dataset of another scene version is never resumed into
    return {"tool": "val-collect", "format": 1, "options": opts, "num_episodes": cfg.num_episodes}


# --------------------------------------------------------------------------- policies


class RandomPolicy:
    """Smoothed random actions (an AR(1) process in [-1, 1]); follows the policy protocol."""

    def __init__(self, seed: int, smoothing: float = 0.8):
        self.rng = np.random.default_rng(seed)
        self.smoothing = smoothing
        self.a = np.zeros(4, np.float32)

    def reset(self, obs: dict, info: dict) -> None:
        self.a = self.rng.uniform(-1, 1, 4).astype(np.float32)

    def act(self, obs: dict, info: dict) -> np.ndarray:
        fresh = self.rng.uniform(-1, 1, 4)
        self.a = np.clip(self.smoothing * self.a + (1 - self.smoothing) * fresh, -1, 1).astype(np.float32)
        return self.a


def policy_seed(base: int, scene_seed: int) -> int:
    """Seed of one episode's policy, from the run's base seed and the scene seed."""
    return int(np.random.SeedSequence([base, scene_seed]).generate_state(1)[0])


def make_policy(name: str, env: Any, seed: int, noise: float | None):
    """A policy following the rollout protocol for one episode."""
    kwargs = {} if noise is None else {"noise": noise}
    if name == "random":
        return RandomPolicy(seed)
    if name == "play":
        from val_lerobot.sim.play import PlayPolicy

        return PlayPolicy(env, seed=seed, **kwargs)
    if name.startswith("expert:"):
        from val_lerobot.sim.experts import make_expert

        return make_expert(name.split(":", 1)[1], env, seed, **kwargs)
    raise ArgsError(f"unknown policy {name!r}")


# --------------------------------------------------------------------------- worker side


def env_state_names(env: Any) -> list[str]:
    """Names of the env-state vector: the env's own, else sim/state.py's."""
    names = getattr(env.unwrapped, "env_state_names", None)
    if names is None:
        from val_lerobot.sim.state import ENV_STATE_NAMES

        names = ENV_STATE_NAMES
    return list(names)


def make_env(env_id: str, image_size: int) -> Any:
    """The env of a worker (importing the modules that register our env ids)."""
    import gymnasium as gym

    for module in ("val_lerobot.sim", "val_lerobot.testing.fake_env"):
        if env_id in gym.registry:
            break
        try:
            __import__(module)
        except ImportError:
            pass
    if env_id not in gym.registry:
        raise UserError(f"invalid value {env_id!r} for 'env_id': no gymnasium env is registered under that id")
    return gym.make(env_id, image_size=image_size, disable_env_checker=True)


@dataclass
class _WorkerState:
    cfg: CollectConfig
    env: Any
    features: dict


def _worker_init(cfg: CollectConfig) -> tuple[_WorkerState, dict]:
    from val_lerobot.datasets.features import collect_features

    env = make_env(cfg.env_id, cfg.image_size)
    features = collect_features(cfg.image_size, env_state_names(env), cfg.video)
    return _WorkerState(cfg, env, features), {"features": features}


def _worker_episode(state: _WorkerState, scene_seed: int) -> Any:
    """Run one episode in scene `scene_seed`: a PackedEpisode, or None if the scene is skipped."""
    from val_lerobot.datasets.features import FPS, episode_columns
    from val_lerobot.datasets.writer import pack_episode
    from val_lerobot.rollout import rollout
    from val_lerobot.sim.splits import split_of

    cpu0 = time.process_time()
    cfg, env = state.cfg, state.env
    if cfg.policy.startswith("expert:"):
        _, info = env.reset(options={"scene_seed": scene_seed})
        if cfg.policy.split(":", 1)[1] not in info.get("tasks", []):
            return None
    policy = make_policy(cfg.policy, env, policy_seed(cfg.seed, scene_seed), cfg.noise)
    # The play policy draws its own episode length (50-75 steps); max_steps caps it.
    steps = min(cfg.max_steps, getattr(policy, "episode_length", cfg.max_steps))
    episode = rollout(env, policy, steps, scene_seed)
    cols = episode_columns(episode, split_of(scene_seed), state.features)
    packed = pack_episode(cols, state.features, episode_label(cfg.policy), FPS)
    packed.cpu_seconds = time.process_time() - cpu0
    return packed


# --------------------------------------------------------------------------- the dataset folder


def _read_manifest(root: Path) -> dict | None:
    path = root / MANIFEST
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError:
        return None


def prepare_root(cfg: CollectConfig, root: Path, manifest: dict) -> str:
    """Decide what to do with `root`: 'create', 'resume' or 'done'; UserError if it must be kept."""
    from val_lerobot.datasets.remove import COLLECT_MARKER, remove_tree
    from val_lerobot.datasets.writer import write_json_atomic

    if root.exists() and not root.is_dir():
        raise UserError(f"{root} exists and is not a folder; choose another root")
    if root.exists() and any(root.iterdir()):
        old = _read_manifest(root)
        if cfg.overwrite:  # only a folder val-collect made (its manifest inside), never ~, . or a parent of them
            remove_tree(root, (COLLECT_MARKER,), "overwrite=true")
        elif old is None:
            raise UserError(
                f"{root} already exists and was not written by val-collect; "
                "pass overwrite=true to replace it, or choose another root"
            )
        else:
            diff = [
                f"{k}: {old['options'].get(k)!r} there, {v!r} now"
                for k, v in manifest["options"].items()
                if old["options"].get(k) != v
            ]
            if diff:
                raise UserError(
                    f"dataset at {root} was collected with other options ({'; '.join(diff)}); "
                    "pass overwrite=true to replace it, or choose another root"
                )
            info_path = root / "meta" / "info.json"
            try:
                done = json.loads(info_path.read_text())["total_episodes"] if info_path.is_file() else 0
            except (json.JSONDecodeError, KeyError) as e:
                raise UserError(f"{info_path} is unreadable ({e}); pass overwrite=true to start {root} again") from e
            if done > cfg.num_episodes:
                raise UserError(
                    f"dataset at {root} already holds {done} episodes, more than num_episodes={cfg.num_episodes}; "
                    "pass overwrite=true to replace it, or choose another root"
                )
            if not info_path.is_file():  # killed before its first episode: start the folder again
                remove_tree(root, (COLLECT_MARKER,), "restarting a collection killed before its first episode")
                return "create"
            write_json_atomic(root / MANIFEST, manifest)  # records the (possibly larger) target
            return "done" if done == cfg.num_episodes else "resume"
    if root.exists():
        root.rmdir()
    return "create"


# --------------------------------------------------------------------------- the collection loop


WORKER_PRELOAD = ["numpy", "pyarrow", "PIL.Image", "gymnasium", "val_lerobot.datasets.writer", "val_lerobot.datasets.collect", "val_lerobot.rollout"]
"""Modules the forkserver imports once, so that each worker starts in milliseconds. Workers never
import LeRobot (torch: seconds per process on this CPU); MuJoCo and EGL start in each worker."""


def collect(cfg: CollectConfig, progress: bool = True) -> CollectResult:
    """Collect `cfg.num_episodes` episodes into the dataset at `cfg.root` (create or resume)."""
    check_policy_name(cfg.policy)
    seed_start = resolve_seed_start(cfg)
    root = Path(cfg.root) if cfg.root is not None else default_root(cfg.repo_id)
    manifest = manifest_of(cfg, seed_start)
    from val_lerobot.datasets.lock import dataset_lock

    with dataset_lock(root, "val-collect"):  # one writer per dataset: a second val-collect/val-record stops here
        return _collect_locked(cfg, root, seed_start, manifest, progress)


def _collect_locked(cfg: CollectConfig, root: Path, seed_start: int, manifest: dict, progress: bool) -> CollectResult:
    from tqdm import tqdm

    from val_lerobot.datasets.features import FPS
    from val_lerobot.datasets.workers import EpisodeWorkers, forkserver_context
    from val_lerobot.datasets.writer import DatasetWriter, write_json_atomic

    mode = prepare_root(cfg, root, manifest)
    if mode == "done":
        info = json.loads((root / "meta" / "info.json").read_text())
        log.info("%s already holds all %d episodes; nothing to do", root, info["total_episodes"])
        return CollectResult(root, info["total_episodes"], 0, info["total_frames"], 0.0)

    t0 = time.perf_counter()
    writer = None
    bar = None
    added = added_frames = 0
    workers = EpisodeWorkers(cfg.workers, _worker_init, (cfg,), _worker_episode, forkserver_context(WORKER_PRELOAD))
    old_term = signal.signal(signal.SIGTERM, _stop_on_sigterm) if threading.current_thread() is threading.main_thread() else None
    try:
        import lerobot.datasets.utils  # noqa: F401,I001  (slow import: torch; overlapped with the workers' start)

        features = workers.wait_ready()["features"]
        log.info("ready to collect after %.1f s (imports, worker start)", time.perf_counter() - t0)
        if mode == "create":
            root.parent.mkdir(parents=True, exist_ok=True)
            writer = DatasetWriter.create(root, features, FPS, robot_type=ROBOT_TYPE)
            write_json_atomic(root / MANIFEST, manifest)
        else:
            writer = DatasetWriter.open(root)
            stored = {k: v for k, v in writer.features.items() if k in features}
            if json.loads(json.dumps(stored, default=list)) != json.loads(json.dumps(features, default=list)):
                raise UserError(
                    f"cannot resume {root}: the env's features changed since it was started "
                    "(e.g. the environment-state names); pass overwrite=true to start again"
                )
        next_seed = seed_start if writer.num_episodes == 0 else _last_seed(writer) + 1
        seeds = split_range(cfg.split)
        t_ready = time.perf_counter()
        cpu_ready = time.process_time()
        worker_cpu = 0.0
        bar = tqdm(
            total=cfg.num_episodes, initial=writer.num_episodes, desc=f"val-collect {root.name}",
            unit="ep", disable=not progress, file=sys.stderr,
        )
        depth = 2 * cfg.workers  # tasks in flight: keeps workers busy, bounds memory
        pending: list = []  # finished episodes not committed yet (at most commit_every_s old)
        last_commit = time.perf_counter()
        may_skip = cfg.policy.startswith("expert:")
        while writer.num_episodes < cfg.num_episodes:
            missing = cfg.num_episodes - writer.num_episodes - len(pending)
            wanted = depth if may_skip else min(depth, missing)
            while len(workers.outstanding) < wanted and next_seed in seeds:
                workers.submit(next_seed)
                next_seed += 1
            if not workers.outstanding and not pending:
                raise UserError(
                    f"ran out of scene seeds in split '{cfg.split}' after {writer.num_episodes} episodes "
                    f"(the last seed is {seeds.stop - 1})"
                )
            # Wait for the next episode in order, but not past the commit deadline.
            wait = None if not pending else max(0.0, last_commit + cfg.commit_every_s - time.perf_counter())
            got = workers.next_result(timeout=wait) if workers.outstanding else None
            if got is not None and got[1] is not None:
                pending.append(got[1])
            due = time.perf_counter() - last_commit >= cfg.commit_every_s or not workers.outstanding
            if pending and (due or writer.num_episodes + len(pending) >= cfg.num_episodes):
                stats = _commit(writer, pending, bar)
                added, added_frames, worker_cpu = added + stats[0], added_frames + stats[1], worker_cpu + stats[2]
                last_commit = time.perf_counter()
    except KeyboardInterrupt:
        if writer is not None and pending:  # finished episodes are kept
            with _DeferSignals():
                writer.append_many(pending)
            pending.clear()
        n = writer.num_episodes if writer is not None else 0
        print(
            f"\nval-collect: interrupted; {n} complete episodes are saved in {root}. "
            "Rerun the same command to resume.",
            file=sys.stderr,
        )
        raise
    finally:
        workers.close()
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        if bar is not None:
            bar.close()
    t_end = time.perf_counter()
    return CollectResult(
        root, writer.num_episodes, added, writer.num_frames, t_end - t0, added_frames, t_end - t_ready,
        worker_cpu, time.process_time() - cpu_ready,
    )


class _DeferSignals:
    """Hold SIGINT/SIGTERM back during a commit; `caught` says whether one came meanwhile.

    A commit is a sequence of renames; interrupting it halfway would leave the writer's memory
    ahead of the disk. (SIGKILL cannot be held back; the on-disk protocol covers it.)
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __enter__(self) -> "_DeferSignals":
        self.caught: list[int] = []
        self.old = {}
        if threading.current_thread() is threading.main_thread():
            for sig in self.SIGNALS:
                self.old[sig] = signal.signal(sig, lambda signum, frame: self.caught.append(signum))
        return self

    def __exit__(self, *exc: Any) -> None:
        for sig, handler in self.old.items():
            signal.signal(sig, handler)


def _stop_on_sigterm(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt  # `kill <pid>` stops a collection as cleanly as Ctrl-C


def _commit(writer: Any, pending: list, bar: Any) -> tuple[int, int, float]:
    """Commit finished episodes and empty `pending`; returns (episodes, frames, their worker CPU s).

    Raises KeyboardInterrupt afterwards if Ctrl-C/SIGTERM came during the commit.
    """
    with _DeferSignals() as held:
        writer.append_many(pending)
        done = len(pending), sum(p.length for p in pending), sum(p.cpu_seconds for p in pending)
        # Emptied before the handlers come back: a Ctrl-C landing after this block must not find
        # the committed episodes still pending (the interrupt handler would commit them again).
        pending.clear()
    bar.update(done[0])
    if held.caught:
        raise KeyboardInterrupt
    return done


def _last_seed(writer: Any) -> int:
    """Scene seed of the last committed episode."""
    from val_lerobot.constants import SCENE_SEED

    table = writer._data_table
    return int(table.column(SCENE_SEED)[-1].as_py())
