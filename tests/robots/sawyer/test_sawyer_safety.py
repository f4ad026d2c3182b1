"""Every safety behaviour of the real-Sawyer driver, against the rosbridge test robot.

Workspace box and speed limits, the action watchdog, a cut socket, stale joint states, a joint
limit, exceptions, and the clear messages for an unreachable bridge or missing topics.
"""

from __future__ import annotations

import socket
import time

import numpy as np
import pytest

from val_lerobot.errors import UserError
from val_lerobot.robots.sawyer import SawyerSafetyStop
from val_lerobot.robots.sawyer.config_sawyer import SAWYER_NEUTRAL
from val_lerobot.testing.rosbridge_server import RosbridgeTestServer, SimulatedSawyer

# Wall-clock timing (threads, real-time episodes): one xdist worker runs this group, one test at a time.
pytestmark = pytest.mark.xdist_group("realtime")


WAIT = 5.0
"""Seconds a condition may take to hold (wait_until returns as soon as it does): room for a loaded machine."""


def _stationary(server, h, window: float = 0.3, tol: float = 1e-4) -> bool:
    before = h.server_ee(server)
    time.sleep(window)
    return float(np.max(np.abs(h.server_ee(server) - before))) < tol


def test_workspace_box_zeroes_only_the_axis_that_would_leave(server, make_robot, h):
    home = h.server_ee(server)
    high = [home[0] + 0.03, 0.5, 0.5]
    robot = make_robot(workspace_high=high)
    h.run_steps(robot, {"dx": 1.0, "dy": 0.0, "dz": -0.5, "gripper": -1.0}, 4)
    assert h.wait_until(lambda: robot.streamer.mode == "idle", WAIT)
    end = h.server_ee(server)
    assert end[0] <= high[0] + 0.003, f"x={end[0]:.4f} left the box (x <= {high[0]:.4f})"
    assert end[0] > high[0] - 0.25 * 0.05 - 0.003  # it moved up to the wall (less the 0.05 s lookahead)
    assert end[2] - home[2] == pytest.approx(-0.5 * 0.05 * 4, rel=0.15, abs=0.004)  # z kept moving


