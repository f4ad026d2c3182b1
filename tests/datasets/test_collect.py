"""collect(): parallel workers, deterministic order, per-episode seed/split/label, LeRobot's tools."""

import os
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest

from val_lerobot import constants as K
from val_lerobot.options import parse_args
from val_lerobot.datasets.collect import CollectConfig, RandomPolicy, collect, policy_seed
from val_lerobot.rollout import rollout
from val_lerobot.testing.datasets import dataset_content, fake_args
from val_lerobot.testing.fake_env import FAKE_ENV_ID


def _cfg(root, **extra):
    return parse_args(CollectConfig, fake_args(root, **extra))


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    """5 heldout episodes collected by 2 workers."""
    root = tmp_path_factory.mktemp("collect") / "ds"
    cfg = _cfg(root, num_episodes=5, split="heldout", seed_start=1_000_010)
    result = collect(cfg, progress=False)
    return cfg, result


def _open(root, **kw):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(f"local/{root.name}", root=root, **kw)


def test_frames_decode_exactly_as_the_env_rendered_them(collected):
    cfg, result = collected
    ds = _open(result.root)
    assert result.num_episodes == ds.num_episodes == 5 and result.new_episodes == 5
    env = gym.make(FAKE_ENV_ID, image_size=48)
    for ep_index in (0, 3):
        seed = 1_000_010 + ep_index
        ref = rollout(env, RandomPolicy(policy_seed(cfg.seed, seed)), cfg.max_steps, seed)
        frames = ds.meta.episodes[ep_index]
        lo, hi = frames["dataset_from_index"], frames["dataset_to_index"]
        assert hi - lo == ref.num_steps + 1
        for t in range(0, hi - lo, 4):
            item = ds[lo + t]
            img = (item[K.OBS_IMAGE].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
            np.testing.assert_array_equal(img, ref.images[t])
            np.testing.assert_array_equal(item[K.OBS_ENV_STATE].numpy(), ref.env_states[t])
            if t < ref.num_steps:
                np.testing.assert_array_equal(item[K.ACTION].numpy(), ref.actions[t])


def test_each_episode_records_its_scene_seed_split_and_label(collected):
    _, result = collected
    ds = _open(result.root)
    seeds = np.asarray(ds.hf_dataset[K.SCENE_SEED])
    episode = np.asarray(ds.hf_dataset["episode_index"])
    assert (seeds == 1_000_010 + episode).all()
    assert (np.asarray(ds.hf_dataset[K.SCENE_SPLIT]) == K.SPLIT_IDS["heldout"]).all()
    assert list(ds.meta.tasks.index) == ["random"]
    assert all(t == ["random"] for t in ds.meta.episodes["tasks"])
    stats = ds.meta.stats
    assert int(stats[K.OBS_STATE]["count"][0]) == len(ds)
    assert {"min", "max", "mean", "std", "q01", "q99"} <= set(stats[K.OBS_IMAGE])


def test_same_options_give_the_same_dataset_with_any_worker_count(collected, tmp_path):
    cfg, result = collected
    other = collect(_cfg(tmp_path / "ds", num_episodes=5, split="heldout", seed_start=1_000_010, workers=1), progress=False)
    assert dataset_content(other.root) == dataset_content(result.root)
    assert (other.root / "meta" / "stats.json").read_text() == (result.root / "meta" / "stats.json").read_text()


def test_lerobot_dataset_viz_saves_a_recording_headless(collected, tmp_path):
    _, result = collected
    viz = [sys.executable, "-m", "lerobot.scripts.lerobot_dataset_viz"]
    out = subprocess.run(
        [*viz, "--repo-id", f"local/{result.root.name}", "--root", str(result.root), "--episode-index", "0",
         "--save", "1", "--output-dir", str(tmp_path), "--num-workers", "0"],
        capture_output=True, text=True, env=dict(os.environ), timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    rrds = list(tmp_path.glob("*.rrd"))
    assert len(rrds) == 1 and rrds[0].stat().st_size > 10_000


def test_video_mode_opens_with_pyav(tmp_path):
    result = collect(_cfg(tmp_path / "vid", num_episodes=2, workers=1, video="true"), progress=False)
    ds = _open(result.root, video_backend="pyav")
    assert ds.meta.video_keys == [K.OBS_IMAGE] and ds.num_episodes == 2
    env = gym.make(FAKE_ENV_ID, image_size=48)
    ref = rollout(env, RandomPolicy(policy_seed(0, 0)), 12, 0)
    item = ds[5]
    img = item[K.OBS_IMAGE].permute(1, 2, 0).numpy() * 255
    assert img.shape == (48, 48, 3)
    assert np.abs(img - ref.images[5]).mean() < 80  # lossy, but the same picture (noise frames are the worst case)


def test_play_and_expert_episodes_in_the_sawyer_scene(tmp_path):
    from val_lerobot.sim.play import PlayPolicy
    from val_lerobot.sim.state import ENV_STATE_NAMES

    base = {"max_steps": 8, "workers": 2, "repo_id": "local/play"}
    play = collect(parse_args(CollectConfig, [f"{k}={v}" for k, v in {**base, "num_episodes": 2, "root": tmp_path / "play"}.items()]), progress=False)
    ds = _open(play.root)
    assert ds.features[K.OBS_ENV_STATE]["names"] == ENV_STATE_NAMES
    assert list(ds.meta.tasks.index) == ["play"] and ds.num_episodes == 2
    env = gym.make(K.GYM_ENV_ID, image_size=48)
    policy = PlayPolicy(env.unwrapped, seed=policy_seed(0, 1))
    ref = rollout(env, policy, min(8, policy.episode_length), 1)
    lo = ds.meta.episodes[1]["dataset_from_index"]
    for t in (0, ref.num_steps):
        img = (ds[lo + t][K.OBS_IMAGE].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
        np.testing.assert_array_equal(img, ref.images[t])

    expert = collect(parse_args(CollectConfig, [f"{k}={v}" for k, v in {**base, "num_episodes": 3, "root": tmp_path / "exp", "policy": "expert:open_drawer"}.items()]), progress=False)
    ds = _open(expert.root)
    seeds = [int(ds[ep["dataset_from_index"]][K.SCENE_SEED]) for ep in ds.meta.episodes]
    assert seeds == sorted(seeds) and len(set(seeds)) == 3
    for seed in seeds:  # only scenes that afford the task
        _, info = env.reset(options={"scene_seed": seed})
        assert "open_drawer" in info["tasks"]
    skipped = [s for s in range(seeds[-1]) if s not in seeds]
    for seed in skipped:
        _, info = env.reset(options={"scene_seed": seed})
        assert "open_drawer" not in info["tasks"]
    assert list(ds.meta.tasks.index) == ["expert:open_drawer"]


def test_ctrl_c_during_a_commit_waits_for_it_and_commits_nothing_twice(tmp_path, monkeypatch, capsys):
    import signal

    from val_lerobot.datasets.writer import DatasetWriter

    real = DatasetWriter.append_many
    calls = []

    def interrupted_commit(self, episodes):
        calls.append(len(episodes))
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGINT)  # arrives halfway through this commit
            time.sleep(0.05)
        return real(self, episodes)

    monkeypatch.setattr(DatasetWriter, "append_many", interrupted_commit)
    cfg = _cfg(tmp_path / "ds", num_episodes=30, commit_every_s=0)
    with pytest.raises(KeyboardInterrupt):
        collect(cfg, progress=False)
    assert "interrupted; " in capsys.readouterr().err
    ds = _open(tmp_path / "ds")
    assert ds.num_episodes == sum(calls) < 30
    assert sorted(set(np.asarray(ds.hf_dataset["episode_index"]).tolist())) == list(range(ds.num_episodes))
    assert len(ds.hf_dataset) == len(ds)  # no frame written twice or left over


def test_ctrl_c_right_after_a_commit_does_not_commit_it_again(tmp_path, monkeypatch, capsys):
    """A SIGINT landing the instant a commit restores the signal handlers (a race seen once in CI:
    the episode was committed twice and the resumed dataset differed from an uninterrupted one)."""
    from val_lerobot.datasets import collect as collect_mod

    real_exit = collect_mod._DeferSignals.__exit__
    commits = []

    def exit_then_interrupt(self, *exc):
        real_exit(self, *exc)
        commits.append(1)
        if len(commits) == 3 and not exc[0]:
            raise KeyboardInterrupt  # as if Ctrl-C came right after the handlers were restored

    monkeypatch.setattr(collect_mod._DeferSignals, "__exit__", exit_then_interrupt)
    cfg = _cfg(tmp_path / "ds", num_episodes=30, commit_every_s=0, seed_start=1_000_010, split="heldout")
    with pytest.raises(KeyboardInterrupt):
        collect(cfg, progress=False)
    assert "interrupted; 3 complete episodes" in capsys.readouterr().err
    ds = _open(tmp_path / "ds")
    seeds = np.asarray(ds.hf_dataset[K.SCENE_SEED]).reshape(-1)
    episodes = np.asarray(ds.hf_dataset["episode_index"]).reshape(-1)
    assert ds.num_episodes == 3
    assert (seeds == 1_000_010 + episodes).all()  # each scene once, in order: nothing committed twice
