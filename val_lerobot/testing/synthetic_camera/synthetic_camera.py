"""The synthetic test camera: frames made on demand, no device, no background thread."""

from __future__ import annotations

import numpy as np
from lerobot.cameras.camera import Camera
from lerobot.utils.errors import DeviceAlreadyConnectedError, DeviceNotConnectedError

from val_lerobot.testing.synthetic_camera.config_synthetic_camera import SyntheticCameraConfig


class SyntheticCamera(Camera):
    """HxWx3 uint8 RGB frames: a gradient plus a square that moves one pixel per frame."""

    def __init__(self, config: SyntheticCameraConfig):
        super().__init__(config)
        self.config = config
        self._connected = False
        self._count = 0
        rng = np.random.default_rng(config.seed)
        h, w = config.height, config.width
        yy, xx = np.mgrid[0:h, 0:w]
        tint = rng.integers(0, 255, size=3)
        self._base = np.stack([(xx * 255 // max(w - 1, 1)), (yy * 255 // max(h - 1, 1)), np.full((h, w), tint[2])], axis=-1).astype(np.uint8)

    @property
    def is_connected(self) -> bool:
        return self._connected

    @staticmethod
    def find_cameras() -> list[dict]:
        return []

    def connect(self, warmup: bool = True) -> None:
        if self._connected:
            raise DeviceAlreadyConnectedError(f"{self} already connected")
        self._connected = True

    def read(self) -> np.ndarray:
        if not self._connected:
            raise DeviceNotConnectedError(f"{self} is not connected")
        frame = self._base.copy()
        h, w = frame.shape[:2]
        side = max(2, min(h, w) // 6)
        x = self._count % max(1, w - side)
        frame[h // 2 - side // 2 : h // 2 + side // 2, x : x + side] = (255, 255, 255)
        self._count += 1
        return frame

    def async_read(self, timeout_ms: float = 200) -> np.ndarray:
        return self.read()

    def read_latest(self, max_age_ms: int = 500) -> np.ndarray:
        return self.read()

    def disconnect(self) -> None:
        if not self._connected:
            raise DeviceNotConnectedError(f"{self} is not connected")
        self._connected = False
