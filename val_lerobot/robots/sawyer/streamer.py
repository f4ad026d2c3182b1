"""The command streamer: a background thread that turns the latest target into Intera joint commands.

Intera drops out of velocity mode when joint commands stop for longer than its command timeout
(~0.2 s), while a policy acts at 5 Hz; so one thread streams `intera_core_msgs/JointCommand`
velocity commands at `command_hz` (100 Hz by default), re-solving the velocity IK at each tick from
the newest measured joint positions, and applying every safety limit there:

- mode "velocity": the end-effector velocity set by the last action (for one control period, so
  an action moves the end effector by exactly action * action_scale; zero after that), filtered by the workspace box
  and the speed limit, mapped to joint velocities with the orientation held, clamped to the joint
  speed limit. The **watchdog**: when no new action arrives within `action_timeout_s`, the arm is
  commanded to zero velocity and streaming stops (Intera then holds the arm in place).
- mode "home": joint-space motion to the home posture at a bounded joint speed.
- mode "idle": nothing is published (the robot holds its position itself).

Any fault (the websocket dropped, joint states went stale, a joint at its limit being pushed further,
an exception in the loop) latches `fault` (a SawyerSafetyStop naming what and where), commands
zero velocity while the link is up, and ends the thread.
"""

from __future__ import annotations

import collections
import logging
import threading
import time
from dataclasses import dataclass

import numpy as np

from val_lerobot.robots.sawyer import intera
from val_lerobot.robots.sawyer.bridge import InteraBridge
from val_lerobot.robots.sawyer.kinematics import SawyerKinematics
from val_lerobot.robots.sawyer.safety import (
    SawyerSafetyStop,
    joint_limit_violation,
    limit_joint_speed,
    limit_speed,
    workspace_filter,
)

logger = logging.getLogger(__name__)

_ZERO_TICKS = 5
"""Zero-velocity commands sent when stopping, before streaming ends."""


@dataclass
class StreamerLimits:
    """The numbers the streamer enforces (copied from SawyerConfig)."""

    command_hz: float
    action_hold_s: float
    """How long one action's velocity is applied (one control period), then zero until the next."""
    action_timeout_s: float
    state_stale_s: float
    workspace_low: np.ndarray
    workspace_high: np.ndarray
    workspace_lookahead_s: float
    max_ee_speed: float
    max_joint_speed: float
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    joint_limit_margin: float
    home_speed: float
    home_gain: float
    home_tolerance: float
    ik_damping: float
    orientation_gain: float
    null_gain: float
    q_rest: np.ndarray


