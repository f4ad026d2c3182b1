"""Phase 4: dropped into new scenes, practise reaching goals imagined by the affordance model.

Each episode: reset the scene, pick a goal presampled from p(z_t | z_0) for that scene, roll the
stochastic policy out, store the episode (in the replay buffer shared with the prior data, and
as a LeRobotDataset episode with its goal image), then update. No task is ever named to the
learner. The online dataset doubles as the replay state: a resumed run re-reads its episodes.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import torch

from val_lerobot import constants as K
from val_lerobot import seeds
from val_lerobot.errors import UserError
from val_lerobot.policies.common.config import reconfigure
from val_lerobot.envs import is_real, make_env
from val_lerobot.recipes.checkpoint import checkpoint, resume, training_generators
from val_lerobot.recipes.phases.common import Artifacts, latent_space, prior_frames
from val_lerobot.recipes.phases.offline import (awac_policy, make_awac, offline_optimizer_state, prior_goal_pool, prior_z,
                                                reward_epsilon)
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.tracking import drop_rows_after, record
from val_lerobot.rl.agent import images_to_tensor
from val_lerobot.rl.goal_pool import GoalPool
from val_lerobot.rl.online import PracticeProgress, PracticeRound, Practised, practice_online, replay_episodes
from val_lerobot.rl.practice import Practice, PracticeTask
from val_lerobot.rl.relabel import TransitionSampler
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import stop_within as reward_stop_within
from val_lerobot.rl.update import AWACUpdater
from val_lerobot.sim.starts import hand_offset

log = logging.getLogger(__name__)


def online_scenes(run: Run) -> list[int]:
    """The scenes practised in: held-out sim seeds, or the label of the real robot's scene."""
    return [run.cfg.real.scene_seed] if run.cfg.env == "real" else list(run.cfg.online.scene_seeds)




def scene_goal_pools(run: Run, art: Artifacts, env) -> tuple[dict[int, torch.Tensor], dict[int, torch.Tensor]]:
    """Per online scene: `goal_pool` goals sampled from p(z_t | z_0) for its first frame, and z_0.

    One reset per scene (on a real robot each reset asks the operator to set the scene up)."""
    c = run.cfg.online
    space = latent_space(run, art)
    if space.name == "vqvae" and space.pixelcnn is None:
        raise UserError("the online phase needs an affordance model (afford.model=pixelcnn)")
    pools, first, initial = {}, {}, []
    for scene in online_scenes(run):
        obs, _ = env.reset(options={"scene_seed": int(scene)})
        initial.append(np.asarray(obs[K.ENV_OBS_IMAGE]))
        img = images_to_tensor(obs[K.ENV_OBS_IMAGE])[None]
        first[scene] = space.encode(img, img)[0]
        pools[scene] = space.sample_goals(img, c.goal_pool, seed=seeds.scene_goals(run.cfg.seed, scene))
    _affordance_png(run.phase_dir("online") / AFFORDANCE_PNG, np.stack(initial), pools, space, "imagined goals")
    return pools, first


AFFORDANCE_PNG = "affordance_goals.png"
"""Decoded goals of each practised scene's pool (a labelled row per scene: its first frame, then the goals)."""


def _affordance_png(path: Path, initial: np.ndarray, pools: dict[int, torch.Tensor], space, source: str,
                    n: int = 8) -> None:
    from val_lerobot.viz.goal_grid import goal_grid

    k = min(n, min(len(p) for p in pools.values()))
    decoded = np.stack([(space.decode(p[:k]).permute(0, 2, 3, 1).cpu().numpy() * 255).round().astype(np.uint8)
                        for p in pools.values()])
    goal_grid(initial, decoded, list(pools), path, title=f"{source} ({space.name}), decoded, per practised scene")


def online_features(run: Run, env, latent_dim: int) -> dict:
    """Features of the online dataset: those of prior data plus the goal (decoded image and latent)."""
    from val_lerobot.datasets.collect import env_state_names
    from val_lerobot.datasets.features import collect_features

    size = run.cfg.data.image_size
    feats = collect_features(size, None if is_real(env) else env_state_names(env))
    feats[K.GOAL_IMAGE] = {"dtype": "image", "shape": (size, size, 3), "names": ["height", "width", "channels"]}
    feats[K.GOAL_LATENT] = {"dtype": "float32", "shape": (latent_dim,), "names": None}
    return feats


