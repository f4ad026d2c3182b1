"""Goals judged against the scene's own real frames, each labelled by the simulator.

The outcome metric (val_lerobot.eval.affordance) asks a goal to land within eps of one of a few expert
final frames, which pins the hand where the expert left it; a goal that shows the drawer open with the
hand elsewhere misses, and at one eps no sampler is told from noise (docs/models.md). Here the judge is
the scene itself: for every held-out scene a pool of its real frames is rolled out (play episodes and
every afforded task's expert, every frame kept), and each frame is labelled with the afforded tasks
whose effect its state shows (`Task.effect`: the drawer open, the button pressed, the object lifted,
...). A goal latent is matched to its nearest pool frame:
    real         = that frame lies within eps of it: the goal looks like something that happens here,
    shows task t = it is real and that frame shows t's effect.
Scores of K goals per scene:
    precision = fraction of the goals that are real and show some afforded task,
    coverage  = fraction of the scene's afforded tasks that some goal shows,
    real      = fraction of the goals that are real (whatever they show).
The first frame is real and shows nothing; noise and other scenes' frames are not real; frames of
other play episodes in the same scene (`real_frames_sampler`) are the ceiling a sampler can reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor
from tqdm.auto import tqdm

from val_lerobot.constants import ENV_OBS_IMAGE
from val_lerobot.eval.affordance import Sampler, to_tensor

POOL_PLAY_SEED = 10_000
"""Play episodes of a scene's pool use seeds POOL_PLAY_SEED + i; those of `real_frames_sampler` another range."""
REFERENCE_PLAY_SEED = 20_000
"""First play seed of the real-frames reference sampler (disjoint from the pool's)."""


@dataclass
class ScenePool:
    """Real frames of one scene, each labelled with the afforded tasks whose effect its state shows."""

    scene_seed: int
    tasks: list[str]
    """The tasks the scene affords (its reset info's "tasks"), the columns of `shows`."""
    initial_image: np.ndarray
    """uint8 (H, W, 3): the scene as it starts."""
    frames: np.ndarray
    """uint8 (N, H, W, 3): every frame of the pool's play and expert episodes."""
    shows: np.ndarray
    """bool (N, len(tasks)): frame i's state shows task j's effect."""


def _episode_frames(episode) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(episode.observations[ENV_OBS_IMAGE]), np.asarray(episode.env_states)


