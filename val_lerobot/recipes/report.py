"""The report of a run, written at the end of every `val-train` from what the run directory holds.

  <run_dir>/report/metrics.json        every phase's summary, the evaluation summaries, the curve
  <run_dir>/report/learning_curve.png  success vs online env steps per task (online.eval_every), and
                                       the share of practice episodes that reached their own goal
  <run_dir>/report/success.png         evaluation success per task: offline vs after online practice
  <run_dir>/report/affordance_goals.png, evaluation_episodes.rrd   copies of the phases' figures
  <run_dir>/report/summary.md          all of the above, for a person
"""

from __future__ import annotations

import json
import logging
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from val_lerobot.recipes.config import PHASES
from val_lerobot.recipes.run import Run

log = logging.getLogger(__name__)


def _jsonl(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def learning_curve(run_dir: Path) -> list[dict]:
    """online/curve.jsonl, one point per env-step count (the last one written wins)."""
    points = {p["env_steps"]: p for p in _jsonl(run_dir / "online" / "curve.jsonl")}
    return [points[k] for k in sorted(points)]


def _pyplot():
    """matplotlib's pyplot on the headless Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    """Write a figure atomically (temp name, then rename) and close it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    tmp = path.with_name(path.stem + ".tmp.png")
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    tmp.replace(path)
    return path


def _plot_curve(curve: list[dict], episodes: list[dict], path: Path) -> Path | None:
    plt = _pyplot()
    if not curve and not episodes:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    ax = axes[0]
    tasks = sorted({t for p in curve for t in p["summary"] if t != "mean"})
    steps = [p["env_steps"] for p in curve]
    for task in tasks:
        ax.plot(steps, [100 * p["summary"].get(task, {}).get("success_rate", np.nan) for p in curve], marker="o", label=task)
    if curve:
        ax.plot(steps, [100 * p["summary"].get("mean", {}).get("success_rate", np.nan) for p in curve], "k--", lw=2, label="mean")
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no learning-curve points\n(online.eval_every=0)", ha="center", va="center", transform=ax.transAxes)
    ax.set(xlabel="online env steps", ylabel="success on expert goals (%)", ylim=(-5, 105),
           title="practised scenes: success vs practice")
    ax = axes[1]
    x = [e["env_steps"] for e in episodes]
    if episodes and all("goal_distance_eps" in e for e in episodes):
        ax.plot(x, [e["goal_distance_eps"] for e in episodes], "o", ms=3, alpha=0.6, label="episode")
        ax.axhline(1.0, color="k", ls="--", lw=1, label="eps (reached below)")
        reached = sum(bool(e["latent_goal_reached"]) for e in episodes)
        ax.set(xlabel="online env steps", ylabel="final ||z - z_g|| / eps", ylim=(0, None),
               title=f"practice: distance to the affordance goal ({reached}/{len(episodes)} reached)")
        ax.legend(fontsize=8)
    else:  # runs from before goal_distance_eps was recorded
        if episodes:
            reached = np.array([float(e.get("latent_goal_reached", 0.0)) for e in episodes])
            window = max(1, len(reached) // 10)
            ax.plot(x, 100 * np.convolve(reached, np.ones(window) / window, mode="same"))
        ax.set(xlabel="online env steps", ylabel="episodes ending within eps of their goal (%)", ylim=(-5, 105),
               title="practice: affordance goals reached (latent)")
    return _save(fig, path)


def _plot_success(results: dict, path: Path) -> Path | None:
    plt = _pyplot()
    policies = results.get("policies", {})
    groups = _groups(policies)
    if not groups:
        return None
    fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 4), squeeze=False)
    for ax, group in zip(axes[0], groups):
        tasks = sorted({t for per in policies.values() for t in per.get(group, {}).get("summary", {}) if t != "mean"})
        width = 0.8 / max(1, len(policies))
        for i, (phase, per) in enumerate(policies.items()):
            summ = per.get(group, {}).get("summary", {})
            rates = [100 * summ.get(t, {}).get("success_rate", 0.0) for t in tasks]
            lo = [100 * (summ[t]["success_rate"] - summ[t]["ci95"][0]) if t in summ else 0 for t in tasks]
            hi = [100 * (summ[t]["ci95"][1] - summ[t]["success_rate"]) if t in summ else 0 for t in tasks]
            ax.bar(np.arange(len(tasks)) + i * width, rates, width, yerr=[lo, hi], capsize=3, label=phase)
        ax.set_xticks(np.arange(len(tasks)) + width * (len(policies) - 1) / 2, tasks, rotation=30, ha="right", fontsize=8)
        ax.set(ylim=(0, 105), ylabel="success (%) with 95% CI", title=f"{group} scenes")
        ax.legend(fontsize=8)
    return _save(fig, path)


def _groups(policies: dict) -> list[str]:
    """Scene groups, the practised ones first."""
    found = {g for per in policies.values() for g in per}
    return [g for g in ("practised", "other") if g in found] + sorted(found - {"practised", "other"})


