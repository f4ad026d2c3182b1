"""Parse 3Dconnexion SpaceMouse HID input reports into a 6-axis motion and a button bitmask.

Report layouts (little-endian int16 axes, about +-350 at full deflection):
  id 1, 6 data bytes:  translation x, y, z                   (older devices: SpaceNavigator, ...)
  id 1, 12 data bytes: translation x, y, z, rotation rx, ry, rz  (newer: SpaceMouse Compact/Wireless)
  id 2, 6 data bytes:  rotation rx, ry, rz                   (older devices)
  id 3:                buttons, one bit per button, byte 1 first
Device axes: x to the right, y towards the user, z downwards (pressing the cap down is +z).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FULL_SCALE = 350.0
"""Raw axis value at full deflection (3Dconnexion devices report roughly +-350)."""

REPORT_TRANSLATION = 1
REPORT_ROTATION = 2
REPORT_BUTTONS = 3


@dataclass
class SpaceMouseState:
    """Latest device reading: axes normalized by FULL_SCALE (about [-1, 1]) and pressed buttons."""

    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    buttons: int = 0


def _axes(data: bytes | list[int], offset: int) -> np.ndarray:
    raw = np.frombuffer(bytes(data[offset : offset + 6]), dtype="<i2").astype(np.float64)
    return raw / FULL_SCALE


def apply_report(state: SpaceMouseState, report: bytes | list[int]) -> int:
    """Update `state` from one raw report (report id first); returns the newly pressed buttons."""
    if not report:
        return 0
    report_id = report[0]
    data = report[1:]
    if report_id == REPORT_TRANSLATION and len(data) >= 6:
        state.translation = _axes(data, 0)
        if len(data) >= 12:
            state.rotation = _axes(data, 6)
    elif report_id == REPORT_ROTATION and len(data) >= 6:
        state.rotation = _axes(data, 0)
    elif report_id == REPORT_BUTTONS:
        buttons = int.from_bytes(bytes(data[:4]), "little")
        pressed = buttons & ~state.buttons
        state.buttons = buttons
        return pressed
    return 0


def encode_motion(translation: tuple[int, int, int], rotation: tuple[int, int, int] | None = None) -> bytes:
    """The raw report a device sends for this motion (id 1; 12 data bytes when rotation is given)."""
    axes = list(translation) + (list(rotation) if rotation is not None else [])
    return bytes([REPORT_TRANSLATION]) + np.asarray(axes, dtype="<i2").tobytes()


def encode_buttons(mask: int) -> bytes:
    """The raw report a device sends when the set of pressed buttons changes."""
    return bytes([REPORT_BUTTONS]) + int(mask).to_bytes(2, "little")
