"""The real Sawyer as a LeRobot `Robot`: end-effector velocity control over rosbridge, with safety.

Observation and action features are the simulator robot's (`val_lerobot.constants`), so data
recorded here trains with the same recipe:
- observation: `ee_x`, `ee_y`, `ee_z` (m, the grasp point in the robot base frame, by forward
  kinematics of the project's arm model at the measured joint positions), `gripper` (opening in
  [0, 1]), and the `front` camera frame (uint8, image_size x image_size x 3);
- action: `dx`, `dy`, `dz`, `gripper` in [-1, 1]; the translation `a * action_scale` is spread
  over one control period (velocity `a * action_scale * control_hz`), the gripper closes for
  positive values and opens for negative ones.

Lifecycle: `connect()` opens the bridge, waits for the robot's topics, checks the kinematic model
against the robot's own endpoint pose, enables the motors explicitly, starts the 100 Hz command
streamer and (by default) moves to the home posture. `reset_to_home()` does that move between
episodes. `disconnect()` (also on any exception inside send_action/get_observation, at interpreter
exit, and on garbage collection) commands zero velocity and closes the bridge. Safety faults from
the streamer (dropped websocket, stale joint states, joint limit) are raised as
`SawyerSafetyStop` by the next call.
"""

from __future__ import annotations

import atexit
import functools
import logging
import math
import time
import weakref
from typing import Any

import cv2
import numpy as np
from lerobot.cameras.utils import make_cameras_from_configs
from lerobot.robots import Robot
from lerobot.utils.errors import DeviceAlreadyConnectedError, DeviceNotConnectedError

from val_lerobot.constants import ACTION_NAMES, CAMERA, STATE_NAMES
from val_lerobot.robots import features as sawyer_features
from val_lerobot.errors import ArgsError, UserError
from val_lerobot.robots.sawyer import intera
from val_lerobot.robots.sawyer.bridge import InteraBridge
from val_lerobot.robots.sawyer.config_sawyer import SawyerConfig
from val_lerobot.robots.sawyer.kinematics import SawyerKinematics
from val_lerobot.robots.sawyer.safety import SawyerSafetyStop, limit_speed
from val_lerobot.robots.sawyer.streamer import CommandStreamer, StreamerLimits

logger = logging.getLogger(__name__)

_LIVE_ROBOTS: weakref.WeakSet = weakref.WeakSet()


@atexit.register
def _stop_all_at_exit() -> None:
    for robot in list(_LIVE_ROBOTS):
        try:
            robot.disconnect()
        except Exception:  # nosec B110 - best effort at interpreter exit
            pass


