"""Goal relabelling and batch sampling: transitions from the buffer, goals by a fixed mix of sources.

Each batch of B transitions is split by `RelabelConfig` into (rounded) fixed counts:

- keep:       the goal the episode was collected with (online rollouts); an episode without one
              (prior play data) gets a future goal instead;
- future:     hindsight: a frame t' drawn uniformly from t+1 .. T of the same episode, so the
              transition's own next frame (t' = t+1) is a possible goal;
- affordance: z_g ~ p(z_t | z_0) from a callable given the episode's first latent z_0;
- rollout:    a state some rollout reached: a frame drawn uniformly from the whole buffer.

The reward is recomputed for the new goal. Everything is vectorised: no Python loop per transition.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor

from val_lerobot.constants import ACTION, DONE, GOAL_LATENT, NEXT_OBS_LATENT, OBS_LATENT, REWARD
from val_lerobot.errors import UserError
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import RewardConfig, episode_done, latent_reward

AffordanceSampler = Callable[[Tensor], Tensor]
"""z_0 (n, D) -> goals z_g (n, D): samples of the affordance model p(z_t | z_0)."""

GOAL_KINDS = ("future", "rollout", "affordance", "keep")
"""Order of the goal sources within a sampled batch (rows are grouped by source)."""


@dataclass
class RelabelConfig:
    """Fractions of each batch whose goal comes from each source; they must sum to 1.

    Defaults: the paper's text (Sec. IV-C: "keep z_g with 20% probability, future hindsight
    experience replay with 40% probability, and sample z_g' ~ p(z_t | z_0) with 40%").
    Alternatives, in these names: the paper's Table IV "50% future, 30% prior, 20% rollout" reads
    as future=0.5, affordance=0.3 ("prior" = the affordance prior), keep=0.2 ("rollout" = the goal
    the rollout ran with); the authors' code ran future=0.6, affordance=0.1, keep=0.3.
    """

    keep: float = 0.2
    """Keep the goal the episode was collected with (falls back to a future goal if it has none)."""
    future: float = 0.4
    """A later frame of the same episode (hindsight relabelling)."""
    affordance: float = 0.4
    """A sample of the affordance model p(z_t | z_0) for the episode's first frame."""
    rollout: float = 0.0
    """A uniformly drawn stored frame from any episode (not the paper table's "rollout": see above)."""

    def __post_init__(self) -> None:
        fractions = self.fractions()
        if min(fractions.values()) < 0 or abs(sum(fractions.values()) - 1.0) > 1e-6:
            raise ValueError(f"relabelling fractions must be >= 0 and sum to 1, got {fractions}")

    def fractions(self) -> dict[str, float]:
        return {kind: float(getattr(self, kind)) for kind in GOAL_KINDS}

    def counts(self, batch_size: int) -> dict[str, int]:
        """Rows per source in a batch: largest-remainder rounding of fraction * batch_size."""
        exact = np.array([self.fractions()[k] * batch_size for k in GOAL_KINDS])
        counts = np.floor(exact).astype(int)
        for i in np.argsort(-(exact - counts), kind="stable")[: batch_size - counts.sum()]:
            counts[i] += 1
        return dict(zip(GOAL_KINDS, counts.tolist()))


