"""The Rethink Sawyer arm and its two-finger parallel gripper, written as an MJCF fragment.

The kinematic chain follows Sawyer's published joint origins and limits (right_j0 ... right_j6,
then the hand flange): each joint's offset from its parent and the fixed rotation between
successive joint frames are the public URDF values, converted here from roll-pitch-yaw to
quaternions. Links are drawn with primitive geoms (capsules and cylinders) sized to the real
links; masses are approximate. Only the hand and fingers collide: the arm links are visual.

The end effector is controlled through a mocap body welded (site to site) to the grasp point
between the fingertips; gravity compensation on every arm body keeps the weld from sagging,
and mild joint springs towards the home posture keep the redundant seventh degree of freedom
from drifting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ARM_JOINTS = tuple(f"right_j{i}" for i in range(7))
"""Names of the seven revolute arm joints, base to wrist."""

FINGER_JOINTS = ("finger_l", "finger_r")
"""Names of the two finger slide joints (opening of each finger, m)."""

FINGER_TRAVEL = 0.04
"""Travel of each finger (m): the gripper opens to 2 * FINGER_TRAVEL between the pads."""

EE_SITE = "ee"
"""Grasp point between the fingertips; its frame is world-aligned when the gripper points down."""

MOCAP_BODY = "ee_target"
"""Mocap body the end effector is welded to."""

HAND_BODY = "right_hand"

CAMERA_HIDDEN_GROUP = 3
"""Geom group of the arm's links, joints and base and the hand's top disc. MuJoCo's renderers draw
groups 0-2 by default, so the scene camera shows the hand (its bridge and fingers) and not the arm
reaching towards it: the links' motion would otherwise be most of what a control step changes in the
image (docs/scene.md, "Visibility"). A geom's group decides only whether it is drawn: physics is unchanged."""

HAND_RGBA = "0.31 0.31 0.33 1"
"""Colour of the hand's bridge and fingers: a mid grey, 0.28 brighter than the near-black table, as scene
version 3's hand was than its table and about as far as version 2's dark hand was from its brown table.
A fainter hand would make every task's effect larger than a step of the hand in the latent, but the
latent would then lose where the hand is, and the policy sees only the latent (docs/scene.md,
"Visibility")."""


@dataclass(frozen=True)
class _Joint:
    name: str
    parent_offset: tuple[float, float, float]
    """Origin of this joint's frame in the parent link's frame (m)."""
    rpy: tuple[float, float, float]
    """Fixed rotation of this joint's frame relative to the parent (URDF roll, pitch, yaw)."""
    limits: tuple[float, float]
    """Joint range (rad)."""
    mass: float
    """Approximate mass of the child link (kg)."""
    link_to: tuple[float, float, float]
    """Where the drawn link body goes (next joint's origin, in this frame) for the capsule."""
    radius: float


_H = math.pi / 2

# Sawyer's chain (public URDF joint origins and limits of sawyer_description).
SAWYER_CHAIN: tuple[_Joint, ...] = (
    _Joint("right_j0", (0.0, 0.0, 0.08), (0.0, 0.0, 0.0), (-3.0503, 3.0503), 5.3, (0.081, 0.05, 0.237), 0.075),
    _Joint("right_j1", (0.081, 0.05, 0.237), (-_H, _H, 0.0), (-3.8095, 2.2736), 4.5, (0.0, -0.14, 0.1425), 0.07),
    _Joint("right_j2", (0.0, -0.14, 0.1425), (_H, 0.0, 0.0), (-3.0426, 3.0426), 1.7, (0.0, -0.042, 0.26), 0.06),
    _Joint("right_j3", (0.0, -0.042, 0.26), (-_H, 0.0, 0.0), (-3.0439, 3.0439), 2.5, (0.0, -0.125, -0.1265), 0.06),
    _Joint("right_j4", (0.0, -0.125, -0.1265), (_H, 0.0, 0.0), (-2.9761, 2.9761), 1.1, (0.0, 0.031, 0.275), 0.05),
    _Joint("right_j5", (0.0, 0.031, 0.275), (-_H, 0.0, 0.0), (-2.9761, 2.9761), 1.6, (0.0, -0.11, 0.1053), 0.05),
    _Joint("right_j6", (0.0, -0.11, 0.1053), (-_H, -0.17453, math.pi), (-4.7124, 4.7124), 0.3, (0.0, 0.0, 0.0245), 0.04),
)
HAND_OFFSET = ((0.0, 0.0, 0.0245), (0.0, 0.0, _H))
"""right_hand flange relative to right_l6 (offset, rpy)."""

