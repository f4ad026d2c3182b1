"""DatasetWriter: LeRobot reads what it writes, losslessly, and a commit cut short is harmless."""

import json

import numpy as np
import pytest
from val_lerobot.testing.datasets import assert_stats_close, dataset_content, synthetic_episode

from val_lerobot import constants as K
from val_lerobot.datasets import writer as writer_mod
from val_lerobot.datasets.features import FPS, collect_features, episode_columns
from val_lerobot.datasets.writer import DatasetWriter, pack_episode

NAMES = ["a", "b", "c", "d", "e"]
FEATURES = collect_features(48, NAMES)


def _episodes(n, seed=0):
    rng = np.random.default_rng(seed)
    return [synthetic_episode(rng, 6 + i, scene_seed=10 + i) for i in range(n)]


def _pack(ep, task="play"):
    return pack_episode(episode_columns(ep, "train", FEATURES), FEATURES, task, FPS)


def _open(root):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset("local/test", root=root)


def test_round_trip_through_lerobot_is_lossless_with_stats(tmp_path):
    eps = _episodes(3)
    w = DatasetWriter.create(tmp_path / "ds", FEATURES, FPS)
    for i, ep in enumerate(eps):
        w.append(_pack(ep, task="play" if i < 2 else "expert:open_drawer"))
    ds = _open(tmp_path / "ds")
    assert ds.num_episodes == 3 and len(ds) == sum(e.num_steps + 1 for e in eps)
    start = 0
    for i, ep in enumerate(eps):
        for t in (0, ep.num_steps):
            item = ds[start + t]
            img = (item[K.OBS_IMAGE].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
            np.testing.assert_array_equal(img, ep.images[t])
            np.testing.assert_array_equal(item[K.OBS_STATE].numpy(), ep.states[t])
            assert int(item[K.SCENE_SEED]) == ep.scene_seed and int(item["episode_index"]) == i
            assert item["task"] == ("play" if i < 2 else "expert:open_drawer")
        start += ep.num_steps + 1
    stats = ds.meta.stats
    assert set(FEATURES) <= set(stats)
    assert int(stats[K.ACTION]["count"][0]) == len(ds)
    all_states = np.concatenate([e.states for e in eps])
    np.testing.assert_allclose(stats[K.OBS_STATE]["mean"], all_states.mean(0), rtol=1e-5, atol=1e-6)
    assert stats[K.OBS_IMAGE]["mean"].shape == (3, 1, 1)


def test_new_file_at_size_cap_and_grouping_does_not_change_the_result(tmp_path):
    packed = [_pack(ep) for ep in _episodes(5)]
    one_by_one = DatasetWriter.create(tmp_path / "a", FEATURES, FPS)
    grouped = DatasetWriter.create(tmp_path / "b", FEATURES, FPS)
    for w in (one_by_one, grouped):
        w.info["data_files_size_in_mb"] = 0.08  # ~2 episodes per file
    for p in packed:
        one_by_one.append(p)
    grouped.append_many(packed[:1])
    grouped.append_many(packed[1:])
    assert len(list((tmp_path / "a" / "data").glob("*/*.parquet"))) >= 2
    assert dataset_content(tmp_path / "a") == dataset_content(tmp_path / "b")
    assert (tmp_path / "a" / "meta" / "stats.json").read_text() == (tmp_path / "b" / "meta" / "stats.json").read_text()
    ds = _open(tmp_path / "b")
    assert ds.num_episodes == 5 and int(ds[len(ds) - 1]["episode_index"]) == 4


def test_commit_cut_before_info_leaves_an_openable_dataset_and_resumes(tmp_path, monkeypatch):
    eps = _episodes(5)
    ref = DatasetWriter.create(tmp_path / "ref", FEATURES, FPS)
    for ep in eps:
        ref.append(_pack(ep))

    w = DatasetWriter.create(tmp_path / "cut", FEATURES, FPS)
    for ep in eps[:3]:
        w.append(_pack(ep))
    real = writer_mod.write_json_atomic

    def dies_at_info(path, obj):
        if path.name == "info.json":
            raise KeyboardInterrupt  # the process dies right before the commit point
        real(path, obj)

    monkeypatch.setattr(writer_mod, "write_json_atomic", dies_at_info)
    with pytest.raises(KeyboardInterrupt):
        w.append(_pack(eps[3]))
    monkeypatch.setattr(writer_mod, "write_json_atomic", real)

    # Data and metadata files already hold episode 3; LeRobot still opens the 3 committed ones.
    ds = _open(tmp_path / "cut")
    assert ds.num_episodes == 3 and len(ds) == sum(e.num_steps + 1 for e in eps[:3])
    assert int(ds[len(ds) - 1]["episode_index"]) == 2

    w2 = DatasetWriter.open(tmp_path / "cut")  # trims the unfinished commit
    assert w2.num_episodes == 3
    for ep in eps[3:]:
        w2.append(_pack(ep))
    assert dataset_content(tmp_path / "cut") == dataset_content(tmp_path / "ref")
    assert_stats_close(tmp_path / "cut", tmp_path / "ref")


def test_leftover_temp_files_are_invisible_to_lerobot_and_removed(tmp_path):
    w = DatasetWriter.create(tmp_path / "ds", FEATURES, FPS)
    w.append(_pack(_episodes(1)[0]))
    junk = tmp_path / "ds" / "data" / "chunk-000" / ".file-001.parquet.tmp"
    junk.write_bytes(b"half a parquet file")
    assert _open(tmp_path / "ds").num_episodes == 1
    DatasetWriter.open(tmp_path / "ds")
    assert not junk.exists()
    assert json.loads((tmp_path / "ds" / "meta" / "info.json").read_text())["total_episodes"] == 1