class TransitionSampler:
    """Relabelled AWAC training batches from a `LatentReplayBuffer`.

    The returned tensors are preallocated and overwritten by the next `sample()` call (the update
    consumes a batch before the next one is drawn); clone them to keep a batch.

    Transitions are drawn uniformly from the buffer; with `practice_share` > 0, that fraction of each
    batch (rounded) comes instead from the episodes added to the buffer after this sampler was made
    (online practice's, once the prior data is in), spread evenly over the goal sources' rows, as soon
    as there is one.
    """

    def __init__(self, buffer: LatentReplayBuffer, batch_size: int, relabel: RelabelConfig | None = None,
                 reward: RewardConfig | None = None, affordance: AffordanceSampler | None = None,
                 generator: torch.Generator | None = None, practice_share: float = 0.0):
        if not 0.0 <= practice_share <= 1.0:
            raise UserError(f"the practice share of a batch must be in [0, 1], got {practice_share}")
        self.buffer, self.batch_size = buffer, batch_size
        self.practice_from = buffer.next_episode_id
        """Id of the first episode added after this sampler was made: practice's, where practice_share draws."""
        k = round(practice_share * batch_size)
        self.practice_rows = (torch.arange(k, device=buffer.device) * batch_size) // max(k, 1)
        """Batch rows drawn from practice episodes, evenly spaced so every goal source gets its share."""
        self.relabel = relabel or RelabelConfig()
        self.reward = reward or RewardConfig()
        self.affordance = affordance
        self.generator = generator
        self.counts = self.relabel.counts(batch_size)
        if self.counts["affordance"] and affordance is None:
            raise UserError(
                f"relabelling asks for {self.relabel.affordance:.0%} affordance goals but no affordance "
                "sampler was given: pass one, or set relabel.affordance=0 (and raise another fraction)"
            )
        bounds = np.cumsum([0] + [self.counts[k] for k in GOAL_KINDS])
        self.rows = {k: slice(int(bounds[i]), int(bounds[i + 1])) for i, k in enumerate(GOAL_KINDS)}
        """Row range of each goal source within a batch."""
        B, D, A, dev = batch_size, buffer.latent_dim, buffer.action_dim, buffer.device
        self._out = {
            OBS_LATENT: torch.empty(B, D, device=dev), NEXT_OBS_LATENT: torch.empty(B, D, device=dev),
            GOAL_LATENT: torch.empty(B, D, device=dev), ACTION: torch.empty(B, A, device=dev),
            REWARD: torch.empty(B, device=dev), DONE: torch.empty(B, device=dev),
        }
        self._goal_slot = torch.empty(B, dtype=torch.int64, device=dev)
        self._z0 = torch.empty(self.counts["affordance"], D, device=dev)
        self._diff = torch.empty(B, D, device=dev)

    @property
    def device(self) -> torch.device:
        """The buffer's device: batches are gathered and relabelled there (no host-to-device copy)."""
        return self.buffer.device

    def sample(self) -> dict[str, Tensor]:
        """One batch: OBS_LATENT, NEXT_OBS_LATENT, GOAL_LATENT (B, D), ACTION (B, A), REWARD, DONE (B,)."""
        buf, gen, out, rows = self.buffer, self.generator, self._out, self.rows
        idx = buf.sample_transitions(self.batch_size, gen)
        if len(self.practice_rows) and buf.next_episode_id > self.practice_from:
            idx[self.practice_rows] = buf.sample_transitions(len(self.practice_rows), gen, self.practice_from)
        self.last_slots = idx  # which stored transitions the batch's rows are (for callers' own per-row data)
        torch.index_select(buf.z, 0, idx, out=out[OBS_LATENT])
        torch.index_select(buf.z, 0, buf.next_slots(idx), out=out[NEXT_OBS_LATENT])
        torch.index_select(buf.action, 0, idx, out=out[ACTION])

        # Goals that are stored frames: future, rollout, and keep (future where no goal was kept).
        slot = self._goal_slot
        slot[rows["future"]] = buf.future_slots(idx[rows["future"]], gen)
        slot[rows["rollout"]] = buf.sample_frames(self.counts["rollout"], gen) if self.counts["rollout"] else 0
        slot[rows["affordance"]] = 0  # placeholder, overwritten below
        slot[rows["keep"]] = buf.future_slots(idx[rows["keep"]], gen)
        goal = torch.index_select(buf.z, 0, slot, out=out[GOAL_LATENT])
        if self.counts["keep"] and buf.goals is not None:
            has_goal, table_rows = buf.kept_goals(idx[rows["keep"]])
            goal[rows["keep"]][has_goal] = buf.goals[table_rows[has_goal]]
        if self.counts["affordance"]:
            z0 = torch.index_select(buf.z, 0, buf.first_slots(idx[rows["affordance"]]), out=self._z0)
            goal[rows["affordance"]] = self._affordance_goals(z0)

        reward = latent_reward(out[NEXT_OBS_LATENT], goal, self.reward.epsilon, out=out[REWARD], work=self._diff)
        out[DONE].copy_(episode_done(reward, buf.terminal[idx], self.reward.terminate_on_goal))
        return out

    def _affordance_goals(self, z0: Tensor) -> Tensor:
        g = torch.as_tensor(self.affordance(z0)).float().to(z0.device)
        if tuple(g.shape) != tuple(z0.shape):
            raise UserError(f"the affordance sampler returned goals of shape {tuple(g.shape)} for z_0 of "
                            f"shape {tuple(z0.shape)}; expected the same shape")
        return g
