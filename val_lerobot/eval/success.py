"""Roll a goal-conditioned agent out on each goal and judge success from the simulator state."""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
from tqdm.auto import tqdm

from val_lerobot.eval.goals import Goal
from val_lerobot.rollout import Episode, Policy, rollout
from val_lerobot.sim.starts import hand_offset


@dataclass
class EpisodeResult:
    task: str
    scene_seed: int
    success: bool
    steps: int
    stopped: bool = False
    """The agent ended the episode itself before episode_steps (it judged its goal reached), or, acting
    on to the horizon (GoalReachingAgent.keep_going), noted a frame where it would have."""
    success_at_stop: bool | None = None
    """An agent that acts on to the horizon: the predicate at its own stop (the first frame it judged
    within reach of the goal, or the last frame if none was); None otherwise."""
    stop_step: int | None = None
    """That stop frame (actions taken before it); None if no frame came within reach."""


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate (well-behaved at 0% and 100%)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


Judge = Callable[[Goal, Episode, int], bool]
"""`judge(goal, episode, index)` -> did episode `index` reach `goal`?"""


def predicate_judge(goal: Goal, episode: Episode, index: int) -> bool:
    """The simulator's task predicate on (goal env state, final env state): never the learner's latents."""
    from val_lerobot.sim.tasks import TASKS

    return predicate_at(goal, episode, -1)


def predicate_at(goal: Goal, episode: Episode, frame: int) -> bool:
    """The task predicate on (goal env state, the env state at `frame` of the episode)."""
    from val_lerobot.sim.tasks import TASKS

    return bool(TASKS[goal.task].success(goal.env_state, np.asarray(episode.env_states[frame])))


def run_goals(env, make_agent: Callable[[Goal], Policy], goals: list[Goal], episode_steps: int,
              desc: str = "evaluate", judge: Judge = predicate_judge,
              on_episode: Callable[[Goal, Episode, bool], None] | None = None,
              start_noise: float = 0.0) -> list[EpisodeResult]:
    """One episode per goal: the agent sees the goal image only; success is decided by `judge`,
    outside the learner (the sim's predicates by default; the operator on a real robot).
    `on_episode(goal, episode, success)` sees each finished episode (e.g. to keep some for a video).
    start_noise > 0 (sim): each goal's episode starts the hand at its own offset from home
    (sim/starts.py), the same one for every policy evaluated on that goal.
    An agent that acts on past its own stop (GoalReachingAgent.keep_going; sim predicates only) is also
    scored at that stop (EpisodeResult.success_at_stop)."""
    results = []
    for i, g in enumerate(tqdm(goals, desc=desc, leave=False)):
        agent = make_agent(g)
        ep = rollout(env, agent, episode_steps, g.scene_seed,
                     hand_offset=hand_offset(start_noise, g.scene_seed, g.expert_seed, zlib.crc32(g.task.encode())))
        ok = bool(judge(g, ep, i))
        result = EpisodeResult(g.task, g.scene_seed, ok, ep.num_steps, ep.stopped)
        if getattr(agent, "keep_going", False):
            if judge is not predicate_judge:
                raise ValueError("scoring at the agent's own stop needs the simulator's predicates")
            stop = agent.stop_step
            result.stop_step, result.stopped = stop, stop is not None
            result.success_at_stop = predicate_at(g, ep, -1 if stop is None else stop)
        results.append(result)
        if on_episode is not None:
            on_episode(g, ep, ok)
    return results


def first_per_task(goals: list[Goal], n: int) -> list[Goal]:
    """The first `n` goals of every task, in their original order."""
    seen: dict[str, int] = {}
    out = []
    for g in goals:
        if seen.get(g.task, 0) < n:
            seen[g.task] = seen.get(g.task, 0) + 1
            out.append(g)
    return out


def summarize(results: list[EpisodeResult]) -> dict[str, dict]:
    """Per task (and 'mean' over tasks): episodes, successes, rate, 95% interval."""
    out: dict[str, dict] = {}
    for task in sorted({r.task for r in results}):
        rs = [r for r in results if r.task == task]
        k = sum(r.success for r in rs)
        lo, hi = wilson_interval(k, len(rs))
        out[task] = {"episodes": len(rs), "successes": k, "success_rate": k / len(rs), "ci95": [lo, hi]}
        if any(r.stopped for r in rs):
            out[task]["stopped"] = sum(r.stopped for r in rs)
        if any(r.success_at_stop is not None for r in rs):
            at_stop = sum(bool(r.success_at_stop) for r in rs)
            out[task].update(successes_at_stop=at_stop, success_rate_at_stop=at_stop / len(rs))
    if out:
        tasks = list(out.values())
        out["mean"] = {"success_rate": float(np.mean([v["success_rate"] for v in tasks]))}
        if all("success_rate_at_stop" in v for v in tasks):
            out["mean"]["success_rate_at_stop"] = float(np.mean([v["success_rate_at_stop"] for v in tasks]))
    return out


def results_table(results: list[EpisodeResult]) -> list[dict]:
    return [asdict(r) for r in results]
