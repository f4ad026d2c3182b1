"""The live view of a recording: a rerun viewer when a display is available, else a saved .rrd."""

from __future__ import annotations

import logging
import os
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class LiveView:
    """Logs camera frames, state and action of each recorded frame to rerun."""

    def __init__(self, mode: str, rrd_path: Path) -> None:
        self.mode = "live" if mode == "auto" and has_display() else ("save" if mode == "auto" else mode)
        self.rrd_path: Path | None = None
        self._rec = None
        if self.mode == "off":
            return
        import rerun as rr

        self._rr = rr
        self._rec = rr.RecordingStream(application_id="val_record")
        if self.mode == "live":
            try:
                self._rec.spawn()
            except Exception as e:  # noqa: BLE001 - no viewer binary / cannot open a window
                log.warning("cannot open the rerun viewer (%s); saving %s instead", e, rrd_path)
                self.mode = "save"
        if self.mode == "save":
            rrd_path.parent.mkdir(parents=True, exist_ok=True)
            self._rec.save(rrd_path)
            self.rrd_path = rrd_path

    def log(self, episode: int, frame_index: int, fps: float, frame: dict, images: list[str], vectors: list[str]) -> None:
        if self._rec is None:
            return
        rr, rec = self._rr, self._rec
        rec.set_time("frame_index", sequence=frame_index)
        rec.set_time("timestamp", duration=frame_index / fps)
        base = f"episode_{episode}"
        for key in images:
            rec.log(f"{base}/{key}", rr.Image(frame[key]))
        for key in vectors:
            rec.log(f"{base}/{key}", rr.Scalars(np.asarray(frame[key], dtype=np.float64)))

    def close(self) -> None:
        if self._rec is None:
            return
        self._rec.flush()
        if self.mode == "save":
            self._rec.disconnect()
        self._rec = None
