"""A point mass in latent space: the smallest goal-reaching problem AWAC must solve (tests, benchmarks).

The state is a position p in [-1, 1]^2; action a in [-1, 1]^2 moves it to clip(p + step * a).
Its "latent" is a fixed isometric embedding z = E p into `latent_dim` dimensions (E has orthonormal
columns; z = p when latent_dim = 2), so latent distances equal position distances and the sparse
reward's epsilon is a radius in position space.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import Tensor


class PointMass:
    """Random-action prior data and goal-reaching evaluation for a 2-D point mass."""

    def __init__(self, latent_dim: int = 2, step: float = 0.1, seed: int = 0):
        if latent_dim < 2:
            raise ValueError(f"latent_dim must be >= 2, got {latent_dim}")
        self.latent_dim, self.step = latent_dim, step
        if latent_dim == 2:
            self.embed = torch.eye(2)
        else:
            g = torch.Generator().manual_seed(seed)
            self.embed, _ = torch.linalg.qr(torch.randn(latent_dim, 2, generator=g))  # (D, 2), E^T E = I

    def encode(self, p: Tensor) -> Tensor:
        """Positions (N, 2) -> latents (N, D)."""
        return p @ self.embed.T

    def move(self, p: Tensor, a: Tensor) -> Tensor:
        return (p + self.step * a.clamp(-1, 1)).clamp(-1, 1)

    def random_data(self, n_episodes: int, length: int, generator: torch.Generator) -> dict[str, Tensor]:
        """Episodes of uniformly random actions from uniform starts: z (N, D), episode index (N,),
        actions (N, 2), with N = n_episodes * length frames (each frame's action leads to the next)."""
        p = torch.rand(n_episodes, 2, generator=generator) * 2 - 1
        actions = torch.rand(n_episodes, length, 2, generator=generator) * 2 - 1
        frames = []
        for t in range(length):
            frames.append(p)
            p = self.move(p, actions[:, t])
        positions = torch.stack(frames, dim=1)  # (E, T, 2)
        return {
            "z": self.encode(positions.reshape(-1, 2)),
            "episode_index": torch.arange(n_episodes).repeat_interleave(length),
            "actions": actions.reshape(-1, 2),
        }

    def success_rate(self, act: Callable[[Tensor, Tensor], Tensor], n_goals: int, horizon: int, radius: float,
                     generator: torch.Generator) -> float:
        """Fraction of (start, goal) pairs, both uniform, where `act(z, z_g) -> a` ends within `radius`."""
        p = torch.rand(n_goals, 2, generator=generator) * 2 - 1
        goal = torch.rand(n_goals, 2, generator=generator) * 2 - 1
        z_g = self.encode(goal)
        for _ in range(horizon):
            p = self.move(p, act(self.encode(p), z_g))
        return float((torch.linalg.vector_norm(p - goal, dim=1) < radius).float().mean())


def random_actor(generator: torch.Generator) -> Callable[[Tensor, Tensor], Tensor]:
    """The baseline: uniformly random actions."""
    return lambda z, z_g: torch.rand(z.shape[0], 2, generator=generator) * 2 - 1
