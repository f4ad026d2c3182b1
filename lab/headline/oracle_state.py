"""AWAC on the simulator's true state instead of a learnt latent: what the RL part can do alone.

    .venv/bin/python lab/headline/oracle_state.py --data runs/models/val/prior \
        --tasks open_drawer,press_button,lift_object --steps 5000 --eval-episodes 50 \
        [--observe state|vqvae] [--reward state|vqvae] [--vqvae runs/.../represent/model]

The headline's policies score 0% and two causes are possible: the representation (a latent that
weighs the arm over the objects) or the goal-conditioned RL itself (relabelling, sparse reward,
too few updates). This script removes the first: "z" is a vector of the scene's ground truth
(hand position and gripper, drawer openings, button depth, object position, plus where the
furniture stands) read from the prior dataset's `observation.state` and
`observation.environment_state`. Everything else is the product's: the replay buffer, the
relabelling sampler, the sparse reward -1[||z' - z_g|| > eps] with eps = k x the median step
between consecutive frames, `AWACPolicy` and `AWACUpdater`, expert goals in held-out scenes and
success by the env's predicates (the learner is given the goal's state in place of its image).

If AWAC on the true state solves a task at a given number of updates, the learnt latent is what
fails at that budget; if it does not, no representation will fix the headline at that budget.
`--beta 1e6` makes the advantage weights uniform: goal-conditioned behaviour cloning.

`--observe` and `--reward` split the two jobs of the representation: what the policy and critics
see (z, z_g), and what the sparse reward measures distances in. Each is the true state or a
VQ-VAE's latent (`--vqvae`: frames and goal images encoded by it), so the 2x2 table says which of
the two jobs a learnt latent fails at. eps is calibrated on the reward's own space.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from val_lerobot import constants as K  # noqa: E402
from val_lerobot.datasets.frames import load_frames  # noqa: E402
from val_lerobot.sim.state import IDX  # noqa: E402

MOVING = ["handle_drawer_opening", "button_depth", "button_drawer_opening", "object_x", "object_y", "object_z"]
"""Env-state entries that the robot changes."""
LAYOUT = ["handle_drawer_present", "handle_drawer_x", "handle_drawer_y", "handle_drawer_yaw", "button_present",
          "button_x", "button_y", "button_drawer_present", "button_drawer_x", "button_drawer_y",
          "button_drawer_yaw", "box_present", "box_x", "box_y", "box_yaw", "object_present"]
"""Env-state entries fixed within a scene: where things are, and what is there."""
SCALE = 10.0
"""Metres -> features: x10, so a 5 cm hand step is 0.5 (yaw in rad and flags are scaled alike)."""


def state_features(robot_state: np.ndarray, env_state: np.ndarray) -> np.ndarray:
    """(N, 4) robot state (ee xyz, gripper) + (N, E) env state -> (N, F) float32 features."""
    moving = env_state[:, [IDX[n] for n in MOVING]]
    layout = env_state[:, [IDX[n] for n in LAYOUT]]
    return (SCALE * np.concatenate([robot_state, moving, layout], axis=1)).astype(np.float32)


class Features:
    """Per-frame inputs of one kind ("state" or "vqvae"): from the dataset, an obs dict, or a goal."""

    def __init__(self, kind: str, vqvae=None):
        if kind == "vqvae" and vqvae is None:
            raise SystemExit("--observe/--reward vqvae needs --vqvae <val_vqvae checkpoint>")
        self.kind, self.vqvae = kind, vqvae

    @torch.no_grad()
    def _encode(self, images: np.ndarray, batch: int = 512) -> torch.Tensor:
        from val_lerobot.rl.agent import images_to_tensor

        return torch.cat([self.vqvae.encode(images_to_tensor(images[i : i + batch])).float()
                          for i in range(0, len(images), batch)])

    def of_frames(self, frames) -> torch.Tensor:
        if self.kind == "state":
            return torch.from_numpy(state_features(frames.vectors[K.OBS_STATE], frames.vectors[K.OBS_ENV_STATE]))
        return self._encode(frames.images)

    def of_obs(self, robot_state: np.ndarray, env_state: np.ndarray, image: np.ndarray) -> torch.Tensor:
        if self.kind == "state":
            return torch.from_numpy(state_features(np.asarray(robot_state)[None], np.asarray(env_state)[None]))
        return self._encode(np.asarray(image)[None])


class FeatureAgent:
    """The rollout protocol: a(z, z_g) with z from the obs dict and z_g from the `eval.goals.Goal`, both by
    `features` (then standardized by `scale` = (mean, std) when given, as in training)."""

    def __init__(self, policy, features: Features, goal, scale=None):
        self.policy, self.features, self.scale = policy, features, scale
        self.goal = self._scaled(features.of_obs(goal.robot_state, goal.env_state, goal.image))

    def _scaled(self, z: torch.Tensor) -> torch.Tensor:
        return z if self.scale is None else (z - self.scale[0]) / self.scale[1]

    def reset(self, obs, info) -> None:
        pass

    @torch.no_grad()
    def act(self, obs, info) -> np.ndarray:
        z = self._scaled(self.features.of_obs(obs[K.ENV_OBS_STATE], obs[K.ENV_OBS_ENV_STATE], obs[K.ENV_OBS_IMAGE]))
        a = self.policy.select_action({K.OBS_LATENT: z, K.GOAL_LATENT: self.goal}, deterministic=True)
        return a[0].numpy().astype(np.float32)


class SplitRewardSampler:
    """Batches whose latents are [observed | rewarded] columns: the reward is recomputed on the
    rewarded columns, and the policy gets the observed ones."""

    def __init__(self, sampler, observed_dim: int, epsilon: float):
        self.sampler, self.buffer, self.d, self.epsilon = sampler, sampler.buffer, observed_dim, epsilon

    def sample(self) -> dict[str, torch.Tensor]:
        from val_lerobot.rl.reward import latent_reward

        b, d = self.sampler.sample(), self.d
        reward = latent_reward(b[K.NEXT_OBS_LATENT][:, d:], b[K.GOAL_LATENT][:, d:], self.epsilon)
        out = {k: b[k][:, :d].contiguous() for k in (K.OBS_LATENT, K.NEXT_OBS_LATENT, K.GOAL_LATENT)}
        return {**out, K.ACTION: b[K.ACTION], K.REWARD: reward, K.DONE: b[K.DONE]}


def evaluate(env, policy, features: Features, goals, episode_steps: int, scale=None) -> dict[str, dict]:
    """The evaluate phase's loop (`run_goals`, success by the env's predicates) with `FeatureAgent`s.

    Beside successes, each task gets the hand's distance to the goal frame's hand position (cm) at
    the start and the end of its episodes, averaged: a graded view of whether the policy heads for
    the goal at all, where a success rate of 0 says nothing."""
    from val_lerobot.eval.success import run_goals, summarize

    reach: dict[str, list[tuple[float, float]]] = {}

    def hand_distance(goal, episode, ok) -> None:
        hand = np.asarray(episode.observations[K.ENV_OBS_STATE])[:, :3]
        d = 100.0 * np.linalg.norm(hand - np.asarray(goal.robot_state)[:3], axis=1)
        reach.setdefault(goal.task, []).append((float(d[0]), float(d[-1])))

    summary = summarize(run_goals(env, lambda g: FeatureAgent(policy, features, g, scale), goals, episode_steps,
                                  on_episode=hand_distance))
    for task, pairs in reach.items():
        start, end = np.mean(pairs, axis=0)
        summary[task]["hand_to_goal_cm"] = {"start": float(start), "end": float(end)}
    return summary


def held_out_batches(z, episode_index, actions, relabel, observed_dim: int, batch_size: int, n: int = 8):
    """`n` fixed batches (observed columns, relabelled goals, actions) from episodes kept out of training."""
    from val_lerobot.rl.relabel import TransitionSampler
    from val_lerobot.rl.replay_buffer import LatentReplayBuffer
    from val_lerobot.rl.reward import RewardConfig

    buffer = LatentReplayBuffer.from_arrays(z, episode_index, actions, capacity=len(z))
    sampler = TransitionSampler(buffer, batch_size, relabel, RewardConfig(epsilon=1.0),  # rewards unused
                                generator=torch.Generator().manual_seed(12345))
    d = observed_dim
    return [{k: b[k][:, :d].contiguous() for k in (K.OBS_LATENT, K.GOAL_LATENT)} | {K.ACTION: b[K.ACTION]}
            for b in (sampler.sample() for _ in range(n))]


@torch.no_grad()
def held_out_log_pi(policy, batches) -> dict[str, float]:
    """Mean log-likelihood of the held-out actions under the trained policy (and its weight average)."""
    from val_lerobot.policies.awac.modeling_awac import gaussian_log_prob

    nets = {"pi": policy.pi} | ({"pi_avg": policy.pi_avg} if policy.pi_avg is not None else {})
    out = {}
    for name, net in nets.items():
        values = []
        for b in batches:
            mu, log_std = policy.action_distribution(b[K.OBS_LATENT], b[K.GOAL_LATENT], net)
            values.append(gaussian_log_prob(b[K.ACTION], mu, log_std).mean())
        out[name] = float(torch.stack(values).mean())
    return out


def write_result(path: Path, out: dict) -> None:
    """Write a run's JSON (its "seconds" already set) and say where."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(f"wrote {path} ({out['seconds']:.0f} s)")


