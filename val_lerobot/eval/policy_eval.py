"""Success of a trained goal-conditioned policy on expert goal images in held-out scenes."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)


@dataclass
class PolicyEvalConfig:
    """Options of `val-eval`: which policy, which scenes and tasks, how many episodes."""

    policy: str = ""
    """A val_awac checkpoint: a folder written by save_pretrained, or a Hub repo id."""
    vqvae: str | None = None
    """The VQ-VAE that encodes frames and goal images; default: the policy's config vqvae_path."""
    scene_seeds: list[int] = field(default_factory=lambda: [1_000_000, 1_000_001, 1_000_002, 1_000_003, 1_000_004])
    """Held-out scenes to evaluate in."""
    tasks: list[str] = field(default_factory=list)
    """Tasks to evaluate; default: every task the scenes afford."""
    episodes_per_task: int = 50
    """Episodes per task (goal images spread round-robin over the scenes affording it)."""
    episode_steps: int = 65
    """Control steps per episode."""
    image_size: int = 48
    """Camera image size the models were trained on."""
    seed: int = 0
    """Seed of the expert goal trajectories."""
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

    def __post_init__(self) -> None:
        if not self.policy:
            raise UserError("give policy=<val_awac checkpoint folder or Hub repo id>")
        if self.episodes_per_task < 1:
            raise UserError(f"episodes_per_task must be >= 1, got {self.episodes_per_task}")
        self.robot.setdefault("type", "val_sawyer")
        if self.env == "real":
            if self.goal_images is None:
                raise UserError("env=real evaluates on goal images captured on the robot: give goal_images=<dataset "
                                "recorded with `val-record ... goal_image=true`>")
            return
        from val_lerobot.sim.splits import HELDOUT_SEEDS

        bad = [s for s in self.scene_seeds if s not in HELDOUT_SEEDS]
        if bad:
            raise UserError(f"scene_seeds {bad} are not held-out scenes ({HELDOUT_SEEDS.start}..{HELDOUT_SEEDS.stop - 1})")


def evaluate_policy(cfg: PolicyEvalConfig) -> dict:
    from val_lerobot.eval.goals import make_goals
    from val_lerobot.eval.success import results_table, run_goals, summarize
    from val_lerobot.recipes.phases.common import load_pretrained
    from val_lerobot.recipes.envs import make_sim_env
    from val_lerobot.rl.agent import GoalReachingAgent
    from val_lerobot.rl.latent_space import VQLatents

    policy = load_pretrained(cfg.policy, "val_awac")
    policy.eval()
    vqvae_path = cfg.vqvae or policy.config.vqvae_path
    if not vqvae_path:
        raise UserError(f"{cfg.policy} names no VQ-VAE (config vqvae_path); give vqvae=<val_vqvae checkpoint>")
    vqvae = load_pretrained(str(vqvae_path), "val_vqvae")
    if vqvae.config.image_size != cfg.image_size:
        raise UserError(f"the VQ-VAE at {vqvae_path} reads {vqvae.config.image_size}px images; image_size={cfg.image_size}")

    def make_agent(goal):
        return GoalReachingAgent(policy, VQLatents(vqvae), goal_image=goal.image, deterministic=True)

    if cfg.env == "real":
        from val_lerobot.eval.goals import captured_goal_set
        from val_lerobot.recipes.envs import make_robot_env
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
            goals = make_goals(env, cfg.scene_seeds, cfg.episodes_per_task, cfg.tasks or None, seed=cfg.seed)
            results = run_goals(env, make_agent, goals, cfg.episode_steps)
        finally:
            env.close()
    report = {"policy": cfg.policy, "vqvae": str(vqvae_path), "env": cfg.env,
              "judged_by": "operator" if cfg.env == "real" else "simulator predicates",
              "scene_seeds": cfg.scene_seeds if cfg.env == "sim" else [],
              "summary": summarize(results), "episodes": results_table(results)}
    cfg.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = cfg.out.with_suffix(".tmp")
    tmp.write_text(json.dumps(report, indent=2))
    tmp.replace(cfg.out)
    return report
