"""Configuration of the synthetic test camera (`--robot.cameras='{front: {type: val_synthetic, ...}}'`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.cameras import CameraConfig


@CameraConfig.register_subclass("val_synthetic")
@dataclass
class SyntheticCameraConfig(CameraConfig):
    """Frames of a colour gradient with a square whose position advances with the frame count."""

    fps: int | None = 30
    width: int | None = 64
    height: int | None = 48
    seed: int = 0
    """Changes the colours."""
