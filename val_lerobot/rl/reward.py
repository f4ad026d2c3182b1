"""The sparse latent goal-reaching reward r = -1[ ||z' - z_g||_2 > eps ] and episode ends."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor


@dataclass
class RewardConfig:
    """Sparse reward on the VQ-VAE latent (VAL Sec. IV-C)."""

    epsilon: float = 4.0
    """Distance threshold eps on the 720-d latent. The paper gives no value; the authors' runs used
    3.5-4.0 (their code's default 1.0 is not what ran). Its scale depends on the VQ-VAE: check the
    distribution of ||z' - z_g|| on the prior data before changing the representation."""
    terminate_on_goal: bool = False
    """Treat reaching the goal (r = 0) as terminal (done = 1). Off: the authors' envs never terminate;
    time-limit ends are not terminal, so the Bellman target bootstraps through them."""

    def __post_init__(self) -> None:
        if not self.epsilon > 0:
            raise ValueError(f"reward epsilon must be > 0, got {self.epsilon}")


def latent_reward(z_next: Tensor, z_goal: Tensor, epsilon: float, out: Tensor | None = None,
                  work: Tensor | None = None) -> Tensor:
    """r = -1[ ||z_next - z_goal||_2 > epsilon ] in {-1, 0}: (B, D), (B, D) -> (B,) float32.

    `out` (B,) and `work` (B, D) are optional preallocated buffers (the sampler's hot path)."""
    diff = torch.sub(z_next, z_goal, out=work) if work is not None else z_next - z_goal
    reached = torch.linalg.vector_norm(diff, dim=-1) <= epsilon
    if out is None:
        return reached.float() - 1.0
    return torch.sub(reached.float(), 1.0, out=out)


def consecutive_distance(z: Tensor, episode_index: Tensor, quantile: float = 0.5) -> float:
    """The `quantile` of ||z_{t+1} - z_t||_2 over consecutive frames of the same episode.

    The latent's own step scale: one control step's worth of change. An eps of about this size says
    "within a step of the goal"; the right eps depends on the representation (its scale is not
    fixed by training), so a number that suits one VQ-VAE means nothing for another."""
    z, episode_index = torch.as_tensor(z), torch.as_tensor(episode_index)
    same = episode_index[1:] == episode_index[:-1]
    if not bool(same.any()):
        raise ValueError("no two consecutive frames of one episode to measure the latent's step scale on")
    steps = torch.linalg.vector_norm((z[1:] - z[:-1]).float(), dim=-1)[same]
    return float(torch.quantile(steps, quantile))


def episode_done(reward: Tensor, terminal: Tensor, terminate_on_goal: bool) -> Tensor:
    """d = env terminal, or (with terminate_on_goal) the goal reached: (B,) float32 in {0, 1}."""
    done = terminal.bool()
    if terminate_on_goal:
        done = done | (reward == 0)
    return done.float()


def stop_within(factor: float, epsilon: float) -> float | None:
    """The one stop rule: an agent told to stop at its goal (online.stop_at_goal, evaluate.stop_at_goal,
    val-eval's stop_at_goal) ends its episode at the first frame within `factor` x the reward's eps of the
    goal's latent; None (fixed-length episodes) when factor is 0."""
    return factor * epsilon if factor > 0 else None
