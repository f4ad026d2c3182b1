"""Datasets record the scene version they were collected in; recipes refuse a prior of another version."""

import json

import pytest

from val_lerobot.datasets.scene_version import check_scene_version, dataset_scene_version
from val_lerobot.errors import UserError
from val_lerobot.sim.scene import SCENE_VERSION


def _fake_prior(root, options):
    (root / "meta" / "episodes").mkdir(parents=True)
    (root / "meta" / "info.json").write_text("{}")
    if options is not None:
        (root / "meta" / "val_collect.json").write_text(json.dumps({"tool": "val-collect", "options": options}))
    return root


def test_the_recorded_version_is_read_and_an_old_manifest_means_version_1(tmp_path):
    assert dataset_scene_version(_fake_prior(tmp_path / "a", {"scene_version": SCENE_VERSION})) == SCENE_VERSION
    assert dataset_scene_version(_fake_prior(tmp_path / "b", {"split": "train"})) == 1
    assert dataset_scene_version(_fake_prior(tmp_path / "c", None)) is None  # not collected by val-collect
    check_scene_version(tmp_path / "a")
    check_scene_version(tmp_path / "c")


def test_another_version_is_refused_in_one_line_naming_both(tmp_path):
    assert SCENE_VERSION != 1
    root = _fake_prior(tmp_path / "old", {"split": "train"})
    with pytest.raises(UserError) as e:
        check_scene_version(root)
    msg = str(e.value)
    assert "\n" not in msg and "scene version 1" in msg and f"scene version {SCENE_VERSION}" in msg


def test_val_collect_records_the_scene_version_in_its_manifest():
    from val_lerobot.datasets.collect import CollectConfig, manifest_of

    manifest = manifest_of(CollectConfig(num_episodes=1, root="/tmp/unused-root"), 0)
    assert manifest["options"]["scene_version"] == SCENE_VERSION


def test_a_recipe_given_a_prior_of_another_scene_version_exits_2(tmp_path, capsys):
    from val_lerobot.cli.train import main

    root = _fake_prior(tmp_path / "prior_v1", {"split": "train", "scene_version": 1})
    rc = main(["recipe=smoke", f"run_dir={tmp_path / 'run'}", f"data.root={root}"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "scene version 1" in err and f"scene version {SCENE_VERSION}" in err