HOME_GUESS = np.array([0.0, -1.18, 0.0, 2.18, 0.0, 0.57, -1.9], dtype=np.float64)
"""Starting point of the home-posture IK (elbow up, wrist down)."""


def rpy_to_quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw to a MuJoCo quaternion (w, x, y, z): R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def _f(v) -> str:
    return " ".join(f"{float(x):.6g}" for x in v)


def _link_geom(to: tuple[float, float, float], radius: float, rgba: str) -> str:
    """A visual capsule from the joint origin to `to` (skipped if too short)."""
    length = float(np.linalg.norm(to))
    if length < 1e-3:
        return ""
    return (
        f'<geom class="arm_visual" type="capsule" fromto="0 0 0 {_f(to)}" size="{radius * 0.8:.4g}" rgba="{rgba}"/>'
    )


def arm_defaults() -> str:
    """MJCF <default> classes of the arm and gripper."""
    return """
    <default class="arm">
      <joint damping="2.0" armature="0.1" stiffness="2.0" limited="true"/>
      <default class="arm_visual">
        <geom contype="0" conaffinity="0" group="%(hidden)d" density="0"/>
      </default>
      <default class="finger">
        <joint type="slide" damping="2.0" armature="0.01" stiffness="0" limited="true" range="0 %(travel)g"/>
        <geom type="box" friction="1.5 0.02 0.001" condim="4" solref="0.01 1" rgba="%(hand)s"/>
      </default>
    </default>
    """ % {"travel": FINGER_TRAVEL, "hidden": CAMERA_HIDDEN_GROUP, "hand": HAND_RGBA}


def arm_body(base_pos=(0.0, 0.0, 0.0)) -> str:
    """The arm, mounted at `base_pos` facing +x, as a nested MJCF body string."""
    red, dark = "0.62 0.06 0.06 1", "0.15 0.15 0.15 1"
    parts = [f'<body name="right_arm_base_link" pos="{_f(base_pos)}" childclass="arm" gravcomp="1">']
    parts.append('<inertial pos="0 0 0.05" mass="2.0" diaginertia="0.007 0.007 0.007"/>')
    parts.append(f'<geom class="arm_visual" type="cylinder" pos="0 0 0.04" size="0.09 0.04" rgba="{dark}"/>')
    depth = 1
    for j, colour in zip(SAWYER_CHAIN, [red, red, red, red, red, red, dark]):
        q = rpy_to_quat(*j.rpy)
        m = j.mass
        i = max(m * 0.004, 1e-4)
        parts.append(f'<body name="{j.name.replace("_j", "_l")}" pos="{_f(j.parent_offset)}" quat="{_f(q)}" gravcomp="1">')
        parts.append(f'<inertial pos="{_f(np.asarray(j.link_to) / 2)}" mass="{m}" diaginertia="{i} {i} {i}"/>')
        parts.append(f'<joint name="{j.name}" axis="0 0 1" range="{j.limits[0]} {j.limits[1]}"/>')
        parts.append(f'<geom class="arm_visual" type="cylinder" size="{j.radius:.4g} {j.radius * 0.9:.4g}" rgba="{colour}"/>')
        parts.append(_link_geom(j.link_to, j.radius, colour))
        depth += 1
    off, rpy = HAND_OFFSET
    parts.append(f'<body name="{HAND_BODY}" pos="{_f(off)}" quat="{_f(rpy_to_quat(*rpy))}" gravcomp="1">')
    parts.append(_gripper())
    parts.append("</body>")
    parts.append("</body>" * depth)
    return "\n".join(p for p in parts if p)


