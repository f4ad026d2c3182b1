"""Metrics of a run: every phase appends rows to its `metrics.jsonl` through `record`, which also
forwards the numbers to TensorBoard or Weights & Biases (offline by default) when the recipe asks.

    val-train recipe=quickstart tracking.backend=tensorboard   # then: tensorboard --logdir <run_dir>/tensorboard
    val-train recipe=quickstart tracking.backend=wandb         # offline run in <run_dir>/wandb; `wandb sync` it later
"""

from __future__ import annotations

import json
import logging
import math
import os
from pathlib import Path
from typing import Any

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

_backend: Any = None
"""The open tracker of this process (None: metrics only go to the jsonl files)."""


class _TensorBoard:
    def __init__(self, logdir: Path):
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError as e:
            raise UserError("tracking.backend=tensorboard needs the tensorboard package: pip install tensorboard "
                            "(or the project's [tracking] extra)") from e
        self.writer = SummaryWriter(log_dir=str(logdir))

    def log(self, scalars: dict[str, float], step: int) -> None:
        for tag, value in scalars.items():
            self.writer.add_scalar(tag, value, step)
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


class _WandB:
    def __init__(self, run_dir: Path, project: str, mode: str, name: str, config: dict):
        if mode == "offline":  # nothing leaves the machine: not even wandb's crash reports (sentry)
            os.environ.setdefault("WANDB_ERROR_REPORTING", "false")
        try:
            import wandb
        except ImportError as e:
            raise UserError("tracking.backend=wandb needs the wandb package: pip install wandb") from e
        self.run = wandb.init(project=project, dir=str(run_dir), mode=mode, name=name, config=config)

    def log(self, scalars: dict[str, float], step: int) -> None:
        self.run.log({**scalars, "step": step})

    def close(self) -> None:
        self.run.finish()


def open_tracker(backend: str, run_dir: Path, project: str = "val_lerobot", mode: str = "offline",
                 name: str = "run", config: dict | None = None) -> None:
    """Start forwarding `record`ed metrics to `backend` ("none", "tensorboard" or "wandb")."""
    global _backend
    close_tracker()
    if backend == "tensorboard":
        _backend = _TensorBoard(Path(run_dir) / "tensorboard")
    elif backend == "wandb":
        _backend = _WandB(Path(run_dir), project, mode, name, config or {})
    log.info("metrics: jsonl files%s", f" and {backend}" if _backend is not None else "")


def close_tracker() -> None:
    global _backend
    if _backend is not None:
        _backend.close()
        _backend = None


def record(path: Path, row: dict[str, Any], phase: str, step: int) -> None:
    """Append `row` to the jsonl file at `path`, and its finite numbers to the tracker as `<phase>/<key>`."""
    with Path(path).open("a") as f:
        f.write(json.dumps(row) + "\n")
    if _backend is not None:
        scalars = {f"{phase}/{k}": float(v) for k, v in _flat(row).items()
                   if k not in _COUNTERS and isinstance(v, (int, float)) and math.isfinite(v)}
        _backend.log(scalars, int(step))


def drop_rows_after(path: Path, key: str, value: int) -> int:
    """Remove the rows of the jsonl file at `path` whose `key` is above `value`: those a killed run wrote
    after the checkpoint it is resumed from, which the resumed run writes again. Returns how many went
    (the file is rewritten atomically; a missing file, or one with nothing to drop, is left alone)."""
    path = Path(path)
    if not path.is_file():
        return 0
    lines = path.read_text().splitlines()
    keep = [line for line in lines if line.strip() and not json.loads(line).get(key, value) > value]
    dropped = sum(1 for line in lines if line.strip()) - len(keep)
    if dropped:
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(line + "\n" for line in keep))
        os.replace(tmp, path)
    return dropped


_COUNTERS = {"step", "env_steps", "episode", "scene"}
"""Row keys that are the x axis or a label, not a metric."""


def _flat(row: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in row.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}/"))
        else:
            out[prefix + k] = v
    return out
