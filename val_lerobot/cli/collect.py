"""val-collect: scripted play/expert trajectories into a LeRobotDataset v3.0 (parse, build, call)."""

from __future__ import annotations

import gc
import logging
import os
import sys

from val_lerobot.options import run_cli
from val_lerobot.datasets.collect import CollectConfig, CollectResult, collect

DESCRIPTION = """Generate scripted trajectories, one scene per episode, into a LeRobotDataset v3.0.
Rerunning the same command resumes an interrupted collection; an existing dataset collected with
other options is never overwritten unless overwrite=true."""


def _run(cfg: CollectConfig) -> int:
    try:
        result: CollectResult = collect(cfg)
    except KeyboardInterrupt:
        return 130
    rate = result.new_frames / result.seconds if result.seconds > 0 else 0.0
    print(
        f"val-collect: {result.num_episodes} episodes ({result.num_frames} frames) in {result.root}"
        + (f"; added {result.new_episodes} episodes at {rate:.0f} frames/s" if result.new_episodes else "; nothing to do")
    )
    print(f"open it with: LeRobotDataset({cfg.repo_id!r}, root={str(result.root)!r})")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; with argv=None (run as a program) it ends the process itself, see below."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    code = run_cli(CollectConfig, _run, argv, prog="val-collect", description=DESCRIPTION)
    if argv is None:
        # Everything is committed and closed by now. Interpreter teardown after importing
        # LeRobot (torch) takes seconds on this CPU, so a finished command skips it.
        gc.collect()  # runs the multiprocessing finalizers of the (gone) worker queues
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


if __name__ == "__main__":
    sys.exit(main())
