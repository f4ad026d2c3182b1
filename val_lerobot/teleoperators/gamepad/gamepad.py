"""Gamepad teleoperator through Linux evdev: sticks -> (dx, dy, dz), buttons -> gripper and episodes.

Mapping (Xbox/PlayStation layout as the kernel names it):
    left stick up / down         +x / -x
    left stick left / right      +y / -y
    right stick up / down        +z / -z
    South button (A / cross)     toggle the gripper (starts open)
    Start                        end the episode now and keep it
    Select / Back                end the episode now and record it again
    Mode (the logo button)       stop recording
"""

from __future__ import annotations

import numpy as np

from val_lerobot.teleoperators.base import DeltaTeleoperator, apply_deadzone
from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.gamepad.config_gamepad import EvdevGamepadConfig
from val_lerobot.teleoperators.unavailable import device_unavailable

UDEV_RULE = 'KERNEL=="event*", SUBSYSTEM=="input", MODE="0660", GROUP="input"' + " (then 'sudo usermod -aG input $USER')"
MAX_EVENTS_PER_STEP = 1024

# evdev codes (linux/input-event-codes.h), kept here so this module imports without evdev.
EV_KEY, EV_ABS = 0x01, 0x03
ABS_X, ABS_Y, ABS_RX, ABS_RY = 0x00, 0x01, 0x03, 0x04
BTN_SOUTH, BTN_SELECT, BTN_START, BTN_MODE = 0x130, 0x13A, 0x13B, 0x13C
STICK_AXES = (ABS_X, ABS_Y, ABS_RY)
BUTTON_EVENTS = {
    BTN_START: EpisodeEvent.END_EPISODE,
    BTN_SELECT: EpisodeEvent.RERECORD,
    BTN_MODE: EpisodeEvent.STOP,
}


def _device_error(problem: str):
    return device_unavailable("gamepad", problem, "evdev", UDEV_RULE)


def _is_gamepad(device) -> bool:
    caps = device.capabilities()
    abs_codes = {c[0] if isinstance(c, tuple) else c for c in caps.get(EV_ABS, [])}
    return ABS_X in abs_codes and ABS_Y in abs_codes and BTN_SOUTH in set(caps.get(EV_KEY, []))


def open_gamepad(path: str | None):
    """Open the given or first evdev gamepad; one clear error when there is none."""
    try:
        import evdev
    except ImportError:
        raise _device_error("the evdev library is not installed") from None
    if path is not None:
        try:
            return evdev.InputDevice(path)
        except OSError as e:
            raise _device_error(f"cannot open {path} ({e.strerror})") from None
    for candidate in evdev.list_devices():
        try:
            device = evdev.InputDevice(candidate)
        except OSError:
            continue
        if _is_gamepad(device):
            return device
        device.close()
    raise _device_error("no gamepad found under /dev/input (is it plugged in and readable by you?)")


class EvdevGamepad(DeltaTeleoperator):
    """A LeRobot Teleoperator for a gamepad.

    `input_device` injects an already-open device object with evdev.InputDevice's `read()` (a
    generator of events; BlockingIOError when none are pending), `absinfo(code)` and `close()`;
    tests pass a fake that replays evdev.InputEvent objects.
    """

    config_class = EvdevGamepadConfig
    name = "val_gamepad"

    def __init__(self, config: EvdevGamepadConfig, input_device=None) -> None:
        super().__init__(config)
        self._injected = input_device
        self._device = None
        self._ranges: dict[int, tuple[float, float]] = {}
        self._axes = {code: 0.0 for code in STICK_AXES}

    def _connect(self) -> None:
        self._device = self._injected if self._injected is not None else open_gamepad(self.config.device)
        for code in STICK_AXES:
            info = self._device.absinfo(code)
            self._ranges[code] = (float(info.min), float(info.max))
        self._axes = {code: 0.0 for code in STICK_AXES}

    def _disconnect(self) -> None:
        device, self._device = self._device, None
        if device is not None:
            device.close()

    def _normalize(self, code: int, value: int) -> float:
        low, high = self._ranges[code]
        return float(np.clip(2.0 * (value - low) / (high - low) - 1.0, -1.0, 1.0)) if high > low else 0.0

    def handle_event(self, event) -> None:
        """Apply one evdev event (type, code, value) to the stick and button state."""
        if event.type == EV_ABS and event.code in self._axes:
            self._axes[event.code] = self._normalize(event.code, event.value)
        elif event.type == EV_KEY and event.value == 1:  # 1 = press, 0 = release, 2 = auto-repeat
            if event.code == BTN_SOUTH:
                self._gripper.toggle()
            elif event.code in BUTTON_EVENTS:
                self._emit(BUTTON_EVENTS[event.code])

    def _poll(self) -> None:
        try:
            for i, event in enumerate(self._device.read()):
                self.handle_event(event)
                if i + 1 >= MAX_EVENTS_PER_STEP:
                    break
        except BlockingIOError:
            pass  # nothing pending
        except OSError as e:
            raise _device_error(f"the gamepad stopped responding ({e.strerror})") from None

    def _read_action(self) -> np.ndarray:
        self._poll()
        # stick y grows downwards: up on a stick is -y
        raw = np.array([-self._axes[ABS_Y], -self._axes[ABS_X], -self._axes[ABS_RY]])
        shaped = [float(np.clip(self.config.scale * apply_deadzone(v, self.config.deadzone), -1, 1)) for v in raw]
        return np.array([*shaped, self._gripper.command], dtype=np.float32)
