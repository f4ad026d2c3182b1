"""The supervised training loop of the representation and affordance phases, exactly resumable.

Batches come from `sample_batch(generator)`: all data-order randomness flows through that one
seeded generator, and its state (with the global torch RNG that augmentations use) is saved in
every checkpoint, so a run killed at any moment and restarted ends with the same weights as an
uninterrupted run.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from pathlib import Path

import torch
from tqdm.auto import tqdm

from val_lerobot.errors import UserError
from val_lerobot.policies.common.device import module_device, to_device
from val_lerobot.recipes import distributed
from val_lerobot.recipes.tracking import drop_rows_after, record
from val_lerobot.recipes.checkpoint import checkpoint, resume, training_generators

log = logging.getLogger(__name__)


def fit(
    policy,
    sample_batch: Callable[[torch.Generator], dict],
    *,
    steps: int,
    lr: float,
    out_dir: Path,
    seed: int,
    checkpoint_every: int = 1000,
    log_every: int = 100,
    desc: str = "train",
    progress: bool = True,
    validate: Callable[[], dict[str, float]] | None = None,
) -> dict[str, float]:
    """Train `policy` (a PreTrainedPolicy whose forward returns (loss, dict)) for `steps` steps.

    Writes `<out_dir>/checkpoint/` every `checkpoint_every` steps, `<out_dir>/metrics.jsonl` every
    `log_every` steps, and returns the mean loss terms of the last logging window. `validate`, if given,
    is called in eval mode without gradients at every checkpoint; its terms are logged to metrics.jsonl
    and the last ones are returned with the loss terms. It leaves the training state untouched (the
    global RNG is restored after it), so a resumed run still ends with the same weights.

    Under `accelerate launch` with several processes (recipes/distributed.py) every rank runs this loop
    on batches of its own (rank 0's are the single-process run's), the gradients are averaged across
    ranks, and rank 0 alone writes checkpoints and metrics and runs `validate`. A resumed multi-process run
    draws the other ranks' batches afresh, so it is not bit-identical to an uninterrupted one.
    """
    device = module_device(policy)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ckpt_dir = out_dir / "checkpoint"
    optimizer = torch.optim.Adam(policy.get_optim_params(), lr=lr)
    generator = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    generators = training_generators(policy, generator)
    state = resume(ckpt_dir, policy, generators)
    start = 0
    if state is not None:
        optimizer.load_state_dict(state.optimizer)
        start = state.step
        log.info("%s: resuming from step %d (%s)", desc, start, ckpt_dir)
    acc, main = distributed.accelerator(device), distributed.is_main()
    forward = policy.forward
    if acc is not None:  # data-parallel: DDP over the ranks, rank 0's weights broadcast to the others
        if not main:
            generator.manual_seed(distributed.rank_seed(seed) + start)
            torch.manual_seed(distributed.rank_seed(seed) + start)
        forward, optimizer = acc.prepare(policy, optimizer)
        progress = progress and main
        log.info("%s: data-parallel, rank %d of %d", desc, *distributed.world())
    metrics_path = out_dir / "metrics.jsonl"
    if start == 0 and metrics_path.exists() and main:
        metrics_path.unlink()
    elif main:
        drop_rows_after(metrics_path, "step", start)  # rows a killed run logged past its last checkpoint

    sums: dict[str, float] = {}
    count, last, t0 = 0, {}, time.perf_counter()
    policy.train()
    bar = tqdm(range(start, steps), desc=desc, initial=start, total=steps, disable=not progress, leave=False)
    for step in bar:
        batch = to_device(sample_batch(generator), device)  # the same tensors where they are there already
        loss, terms = forward(batch)
        if not torch.isfinite(loss):
            raise UserError(f"{desc}: the loss became {loss.item()} at step {step}; lower the learning rate")
        optimizer.zero_grad(set_to_none=True)
        if acc is None:
            loss.backward()
        else:
            acc.backward(loss)
        optimizer.step()
        for k, v in {"loss": loss.detach(), **terms}.items():
            if isinstance(v, (int, float)) or (torch.is_tensor(v) and v.numel() == 1):
                sums[k] = sums.get(k, 0.0) + float(v)
        count += 1
        done = step + 1
        if count == log_every or done == steps:
            last = {k: v / count for k, v in sums.items()}
            rate = count / max(time.perf_counter() - t0, 1e-9)
            if main:
                record(metrics_path, {"step": done, "steps_per_s": rate, **last}, phase=out_dir.name, step=done)
            bar.set_postfix(loss=f"{last['loss']:.4g}")
            sums, count, t0 = {}, 0, time.perf_counter()
        if (done % checkpoint_every == 0 or done == steps) and main:
            checkpoint(ckpt_dir, policy, done, optimizer.state_dict(), generators)
            if validate is not None:
                val = _validate(policy, validate)
                record(metrics_path, {"step": done, **val}, phase=out_dir.name, step=done)
                log.info("%s: step %d, %s", desc, done, ", ".join(f"{k} {v:.4g}" for k, v in val.items()))
                last = {**last, **val}
    bar.close()
    if last and not all(math.isfinite(v) for v in last.values()):
        raise UserError(f"{desc}: non-finite loss terms {last}")
    return last


def _validate(policy, validate: Callable[[], dict[str, float]]) -> dict[str, float]:
    policy.eval()
    try:
        with torch.no_grad(), torch.random.fork_rng(devices=[]):
            return {k: float(v) for k, v in validate().items()}
    finally:
        policy.train()
