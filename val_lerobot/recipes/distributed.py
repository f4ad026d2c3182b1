"""Data-parallel training of the represent and afford phases across processes, with `accelerate launch`.

    accelerate launch --multi_gpu --num_processes 4 -m val_lerobot.cli.train recipe=quickstart device=cuda

Under a launcher that starts several processes (WORLD_SIZE > 1: accelerate launch, torchrun), rank 0
is the run: it checks the inputs, holds the run dir, collects, runs every phase and writes everything.
The other ranks join only the two supervised phases: each draws its own batches (`<phase>.batch_size`
per process, so the effective batch is that times the processes), the gradients are averaged
(DistributedDataParallel through accelerate: NCCL on GPUs, gloo with device=cpu), and rank 0 alone
writes checkpoints, metrics and the model. Offline and online AWAC and the evaluation run on rank 0
(the other ranks end after the afford phase). One process (no launcher): nothing here is used.
"""

from __future__ import annotations

import contextlib
import os
from datetime import timedelta

import torch

DATA_PARALLEL_PHASES = ("represent", "afford")
"""The phases whose training the other ranks join."""

WAIT = timedelta(hours=24)
"""How long a rank waits for the others at a barrier (rank 0 may collect prior data for hours meanwhile;
a rank that fails ends the launcher's whole group at once)."""

_ACCELERATOR = None


def world() -> tuple[int, int]:
    """(rank, world size) from the launcher's environment; (0, 1) without one."""
    return int(os.environ.get("RANK", "0")), int(os.environ.get("WORLD_SIZE", "1"))


def active() -> bool:
    """Started by a launcher with several processes."""
    return world()[1] > 1


def is_main() -> bool:
    return world()[0] == 0


def local_device(device: torch.device) -> torch.device:
    """The device of this process: its own GPU (LOCAL_RANK) when the run is on CUDA, else `device`."""
    if active() and device.type == "cuda":
        return torch.device("cuda", int(os.environ.get("LOCAL_RANK", "0")))
    return device


def accelerator(device: torch.device | None = None):
    """The process's `accelerate.Accelerator` (made once, on the first call, which joins the process
    group: gloo for the CPU, NCCL for CUDA); None without a launcher."""
    global _ACCELERATOR
    if _ACCELERATOR is None and active():
        from accelerate import Accelerator
        from accelerate.utils import InitProcessGroupKwargs

        cpu = device is None or torch.device(device).type == "cpu"
        _ACCELERATOR = Accelerator(cpu=cpu, kwargs_handlers=[InitProcessGroupKwargs(timeout=WAIT)])
    return _ACCELERATOR


def barrier() -> None:
    """Every rank waits here for the others (a no-op in one process)."""
    acc = accelerator()
    if acc is not None:
        acc.wait_for_everyone()


@contextlib.contextmanager
def main_first():
    """Rank 0 runs the block first (e.g. writes a cache), then the other ranks (which read it)."""
    acc = accelerator()
    if acc is None:
        yield
        return
    with acc.main_process_first():
        yield


def rank_seed(seed: int) -> int:
    """A rank's own seed for its batches: rank 0 keeps the run's (one process gives the same run)."""
    rank = world()[0]
    if rank == 0:
        return seed
    from val_lerobot import seeds

    return seeds.rank(seed, rank)
