"""val-record end to end: scripted round trip, resume, kill and Ctrl-C recovery, keyboard over a pty, errors."""

import json
import os
import pty
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from val_lerobot.cli.record import main
from val_lerobot.constants import ACTION, DONE, OBS_ENV_STATE, OBS_IMAGE, SCENE_SEED, SCENE_SPLIT
from val_lerobot.datasets.open import open_dataset
from val_lerobot.testing import forked_cli

# Wall-clock timing (threads, real-time episodes): one xdist worker runs this group, one test at a time.
pytestmark = pytest.mark.xdist_group("realtime")


BASE = ["dataset.fps=20", "dataset.episode_time_s=0.25", "view.mode=off", "progress=false"]
"""5 actions + the final frame = 6 frames per episode."""
FAST = [*BASE, "teleop.policy=random"]


def _load(root):
    return open_dataset(root)


def _column(ds, key):
    """(frames, width) array of a feature, in dataset order."""
    col = np.stack([np.asarray(v) for v in ds.hf_dataset[key]])
    return col.reshape(len(col), -1)


def _info(root):
    return json.loads((Path(root) / "meta" / "info.json").read_text())


def test_round_trip_two_episodes_then_resume(tmp_path, capsys):
    root = tmp_path / "ds"
    rc = main([f"dataset.root={root}", "dataset.num_episodes=2", "goal_image=true", "scene.seed=40", *FAST])
    assert rc == 0, capsys.readouterr().err
    assert "2 episode(s) saved" in capsys.readouterr().out
    ds = _load(root)
    assert ds.num_episodes == 2 and ds.num_frames == 12 and ds.fps == 20
    assert ds.meta.robot_type == "val_sim_sawyer"
    assert set(ds.features) >= {OBS_IMAGE, OBS_ENV_STATE, ACTION, DONE, SCENE_SEED, SCENE_SPLIT}
    seeds, done, ep = _column(ds, SCENE_SEED)[:, 0], _column(ds, DONE)[:, 0], _column(ds, "episode_index")[:, 0]
    assert seeds[ep == 0].tolist() == [40] * 6 and seeds[ep == 1].tolist() == [41] * 6  # a new scene per episode
    assert _column(ds, SCENE_SPLIT)[:, 0].tolist() == [0] * 12
    assert done.tolist() == ([False] * 5 + [True]) * 2
    actions = _column(ds, ACTION)
    assert np.all(actions[done] == 0) and np.abs(actions[~done]).mean() > 0.2  # zero placeholder on o_T
    assert ds[0]["task"] == "random"
    # goal image = the episode's last frame, plus its state
    goal = json.loads((root / "goals" / "episode_000001.json").read_text())
    assert goal["scene_seed"] == 41 and goal["scene_split"] == "train" and goal["frame_index"] == 5
    from PIL import Image

    png = np.asarray(Image.open(root / "goals" / "episode_000001.front.png"))
    last = ds[11][OBS_IMAGE].numpy().transpose(1, 2, 0)
    np.testing.assert_array_equal(png, np.round(last * 255).astype(np.uint8))

    # resume appends; the scene sequence continues; the task string may change per session
    rc = main([f"dataset.root={root}", "resume=true", "dataset.num_episodes=1", "dataset.task=expert:open_drawer", *FAST])
    assert rc == 0, capsys.readouterr().err
    ds = _load(root)
    assert ds.num_episodes == 3 and ds.num_frames == 18
    assert _column(ds, SCENE_SEED)[-1, 0] == 42  # no scene.seed: the scene after the dataset's highest seed
    assert ds[17]["task"] == "expert:open_drawer" and ds[0]["task"] == "random"