def practice_buffer(run: Run, art: Artifacts, space) -> LatentReplayBuffer:
    """The replay buffer: the prior data's latent transitions (unless online.prior_in_buffer=false), with
    room for every online episode."""
    c = run.cfg.online
    if c.prior_in_buffer:
        frames = prior_frames(run, art)
        z_prior = prior_z(run, art)
        return LatentReplayBuffer.from_arrays(z_prior, frames.episode_index, frames.vectors[K.ACTION],
                                              capacity=len(z_prior) + c.env_steps + 10 * c.episode_steps,
                                              device=run.device)
    return LatentReplayBuffer(c.env_steps + 10 * c.episode_steps, space.latent_dim, 4, device=run.device)


def practice_policy(run: Run, art: Artifacts, space):
    """The policy practice starts from (the offline phase's, or a new one without it), with online.policy.*'s
    changes for practice, in train mode (stochastic actions: the only exploration noise)."""
    off = run.cfg.offline
    if "offline" not in run.cfg.skip or off.path:
        policy = awac_policy(run, art)
    else:
        seeds.seed_at(run.cfg.seed, "online", "init")  # the initial weights: whatever was loaded from disk before
        policy = make_awac(run, space.latent_dim)
    changes = run.cfg.online.policy.resolve(policy.config)  # a saved policy without critics: refused here
    if changes.get("critic", policy.config.critic) != policy.config.critic:
        log.info("online: practice %s (online.policy.critic=%s)", "trains the critics" if changes["critic"] else
                 "by behaviour cloning without critics", str(changes["critic"]).lower())
    if "beta" in changes:
        log.info("online: AWAC temperature %g (the offline policy's: %g)", changes["beta"], policy.config.beta)
    reconfigure(policy, **changes)
    policy.train()  # stochastic actions: the only exploration noise
    return policy


def practice_goal_pool(run: Run, art: Artifacts, scenes: list[int], pools: dict, scene_first: dict,
                       generator: torch.Generator) -> GoalPool:
    """The relabelling's affordance goals: each online scene's pool, and with the prior data in the buffer,
    the goals imagined for each prior episode's own first frame."""
    pool = GoalPool(torch.stack([scene_first[s] for s in scenes]), torch.stack([pools[s] for s in scenes]), generator)
    if run.cfg.online.prior_in_buffer:  # prior transitions: goals imagined for their own first frame
        pool = GoalPool.union([p for p in (prior_goal_pool(run, art, generator), pool) if p is not None], generator)
    return pool


def start_or_resume(run: Run, env, policy, updater: AWACUpdater, generators, space, buffer: LatentReplayBuffer,
                    epsilon: float, features: dict):
    """(PracticeProgress, the experience dataset's writer): from the phase's checkpoint, with the buffer
    refilled from the episodes it counts; or a fresh start, the optimizer going on from the offline
    phase's where its checkpoint holds this policy."""
    from val_lerobot.datasets.collect import ROBOT_TYPE
    from val_lerobot.datasets.features import FPS
    from val_lerobot.datasets.writer import DatasetWriter

    c, out = run.cfg.online, run.phase_dir("online")
    ckpt, data_root = out / "checkpoint", out / "experience"
    state = resume(ckpt, policy, generators)
    progress = PracticeProgress()
    if state is not None:
        updater.load_state_dict(state.optimizer)
        progress = PracticeProgress(int(state.extra["episodes"]), int(state.extra["env_steps"]))
        writer = DatasetWriter.open(data_root)
        if writer.num_episodes > progress.episodes + max(1, c.workers):
            raise UserError(f"{data_root} holds {writer.num_episodes} online episodes but the checkpoint counts "
                            f"{progress.episodes}; it was not written by this run: delete the online/ folder to "
                            "restart the phase")
        if c.learn_from_practice:
            replay_episodes(data_root, progress.episodes, space, buffer, epsilon, c.missed_goals)
        log.info("online: resuming after episode %d (%d env steps)", progress.episodes, progress.env_steps)
    else:
        offline_state = offline_optimizer_state(run, policy)
        if offline_state is not None:  # one training run from offline to online, as the authors' trainer
            updater.load_moments(offline_state["optimizer"])
            log.info("online: the optimizer goes on from the offline phase's (Adam moments kept)")
        else:
            log.info("online: no offline optimizer state found beside the policy; Adam starts afresh")
        if data_root.exists():
            from val_lerobot.datasets.writer import remove_dataset

            # episodes written after the last checkpoint of a killed run
            remove_dataset(data_root, "online: starting the experience dataset again", protect=(run.dir,))
        robot_type = env.unwrapped.robot.name if is_real(env) else ROBOT_TYPE
        writer = DatasetWriter.create(data_root, features, FPS, robot_type=robot_type)
        torch.manual_seed(seeds.stream(run.cfg.seed, "online.init"))
    return progress, writer


