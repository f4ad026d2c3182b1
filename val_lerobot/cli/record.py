"""val-record: record teleoperated (or scripted) episodes into a LeRobotDataset v3.0.

Examples:
    val-record dataset.root=data/play teleop.type=val_scripted teleop.policy=play dataset.num_episodes=10
    val-record dataset.root=data/kb teleop.type=val_keyboard dataset.fps=5 dataset.episode_time_s=30
    val-record robot.type=so101_follower robot.port=/dev/ttyACM0 teleop.type=val_spacemouse ...

Options of the chosen robot and teleoperator are passed as robot.<key>=value and
teleop.<key>=value (decoded by LeRobot's config classes, as lerobot-record does).
Keys while recording: Enter ends the episode, Backspace re-records it, q stops; Ctrl-C
stops and discards the episode in progress. See docs/datasets.md, "Recording with a teleoperator".
"""

from __future__ import annotations

import logging
import sys

from val_lerobot.options import run_cli
from val_lerobot.record import EXIT_INTERRUPTED, RecordConfig, record
from val_lerobot.envs.devices import split_device_options

DESCRIPTION = __doc__.split("\n\n", 1)[1]


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    argv = sys.argv[1:] if argv is None else argv
    from val_lerobot.errors import ArgsError

    try:
        argv, device_options = split_device_options(argv)
    except ArgsError as e:
        print(f"val-record: error: {e}", file=sys.stderr)
        return 2

    def run(cfg: RecordConfig) -> int:
        summary = record(cfg, device_options["robot"], device_options["teleop"])
        timing = ", ".join(f"{t['fps_achieved']:.2f} Hz" for t in summary.timing if "fps_achieved" in t)
        print(
            f"val-record: {len(summary.episodes)} episode(s) saved in {summary.root} "
            f"({summary.total_episodes} in total; ended: {summary.ended_by}"
            + (f"; re-recorded {summary.rerecorded}" if summary.rerecorded else "")
            + (f"; rates {timing}" if timing else "")
            + (f"; live view saved to {summary.rrd_path}" if summary.rrd_path else "")
            + ")"
        )
        return EXIT_INTERRUPTED if summary.ended_by == "interrupted" else 0

    return run_cli(RecordConfig, run, argv, prog="val-record", description=DESCRIPTION)


if __name__ == "__main__":
    sys.exit(main())
