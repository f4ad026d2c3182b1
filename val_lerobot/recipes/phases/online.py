"""Phase 4: dropped into new scenes, practise reaching goals imagined by the affordance model.

Each episode: reset the scene, pick a goal presampled from p(z_t | z_0) for that scene, roll the
stochastic policy out, store the episode (in the replay buffer shared with the prior data, and
as a LeRobotDataset episode with its goal image), then update. No task is ever named to the
learner. The online dataset doubles as the replay state: a resumed run re-reads its episodes.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm.auto import tqdm

from val_lerobot import constants as K
from val_lerobot.errors import UserError
from val_lerobot.recipes.checkpoint import checkpoint, resume, training_generators
from val_lerobot.recipes.envs import is_real, make_env
from val_lerobot.recipes.phases.common import Artifacts, latent_space, prior_frames
from val_lerobot.recipes.phases.offline import (awac_policy, make_awac, offline_optimizer_state, prior_goal_pool, prior_z,
                                                reward_epsilon)
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.tracking import record
from val_lerobot.rl.agent import images_to_tensor
from val_lerobot.rl.goal_pool import GoalPool
from val_lerobot.rl.practice import Practice, PracticeTask, encode_episode, episode_seed
from val_lerobot.rl.relabel import RelabelConfig, TransitionSampler
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import RewardConfig, latent_reward
from val_lerobot.rl.update import AWACUpdater, run_updates
from val_lerobot.sim.starts import hand_offset

log = logging.getLogger(__name__)


def online_scenes(run: Run) -> list[int]:
    """The scenes practised in: held-out sim seeds, or the label of the real robot's scene."""
    return [run.cfg.real.scene_seed] if run.cfg.env == "real" else list(run.cfg.online.scene_seeds)


EXPERT_GOAL_SEED = 1_000_000
"""goal_source=expert: expert seeds start here (+ 1000 x the run's seed); evaluation's start at the seed."""


def check_practice_tasks(cfg) -> None:
    """Before any phase runs: online.goal_source=expert needs the simulator, and each task named in
    online.expert_goal_tasks must be possible in some online scene (a typo must not fail a long run
    only when it reaches practice)."""
    c = cfg.online
    if "online" in cfg.skip or c.goal_source != "expert":
        return
    if cfg.env != "sim":
        raise UserError("online.goal_source=expert needs the simulator's scripted experts; a real robot has none")
    if not c.expert_goal_tasks:
        return
    from val_lerobot.eval.goals import afforded_tasks
    from val_lerobot.recipes.envs import make_sim_env

    env = make_sim_env(cfg.data.image_size)
    try:
        possible = afforded_tasks(env, c.scene_seeds)
    finally:
        env.close()
    missing = [t for t in c.expert_goal_tasks if t not in possible]
    if missing:
        raise UserError(f"online.expert_goal_tasks: {', '.join(missing)} is possible in none of the online scenes "
                        f"{list(c.scene_seeds)} (they afford {', '.join(sorted(possible)) or 'nothing'}); "
                        "choose other online.scene_seeds, or drop the task")


def expert_goal_pool(run: Run, env, space, scene: int, initial: torch.Tensor) -> torch.Tensor:
    """(goal_pool, D) latents of the scripted experts' final frames of every task `scene` affords (or of
    those of online.expert_goal_tasks it affords), each goal repeated in turn to fill the pool (the oracle
    of goal_source=expert)."""
    from val_lerobot.eval.goals import make_goals, scene_tasks

    c = run.cfg.online
    tasks = [t for t in c.expert_goal_tasks if t in scene_tasks(env, scene)] if c.expert_goal_tasks else None
    if tasks == []:
        raise UserError(f"online.goal_source=expert: scene {scene} affords none of online.expert_goal_tasks "
                        f"{c.expert_goal_tasks}")
    goals = make_goals(env, [scene], c.expert_goals_per_task, tasks,
                       seed=EXPERT_GOAL_SEED + 1000 * run.cfg.seed, goal_frame=run.cfg.evaluate.goal_frame)
    if not goals:
        raise UserError(f"online.goal_source=expert: no scripted expert succeeded in scene {scene}")
    log.info("online: scene %d: %d expert goals (%s) instead of affordance samples", scene, len(goals),
             ", ".join(sorted({g.task for g in goals})))
    z = space.encode(images_to_tensor(np.stack([g.image for g in goals])), initial)
    return z[torch.arange(c.goal_pool) % len(z)]


