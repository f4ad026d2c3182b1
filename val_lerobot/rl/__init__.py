"""Latent RL for VAL: replay buffer with goal relabelling, the sparse latent reward, AWAC updates and
the online practice loop."""

from val_lerobot.rl.online import PracticeProgress, PracticeRound, Practised, practice_online, store_episode
from val_lerobot.rl.relabel import GOAL_KINDS, AffordanceSampler, RelabelConfig, TransitionSampler
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import RewardConfig, episode_done, latent_reward
from val_lerobot.rl.update import AWACUpdater, run_updates, train_offline

__all__ = [
    "GOAL_KINDS", "AWACUpdater", "AffordanceSampler", "LatentReplayBuffer", "PracticeProgress", "PracticeRound",
    "Practised", "RelabelConfig", "RewardConfig", "TransitionSampler", "episode_done", "latent_reward",
    "practice_online", "run_updates", "store_episode", "train_offline",
]
