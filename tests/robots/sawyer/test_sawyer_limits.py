"""The driver's safety limits and velocity IK as pure functions (no bridge)."""

from __future__ import annotations

import numpy as np

from val_lerobot.robots.sawyer.config_sawyer import SAWYER_NEUTRAL
from val_lerobot.robots.sawyer.kinematics import SawyerKinematics, orientation_error
from val_lerobot.robots.sawyer.safety import joint_limit_violation, limit_joint_speed, limit_speed, workspace_filter

LOW, HIGH = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])


def test_workspace_filter_zeroes_outward_axes_only():
    p = np.array([0.99, 0.5, 0.01])
    v = np.array([0.5, 0.3, -0.5])
    np.testing.assert_allclose(workspace_filter(p, v, LOW, HIGH, 0.05), [0.0, 0.3, 0.0])
    # Outside the box, motion back in is kept and motion further out is not.
    p_out = np.array([1.2, 0.5, 0.5])
    np.testing.assert_allclose(workspace_filter(p_out, np.array([-0.1, 0.0, 0.0]), LOW, HIGH, 0.05), [-0.1, 0, 0])
    np.testing.assert_allclose(workspace_filter(p_out, np.array([0.1, 0.0, 0.0]), LOW, HIGH, 0.05), [0.0, 0, 0])


def test_speed_limits_keep_the_direction():
    v = limit_speed(np.array([0.3, 0.4, 0.0]), 0.25)
    np.testing.assert_allclose(v, [0.15, 0.2, 0.0])
    qdot = limit_joint_speed(np.array([2.0, -1.0, 0.5]), 1.0)
    np.testing.assert_allclose(qdot, [1.0, -0.5, 0.25])
    np.testing.assert_allclose(limit_speed(np.array([0.1, 0, 0]), 0.25), [0.1, 0, 0])


def test_joint_limit_violation_names_the_joint_and_side():
    names = tuple(f"j{i}" for i in range(3))
    lower, upper = np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0])
    assert joint_limit_violation(np.array([0.0, 0.0, 0.0]), lower, upper, 0.05, names) is None
    hit = joint_limit_violation(np.array([0.0, -0.97, 0.0]), lower, upper, 0.05, names)
    assert (hit.joint, hit.side, hit.limit) == ("j1", "lower", -1.0)


def test_velocity_ik_tracks_a_linear_velocity_and_holds_orientation():
    kin = SawyerKinematics()
    q = np.array(SAWYER_NEUTRAL)
    p0, rot0 = kin.ee_pose(q)
    dt = 0.01
    for _ in range(100):  # 1 s at 0.1 m/s along -z and +y
        q = q + kin.joint_velocities(q, [0.0, 0.05, -0.1], rot0, q_rest=np.array(SAWYER_NEUTRAL)) * dt
    p1, rot1 = kin.ee_pose(q)
    np.testing.assert_allclose(p1 - p0, [0.0, 0.05, -0.1], atol=0.003)
    assert np.linalg.norm(orientation_error(rot1, rot0)) < 0.01
