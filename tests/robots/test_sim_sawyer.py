"""The simulated Sawyer behind LeRobot's Robot API, also driven by LeRobot's own lerobot-record."""

import sys

import numpy as np
import pytest
from lerobot.robots import RobotConfig, make_robot_from_config
from lerobot.utils.errors import DeviceNotConnectedError

from val_lerobot.constants import ACTION, ACTION_NAMES, CAMERA, OBS_IMAGE, OBS_STATE, STATE_NAMES
from val_lerobot.robots import SimSawyer, SimSawyerConfig
from val_lerobot.teleoperators import ScriptedTeleop, ScriptedTeleopConfig


def test_robot_api_features_connect_step_and_scene_reset():
    robot = make_robot_from_config(SimSawyerConfig(scene_seed=3, image_size=32))
    assert isinstance(robot, SimSawyer) and robot.name == "val_sim_sawyer"
    assert RobotConfig.get_choice_class("val_sim_sawyer") is SimSawyerConfig
    # features are known before connecting (LeRobot builds the dataset schema from them)
    assert robot.observation_features == {**{n: float for n in STATE_NAMES}, CAMERA: (32, 32, 3)}
    assert robot.action_features == {n: float for n in ACTION_NAMES}
    assert list(robot.cameras) == [CAMERA] and robot.is_calibrated
    with pytest.raises(DeviceNotConnectedError):
        robot.get_observation()
    robot.connect()
    try:
        obs = robot.get_observation()
        assert set(obs) == set(robot.observation_features)
        assert obs[CAMERA].shape == (32, 32, 3) and obs[CAMERA].dtype == np.uint8
        assert all(isinstance(obs[n], float) for n in STATE_NAMES)
        assert robot.scene_seed == 3 and robot.scene_split == "train"
        x0 = obs["ee_x"]
        for _ in range(3):
            sent = robot.send_action({"dx": 2.0, "dy": 0.0, "dz": 0.0, "gripper": 1.0})
        assert sent == {"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": 1.0}  # clipped to [-1, 1]
        assert robot.get_observation()["ee_x"] > x0 + 0.05  # moved forward
        first_image = obs[CAMERA]
        robot.start_episode(1_000_007)
        assert robot.scene_seed == 1_000_007 and robot.scene_split == "heldout" and robot.episode_index == 1
        assert not np.array_equal(robot.get_observation()[CAMERA], first_image)
        robot.start_episode(3)
        np.testing.assert_array_equal(robot.get_observation()[CAMERA], first_image)  # same seed, same scene
        assert robot.environment_state().shape == (len(robot.environment_state_names),)
    finally:
        robot.disconnect()
    assert not robot.is_connected


def test_scripted_teleop_finds_the_connected_robot_and_follows_its_episodes():
    robot = SimSawyer(SimSawyerConfig(scene_seed=5))
    teleop = ScriptedTeleop(ScriptedTeleopConfig(policy="random", seed=1))
    robot.connect()
    try:
        teleop.connect()  # no attach(): found among the connected sim robots, as under lerobot-record
        a = teleop.get_action()
        assert set(a) == set(ACTION_NAMES) and all(-1 <= v <= 1 for v in a.values())
        robot.start_episode(6)
        b = teleop.get_action()  # a new episode re-seeds the policy: seed + episode index
        assert a != b
    finally:
        teleop.disconnect()
        robot.disconnect()


def test_scripted_teleop_without_a_sim_robot_says_what_it_needs():
    from val_lerobot.errors import UserError

    with pytest.raises(UserError, match="needs a connected val_sim_sawyer robot"):
        ScriptedTeleop(ScriptedTeleopConfig()).connect()


def test_lerobot_record_records_our_robot_and_teleop_headless(tmp_path, monkeypatch):
    root = tmp_path / "ds"
    argv = [
        "lerobot-record",
        "--robot.discover_packages_path=val_lerobot.robots",
        "--robot.type=val_sim_sawyer",
        "--robot.scene_seed=11",
        "--teleop.discover_packages_path=val_lerobot.teleoperators",
        "--teleop.type=val_scripted",
        "--teleop.policy=play",
        "--dataset.repo_id=local/x",
        f"--dataset.root={root}",
        "--dataset.single_task=play",
        "--dataset.fps=10",
        "--dataset.num_episodes=1",
        "--dataset.episode_time_s=1",
        "--dataset.reset_time_s=0",
        "--dataset.vcodec=h264",  # lerobot-record drops images unless video=true; libsvtav1 needs >= 64 px
        "--dataset.push_to_hub=false",
        "--display_data=false",
        "--play_sounds=false",
    ]
    # LeRobot's own entry point, unchanged, in this process (a subprocess would re-import torch & co.)
    from lerobot.scripts import lerobot_record

    monkeypatch.setattr(sys, "argv", argv)
    lerobot_record.main()

    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/x", root=root, video_backend="pyav")
    assert ds.num_episodes == 1 and 5 <= ds.num_frames <= 10
    assert ds.meta.robot_type == "val_sim_sawyer"
    assert ds.features[OBS_STATE]["names"] == STATE_NAMES
    assert ds.features[ACTION]["names"] == ACTION_NAMES
    assert ds.features[OBS_IMAGE]["dtype"] == "video" and tuple(ds.features[OBS_IMAGE]["shape"]) == (48, 48, 3)
    frame = ds[0]
    assert frame[OBS_IMAGE].shape == (3, 48, 48) and frame["task"] == "play"
    actions = np.stack([ds[i][ACTION].numpy() for i in range(ds.num_frames)])
    assert np.all(np.abs(actions) <= 1) and np.abs(actions[:, :3]).max() > 0.1  # the play policy moved the arm
