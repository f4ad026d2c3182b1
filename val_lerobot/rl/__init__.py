"""Latent RL for VAL: replay buffer with goal relabelling, the sparse latent reward, AWAC update loops."""

from val_lerobot.rl.relabel import GOAL_KINDS, AffordanceSampler, RelabelConfig, TransitionSampler
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import RewardConfig, episode_done, latent_reward
from val_lerobot.rl.update import (
    AWACUpdater,
    EpisodeLatents,
    OnlineConfig,
    run_updates,
    train_offline,
    train_online,
)

__all__ = [
    "GOAL_KINDS", "AWACUpdater", "AffordanceSampler", "EpisodeLatents", "LatentReplayBuffer", "OnlineConfig",
    "RelabelConfig", "RewardConfig", "TransitionSampler", "episode_done", "latent_reward", "run_updates",
    "train_offline", "train_online",
]
