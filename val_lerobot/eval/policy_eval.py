"""Success of a trained goal-conditioned policy on expert goal images in held-out scenes."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from val_lerobot.errors import UserError
from val_lerobot.eval.goals import GoalFrame

log = logging.getLogger(__name__)


@dataclass
class PolicyEvalConfig:
    """Options of `val-eval`: which policy, which scenes and tasks, how many episodes."""

    policy: str = ""
    """A val_awac checkpoint: a folder written by save_pretrained, or a Hub repo id."""
    vqvae: str | None = None
    """The VQ-VAE that encodes frames and goal images; default: the copy saved inside the policy."""
    ccvae: str | None = None
    """A CCRIG policy: the val_ccvae checkpoint whose latents it acts on (replaces vqvae); default: the
    copy saved inside the policy."""
    scene_seeds: list[int] = field(default_factory=lambda: [1_000_000, 1_000_001, 1_000_002, 1_000_003, 1_000_004])
    """Held-out scenes to evaluate in."""
    tasks: list[str] = field(default_factory=list)
    """Tasks to evaluate; default: every task the scenes afford."""
    episodes_per_task: int = 50
    """Episodes per task in each scene that affords it (each its own goal image)."""
    episode_steps: int = 65
    """Control steps per episode."""
    image_size: int = 48
    """Camera image size the models were trained on."""
    seed: int = 0
    """Seed of the expert goal trajectories."""
    goal_frame: GoalFrame = "at_object"
    """sim: where the expert's hand is in the goal image (eval/goals.py): left at the object, or home."""
    goal_noise: float = 0.1
    """sim: std of the noise on the expert's actions that make the goal images (action units, as play's),
    so that repeated goals of a scene are distinct outcomes; 0: one image per (scene, task)."""
    out: Path = Path("eval_results.json")
    """Where to write the per-task summary and every episode's outcome (JSON)."""
    env: Literal["sim", "real"] = "sim"
    """sim: expert goal images in held-out scenes, judged by predicates; real: `robot.*` with goal
    images captured on it (goal_images=), judged by the operator at a prompt."""
    goal_images: Path | None = None
    """env=real: a dataset recorded with `val-record ... goal_image=true` (its goals/ folder)."""
    repeats: int = 1
    """env=real: episodes per captured goal image."""
    robot: dict[str, Any] = field(default_factory=lambda: {"type": "val_sawyer"})
    """env=real: the LeRobot robot, robot.type=<registered type> plus its options (robot.host=...)."""
    reset: Literal["prompt", "none"] = "prompt"
    """env=real: between episodes the arm goes home, then `prompt` waits for the operator's Enter."""
    stop_at_goal: float = 0.0
    """> 0: the agent's own stop, the first frame within this x eps of the goal image's latent, is scored
    too: in the sim the episode still runs episode_steps and success is reported both at the horizon (the
    paper's, `success_rate`) and at that stop (`success_rate_at_stop`); on a robot the agent ends the
    episode there. 0: the horizon only."""
    goal_epsilon: float | None = None
    """eps for stop_at_goal; default: the one saved with the policy (its config's goal_epsilon)."""
    start_noise: float = 0.0
    """sim: each episode starts the hand at its own uniform offset within +-start_noise m per axis of home
    (sim/starts.py; a run's sim.start_noise); 0: always at home."""
    device: str = "auto"
    """Where the policy and its encoder run: auto (CUDA when torch sees a GPU, else cpu), cpu, cuda or cuda:N."""

    def __post_init__(self) -> None:
        from val_lerobot.policies.common.device import check_device_spec

        check_device_spec("device", self.device)
        if not self.goal_noise >= 0:
            raise UserError(f"goal_noise must be >= 0 (action units), got {self.goal_noise}")
        if not self.stop_at_goal >= 0:
            raise UserError(f"stop_at_goal must be >= 0 (x eps; 0: fixed-length episodes), got {self.stop_at_goal}")
        from val_lerobot.sim.starts import MAX_HAND_OFFSET

        if not 0 <= self.start_noise <= MAX_HAND_OFFSET:
            raise UserError(f"start_noise must be within 0..{MAX_HAND_OFFSET} m, got {self.start_noise}")
        if self.goal_epsilon is not None and not self.goal_epsilon > 0:
            raise UserError(f"goal_epsilon must be > 0 (a latent distance), got {self.goal_epsilon}")
        if not self.policy:
            raise UserError("give policy=<val_awac checkpoint folder or Hub repo id>")
        if self.ccvae and self.vqvae:
            raise UserError("give vqvae= (a VAL policy) or ccvae= (a CCRIG policy), not both")
        if self.episodes_per_task < 1:
            raise UserError(f"episodes_per_task must be >= 1, got {self.episodes_per_task}")
        self.robot.setdefault("type", "val_sawyer")
        if self.env == "real":
            if self.start_noise > 0:
                raise UserError("start_noise moves the simulated hand at reset; with env=real the robot starts "
                                "where its reset puts it: drop start_noise")
            if self.goal_images is None:
                raise UserError("env=real evaluates on goal images captured on the robot: give goal_images=<dataset "
                                "recorded with `val-record ... goal_image=true`>")
            return
        from val_lerobot.eval.goals import check_task_names

        check_task_names("tasks", self.tasks)
        if self.episode_steps < 1:
            raise UserError(f"episode_steps must be >= 1, got {self.episode_steps}")
        from val_lerobot.sim.splits import HELDOUT_SEEDS

        bad = [s for s in self.scene_seeds if s not in HELDOUT_SEEDS]
        if bad:
            raise UserError(f"scene_seeds {bad} are not held-out scenes ({HELDOUT_SEEDS.start}..{HELDOUT_SEEDS.stop - 1})")


