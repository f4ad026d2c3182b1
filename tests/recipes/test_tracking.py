"""Metrics rows go to the phase's jsonl file and, when asked, to TensorBoard or an offline W&B run."""

from __future__ import annotations

import json

import pytest

from val_lerobot.recipes import tracking


@pytest.fixture(autouse=True)
def _closed():
    yield
    tracking.close_tracker()


def test_rows_reach_the_jsonl_file_and_tensorboard(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tracking.open_tracker("tensorboard", tmp_path)
    path = tmp_path / "metrics.jsonl"
    for step, loss in ((10, 0.5), (20, 0.25)):
        tracking.record(path, {"step": step, "loss": loss, "summary": {"open_drawer": {"success_rate": step / 100}},
                               "reached": True, "note": "text"}, phase="offline", step=step)
    tracking.close_tracker()

    rows = [json.loads(line) for line in path.read_text().splitlines()]
    assert [r["loss"] for r in rows] == [0.5, 0.25] and rows[0]["note"] == "text"
    events = EventAccumulator(str(tmp_path / "tensorboard"))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {"offline/loss", "offline/summary/open_drawer/success_rate", "offline/reached"} <= tags
    assert "offline/step" not in tags and "offline/note" not in tags  # the x axis and text are not metrics
    assert [(e.step, e.value) for e in events.Scalars("offline/loss")] == [(10, 0.5), (20, 0.25)]


def test_wandb_offline_run_is_written_locally(tmp_path, monkeypatch):
    pytest.importorskip("wandb")
    monkeypatch.setenv("WANDB_SILENT", "true")
    tracking.open_tracker("wandb", tmp_path, project="val_test", mode="offline", name="t", config={"seed": 1})
    tracking.record(tmp_path / "m.jsonl", {"step": 1, "loss": 1.0}, phase="represent", step=1)
    tracking.close_tracker()
    runs = list((tmp_path / "wandb").glob("offline-run-*/run-*.wandb"))
    assert len(runs) == 1 and runs[0].stat().st_size > 0


def test_without_a_backend_only_the_file_is_written(tmp_path):
    tracking.open_tracker("none", tmp_path)
    tracking.record(tmp_path / "m.jsonl", {"step": 1, "loss": 1.0}, phase="afford", step=1)
    assert (tmp_path / "m.jsonl").is_file() and not (tmp_path / "tensorboard").exists()


def test_rows_past_a_resumed_checkpoint_are_dropped(tmp_path):
    from val_lerobot.recipes.tracking import drop_rows_after

    path = tmp_path / "metrics.jsonl"
    assert drop_rows_after(path, "step", 5) == 0 and not path.exists()  # nothing there yet
    for step in (100, 200, 300, 400):
        tracking.record(path, {"step": step, "loss": step / 100}, phase="represent", step=step)
    tracking.record(path, {"note": "no step"}, phase="represent", step=0)
    assert drop_rows_after(path, "step", 200) == 2
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    assert [r.get("step") for r in rows] == [100, 200, None]
    assert drop_rows_after(path, "step", 200) == 0 and not list(tmp_path.glob("*.tmp"))
