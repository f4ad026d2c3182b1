"""Regenerate the result section of docs/headline.md and its plots from the headline table's JSON.

    .venv/bin/python benchmarks/headline/report.py outputs/headline.json [--doc docs/headline.md]

The section sits between the markers `<!-- headline:begin -->` and `<!-- headline:end -->` (added at
the end of the file when missing); the learning curves go to figures/headline_curves.png beside it.
Units are (scene, seed): every cell is a mean over units of the success rate over that unit's
episodes, and every interval a paired bootstrap over units (val_lerobot/eval/protocol.py).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from val_lerobot.eval.protocol import paired_bootstrap

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "headline.md"
BEGIN, END = "<!-- headline:begin -->", "<!-- headline:end -->"
COLUMNS = {
    "offline": "VAL offline (offline_only)",
    "val": "VAL after practice (offline_then_online)",
    "prior_only": "prior-only control (prior_only)",
    "ccrig_offline": "CCRIG offline",
    "ccrig": "CCRIG after practice (ccrig)",
    "scratch": "from scratch (online_scratch)",
    "paper_offline": "paper settings, offline (paper)",
}
"""Arm of a row in the JSON -> its column (and the recipe behind it)."""
CURVES = {"val": "VAL", "prior_only": "prior-only control", "ccrig": "CCRIG", "scratch": "from scratch",
          "val_long": "VAL, one longer run"}


def units(rows: list[dict], arm: str, task: str | None, metric: str) -> dict[tuple[int, int], float]:
    """(scene, seed) -> success of `arm` on `task` (or the mean over the tasks, None) in that unit."""
    out: dict[tuple[int, int], list[float]] = {}
    for r in rows:
        if r["arm"] == arm and (task is None or r["task"] == task) and r.get(metric) is not None:
            out.setdefault((r["scene"], r["seed"]), []).append(r[metric])
    return {u: float(np.mean(v)) for u, v in out.items()}


def cell(rows, arm, task, metric) -> str:
    v = list(units(rows, arm, task, metric).values())
    return "-" if not v else f"{100 * np.mean(v):.1f}"


def success_table(res: dict, metric: str) -> list[str]:
    rows, arms = res["rows"], [a for a in COLUMNS if any(r["arm"] == a for r in res["rows"])]
    lines = ["| task | " + " | ".join(COLUMNS[a] for a in arms) + " |", "|---" * (len(arms) + 1) + "|"]
    for task in [*res["tasks"], None]:
        lines.append(f"| {task or '**mean over tasks**'} | " + " | ".join(cell(rows, a, task, metric) for a in arms) + " |")
    return lines


def per_scene_table(res: dict) -> list[str]:
    """VAL before -> after practice in each scene (mean over seeds), at the horizon: where practice moved."""
    rows = res["rows"]
    lines = ["| scene | " + " | ".join(res["tasks"]) + " |", "|---" * (len(res["tasks"]) + 1) + "|"]
    for scene in res["scenes"]:
        cells = []
        for task in res["tasks"]:
            def of(arm):
                v = [x for (s, _), x in units(rows, arm, task, "horizon").items() if s == scene]
                return f"{100 * np.mean(v):.0f}" if v else "-"
            cells.append(f"{of('offline')} -> {of('val')}")
        lines.append(f"| {scene} | " + " | ".join(cells) + " |")
    return lines


def paired(rows, a: str, b: str, task: str | None = None, metric: str = "horizon") -> dict | None:
    ua, ub = units(rows, a, task, metric), units(rows, b, task, metric)
    common = sorted(set(ua) & set(ub))
    if not common:
        return None
    return paired_bootstrap([ua[u] for u in common], [ub[u] for u in common])


def interval(p: dict | None) -> str:
    if p is None:
        return "-"
    return f"{100 * p['mean']:+.1f} points [{100 * p['low']:+.1f}, {100 * p['high']:+.1f}] over {p['units']} units"


def from_nothing(res: dict) -> str:
    """The table's wall time from nothing, or "not measured" (0: its shared models came from earlier runs)."""
    hours = res.get("from_nothing_seconds", 0) / 3600
    return f"{hours:.2f} h" if hours else "not measured"


