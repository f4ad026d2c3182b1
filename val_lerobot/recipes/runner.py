"""Run a recipe: its phases in order, each skipped when done, resumed when interrupted."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any

from val_lerobot import seeds
from val_lerobot.recipes.config import PHASES, RecipeConfig
from val_lerobot.recipes.phases.afford import phase_afford
from val_lerobot.recipes.phases.collect import phase_collect
from val_lerobot.recipes.phases.common import Artifacts
from val_lerobot.recipes.phases.evaluate import phase_evaluate
from val_lerobot.recipes.phases.offline import phase_offline
from val_lerobot.recipes.phases.online import phase_online
from val_lerobot.recipes.phases.represent import phase_represent
from val_lerobot.recipes.run import Run

log = logging.getLogger(__name__)

PhaseFn = Callable[[Run, Artifacts], dict[str, Any]]

PHASE_FNS: dict[str, PhaseFn] = {
    "collect": phase_collect,
    "represent": phase_represent,
    "afford": phase_afford,
    "offline": phase_offline,
    "online": phase_online,
    "evaluate": phase_evaluate,
}
"""The function of every phase in PHASES."""


def seed_phase(seed: int, phase: str) -> None:
    """Seed the global RNGs at the start of a phase (model initialization draws from them), from
    the run's seed and the phase alone: the same whether earlier phases ran in this process, ran in
    an earlier (killed) invocation, or were loaded from disk."""
    import random

    import numpy as np
    import torch

    s = seeds.phase(seed, PHASES.index(phase))
    random.seed(s)
    np.random.seed(s % 2**32)
    torch.manual_seed(s)


def run_recipe(cfg: RecipeConfig) -> dict[str, dict[str, Any]]:
    """Run every phase of `cfg` not in `cfg.skip`; returns each phase's summary."""
    missing = [p for p in PHASES if p not in cfg.skip and p not in PHASE_FNS]
    if missing:
        from val_lerobot.errors import UserError

        raise UserError(
            f"phase(s) {', '.join(missing)} are not implemented in this version; "
            f"add skip={','.join(sorted(set(cfg.skip) | set(missing)))} to run the others"
        )
    from val_lerobot.policies.common.device import resolve_device

    from val_lerobot.recipes import distributed

    device = resolve_device(cfg.device)  # a CUDA request without CUDA: one line, before anything is written
    if distributed.active():  # accelerate launch: this rank's GPU; the other ranks join represent and afford
        device = distributed.local_device(device)
        distributed.accelerator(device)
        if not distributed.is_main():
            return _follow(cfg, device)
    if cfg.threads:
        import torch

        torch.set_num_threads(cfg.threads)
    if cfg.env == "real" and not {"online", "evaluate"} <= set(cfg.skip):
        from val_lerobot.envs import check_robot

        check_robot(cfg.robot)
    run = Run(cfg, device)
    log.info("device: %s (device=%s)", device, cfg.device)
    if run.done("evaluate") is None:
        from val_lerobot.recipes.phases.evaluate import check_evaluation_tasks

        check_evaluation_tasks(cfg)  # before anything is written or trained
    from val_lerobot.recipes.phases.common import check_given_data, check_given_models

    check_given_data(run)  # every input checked before the run dir is written
    check_given_models(run)
    run.prepare()
    from val_lerobot.options import to_dict
    from val_lerobot.recipes import tracking

    try:
        tracking.open_tracker(cfg.tracking.backend, run.dir, cfg.tracking.project, cfg.tracking.wandb_mode,
                              name=f"{cfg.name}-seed{cfg.seed}", config=to_dict(cfg))
        return _run_phases(cfg, run)
    finally:
        tracking.close_tracker()  # a no-op if it never opened
        run.close()


def _follow(cfg: RecipeConfig, device) -> dict[str, dict[str, Any]]:
    """A rank other than 0 under accelerate launch: wait for rank 0 before each data-parallel phase (it
    checks, collects and writes), train in it if rank 0 does, then end (recipes/distributed.py)."""
    from val_lerobot.recipes import distributed

    run, art = Run(cfg, device), Artifacts()
    for phase in distributed.DATA_PARALLEL_PHASES:
        distributed.barrier()  # rank 0 is at the same phase, with the earlier ones done
        if phase in cfg.skip or run.done(phase) is not None:
            continue
        log.info("phase %s: rank %d of %d joins", phase, *distributed.world())
        seed_phase(cfg.seed, phase)
        PHASE_FNS[phase](run, art)
        art.representation = art.affordance = None  # later phases load rank 0's saved models
    return {}


def _run_phases(cfg: RecipeConfig, run: Run) -> dict[str, dict[str, Any]]:
    from val_lerobot.recipes import distributed

    art = Artifacts()
    summaries: dict[str, dict[str, Any]] = {}
    for phase in PHASES:
        if phase in distributed.DATA_PARALLEL_PHASES:
            distributed.barrier()  # the other ranks (accelerate launch) read the run's state from here
        if phase in cfg.skip:
            continue
        done = run.done(phase)
        if done is not None:
            log.info("phase %s: already done, skipping (%s)", phase, run.dir / phase / "DONE.json")
            summaries[phase] = done
            continue
        log.info("phase %s: starting", phase)
        seed_phase(cfg.seed, phase)
        t0 = time.perf_counter()
        summary = PHASE_FNS[phase](run, art)
        summary["seconds"] = round(time.perf_counter() - t0, 2)
        run.mark_done(phase, summary)
        summaries[phase] = summary
        log.info("phase %s: done in %.1f s", phase, summary["seconds"])
    from val_lerobot.recipes.report import write_report

    try:
        log.info("report: %s", write_report(run))
    except Exception:  # noqa: BLE001 - the trained models are on disk; a broken plot must not hide that
        log.exception("the report could not be written (the run's models and results are complete)")
    return summaries
