"""Regenerate the headline section of docs/headline.md and its plots from outputs/headline.json.

    .venv/bin/python benchmarks/headline/report.py outputs/headline.json [--doc docs/headline.md]

The section sits between the markers `<!-- headline:begin -->` and `<!-- headline:end -->` (added
at the end of the file when missing); plots go to docs/figures/headline_curves.png.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "headline.md"
FIG = ROOT / "docs" / "figures" / "headline_curves.png"
BEGIN, END = "<!-- headline:begin -->", "<!-- headline:end -->"
LABELS = {"val": "VAL", "ccrig": "CCRIG", "scratch": "online from scratch"}


def rate(summary) -> float | None:
    return None if not summary else 100.0 * summary["success_rate"]


def mean_sd(values: list[float]) -> str:
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    return f"{np.mean(v):.1f}" + (f" ± {np.std(v):.1f}" if len(v) > 1 else "")


def table(res: dict) -> tuple[list[str], dict]:
    tasks = list(res["scenes"])
    runs = res["runs"]
    lines = ["| task (held-out scene) | offline-only (VAL offline) | VAL online | CCRIG offline -> online | "
             "scratch online |", "|---|---|---|---|---|"]
    agg: dict = {}
    for task in tasks:
        def of(method, phase):
            return [rate(r.get(phase)) for r in runs if r["method"] == method and r["task"] == task]

        a = {"val_off": of("val", "offline"), "val_on": of("val", "online"), "cc_off": of("ccrig", "offline"),
             "cc_on": of("ccrig", "online"), "sc_on": of("scratch", "online")}
        agg[task] = {k: (float(np.mean([x for x in v if x is not None])) if any(x is not None for x in v) else None)
                     for k, v in a.items()}
        lines.append(f"| {task} ({res['scenes'][task]}) | {mean_sd(a['val_off'])} | {mean_sd(a['val_on'])} | "
                     f"{mean_sd(a['cc_off'])} -> {mean_sd(a['cc_on'])} | {mean_sd(a['sc_on'])} |")
    return lines, agg


def targets(agg: dict) -> list[str]:
    gain = [v["val_on"] - v["val_off"] for v in agg.values() if v["val_on"] is not None and v["val_off"] is not None]
    mean_gain = float(np.mean(gain)) if gain else float("nan")
    beats = {t: (v["val_on"] or 0) > max(v["cc_on"] or 0, v["sc_on"] or 0) for t, v in agg.items()}
    drawer = agg.get("open_drawer", {}).get("val_on")
    return [
        "| target | measured | met |", "|---|---|---|",
        f"| VAL online >= offline + 25 points, mean over tasks | {mean_gain:+.1f} points | {'yes' if mean_gain >= 25 else 'no'} |",
        f"| VAL beats CCRIG and scratch on every task | {', '.join(f'{t}: {b}' for t, b in beats.items())} | "
        f"{'yes' if all(beats.values()) else 'no'} |",
        f"| drawer opening >= 90% after online | {'-' if drawer is None else f'{drawer:.1f}%'} | "
        f"{'yes' if drawer is not None and drawer >= 90 else 'no'} |",
    ]


def plot(res: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(res["scenes"])
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.5 * len(tasks), 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        for method in LABELS:
            curves = [r["curve"] for r in res["runs"] if r["method"] == method and r["task"] == task and r["curve"]]
            if not curves:
                continue
            # The k-th point of every seed's curve, at the seeds' mean step count: episodes that end at the
            # agent's own stop put each seed's points at slightly different env steps.
            n = max(len(c) for c in curves)
            steps = [np.mean([c[k]["env_steps"] for c in curves if k < len(c)]) for k in range(n)]
            ys = [[100 * c[k]["summary"].get(task, {}).get("success_rate", np.nan) if k < len(c) else np.nan
                   for k in range(n)] for c in curves]
            ax.plot(steps, np.nanmean(np.array(ys, dtype=float), axis=0), marker="o", label=LABELS[method])
        ax.set(title=task, xlabel="online env steps", ylabel="success (%)", ylim=(-5, 105))
        ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def eps_text(res: dict) -> str:
    """The reward eps: fixed per latent (older runs) or calibrated, with the values each method got."""
    a = res["args"]
    if "epsilon" in a:
        return f"eps {a['epsilon']} (VQ-VAE) / {a['ccrig_epsilon']} (CVAE)"
    got = {}
    for r in res["runs"]:
        if r.get("epsilon") is not None:
            got.setdefault("CVAE" if r["method"] == "ccrig" else "VQ-VAE", set()).add(round(r["epsilon"], 3))
    values = "; ".join(f"{k} {', '.join(map(str, sorted(v)))}" for k, v in sorted(got.items()))
    return f"eps = {a['epsilon_scale']} x the median latent step between consecutive prior frames ({values})"


def compute_text(res: dict) -> list[str]:
    """Where the time goes: each phase's wall time summed over the table's runs (one thread each)."""
    c = res.get("compute_seconds")
    if not c:
        return []
    return [f"Compute profile, phase wall times summed over all runs (one torch thread each, min): "
            f"{', '.join(f'{k} {v / 60:.1f}' for k, v in c.items() if v >= 30)}; "
            f"total {sum(c.values()) / 60:.0f}.", ""]


def distance_text(res: dict) -> list[str]:
    """How far the evaluation goals are from the scene's first frame, in eps units (1 = reached at t=0)."""
    d = res.get("goal_distance")
    if not d:
        return []
    parts = [f"{m.upper()} {t} {v['mean_over_eps']:.2f} (min {v['min'] / v['eps']:.2f})"
             for m, per in d.items() for t, v in per.items()]
    return ["Distance of the goal images from the scene's first frame, mean ||z_g - z_0|| / eps over the "
            f"evaluation goals (<= 1 means the goal is \"reached\" by doing nothing): {'; '.join(parts)}.", ""]