def targets(res: dict) -> list[str]:
    rows, tasks = res["rows"], res["tasks"]
    gain, control = paired(rows, "val", "offline"), paired(rows, "val", "prior_only")

    def mean_of(arm, task):
        v = list(units(rows, arm, task, "horizon").values())
        return round(float(np.mean(v)), 9) if v else None  # 0.6 and 0.7 average to 65%, not just under it

    ran = {r["arm"] for r in rows}
    baselines = [a for a in ("ccrig", "scratch") if a in ran]
    not_run = [a for a in ("ccrig", "scratch") if a not in ran]
    beats = {}
    for t in tasks:
        val, others = mean_of("val", t), [mean_of(a, t) for a in baselines]
        beats[t] = None if val is None or not others or None in others else val > max(others)
    # Met: no where VAL loses to a baseline that ran; unknown ("-") where one did not run.
    beats_met = False if False in beats.values() else (None if not_run or None in beats.values() else True)
    partly = f" (against {' and '.join(baselines)} only: {' and '.join(not_run)} not run)" if not_run and baselines else ""
    drawer, lift = mean_of("val", "open_drawer"), mean_of("val", "lift_object")
    hours = res.get("from_nothing_seconds", 0) / 3600

    def yes(ok) -> str:
        return "-" if ok is None else ("yes" if ok else "no")

    def pct(x) -> str:
        return "-" if x is None else f"{100 * x:.1f}%"

    return [
        "| target | measured (paired bootstrap, 95%) | met |", "|---|---|---|",
        f"| VAL after practice >= offline + 25 points, interval above 0 | {interval(gain)} | "
        f"{yes(None if gain is None else gain['mean'] >= 0.25 and gain['low'] > 0)} |",
        f"| VAL after practice > prior-only control, interval above 0 | {interval(control)} | "
        f"{yes(None if control is None else control['low'] > 0)} |",
        f"| VAL beats CCRIG and scratch after practice on every task | "
        f"{', '.join(f'{t}: {yes(b)}' for t, b in beats.items())}"
        f"{partly} | "
        f"{yes(beats_met)} |",
        f"| open_drawer >= 90% after practice | {pct(drawer)} | {yes(None if drawer is None else drawer >= 0.9)} |",
        f"| lift_object >= 65% after practice | {pct(lift)} | {yes(None if lift is None else lift >= 0.65)} |",
        f"| the table from nothing <= 3 h on 2 cores | {from_nothing(res)} | "
        f"{yes(hours <= 3 if hours else None)} |",
    ]