def _gripper() -> str:
    """Palm plus two parallel fingers sliding along the hand's y axis; fingers point along hand +z."""
    # Hand frame: z along the flange normal (towards the fingertips), fingers open along y.
    # The ee site is turned 180 degrees about x so that it is world-aligned when the hand points down.
    return f"""
      <inertial pos="0 0 0.04" mass="0.6" diaginertia="0.001 0.001 0.001"/>
      <geom type="cylinder" pos="0 0 0.01" size="0.04 0.01" rgba="{HAND_RGBA}" group="{CAMERA_HIDDEN_GROUP}"
            friction="1 0.02 0.001"/>
      <geom type="box" pos="0 0 0.035" size="0.02 0.055 0.015" rgba="{HAND_RGBA}" friction="1 0.02 0.001"/>
      <site name="{EE_SITE}" pos="0 0 0.1" quat="0 1 0 0" size="0.005" rgba="1 0 0 0" group="5"/>
      <body name="finger_l_link" pos="0 0.0 0.05" gravcomp="1">
        <inertial pos="0 0.006 0.03" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="{FINGER_JOINTS[0]}" class="finger" axis="0 1 0"/>
        <geom class="finger" pos="0 0.006 0.03" size="0.012 0.006 0.03"/>
      </body>
      <body name="finger_r_link" pos="0 0.0 0.05" gravcomp="1">
        <inertial pos="0 -0.006 0.03" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="{FINGER_JOINTS[1]}" class="finger" axis="0 -1 0"/>
        <geom class="finger" pos="0 -0.006 0.03" size="0.012 0.006 0.03"/>
      </body>
    """


def arm_extras(kp_finger: float = 400.0, finger_force: float = 20.0) -> str:
    """Mocap target, the weld, finger actuators and contact exclusions (MJCF top-level children)."""
    return f"""
  <equality>
    <weld name="ee_weld" site1="{MOCAP_BODY}_site" site2="{EE_SITE}" solref="0.04 1" solimp="0.9 0.95 0.001"/>
  </equality>
  <contact>
    <exclude body1="finger_l_link" body2="finger_r_link"/>
  </contact>
  <actuator>
    <position name="finger_l_act" joint="{FINGER_JOINTS[0]}" kp="{kp_finger}" ctrlrange="0 {FINGER_TRAVEL}" forcerange="-{finger_force} {finger_force}"/>
    <position name="finger_r_act" joint="{FINGER_JOINTS[1]}" kp="{kp_finger}" ctrlrange="0 {FINGER_TRAVEL}" forcerange="-{finger_force} {finger_force}"/>
  </actuator>
"""


def mocap_body(pos=(0.55, 0.0, 0.2)) -> str:
    """The mocap target (a worldbody child)."""
    return (
        f'<body name="{MOCAP_BODY}" mocap="true" pos="{_f(pos)}">'
        f'<site name="{MOCAP_BODY}_site" size="0.005" rgba="0 1 0 0" group="5"/></body>'
    )


def arm_qpos_adr(model) -> np.ndarray:
    """qpos addresses of the seven arm joints."""
    return np.array([model.jnt_qposadr[model.joint(n).id] for n in ARM_JOINTS])


def arm_dof_adr(model) -> np.ndarray:
    """dof addresses of the seven arm joints (columns of the arm Jacobian)."""
    return np.array([model.jnt_dofadr[model.joint(n).id] for n in ARM_JOINTS])


def solve_ik(model, target_pos, q_init, iters: int = 300, damping: float = 1e-3) -> np.ndarray:
    """Damped least-squares IK: arm angles putting the ee site at `target_pos`, world-aligned.

    Uses a scratch MjData, so the caller's state is untouched. Raises RuntimeError if the
    residual stays above 1 mm / 0.01 rad.
    """
    import mujoco

    data = mujoco.MjData(model)
    qadr, dadr = arm_qpos_adr(model), arm_dof_adr(model)
    lo, hi = model.jnt_range[[model.joint(n).id for n in ARM_JOINTS]].T
    q = np.array(q_init, dtype=np.float64)
    sid = model.site(EE_SITE).id
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    target = np.asarray(target_pos, dtype=np.float64)
    err = np.zeros(6)
    for _ in range(iters):
        data.qpos[qadr] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        err[:3] = target - data.site_xpos[sid]
        # Orientation error of the site frame against the identity (axis-angle, world frame).
        R = data.site_xmat[sid].reshape(3, 3)
        err[3:] = 0.5 * (np.cross(R[:, 0], [1, 0, 0]) + np.cross(R[:, 1], [0, 1, 0]) + np.cross(R[:, 2], [0, 0, 1]))
        if np.linalg.norm(err[:3]) < 1e-4 and np.linalg.norm(err[3:]) < 1e-3:
            break
        mujoco.mj_jacSite(model, data, jacp, jacr, sid)
        J = np.vstack([jacp[:, dadr], jacr[:, dadr]])
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), err)
        q = np.clip(q + dq, lo, hi)
    if np.linalg.norm(err[:3]) > 1e-3 or np.linalg.norm(err[3:]) > 1e-2:
        raise RuntimeError(f"home IK did not converge: position error {err[:3]}, orientation error {err[3:]}")
    return q