def scene_goal_pools(run: Run, art: Artifacts, env) -> tuple[dict[int, torch.Tensor], dict[int, torch.Tensor]]:
    """Per online scene: `goal_pool` goals sampled from p(z_t | z_0) for its first frame (or the
    experts', with online.goal_source=expert), and z_0.

    One reset per scene (on a real robot each reset asks the operator to set the scene up)."""
    c = run.cfg.online
    space = latent_space(run, art)
    expert = c.goal_source == "expert"
    if not expert and space.name == "vqvae" and space.pixelcnn is None:
        raise UserError("the online phase needs an affordance model (afford.model=pixelcnn)")
    pools, first, initial = {}, {}, []
    for scene in online_scenes(run):
        obs, _ = env.reset(options={"scene_seed": int(scene)})
        initial.append(np.asarray(obs[K.ENV_OBS_IMAGE]))
        img = images_to_tensor(obs[K.ENV_OBS_IMAGE])[None]
        first[scene] = space.encode(img, img)[0]
        pools[scene] = (expert_goal_pool(run, env, space, scene, img) if expert
                        else space.sample_goals(img, c.goal_pool, seed=run.cfg.seed * 1000 + scene % 1000))
    _affordance_png(run.phase_dir("online") / AFFORDANCE_PNG, np.stack(initial), pools, space,
                    "expert goals" if expert else "imagined goals")
    return pools, first


AFFORDANCE_PNG = "affordance_goals.png"
"""Decoded goals of each practised scene's pool (a labelled row per scene: its first frame, then the goals)."""


