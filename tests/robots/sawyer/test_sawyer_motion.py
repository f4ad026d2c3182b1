"""The real-Sawyer driver against the rosbridge test robot: features, enable, motion, gripper, homing."""

from __future__ import annotations

import numpy as np
import pytest

from val_lerobot.constants import ACTION_SCALE, CAMERA, IMAGE_SIZE
from val_lerobot.robots.sawyer import Sawyer, SawyerConfig
from val_lerobot.robots.sawyer.config_sawyer import SAWYER_NEUTRAL
from val_lerobot.robots.sawyer.kinematics import orientation_error
from val_lerobot.robots.sim_sawyer import SimSawyer, SimSawyerConfig

# Wall-clock timing (threads, real-time episodes): one xdist worker runs this group, one test at a time.
pytestmark = pytest.mark.xdist_group("realtime")


def test_features_match_the_sim_robot(make_robot, h):
    robot = make_robot()
    sim = SimSawyer(SimSawyerConfig())  # not connected: features need no simulator
    assert robot.observation_features == sim.observation_features
    assert robot.action_features == sim.action_features
    obs = robot.get_observation()
    assert set(obs) == set(robot.observation_features)
    assert obs[CAMERA].shape == (IMAGE_SIZE, IMAGE_SIZE, 3) and obs[CAMERA].dtype == np.uint8
    np.testing.assert_allclose(h.ee(obs), robot.kinematics.ee_pose(SAWYER_NEUTRAL)[0], atol=2e-3)
    assert obs["gripper"] == pytest.approx(1.0, abs=0.02)  # homing opens the gripper


def test_enable_is_an_explicit_step(server, make_robot):
    assert not server.robot.enabled
    robot = make_robot(connect=False)
    assert not server.robot.enabled and not server.velocity_commands()
    robot.connect()
    assert server.robot.enabled


@pytest.mark.parametrize("action", [(0.6, 0.0, 0.0), (0.0, -0.5, 0.4), (-0.3, 0.3, -0.6)])
def test_action_moves_the_end_effector_by_action_scale(server, make_robot, h, action):
    robot = make_robot()
    rot0 = robot.kinematics.ee_pose(server.robot.q)[1]
    start = h.ee(robot.get_observation())
    steps = 3
    h.run_steps(robot, dict(zip(["dx", "dy", "dz"], action), gripper=-1.0), steps)
    assert h.wait_until(lambda: robot.streamer.mode == "idle", 5.0)
    moved = h.ee(robot.get_observation()) - start
    expected = np.asarray(action) * ACTION_SCALE * steps
    # Within 30% of the commanded displacement plus 8 mm: a 100 Hz command stream on a shared CPU, where a
    # late control step holds the last action longer (a wrong action scale is off by far more).
    assert np.all(np.abs(moved - expected) <= 0.3 * np.abs(expected) + 0.008), (moved, expected)
    rot1 = robot.kinematics.ee_pose(server.robot.q)[1]
    assert np.linalg.norm(orientation_error(rot1, rot0)) < 0.02  # orientation held


def test_gripper_follows_the_action(server, make_robot, h):
    robot = make_robot()
    h.run_steps(robot, {"dx": 0.0, "dy": 0.0, "dz": 0.0, "gripper": 1.0}, 3)
    assert h.wait_until(lambda: robot.get_observation()["gripper"] < 0.05, 1.5)
    h.run_steps(robot, {"dx": 0.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0}, 3)
    assert h.wait_until(lambda: robot.get_observation()["gripper"] > 0.95, 1.5)


def test_reset_to_home_returns_at_bounded_speed(server, make_robot, h):
    robot = make_robot(home_speed=0.5)
    h.run_steps(robot, {"dx": 0.8, "dy": -0.8, "dz": 0.5, "gripper": 1.0}, 3)
    assert h.wait_until(lambda: robot.streamer.mode == "idle", 1.0)
    assert np.max(np.abs(server.robot.q - SAWYER_NEUTRAL)) > 0.05
    import time

    since = time.monotonic()
    robot.reset_to_home()
    assert np.max(np.abs(server.robot.q - SAWYER_NEUTRAL)) < 0.02
    homing = server.velocity_commands(since)
    assert homing and max(np.max(np.abs(c.velocity)) for c in homing) <= 0.5 + 1e-9
    assert h.wait_until(lambda: robot.get_observation()["gripper"] > 0.95, 1.5)


def test_config_rejects_bad_limits():
    from val_lerobot.errors import ArgsError

    with pytest.raises(ArgsError, match="front"):
        SawyerConfig(cameras={})
    with pytest.raises(ArgsError, match="workspace_low"):
        SawyerConfig(workspace_low=[0.5, 0.0, 0.0], workspace_high=[0.4, 0.3, 0.3])
    with pytest.raises(ArgsError, match="action_timeout_s"):
        SawyerConfig(action_timeout_s=0.1)


def test_show_pose_prints_the_driver_ee_position_without_commanding(server, capsys):
    from val_lerobot.robots.sawyer.kinematics import SawyerKinematics
    from val_lerobot.robots.sawyer.show_pose import main

    assert main(["--host", "127.0.0.1", "--port", str(server.port), "--seconds", "0.8"]) == 0
    out = capsys.readouterr().out
    x, y, z = SawyerKinematics().ee_pose(SAWYER_NEUTRAL)[0]
    assert f"ee x={x:+.3f} y={y:+.3f} z={z:+.3f} m" in out and "seen: workspace_low=" in out
    assert not server.robot.enabled and not server.commands  # read-only
