"""Print the Sawyer's end-effector position as the driver computes it, to calibrate the workspace box.

Read-only: it subscribes to the robot's joint states over rosbridge and prints the grasp-point
position (forward kinematics of the project's arm model, the same numbers as `observation.state`)
twice a second; it never enables the robot or sends a command. Move the arm by hand (cuff / zero-g
mode) to the corners of the region it may reach and note the extremes it prints at Ctrl-C:

    python -m val_lerobot.robots.sawyer.show_pose --host ROBOT_HOST [--port 9090]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from val_lerobot.errors import UserError
from val_lerobot.robots.sawyer.bridge import InteraBridge
from val_lerobot.robots.sawyer.intera import InteraTopics
from val_lerobot.robots.sawyer.kinematics import SawyerKinematics


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="localhost")
    parser.add_argument("--port", type=int, default=9090)
    parser.add_argument("--seconds", type=float, default=float("inf"), help="stop after this long")
    args = parser.parse_args(argv)
    kin = SawyerKinematics()
    bridge = InteraBridge(args.host, args.port, InteraTopics(), use_gripper=False)
    try:
        bridge.connect(timeout=5.0)
        bridge.wait_for_state(timeout=3.0)
    except UserError as exc:
        print(f"show_pose: error: {exc}", file=sys.stderr)
        bridge.close()
        return 2
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    end = time.monotonic() + args.seconds
    try:
        while time.monotonic() < end and bridge.lost_reason is None:
            state = bridge.joint_state(kin.joint_names)
            if state is not None:
                p, _ = kin.ee_pose(state[0])
                low, high = np.minimum(low, p), np.maximum(high, p)
                print(f"ee x={p[0]:+.3f} y={p[1]:+.3f} z={p[2]:+.3f} m", flush=True)
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        bridge.close()
    if np.all(np.isfinite(low)):
        print(f"seen: workspace_low={np.round(low, 3).tolist()} workspace_high={np.round(high, 3).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