def test_workspace_box_allows_moving_back_in(server, make_robot, h):
    home = h.server_ee(server)
    robot = make_robot(workspace_high=[home[0] - 0.02, 0.5, 0.5])  # the arm starts outside in +x
    h.run_steps(robot, {"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0}, 2)
    assert h.server_ee(server)[0] <= home[0] + 0.002  # further out: refused
    # Back in: allowed. Four periods of 0.05 m (0.2 m unhindered; a loaded machine starves the streamer of some)
    # must get it 0.05 m in.
    h.run_steps(robot, {"dx": -1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0}, 4)
    assert h.wait_until(lambda: robot.streamer.mode == "idle", WAIT)
    assert h.server_ee(server)[0] < home[0] - 0.05


def test_end_effector_speed_limit(server, make_robot, h):
    """The arm's speed, measured on the simulated robot's own positions, stays at the 0.1 m/s limit
    when the action asks for 0.25 m/s. (Speed from positions, not distance over the whole run: a
    late command on a loaded machine shortens the run but cannot make the arm faster.)"""
    import threading

    robot = make_robot(max_ee_speed=0.1)
    start = h.server_ee(server)
    mover = threading.Thread(target=h.run_steps, args=(robot, {"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0}, 3))
    samples = []
    mover.start()
    while mover.is_alive():
        samples.append((time.monotonic(), h.server_ee(server)))
        time.sleep(0.02)
    mover.join()
    assert h.wait_until(lambda: robot.streamer.mode == "idle", WAIT)
    t = np.array([s[0] for s in samples])
    pos = np.array([s[1] for s in samples])
    # Speed over spans of 10 samples (~0.2 s): a sample read late on a loaded machine skews one short span a lot,
    # a long one little.
    window = np.linalg.norm(pos[10:] - pos[:-10], axis=1) / (t[10:] - t[:-10])
    # Never faster than the limit (unclamped: 0.25 m/s; the margin is for sampling jitter on a loaded machine)
    assert window.max() <= 0.1 * 1.3, window.max()
    assert window.max() >= 0.1 * 0.5, window.max()  # and it did move at about the limit
    assert h.server_ee(server)[0] - start[0] > 0.02


def test_joint_speed_limit(server, make_robot, h):
    robot = make_robot(max_joint_speed=0.3)
    since = time.monotonic()
    h.run_steps(robot, {"dx": 1.0, "dy": 1.0, "dz": -1.0, "gripper": -1.0}, 2)
    commands = server.velocity_commands(since)
    assert len(commands) > 10  # ~40 at the streaming rate; fewer when the machine is loaded
    peak = max(float(np.max(np.abs(c.velocity))) for c in commands)
    assert 0.25 < peak <= 0.3 + 1e-9


def test_commands_stream_at_the_configured_rate(server, make_robot, h):
    import threading

    robot = make_robot()
    # A probe thread that wakes every 5 ms measures how long this machine stalls a thread meanwhile: a loaded
    # machine can stall any thread, the driver's too, for longer than Intera's 0.2 s command timeout.
    wakes, done = [], threading.Event()

    def probe():
        while not done.is_set():
            wakes.append(time.monotonic())
            time.sleep(0.005)

    prober = threading.Thread(target=probe, daemon=True)
    prober.start()
    since = time.monotonic()
    h.run_steps(robot, {"dx": 0.2, "dy": 0.0, "dz": 0.0, "gripper": -1.0}, 5)
    done.set()
    prober.join()
    t = np.array([c.t for c in server.velocity_commands(since)])
    gaps = np.diff(t)
    assert len(t) > 30 and float(np.percentile(gaps, 95)) < 0.05, np.percentile(gaps, 95)  # ~0.01 s apart
    # Intera holds position after 0.2 s without a command: the driver's largest gap stays under 0.15 s beyond
    # the longest stall the machine dealt the probe in the same seconds.
    stall = float(np.max(np.diff(wakes))) - 0.005
    assert float(np.max(gaps)) < 0.15 + stall, (float(np.max(gaps)), stall)


def test_arm_stops_when_actions_stop(server, make_robot, h):
    robot = make_robot(action_timeout_s=0.3)
    h.run_steps(robot, {"dx": 0.5, "dy": 0.0, "dz": 0.0, "gripper": -1.0}, 2)
    t_last_action = time.monotonic() - h.PERIOD  # run_steps sleeps out the last period
    # One action moves the arm for one control period only; the watchdog then ends streaming.
    assert h.wait_until(lambda: robot.streamer.watchdog_trips == 1, WAIT)
    # Not before the 0.3 s timeout (less run_steps' own sleep overshoot), and not long after it.
    assert 0.2 <= time.monotonic() - t_last_action <= 0.3 + 0.6
    assert h.wait_until(lambda: robot.streamer.mode == "idle", WAIT)
    assert h.wait_until(lambda: np.allclose(server.velocity_commands()[-1].velocity, 0.0), WAIT)
    assert _stationary(server, h)
    n = len(server.velocity_commands())
    time.sleep(0.2)
    assert len(server.velocity_commands()) == n  # streaming ended; Intera holds the arm
    start = h.server_ee(server)
    h.run_steps(robot, {"dx": 0.0, "dy": 0.5, "dz": 0.0, "gripper": -1.0}, 1)  # the next action resumes
    assert h.server_ee(server)[1] - start[1] > 0.01


def test_watchdog_alone_stops_a_held_velocity(server, make_robot, h):
    robot = make_robot(action_timeout_s=0.4)
    robot.streamer.limits.action_hold_s = 10.0  # take away the one-period hold: only the watchdog is left
    start = h.server_ee(server)
    robot.send_action({"dx": 0.4, "dy": 0.0, "dz": 0.0, "gripper": -1.0})  # 0.1 m/s, then silence
    assert h.wait_until(lambda: robot.streamer.watchdog_trips == 1, WAIT)
    # The trip is counted before its zero-velocity command reaches the server: wait for the server to get it.
    assert h.wait_until(lambda: not np.any(np.asarray(server.velocity_commands()[-1].velocity)), WAIT)
    assert _stationary(server, h)
    # ~0.1 m/s for the 0.4 s watchdog: more only by the watchdog's lateness on a loaded machine
    assert 0.1 * 0.4 * 0.75 <= h.server_ee(server)[0] - start[0] <= 0.1 * 0.4 * 1.75
    assert robot.streamer.fault is None  # a watchdog stop is not a fault: the next action moves again


def test_socket_cut_stops_the_arm_and_is_reported(server, make_robot, h):
    robot = make_robot()
    robot.send_action({"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0})
    time.sleep(0.05)
    connections = server.connections_seen
    server.cut_connections()
    at_cut = h.server_ee(server)
    assert h.wait_until(lambda: robot.streamer.fault is not None, WAIT)
    time.sleep(robot.config.robot_command_timeout_s + 0.02)
    assert _stationary(server, h)  # the robot's own command timeout stopped it...
    assert h.server_ee(server)[0] - at_cut[0] < 0.25 * 0.25  # ...within that timeout
    with pytest.raises(SawyerSafetyStop, match=rf"websocket to rosbridge at ws://127\.0\.0\.1:{server.port} closed"):
        robot.send_action({"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0})
    with pytest.raises(SawyerSafetyStop):
        robot.get_observation()
    time.sleep(1.5)
    assert server.connections_seen == connections  # no silent reconnection


def test_stale_joint_states_stop_the_arm(server, make_robot, h):
    robot = make_robot(state_stale_s=0.2)
    robot.send_action({"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0})
    server.silence(robot.config.topics.joint_states)
    assert h.wait_until(lambda: robot.streamer.fault is not None, WAIT)
    assert h.wait_until(lambda: np.allclose(server.velocity_commands()[-1].velocity, 0.0), WAIT)
    with pytest.raises(SawyerSafetyStop, match=r"joint states on /robot/joint_states .* stale"):
        robot.send_action({"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0})


def test_joint_limit_stops_with_a_message_naming_the_joint(server, make_robot, h):
    from val_lerobot.robots.sawyer.kinematics import SawyerKinematics

    upper = SawyerKinematics().upper.tolist()
    upper[0] = SAWYER_NEUTRAL[0] + 0.08  # the base joint may turn 0.08 rad from home (margin 0.05)
    robot = make_robot(joint_upper=upper, joint_limit_margin=0.05)
    # +y in front of the robot turns the base joint (right_j0) positively, towards that limit. It stops
    # once inside the margin (from 0.030 rad); how far past that depends on the machine's load, within the
    # 0.015 rad asserted below.
    with pytest.raises(SawyerSafetyStop, match=r"joint limit: right_j0 at 0\.0(3\d|4[0-4]) rad is within 0\.05 rad of its upper limit 0\.080 rad \(end effector at x="):
        h.run_steps(robot, {"dx": 0.0, "dy": 1.0, "dz": 0.0, "gripper": -1.0}, 5)
    assert h.wait_until(lambda: np.allclose(server.velocity_commands()[-1].velocity, 0.0), WAIT)
    assert h.wait_until(lambda: _stationary(server, h), WAIT)
    assert server.robot.q[0] < 0.08 - 0.05 + 0.015
    with pytest.raises(SawyerSafetyStop, match="joint limit"):  # latched
        robot.get_observation()
    # Homing moves away from the limit, so it is allowed after reconnecting.
    robot.disconnect()
    robot.connect()
    assert abs(server.robot.q[0] - SAWYER_NEUTRAL[0]) < 0.02


def test_home_outside_the_joint_limits_is_refused(server, make_robot):
    from val_lerobot.errors import ArgsError

    with pytest.raises(ArgsError, match=r"home_joint_positions: right_j6 = 3\.3 rad is outside"):
        make_robot(connect=False, joint_upper=[3.0] * 7)


def test_exception_in_send_action_stops_the_arm(server, make_robot, h):
    robot = make_robot()
    robot.send_action({"dx": 1.0, "dy": 0.0, "dz": 0.0, "gripper": -1.0})
    time.sleep(0.05)
    with pytest.raises(UserError, match="non-finite"):
        robot.send_action({"dx": float("nan"), "dy": 0.0, "dz": 0.0, "gripper": -1.0})
    assert h.wait_until(lambda: robot.streamer.mode == "idle", WAIT)
    assert h.wait_until(lambda: np.allclose(server.velocity_commands()[-1].velocity, 0.0), WAIT)
    assert _stationary(server, h)


def test_unreachable_bridge_gives_one_clear_message(h):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # nothing listens here once closed
    from val_lerobot.robots.sawyer import Sawyer, SawyerConfig
    from val_lerobot.testing.synthetic_camera import SyntheticCameraConfig

    robot = Sawyer(SawyerConfig(host="127.0.0.1", port=port, connect_timeout_s=1.0, cameras={"front": SyntheticCameraConfig()}))
    with pytest.raises(UserError, match=rf"rosbridge unreachable at ws://127\.0\.0\.1:{port}.*rosbridge_websocket\.launch"):
        robot.connect()
    assert not robot.is_connected


def test_bridge_closing_at_once_is_reported_and_not_retried(server, make_robot):
    server.refuse_connections = True  # the socket is dropped as soon as the websocket opens
    # A timeout long enough that a loaded machine sees the close before it (the close comes at once).
    with pytest.raises(UserError, match=rf"websocket to rosbridge at ws://127\.0\.0\.1:{server.port} closed while (waiting|connecting)"):
        make_robot(connect_timeout_s=5.0)
    seen = server.connections_seen
    time.sleep(1.5)
    assert server.connections_seen == seen  # automatic reconnection was switched off


def test_missing_topic_is_named_and_nothing_moves(server, make_robot):
    server.silence("/robot/limb/right/endpoint_state")
    robot = make_robot(connect=False, topic_timeout_s=1.0)  # a silenced topic: the timeout is the test's length
    with pytest.raises(UserError, match=r"no messages within 1 s on /robot/limb/right/endpoint_state \(intera_core_msgs/EndpointState\)"):
        robot.connect()
    assert not server.robot.enabled and not server.velocity_commands()
    assert not robot.is_connected


def test_missing_gripper_suggests_use_gripper_false(server, make_robot):
    server.silence("/io/end_effector/right_gripper/state")
    with pytest.raises(UserError, match="use_gripper=false"):
        make_robot(topic_timeout_s=1.0)  # a silenced topic: the timeout is the test's length
    robot = make_robot(use_gripper=False)  # an arm without a gripper runs
    assert robot.get_observation()["gripper"] == 1.0


def test_model_mismatch_is_refused():
    with RosbridgeTestServer(robot=SimulatedSawyer(endpoint_offset=(0.0, 0.0, 0.1))) as server:
        from val_lerobot.robots.sawyer import Sawyer
        from val_lerobot.testing.synthetic_camera import SyntheticCameraConfig
        from val_lerobot.robots.sawyer import SawyerConfig

        robot = Sawyer(SawyerConfig(host="127.0.0.1", port=server.port, cameras={"front": SyntheticCameraConfig()}))
        with pytest.raises(UserError, match="kinematic model does not match"):
            robot.connect()
        assert not server.robot.enabled