def plot(res: dict, path: Path) -> None:
    """Success at the horizon on the practised scene's goals as practice goes on, per task (mean over units)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = res["tasks"]
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.5 * len(tasks), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        for arm, label in CURVES.items():
            curves = {(r["scene"], r["seed"]): r["curve"] for r in res["rows"]
                      if r["arm"] == arm and r["task"] == task and r.get("curve")}
            if not curves:
                continue
            n = min(len(c) for c in curves.values())
            steps = [np.mean([c[k]["env_steps"] for c in curves.values()]) for k in range(n)]
            ys = [np.mean([c[k]["summary"].get(task, {}).get("success_rate", np.nan) for c in curves.values()]) * 100
                  for k in range(n)]
            ax.plot(steps, ys, marker="o", label=f"{label} ({len(curves)} runs)")
        ax.set(title=task, xlabel="online env steps", ylabel="success at the horizon (%)", ylim=(-5, 105))
        ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def long_run_lines(res: dict) -> list[str]:
    """The longer practice run (arm val_long), if the table has one: offline -> each curve point -> its end."""
    rows = [r for r in res["rows"] if r["arm"] == "val_long"]
    if not rows:
        return []
    scene, seed = rows[0]["scene"], rows[0]["seed"]
    offline = {r["task"]: r["horizon"] for r in res["rows"] if r["arm"] == "offline" and r["scene"] == scene
               and r["seed"] == seed}
    curve = rows[0].get("curve") or []
    steps = [p["env_steps"] for p in curve]
    head = "| task | offline | " + " | ".join(f"{n:,} steps (curve)" for n in steps) + " | after practice |"
    n = res["settings"].get("curve_episodes")
    lines = [f"**One longer practice run** (VAL, scene {scene}, seed {seed}, {max(steps, default=0):,} env steps; success "
             f"at the horizon, %; the curve's points on {n or 'its'} goals per task, offline and after practice on the "
             f"evaluation's {res['settings']['episodes_per_task']}):", "", head, "|" + "---|" * (len(steps) + 3)]
    for r in rows:
        pts = [p["summary"].get(r["task"], {}).get("success_rate") for p in curve]
        cells = [f"{100 * x:.0f}" if x is not None else "-" for x in pts]
        off = offline.get(r["task"])
        lines.append(f"| {r['task']} | {100 * off:.0f} | " if off is not None else f"| {r['task']} | - | ")
        lines[-1] += " | ".join(cells) + f" | {100 * r['horizon']:.0f} |"
    return lines + [""]


def section(res: dict, figure: str) -> list[str]:
    s = res["settings"]
    partial = ([f"**Partial table**: {len(res['missing'])} runs had not finished when it was gathered "
                f"({', '.join(f'`{m}`' for m in res['missing'])}); the cells average the finished units only.", ""]
               if res.get("missing") else [])
    compute = res.get("compute_seconds", {})
    profile = ", ".join(f"{k} {v / 60:.0f}" for k, v in compute.items() if v >= 30)
    return [
        BEGIN, "## Result (generated by benchmarks/headline/report.py from the table's JSON; do not edit)", "",
        f"Commit `{res['commit'][:10]}`; from nothing to the last run {from_nothing(res)} "
        f"on {res['machine']['cpus']} CPU cores; one-thread minutes per phase, summed over runs: {profile} "
        f"(total {sum(compute.values()) / 60:.0f}).", "",
        "```bash", res["command"], "```", "",
        *partial,
        f"Scenes {', '.join(map(str, res['scenes']))} (the protocol's rule); seeds {', '.join(map(str, res['seeds']))}; "
        f"{s['episodes_per_task']} episodes per task, scene and policy, on goal images of expert rollouts with "
        f"action noise {s['goal_noise']:g}; prior {s['prior_episodes']:,} play trajectories; offline {s['offline_steps']:,} "
        f"updates; practice {s['online_env_steps']:,} env steps per run at {s['updates_per_env_step']:g} update per step "
        f"(the paper: up to 150k); hands start within {s['start_noise']:g} m of home. "
        "Success in %, mean over units (scene x seed).", "",
        f"**At the horizon ({s['episode_steps']} steps; the paper's metric):**", "", *success_table(res, "horizon"), "",
        f"**At the agent's own stop** (its first frame within {s['stop_at_goal']:g} x eps of the goal's latent; the "
        "horizon's state where it never stops):", "", *success_table(res, "at_stop"), "",
        "**VAL per scene, offline -> after practice, at the horizon** (mean over seeds):", "", *per_scene_table(res), "",
        *targets(res), "",
        *long_run_lines(res),
        f"![learning curves]({figure})", "", END,
    ]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json", type=Path)
    ap.add_argument("--doc", type=Path, default=DOC, help="the Markdown file whose result section is regenerated")
    args = ap.parse_args()
    res = json.loads(args.json.read_text())
    fig = args.doc.parent / "figures" / "headline_curves.png"
    plot(res, fig)
    lines = section(res, f"figures/{fig.name}")
    text = args.doc.read_text() if args.doc.is_file() else ""
    if BEGIN in text and END in text:
        text = text[: text.index(BEGIN)] + "\n".join(lines) + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + "\n".join(lines) + "\n"
    args.doc.write_text(text)
    print("\n".join(success_table(res, "horizon") + [""] + targets(res)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