def _affordance_png(path: Path, initial: np.ndarray, pools: dict[int, torch.Tensor], space, source: str,
                    n: int = 8) -> None:
    from val_lerobot.viz.goal_grid import goal_grid

    k = min(n, min(len(p) for p in pools.values()))
    decoded = np.stack([(space.decode(p[:k]).permute(0, 2, 3, 1).numpy() * 255).round().astype(np.uint8)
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


def phase_online(run: Run, art: Artifacts) -> dict[str, Any]:
    from val_lerobot.datasets.collect import ROBOT_TYPE
    from val_lerobot.datasets.features import FPS
    from val_lerobot.datasets.writer import DatasetWriter, pack_episode

    c, off = run.cfg.online, run.cfg.offline
    out = run.phase_dir("online")
    space = latent_space(run, art)
    generator = torch.Generator().manual_seed(run.cfg.seed + 4)

    # The replay buffer: the prior data's latent transitions (unless skipped) plus every online episode.
    if c.prior_in_buffer:
        frames = prior_frames(run, art)
        z_prior = prior_z(run, art)
        buffer = LatentReplayBuffer.from_arrays(z_prior, frames.episode_index, frames.vectors[K.ACTION],
                                                capacity=len(z_prior) + c.env_steps + 10 * c.episode_steps)
    else:
        buffer = LatentReplayBuffer(c.env_steps + 10 * c.episode_steps, space.latent_dim, 4)
    policy = awac_policy(run, art) if "offline" not in run.cfg.skip or off.path else make_awac(run, space.latent_dim)
    if c.critic is not None and c.critic != policy.config.critic:
        log.info("online: practice %s (online.critic=%s)", "trains the critics" if c.critic else
                 "by behaviour cloning without critics", str(c.critic).lower())
        policy.config.critic = c.critic
    if c.beta is not None:
        if not policy.config.critic:
            raise UserError(f"online.beta={c.beta} weights practice by AWAC's advantages, but the offline policy was "
                            "trained without critics (offline.critic=false): leave online.beta unset to practise "
                            "by behaviour cloning, or give online.critic=true (critics trained from scratch "
                            "in practice)")
        log.info("online: AWAC temperature %g (the offline policy's: %g)", c.beta, policy.config.beta)
        policy.config.beta = c.beta
    if c.policy_lr is not None:
        log.info("online: policy learning rate %g (the offline policy's: %g)", c.policy_lr, policy.config.policy_lr)
        policy.config.policy_lr = c.policy_lr
    policy.config.exploration_scale = c.exploration_scale
    policy.train()  # stochastic actions: the only exploration noise
    updater = AWACUpdater(policy)

    env = make_env(run)  # connected last: a real robot waits through no data loading
    try:
        scenes = online_scenes(run)
        pools, scene_first = scene_goal_pools(run, art, env)
        pool = GoalPool(torch.stack([scene_first[s] for s in scenes]), torch.stack([pools[s] for s in scenes]), generator)
        if c.prior_in_buffer:  # prior transitions: goals imagined for their own first frame
            pool = GoalPool.union([p for p in (prior_goal_pool(run, art, generator), pool) if p is not None], generator)
        relabel = RelabelConfig(keep=off.keep, future=off.future, affordance=off.affordance, rollout=0.0)
        epsilon = reward_epsilon(run, art)
        stop_within = c.stop_at_goal * epsilon if c.stop_at_goal > 0 else None
        sampler = TransitionSampler(buffer, off.batch_size, relabel, RewardConfig(epsilon=epsilon), affordance=pool,
                                    generator=generator, n_step=off.n_step, discount=policy.config.discount,
                                    recent_fraction=c.online_fraction, recent_from=buffer.next_episode_id)
        if c.prior_actions == "offline_policy":  # taken before a resume loads practice's weights
            from val_lerobot.rl.anchor import AnchoredBatches

            sampler = AnchoredBatches(sampler, policy, buffer.next_episode_id)
            log.info("online: the policy clones the offline policy's own actions on prior-data rows")

        data_root = out / "experience"
        features = online_features(run, env, space.latent_dim)
        ckpt = out / "checkpoint"
        generators = training_generators(policy, generator)
        state = resume(ckpt, policy, generators)
        episodes_done, env_steps = 0, 0
        if state is not None:
            updater.load_state_dict(state.optimizer)
            episodes_done, env_steps = int(state.extra["episodes"]), int(state.extra["env_steps"])
            writer = DatasetWriter.open(data_root)
            _replay_saved_episodes(writer, data_root, episodes_done, space, buffer, epsilon, c.missed_goals, c.workers)
            log.info("online: resuming after episode %d (%d env steps)", episodes_done, env_steps)
        else:
            offline_state = offline_optimizer_state(run, policy)
            if offline_state is not None:  # one training run from offline to online, as the authors' trainer
                updater.load_moments(offline_state["optimizer"])
                log.info("online: the optimizer goes on from the offline phase's (Adam moments kept)")
            else:
                log.info("online: no offline optimizer state found beside the policy; Adam starts afresh")
            if data_root.exists():
                from val_lerobot.datasets.writer import remove_dataset

                remove_dataset(data_root)  # episodes written after the last checkpoint of a killed run
            robot_type = env.unwrapped.robot.name if is_real(env) else ROBOT_TYPE
            writer = DatasetWriter.create(data_root, features, FPS, robot_type=robot_type)
            torch.manual_seed(run.cfg.seed + 5)

        metrics_path = out / "metrics.jsonl"
        from val_lerobot.recipes.phases.evaluate import stop_distance

        curve = LearningCurve(run, env, policy, space, out / "curve.jsonl", stop_distance(run, art))
        curve.maybe_point(env_steps, force=env_steps == 0)
        owed = 0.0
        practice = _practice(run, env, policy, space, c.workers)
        try:
            bar = tqdm(total=c.env_steps, initial=env_steps, desc="online practice", leave=False)
            while env_steps < c.env_steps:
                tasks = []
                for j in range(practice.workers):
                    scene = scenes[(episodes_done + j) % len(scenes)]
                    k = int(torch.randint(c.goal_pool, (1,), generator=generator))
                    seed = episode_seed(run.cfg.seed, episodes_done + j)
                    tasks.append(PracticeTask(scene, pools[scene][k], seed, c.episode_steps, stop_within,
                                              hand_offset(run.cfg.sim.start_noise, seed)))
                round_start, rows = env_steps, []
                for task, (ep, z) in zip(tasks, practice.round(tasks)):
                    if env_steps >= c.env_steps:
                        break  # the round overshot the budget: its later episodes are dropped
                    actions = torch.zeros(len(z), 4)
                    actions[:-1] = torch.from_numpy(ep.actions)
                    reached = store_episode(buffer, z, actions, task.goal, epsilon, c.missed_goals)
                    env_steps += ep.num_steps
                    owed += ep.num_steps * c.updates_per_env_step
                    if writer.num_episodes == episodes_done:  # else: written before a kill, identical (same seeds)
                        writer.append(pack_episode(_episode_columns(ep, features, space, task.goal), features,
                                                   "online:affordance_goal", FPS))
                    episodes_done += 1
                    distance = float(torch.linalg.vector_norm(z[-1] - task.goal)) / epsilon  # in eps units
                    rows.append({"episode": episodes_done, "env_steps": env_steps, "scene": task.scene,
                                 "latent_goal_reached": distance <= 1.0, "goal_distance_eps": distance,
                                 "goal_reached_on_the_way": reached, "stopped": ep.stopped})
                stats = run_updates(updater, sampler, int(owed), log_every=max(1, int(owed)), progress=False)
                owed -= int(owed)
                for i, row in enumerate(rows):  # the round's update statistics go with its last episode
                    record(metrics_path, {**row, **(stats if i == len(rows) - 1 else {})}, phase="online",
                           step=row["env_steps"])
                curve.maybe_point(env_steps, previous=round_start, force=env_steps >= c.env_steps)
                checkpoint(ckpt, policy, updater.num_updates, updater.state_dict(), generators,
                           extra={"episodes": episodes_done, "env_steps": env_steps})
                bar.update(env_steps - round_start)
            bar.close()
        finally:
            practice.close()
    finally:
        env.close()
    policy.eval()
    policy.config.goal_epsilon = float(epsilon)
    policy.save_pretrained(out / "model")
    art.extra["awac"] = policy
    return {"model": str(out / "model"), "episodes": episodes_done, "env_steps": env_steps,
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


def store_episode(buffer: LatentReplayBuffer, z: torch.Tensor, actions: torch.Tensor, goal: torch.Tensor,
                  epsilon: float, missed_goals: str = "keep") -> bool:
    """Add a practice episode (latents z (T, D), actions (T, A), its goal (D,)) to the replay buffer as
    online.missed_goals says; returns whether a frame after the first came within `epsilon` of the goal
    (a transition earned the sparse reward's 0)."""
    reached = bool((latent_reward(z[1:], goal, epsilon) == 0).any())
    if reached or missed_goals == "keep":
        buffer.add_episode(z, actions, None, goal)
    elif missed_goals == "hindsight":
        buffer.add_episode(z, actions, None, None)
    elif missed_goals != "drop":
        raise ValueError(f"missed_goals must be keep, hindsight or drop, got {missed_goals!r}")
    return reached


def _replay_saved_episodes(writer, root: Path, keep: int, space, buffer: LatentReplayBuffer, epsilon: float,
                           missed_goals: str = "keep", workers: int = 1) -> None:
    """Refill the buffer from the online dataset's first `keep` episodes (the checkpointed ones), each
    stored as practice stored it (`store_episode`)."""
    from val_lerobot.datasets.frames import load_frames

    if writer.num_episodes > keep + max(1, workers):
        raise UserError(
            f"{root} holds {writer.num_episodes} online episodes but the checkpoint counts {keep}; "
            "it was not written by this run: delete the online/ folder to restart the phase"
        )
    if keep == 0:
        return
    table = load_frames(root, vector_keys=(K.ACTION, K.GOAL_LATENT))
    for e in range(keep):
        rows = np.flatnonzero(table.episode_index == e)
        z = encode_episode(space, table.images[rows])
        goal = torch.from_numpy(table.vectors[K.GOAL_LATENT][rows[0]])
        store_episode(buffer, z, torch.from_numpy(table.vectors[K.ACTION][rows]), goal, epsilon, missed_goals)


def _episode_columns(ep, features: dict, space, goal: torch.Tensor) -> dict[str, np.ndarray]:
    """Frame columns of an online episode: the prior-data columns plus its goal (image and latent)."""
    from val_lerobot.datasets.features import episode_columns

    base = {k: v for k, v in features.items() if k not in (K.GOAL_IMAGE, K.GOAL_LATENT)}
    cols = episode_columns(ep, "heldout", base)
    n = len(ep.images)
    goal_image = (space.decode(goal[None])[0].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
    cols[K.GOAL_IMAGE] = np.repeat(goal_image[None], n, axis=0)
    cols[K.GOAL_LATENT] = np.repeat(goal.numpy().astype(np.float32)[None], n, axis=0)
    return cols