def policy_latents(cfg: PolicyEvalConfig, policy, device="cpu"):
    """The latent space `policy` acts in, and the checkpoint it comes from: VAL's VQ-VAE (vqvae=, or
    the policy's own vqvae_path) or CCRIG's CVAE (ccvae=)."""
    from val_lerobot.policies import load_pretrained
    from val_lerobot.rl.latent_space import CVAELatents, VQLatents

    if cfg.ccvae or (not cfg.vqvae and policy.config.ccvae_path):
        path, model_type, wrap = cfg.ccvae or policy.config.ccvae_path, "val_ccvae", CVAELatents
    else:
        path, model_type, wrap = cfg.vqvae or policy.config.vqvae_path, "val_vqvae", VQLatents
        if not path:
            raise UserError(f"{cfg.policy} names no VQ-VAE (config vqvae_path); give vqvae=<val_vqvae checkpoint> "
                            "or, for a CCRIG policy, ccvae=<val_ccvae checkpoint>")
    encoder = load_pretrained(str(path), model_type).to(device)
    if encoder.config.image_size != cfg.image_size:
        raise UserError(f"the {model_type} model at {path} reads {encoder.config.image_size}px images; "
                        f"image_size={cfg.image_size}")
    space = wrap(encoder)
    if space.latent_dim != policy.config.latent_dim:
        raise UserError(f"{cfg.policy} acts on {policy.config.latent_dim}-d latents; the {model_type} model at {path} "
                        f"gives {space.latent_dim}-d ones (a VAL policy needs its VQ-VAE, a CCRIG policy its CVAE)")
    return space, path


def stop_distance(cfg: PolicyEvalConfig, policy) -> float | None:
    """stop_at_goal in latent units: x goal_epsilon, or x the eps saved with the policy; None when off."""
    if cfg.stop_at_goal <= 0:
        return None
    eps = cfg.goal_epsilon if cfg.goal_epsilon is not None else policy.config.goal_epsilon
    if eps is None:
        raise UserError(f"stop_at_goal={cfg.stop_at_goal} needs the reward eps the policy was trained with, and "
                        f"{cfg.policy} does not record one (trained before goal_epsilon was saved): give "
                        "goal_epsilon=<its run's eps, in offline/DONE.json>")
    from val_lerobot.rl.reward import stop_within

    return stop_within(cfg.stop_at_goal, eps)


def evaluate_policy(cfg: PolicyEvalConfig) -> dict:
    from val_lerobot.eval.goals import goals_per_scene
    from val_lerobot.eval.success import results_table, run_goals, summarize
    from val_lerobot.policies import load_pretrained
    from val_lerobot.envs import make_sim_env
    from val_lerobot.rl.agent import GoalReachingAgent

    from val_lerobot.policies.common.device import resolve_device

    device = resolve_device(cfg.device)
    policy = load_pretrained(cfg.policy, "val_awac").to(device)
    policy.eval()
    space, encoder_path = policy_latents(cfg, policy, device)
    stop_within = stop_distance(cfg, policy)

    def make_agent(goal):  # in the sim it acts on past its own stop, scored at both (eval/success.py)
        return GoalReachingAgent(policy, space, goal_image=goal.image, deterministic=True, stop_within=stop_within,
                                 keep_going=cfg.env == "sim")

    if cfg.env == "real":
        from val_lerobot.eval.goals import captured_goal_set
        from val_lerobot.envs import make_robot_env
        from val_lerobot.robots.robot_env import HumanPrompt

        goals = captured_goal_set(cfg.goal_images, cfg.image_size, cfg.tasks, cfg.repeats)
        prompt = HumanPrompt()
        env = make_robot_env(cfg.robot, cfg.image_size, cfg.reset, prompt)
        try:
            results = run_goals(env, make_agent, goals, cfg.episode_steps, judge=prompt.judge_goal)
        finally:
            env.close()
    else:
        env = make_sim_env(cfg.image_size)
        try:
            goals = goals_per_scene(env, cfg.scene_seeds, cfg.episodes_per_task, cfg.tasks or None, seed=cfg.seed,
                                    goal_frame=cfg.goal_frame, noise=cfg.goal_noise)
            results = run_goals(env, make_agent, goals, cfg.episode_steps, start_noise=cfg.start_noise)
        finally:
            env.close()
    report = {"policy": cfg.policy, space.name: str(encoder_path), "env": cfg.env,
              "judged_by": "operator" if cfg.env == "real" else "simulator predicates",
              "stop_at_goal": cfg.stop_at_goal, "stop_within": stop_within, "start_noise": cfg.start_noise,
              "scene_seeds": cfg.scene_seeds if cfg.env == "sim" else [],
              "summary": summarize(results), "episodes": results_table(results)}
    cfg.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = cfg.out.with_suffix(".tmp")
    tmp.write_text(json.dumps(report, indent=2))
    tmp.replace(cfg.out)
    return report
