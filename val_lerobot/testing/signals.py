"""Start a child process that a test can Ctrl-C, whatever SIGINT disposition the test runner has."""

from __future__ import annotations

import signal


def interruptible() -> None:
    """`preexec_fn` for subprocess.Popen: SIGINT back to its default action in the child.

    A shell without job control starts background jobs (`cmd &`, a CI script run that way) with
    SIGINT ignored; children inherit that, and Python then installs no KeyboardInterrupt handler,
    so a test's `send_signal(SIGINT)` would do nothing. With the default restored before exec, the
    child's Python sees SIGINT as a terminal's Ctrl-C delivers it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
