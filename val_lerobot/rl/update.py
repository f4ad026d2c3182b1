"""The AWAC update loop: one optimiser step per batch (the online loop that calls it: rl/online.py).

`AWACUpdater.step(batch)` is the hot path: fused Adam over both param groups (policy with weight
decay, critics without), gradients freed with `set_to_none`, the loss under the policy's bf16
autocast, then the Polyak step of the target critics with one `_foreach_lerp_`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import torch
from torch import Tensor
from tqdm.auto import tqdm

from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.rl.relabel import TransitionSampler

log = logging.getLogger(__name__)


class AWACUpdater:
    """Owns the optimiser of an `AWACPolicy` and applies one AWAC update per `step`."""

    def __init__(self, policy: AWACPolicy, fused: bool = True):
        self.policy = policy
        # Note: torch.optim.Adam's coupled L2 `weight_decay`, as the authors' code (not AdamW).
        self.optimizer = torch.optim.Adam(policy.get_optim_params(), fused=fused)
        self.num_updates = 0

    def step(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        """One gradient step on `batch`; returns detached statistics (tensors: no sync, no .item())."""
        self.policy.train()
        self.optimizer.zero_grad(set_to_none=True)
        loss, stats = self.policy.loss_terms(batch)
        loss.backward()
        self.optimizer.step()
        self.policy.update()
        self.num_updates += 1
        return stats

    def state_dict(self) -> dict:
        return {"optimizer": self.optimizer.state_dict(), "num_updates": self.num_updates}

    def load_state_dict(self, state: dict) -> None:
        self.load_moments(state["optimizer"])
        self.num_updates = int(state["num_updates"])

    def load_moments(self, optimizer_state: dict) -> None:
        """Go on from a saved Adam state (moments, step counts) under this policy's learning rates and
        weight decays: `torch.optim` would restore the saved ones, so a policy configured with other rates
        than the saved optimizer's would silently train at the old ones."""
        self.optimizer.load_state_dict(optimizer_state)
        for group, wanted in zip(self.optimizer.param_groups, self.policy.get_optim_params()):
            group["lr"], group["weight_decay"] = wanted["lr"], wanted["weight_decay"]


def run_updates(updater: AWACUpdater, sampler: TransitionSampler, n: int, *, log_every: int = 1000,
                on_log: Callable[[int, dict[str, float]], None] | None = None, desc: str = "AWAC updates",
                progress: bool = True, bar: tqdm | None = None) -> dict[str, float]:
    """n updates on batches from `sampler`; every `log_every` updates, the running means go to `on_log`
    (and the log). Returns the means over the last logging window. `bar`: a progress bar of a longer run
    (e.g. a phase trained in chunks between checkpoints) that each update advances, instead of one of its own."""
    sums: dict[str, Tensor] = {}
    count, last = 0, {}
    for i in tqdm(range(n), desc=desc, disable=bar is not None or not progress or n < 2, leave=False):
        stats = updater.step(sampler.sample())
        if bar is not None:
            bar.update(1)
        for k, v in stats.items():
            sums[k] = sums[k] + v if k in sums else v.clone()
        count += 1
        if count == log_every or i == n - 1:
            last = {k: float(v) / count for k, v in sums.items()}
            sums, count = {}, 0
            if on_log is not None:
                on_log(updater.num_updates, last)
            log.debug("update %d: %s", updater.num_updates, last)
    return last


def train_offline(updater: AWACUpdater, sampler: TransitionSampler, steps: int = 25_000, **kwargs) -> dict[str, float]:
    """Offline phase: `steps` updates on the prior data in the buffer (paper: 25,000)."""
    log.info("offline AWAC: %d updates on %d transitions", steps, sampler.buffer.num_transitions)
    return run_updates(updater, sampler, steps, desc="offline AWAC", **kwargs)