def _assert_error(capsys, rc, *fragments):
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("val-record: error:")]
    assert len(lines) == 1, err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_errors_are_one_line_exit_2_and_write_nothing(tmp_path, capsys):
    root = tmp_path / "ds"
    _assert_error(capsys, main([f"dataset.root={root}", "robot.type=no_such_robot", *FAST]), "unknown robot.type 'no_such_robot'", "val_sim_sawyer")
    _assert_error(capsys, main([f"dataset.root={root}", "teleop.type=nope", *FAST]), "unknown teleop.type 'nope'", "val_keyboard")
    _assert_error(capsys, main([f"dataset.root={root}", "robot.image_size=abc", *FAST]), "robot", "image_size")
    _assert_error(capsys, main([f"dataset.root={root}", "teleop.policy=juggle", *BASE]), "unknown scripted policy 'juggle'")
    # LeRobot's own gamepad teleoperator is found by type, but its actions are not this robot's
    _assert_error(capsys, main([f"dataset.root={root}", "teleop.type=gamepad", *BASE]), "produces actions", "expects ['dx', 'dy', 'dz', 'gripper']")
    assert not root.exists()
    _assert_error(capsys, main([f"dataset.root={root}", "resume=true", "teleop.type=val_spacemouse", "teleop.vendor_id=65535", *BASE]), "SpaceMouse", "hidapi")
    assert not root.exists() or not any(root.iterdir())

    assert main([f"dataset.root={root}", "dataset.num_episodes=1", *FAST]) == 0
    capsys.readouterr()
    before = sorted((p.relative_to(root), p.stat().st_mtime_ns) for p in root.rglob("*"))
    _assert_error(capsys, main([f"dataset.root={root}", *FAST]), "already exists", "resume=true")
    _assert_error(capsys, main([f"dataset.root={root}", "resume=true", "dataset.fps=10", *FAST[1:]]), "fps=20", "dataset.fps=10")
    _assert_error(capsys, main([f"dataset.root={root}", "resume=true", "robot.image_size=32", *FAST]), "observation.images.front", "[48, 48, 3]")
    assert sorted((p.relative_to(root), p.stat().st_mtime_ns) for p in root.rglob("*")) == before


def _spawn(args, **kw):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "val_lerobot.cli.record", *args], env=env, text=True, **kw)


def _wait_for_episodes(root, n, proc, timeout=90):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        info = Path(root) / "meta" / "info.json"
        if info.is_file() and json.loads(info.read_text())["total_episodes"] >= n:
            return
        assert proc.poll() is None, "val-record exited early"
        time.sleep(0.05)
    raise AssertionError(f"no {n} committed episode(s) within {timeout} s")


def test_sigkill_mid_episode_loses_only_that_episode_and_resume_recovers(tmp_path):
    root = tmp_path / "ds"
    args = [f"dataset.root={root}", "dataset.num_episodes=5", "dataset.fps=20", "dataset.episode_time_s=3",
            "view.mode=off", "progress=false", "teleop.policy=random"]
    proc = forked_cli.start("record", args)  # a process of its own, its imports done (testing/forked_cli.py)
    try:
        _wait_for_episodes(root, 1, proc)
        time.sleep(0.4)  # well inside episode 1 (3 s long: room for a late poll on a loaded machine)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    ds = _load(root)  # LeRobot's own loader opens it as it is
    assert ds.num_episodes == 1 and ds.num_frames == 61
    rc = main([f"dataset.root={root}", "resume=true", "dataset.num_episodes=1", *FAST])
    assert rc == 0
    ds = _load(root)
    assert ds.num_episodes == 2 and ds.num_frames == 67


def test_ctrl_c_keeps_finished_episodes_and_exits_130(tmp_path, capsys):
    """A real SIGINT to this process (as Ctrl-C sends) while episode 1 runs."""
    root = tmp_path / "ds"
    recording = threading.Event()
    recording.set()

    def interrupt_during_episode_1():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and recording.is_set():
            info = root / "meta" / "info.json"
            if info.is_file() and json.loads(info.read_text())["total_episodes"] >= 1:
                time.sleep(0.3)
                if recording.is_set():  # never interrupt pytest itself
                    os.kill(os.getpid(), signal.SIGINT)
                return
            time.sleep(0.02)

    killer = threading.Thread(target=interrupt_during_episode_1, daemon=True)
    killer.start()
    try:
        rc = main([f"dataset.root={root}", "dataset.num_episodes=5", "dataset.fps=20", "dataset.episode_time_s=2.5",
                   "view.mode=save", "progress=false", "teleop.policy=random"])
    finally:
        recording.clear()
    killer.join(timeout=5)
    out = capsys.readouterr().out
    assert rc == 130, out
    assert "1 episode(s) saved" in out and "ended: interrupted" in out
    assert _load(root).num_episodes == _info(root)["total_episodes"] == 1  # episode 1 was discarded
    assert (tmp_path / "ds.rrd").stat().st_size > 0  # the headless live view went to a file


