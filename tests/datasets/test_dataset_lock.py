"""One writer per dataset: a second val-collect or val-record on the same folder stops with the holder's pid."""

import os
import subprocess
import sys
import time

from val_lerobot.cli.collect import main as collect_main
from val_lerobot.cli.record import main as record_main
from val_lerobot.datasets.lock import dataset_lock, lock_path
from val_lerobot.datasets.writer import _tmp_path
from val_lerobot.testing.datasets import dataset_content, fake_args
from val_lerobot.testing.fake_env import STEP_DELAY_VAR


def _episodes(root):
    import json

    info = root / "meta" / "info.json"
    return json.loads(info.read_text())["total_episodes"] if info.is_file() else 0


def test_a_second_val_collect_on_a_dataset_in_use_stops_with_the_holders_pid(tmp_path, capsys):
    root = tmp_path / "ds"
    log = tmp_path / "first.log"
    env = dict(os.environ, **{STEP_DELAY_VAR: "0.02"})
    with open(log, "w") as f:
        first = subprocess.Popen([sys.executable, "-m", "val_lerobot.cli.collect", *fake_args(root, num_episodes=12)],
                                 stdout=f, stderr=f, env=env)
    try:
        t0 = time.monotonic()
        while _episodes(root) < 1:
            assert first.poll() is None, log.read_text()[-2000:]
            assert time.monotonic() - t0 < 120
            time.sleep(0.02)
        code = collect_main(fake_args(root, num_episodes=12, workers=1))
        err = capsys.readouterr().err
        assert code == 2, err
        assert f"is in use by val-collect pid {first.pid}" in err and len(err.strip().splitlines()) == 1
    finally:
        first.kill()
        first.wait(timeout=60)
    # The kernel released the killed holder's lock: the rerun resumes and completes.
    assert collect_main(fake_args(root, num_episodes=12, workers=2)) == 0
    assert _episodes(root) == 12
    ref = tmp_path / "ref"
    assert collect_main(fake_args(ref, num_episodes=12, workers=2)) == 0
    assert dataset_content(root)["data"] == dataset_content(ref)["data"]


def test_val_record_and_val_collect_exclude_each_other(tmp_path, capsys):
    root = tmp_path / "ds"
    with dataset_lock(root, "val-collect"):
        rc = record_main([f"dataset.root={root}", "dataset.num_episodes=1", "dataset.fps=20",
                          "dataset.episode_time_s=0.25", "view.mode=off", "progress=false", "teleop.policy=random"])
        err = capsys.readouterr().err
        assert rc == 2 and f"is in use by val-collect pid {os.getpid()}" in err, err
        assert not root.exists()
    assert lock_path(root).parent == tmp_path and not lock_path(root).is_relative_to(root)


def test_temporary_names_are_unique_per_process(tmp_path):
    tmp = _tmp_path(tmp_path / "meta" / "info.json")
    assert tmp.parent == tmp_path / "meta" and str(os.getpid()) in tmp.name and tmp.name.endswith(".tmp")
