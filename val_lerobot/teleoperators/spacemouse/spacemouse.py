"""SpaceMouse teleoperator: cap translation -> (dx, dy, dz), left button toggles the gripper.

Mapping (device axes in spacemouse/reports.py): pushing the cap away from you is +x, to the
left is +y, pulling it up is +z; the left button (button 0) toggles the gripper, the right
button (button 1) ends the episode. Rotation is read but unused (the action has no rotation).
"""

from __future__ import annotations

import numpy as np

from val_lerobot.teleoperators.base import DeltaTeleoperator, apply_deadzone
from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.spacemouse.config_spacemouse import SpaceMouseConfig
from val_lerobot.teleoperators.spacemouse.reports import SpaceMouseState, apply_report
from val_lerobot.teleoperators.unavailable import device_unavailable

VENDOR_IDS = (0x046D, 0x256F)
"""Logitech (older 3Dconnexion devices) and 3Dconnexion."""
PRODUCT_IDS = {
    0xC603: "SpacePilot",
    0xC623: "SpaceTraveler",
    0xC626: "SpaceNavigator",
    0xC627: "SpaceExplorer",
    0xC628: "SpaceNavigator for Notebooks",
    0xC62B: "SpaceMouse Pro",
    0xC62E: "SpaceMouse Wireless (cable)",
    0xC62F: "SpaceMouse Wireless (receiver)",
    0xC631: "SpaceMouse Pro Wireless (cable)",
    0xC632: "SpaceMouse Pro Wireless (receiver)",
    0xC635: "SpaceMouse Compact",
    0xC652: "3Dconnexion Universal Receiver",
}
UDEV_RULE = 'KERNEL=="hidraw*", ATTRS{idVendor}=="256f", MODE="0666"' + " (and the same with 046d)"
REPORT_SIZE = 64
MAX_REPORTS_PER_STEP = 256
"""Reports drained per control step at most (the device sends ~60-120/s while moving)."""
BUTTON_GRIPPER = 1 << 0
BUTTON_END_EPISODE = 1 << 1


def _device_error(problem: str):
    return device_unavailable("SpaceMouse (3Dconnexion)", problem, "hidapi", UDEV_RULE)


def open_spacemouse(vendor_id: int | None, product_id: int | None):
    """Open the first matching SpaceMouse with hidapi (non-blocking); clear error when impossible."""
    try:
        import hid  # the `hidapi` package
    except ImportError:
        raise _device_error("the HID library is not installed") from None
    candidates = [
        d
        for d in hid.enumerate()
        if (d["vendor_id"] == vendor_id if vendor_id is not None else d["vendor_id"] in VENDOR_IDS)
        and (d["product_id"] == product_id if product_id is not None else d["product_id"] in PRODUCT_IDS)
    ]
    if not candidates:
        raise _device_error("no SpaceMouse found among the USB HID devices (is it plugged in and readable?)")
    info = candidates[0]
    device = hid.device()
    try:
        device.open_path(info["path"])
    except OSError as e:
        raise _device_error(f"found {PRODUCT_IDS.get(info['product_id'], 'a device')} but cannot open it ({e})") from None
    device.set_nonblocking(True)
    return device


class SpaceMouse(DeltaTeleoperator):
    """A LeRobot Teleoperator for the 3Dconnexion SpaceMouse.

    `hid_device` injects an already-open device object (anything with hidapi's
    `read(size, timeout_ms=0) -> list[int]` and `close()`); tests pass a fake that replays reports.
    """

    config_class = SpaceMouseConfig
    name = "val_spacemouse"

    def __init__(self, config: SpaceMouseConfig, hid_device=None) -> None:
        super().__init__(config)
        self._injected = hid_device
        self._device = None
        self._state = SpaceMouseState()

    def _connect(self) -> None:
        self._device = self._injected if self._injected is not None else open_spacemouse(
            self.config.vendor_id, self.config.product_id
        )
        self._state = SpaceMouseState()

    def _disconnect(self) -> None:
        device, self._device = self._device, None
        if device is not None:
            device.close()

    def _poll(self) -> None:
        for _ in range(MAX_REPORTS_PER_STEP):
            report = self._device.read(REPORT_SIZE, 0)
            if not report:
                break
            pressed = apply_report(self._state, report)
            if pressed & BUTTON_GRIPPER:
                self._gripper.toggle()
            if pressed & BUTTON_END_EPISODE:
                self._emit(EpisodeEvent.END_EPISODE)

    def _read_action(self) -> np.ndarray:
        self._poll()
        x, y, z = self._state.translation
        # device x right, y towards the user, z down  ->  robot +x away, +y left, +z up
        mapped = np.array([-y, -x, -z])
        mapped = np.where(np.asarray(self.config.flip), -mapped, mapped)
        shaped = [float(np.clip(self.config.scale * apply_deadzone(v, self.config.deadzone), -1, 1)) for v in mapped]
        return np.array([*shaped, self._gripper.command], dtype=np.float32)