def test_keyboard_teleop_over_a_pty_moves_ends_rerecords_and_stops(tmp_path, capsys):
    """A person at a terminal (a pseudo-terminal here, as over SSH): 'w' moves +x, Enter ends episode 0
    early, Backspace re-records episode 1, 'q' stops in its second take."""
    root = tmp_path / "ds"
    master, slave = pty.openpty()
    tty_path = os.ttyname(slave)

    def person():
        deadline = time.monotonic() + 60
        while not root.exists():  # the dataset folder appears once robot and keyboard are connected
            assert time.monotonic() < deadline
            time.sleep(0.02)
        time.sleep(1.0)  # episodes are 20 s long: generous pauses cost little and survive a loaded machine
        for _ in range(6):
            os.write(master, b"w")
            time.sleep(0.1)
        os.write(master, b"\r")  # end episode 0 early
        while not (root / "meta" / "info.json").is_file():
            time.sleep(0.02)
        time.sleep(0.8)
        os.write(master, b"\x7f")  # Backspace: discard episode 1 and record it again, same scene
        time.sleep(1.0)
        os.write(master, b"q")  # stop during the re-recorded episode 1 (kept)

    typist = threading.Thread(target=person, daemon=True)
    typist.start()
    try:
        rc = main([f"dataset.root={root}", "teleop.type=val_keyboard", f"teleop.tty={tty_path}", "teleop.hold_s=0.5",
                   "dataset.num_episodes=3", "dataset.fps=20", "dataset.episode_time_s=20", "view.mode=off", "progress=false"])
    finally:
        typist.join(timeout=10)
        os.close(master)
        os.close(slave)
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "ended: stop; re-recorded 1" in out, out
    ds = _load(root)
    assert ds.num_episodes == 2 and ds[0]["task"] == "teleop"
    ep = _column(ds, "episode_index")[:, 0]
    actions = _column(ds, ACTION)
    assert 10 <= (ep == 0).sum() < 200  # ended early by Enter, far before 20 s * 20 fps
    assert actions[ep == 0][:, 0].max() == 1.0 and np.all(actions[:, 1:3] == 0)  # only +x was pressed
    assert _column(ds, SCENE_SEED)[ep == 1, 0].tolist() == [1] * int((ep == 1).sum())  # re-recorded in scene 1


def test_expert_teleop_opens_the_drawer_and_the_goal_image_holds_the_result(tmp_path, capsys):
    from val_lerobot.sim.state import IDX

    root = tmp_path / "ds"
    rc = main([f"dataset.root={root}", "teleop.policy=open_drawer", "scene.seed=0", "dataset.fps=100",
               "dataset.episode_time_s=0.6", "dataset.num_episodes=1", "goal_image=true", "view.mode=off", "progress=false",
               "realtime=true"])
    assert rc == 0, capsys.readouterr().err
    assert os.sched_getscheduler(0) == os.SCHED_OTHER  # the real-time scheduler was only for the session
    ds = _load(root)
    opening = _column(ds, OBS_ENV_STATE)[:, IDX["handle_drawer_opening"]]
    assert opening[0] < 0.01 and opening[-1] > 0.065  # the expert opened the drawer (task threshold 0.065 m)
    assert ds[0]["task"] == "expert:open_drawer"
    goal = json.loads((root / "goals" / "episode_000000.json").read_text())
    assert goal["environment_state"]["handle_drawer_opening"] == pytest.approx(opening[-1])


