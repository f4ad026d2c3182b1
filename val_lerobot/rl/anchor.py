"""Practice batches whose prior-data rows teach the policy the offline policy's own actions.

Further updates on the prior data's recorded actions keep fitting them, and in new scenes that costs
a cloned policy success it had (docs/benchmarks.md, "Random starts": uniform sampling loses as much
as practice does). `AnchoredBatches` wraps a `TransitionSampler` and, on every batch, sets the
policy's cloning target (POLICY_TARGET_ACTION) to the frozen offline policy's mean action on the
rows drawn from prior episodes, and to the recorded action on the practice rows. The critics still
learn from the recorded actions.
"""

from __future__ import annotations

import copy

import torch
from torch import Tensor

from val_lerobot.constants import ACTION, GOAL_LATENT, OBS_LATENT
from val_lerobot.policies.awac.modeling_awac import POLICY_TARGET_ACTION, AWACPolicy
from val_lerobot.rl.relabel import TransitionSampler


class AnchoredBatches:
    """`sample()` = the sampler's batch plus POLICY_TARGET_ACTION (B, A): the anchor's mean action on rows
    from episodes with id < `first_practice_episode`, the recorded action elsewhere."""

    def __init__(self, sampler: TransitionSampler, policy: AWACPolicy, first_practice_episode: int):
        self.sampler, self.first_practice_episode = sampler, int(first_practice_episode)
        self.anchor = copy.deepcopy(policy).eval()  # the policy as practice starts, frozen
        for p in self.anchor.parameters():
            p.requires_grad_(False)

    def sample(self) -> dict[str, Tensor]:
        batch = self.sampler.sample()
        prior = self.sampler.buffer.episode[self.sampler.last_slots] < self.first_practice_episode
        target = batch[ACTION].clone()
        if bool(prior.any()):
            with torch.no_grad():
                target[prior] = self.anchor.action_distribution(batch[OBS_LATENT][prior], batch[GOAL_LATENT][prior])[0]
        batch[POLICY_TARGET_ACTION] = target
        return batch
