"""val-record timing: does the scripted teleop keep the requested rate, and what does writing cost?

    .venv/bin/python benchmarks/bench_record.py [--seconds 12] [--episodes 2] [--policy play] [--runs 5:off,30:off,30:save] [--out FILE.json]

Records --episodes episodes of --seconds each with the scripted teleoperator in the simulator,
at 5 Hz and at 30 Hz (live view off), and once more at 30 Hz with the live view saved to an
.rrd (the headless default), through the same `record()` that val-record calls; then the same
three with realtime=true (SCHED_FIFO; needs root or CAP_SYS_NICE, else they run at normal
priority and say so in the log). Per run:
  - achieved rate and tick-interval jitter (std and max deviation of the intervals between tick
    starts, in % of the control period; targets: rate within 1%, std jitter <= 5%);
  - per-frame dataset write cost inside the loop (frame assembly + buffering), and separately the
    rerun logging of the live view, in ms and in % of the control period (target < 10% at 30 Hz);
  - the work of a whole tick (robot step + teleop + write) in % of the period;
  - the commit of each finished episode (PNG encoding, stats, atomic parquet writes), which runs
    between episodes, not in the control loop: total and per frame.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")


def run(fps: int, seconds: float, episodes: int, policy: str, view: str, work: Path, realtime: bool = False) -> dict:
    from val_lerobot.record import RecordConfig, record
    from val_lerobot.record.config import DatasetOptions, RobotChoice, TeleopChoice, ViewOptions

    root = work / f"ds_{fps}hz_{view}{'_rt' if realtime else ''}"
    cfg = RecordConfig(
        robot=RobotChoice("val_sim_sawyer"),
        teleop=TeleopChoice("val_scripted"),
        dataset=DatasetOptions(root=root, num_episodes=episodes, fps=fps, episode_time_s=seconds),
        view=ViewOptions(mode=view, path=work / f"{root.name}.rrd"),
        progress=False,
        keys=False,
        realtime=realtime,
    )
    summary = record(cfg, {}, {"policy": policy})
    per_ep = summary.timing
    frames = [t["ticks"] for t in per_ep]

    def mean(key):
        return statistics.fmean(t[key] for t in per_ep)

    return {
        "fps_target": fps,
        "view": view,
        "realtime": realtime,
        "episodes": len(per_ep),
        "ticks_per_episode": frames,
        "fps_achieved": mean("fps_achieved"),
        "jitter_std_pct": max(t["jitter_std_pct"] for t in per_ep),
        "jitter_max_pct": max(t["jitter_max_pct"] for t in per_ep),
        "missed_ticks": sum(t["missed"] for t in per_ep),
        "write_mean_ms": mean("write_mean_ms"),
        "write_mean_pct": mean("write_mean_pct"),
        "view_mean_ms": mean("view_mean_ms"),
        "view_mean_pct": mean("view_mean_pct"),
        "work_mean_pct": mean("work_mean_pct"),
        "commit_s_per_episode": statistics.fmean(summary.commit_s),
        "commit_ms_per_frame": 1e3 * sum(summary.commit_s) / sum(frames),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=12.0, help="episode length in seconds")
    ap.add_argument("--episodes", type=int, default=2, help="episodes per run")
    ap.add_argument("--policy", default="play", help="scripted policy: play, random or a task name")
    ap.add_argument(
        "--runs",
        default="5:off,30:off,30:save,5:off:rt,30:off:rt,30:save:rt",
        help="comma-separated rate:view[:rt] runs (view off|save; rt = realtime=true, SCHED_FIFO)",
    )
    ap.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = ap.parse_args()

    work = Path(tempfile.mkdtemp(prefix="bench_record_"))
    try:
        results = []
        for spec in args.runs.split(","):
            rate, view, *rt = spec.split(":")
            results.append(run(int(rate), args.seconds, args.episodes, args.policy, view, work, realtime=rt == ["rt"]))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    report = {
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "loadavg": os.getloadavg()},
        "when": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "runs": results,
    }
    print("| rate | view | priority | achieved Hz | jitter std / max (% of period) | missed | write/frame ms (% period) | live view/frame ms (% period) | tick work % | commit ms/frame |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        print(
            f"| {r['fps_target']} Hz | {r['view']} | {'SCHED_FIFO' if r['realtime'] else 'normal'} | {r['fps_achieved']:.3f} | {r['jitter_std_pct']:.2f} / {r['jitter_max_pct']:.1f} "
            f"| {r['missed_ticks']} | {r['write_mean_ms']:.3f} ({r['write_mean_pct']:.2f}%) "
            f"| {r['view_mean_ms']:.3f} ({r['view_mean_pct']:.2f}%) | {r['work_mean_pct']:.1f} "
            f"| {r['commit_ms_per_frame']:.2f} |"
        )
    print(f"load average during the run: {report['machine']['loadavg']}")
    if args.out:
        args.out.write_text(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
