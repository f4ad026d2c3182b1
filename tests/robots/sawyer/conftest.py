"""Fixtures for the real-Sawyer driver tests: a rosbridge-protocol test server on 127.0.0.1 and a
factory that connects the product's `Sawyer` robot to it (synthetic camera, short timeouts)."""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np
import pytest

from val_lerobot.robots.sawyer import Sawyer, SawyerConfig
from val_lerobot.testing.rosbridge_server import RosbridgeTestServer
from val_lerobot.testing.synthetic_camera import SyntheticCameraConfig

PERIOD = 0.2
"""One control period at the recipe's 5 Hz."""


@pytest.fixture
def server():
    srv = RosbridgeTestServer(publish_hz=100.0).start()
    yield srv
    srv.stop()


def sawyer_config(server: RosbridgeTestServer, **overrides) -> SawyerConfig:
    kwargs = dict(
        host="127.0.0.1",
        port=server.port,
        cameras={"front": SyntheticCameraConfig(width=64, height=48)},
        # Upper bounds on waits that end as soon as the bridge answers: generous, because a loaded machine can
        # take seconds to accept the websocket or deliver the first messages (the product's defaults: 5 s and
        # 3 s). The tests of these timeouts set their own, short ones.
        connect_timeout_s=15.0,
        topic_timeout_s=10.0,
        enable_timeout_s=10.0,
        # Stale joint states stop the arm after 0.5 s by default; the test server's publisher thread can stall that
        # long on a loaded machine. The staleness test sets its own limit.
        state_stale_s=3.0,
        workspace_low=[0.2, -0.3, -0.2],
        workspace_high=[0.8, 0.5, 0.5],
    )
    kwargs.update(overrides)
    return SawyerConfig(**kwargs)


@pytest.fixture
def make_robot(server):
    """make_robot(**config_overrides) -> a connected Sawyer on the test server (disconnected after)."""
    robots: list[Sawyer] = []

    def _make(connect: bool = True, **overrides) -> Sawyer:
        robot = Sawyer(sawyer_config(server, **overrides))
        robots.append(robot)
        if connect:
            robot.connect()
        return robot

    yield _make
    for robot in robots:
        if robot.is_connected or robot.bridge is not None:
            robot.disconnect()


def ee(obs: dict) -> np.ndarray:
    return np.array([obs["ee_x"], obs["ee_y"], obs["ee_z"]])


def run_steps(robot: Sawyer, action: dict, steps: int) -> None:
    """Send `action` at 5 Hz for `steps` control periods (as a recording loop would)."""
    start = time.monotonic()
    for k in range(steps):
        robot.send_action(action)
        delay = start + (k + 1) * PERIOD - time.monotonic()
        if delay > 0:
            time.sleep(delay)


def wait_until(predicate, timeout: float, step: float = 0.01) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


def server_ee(server: RosbridgeTestServer) -> np.ndarray:
    """End-effector position of the server's simulated arm (ground truth)."""
    with server.robot._lock:
        q = server.robot.q.copy()
    return server.robot.kin.ee_pose(q)[0]


@pytest.fixture
def h():
    """Helpers shared by the test modules (conftest modules cannot be imported under importlib mode)."""
    return SimpleNamespace(
        ee=ee, run_steps=run_steps, wait_until=wait_until, server_ee=server_ee, sawyer_config=sawyer_config, PERIOD=PERIOD
    )
