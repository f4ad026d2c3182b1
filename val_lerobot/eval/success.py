"""Roll a goal-conditioned agent out on each goal and judge success from the simulator state."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
from tqdm.auto import tqdm

from val_lerobot.eval.goals import Goal
from val_lerobot.rollout import Policy, rollout


@dataclass
class EpisodeResult:
    task: str
    scene_seed: int
    success: bool
    steps: int


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate (well-behaved at 0% and 100%)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def run_goals(env, make_agent: Callable[[Goal], Policy], goals: list[Goal], episode_steps: int,
              desc: str = "evaluate") -> list[EpisodeResult]:
    """One episode per goal: the agent sees the goal image only; success = the task's predicate
    on (goal env state, final env state), computed here from the simulator, not by the learner."""
    from val_lerobot.sim.tasks import TASKS

    results = []
    for g in tqdm(goals, desc=desc, leave=False):
        ep = rollout(env, make_agent(g), episode_steps, g.scene_seed)
        final = np.asarray(ep.env_states[-1])
        results.append(EpisodeResult(g.task, g.scene_seed, bool(TASKS[g.task].success(g.env_state, final)), ep.num_steps))
    return results


def summarize(results: list[EpisodeResult]) -> dict[str, dict]:
    """Per task (and 'mean' over tasks): episodes, successes, rate, 95% interval."""
    out: dict[str, dict] = {}
    for task in sorted({r.task for r in results}):
        rs = [r for r in results if r.task == task]
        k = sum(r.success for r in rs)
        lo, hi = wilson_interval(k, len(rs))
        out[task] = {"episodes": len(rs), "successes": k, "success_rate": k / len(rs), "ci95": [lo, hi]}
    if out:
        out["mean"] = {"success_rate": float(np.mean([v["success_rate"] for v in out.values()]))}
    return out


def results_table(results: list[EpisodeResult]) -> list[dict]:
    return [asdict(r) for r in results]