def test_terminal_keys_control_episodes_of_any_teleop(tmp_path, capsys, monkeypatch):
    """With a non-keyboard teleoperator, Enter / q typed in val-record's terminal end and stop episodes."""
    root = tmp_path / "ds"
    master, slave = pty.openpty()
    stdin = open(os.ttyname(slave))
    monkeypatch.setattr(sys, "stdin", stdin)
    for var in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(var, raising=False)

    def person():
        while not root.exists():
            time.sleep(0.02)
        time.sleep(0.8)
        os.write(master, b"\r")  # end episode 0 early
        while not (root / "meta" / "info.json").is_file():
            time.sleep(0.02)
        time.sleep(1.0)  # through the reset period (0.2 s) into episode 1
        os.write(master, b"q")

    typist = threading.Thread(target=person, daemon=True)
    typist.start()
    try:
        rc = main([f"dataset.root={root}", "teleop.policy=random", "dataset.num_episodes=3", "dataset.fps=20",
                   "dataset.episode_time_s=20", "dataset.reset_time_s=0.2", "progress=false"])  # view.mode=auto
    finally:
        typist.join(timeout=10)
        stdin.close()
        os.close(master)
        os.close(slave)
    out = capsys.readouterr().out
    assert rc == 0 and "2 episode(s) saved" in out and "ended: stop" in out, out
    ep = _column(_load(root), "episode_index")[:, 0]
    assert 0 < (ep == 0).sum() < 100 and 0 < (ep == 1).sum() < 100  # both ended by keys, not by the 20 s limit
    import rerun as rr  # no display: the live view was saved next to the dataset, a readable recording

    recording = rr.dataframe.load_recording(str(tmp_path / "ds.rrd"))
    columns = [str(c) for c in recording.schema().component_columns()]
    assert any("episode_0/observation.images.front" in c and "Image" in c for c in columns), columns
    rows = recording.view(index="frame_index", contents="/episode_1/**").select().read_all().num_rows
    assert rows == (ep == 1).sum()  # one logged frame per recorded frame


def test_expert_episodes_skip_scenes_that_do_not_afford_the_task(tmp_path, capsys):
    from val_lerobot.sim.scene import sample_scene

    bad = next(s for s in range(100) if sample_scene(s).handle_drawer is None)  # no drawer to open
    root = tmp_path / "ds"
    rc = main([f"dataset.root={root}", "teleop.policy=open_drawer", f"scene.seed={bad}", "dataset.num_episodes=1", *BASE])
    assert rc == 0, capsys.readouterr().err
    used = int(_column(_load(root), SCENE_SEED)[0, 0])
    assert used > bad and sample_scene(used).handle_drawer is not None
    import json  # what made the episodes, for the dataset card: the scripted teleoperator

    assert json.loads((root / "meta" / "val_record.json").read_text()) == {"tool": "val-record", "teleop": "val_scripted"}
    # one fixed scene that does not afford the task: a clear refusal
    rc = main([f"dataset.root={tmp_path / 'ds2'}", "teleop.policy=open_drawer", f"scene.seed={bad}",
               "scene.new_per_episode=false", *BASE])
    _assert_error(capsys, rc, f"cannot act in scene {bad}", "scene.seed")
    assert not (tmp_path / "ds2").exists()


def test_expert_episode_can_end_when_the_expert_has_finished(tmp_path, capsys):
    root = tmp_path / "ds"
    rc = main([f"dataset.root={root}", "teleop.policy=open_drawer", "teleop.end_when_finished=true", "scene.seed=0",
               "dataset.fps=100", "dataset.episode_time_s=5", "dataset.num_episodes=1", "view.mode=off", "progress=false"])
    assert rc == 0, capsys.readouterr().err
    ds = _load(root)
    assert ds.num_frames < 150  # far less than 5 s * 100 fps: it ended when the script did
    from val_lerobot.sim.state import IDX

    assert _column(ds, OBS_ENV_STATE)[-1, IDX["handle_drawer_opening"]] > 0.065
