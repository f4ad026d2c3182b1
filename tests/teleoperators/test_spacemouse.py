"""The SpaceMouse teleoperator, fed recorded HID reports through the real report parser."""

import sys

import numpy as np
import pytest

from val_lerobot.teleoperators import DeviceUnavailableError, SpaceMouse, SpaceMouseConfig
from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.spacemouse.reports import encode_buttons, encode_motion


class FakeHidDevice:
    """hidapi's device API: read(size, timeout_ms) -> list[int] ([] when nothing is pending)."""

    def __init__(self):
        self.pending: list[bytes] = []
        self.closed = False

    def feed(self, *reports: bytes):
        self.pending.extend(reports)

    def read(self, size, timeout_ms=0):
        return list(self.pending.pop(0)[:size]) if self.pending else []

    def close(self):
        self.closed = True


# Reports as a SpaceMouse Compact sends them (id 1 with translation + rotation, id 3 buttons),
# and as an older SpaceNavigator sends translation alone (id 1, 6 bytes).
PUSH_AWAY = encode_motion((0, -350, 0), (12, -3, 0))  # y towards the user is +: pushing away is -y
PUSH_LEFT_SLIGHTLY = encode_motion((-20, 0, 0))  # 20/350 = 0.057, inside the 0.1 deadzone
LIFT_HALF = encode_motion((0, 0, -175), (0, 0, 0))
RELEASE = encode_motion((0, 0, 0), (0, 0, 0))


def _vec(action):
    return np.array([action["dx"], action["dy"], action["dz"], action["gripper"]])


def test_reports_map_to_actions_with_deadzone_scaling_and_buttons():
    dev = FakeHidDevice()
    sm = SpaceMouse(SpaceMouseConfig(deadzone=0.1, scale=1.0), hid_device=dev)
    sm.connect()
    assert _vec(sm.get_action()).tolist() == [0, 0, 0, -1]
    dev.feed(PUSH_AWAY)
    np.testing.assert_allclose(_vec(sm.get_action()), [1, 0, 0, -1])
    dev.feed(PUSH_LEFT_SLIGHTLY)
    np.testing.assert_allclose(_vec(sm.get_action()), [0, 0, 0, -1])  # deadzone
    dev.feed(LIFT_HALF)  # 0.5 deflection -> (0.5 - 0.1) / 0.9 after the deadzone
    np.testing.assert_allclose(_vec(sm.get_action()), [0, 0, 0.4 / 0.9, -1], atol=1e-6)
    dev.feed(encode_buttons(0b01), encode_buttons(0b00))  # press + release the left button
    assert _vec(sm.get_action())[3] == 1.0  # gripper closed
    dev.feed(RELEASE)
    np.testing.assert_allclose(_vec(sm.get_action()), [0, 0, 0, 1])  # state persists, gripper still closed
    dev.feed(encode_buttons(0b10))
    assert sm.episode_events() == {EpisodeEvent.END_EPISODE}
    sm.disconnect()
    assert dev.closed


def test_scale_and_flip():
    dev = FakeHidDevice()
    sm = SpaceMouse(SpaceMouseConfig(deadzone=0.0, scale=2.0, flip=(False, True, False)), hid_device=dev)
    sm.connect()
    dev.feed(encode_motion((-70, 0, 0)))  # 0.2 to the left
    np.testing.assert_allclose(_vec(sm.get_action())[:3], [0, -0.4, 0], atol=1e-6)
    dev.feed(encode_motion((-350, 0, 0)))
    np.testing.assert_allclose(_vec(sm.get_action())[:3], [0, -1, 0])  # clipped
    sm.disconnect()


def test_all_pending_reports_are_drained_in_one_step():
    dev = FakeHidDevice()
    sm = SpaceMouse(SpaceMouseConfig(deadzone=0.0), hid_device=dev)
    sm.connect()
    dev.feed(*[encode_motion((0, -35 * k, 0)) for k in range(1, 11)])
    np.testing.assert_allclose(_vec(sm.get_action())[0], 1.0)  # the latest report wins
    assert dev.pending == []
    sm.disconnect()


def test_missing_library_names_device_package_and_udev_rule(monkeypatch):
    monkeypatch.setitem(sys.modules, "hid", None)  # `import hid` raises ImportError
    sm = SpaceMouse(SpaceMouseConfig())
    with pytest.raises(DeviceUnavailableError) as err:
        sm.connect()
    msg = str(err.value)
    assert "SpaceMouse" in msg and "hidapi" in msg and "val_lerobot[teleop]" in msg and "udev" in msg
    assert not sm.is_connected


class FakeHidModule:
    """The `hid` module of the hidapi package: enumerate() and device()."""

    def __init__(self, devices, opened):
        self._devices, self._opened = devices, opened

    def enumerate(self, vendor_id=0, product_id=0):
        return list(self._devices)

    def device(self):
        opened = self._opened

        class _Device(FakeHidDevice):
            def open_path(self, path):
                opened.append(path)

            def set_nonblocking(self, flag):
                self.nonblocking = flag

        return _Device()


def test_no_spacemouse_among_hid_devices_is_one_clear_message(monkeypatch):
    keyboard = {"vendor_id": 0x046D, "product_id": 0xC31C, "path": b"/dev/hidraw0"}  # a Logitech keyboard
    monkeypatch.setitem(sys.modules, "hid", FakeHidModule([keyboard], []))
    sm = SpaceMouse(SpaceMouseConfig())
    with pytest.raises(DeviceUnavailableError, match="no SpaceMouse found"):
        sm.connect()


def test_a_known_spacemouse_is_found_and_opened(monkeypatch):
    opened = []
    devices = [
        {"vendor_id": 0x046D, "product_id": 0xC31C, "path": b"/dev/hidraw0"},
        {"vendor_id": 0x256F, "product_id": 0xC635, "path": b"/dev/hidraw3"},  # SpaceMouse Compact
    ]
    monkeypatch.setitem(sys.modules, "hid", FakeHidModule(devices, opened))
    sm = SpaceMouse(SpaceMouseConfig())
    sm.connect()
    assert opened == [b"/dev/hidraw3"]
    assert sm.get_action()["dx"] == 0.0
    sm.disconnect()