def phase_online(run: Run, art: Artifacts) -> dict[str, Any]:
    """Practise in the online scenes (rl.practice_online), writing every episode to the experience
    dataset and checkpointing after every round."""
    from val_lerobot.datasets.features import FPS
    from val_lerobot.datasets.writer import pack_episode

    c, off = run.cfg.online, run.cfg.offline
    out = run.phase_dir("online")
    space = latent_space(run, art)
    generator = torch.Generator().manual_seed(seeds.stream(run.cfg.seed, "online.batches"))

    buffer = practice_buffer(run, art, space)
    policy = practice_policy(run, art, space)
    updater = AWACUpdater(policy)

    env = make_env(run)  # connected last: a real robot waits through no data loading
    try:
        scenes = online_scenes(run)
        pools, scene_first = scene_goal_pools(run, art, env)
        pool = practice_goal_pool(run, art, scenes, pools, scene_first, generator)
        epsilon = reward_epsilon(run, art)
        stop_within = reward_stop_within(c.stop_at_goal, epsilon)
        reward = dataclasses.replace(off.reward, epsilon=epsilon)
        sampler = TransitionSampler(buffer, off.batch_size, off.relabel, reward, affordance=pool, generator=generator,
                                    practice_share=c.practice_share)
        data_root, ckpt = out / "experience", out / "checkpoint"
        features = online_features(run, env, space.latent_dim)
        generators = training_generators(policy, generator)
        progress, writer = start_or_resume(run, env, policy, updater, generators, space, buffer, epsilon, features)

        metrics_path = out / "metrics.jsonl"
        for path in (metrics_path, out / "curve.jsonl"):  # rows a killed run logged past its last checkpoint
            drop_rows_after(path, "env_steps", progress.env_steps)
        from val_lerobot.recipes.phases.evaluate import stop_distance

        curve = LearningCurve(run, env, policy, space, out / "curve.jsonl", stop_distance(run, art))
        curve.maybe_point(progress.env_steps, force=progress.env_steps == 0)

        def next_task(i: int) -> PracticeTask:
            scene = scenes[i % len(scenes)]
            k = int(torch.randint(c.goal_pool, (1,), generator=generator))
            seed = seeds.episode(run.cfg.seed, i)
            return PracticeTask(scene, pools[scene][k], seed, c.episode_steps, stop_within,
                                hand_offset(run.cfg.sim.start_noise, seed))

        def on_episode(done: Practised) -> dict[str, Any]:
            if writer.num_episodes == done.index:  # else: written before a kill, identical (same seeds)
                writer.append(pack_episode(_episode_columns(done.episode, features, space, done.task.goal), features,
                                           "online:affordance_goal", FPS))
            distance = float(torch.linalg.vector_norm(done.z[-1] - done.task.goal)) / epsilon  # in eps units
            return {"episode": done.index + 1, "env_steps": done.env_steps, "scene": done.task.scene,
                    "latent_goal_reached": distance <= 1.0, "goal_distance_eps": distance,
                    "goal_reached_on_the_way": done.reached, "stopped": done.episode.stopped}

        def on_round(this: PracticeRound, now: PracticeProgress) -> None:
            for i, row in enumerate(this.rows):  # the round's update statistics go with its last episode
                record(metrics_path, {**row, **(this.stats if i == len(this.rows) - 1 else {})}, phase="online",
                       step=row["env_steps"])
            curve.maybe_point(now.env_steps, previous=this.start, force=now.env_steps >= c.env_steps)
            checkpoint(ckpt, policy, updater.num_updates, updater.state_dict(), generators,
                       extra={"episodes": now.episodes, "env_steps": now.env_steps})

        practice = _practice(run, env, policy, space, c.workers)
        try:
            practice_online(practice, updater, sampler, buffer, env_steps=c.env_steps,
                            updates_per_env_step=c.updates_per_env_step, epsilon=epsilon, next_task=next_task,
                            on_episode=on_episode, on_round=on_round, missed_goals=c.missed_goals,
                            progress=progress, learn_from_practice=c.learn_from_practice)
        finally:
            practice.close()
    finally:
        env.close()
    reconfigure(policy.eval(), goal_epsilon=float(epsilon))
    policy.save_pretrained(out / "model")
    art.policy = policy
    return {"model": str(out / "model"), "episodes": progress.episodes, "env_steps": progress.env_steps,
            "updates": updater.num_updates, "experience": str(data_root), "epsilon": epsilon}