def play_frames(env, scene_seed: int, episodes: int, first_seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Frames and environment states of `episodes` play episodes in one scene (seeds first_seed + i)."""
    from val_lerobot.rollout import rollout
    from val_lerobot.sim.play import PlayPolicy

    images, states = [], []
    for i in range(episodes):
        policy = PlayPolicy(env, seed=first_seed + i)
        frames, st = _episode_frames(rollout(env, policy, policy.episode_length, scene_seed))
        images.append(frames)
        states.append(st)
    return np.concatenate(images), np.concatenate(states)


def collect_scene_pools(env, scene_seeds: list[int], play_episodes: int = 40, experts_per_task: int = 3,
                        seed: int = 0) -> list[ScenePool]:
    """Roll out each scene's pool: `play_episodes` play episodes and `experts_per_task` runs of every
    afforded task's expert (the hand left at the object), every frame labelled by `Task.effect`."""
    from val_lerobot.sim.experts import run_expert
    from val_lerobot.sim.tasks import TASKS

    if play_episodes < 1:
        raise ValueError(f"play_episodes must be >= 1, got {play_episodes}")
    pools = []
    for s in tqdm(scene_seeds, desc="scene frame pools", leave=False):
        obs, info = env.reset(options={"scene_seed": int(s)})
        tasks = list(info["tasks"])
        initial = np.asarray(obs[ENV_OBS_IMAGE]).copy()
        play_images, play_states = play_frames(env, int(s), play_episodes, POOL_PLAY_SEED + seed * play_episodes)
        images, states = [play_images], [play_states]
        for t in tasks:
            for k in range(experts_per_task):
                frames, st = _episode_frames(run_expert(env, t, int(s), seed + k, park=False).episode)
                images.append(frames)
                states.append(st)
        states_all = np.concatenate(states)
        shows = np.array([[TASKS[t].effect(x) for t in tasks] for x in states_all], dtype=bool)
        pools.append(ScenePool(int(s), tasks, initial, np.concatenate(images), shows.reshape(len(states_all), len(tasks))))
    return pools


def real_frames_sampler(env, pools: list[ScenePool], vqvae, episodes: int = 8, seed: int = 0) -> Sampler:
    """Latents of random frames of other play episodes in each goal's own scene (not in its pool):
    goals that are real by construction, the ceiling of the scores."""
    frames = [play_frames(env, p.scene_seed, episodes, REFERENCE_PLAY_SEED + seed * episodes)[0] for p in pools]
    latents = [vqvae.encode(torch.from_numpy(f)) for f in frames]

    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        g = torch.Generator().manual_seed(seed)
        return torch.cat([z[torch.randint(0, len(z), (k,), generator=g)] for z in latents[: x0.shape[0]]])

    return sample


def judge_goals(samples: Tensor, pool_z: Tensor, shows: np.ndarray, eps: float) -> tuple[dict, Tensor]:
    """samples (K, D), one scene's pool latents (N, D) and labels (N, T) -> ({"precision", "coverage",
    "real", "tasks_shown"} (module docstring; tasks as column indices), (K,) distance of each sample to
    its nearest pool frame)."""
    dmin, j = torch.cdist(samples.float(), pool_z.float()).min(dim=1)
    real = (dmin <= eps).cpu().numpy()
    shown = shows[j.cpu().numpy()] & real[:, None]  # (K, T)
    scores = {
        "precision": float(shown.any(axis=1).mean()),
        "coverage": float(shown.any(axis=0).mean()) if shows.shape[1] else float("nan"),
        "real": float(real.mean()),
        "tasks_shown": [int(t) for t in np.flatnonzero(shown.any(axis=0))],
    }
    return scores, dmin


@torch.no_grad()
def evaluate_on_scene_frames(pools: list[ScenePool], samplers: dict[str, Sampler], vqvae, k: int, eps: float,
                             seed: int = 0) -> dict:
    """Scores of every sampler against every scene's pool: mean over scenes (coverage over the scenes
    that afford a task), per scene, and the median distance of the samples to their nearest pool frame
    (`nearest_eps`, in eps)."""
    x0 = to_tensor(np.stack([p.initial_image for p in pools]))
    pool_z = [vqvae.encode(torch.from_numpy(p.frames)) for p in pools]  # uint8 HWC, encoded in chunks
    report: dict = {"k": k, "eps": eps, "scenes": [p.scene_seed for p in pools],
                    "pool_frames": [len(p.frames) for p in pools],
                    "pool_frames_showing": [dict(zip(p.tasks, p.shows.sum(axis=0).tolist())) for p in pools],
                    "models": {}}
    for name, sampler in samplers.items():
        z = sampler(x0, k, seed).view(len(pools), k, -1)
        per_scene, nearest = [], []
        for i, p in enumerate(pools):
            scores, dmin = judge_goals(z[i], pool_z[i], p.shows, eps)
            scores["tasks_shown"] = [p.tasks[t] for t in scores["tasks_shown"]]
            per_scene.append(scores | {"scene_seed": p.scene_seed})
            nearest.append(dmin)
        mean = lambda key: float(np.nanmean([r[key] for r in per_scene]))  # noqa: E731
        report["models"][name] = {"precision": mean("precision"), "coverage": mean("coverage"), "real": mean("real"),
                                  "nearest_eps": float(torch.cat(nearest).median()) / eps, "per_scene": per_scene}
    return report
