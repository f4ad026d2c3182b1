"""Sawyer kinematics from the project's own MJCF arm (one model for the simulator and the robot).

The arm-only model is the simulator's arm (`val_lerobot.sim.arm`) mounted at the origin, so its
world frame is the robot's `base` frame in which Intera reports the endpoint pose. MuJoCo gives
forward kinematics (`mj_kinematics`) and the end-effector Jacobian (`mj_jacSite`) at measured joint
positions; `joint_velocities` turns a desired end-effector linear velocity into joint velocities
by damped least squares on the full 6-D twist, with the angular part a proportional correction
towards a held orientation (so the gripper keeps pointing the way it pointed when the hold began),
and a null-space pull towards a rest posture so the redundant seventh joint does not drift.
"""

from __future__ import annotations

import threading

import mujoco
import numpy as np

from val_lerobot.robots.sawyer.intera import ARM_JOINT_NAMES


def arm_mjcf() -> str:
    """MJCF of the project's Sawyer arm alone (no scene, no mocap weld), base at the origin."""
    from val_lerobot.sim import arm

    return (
        '<mujoco model="sawyer_kinematics"><compiler angle="radian"/>'
        f"<default>{arm.arm_defaults()}</default>"
        f"<worldbody>{arm.arm_body()}</worldbody></mujoco>"
    )


def _ee_site_name() -> str:
    from val_lerobot.sim import arm

    return arm.EE_SITE


def _hand_body_name() -> str:
    from val_lerobot.sim import arm

    return arm.HAND_BODY


def orientation_error(rot: np.ndarray, rot_target: np.ndarray) -> np.ndarray:
    """Axis-angle-like error e (3,) with rot advanced by e ~ rot_target: 0.5 * sum_i r_i x r*_i."""
    return 0.5 * (
        np.cross(rot[:, 0], rot_target[:, 0]) + np.cross(rot[:, 1], rot_target[:, 1]) + np.cross(rot[:, 2], rot_target[:, 2])
    )


class SawyerKinematics:
    """Forward kinematics, Jacobian and the velocity IK of the arm model (thread-safe)."""

    def __init__(self, mjcf: str | None = None, ee_site: str | None = None, hand_body: str | None = None):
        self.model = mujoco.MjModel.from_xml_string(mjcf or arm_mjcf())
        self.data = mujoco.MjData(self.model)
        self._lock = threading.Lock()
        self.ee_site = ee_site or _ee_site_name()
        self.hand_body = hand_body or _hand_body_name()
        self.site_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, self.ee_site)
        self.hand_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, self.hand_body)
        if self.site_id < 0 or self.hand_id < 0:
            raise ValueError(f"arm model lacks site {self.ee_site!r} or body {self.hand_body!r}")
        self.joint_names = ARM_JOINT_NAMES
        joint_ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in self.joint_names]
        if min(joint_ids) < 0:
            raise ValueError(f"arm model lacks one of the joints {self.joint_names}")
        self.qpos_adr = np.array([self.model.jnt_qposadr[j] for j in joint_ids])
        self.dof_adr = np.array([self.model.jnt_dofadr[j] for j in joint_ids])
        self.lower = np.array([self.model.jnt_range[j][0] for j in joint_ids])
        """Lower joint limits of the model (rad), in joint_names order."""
        self.upper = np.array([self.model.jnt_range[j][1] for j in joint_ids])
        """Upper joint limits of the model (rad)."""
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))

    def _set(self, q: np.ndarray) -> None:
        self.data.qpos[self.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)

    def ee_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """End-effector (grasp point) position (3,) and rotation matrix (3, 3) in the base frame."""
        with self._lock:
            self._set(np.asarray(q, dtype=np.float64))
            return self.data.site_xpos[self.site_id].copy(), self.data.site_xmat[self.site_id].reshape(3, 3).copy()

    def hand_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """right_hand flange position (3,) and quaternion (w, x, y, z): what Intera's endpoint_state reports."""
        with self._lock:
            self._set(np.asarray(q, dtype=np.float64))
            return self.data.xpos[self.hand_id].copy(), self.data.xquat[self.hand_id].copy()

    def jacobian(self, q) -> np.ndarray:
        """(6, 7) site Jacobian: rows 0-2 linear, 3-5 angular velocity, in the base frame."""
        with self._lock:
            self._set(np.asarray(q, dtype=np.float64))
            mujoco.mj_comPos(self.model, self.data)
            mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site_id)
            return np.vstack([self._jacp[:, self.dof_adr], self._jacr[:, self.dof_adr]])

    def joint_velocities(
        self,
        q,
        v_linear,
        rot_target: np.ndarray | None,
        *,
        damping: float = 0.02,
        orientation_gain: float = 2.0,
        q_rest: np.ndarray | None = None,
        null_gain: float = 0.5,
    ) -> np.ndarray:
        """Joint velocities (7,) that move the ee at v_linear (m/s) while holding rot_target.

        qdot = J^T (J J^T + lambda^2 I)^-1 [v; w] + (I - J^+ J) k_null (q_rest - q),
        w = k_ori * orientation_error(R, R*)   (damped least squares; lambda = damping).
        """
        q = np.asarray(q, dtype=np.float64)
        jac = self.jacobian(q)
        _, rot = self.ee_pose(q)
        omega = np.zeros(3) if rot_target is None else orientation_gain * orientation_error(rot, rot_target)
        twist = np.concatenate([np.asarray(v_linear, dtype=np.float64), omega])
        jjt = jac @ jac.T + (damping**2) * np.eye(6)
        jac_pinv = jac.T @ np.linalg.solve(jjt, np.eye(6))  # (7, 6)
        qdot = jac_pinv @ twist
        if q_rest is not None and null_gain > 0:
            null_proj = np.eye(len(q)) - jac_pinv @ jac
            qdot = qdot + null_proj @ (null_gain * (np.asarray(q_rest) - q))
        return qdot
