"""Damage a finished run where a crash or a disk fault could: an unreadable state.pt, a truncated DONE.json
or config.yaml, a bad PNG frame in the prior data. Each is one line (exit 2) or a resume, never a traceback."""

from __future__ import annotations

import hashlib
import shutil

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from val_lerobot.cli.train import main as train_main
from val_lerobot.constants import OBS_IMAGE

# The module fixture is built once: every test of this file goes to the same xdist worker.
pytestmark = pytest.mark.xdist_group("crash_windows")

ARGS = ["recipe=smoke", "seed=4", "threads=1", "skip=online,evaluate"]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("finished") / "run"
    assert train_main([*ARGS, f"run_dir={run_dir}"]) == 0
    return run_dir


@pytest.fixture
def run(finished, tmp_path):
    dst = tmp_path / "run"
    shutil.copytree(finished, dst)
    (dst / ".lock").unlink(missing_ok=True)
    return dst


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _train(run_dir, capsys, *extra):
    code = train_main([*ARGS, f"run_dir={run_dir}", *extra])
    err = capsys.readouterr().err
    return code, err, [ln for ln in err.splitlines() if ln.startswith("val-train: error:")]


def test_an_unreadable_state_pt_is_one_line_naming_it(run, capsys):
    (run / "offline" / "DONE.json").unlink()
    state = run / "offline" / "checkpoint" / "state.pt"
    state.write_bytes(state.read_bytes()[:100])
    code, err, lines = _train(run, capsys)
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err[-3000:]
    assert f"checkpoint state {state} cannot be read" in lines[0]


def test_a_truncated_done_json_runs_the_phase_again_from_its_checkpoint(run, finished, capsys, caplog):
    import logging

    caplog.set_level(logging.INFO)
    done = run / "represent" / "DONE.json"
    done.write_text(done.read_text()[:20])
    code, err, _ = _train(run, capsys)
    assert code == 0, err[-3000:]
    assert "DONE.json is damaged" in caplog.text and "resuming from step" in caplog.text
    for phase in ("represent", "afford", "offline"):
        assert _sha(run / phase / "model" / "model.safetensors") == _sha(finished / phase / "model" / "model.safetensors")


def test_a_truncated_config_yaml_is_one_line(run, capsys):
    cfg = run / "config.yaml"
    cfg.write_text(cfg.read_text()[:200] + "\n  bad: [unclosed\n")
    code, err, lines = _train(run, capsys)
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err[-3000:]
    assert f"{cfg} is damaged" in lines[0] and "delete it" in lines[0]


def test_a_bad_png_frame_in_the_prior_data_is_one_line_and_nothing_trains(finished, tmp_path, capsys):
    from val_lerobot.cli.viz import main as viz_main

    prior = tmp_path / "prior"
    shutil.copytree(finished / "prior", prior)
    path = prior / "data" / "chunk-000" / "file-000.parquet"
    table = pq.read_table(path)
    cells = table.column(OBS_IMAGE).to_pylist()
    cells[3] = {"bytes": b"\x89PNG\r\n\x1a\n" + b"\0" * 40, "path": None}  # a PNG header, then garbage
    table = table.set_column(table.column_names.index(OBS_IMAGE), OBS_IMAGE,
                             pa.array(cells, type=table.schema.field(OBS_IMAGE).type))
    pq.write_table(table, path)

    run_dir = tmp_path / "run"
    code, err, lines = _train(run_dir, capsys, f"data.root={prior}")
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err[-3000:]
    assert "could not be decoded as PNG" in lines[0] and str(path) in lines[0] and "row 3" in lines[0]
    assert not (run_dir / "represent" / "DONE.json").exists()

    code = viz_main([f"root={prior}", "episodes=[0]", f"out_dir={tmp_path / 'viz'}", "rrd=false"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and "frame 3 (episode 0)" in err, err[-3000:]
