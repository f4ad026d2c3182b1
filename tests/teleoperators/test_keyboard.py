"""The terminal keyboard teleoperator, driven through a real pseudo-terminal (no X display)."""

import os
import pty
import termios

import numpy as np
import pytest

from val_lerobot.teleoperators import EpisodeEvent, TerminalKeyboard, TerminalKeyboardConfig
from val_lerobot.teleoperators.keyboard import decode_keys
from val_lerobot.teleoperators.unavailable import DeviceUnavailableError


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


@pytest.fixture
def terminal():
    master, slave = pty.openpty()
    yield master, os.ttyname(slave), slave
    os.close(master)
    os.close(slave)


def _vec(action):
    return np.array([action["dx"], action["dy"], action["dz"], action["gripper"]])


def test_keys_move_toggle_and_control_episodes(terminal):
    master, path, _ = terminal
    clock = FakeClock()
    kb = TerminalKeyboard(TerminalKeyboardConfig(tty=path, hold_s=0.25), clock=clock)
    kb.connect()
    try:
        assert _vec(kb.get_action()).tolist() == [0, 0, 0, -1]  # idle, gripper open
        os.write(master, b"w")
        assert _vec(kb.get_action()).tolist() == [1, 0, 0, -1]
        clock.t += 0.1  # still within hold_s: the key counts as held (terminal auto-repeat)
        assert _vec(kb.get_action()).tolist() == [1, 0, 0, -1]
        clock.t += 0.3  # released
        assert _vec(kb.get_action()).tolist() == [0, 0, 0, -1]
        os.write(master, b"\x1b[D" + b"f" + b" ")  # Left arrow = +y, f = -z, space closes gripper
        assert _vec(kb.get_action()).tolist() == [0, 1, -1, 1]
        clock.t += 1.0
        os.write(master, b"sD")  # -x and -y together (upper case works too)
        assert _vec(kb.get_action()).tolist() == [-1, -1, 0, 1]
        assert kb.episode_events() == set()
        os.write(master, b"\r")
        assert kb.episode_events() == {EpisodeEvent.END_EPISODE}
        os.write(master, b"\x7f")
        assert kb.episode_events() == {EpisodeEvent.RERECORD}
        os.write(master, b"q")
        assert kb.episode_events() == {EpisodeEvent.STOP}
        assert kb.episode_events() == set()  # drained
        kb.start_episode()
        assert _vec(kb.get_action())[3] == -1  # a new episode starts with the gripper open
    finally:
        kb.disconnect()


def test_a_tap_moves_for_at_least_one_step_even_with_zero_hold(terminal):
    master, path, _ = terminal
    clock = FakeClock()
    kb = TerminalKeyboard(TerminalKeyboardConfig(tty=path, hold_s=0.0, speed=0.5), clock=clock)
    kb.connect()
    try:
        os.write(master, b"r")
        clock.t += 0.01
        assert _vec(kb.get_action())[2] == 0.5
        assert _vec(kb.get_action())[2] == 0.0
    finally:
        kb.disconnect()


def test_terminal_mode_is_restored_on_disconnect(terminal):
    _, path, slave = terminal
    before = termios.tcgetattr(slave)
    kb = TerminalKeyboard(TerminalKeyboardConfig(tty=path))
    kb.connect()
    during = termios.tcgetattr(slave)
    assert not during[3] & termios.ICANON and not during[3] & termios.ECHO  # cbreak, no echo
    assert during[3] & termios.ISIG  # Ctrl-C still interrupts
    kb.disconnect()
    assert termios.tcgetattr(slave) == before


def test_escape_sequences_split_across_reads():
    keys, rest = decode_keys(b"w\x1b[")
    assert keys == ["w"] and rest == b"\x1b["
    keys, rest = decode_keys(rest + b"A\n\x1b")
    assert keys == ["up", "enter", "esc"] and rest == b""


def test_not_a_terminal_gives_one_clear_message(tmp_path):
    plain = tmp_path / "not_a_tty"
    plain.write_text("")
    kb = TerminalKeyboard(TerminalKeyboardConfig(tty=str(plain)))
    with pytest.raises(DeviceUnavailableError, match="not a terminal"):
        kb.connect()
    assert not kb.is_connected


def test_reads_stdin_when_it_is_a_terminal(terminal, monkeypatch):
    """The default (no teleop.tty): the terminal val-record runs in, e.g. an SSH session's pty."""
    import sys

    master, path, _ = terminal
    with open(path) as stdin:
        monkeypatch.setattr(sys, "stdin", stdin)
        kb = TerminalKeyboard(TerminalKeyboardConfig())
        kb.connect()
        try:
            os.write(master, b"a")
            assert _vec(kb.get_action()).tolist() == [0, 1, 0, -1]
        finally:
            kb.disconnect()