def partial_text(res: dict) -> list[str]:
    """A table gathered before every run had finished says so, and which runs it lacks."""
    missing = res.get("missing")
    if not missing:
        return []
    return [f"**Partial table: {len(res['runs'])} of {len(res['runs']) + len(missing)} runs had finished** when this "
            f"was gathered (`--gather-only`); the cells below average the finished seeds only. Missing: "
            f"{', '.join(f'`{m}`' for m in missing)}.", ""]


def learner_text(a: dict) -> str:
    """The learner's settings that differ from the paper's (older JSONs lack the keys: the paper's)."""
    beta = float(a.get("offline_beta", 0.3))
    parts = [f"offline temperature beta {beta:g}" + (" (goal-conditioned behaviour cloning; paper 0.3)" if beta >= 1e5 else "")]
    if a.get("no_critic") == "True":
        parts.append("no critics (offline.policy.critic=false: the policy loss alone, -log pi, as beta -> inf)")
    elif beta >= 1e5:
        parts.append("twin critics trained beside the cloned policy (their weights, exp(A/beta), are ~1 at this beta)")
    if a.get("online_beta") not in (None, "None"):
        parts.append(f"practice temperature beta {float(a['online_beta']):g} (AWAC's advantage weights from those critics)")
    if float(a.get("online_fraction", 0)):
        parts.append(f"{float(a['online_fraction']):g} of each practice batch from the online episodes (paper: uniform)")
    if float(a.get("exploration_scale", 1)) != 1:
        parts.append(f"practice actions mu + {float(a['exploration_scale']):g} x sigma x noise (paper: samples of pi)")
    if a.get("relabel") not in (None, "None"):
        parts.append(f"relabelled goals keep/future/affordance {a['relabel'].replace(',', '/')} (paper 0.2/0.4/0.4)")
    if float(a.get("updates_per_env_step", 1)) != 1:
        parts.append(f"{float(a['updates_per_env_step']):g} practice updates per env step (paper: 1)")
    if float(a.get("start_noise", 0)):
        parts.append(f"each episode's hand starts within +-{float(a['start_noise']):g} m of home (sim.start_noise)")
    if a.get("missed_goals", "keep") != "keep":
        parts.append(f"practice episodes that missed their goal stored by online.missed_goals={a['missed_goals']} "
                     "(paper: with the goal)")
    if float(a.get("policy_avg_tau", 0)):
        parts.append(f"acting with the policy's weight average, rate {a['policy_avg_tau']}")
    return "; ".join(parts)


