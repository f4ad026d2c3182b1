"""Key presses from a plain terminal (works over SSH, no X display): raw tty, termios and select.

The terminal is switched to cbreak mode (no line buffering, no echo; Ctrl-C still raises
SIGINT) while connected and restored on close, also at interpreter exit.
"""

from __future__ import annotations

import atexit
import os
import select
import sys
import termios
import tty

from val_lerobot.teleoperators.unavailable import DeviceUnavailableError

_ESCAPES = {
    b"\x1b[A": "up",
    b"\x1b[B": "down",
    b"\x1b[C": "right",
    b"\x1b[D": "left",
    b"\x1bOA": "up",
    b"\x1bOB": "down",
    b"\x1bOC": "right",
    b"\x1bOD": "left",
}


def decode_keys(data: bytes) -> tuple[list[str], bytes]:
    """Split raw terminal bytes into key names; returns (keys, unfinished escape-sequence tail).

    Printable characters come back lower-cased ("w", " "); arrows as "up"/"down"/"left"/"right";
    Enter as "enter", Backspace as "backspace", a lone Esc as "esc".
    """
    keys: list[str] = []
    i = 0
    while i < len(data):
        byte = data[i : i + 1]
        if byte == b"\x1b":
            seq = data[i : i + 3]
            if seq in _ESCAPES:
                keys.append(_ESCAPES[seq])
                i += 3
                continue
            if len(seq) < 3 and i + len(seq) == len(data) and seq in (b"\x1b[", b"\x1bO"):
                return keys, data[i:]  # the rest of the sequence arrives with the next read
            keys.append("esc")
            i += 1
            if data[i : i + 1] == b"[":  # unknown CSI sequence: skip to its final byte
                i += 1
                while i < len(data) and not (0x40 <= data[i] <= 0x7E):
                    i += 1
                i += 1
                keys.pop()
            continue
        if byte in (b"\r", b"\n"):
            keys.append("enter")
        elif byte in (b"\x7f", b"\x08"):
            keys.append("backspace")
        else:
            keys.append(byte.decode("latin-1").lower())
        i += 1
    return keys, b""


class TerminalKeys:
    """Non-blocking key reader on a terminal: stdin when it is a tty, else /dev/tty, or a given path."""

    def __init__(self, tty_path: str | None = None) -> None:
        self.tty_path = tty_path
        self._fd: int | None = None
        self._own_fd = False
        self._saved: list | None = None
        self._pending = b""

    @property
    def is_open(self) -> bool:
        return self._fd is not None

    def open(self) -> None:
        if self._fd is not None:
            return
        fd, own = self._open_fd()
        try:
            saved = termios.tcgetattr(fd)
            tty.setcbreak(fd)
        except termios.error as e:
            if own:
                os.close(fd)
            raise DeviceUnavailableError(
                f"keyboard: {self.tty_path or 'stdin'} is not a terminal ({e}); run val-record in a "
                "terminal (an SSH session is fine), or use the scripted/spacemouse/gamepad teleoperator"
            ) from None
        self._fd, self._own_fd, self._saved = fd, own, saved
        atexit.register(self.close)

    def _open_fd(self) -> tuple[int, bool]:
        if self.tty_path:
            try:
                return os.open(self.tty_path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK), True
            except OSError as e:
                raise DeviceUnavailableError(f"keyboard: cannot open terminal {self.tty_path}: {e.strerror}") from None
        try:
            if sys.stdin is not None and sys.stdin.isatty():
                return sys.stdin.fileno(), False
        except (ValueError, OSError):
            pass
        try:
            return os.open("/dev/tty", os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK), True
        except OSError:
            raise DeviceUnavailableError(
                "keyboard: no terminal to read keys from (stdin is not a tty and /dev/tty cannot be opened); "
                "run val-record in a terminal (an SSH session is fine), or use the scripted teleoperator"
            ) from None

    def read(self) -> list[str]:
        """Every key pressed since the last call, oldest first (never blocks)."""
        if self._fd is None:
            return []
        data = self._pending
        while True:
            ready, _, _ = select.select([self._fd], [], [], 0)
            if not ready:
                break
            try:
                chunk = os.read(self._fd, 1024)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # the terminal went away (SSH closed): no more keys
                break
            if not chunk:
                break
            data += chunk
        keys, self._pending = decode_keys(data)
        return keys

    def close(self) -> None:
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            if self._saved is not None:
                termios.tcsetattr(fd, termios.TCSADRAIN, self._saved)
        except termios.error:
            pass
        if self._own_fd:
            os.close(fd)
        try:
            atexit.unregister(self.close)
        except Exception:  # noqa: BLE001 - interpreter shutting down
            pass
