"""Configuration of the real Sawyer robot plugin (`--robot.type=val_sawyer`).

Every safety limit lives here with a conservative default; calibrate the workspace box for your
table before the first run (docs/real_robot.md, "Calibrating the workspace box").
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.cameras import CameraConfig
from lerobot.cameras.opencv import OpenCVCameraConfig
from lerobot.robots import RobotConfig

from val_lerobot.constants import ACTION_SCALE, CAMERA, CONTROL_HZ, IMAGE_SIZE
from val_lerobot.errors import ArgsError
from val_lerobot.robots.sawyer.intera import InteraTopics

SAWYER_NEUTRAL = [0.0, -1.18, 0.0, 2.18, 0.0, 0.57, 3.3]
"""Intera's neutral posture of right_j0 ... right_j6 (rad): gripper pointing down in front of the robot."""


def _default_cameras() -> dict[str, CameraConfig]:
    return {CAMERA: OpenCVCameraConfig(index_or_path=0, fps=30, width=640, height=480)}


@RobotConfig.register_subclass("val_sawyer")
@dataclass
class SawyerConfig(RobotConfig):
    """A Rethink Sawyer (Intera 5, ROS 1) reached through rosbridge, driven by end-effector velocity."""

    # --- connection ---------------------------------------------------------------------
    host: str = "localhost"
    """Host name or IP of the machine running rosbridge_server (the robot's ROS 1 machine)."""
    port: int = 9090
    """rosbridge websocket port (rosbridge_websocket.launch listens on 9090 by default)."""
    transport: str = "twisted"
    """roslibpy transport: "twisted" (its default; the tested one) or "asyncio" (smoke-tested by hand only; one transport per process)."""
    topics: InteraTopics = field(default_factory=InteraTopics)
    """Intera topic names; change them only for a non-standard robot setup."""
    connect_timeout_s: float = 5.0
    """Seconds to wait for the websocket to open before reporting rosbridge unreachable."""
    topic_timeout_s: float = 3.0
    """Seconds to wait for the first joint_states / endpoint_state / robot state / gripper state."""
    enable_timeout_s: float = 3.0
    """Seconds to wait for the robot to report enabled after /robot/set_super_enable."""

    # --- observations -------------------------------------------------------------------
    cameras: dict[str, CameraConfig] = field(default_factory=_default_cameras)
    """LeRobot camera configs (opencv / intelrealsense); the one named "front" is the policy's camera."""
    image_size: int = IMAGE_SIZE
    """Frames are centre-cropped to a square and resized to image_size x image_size."""
    use_gripper: bool = True
    """Drive the electric gripper (and require its state topic)."""

    # --- control ------------------------------------------------------------------------
    control_hz: float = CONTROL_HZ
    """Policy rate: an action's translation is spread over 1 / control_hz seconds."""
    action_scale: float = ACTION_SCALE
    """Metres of end-effector translation per step for an action component of 1.0."""
    command_hz: float = 100.0
    """Rate of the joint velocity command stream (Intera needs one at least every ~0.2 s)."""
    robot_command_timeout_s: float = 0.2
    """Published on joint_command_timeout: the robot holds position when commands stop this long."""
    ik_damping: float = 0.02
    """Damped-least-squares damping of the velocity IK."""
    orientation_gain: float = 2.0
    """Proportional gain (1/s) of the orientation hold."""
    null_gain: float = 0.5
    """Null-space gain (1/s) pulling the redundant joint towards the home posture."""

    # --- safety -------------------------------------------------------------------------
    workspace_low: list[float] = field(default_factory=lambda: [0.35, -0.20, 0.00])
    """Lower corner (x, y, z) of the end-effector box in the robot base frame (m). Calibrate it."""
    workspace_high: list[float] = field(default_factory=lambda: [0.80, 0.35, 0.35])
    """Upper corner (x, y, z) of the end-effector box (m)."""
    workspace_lookahead_s: float = 0.05
    """A velocity is zeroed on an axis when it would leave the box within this many seconds."""
    max_ee_speed: float = 0.25
    """Limit on the end-effector linear speed (m/s)."""
    max_joint_speed: float = 1.0
    """Limit on every joint's speed (rad/s); Sawyer's own limits are 1.7-3.5 rad/s."""
    joint_limit_margin: float = 0.05
    joint_lower: list[float] | None = None
    """Tighter lower joint limits (rad, right_j0..6) than the arm model's; None = the model's."""
    joint_upper: list[float] | None = None
    """Tighter upper joint limits (rad, right_j0..6) than the arm model's; None = the model's."""
    """Stop when a joint comes this close (rad) to a limit and the command pushes further."""
    action_timeout_s: float = 0.35
    """Watchdog: zero velocity when no action arrives within this many seconds."""
    state_stale_s: float = 0.5
    """Stop when the newest joint_states message is older than this (s)."""
    model_check_tolerance_m: float = 0.03
    """Refuse to run when the model's right_hand position and the robot's endpoint_state differ by more (m); 0 skips."""

    # --- homing -------------------------------------------------------------------------
    home_joint_positions: list[float] = field(default_factory=lambda: list(SAWYER_NEUTRAL))
    """Joint posture (rad) reset_to_home() moves to between episodes."""
    home_on_connect: bool = True
    """Move to the home posture right after connecting and enabling."""
    home_speed: float = 0.4
    """Joint speed limit (rad/s) of the homing motion."""
    home_gain: float = 1.5
    """Proportional gain (1/s) of the homing motion."""
    home_tolerance: float = 0.01
    """Homing is done when every joint is within this many rad of the home posture."""
    home_timeout_s: float = 30.0
    """Homing that takes longer is reported as an error."""
    disable_on_disconnect: bool = False
    """Disable the motors on disconnect (the arm is otherwise left enabled, holding its position)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if CAMERA not in self.cameras:
            raise ArgsError(
                f"robot.cameras must contain a camera named {CAMERA!r} (the policy's image); got {sorted(self.cameras)}"
            )
        for name in ("workspace_low", "workspace_high"):
            value = getattr(self, name)
            if len(value) != 3:
                raise ArgsError(f"robot.{name} must be 3 numbers (x, y, z in m), got {value}")
        if any(lo >= hi for lo, hi in zip(self.workspace_low, self.workspace_high)):
            raise ArgsError(f"robot.workspace_low {self.workspace_low} must be below workspace_high {self.workspace_high} on every axis")
        for name in ("joint_lower", "joint_upper"):
            value = getattr(self, name)
            if value is not None and len(value) != 7:
                raise ArgsError(f"robot.{name} must list 7 joint angles (rad, right_j0..6), got {value}")
        if len(self.home_joint_positions) != 7:
            raise ArgsError(f"robot.home_joint_positions must list 7 joint angles (rad), got {self.home_joint_positions}")
        positive = (
            "control_hz",
            "command_hz",
            "action_scale",
            "max_ee_speed",
            "max_joint_speed",
            "action_timeout_s",
            "state_stale_s",
            "home_speed",
            "connect_timeout_s",
            "topic_timeout_s",
        )
        for name in positive:
            if not getattr(self, name) > 0:
                raise ArgsError(f"robot.{name} must be > 0, got {getattr(self, name)}")
        if self.command_hz < 2.0 / self.robot_command_timeout_s:
            raise ArgsError(
                f"robot.command_hz={self.command_hz} is too slow for robot_command_timeout_s={self.robot_command_timeout_s}: "
                "stream at least two commands per timeout"
            )
        if self.action_timeout_s < 1.0 / self.control_hz:
            raise ArgsError(
                f"robot.action_timeout_s={self.action_timeout_s} is shorter than one control period (1/{self.control_hz} s): "
                "the watchdog would stop the arm between every two actions"
            )
        if self.transport not in ("twisted", "asyncio"):
            raise ArgsError(f'robot.transport must be "twisted" or "asyncio", got {self.transport!r}')
