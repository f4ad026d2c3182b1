"""Checkpoints written atomically: every file goes to a temporary name first, then is renamed.

A crash or a full disk during `save_pretrained` leaves the previous files (or nothing) in the
target directory, never a truncated `model.safetensors` that looks complete.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path


class AtomicSaveMixin:
    """Mixin for a `PreTrainedPolicy`: `_save_pretrained` writes into a temp dir, then renames.

    The weights are renamed last, so a directory with `model.safetensors` has a complete config.
    Subclasses may override `_write_extra(tmp_dir)` to add more files (also renamed into place).
    """

    def _write_extra(self, tmp_dir: Path) -> None:
        """Write additional files into `tmp_dir` (default: none)."""

    def _save_pretrained(self, save_directory: Path) -> None:  # type: ignore[override]
        save_directory = Path(save_directory)
        save_directory.mkdir(parents=True, exist_ok=True)
        tmp_dir = Path(tempfile.mkdtemp(prefix=".tmp-save-", dir=save_directory))
        try:
            super()._save_pretrained(tmp_dir)  # type: ignore[misc]  # config.json + model.safetensors
            self._write_extra(tmp_dir)
            names = sorted(os.listdir(tmp_dir), key=lambda n: n == "model.safetensors")
            for name in names:
                target = save_directory / name
                if (tmp_dir / name).is_dir():
                    if target.exists():
                        shutil.rmtree(target)
                os.replace(tmp_dir / name, target)
        finally:
            shutil.rmtree(tmp_dir, ignore_errors=True)
