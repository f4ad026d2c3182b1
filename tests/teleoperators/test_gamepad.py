"""The gamepad teleoperator, fed evdev InputEvent objects through the real event handler."""

import sys
from collections import namedtuple

import evdev
import numpy as np
import pytest
from evdev import ecodes

from val_lerobot.teleoperators import DeviceUnavailableError, EvdevGamepad, EvdevGamepadConfig
from val_lerobot.teleoperators.events import EpisodeEvent

AbsInfo = namedtuple("AbsInfo", "value min max fuzz flat resolution")


class FakeInputDevice:
    """evdev.InputDevice's API: read() yields pending events or raises BlockingIOError."""

    def __init__(self):
        self.pending = []
        self.closed = False

    def absinfo(self, code):
        return AbsInfo(0, -32768, 32767, 16, 128, 0)

    def feed(self, *events):
        self.pending.extend(events)

    def read(self):
        if not self.pending:
            raise BlockingIOError
        events, self.pending = self.pending, []
        yield from events

    def close(self):
        self.closed = True


def ev(etype, code, value):
    return evdev.InputEvent(0, 0, etype, code, value)


def _vec(action):
    return np.array([action["dx"], action["dy"], action["dz"], action["gripper"]])


def test_sticks_and_buttons_map_to_actions_and_events():
    dev = FakeInputDevice()
    pad = EvdevGamepad(EvdevGamepadConfig(deadzone=0.1), input_device=dev)
    pad.connect()
    assert _vec(pad.get_action()).tolist() == [0, 0, 0, -1]
    dev.feed(ev(ecodes.EV_ABS, ecodes.ABS_Y, -32768), ev(ecodes.EV_SYN, 0, 0))  # left stick fully up
    np.testing.assert_allclose(_vec(pad.get_action()), [1, 0, 0, -1], atol=1e-4)
    dev.feed(ev(ecodes.EV_ABS, ecodes.ABS_Y, 0), ev(ecodes.EV_ABS, ecodes.ABS_X, 1000))  # near centre
    np.testing.assert_allclose(_vec(pad.get_action()), [0, 0, 0, -1], atol=1e-4)
    dev.feed(ev(ecodes.EV_ABS, ecodes.ABS_X, 32767), ev(ecodes.EV_ABS, ecodes.ABS_RY, 16384))
    np.testing.assert_allclose(_vec(pad.get_action()), [0, -1, -(0.5 - 0.1) / 0.9, -1], atol=1e-3)
    dev.feed(ev(ecodes.EV_KEY, ecodes.BTN_SOUTH, 1), ev(ecodes.EV_KEY, ecodes.BTN_SOUTH, 2))  # press + repeat
    dev.feed(ev(ecodes.EV_KEY, ecodes.BTN_SOUTH, 0))
    assert _vec(pad.get_action())[3] == 1.0  # toggled once
    dev.feed(ev(ecodes.EV_KEY, ecodes.BTN_START, 1), ev(ecodes.EV_KEY, ecodes.BTN_START, 0))
    assert pad.episode_events() == {EpisodeEvent.END_EPISODE}
    dev.feed(ev(ecodes.EV_KEY, ecodes.BTN_SELECT, 1))
    assert pad.episode_events() == {EpisodeEvent.RERECORD}
    dev.feed(ev(ecodes.EV_KEY, ecodes.BTN_MODE, 1))
    assert pad.episode_events() == {EpisodeEvent.STOP}
    pad.disconnect()
    assert dev.closed


def test_missing_library_names_device_package_and_udev_rule(monkeypatch):
    monkeypatch.setitem(sys.modules, "evdev", None)
    pad = EvdevGamepad(EvdevGamepadConfig())
    with pytest.raises(DeviceUnavailableError) as err:
        pad.connect()
    msg = str(err.value)
    assert "gamepad" in msg and "'evdev'" in msg and "val_lerobot[teleop]" in msg and "udev" in msg


def test_missing_device_path_is_one_clear_message(tmp_path):
    pad = EvdevGamepad(EvdevGamepadConfig(device=str(tmp_path / "event99")))
    with pytest.raises(DeviceUnavailableError, match="cannot open .*event99"):
        pad.connect()
    assert not pad.is_connected