def square_resize(frame: np.ndarray, size: int) -> np.ndarray:
    """Centre-crop an HxWx3 frame to a square and resize it to size x size (uint8)."""
    h, w = frame.shape[:2]
    side = min(h, w)
    top, left = (h - side) // 2, (w - side) // 2
    crop = frame[top : top + side, left : left + side]
    if side != size:
        crop = cv2.resize(crop, (size, size), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(crop, dtype=np.uint8)


def _stop_on_error(method):
    """Command the arm to stop when the wrapped call raises (then re-raise)."""

    @functools.wraps(method)
    def wrapper(self: Sawyer, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except BaseException:
            self._emergency_stop()
            raise

    return wrapper


class Sawyer(Robot):
    """Rethink Sawyer behind rosbridge (see the module docstring)."""

    config_class = SawyerConfig
    name = "val_sawyer"

    def __init__(self, config: SawyerConfig):
        super().__init__(config)
        self.config = config
        self.cameras = make_cameras_from_configs(config.cameras)
        self.kinematics = SawyerKinematics()
        self.joint_names = self.kinematics.joint_names
        # The model's joint limits, tightened by the config's where given.
        self.joint_lower = self.kinematics.lower.copy()
        self.joint_upper = self.kinematics.upper.copy()
        if config.joint_lower is not None:
            self.joint_lower = np.maximum(self.joint_lower, np.asarray(config.joint_lower, dtype=np.float64))
        if config.joint_upper is not None:
            self.joint_upper = np.minimum(self.joint_upper, np.asarray(config.joint_upper, dtype=np.float64))
        margin = config.joint_limit_margin
        for name, q, lo, hi in zip(self.joint_names, config.home_joint_positions, self.joint_lower, self.joint_upper):
            if not lo + margin <= q <= hi - margin:
                raise ArgsError(
                    f"robot.home_joint_positions: {name} = {q:g} rad is outside its limits [{lo:.3f}, {hi:.3f}] rad "
                    f"less the {margin:g} rad margin"
                )
        self.bridge: InteraBridge | None = None
        self.streamer: CommandStreamer | None = None
        self._connected = False
        self._gripper_target: float | None = None
        self._gripper_sent_at = 0.0

    # --- features -------------------------------------------------------------------------
    @property
    def observation_features(self) -> dict:
        return sawyer_features.observation_features(self.config.image_size)

    @property
    def action_features(self) -> dict:
        return sawyer_features.action_features()

    @property
    def is_connected(self) -> bool:
        return self._connected

    @property
    def is_calibrated(self) -> bool:
        return True  # Intera calibrates its own joints; the workspace box is configuration

    def calibrate(self) -> None:
        pass

    def configure(self) -> None:
        pass

    # --- connect / disconnect -------------------------------------------------------------
    def connect(self, calibrate: bool = True) -> None:
        if self._connected:
            raise DeviceAlreadyConnectedError(f"{self} is already connected")
        cfg = self.config
        self.bridge = InteraBridge(cfg.host, cfg.port, cfg.topics, transport=cfg.transport, use_gripper=cfg.use_gripper)
        try:
            self.bridge.connect(cfg.connect_timeout_s)
            self.bridge.wait_for_state(cfg.topic_timeout_s)
            q = self._measured_q()
            self._check_model(q)
            self._enable()
            self.bridge.publish_command_timeout(cfg.robot_command_timeout_s)
            for cam in self.cameras.values():
                cam.connect()
            self.streamer = CommandStreamer(self.bridge, self.kinematics, self._limits())
            self.streamer.rot_hold = self.kinematics.ee_pose(q)[1]  # hold the orientation it has (homing updates it)
            self.streamer.start()
            self._connected = True
            _LIVE_ROBOTS.add(self)
            if cfg.home_on_connect:
                self.reset_to_home()
        except BaseException:
            self._teardown()
            raise
        logger.info("%s connected to rosbridge at %s", self, self.bridge.url)

    def _limits(self) -> StreamerLimits:
        cfg = self.config
        return StreamerLimits(
            command_hz=cfg.command_hz,
            action_hold_s=1.0 / cfg.control_hz,
            action_timeout_s=cfg.action_timeout_s,
            state_stale_s=cfg.state_stale_s,
            workspace_low=np.asarray(cfg.workspace_low, dtype=np.float64),
            workspace_high=np.asarray(cfg.workspace_high, dtype=np.float64),
            workspace_lookahead_s=cfg.workspace_lookahead_s,
            max_ee_speed=cfg.max_ee_speed,
            max_joint_speed=cfg.max_joint_speed,
            joint_lower=self.joint_lower,
            joint_upper=self.joint_upper,
            joint_limit_margin=cfg.joint_limit_margin,
            home_speed=cfg.home_speed,
            home_gain=cfg.home_gain,
            home_tolerance=cfg.home_tolerance,
            ik_damping=cfg.ik_damping,
            orientation_gain=cfg.orientation_gain,
            null_gain=cfg.null_gain,
            q_rest=np.asarray(cfg.home_joint_positions, dtype=np.float64),
        )

    def _measured_q(self) -> np.ndarray:
        state = self.bridge.joint_state(self.joint_names)
        if state is None:
            stamped = self.bridge.latest("joint_states")
            got = [] if stamped is None else stamped.value.get("name", [])
            raise UserError(
                f"joint_states on {self.config.topics.joint_states} lacks the arm joints {list(self.joint_names)} "
                f"(it names {got})"
            )
        return state[0]

    def _check_model(self, q: np.ndarray) -> None:
        """The model's right_hand position must agree with the robot's endpoint_state."""
        tol = self.config.model_check_tolerance_m
        if tol <= 0:
            return
        msg = self.bridge.latest("endpoint_state").value
        position = msg.get("pose", {}).get("position", {})
        measured = np.array([position.get(k, math.nan) for k in ("x", "y", "z")], dtype=np.float64)
        model, _ = self.kinematics.hand_pose(q)
        error = float(np.linalg.norm(model - measured))
        if not error <= tol:
            raise UserError(
                f"the arm model's right_hand position {np.round(model, 3).tolist()} differs from the robot's "
                f"{self.config.topics.endpoint_state} pose {np.round(measured, 3).tolist()} by {error:.3f} m "
                f"(> robot.model_check_tolerance_m={tol}): the kinematic model does not match this robot "
                "(wrong base frame or joint order?)"
            )

    def _enable(self) -> None:
        """Explicit enable: publish set_super_enable until the robot reports enabled."""
        cfg = self.config
        state = self.bridge.latest("robot_state").value
        if state.get("stopped"):
            raise UserError(
                f"the robot reports stopped on {cfg.topics.robot_state} (e-stop source {state.get('estop_source')}, "
                f"button {state.get('estop_button')}): release the e-stop and reset the robot before connecting"
            )
        deadline = time.monotonic() + cfg.enable_timeout_s
        while time.monotonic() < deadline:
            if self.bridge.latest("robot_state").value.get("enabled"):
                logger.info("robot enabled")
                return
            self.bridge.publish_enable(True)
            time.sleep(0.1)
        raise UserError(
            f"the robot did not report enabled on {cfg.topics.robot_state} within {cfg.enable_timeout_s:g} s after "
            f"publishing True on {cfg.topics.enable}; check the e-stop and the robot's status light"
        )

    def disconnect(self) -> None:
        if not self._connected and self.bridge is None:
            raise DeviceNotConnectedError(f"{self} is not connected")
        self._teardown()
        logger.info("%s disconnected", self)

    def _teardown(self) -> None:
        """Stop the arm, optionally disable it, release cameras and the bridge (idempotent)."""
        self._connected = False
        _LIVE_ROBOTS.discard(self)
        if self.streamer is not None:
            self.streamer.shutdown()
        if self.bridge is not None:
            if self.config.disable_on_disconnect:
                self.bridge.publish_enable(False)
            self.bridge.close()
        for cam in self.cameras.values():
            try:
                if cam.is_connected:
                    cam.disconnect()
            except Exception as exc:  # a camera error must not stop the rest of the teardown
                logger.warning("disconnecting camera %s: %s", cam, exc)
        self.streamer = None
        self.bridge = None

    def _emergency_stop(self) -> None:
        if self.streamer is not None:
            try:
                self.streamer.stop(wait=0.2)
            except Exception:  # nosec B110 - stopping is best effort; the robot's timeout is the backstop
                pass

    # --- running --------------------------------------------------------------------------
    def _check_running(self) -> None:
        if not self._connected or self.streamer is None:
            raise DeviceNotConnectedError(f"{self} is not connected")
        if self.streamer.fault is not None:
            raise self.streamer.fault
        if self.bridge.lost_reason is not None:
            raise SawyerSafetyStop(f"{self.bridge.lost_reason}: arm stopped (Intera holds it after its command timeout)")

    @_stop_on_error
    def get_observation(self) -> dict[str, Any]:
        self._check_running()
        q = self._measured_q()
        p, _ = self.kinematics.ee_pose(q)
        obs: dict[str, Any] = {STATE_NAMES[0]: float(p[0]), STATE_NAMES[1]: float(p[1]), STATE_NAMES[2]: float(p[2])}
        obs[STATE_NAMES[3]] = self._gripper_opening()
        for key, cam in self.cameras.items():
            frame = cam.read_latest()  # newest frame, no wait (TimeoutError if older than 0.5 s)
            if key == CAMERA:
                frame = square_resize(frame, self.config.image_size)
            obs[key] = frame
        return obs

    def _gripper_opening(self) -> float:
        """Measured opening in [0, 1] (commanded, without a gripper; 1.0 = open before any command)."""
        if self.config.use_gripper:
            stamped = self.bridge.latest("gripper_state")
            if stamped is not None:
                value = intera.io_signal_value(stamped.value, intera.GRIPPER_POSITION_RESPONSE_SIGNAL)
                if value is not None:
                    return float(np.clip(value / intera.GRIPPER_MAX_POSITION_M, 0.0, 1.0))
        return 1.0 if self._gripper_target is None else self._gripper_target

    @_stop_on_error
    def send_action(self, action: dict[str, Any]) -> dict[str, Any]:
        self._check_running()
        missing = [n for n in ACTION_NAMES if n not in action]
        if missing:
            raise UserError(f"action is missing {missing}; expected keys {ACTION_NAMES}")
        a = np.array([float(action[n]) for n in ACTION_NAMES], dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise UserError(f"action has a non-finite value: {dict(zip(ACTION_NAMES, a.tolist()))}; arm stopped")
        a = np.clip(a, -1.0, 1.0)
        cfg = self.config
        v = limit_speed(a[:3] * cfg.action_scale * cfg.control_hz, cfg.max_ee_speed)
        self.streamer.set_ee_velocity(v)
        self._command_gripper(float(a[3]))
        sent = v / (cfg.action_scale * cfg.control_hz)
        return {**{n: float(x) for n, x in zip(ACTION_NAMES[:3], sent)}, ACTION_NAMES[3]: float(a[3])}

    def _command_gripper(self, g: float) -> None:
        """Gripper action g in [-1, 1] -> opening (1 - g) / 2; sent when it changes (or every 1 s)."""
        target = (1.0 - g) / 2.0
        now = time.monotonic()
        changed = self._gripper_target is None or abs(target - self._gripper_target) > 0.05
        if changed or now - self._gripper_sent_at > 1.0:
            self.bridge.publish_gripper(target * intera.GRIPPER_MAX_POSITION_M)
            self._gripper_target = target
            self._gripper_sent_at = now

    @_stop_on_error
    def reset_to_home(self) -> None:
        """Move to the home posture (joint space, bounded speed) and open the gripper; blocks until there."""
        self._check_running()
        cfg = self.config
        self._command_gripper(-1.0)
        self.streamer.go_to(np.asarray(cfg.home_joint_positions, dtype=np.float64))
        deadline = time.monotonic() + cfg.home_timeout_s
        while not self.streamer.home_reached.wait(0.05):
            if self.streamer.fault is not None:
                raise self.streamer.fault
            if time.monotonic() > deadline:
                q = self._measured_q()
                raise SawyerSafetyStop(
                    f"homing did not reach {cfg.home_joint_positions} within {cfg.home_timeout_s:g} s "
                    f"(joints at {np.round(q, 3).tolist()}): arm stopped"
                )
        self.streamer.idle.wait(0.5)
        self.streamer.rot_hold = self.kinematics.ee_pose(self._measured_q())[1]

    def stop(self) -> None:
        """Command zero velocity now (streaming then ends until the next action)."""
        if self.streamer is not None:
            self.streamer.stop()
