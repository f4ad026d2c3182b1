"""The Intera (Sawyer, ROS 1) topics and messages the driver uses, as rosbridge JSON dicts.

Written from the public message definitions of `intera_core_msgs` (Intera SDK 5.x):

- `sensor_msgs/JointState` on /robot/joint_states: `name[]`, `position[]`, `velocity[]`,
  `effort[]`; the arm joints are `right_j0` ... `right_j6` (the list also holds `head_pan`,
  and on some robots the gripper, so the driver indexes by name).
- `intera_core_msgs/EndpointState` on /robot/limb/right/endpoint_state: `header`, `pose`
  (of the `right_hand` flange in the robot's `base` frame), `twist`, `wrench`, `valid`.
- `intera_core_msgs/JointCommand` on /robot/limb/right/joint_command: `header`, `mode`,
  `names[]`, `position[]`, `velocity[]`, `acceleration[]`, `effort[]`; modes
  POSITION_MODE=1, VELOCITY_MODE=2, TORQUE_MODE=3, TRAJECTORY_MODE=4. In velocity mode the
  robot drops back to holding its position when no command arrives within the command
  timeout (`std_msgs/Float64` on /robot/limb/right/joint_command_timeout; 0.2 s by default).
- `intera_core_msgs/AssemblyState` on /robot/state: `homed`, `ready`, `enabled`, `stopped`,
  `error`, `lowVoltage`, `estop_button`, `estop_source`. Enabling: `std_msgs/Bool` True on
  /robot/set_super_enable until `enabled` reads True.
- The electric gripper is an IO device: `intera_core_msgs/IOComponentCommand` (`time`, `op`,
  `args`: a JSON string) on /io/end_effector/right_gripper/command with op "set" and args
  `{"signals": {"position_m": {"format": {"type": "float"}, "data": [metres]}}}`, and
  `intera_core_msgs/IODeviceStatus` on /io/end_effector/right_gripper/state whose
  `signals[]` entries carry `name`, `format` and `data` (JSON strings), e.g.
  `position_response_m`.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

ARM_JOINT_NAMES = tuple(f"right_j{i}" for i in range(7))
"""Intera's names of the seven arm joints, base to wrist (the project's MJCF uses the same)."""

POSITION_MODE = 1
VELOCITY_MODE = 2

GRIPPER_MAX_POSITION_M = 0.041667
"""Opening of the Rethink electric gripper at fully open (m), as the Intera SDK defines it."""
GRIPPER_POSITION_SIGNAL = "position_m"
GRIPPER_POSITION_RESPONSE_SIGNAL = "position_response_m"


@dataclass
class InteraTopics:
    """Topic names and message types on the robot (defaults: a stock Sawyer with Intera 5)."""

    joint_states: str = "/robot/joint_states"
    """sensor_msgs/JointState of every joint, published by the robot at ~100 Hz."""
    endpoint_state: str = "/robot/limb/right/endpoint_state"
    """intera_core_msgs/EndpointState of the right_hand flange."""
    joint_command: str = "/robot/limb/right/joint_command"
    """intera_core_msgs/JointCommand the driver streams (velocity mode)."""
    joint_command_timeout: str = "/robot/limb/right/joint_command_timeout"
    """std_msgs/Float64: seconds without a command after which the robot holds position."""
    robot_state: str = "/robot/state"
    """intera_core_msgs/AssemblyState (enabled, stopped, error, e-stop)."""
    enable: str = "/robot/set_super_enable"
    """std_msgs/Bool: True enables the motors, False disables them."""
    gripper_command: str = "/io/end_effector/right_gripper/command"
    """intera_core_msgs/IOComponentCommand for the electric gripper."""
    gripper_state: str = "/io/end_effector/right_gripper/state"
    """intera_core_msgs/IODeviceStatus of the electric gripper."""


TYPE_JOINT_STATE = "sensor_msgs/JointState"
TYPE_ENDPOINT_STATE = "intera_core_msgs/EndpointState"
TYPE_JOINT_COMMAND = "intera_core_msgs/JointCommand"
TYPE_FLOAT64 = "std_msgs/Float64"
TYPE_BOOL = "std_msgs/Bool"
TYPE_ASSEMBLY_STATE = "intera_core_msgs/AssemblyState"
TYPE_IO_COMMAND = "intera_core_msgs/IOComponentCommand"
TYPE_IO_STATUS = "intera_core_msgs/IODeviceStatus"


def ros_time(t: float | None = None) -> dict[str, int]:
    """A ROS 1 `time` as rosbridge encodes it: {"secs", "nsecs"}."""
    t = time.time() if t is None else t
    secs = int(t)
    return {"secs": secs, "nsecs": int(round((t - secs) * 1e9)) % 1_000_000_000}


def header(frame_id: str = "", t: float | None = None) -> dict:
    return {"seq": 0, "stamp": ros_time(t), "frame_id": frame_id}


def joint_velocity_command(names: tuple[str, ...] | list[str], velocities) -> dict:
    """An intera_core_msgs/JointCommand in VELOCITY_MODE (rad/s per named joint)."""
    return {
        "header": header(),
        "mode": VELOCITY_MODE,
        "names": list(names),
        "position": [],
        "velocity": [float(v) for v in velocities],
        "acceleration": [],
        "effort": [],
    }


def joint_position_command(names: tuple[str, ...] | list[str], positions) -> dict:
    """An intera_core_msgs/JointCommand in POSITION_MODE (rad): used to hold the arm where it is."""
    return {
        "header": header(),
        "mode": POSITION_MODE,
        "names": list(names),
        "position": [float(p) for p in positions],
        "velocity": [],
        "acceleration": [],
        "effort": [],
    }


def gripper_position_command(position_m: float) -> dict:
    """An intera_core_msgs/IOComponentCommand setting the gripper opening (m)."""
    args = {GRIPPER_POSITION_SIGNAL: {"format": {"type": "float"}, "data": [float(position_m)]}}
    return {"time": ros_time(), "op": "set", "args": json.dumps({"signals": args})}


def joint_state_by_name(msg: dict, names: tuple[str, ...]) -> tuple[list[float], list[float]] | None:
    """Positions and velocities of `names` from a JointState dict; None when any is absent."""
    index = {n: i for i, n in enumerate(msg.get("name", []))}
    if any(n not in index for n in names):
        return None
    position = msg.get("position", [])
    velocity = msg.get("velocity", [])
    q = [float(position[index[n]]) for n in names]
    qd = [float(velocity[index[n]]) if index[n] < len(velocity) else 0.0 for n in names]
    return q, qd


def io_signal_value(msg: dict, signal: str) -> float | None:
    """The first data value of `signal` in an IODeviceStatus dict, or None."""
    for entry in msg.get("signals", []):
        if entry.get("name") == signal:
            data = entry.get("data", "[]")
            values = json.loads(data) if isinstance(data, str) else data
            return float(values[0]) if values else None
    return None
