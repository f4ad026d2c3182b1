"""Affordance goals presampled per initial frame, served to the relabeller by z_0.

Sampling the PixelCNN costs about a full network pass per goal, far more than an AWAC update, so
(as the authors' code, which presampled 5,000 goals) goals are drawn once per initial frame and
reused: the relabeller asks for goals given a batch of z_0 and gets a random presampled goal of
the matching initial frame.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import Tensor
from tqdm.auto import tqdm

from val_lerobot.errors import UserError


class GoalPool:
    """`pool(z0) -> z_g`: for each row of z0 (B, D), one of the goals presampled for the initial frame
    nearest it. Built from E initial latents and K goals each; `GoalPool.union` joins pools of
    different K (the prior episodes' few goals each and the practised scenes' many)."""

    def __init__(self, initial: Tensor, goals: Tensor, generator: torch.Generator | None = None):
        E, K, D = goals.shape
        if initial.shape != (E, D):
            raise UserError(f"goal pool: {tuple(initial.shape)} initial latents for goals of shape {(E, K, D)}")
        on = initial.device  # the index tables live with the goals (a pool on the training device)
        self._set(initial.float(), goals.float().reshape(E * K, D), torch.arange(E, device=on) * K,
                  torch.full((E,), K, device=on), generator)

    def _set(self, initial: Tensor, flat: Tensor, first: Tensor, count: Tensor, generator) -> None:
        self.initial, self.generator = initial, generator
        self.flat, self.first, self.count = flat, first, count
        """Every goal, those of initial frame e at rows first[e] .. first[e] + count[e] - 1."""
        self._sq_norm = (self.initial**2).sum(1)  # (E,)

    @classmethod
    def union(cls, pools: list[GoalPool], generator: torch.Generator | None = None) -> GoalPool:
        """One pool holding every initial frame of `pools` with its own goals."""
        if not pools:
            raise UserError("goal pool: nothing to join")
        offsets = torch.tensor([0] + [len(p.flat) for p in pools[:-1]]).cumsum(0)
        out = cls.__new__(cls)
        out._set(torch.cat([p.initial for p in pools]), torch.cat([p.flat for p in pools]),
                 torch.cat([p.first + o for p, o in zip(pools, offsets)]), torch.cat([p.count for p in pools]), generator)
        return out

    def to(self, device: torch.device | str) -> GoalPool:
        """This pool with its tensors on `device` (the replay buffer's; its generator stays on the CPU)."""
        self._set(self.initial.to(device), self.flat.to(device), self.first.to(device), self.count.to(device),
                  self.generator)
        return self

    def __len__(self) -> int:
        """Initial frames held."""
        return len(self.initial)

    def lookup(self, z0: Tensor) -> Tensor:
        """Row of `initial` nearest to each z0 (exact for latents of the same frames)."""
        d = self._sq_norm[None, :] - 2.0 * z0.float() @ self.initial.T  # ||z0 - e||^2 minus ||z0||^2
        return d.argmin(dim=1)

    def __call__(self, z0: Tensor) -> Tensor:
        rows = self.lookup(z0)
        count = self.count[rows]
        k = (torch.rand(len(rows), generator=self.generator).to(count.device) * count).long().clamp_(max=count - 1)
        return self.flat[self.first[rows] + k]


def presample(
    sample_goals: Callable[[Tensor, int, int], Tensor],
    initial_codes: Tensor,
    per_frame: int,
    batch: int = 64,
    seed: int = 0,
    desc: str = "affordance goals",
) -> Tensor:
    """Goals (E, per_frame, D) for E initial frames, by `sample_goals(codes_0, num_samples, seed)`."""
    out = []
    n = len(initial_codes)
    step = max(1, batch // per_frame)
    for i in tqdm(range(0, n, step), desc=desc, leave=False, disable=n <= step):
        g = sample_goals(initial_codes[i : i + step], per_frame, seed + i)
        out.append(g.view(-1, per_frame, g.shape[-1]))
    return torch.cat(out)
