"""Hostile or damaged datasets: metadata paths that lead outside the folder, damaged files, no Hub calls.

Each test plants the attack or the damage on a real dataset (written by val-collect with the fake env)
and checks the command gives one line, exit 2, and touches nothing outside the folder.
"""

import json
import re
import shutil

import pyarrow.parquet as pq
import pytest
import requests

from val_lerobot.options import parse_args
from val_lerobot.constants import OBS_IMAGE
from val_lerobot.cli.collect import main as collect_main
from val_lerobot.datasets.collect import CollectConfig, collect
from val_lerobot.datasets.open import check_dataset_root, open_dataset
from val_lerobot.datasets.writer import DatasetWriter
from val_lerobot.errors import UserError
from val_lerobot.testing.datasets import fake_args


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile") / "ds"
    collect(parse_args(CollectConfig, fake_args(root, num_episodes=2, workers=1)), progress=False)
    return root


@pytest.fixture
def copy(small, tmp_path):
    dst = tmp_path / "copy"
    shutil.copytree(small, dst)
    return dst


def _edit_info(root, **changes):
    path = root / "meta" / "info.json"
    info = json.loads(path.read_text())
    info.update(changes)
    path.write_text(json.dumps(info, indent=4))


def _one_line_error(capsys, code):
    err = capsys.readouterr().err
    assert code == 2, err[-2000:]
    assert err.startswith("val-collect: error: ") and len(err.strip().splitlines()) == 1, err[-2000:]
    return err


# --------------------------------------------------------------------------- 1: data_path outside the root


@pytest.mark.parametrize("template", ["{outside}/file-{{file_index:03d}}.parquet", "../victim/file-{{file_index:03d}}.parquet"])
def test_data_path_outside_the_dataset_is_refused_and_the_outside_file_is_untouched(copy, tmp_path, capsys, template):
    victim = tmp_path / "victim"
    victim.mkdir()
    target = victim / "file-000.parquet"
    shutil.copy(copy / "data" / "chunk-000" / "file-000.parquet", target)  # a readable parquet: the writer would go on
    before = target.read_bytes()
    _edit_info(copy, data_path=template.format(outside=victim))
    shutil.rmtree(copy / "data")

    err = _one_line_error(capsys, collect_main(fake_args(copy, num_episodes=3, workers=1)))
    assert "data_path" in err and "outside the dataset folder" in err
    assert target.read_bytes() == before and sorted(p.name for p in victim.iterdir()) == ["file-000.parquet"]
    # val-record resume=true opens its dataset the same way
    with pytest.raises(UserError, match="data_path.*outside the dataset folder"):
        DatasetWriter.open(copy)
    # and a reader never reads it
    with pytest.raises(UserError, match="outside the dataset folder"):
        check_dataset_root(copy)


def test_a_data_folder_symlinked_out_of_the_dataset_is_refused(copy, tmp_path, capsys):
    elsewhere = tmp_path / "elsewhere"
    shutil.move(copy / "data", elsewhere)
    (copy / "data").symlink_to(elsewhere, target_is_directory=True)
    before = {p: p.read_bytes() for p in elsewhere.rglob("*.parquet")}
    err = _one_line_error(capsys, collect_main(fake_args(copy, num_episodes=3, workers=1)))
    assert "outside the dataset folder" in err
    assert {p: p.read_bytes() for p in elsewhere.rglob("*.parquet")} == before


# --------------------------------------------------------------------------- 3 and 5: damaged datasets


@pytest.fixture
def no_network(monkeypatch):
    """Every HTTP request any library makes is recorded and fails."""
    calls = []

    def send(self, request, **kwargs):
        calls.append(request.url)
        raise requests.ConnectionError(f"test: no network ({request.url})")

    monkeypatch.setattr(requests.Session, "send", send)
    return calls


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _raise_total_episodes(root):
    _edit_info(root, total_episodes=5)


def _data_path_outside(root):
    _edit_info(root, data_path="/tmp/elsewhere/file-{file_index:03d}.parquet")


def _truncate_data(root):
    _truncate(root / "data" / "chunk-000" / "file-000.parquet")


def _garbage_episodes(root):
    (root / "meta" / "episodes" / "chunk-000" / "file-000.parquet").write_bytes(b"PAR1 garbage, not parquet")


def _wrong_image_shape(root):
    info = json.loads((root / "meta" / "info.json").read_text())
    info["features"][OBS_IMAGE]["shape"] = [64, 64, 3]
    (root / "meta" / "info.json").write_text(json.dumps(info))


def _missing_data(root):
    shutil.rmtree(root / "data")


def _more_frames_announced(root):
    info = json.loads((root / "meta" / "info.json").read_text())
    _edit_info(root, total_frames=info["total_frames"] + 3)


DAMAGE = {
    "total_episodes raised": (_raise_total_episodes, "announces 5 episodes"),
    "data_path outside": (_data_path_outside, "outside the dataset folder"),
    "truncated data parquet": (_truncate_data, "file-000.parquet is not a readable parquet file"),
    "garbage in meta/episodes": (_garbage_episodes, "file-000.parquet is not a readable parquet file"),
    "declared image shape differs": (_wrong_image_shape, "declares shape [64, 64, 3]"),
    "data folder missing": (_missing_data, "holds no parquet files"),
    "total_frames raised": (_more_frames_announced, "frames"),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_dataset_gives_one_line_and_never_calls_the_hub(copy, damage, no_network, capsys):
    from val_lerobot.cli.dataset import main as dataset_main
    from val_lerobot.cli.viz import main as viz_main

    harm, expected = DAMAGE[damage]
    harm(copy)
    with pytest.raises(UserError, match=re.escape(expected)):
        open_dataset(copy)
    for name, run in (("val-viz", lambda: viz_main([f"root={copy}", f"out_dir={copy.parent / 'viz'}"])),
                      ("val-dataset", lambda: dataset_main(["info", f"root={copy}"]))):
        code = run()
        err = capsys.readouterr().err
        assert code == 2, f"{name}: {err[-2000:]}"
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and expected.split()[-1] in err, err
    assert no_network == []
    assert not (copy.parent / "viz").exists()


def test_the_same_checks_pass_an_intact_dataset_and_lerobot_still_opens_it(small, no_network):
    info = check_dataset_root(small)
    ds = open_dataset(small)
    assert ds.num_episodes == info["total_episodes"] == 2 and len(ds) == info["total_frames"]
    assert no_network == []


def test_a_lerobot_hub_fallback_is_refused_even_past_the_checks(copy, no_network, monkeypatch):
    import val_lerobot.datasets.validate as validate

    monkeypatch.setattr(validate, "validate_dataset", lambda root: {})  # as if the checks missed something
    _raise_total_episodes(copy)
    with pytest.raises(UserError, match="would download it from the Hub"):
        open_dataset(copy)
    assert no_network == []


def test_episode_rows_are_checked_against_the_data(copy):
    path = copy / "meta" / "episodes" / "chunk-000" / "file-000.parquet"
    table = pq.read_table(path)
    table = table.set_column(table.column_names.index("length"), "length",
                             [[int(v) + 1 for v in table.column("length").to_pylist()]])
    pq.write_table(table, path)
    with pytest.raises(UserError, match="episode 0 spans frames"):
        check_dataset_root(copy)
