"""Benchmark the real-Sawyer driver through rosbridge: 5 Hz control-loop jitter and command latency.

Runs the product driver (`val_lerobot.robots.sawyer.Sawyer`) against the rosbridge-protocol test
server (`val_lerobot.testing.rosbridge_server`) on 127.0.0.1, in one process (one clock):

- control loop: `steps` iterations of get_observation + send_action, paced at 5 Hz the way
  LeRobot's record loop paces itself (sleep to the next period); jitter = |actual period - 0.2 s|;
- command stream: intervals between JointCommands as the server receives them (Intera holds the
  arm when one is ~0.2 s late);
- command latency: from calling send_action to the server receiving the first JointCommand
  computed from that action (actions alternate +y / -y, so each one flips the joint-velocity
  direction and its first command is recognisable).

    .venv/bin/python benchmarks/bench_sawyer_bridge.py --steps 100 [--json out.json]

Note the test server shares the process (and the GIL) with the driver, and the real robot adds the
network and rosbridge's ROS-side hop: these are lower bounds for the driver's own overhead.
"""

from __future__ import annotations

import argparse
import json
import logging
import time

import numpy as np

from val_lerobot.robots.sawyer import Sawyer, SawyerConfig
from val_lerobot.testing.rosbridge_server import RosbridgeTestServer
from val_lerobot.testing.synthetic_camera import SyntheticCameraConfig


def percentiles(values, scale: float = 1e3) -> dict[str, float]:
    v = np.asarray(values, dtype=np.float64) * scale
    return {"p50": float(np.percentile(v, 50)), "p99": float(np.percentile(v, 99)), "max": float(v.max()), "n": int(v.size)}


def run(steps: int, command_hz: float, publish_hz: float) -> dict:
    server = RosbridgeTestServer(publish_hz=publish_hz).start()
    config = SawyerConfig(
        host="127.0.0.1",
        port=server.port,
        cameras={"front": SyntheticCameraConfig(width=640, height=480)},
        command_hz=command_hz,
        workspace_low=[0.0, -0.6, -0.3],
        workspace_high=[1.0, 0.6, 0.6],
    )
    robot = Sawyer(config)
    robot.connect()
    period = 1.0 / config.control_hz
    loop_starts, body_times, sends = [], [], []
    try:
        start = time.monotonic()
        for k in range(steps):
            target = start + k * period
            while (delay := target - time.monotonic()) > 0:
                time.sleep(delay)
            t0 = time.monotonic()
            loop_starts.append(t0)
            robot.get_observation()
            sign = 1.0 if k % 2 == 0 else -1.0
            t_send = time.monotonic()
            robot.send_action({"dx": 0.0, "dy": 0.5 * sign, "dz": 0.0, "gripper": -1.0})
            sends.append((t_send, sign))
            body_times.append(time.monotonic() - t0)
        time.sleep(0.5)
    finally:
        robot.disconnect()
        server.stop()

    commands = [c for c in server.commands if c.t >= sends[0][0]]
    t_cmd = np.array([c.t for c in commands])
    qdot = np.array([c.velocity for c in commands])
    moving = np.linalg.norm(qdot, axis=1) > 1e-6
    # Reference joint-velocity direction of a +y action: the first moving command after the first send.
    reference = qdot[np.argmax(moving)]
    latencies = []
    for t_send, sign in sends[1:]:
        after = np.nonzero((t_cmd >= t_send) & moving & (np.sign(qdot @ reference) == sign))[0]
        if after.size:
            latencies.append(t_cmd[after[0]] - t_send)
    streaming = t_cmd[(t_cmd >= sends[0][0]) & (t_cmd <= sends[-1][0] + period)]
    return {
        "steps": steps,
        "command_hz": command_hz,
        "publish_hz": publish_hz,
        "loop_period_jitter_ms": percentiles(np.abs(np.diff(loop_starts) - period)),
        "loop_body_ms": percentiles(body_times),
        "command_interval_ms": percentiles(np.diff(streaming)),
        "command_latency_ms": percentiles(latencies),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100, help="control steps at 5 Hz (100 = 20 s)")
    parser.add_argument("--command-hz", type=float, default=100.0)
    parser.add_argument("--publish-hz", type=float, default=100.0, help="test robot's joint_states rate")
    parser.add_argument("--json", type=str, default=None, help="also write the figures here")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    result = run(args.steps, args.command_hz, args.publish_hz)
    print("| measure | p50 (ms) | p99 (ms) | max (ms) | n |")
    print("|---|---|---|---|---|")
    for key in ("loop_period_jitter_ms", "loop_body_ms", "command_interval_ms", "command_latency_ms"):
        r = result[key]
        print(f"| {key} | {r['p50']:.2f} | {r['p99']:.2f} | {r['max']:.2f} | {r['n']} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()
