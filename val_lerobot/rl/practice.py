"""Online practice episodes, in this process or in parallel env worker processes.

A practice episode is a rollout of the stochastic policy towards one affordance goal. Its action
noise comes from a seed of its own (the episode's index), not from the process's global RNG, so
an episode is the same whether it ran here or in a worker, and a resumed run repeats it exactly.
With `Practice(workers=N)`, N sim envs in worker processes run a round of N episodes at once
with the same policy weights (sent with each episode); the caller updates between rounds.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import Tensor

from val_lerobot.rl.agent import GoalReachingAgent, images_to_tensor
from val_lerobot.rollout import Episode, rollout


@dataclass
class PracticeTask:
    """One episode to practise: where, towards which goal latent, with which action-noise seed."""

    scene: int
    goal: Tensor
    seed: int
    steps: int
    stop_within: float | None = None
    """End the episode at the first frame this close to the goal's latent (None: run all `steps`)."""
    hand_offset: np.ndarray | None = None
    """sim: start the hand this far (m) from its home pose (sim/starts.py); None: at home."""


def practise(env, policy, space, task: PracticeTask) -> tuple[Episode, Tensor]:
    """Roll `policy` out towards `task.goal`; returns the episode and the latents of its frames."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(task.seed)
        agent = GoalReachingAgent(policy, space, task.goal, deterministic=False, stop_within=task.stop_within)
        ep = rollout(env, agent, task.steps, task.scene, hand_offset=task.hand_offset)
    return ep, encode_episode(space, ep.images)


def encode_episode(space, images: np.ndarray) -> Tensor:
    """z (T, D) of an episode's uint8 frames (T, H, W, 3), given its first frame."""
    x = images_to_tensor(images)
    return space.encode(x, x[:1])


# ----------------------------------------------------------------------------- worker side
WORKER_PRELOAD = ["val_lerobot.rl.practice", "val_lerobot.policies.awac.modeling_awac", "val_lerobot.policies",
                  "val_lerobot.rl.latent_space", "val_lerobot.envs"]
"""What a practice worker imports (torch and LeRobot: ~7 s per process on this CPU), loaded once by the
forkserver when a practice pool is the first to start it, instead of once per worker."""


def _worker_init(image_size: int, rep_path: str, rep_type: str, policy_config: Any, threads: int):
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.envs import make_sim_env
    from val_lerobot.policies import load_pretrained
    from val_lerobot.rl.latent_space import CVAELatents, VQLatents

    torch.set_num_threads(threads)
    rep = load_pretrained(rep_path, rep_type).eval()
    space = CVAELatents(rep) if rep_type == "val_ccvae" else VQLatents(rep)
    policy = AWACPolicy(policy_config)
    policy.train()
    return (make_sim_env(image_size), policy, space), None


def _worker_run(state, item: tuple[dict[str, Tensor], PracticeTask]):
    env, policy, space = state
    weights, task = item
    policy.load_state_dict(weights)
    ep, z = practise(env, policy, space, task)
    ep.infos = []  # only arrays travel back
    return ep, z


class Practice:
    """Runs rounds of practice episodes: here (workers=1, or a real robot) or in worker processes."""

    def __init__(self, env, policy, space, workers: int = 1, image_size: int = 48, rep_path: str = "",
                 rep_type: str = "val_vqvae", threads: int = 1):
        self.env, self.policy, self.space, self.workers = env, policy, space, max(1, workers)
        self.pool = None
        if self.workers > 1:
            from val_lerobot.datasets.workers import EpisodeWorkers, forkserver_context

            self.pool = EpisodeWorkers(self.workers, _worker_init,
                                       (image_size, rep_path, rep_type, policy.config, threads), _worker_run,
                                       forkserver_context(WORKER_PRELOAD))
            for _ in range(self.workers):
                self.pool.wait_ready()

    def round(self, tasks: list[PracticeTask]) -> list[tuple[Episode, Tensor]]:
        """The episodes of `tasks`, in order, all with the policy's current weights."""
        if self.pool is None:
            return [practise(self.env, self.policy, self.space, t) for t in tasks]
        # A copy: the queue pickles in a feeder thread, after the caller may have updated the policy.
        # CPU tensors: the workers' envs and models are on the CPU whatever device trains.
        weights = {k: v.detach().cpu().clone() for k, v in self.policy.state_dict().items()}
        for t in tasks:
            self.pool.submit((weights, dataclasses.replace(t, goal=t.goal.cpu())))
        return [self.pool.next_result()[1] for _ in tasks]

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()
            self.pool = None