class LearningCurve:
    """Success on the practised scenes' expert goals as practice goes on (sim only; online.eval_every)."""

    def __init__(self, run: Run, env, policy, space, path: Path, stop_within: float | None = None):
        c = run.cfg.online
        self.every, self.path, self.run, self.env, self.policy, self.space = c.eval_every, path, run, env, policy, space
        self.goals = None
        self.stop_within = stop_within  # evaluate.stop_at_goal's: the curve measures what the evaluation does
        if self.every > 0 and is_real(env):
            log.warning("online.eval_every is ignored on a real robot (success there is judged by the operator)")
            self.every = 0

    def logged(self) -> set[int]:
        if not self.path.is_file():
            return set()
        return {json.loads(line)["env_steps"] for line in self.path.read_text().splitlines() if line.strip()}

    def maybe_point(self, env_steps: int, previous: int | None = None, force: bool = False) -> None:
        """Evaluate if a multiple of eval_every was crossed since `previous` (or `force`), once per step count."""
        if self.every <= 0:
            return
        crossed = previous is not None and env_steps // self.every > previous // self.every
        if not (crossed or force) or env_steps in self.logged():
            return
        from val_lerobot.eval.success import first_per_task
        from val_lerobot.recipes.phases.evaluate import practised_goals, success_on

        if self.goals is None:
            self.goals = first_per_task(practised_goals(self.run, self.env), self.run.cfg.online.eval_episodes_per_task)
        was_training = self.policy.training
        self.policy.eval()
        summary = success_on(self.env, self.policy, self.space, self.goals, self.run.cfg.evaluate.episode_steps,
                             desc=f"learning curve @ {env_steps} steps", stop_within=self.stop_within,
                             start_noise=self.run.cfg.sim.start_noise)
        self.policy.train(was_training)
        record(self.path, {"env_steps": env_steps, "summary": summary}, phase="online_success", step=env_steps)
        log.info("online @ %d env steps: success %s", env_steps,
                 {t: round(v["success_rate"], 2) for t, v in summary.items()})


def _practice(run: Run, env, policy, space, workers: int) -> Practice:
    """In-process practice (one env, or the real robot), or `workers` sim env processes."""
    if workers > 1 and is_real(env):
        log.warning("online.workers=%d ignored: there is one real robot", workers)
        workers = 1
    if workers <= 1:
        return Practice(env, policy, space)
    rep = run.cfg.represent
    rep_path = rep.path or run.done("represent")["model"]  # type: ignore[index]
    rep_type = "val_ccvae" if rep.model == "ccvae" else "val_vqvae"
    log.info("online: %d rollout worker processes", workers)
    return Practice(env, policy, space, workers, run.cfg.data.image_size, str(rep_path), rep_type)


def _episode_columns(ep, features: dict, space, goal: torch.Tensor) -> dict[str, np.ndarray]:
    """Frame columns of an online episode: the prior-data columns plus its goal (image and latent)."""
    from val_lerobot.datasets.features import episode_columns

    base = {k: v for k, v in features.items() if k not in (K.GOAL_IMAGE, K.GOAL_LATENT)}
    cols = episode_columns(ep, "heldout", base)
    n = len(ep.images)
    goal_image = (space.decode(goal[None])[0].permute(1, 2, 0).cpu().numpy() * 255).round().astype(np.uint8)
    cols[K.GOAL_IMAGE] = np.repeat(goal_image[None], n, axis=0)
    cols[K.GOAL_LATENT] = np.repeat(goal.cpu().numpy().astype(np.float32)[None], n, axis=0)
    return cols
