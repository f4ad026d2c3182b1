"""val-record on the real-robot driver: keyboard teleoperation of the bridge Sawyer records a LeRobot
dataset with the simulator's feature names, and captures the goal image val-eval env=real reads."""

from __future__ import annotations

import os
import pty
import threading
import time

import numpy as np

from val_lerobot.cli.record import main
from val_lerobot.constants import ACTION, OBS_STATE
from val_lerobot.eval.goals import load_captured_goals


def test_keyboard_records_the_real_robot_and_captures_a_goal(tmp_path, server, h, capsys):
    root = tmp_path / "sawyer_prior"
    master, slave = pty.openpty()
    tty_path = os.ttyname(slave)

    def person():  # once the driver is connected and home, holds w (+x) for ~2 s, then presses Enter
        h.wait_until(lambda: server.n_clients > 0, timeout=30)
        time.sleep(1.5)  # homing
        for _ in range(20):
            os.write(master, b"w")
            time.sleep(0.1)
        os.write(master, b"\r")

    typist = threading.Thread(target=person, daemon=True)
    typist.start()
    try:
        rc = main([f"dataset.root={root}", "robot.type=val_sawyer", "robot.host=127.0.0.1", f"robot.port={server.port}",
                   "robot.cameras={front: {type: val_synthetic, width: 64, height: 48}}",
                   "robot.discover_packages_path=val_lerobot.testing.synthetic_camera",
                   "robot.workspace_low=[0.2, -0.3, -0.2]", "robot.workspace_high=[0.8, 0.5, 0.5]",
                   "teleop.type=val_keyboard", f"teleop.tty={tty_path}", "teleop.hold_s=0.3",
                   "dataset.num_episodes=1", "dataset.episode_time_s=20", "goal_image=true",
                   "view.mode=off", "progress=false"])
    finally:
        typist.join(timeout=10)
        os.close(master)
        os.close(slave)
    assert rc == 0, capsys.readouterr().err

    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/sawyer_prior", root=root)
    assert ds.meta.robot_type == "val_sawyer" and ds.num_episodes == 1
    assert 5 <= ds.num_frames < 100  # ended by Enter, long before 20 s at 5 Hz
    actions = np.stack([ds.hf_dataset[i][ACTION].numpy() for i in range(ds.num_frames)])
    states = np.stack([ds.hf_dataset[i][OBS_STATE].numpy() for i in range(ds.num_frames)])
    assert actions[:, 0].max() == 1.0 and np.all(actions[:, 1:3] == 0)  # only +x was held
    assert states[-1, 0] - states[0, 0] > 0.05  # and the arm moved forward (x) on the robot

    goals = load_captured_goals(root, 48)
    assert len(goals) == 1 and goals[0].image.shape == (48, 48, 3) and goals[0].env_state.size == 0
