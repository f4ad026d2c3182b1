"""A goal-conditioned latent policy as a rollout agent (the `reset`/`act` protocol of rollout.py)."""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from val_lerobot import constants as K


def images_to_tensor(images: np.ndarray) -> Tensor:
    """uint8 (..., H, W, 3) frames -> float (..., 3, H, W) in [0, 1]."""
    x = torch.from_numpy(np.ascontiguousarray(images))
    return x.movedim(-1, -3).float().div_(255.0)


class GoalReachingAgent:
    """Encodes the current camera frame to z and acts with the policy's a(z, z_g).

    `space` is a latent space (rl/latent_space.py): frames are encoded given the episode's first
    frame, captured at reset. The goal is a latent, or a goal image encoded at reset (CCRIG's
    latent of an image depends on the episode's first frame).
    """

    def __init__(self, policy, space, goal: Tensor | None = None, deterministic: bool = True,
                 goal_image: np.ndarray | None = None):
        if (goal is None) == (goal_image is None):
            raise ValueError("give exactly one of goal (a latent) or goal_image")
        self.policy, self.space, self.deterministic = policy, space, deterministic
        self.goal = None if goal is None else goal.reshape(1, -1).float()
        self.goal_image = goal_image
        self.initial: Tensor | None = None

    @torch.no_grad()
    def reset(self, obs, info) -> None:
        self.initial = images_to_tensor(obs[K.ENV_OBS_IMAGE])[None]
        if self.goal_image is not None:
            self.goal = self.space.encode(images_to_tensor(self.goal_image)[None], self.initial).reshape(1, -1).float()

    @torch.no_grad()
    def act(self, obs, info) -> np.ndarray:
        z = self.space.encode(images_to_tensor(obs[K.ENV_OBS_IMAGE])[None], self.initial)
        a = self.policy.select_action({K.OBS_LATENT: z, K.GOAL_LATENT: self.goal}, deterministic=self.deterministic)
        return a[0].numpy().astype(np.float32)
