"""A goal-conditioned latent policy as a rollout agent (the `reset`/`act` protocol of rollout.py)."""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from val_lerobot import constants as K


def images_to_tensor(images: np.ndarray) -> Tensor:
    """uint8 (..., H, W, 3) frames -> float (..., 3, H, W) in [0, 1]."""
    images = np.ascontiguousarray(images)
    if not images.flags.writeable:  # read-only frames (e.g. a camera's buffer): torch warns on those; copy
        images = images.copy()
    x = torch.from_numpy(images)
    return x.movedim(-1, -3).float().div_(255.0)


class GoalReachingAgent:
    """Encodes the current camera frame to z and acts with the policy's a(z, z_g).

    `space` is a latent space (rl/latent_space.py): frames are encoded given the episode's first
    frame, captured at reset. The goal is a latent, or a goal image encoded at reset (CCRIG's
    latent of an image depends on the episode's first frame).

    With `stop_within` (a latent distance, e.g. the reward's eps), the agent ends its episode itself,
    from its first action on, at the first frame whose latent lies within that distance of the goal:
    it judges from the camera alone that it has arrived, and does not wander off again. With
    `keep_going` as well it only notes that frame (`stop_step`, the number of actions taken before it)
    and acts on, so one episode is scored both at the agent's own stop and at the fixed horizon.
    """

    def __init__(self, policy, space, goal: Tensor | None = None, deterministic: bool = True,
                 goal_image: np.ndarray | None = None, stop_within: float | None = None,
                 keep_going: bool = False):
        if (goal is None) == (goal_image is None):
            raise ValueError("give exactly one of goal (a latent) or goal_image")
        if stop_within is not None and not stop_within > 0:
            raise ValueError(f"stop_within must be a positive latent distance, got {stop_within}")
        self.policy, self.space, self.deterministic = policy, space, deterministic
        self.goal = None if goal is None else goal.reshape(1, -1).float()
        self.goal_image = goal_image
        self.stop_within = stop_within
        self.keep_going = keep_going
        self.initial: Tensor | None = None
        self.steps = 0
        self.stop_step: int | None = None
        """The first frame (actions taken before it) within stop_within of the goal; None before it."""

    @torch.no_grad()
    def reset(self, obs, info) -> None:
        self.initial = images_to_tensor(obs[K.ENV_OBS_IMAGE])[None]
        self.steps = 0
        self.stop_step = None
        if self.goal_image is not None:
            self.goal = self.space.encode(images_to_tensor(self.goal_image)[None], self.initial).reshape(1, -1).float()

    @torch.no_grad()
    def act(self, obs, info) -> np.ndarray | None:
        """The action for this frame, or None (with stop_within) when the frame is within reach of the goal."""
        z = self.space.encode(images_to_tensor(obs[K.ENV_OBS_IMAGE])[None], self.initial)
        if self.stop_within is not None and self.steps > 0 and self.stop_step is None:
            if float(torch.linalg.vector_norm(z.float() - self.goal)) <= self.stop_within:
                self.stop_step = self.steps
                if not self.keep_going:
                    return None
        a = self.policy.select_action({K.OBS_LATENT: z, K.GOAL_LATENT: self.goal}, deterministic=self.deterministic)
        self.steps += 1
        return a[0].cpu().numpy().astype(np.float32)
