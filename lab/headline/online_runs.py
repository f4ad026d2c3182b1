"""A Markdown table of val-train runs with an online phase: settings, learning curve, before -> after.

    .venv/bin/python lab/headline/online_runs.py runs/on_a runs/on_b ... [--task open_drawer] [--json F] [--paired A B] \
        [--control start-sweep-seed0.json start-sweep-seed1.json ... --control-policy NAME]

Per run directory: the practice settings that differ between runs (from its config.yaml), the
learning-curve points (successes of the practised scenes' first goals, online/curve.jsonl), how
many practice episodes ended within eps of their affordance goal (online/metrics.jsonl), what
practice did with missed goals (online.missed_goals), how far
practice moved the policy's weights (||pi_online - pi_offline|| / ||pi_offline||), and the evaluate
phase's successes of the offline and the online policy on the practised scenes; then the totals.
With `--control`, each run is also set beside a control policy's successes in its seed and scene
(start_sweep.py JSONs, e.g. the offline policy trained on as many updates on the prior alone):
practice minus control per run, its mean, sd and t.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import yaml
from safetensors.torch import load_file


def weight_change(before: Path, after: Path) -> float | None:
    """||pi_after - pi_before|| / ||pi_before|| over the trained policy's weights (the "pi." tensors, not a
    weight average the policy may act with), or None."""
    if not (before.is_file() and after.is_file()):
        return None
    a, b = load_file(before), load_file(after)
    keys = [k for k in a if k.startswith("pi.") and k in b]
    if not keys:
        return None
    num = sum(float((b[k] - a[k]).pow(2).sum()) for k in keys)
    return (num / sum(float(a[k].pow(2).sum()) for k in keys)) ** 0.5


def practice_episodes(run: Path) -> list[dict]:
    path = run / "online" / "metrics.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.is_file() else []
    return [r for r in rows if "latent_goal_reached" in r]


def summarize(run: Path, task: str) -> dict:
    """The practice settings, learning curve and before/after successes of one run directory."""
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    on, off = cfg["online"], cfg["offline"]
    offline_beta = json.loads((Path(off["path"]) / "config.json").read_text())["beta"] if off.get("path") else off["beta"]
    curve = [json.loads(line) for line in (run / "online" / "curve.jsonl").read_text().splitlines() if line.strip()]
    results = json.loads((run / "evaluate" / "results.json").read_text())["policies"]
    log = (run / "run.log").read_text() if (run / "run.log").is_file() else ""
    offline_cfg = json.loads((Path(off["path"]) / "config.json").read_text()) if off.get("path") else {}
    episodes = practice_episodes(run)
    online_done = json.loads((run / "online" / "DONE.json").read_text())
    change = weight_change(Path(off["path"]) / "model.safetensors", run / "online" / "model" / "model.safetensors") \
        if off.get("path") else None
    return {"run": str(run), "seed": cfg["seed"], "scenes": on["scene_seeds"], "offline_path": off.get("path"),
            "beta_online": on.get("beta") or offline_beta, "relabel": [off["keep"], off["future"], off["affordance"]],
            "updates_per_env_step": on["updates_per_env_step"], "online_fraction": on.get("online_fraction", 0.0),
            "policy_lr": on.get("policy_lr") or offline_cfg.get("policy_lr", 3e-4),
            "exploration_scale": on.get("exploration_scale", 1.0), "missed_goals": on.get("missed_goals", "keep"),
            "start_noise": cfg.get("sim", {}).get("start_noise", 0.0),
            "goals_reached": [sum(bool(e["latent_goal_reached"]) for e in episodes), len(episodes)],
            "goals_reached_on_the_way": [sum(bool(e["goal_reached_on_the_way"]) for e in episodes), len(episodes)]
            if all("goal_reached_on_the_way" in e for e in episodes) else None,
            "weight_change": change,
            "adam": "kept" if "optimizer goes on from the offline phase" in log else "fresh",
            "env_steps": online_done["env_steps"], "online_seconds": online_done.get("seconds"),
            "curve": [{"env_steps": p["env_steps"], **p["summary"][task]} for p in curve],
            "offline": results["offline"]["practised"]["summary"][task] if "offline" in results else None,
            "online": results["online"]["practised"]["summary"][task]}


def row(r: dict) -> str:
    points = " / ".join(str(p["successes"]) for p in r["curve"])
    before, after = r["offline"], r["online"]
    return (f"| `{Path(r['run']).name}` | {r['seed']} | {r['scenes']} | {r['beta_online']:g} "
            f"| {'/'.join(f'{x:g}' for x in r['relabel'])} | {r['updates_per_env_step']:g} | {r['adam']} "
            f"| {r['online_fraction']:g} | {r['policy_lr']:g} | {r['exploration_scale']:g} | {r['missed_goals']} "
            f"| {r['start_noise']:g} "
            f"| {r['env_steps']} "
            f"| {r['goals_reached'][0]}/{r['goals_reached'][1]} "
            f"| {'-' if r['weight_change'] is None else format(r['weight_change'], '.3f')} "
            f"| {points} (of {r['curve'][0]['episodes']}) "
            f"| {_count(before)} -> **{_count(after)}** |")


def _count(summary: dict | None) -> str:
    """"12/50" from an evaluation summary; "-" where there is none (online from scratch: no offline policy)."""
    return "-" if summary is None else f"{summary['successes']}/{summary['episodes']}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--task", default="open_drawer")
    ap.add_argument("--json", type=Path, default=None, help="also write every run's figures here")
    ap.add_argument("--paired", nargs=2, type=Path, metavar=("A", "B"), default=None,
                    help="also compare the runs of folder B with the same-named runs of folder A (after practice)")
    ap.add_argument("--control", nargs="+", type=Path, default=None, metavar="JSON",
                    help="start_sweep.py JSONs (one per seed) of a control policy: compare each run's practice with it")
    ap.add_argument("--control-policy", default=None, help="the policy name in those JSONs (default: their only one)")
    args = ap.parse_args()
    unfinished = [run for run in args.runs if not (run / "evaluate" / "results.json").is_file()]
    for run in unfinished:
        print(f"skipped {run}: it has no evaluate/results.json yet", file=sys.stderr)
    rows = [summarize(run, args.task) for run in args.runs if run not in unfinished]
    if args.json:
        args.json.write_text(json.dumps({"task": args.task, "runs": rows}, indent=2) + "\n")
    print("| run | seed | scenes | beta online | keep/future/affordance | updates per env step | Adam | online share "
          "| policy lr | exploration | missed goals | start noise (m) | env steps | practice goals reached | weight change "
          "| learning curve | offline -> online |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(row(r))
    scored = [r for r in rows if r["offline"] is not None]
    if len(scored) > 1:
        before, after = (sum(r[k]["successes"] for r in scored) for k in ("offline", "online"))
        n = sum(r["online"]["episodes"] for r in scored)
        print(f"\nAll {len(scored)} runs: {before}/{n} ({100 * before / n:.0f}%) offline -> "
              f"{after}/{n} ({100 * after / n:.0f}%) online")
        first = [r["curve"][0] for r in scored if r["curve"]]
        rest = [p for r in scored for p in r["curve"][1:]]
        if rest:  # every learning-curve point after the first: less tied to where practice happened to stop
            print(f"Learning curves: {sum(p['successes'] for p in first)}/{sum(p['episodes'] for p in first)} "
                  f"before practice, {sum(p['successes'] for p in rest)}/{sum(p['episodes'] for p in rest)} "
                  f"over the {len(rest)} points during and after it")
    if args.paired:
        print()
        print(paired(*args.paired, [r for r in rows if r["offline"] is not None]))
    if args.control:
        print()
        print(against_control(scored, args.control, args.control_policy))
    return 0


def mean_sd_t(diffs: list[int]) -> tuple[float, float, float]:
    """Mean, sample sd and one-sample t of paired differences (at least 2)."""
    mean, sd = statistics.mean(diffs), statistics.stdev(diffs)
    return mean, sd, (mean / (sd / len(diffs) ** 0.5) if sd > 0 else float("inf") if mean else 0.0)


def control_successes(paths: list[Path], policy: str | None) -> dict[tuple[int, int], tuple[int, int]]:
    """(seed, scene) -> (successes, episodes) of the control policy in start_sweep.py JSONs (each at one
    start noise; the seed from the JSON, or its command's --seed)."""
    out = {}
    for path in paths:
        d = json.loads(path.read_text())
        seed = d.get("seed")
        if seed is None:
            words = d["command"].split()
            seed = int(words[words.index("--seed") + 1]) if "--seed" in words else 0
        names = sorted({r["policy"] for r in d["rows"]})
        name = policy or (names[0] if len(names) == 1 else None)
        if name not in names:
            raise SystemExit(f"{path}: policies {names}; name one with --control-policy")
        for r in d["rows"]:
            if r["policy"] == name:
                [successes] = r["successes"].values()
                out[int(seed), int(r["scene"])] = (successes, r["episodes"])
    return out


def against_control(rows: list[dict], paths: list[Path], policy: str | None) -> str:
    """Per run: offline, control and practice successes in its seed and scene; practice minus control."""
    control = control_successes(paths, policy)
    lines = ["| run | seed | scene | offline | control | after practice | practice - control |", "|---|---|---|---|---|---|---|"]
    diffs, totals = [], [0, 0, 0, 0]
    for r in rows:
        key = (int(r["seed"]), int(r["scenes"][0]))
        if len(r["scenes"]) != 1 or key not in control:
            lines.append(f"| `{Path(r['run']).name}` | {key[0]} | {r['scenes']} | {_count(r['offline'])} | - | "
                         f"{_count(r['online'])} | no control |")
            continue
        c, n = control[key]
        d = r["online"]["successes"] - c
        diffs.append(d)
        for i, v in enumerate((r["offline"]["successes"], c, r["online"]["successes"], n)):
            totals[i] += v
        lines.append(f"| `{Path(r['run']).name}` | {key[0]} | {key[1]} | {_count(r['offline'])} | {c}/{n} | "
                     f"{_count(r['online'])} | {d:+d} |")
    if len(diffs) > 1:
        mean, sd, t = mean_sd_t(diffs)
        lines += [f"| **all {len(diffs)} with a control** | | | {totals[0]}/{totals[3]} | {totals[1]}/{totals[3]} | "
                  f"{totals[2]}/{totals[3]} | {sum(diffs):+d} |", "",
                  f"Practice minus control: mean {mean:+.1f} successes per run, sd {sd:.1f}, t = {t:.2f} over {len(diffs)} runs."]
    return "\n".join(lines)


def paired(a: Path, b: Path, rows: list[dict]) -> str:
    """Successes after practice of B's runs minus those of A's same-named runs: each pair, mean, sd and t."""
    a_dir, b_dir = a.resolve(), b.resolve()
    after = {(Path(r["run"]).parent.resolve(), Path(r["run"]).name): r["online"] for r in rows}
    names = sorted(n for d, n in after if d == a_dir and (b_dir, n) in after)
    if len(names) < 2:
        return f"--paired: fewer than 2 run names are in both {a} and {b} among the runs given"
    diffs = [after[b_dir, n]["successes"] - after[a_dir, n]["successes"] for n in names]
    mean, sd, t = mean_sd_t(diffs)
    lines = [f"Paired, after practice, {b} minus {a} ({len(names)} runs):", "",
             f"| run | {a.name} | {b.name} | difference |", "|---|---|---|---|"]
    for n, d in zip(names, diffs):
        lines.append(f"| `{n}` | {_count(after[a_dir, n])} | {_count(after[b_dir, n])} | {d:+d} |")
    lines += ["", f"Mean difference {mean:+.1f} successes per run, sd {sd:.1f}, t = {t:.2f} over {len(names)} pairs."]
    return "\n".join(lines)

if __name__ == "__main__":
    raise SystemExit(main())
