"""The online practice loop: rounds of practice episodes, each stored in the replay buffer, then the
updates the round's environment steps owe (`updates_per_env_step` per step, the fraction carried
to the next round), until the step budget is spent.

The loop owns no I/O: what to practise next (`next_task`), what to do with each episode (write it
to a dataset, log it: `on_episode`) and at the end of each round (metrics, a learning-curve point, a
checkpoint: `on_round`) are the caller's. `replay_episodes` refills a buffer from the episodes a
resumed run already practised, stored exactly as the loop stored them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import Tensor
from tqdm.auto import tqdm

from val_lerobot import constants as K
from val_lerobot.errors import UserError
from val_lerobot.rl.practice import Practice, PracticeTask, encode_episode
from val_lerobot.rl.relabel import TransitionSampler
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import latent_reward
from val_lerobot.rl.update import AWACUpdater, run_updates
from val_lerobot.rollout import Episode

MISSED_GOALS = ("keep", "hindsight", "drop")


@dataclass
class PracticeProgress:
    """Where practice stands: what a checkpoint records and a resumed run starts from."""

    episodes: int = 0
    """Episodes practised (and stored) so far."""
    env_steps: int = 0
    """Environment steps taken so far."""


@dataclass
class Practised:
    """One stored practice episode, as `on_episode` sees it."""

    index: int
    """The episode's index in the run (0-based)."""
    task: PracticeTask
    episode: Episode
    z: Tensor
    """(T+1, D) latents of its frames."""
    reached: bool
    """A frame after the first came within eps of the goal (a transition earned the reward's 0)."""
    env_steps: int
    """The run's environment steps after this episode."""


@dataclass
class PracticeRound:
    """One round, as `on_round` sees it: its episodes' rows and the statistics of its updates."""

    start: int
    """The run's environment steps before the round."""
    rows: list[dict[str, Any]] = field(default_factory=list)
    """What `on_episode` returned for each episode of the round."""
    stats: dict[str, float] = field(default_factory=dict)
    """Means of the round's update statistics (empty when it owed no update)."""


def store_episode(buffer: LatentReplayBuffer, z: Tensor, actions: Tensor, goal: Tensor, epsilon: float,
                  missed_goals: str = "keep", store: bool = True) -> bool:
    """Add a practice episode (latents z (T, D), actions (T, A), its goal (D,)) to the replay buffer as
    `missed_goals` says (keep: with its goal; hindsight: without it; drop: not at all, when no frame
    reached it); returns whether a frame after the first came within `epsilon` of the goal. `store` False:
    the episode never enters the buffer (the prior-only control: updates see the prior data alone)."""
    reached = bool((latent_reward(z[1:], goal, epsilon) == 0).any())
    if missed_goals not in MISSED_GOALS:
        raise ValueError(f"missed_goals must be one of {MISSED_GOALS}, got {missed_goals!r}")
    if not store:
        return reached
    if reached or missed_goals == "keep":
        buffer.add_episode(z, actions, None, goal)
    elif missed_goals == "hindsight":
        buffer.add_episode(z, actions, None, None)
    return reached


def practice_online(practice: Practice, updater: AWACUpdater, sampler: TransitionSampler,
                    buffer: LatentReplayBuffer, *, env_steps: int, updates_per_env_step: float, epsilon: float,
                    next_task: Callable[[int], PracticeTask],
                    on_episode: Callable[[Practised], dict[str, Any]] | None = None,
                    on_round: Callable[[PracticeRound, PracticeProgress], None] | None = None,
                    missed_goals: str = "keep", progress: PracticeProgress | None = None,
                    show_progress: bool = True, learn_from_practice: bool = True) -> PracticeProgress:
    """Practise until `env_steps` environment steps: each round asks `next_task(i)` for episodes i ..
    i + practice.workers - 1, runs them with the current weights, stores each (`store_episode`), then
    makes the updates the round owes. A round that overshoots the budget drops its later episodes.
    `progress` is where a resumed run stands (it is updated in place and returned). `learn_from_practice`
    False runs the same episodes and updates but stores no episode: the updates see only what the buffer
    held before (the prior data), the control that tells practice from more training."""
    progress = progress or PracticeProgress()
    owed = 0.0
    bar = tqdm(total=env_steps, initial=progress.env_steps, desc="online practice", leave=False,
               disable=not show_progress)
    while progress.env_steps < env_steps:
        tasks = [next_task(progress.episodes + j) for j in range(practice.workers)]
        this = PracticeRound(start=progress.env_steps)
        for task, (ep, z) in zip(tasks, practice.round(tasks)):
            if progress.env_steps >= env_steps:
                break  # the round overshot the budget: its later episodes are dropped
            z = z.to(buffer.device)  # a worker's latents come back on the CPU
            actions = torch.zeros(len(z), ep.actions.shape[1])
            actions[:-1] = torch.from_numpy(ep.actions)
            reached = store_episode(buffer, z, actions, task.goal.to(buffer.device), epsilon, missed_goals,
                                    store=learn_from_practice)
            progress.env_steps += ep.num_steps
            owed += ep.num_steps * updates_per_env_step
            done = Practised(progress.episodes, task, ep, z, reached, progress.env_steps)
            row = on_episode(done) if on_episode is not None else None
            progress.episodes += 1
            this.rows.append(row if row is not None else {})
        this.stats = run_updates(updater, sampler, int(owed), log_every=max(1, int(owed)), progress=False)
        owed -= int(owed)
        if on_round is not None:
            on_round(this, progress)
        bar.update(progress.env_steps - this.start)
    bar.close()
    return progress


def replay_episodes(root: Path, count: int, space, buffer: LatentReplayBuffer, epsilon: float,
                    missed_goals: str = "keep") -> None:
    """Refill `buffer` from the first `count` episodes of the online dataset at `root` (those a checkpoint
    counts), each stored as practice stored it (`store_episode`), re-encoded by `space`."""
    from val_lerobot.datasets.frames import load_frames

    if count == 0:
        return
    table = load_frames(root, vector_keys=(K.ACTION, K.GOAL_LATENT))
    if int(table.episode_index.max()) + 1 < count:
        raise UserError(f"{root} holds fewer online episodes than the checkpoint counts ({count}): delete the "
                        "online/ folder to restart the phase")
    for e in range(count):
        rows = np.flatnonzero(table.episode_index == e)
        z = encode_episode(space, table.images[rows])
        goal = torch.from_numpy(table.vectors[K.GOAL_LATENT][rows[0]]).to(buffer.device)
        store_episode(buffer, z.to(buffer.device), torch.from_numpy(table.vectors[K.ACTION][rows]), goal, epsilon, missed_goals)
