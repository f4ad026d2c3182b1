"""The real-Sawyer driver in whole processes: a clean stop on Ctrl-C, and LeRobot's own lerobot-record."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

from val_lerobot.testing.signals import interruptible

REPO = Path(__file__).resolve().parents[3]

# A driver loop with no cleanup of its own: stopping the arm on Ctrl-C is the driver's job.
_LOOP = """
import sys, time
from val_lerobot.robots.sawyer import Sawyer, SawyerConfig
from val_lerobot.testing.synthetic_camera import SyntheticCameraConfig

robot = Sawyer(SawyerConfig(host="127.0.0.1", port=int(sys.argv[1]), cameras={"front": SyntheticCameraConfig()},
                            action_timeout_s=5.0, home_on_connect=False,
                            workspace_low=[0.0, -0.5, -0.5], workspace_high=[1.0, 0.5, 0.5]))
robot.connect()
print("connected", flush=True)
while True:
    robot.send_action({"dx": 0.2, "dy": 0.0, "dz": 0.0, "gripper": -1.0})
    robot.streamer.limits.action_hold_s = 10.0  # keep moving between actions, so only a stop stops it
    time.sleep(0.2)
"""

# A headless teleoperator for lerobot-record: slow sinusoidal end-effector motion.
_TELEOP = '''
import math, time
from dataclasses import dataclass
from lerobot.teleoperators import Teleoperator, TeleoperatorConfig
import val_lerobot.testing.synthetic_camera  # registers the camera type used on the command line


@TeleoperatorConfig.register_subclass("sawyer_test_sine")
@dataclass
class SineTeleopConfig(TeleoperatorConfig):
    amplitude: float = 0.5


class SineTeleop(Teleoperator):
    config_class = SineTeleopConfig
    name = "sawyer_test_sine"

    def __init__(self, config):
        super().__init__(config)
        self.config = config
        self._on = False
        self._t0 = time.monotonic()

    action_features = property(lambda self: {k: float for k in ("dx", "dy", "dz", "gripper")})
    feedback_features = property(lambda self: {})
    is_connected = property(lambda self: self._on)
    is_calibrated = property(lambda self: True)

    def connect(self, calibrate=True):
        self._on = True

    def calibrate(self):
        pass

    def configure(self):
        pass

    def get_action(self):
        t = time.monotonic() - self._t0
        return {"dx": self.config.amplitude * math.sin(2 * math.pi * 0.5 * t), "dy": 0.0, "dz": 0.0, "gripper": -1.0}

    def send_feedback(self, feedback):
        pass

    def disconnect(self):
        self._on = False
'''


def _env(extra_path: Path | None = None) -> dict:
    env = dict(os.environ)
    paths = [str(REPO)] + ([str(extra_path)] if extra_path else [])
    env["PYTHONPATH"] = os.pathsep.join(paths + [env.get("PYTHONPATH", "")])
    return env


def test_ctrl_c_stops_the_arm(server, tmp_path, h):
    script = tmp_path / "loop.py"
    script.write_text(_LOOP)
    proc = subprocess.Popen(
        [sys.executable, str(script), str(server.port)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(),
        preexec_fn=interruptible,
    )
    try:
        assert proc.stdout.readline().strip() == "connected", proc.stderr.read()
        assert h.wait_until(lambda: len(server.velocity_commands()) > 20, 10.0)
        assert np.max(np.abs(server.velocity_commands()[-1].velocity)) > 0.01  # moving
        proc.send_signal(signal.SIGINT)
        t_signal = time.monotonic()
        proc.wait(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0 and "KeyboardInterrupt" in proc.stderr.read()
    last = server.velocity_commands()[-1]
    assert np.allclose(last.velocity, 0.0), "the last command before exit must be zero velocity"
    # The stop came with the exit, not from the robot's command timeout or the 5 s watchdog.
    assert last.t - t_signal < 2.0
    assert server.n_clients == 0  # the websocket was closed


def test_lerobot_record_with_the_robot_type(server, tmp_path):
    plugin = tmp_path / "plugins" / "sawyer_test_teleop"
    plugin.mkdir(parents=True)
    (plugin / "__init__.py").write_text(textwrap.dedent(_TELEOP))
    root = tmp_path / "dataset"
    cmd = [
        str(Path(sys.executable).with_name("lerobot-record")),
        "--robot.discover_packages_path=val_lerobot.robots",
        "--robot.type=val_sawyer",
        "--robot.host=127.0.0.1",
        f"--robot.port={server.port}",
        "--robot.cameras={front: {type: val_synthetic, width: 64, height: 48, fps: 30}}",
        "--robot.workspace_low=[0.2, -0.3, -0.2]",
        "--robot.workspace_high=[0.8, 0.5, 0.5]",
        "--teleop.discover_packages_path=sawyer_test_teleop",
        "--teleop.type=sawyer_test_sine",
        "--dataset.repo_id=local/sawyer_bridge_test",
        f"--dataset.root={root}",
        "--dataset.single_task=play",
        "--dataset.fps=5",
        "--dataset.num_episodes=1",
        "--dataset.episode_time_s=2",
        "--dataset.reset_time_s=0",
        "--dataset.video=true",  # lerobot-record drops camera features when video=false
        "--dataset.push_to_hub=false",
        "--display_data=false",
        "--play_sounds=false",
    ]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=_env(tmp_path / "plugins"))
    assert result.returncode == 0, result.stderr[-3000:]
    assert len(server.velocity_commands()) > 50  # the arm was driven through the bridge

    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/sawyer_bridge_test", root=root)
    assert ds.meta.total_episodes == 1 and 8 <= ds.meta.total_frames <= 11
    assert ds.meta.features["observation.state"]["names"] == ["ee_x", "ee_y", "ee_z", "gripper"]
    assert ds.meta.features["action"]["names"] == ["dx", "dy", "dz", "gripper"]
    assert tuple(ds.meta.features["observation.images.front"]["shape"]) == (48, 48, 3)
    xs = np.array([float(row[0]) for row in ds.hf_dataset["observation.state"]])  # no video decoding
    assert xs.max() - xs.min() > 0.01  # the recorded end-effector position moved
