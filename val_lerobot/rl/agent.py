"""A goal-conditioned latent policy as a rollout agent (the `reset`/`act` protocol of rollout.py)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
from torch import Tensor

from val_lerobot import constants as K


def images_to_tensor(images: np.ndarray) -> Tensor:
    """uint8 (..., H, W, 3) frames -> float (..., 3, H, W) in [0, 1]."""
    x = torch.from_numpy(np.ascontiguousarray(images))
    return x.movedim(-1, -3).float().div_(255.0)


class GoalReachingAgent:
    """Encodes the current camera frame to z and acts with the policy's a(z, z_g)."""

    def __init__(self, policy, encode: Callable[[Tensor], Tensor], goal: Tensor, deterministic: bool):
        self.policy, self.encode, self.deterministic = policy, encode, deterministic
        self.goal = goal.reshape(1, -1).float()

    def reset(self, obs, info) -> None:
        pass

    @torch.no_grad()
    def act(self, obs, info) -> np.ndarray:
        z = self.encode(images_to_tensor(obs[K.ENV_OBS_IMAGE])[None])
        a = self.policy.select_action({K.OBS_LATENT: z, K.GOAL_LATENT: self.goal}, deterministic=self.deterministic)
        return a[0].numpy().astype(np.float32)