class CommandStreamer:
    """Streams joint velocity commands for one InteraBridge from a background thread."""

    def __init__(self, bridge: InteraBridge, kinematics: SawyerKinematics, limits: StreamerLimits):
        self.bridge = bridge
        self.kin = kinematics
        self.limits = limits
        self.names = kinematics.joint_names
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop_thread = threading.Event()
        self._mode = "idle"
        self._v_target = np.zeros(3)
        self._action_time = 0.0
        self._zero_ticks_left = 0
        self._q_goal: np.ndarray | None = None
        self.rot_hold: np.ndarray | None = None
        """Orientation (3x3) the end effector holds while moving; set by the robot after homing."""
        self.home_reached = threading.Event()
        self.idle = threading.Event()
        self.idle.set()
        self.fault: SawyerSafetyStop | None = None
        self.watchdog_trips = 0
        """How many times the action watchdog stopped the arm."""
        self.publish_times: collections.deque[float] = collections.deque(maxlen=4096)
        """time.monotonic() of recent joint commands (for the jitter benchmark)."""
        self.last_qdot = np.zeros(len(self.names))
        self._thread = threading.Thread(target=self._run, name="sawyer-command-streamer", daemon=True)

    # --- control from the robot (main thread) ---------------------------------------------
    def start(self) -> None:
        self._thread.start()

    def set_ee_velocity(self, v: np.ndarray) -> None:
        """Stream end-effector velocity v (m/s) until the next action or the watchdog."""
        with self._lock:
            self._v_target = np.asarray(v, dtype=np.float64).copy()
            self._action_time = time.monotonic()
            self._mode = "velocity"
            self.idle.clear()
        self._wake.set()

    def go_to(self, q_goal: np.ndarray) -> None:
        """Start a joint-space move to q_goal; `home_reached` is set on arrival."""
        with self._lock:
            self._q_goal = np.asarray(q_goal, dtype=np.float64).copy()
            self.home_reached.clear()
            self._mode = "home"
            self.idle.clear()
        self._wake.set()

    def stop(self, wait: float = 0.5) -> None:
        """Command zero velocity, then end streaming; waits up to `wait` s for it to be done."""
        with self._lock:
            if self._mode != "idle":
                self._mode = "stopping"
                self._zero_ticks_left = _ZERO_TICKS
        self._wake.set()
        if self._thread.is_alive():
            self.idle.wait(wait)

    def shutdown(self) -> None:
        """Stop the arm and end the thread."""
        self.stop()
        self._stop_thread.set()
        self._wake.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=2.0)

    @property
    def mode(self) -> str:
        return self._mode

    # --- the loop -------------------------------------------------------------------------
    def _run(self) -> None:
        period = 1.0 / self.limits.command_hz
        try:
            while not self._stop_thread.is_set():
                self._tick()
                if self.fault is not None:
                    break
                self._wake.wait(period)
                self._wake.clear()
        except Exception as exc:  # never leave the arm moving on a bug
            logger.exception("command streamer crashed")
            self._trip(SawyerSafetyStop(f"the Sawyer command streamer failed ({type(exc).__name__}: {exc}); arm stopped"))

    def _trip(self, fault: SawyerSafetyStop) -> None:
        zero = intera.joint_velocity_command(self.names, np.zeros(len(self.names)))
        link_up = self.bridge.publish_joint_command(zero)  # the stop goes out before the fault is visible
        self.fault = fault
        logger.error("%s", fault)
        for _ in range(_ZERO_TICKS - 1):
            if not link_up:
                break
            time.sleep(1.0 / self.limits.command_hz)
            link_up = self.bridge.publish_joint_command(zero)
        with self._lock:
            self._mode = "idle"
        self.idle.set()

    def _publish(self, qdot: np.ndarray) -> None:
        self.last_qdot = qdot
        if self.bridge.publish_joint_command(intera.joint_velocity_command(self.names, qdot)):
            self.publish_times.append(time.monotonic())

    def _tick(self) -> None:
        lim = self.limits
        if self.bridge.lost_reason is not None:
            self._trip(SawyerSafetyStop(f"{self.bridge.lost_reason}: arm stopped (Intera holds it after its command timeout)"))
            return
        with self._lock:
            mode = self._mode
        if mode == "idle":
            return
        now = time.monotonic()
        state = self.bridge.joint_state(self.names)
        if state is None or now - state[2] > lim.state_stale_s:
            age = "never" if state is None else f"{now - state[2]:.2f} s ago"
            self._trip(
                SawyerSafetyStop(
                    f"joint states on {self.bridge.topics.joint_states} from {self.bridge.url} are stale "
                    f"(last message: {age}; limit {lim.state_stale_s:g} s): arm stopped"
                )
            )
            return
        q = state[0]

        if mode == "stopping":
            self._publish(np.zeros(len(self.names)))
            with self._lock:
                self._zero_ticks_left -= 1
                if self._zero_ticks_left <= 0 and self._mode == "stopping":
                    self._mode = "idle"
                    self.idle.set()
            return

        if mode == "velocity":
            with self._lock:
                v_target, action_time = self._v_target.copy(), self._action_time
            if now - action_time > lim.action_timeout_s:
                self.watchdog_trips += 1
                logger.warning(
                    "watchdog: no action for %.2f s (limit %g s): arm commanded to zero velocity",
                    now - action_time,
                    lim.action_timeout_s,
                )
                with self._lock:
                    if self._mode == "velocity":
                        self._mode = "stopping"
                        self._zero_ticks_left = _ZERO_TICKS
                self._publish(np.zeros(len(self.names)))
                return
            if now - action_time > lim.action_hold_s:
                v_target = np.zeros(3)  # this action's displacement is done; keep streaming until the next
            p, _ = self.kin.ee_pose(q)
            v = workspace_filter(p, limit_speed(v_target, lim.max_ee_speed), lim.workspace_low, lim.workspace_high, lim.workspace_lookahead_s)
            qdot = self.kin.joint_velocities(
                q,
                v,
                self.rot_hold,
                damping=lim.ik_damping,
                orientation_gain=lim.orientation_gain,
                q_rest=lim.q_rest,
                null_gain=lim.null_gain,
            )
        else:  # home
            with self._lock:
                q_goal = self._q_goal
            error = q_goal - q
            if float(np.max(np.abs(error))) < lim.home_tolerance:
                self.home_reached.set()
                with self._lock:
                    if self._mode == "home":
                        self._mode = "stopping"
                        self._zero_ticks_left = _ZERO_TICKS
                self._publish(np.zeros(len(self.names)))
                return
            qdot = np.clip(lim.home_gain * error, -lim.home_speed, lim.home_speed)

        qdot = limit_joint_speed(qdot, lim.max_joint_speed)
        hit = joint_limit_violation(q, lim.joint_lower, lim.joint_upper, lim.joint_limit_margin, self.names)
        if hit is not None:
            i = self.names.index(hit.joint)
            pushing = qdot[i] > 0 if hit.side == "upper" else qdot[i] < 0
            if pushing:
                p, _ = self.kin.ee_pose(q)
                self._trip(
                    SawyerSafetyStop(
                        f"joint limit: {hit.joint} at {hit.position:.3f} rad is within {lim.joint_limit_margin:g} rad of "
                        f"its {hit.side} limit {hit.limit:.3f} rad (end effector at x={p[0]:.3f}, y={p[1]:.3f}, "
                        f"z={p[2]:.3f} m) and the command pushed further: arm stopped. Move it back with "
                        "reset_to_home() after reconnecting, or jog it by hand in zero-g mode."
                    )
                )
                return
        self._publish(qdot)
