"""One clear message when a teleoperation device or its Python package is missing."""

from __future__ import annotations

from val_lerobot.errors import UserError

TELEOP_EXTRA = "pip install 'val_lerobot[teleop]'"
"""How to install every optional teleoperation package at once."""


class DeviceUnavailableError(UserError, ConnectionError):
    """A teleoperation device cannot be used: not plugged in, no permission, or no driver package."""


def device_unavailable(device: str, problem: str, package: str, udev_rule: str | None = None) -> DeviceUnavailableError:
    """Build the message: which device, what went wrong, which pip package / extra and udev rule fix it."""
    parts = [f"{device}: {problem}.", f"It needs the Python package '{package}' ({TELEOP_EXTRA})"]
    if udev_rule:
        parts[-1] += (
            f" and, on Linux, read access to the device: add the udev rule '{udev_rule}' to "
            "/etc/udev/rules.d/99-val-lerobot.rules, run 'sudo udevadm control --reload-rules', and replug it"
        )
    return DeviceUnavailableError(" ".join(parts) + ".")
