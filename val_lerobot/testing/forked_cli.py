"""Run a val-* CLI in a new process forked from a server that has already imported it.

A new interpreter spends seconds importing torch and LeRobot before val-train reads its first option.
Tests that SIGKILL a run at some moment need a real process to kill, not a new interpreter each time:
`start(cli, argv)` forks one from the multiprocessing forkserver (preloaded with the CLI's modules by
the test session), which runs the CLI's `main(argv)` with its output discarded. The process is an
ordinary OS process: SIGKILL ends it as it ends a console script, and its workers, run dir and files
are its own. What it skips is only the start-up import.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from typing import Any


def _main_quietly(cli: str, argv: list[str]) -> None:
    from importlib import import_module

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    sys.exit(import_module(f"val_lerobot.cli.{cli}").main(argv))


class ForkedCLI:
    """A started `val-<cli>` process, with the part of subprocess.Popen's interface the kill tests use."""

    def __init__(self, process: Any) -> None:
        self.process = process
        self.pid = process.pid

    def poll(self) -> int | None:
        """Exit code (negative: the signal that ended it), or None while it runs."""
        return self.process.exitcode

    def wait(self, timeout: float | None = None) -> int | None:
        self.process.join(timeout)
        return self.process.exitcode

    def kill(self) -> None:
        self.process.kill()


def start(cli: str, argv: list[str]) -> ForkedCLI:
    """`val-<cli> argv` in a process forked from this process's forkserver; its stdout and stderr discarded."""
    process = mp.get_context("forkserver").Process(target=_main_quietly, args=(cli, list(argv)),
                                                   name=f"val-{cli}", daemon=False)  # it starts workers of its own
    process.start()
    return ForkedCLI(process)