def _success_table(results: dict, practised: bool = True) -> list[str]:
    """Success per task, a table per scene group; `practised`: whether the run practised online (if not,
    its "practised" group holds the evaluation scenes it was given, which it never acted in before)."""
    policies = results.get("policies", {})
    lines = []
    for group in _groups(policies):
        tasks = sorted({t for per in policies.values() for t in per.get(group, {}).get("summary", {}) if t != "mean"})
        title = f"{group} scenes" if practised or group != "practised" else "evaluation scenes (no online phase ran)"
        lines += [f"**{title}** {results.get('scenes', {}).get(group, '')} (judged by "
                  f"{results.get('judged_by', 'simulator predicates')})", "",
                  "| task | " + " | ".join(policies) + " |", "|---|" + "---|" * len(policies)]
        for task in [*tasks, "mean"]:
            cells = []
            for per in policies.values():
                s = per.get(group, {}).get("summary", {}).get(task)
                if s is None:
                    cells.append("-")
                elif task == "mean":
                    cells.append(f"{100 * s['success_rate']:.1f}%")
                else:
                    lo, hi = s["ci95"]
                    cells.append(f"{100 * s['success_rate']:.1f}% ({s['successes']}/{s['episodes']}, {100 * lo:.0f}-{100 * hi:.0f})")
            lines.append(f"| {task} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def practice_effect(results: dict) -> list[str]:
    """The report's first lines: per scene group, each task's success offline -> after practice, the
    largest gain first, e.g. "practised scenes: press_button 30% -> 70% (+40 points, 7/10)". Empty when
    the run did not evaluate both policies."""
    policies = results.get("policies", {})
    if not {"offline", "online"} <= set(policies):
        return []
    lines = []
    for group in _groups(policies):
        before = policies["offline"].get(group, {}).get("summary", {})
        after = policies["online"].get(group, {}).get("summary", {})
        tasks = [t for t in after if t != "mean" and t in before]
        if not tasks:
            continue
        change = {t: after[t]["success_rate"] - before[t]["success_rate"] for t in tasks}
        cells = []
        for t in sorted(tasks, key=lambda t: (-change[t], t)):
            a, b = before[t], after[t]
            cells.append(f"{t} {100 * a['success_rate']:.0f}% -> {100 * b['success_rate']:.0f}% "
                         f"({100 * change[t]:+.0f} points, {b['successes']}/{b['episodes']})")
        mean = 100 * np.mean([change[t] for t in tasks])
        lines.append(f"{group} scenes {results.get('scenes', {}).get(group, '')}: " + "; ".join(cells)
                     + f"; mean {mean:+.1f} points")
    return lines


def write_report(run: Run) -> Path:
    """Write `<run_dir>/report/` from the run directory; returns summary.md's path."""
    d = Path(run.dir)
    out = d / "report"
    out.mkdir(parents=True, exist_ok=True)
    phases: dict[str, Any] = {p: run.done(p) for p in PHASES if run.done(p) is not None}
    results_path = d / "evaluate" / "results.json"
    results = json.loads(results_path.read_text()) if results_path.is_file() else {}
    curve = learning_curve(d)
    episodes = _jsonl(d / "online" / "metrics.jsonl")
    metrics = {"recipe": run.cfg.name, "seed": run.cfg.seed, "env": run.cfg.env, "phases": phases,
               "evaluation": {p: {g: v["summary"] for g, v in per.items()} for p, per in results.get("policies", {}).items()},
               "learning_curve": curve}
    tmp = out / "metrics.json.tmp"
    tmp.write_text(json.dumps(metrics, indent=2, default=str) + "\n")
    tmp.replace(out / "metrics.json")

    figures = {
        "learning_curve": _plot_curve(curve, episodes, out / "learning_curve.png"),
        "success": _plot_success(results, out / "success.png"),
    }
    for name, src in (("affordance_goals", d / "online" / "affordance_goals.png"),
                      ("evaluation_episodes", d / "evaluate" / "episodes.rrd")):
        if src.is_file():
            dst = out / src.name.replace("episodes.rrd", "evaluation_episodes.rrd")
            shutil.copyfile(src, dst)
            figures[name] = dst

    lines = [f"# Run report: recipe `{run.cfg.name}`, seed {run.cfg.seed}, env {run.cfg.env}", ""]
    effect = practice_effect(results)
    if effect:
        lines += ["**What practice changed** (success on expert goal images, offline policy -> "
                  "after practice):", "", *[f"- {line}" for line in effect], ""]
    lines += [f"Run directory: `{d}`; resolved config: `config.yaml`.", "", "## Phases", "",
             "| phase | seconds | artifact |", "|---|---|---|"]
    for p, s in phases.items():
        artifact = s.get("model") or s.get("root") or s.get("results")
        lines.append(f"| {p} | {s.get('seconds', '')} | {f'`{artifact}`' if artifact else '-'} |")
    lines.append("")
    if results:
        lines += ["## Evaluation: success on goal images", "",
                  "Offline = after offline AWAC on the prior data; online = after practice in the new scene.", ""]
        lines += _success_table(results, practised="online" in phases)
    if figures["learning_curve"]:
        lines += ["## Learning curve", "", "![learning curve](learning_curve.png)", ""]
    if figures["success"]:
        lines += ["![success per task](success.png)", ""]
    if "affordance_goals" in figures:
        lines += ["## Affordance goals practised on", "",
                  "A row per practised scene: its first frame, then goals imagined for it (decoded), labelled:", "",
                  "![affordance goals](affordance_goals.png)", ""]
    if "evaluation_episodes" in figures:
        lines += ["## Evaluation episodes", "", "`rerun evaluation_episodes.rrd` replays one episode per task and "
                  "policy (camera, goal image, state, actions).", ""]
    path = out / "summary.md"
    tmp = path.with_name("summary.md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    for line in effect:
        log.info("practice: %s", line)
    return path