def main() -> int:
    from val_lerobot.eval.goals import make_goals
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.envs import make_sim_env
    from val_lerobot.rl.relabel import RelabelConfig, TransitionSampler
    from val_lerobot.rl.replay_buffer import LatentReplayBuffer
    from val_lerobot.rl.reward import RewardConfig, consecutive_distance
    from val_lerobot.rl.update import AWACUpdater, run_updates
    from val_lerobot.sim.splits import HELDOUT_SEEDS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, required=True, help="a prior dataset collected by val-collect")
    ap.add_argument("--tasks", default="open_drawer,press_button,lift_object")
    ap.add_argument("--steps", type=int, default=5000, help="offline AWAC updates")
    ap.add_argument("--eval-at", default="", help="also evaluate after these update counts (comma-separated)")
    ap.add_argument("--eval-episodes", type=int, default=50)
    ap.add_argument("--episode-steps", type=int, default=65)
    ap.add_argument("--epsilon-scale", type=float, default=1.0)
    ap.add_argument("--future", type=float, default=0.6, help="fraction of hindsight future goals")
    ap.add_argument("--rollout", type=float, default=0.4,
                    help="fraction of goals drawn from any stored frame (stands in for affordance samples)")
    ap.add_argument("--beta", type=float, default=0.3, help="AWAC temperature; 1e6: goal-conditioned BC")
    ap.add_argument("--tau", type=float, default=5e-3)
    ap.add_argument("--batch-size", type=int, default=1024)
    ap.add_argument("--goal-frame", default="at_object", choices=("at_object", "home"))
    ap.add_argument("--observe", default="state", choices=("state", "vqvae"), help="what the policy and critics see")
    ap.add_argument("--reward", default="state", choices=("state", "vqvae"), help="where the reward measures distance")
    ap.add_argument("--vqvae", default=None, help="a val_vqvae checkpoint (for --observe/--reward vqvae)")
    ap.add_argument("--trunk", default="mlp", choices=("mlp", "conv"),
                    help="AWAC's input layers: the paper's flat MLP, or convolutions over the code grid (--observe vqvae)")
    ap.add_argument("--standardize", action="store_true",
                    help="feed the networks (z - mean) / std of the prior data's observed features (reward unchanged)")
    ap.add_argument("--eval-scenes", default="heldout", choices=("heldout", "train"),
                    help="evaluate in held-out scenes (the protocol) or in the first training scenes")
    ap.add_argument("--policy-avg-tau", type=float, default=0.0,
                    help="act with an average of the policy's weights moved this far per update (0: off); each "
                         "evaluation then also runs the trained weights (the same run: a paired comparison)")
    ap.add_argument("--val-episodes", type=int, default=0,
                    help="hold out the last N prior episodes and report the policy's log-likelihood of their "
                         "actions (relabelled as in training) at each evaluation: an overfitting signal")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=Path("outputs/oracle_state.json"))
    args = ap.parse_args()
    if args.trunk == "conv" and args.observe != "vqvae":
        raise SystemExit("--trunk conv reads the VQ-VAE's code grid: it needs --observe vqvae")
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()

    from val_lerobot.policies import load_pretrained

    vqvae = load_pretrained(args.vqvae, "val_vqvae").eval() if args.vqvae else None
    observe, rewarded = Features(args.observe, vqvae), Features(args.reward, vqvae)
    frames = load_frames(args.data, vector_keys=(K.ACTION, K.OBS_STATE, K.OBS_ENV_STATE))
    z_obs = observe.of_frames(frames)
    z_rew = z_obs if args.reward == args.observe else rewarded.of_frames(frames)
    episodes = torch.from_numpy(frames.episode_index)
    step = consecutive_distance(z_rew, episodes)
    epsilon = args.epsilon_scale * step
    split = args.reward != args.observe or args.standardize
    scale = None
    if args.standardize:
        scale = (z_obs.mean(0), z_obs.std(0).clamp(min=1e-3))
        z_obs = (z_obs - scale[0]) / scale[1]
    z = torch.cat([z_obs, z_rew], dim=1) if split else z_obs
    relabel = RelabelConfig(keep=0.0, future=args.future, affordance=0.0, rollout=args.rollout)
    held = frames.episode_index > frames.episode_index.max() - args.val_episodes  # the last N episodes
    val_batches = []
    if args.val_episodes:
        val_batches = held_out_batches(z[torch.from_numpy(held)], frames.episode_index[held],
                                       frames.vectors[K.ACTION][held], relabel, z_obs.shape[1], args.batch_size)
        print(f"holding out {args.val_episodes} episodes ({int(held.sum())} frames) for the log-likelihood check")
    train = ~held
    z, actions, episode_index = z[torch.from_numpy(train)], frames.vectors[K.ACTION][train], frames.episode_index[train]
    buffer = LatentReplayBuffer.from_arrays(z, episode_index, actions, capacity=len(z))
    generator = torch.Generator().manual_seed(args.seed)
    sampler = TransitionSampler(buffer, args.batch_size, relabel, RewardConfig(epsilon=epsilon),
                                generator=generator)  # n-step targets (--n-step) were removed after they measured worse
    if split:
        sampler = SplitRewardSampler(sampler, z_obs.shape[1], epsilon)
    torch.manual_seed(args.seed)
    policy = AWACPolicy(AWACConfig(device="cpu", latent_dim=z_obs.shape[1], batch_size=args.batch_size,
                                   beta=args.beta, tau=args.tau, trunk=args.trunk,
                                   policy_avg_tau=args.policy_avg_tau))
    updater = AWACUpdater(policy)
    print(f"{len(z)} frames; observe {args.observe} ({z_obs.shape[1]}-d), reward on {args.reward} "
          f"({z_rew.shape[1]}-d): median step {step:.3f}, eps {epsilon:.3f}", flush=True)

    env = make_sim_env(48)
    scenes = list(HELDOUT_SEEDS[:5]) if args.eval_scenes == "heldout" else list(range(5))
    goals = make_goals(env, scenes, args.eval_episodes, args.tasks.split(","), goal_frame=args.goal_frame)
    checkpoints = sorted({int(s) for s in args.eval_at.split(",") if s} | {args.steps})
    rows, curve = [], []
    try:
        for target in checkpoints:
            t = time.perf_counter()
            last = run_updates(updater, sampler, target - updater.num_updates, log_every=1000,
                               on_log=lambda n, s: rows.append({"update": n, **s}), desc=f"AWAC to {target}")
            train_s = time.perf_counter() - t
            policy.eval()
            summary = evaluate(env, policy, observe, goals, args.episode_steps, scale)
            point = {"updates": target, "train_s": train_s, "summary": summary, "final": last}
            print(f"after {target} updates ({train_s:.0f} s, q_mean {last.get('q_mean', float('nan')):.1f}): "
                  + ", ".join(f"{k} {v['successes']}/{v['episodes']} (hand to goal {v['hand_to_goal_cm']['start']:.0f}"
                              f" -> {v['hand_to_goal_cm']['end']:.0f} cm)" for k, v in summary.items() if k != "mean"),
                  flush=True)
            if policy.pi_avg is not None:  # the same run, acting with the trained weights instead
                averaged, policy.pi_avg = policy.pi_avg, None
                try:
                    point["summary_trained"] = evaluate(env, policy, observe, goals, args.episode_steps, scale)
                finally:
                    policy.pi_avg = averaged
                print("  the trained weights (not averaged): " + ", ".join(
                    f"{k} {v['successes']}/{v['episodes']}" for k, v in point["summary_trained"].items() if k != "mean"),
                    flush=True)
            if val_batches:
                point["val_log_pi"] = held_out_log_pi(policy, val_batches)
                print(f"held-out log pi(a | s, g) after {target} updates: {point['val_log_pi']}", flush=True)
            curve.append(point)
    finally:
        env.close()
    out = {"command": " ".join(sys.argv), "commit": commit, "frames": len(z), "observed_dim": int(z_obs.shape[1]),
           "rewarded_dim": int(z_rew.shape[1]),
           "median_step": step, "epsilon": epsilon, "args": {k: str(v) for k, v in vars(args).items()},
           "curve": curve, "log": rows, "seconds": time.perf_counter() - t0}
    write_result(args.json, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