def models_text(res: dict) -> str:
    """What the shared models are (recorded since 2026-12-17; older JSONs: the script's defaults)."""
    m = res.get("models")
    if not m:
        return ""
    steps = ", ".join(f"{name} {m[key]['steps']:,} updates{arch_text(m[key])}{data_text(m[key])}" for key, name in
                      (("vqvae", "VQ-VAE"), ("pixelcnn", "PixelCNN"), ("cvae", "CVAE")) if key in m)
    return f"prior {m['prior']['episodes']:,} play trajectories ({m['prior']['frames']:,} frames); {steps}; "


def data_text(model: dict) -> str:
    """Where a shared model was trained on other data than the policies' prior (recorded since 2026-12-18)."""
    n = model.get("trained_on_episodes")
    return f" (trained on {n:,} play trajectories)" if n else ""


def arch_text(model: dict) -> str:
    """A PixelCNN's size when the JSON records it (since 2026-12-18; older: the paper's 144 x 15, global)."""
    if "channels" not in model:
        return ""
    return (f" ({model['channels']} channels x {model['num_layers']} layers, {model['conditioning']} conditioning, "
            f"batch {model['batch_size']})")


def stop_text(res: dict) -> str:
    """How evaluation episodes end: after episode_steps (the paper's), or at the agent's own stop."""
    a = res["args"]
    stop = float(res.get("reevaluated", {}).get("stop_at_goal", a.get("stop_at_goal", 0)))
    practice = float(a.get("practice_stop_at_goal", 0))
    text = (f"; the agent ends an episode itself at its first frame within {stop:g} x eps of the goal image's latent, "
            "and the predicate judges the state there" if stop else "")
    if "reevaluated" in res:
        text += (f" (the policies of `{res['reevaluated']['from']}` scored again by "
                 "benchmarks/headline/reevaluate.py; no learning curves)")
    if practice:
        text += f"; practice episodes end within {practice:g} x eps of their goal"
    return text


def goal_text(a: dict) -> str:
    return {"home": "the hand returned home", "at_object": "the hand left at the object"}.get(
        a.get("goal_frame", "home"), a.get("goal_frame", ""))


STAGE_SPANS = ", each from its first run's start to its last run's end; they overlap, as each run starts once what it needs is done"
"""How stage times read since run.py schedules runs by what they need (JSONs with an "online" stage)."""


def main() -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json", type=Path)
    ap.add_argument("--doc", type=Path, default=DOC, help="the Markdown file whose headline section is regenerated")
    args = ap.parse_args()
    res = json.loads(args.json.read_text())
    doc, fig = args.doc, args.doc.parent / "figures" / FIG.name
    lines, agg = table(res)
    plot(res, fig)
    a = res["args"]
    section = [
        BEGIN, "## Headline benchmark (generated by benchmarks/headline/report.py from the JSON; do not edit)", "",
        f"Commit `{res['commit'][:10]}`, wall time of the invocation that wrote the JSON {res['total_seconds'] / 60:.0f} min on {res['machine']['cpus']} CPU cores"
        + (f" (stages, min{STAGE_SPANS if 'online' in res['stage_seconds'] else ''}: "
           f"{', '.join(f'{k} {v / 60:.0f}' for k, v in res['stage_seconds'].items())})."
           if res["stage_seconds"] else " (it ran no stage: --gather-only)."), "",
        *partial_text(res),
        *compute_text(res),
        "```bash", res["command"], "```", "",
        f"Seeds {a['seeds']}; {models_text(res)}offline AWAC {a['offline_steps']} updates (paper 25,000); online "
        f"{a['online_steps']} env steps per run (paper up to 150k); batch {a['batch_size']}; {learner_text(a)}; "
        f"{eps_text(res)}; "
        f"evaluation {a['eval_episodes']} episodes per task on expert goal images ({goal_text(a)}) in the practised held-out scene, "
        f"success from the simulator's predicates{stop_text(res)}. Success in %, mean ± std over seeds:", "",
        *lines, "", *targets(agg), "", *distance_text(res),
        "![learning curves](figures/headline_curves.png)", "", END,
    ]
    text = doc.read_text() if doc.is_file() else ""
    if BEGIN in text and END in text:
        text = text[: text.index(BEGIN)] + "\n".join(section) + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + "\n".join(section) + "\n"
    doc.write_text(text)
    print("\n".join(lines + [""] + targets(agg)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
