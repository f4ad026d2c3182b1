"""Speed of the simulated scene on one core: control steps/s with rendering, physics, rendering.

    .venv/bin/python benchmarks/bench_sim.py [--steps 200] [--rounds 7] [--scenes 3] [--image-size 48] [--cpu N] [--out FILE.json]

For each of --scenes training scenes (seeds 0, 1, ...) it measures, over rounds of --steps control
steps of random actions:
  - env:     `env.step(action)` with a rendered 48x48 image (the hot path of data collection
             and online RL), in control steps/s;
  - physics: the same number of control steps of bare physics on the same model
             (`mujoco.mj_step(model, data, nstep=SUBSTEPS)` with the mocap target moved by the
             same actions), in steps/s;
  - render:  rendering the camera of the same scene, in frames/s;
  - overhead ratio = env step time / (physics time + render time), i.e. what the env adds on
    top of MuJoCo (Python bookkeeping, observation assembly). Target <= 1.25;
  - a bare loop of the same physics with one render per control step and no env code: the
    floor for any env (alternating MuJoCo and the software rasterizer in one thread costs more
    than the sum of the two measured apart), and the env's time relative to it.
Also the time of `reset` into a new scene (model compile + renderer switch).

One core: the process is pinned to one CPU (--cpu, default the first allowed one), and the
software rasterizer (Mesa llvmpipe) and BLAS run single-threaded. Torch is not imported.
The three are measured in interleaved rounds (env, physics, render, env, ...); each figure is
that of the best round (least disturbed by other processes on a shared machine), and the
median round is reported as well. Per-scene figures, then the median over scenes.
"""

from __future__ import annotations

import os

# Single-threaded everything, before mujoco / numpy load their libraries.
os.environ.setdefault("LP_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402


def _median_rate(fn, n: int, repeats: int = 3) -> float:
    """Median over repeats of n / seconds(fn())."""
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        rates.append(n / (time.perf_counter() - t0))
    return statistics.median(rates)


def bench_scene(seed: int, steps: int, image_size: int, rounds: int) -> dict:
    import mujoco

    from val_lerobot.sim.env import MOCAP_INCREMENTS, SawyerAffordanceEnv
    from val_lerobot.sim.scene import SUBSTEPS

    env = SawyerAffordanceEnv(scene_seed=seed, image_size=image_size)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, 4)).astype(np.float32)
    try:

        def run_env():
            env.reset()
            for a in actions:
                env.step(a)

        run_env()
        final_qpos = env.data.qpos.copy()

        # Physics alone, on exactly the same work: the env is deterministic, so replaying the
        # mocap targets and controls it set, chunk by chunk, reproduces its physics step for step.
        m, d = env.model, env.data
        chunk = SUBSTEPS // MOCAP_INCREMENTS
        env.reset()
        script = []
        real_step = mujoco.mj_step

        def recording_step(model, data, nstep=1):
            script.append((data.mocap_pos[0].copy(), data.ctrl.copy()))
            real_step(model, data, nstep=nstep)

        mujoco.mj_step = recording_step
        try:
            for a in actions:
                env.step(a)
        finally:
            mujoco.mj_step = real_step

        def run_physics():
            env.reset()
            for mocap, ctrl in script:
                d.mocap_pos[0] = mocap
                d.ctrl[:] = ctrl
                mujoco.mj_step(m, d, nstep=chunk)

        run_physics()
        # The replay must have reproduced the env's trajectory (same final state).
        assert np.array_equal(d.qpos, final_qpos), "physics replay diverged from the env"

        renderer = env._renderer

        def run_render():
            for _ in range(steps):
                renderer.render(d)

        def run_physics_then_render():
            # The floor for any env: the same physics and one render per control step, no env code.
            env.reset()
            for k, (mocap, ctrl) in enumerate(script):
                d.mocap_pos[0] = mocap
                d.ctrl[:] = ctrl
                mujoco.mj_step(m, d, nstep=chunk)
                if k % MOCAP_INCREMENTS == MOCAP_INCREMENTS - 1:
                    renderer.render(d)

        # Interleaved rounds, so that load from other processes hits all three alike; the best
        # round of each is the least disturbed one (the median is reported too).
        times: dict[str, list[float]] = {"env": [], "physics": [], "render": [], "both": []}
        for _ in range(rounds):
            for name, fn in (
                ("env", run_env),
                ("physics", run_physics),
                ("render", run_render),
                ("both", run_physics_then_render),
            ):
                t0 = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - t0)
        best = {k: steps / min(v) for k, v in times.items()}
        median = {k: steps / statistics.median(v) for k, v in times.items()}

        def new_scenes():
            for k in range(10):
                env.reset(options={"scene_seed": 10_000 + 10 * seed + k})

        reset_rate = _median_rate(new_scenes, 10, repeats=1)
    finally:
        env.close()
    def figures(rate):
        overhead = (1 / rate["env"]) / (1 / rate["physics"] + 1 / rate["render"])
        return {
            "env_steps_per_s": round(rate["env"], 1),
            "physics_steps_per_s": round(rate["physics"], 1),
            "render_frames_per_s": round(rate["render"], 1),
            "overhead_ratio": round(overhead, 3),
            "physics_then_render_steps_per_s": round(rate["both"], 1),
            "env_over_physics_then_render": round(rate["both"] / rate["env"], 3),
        }

    return {
        "scene_seed": seed,
        **figures(best),
        "median_round": figures(median),
        "new_scene_reset_ms": round(1000 / reset_rate, 1),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200, help="control steps per round")
    ap.add_argument("--rounds", type=int, default=7, help="interleaved rounds per scene (best one counts)")
    ap.add_argument("--scenes", type=int, default=3, help="number of scenes (seeds 0..N-1)")
    ap.add_argument("--image-size", type=int, default=48, help="camera image size (pixels)")
    ap.add_argument("--cpu", type=int, default=None, help="CPU to pin to (default: first allowed)")
    ap.add_argument("--out", type=Path, default=None, help="also write the figures as JSON here")
    args = ap.parse_args()

    allowed = sorted(os.sched_getaffinity(0))
    cpu = allowed[0] if args.cpu is None else args.cpu
    os.sched_setaffinity(0, {cpu})

    import mujoco

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.sim.scene import SUBSTEPS, TIMESTEP

    per_scene = [bench_scene(s, args.steps, args.image_size, args.rounds) for s in range(args.scenes)]
    keys = [
        "env_steps_per_s",
        "physics_steps_per_s",
        "render_frames_per_s",
        "overhead_ratio",
        "physics_then_render_steps_per_s",
        "env_over_physics_then_render",
        "new_scene_reset_ms",
    ]
    summary = {k: round(statistics.median(r[k] for r in per_scene), 3) for k in keys}
    result = {
        "benchmark": "bench_sim",
        "image_size": args.image_size,
        "steps": args.steps,
        "substeps": SUBSTEPS,
        "timestep": TIMESTEP,
        "cpu": cpu,
        "mujoco": mujoco.__version__,
        "machine": f"{platform.machine()} {os.cpu_count()} cpus, load average {os.getloadavg()[0]:.2f}",
        "median": summary,
        "per_scene": per_scene,
        "targets": {"env_steps_per_s": ">= 150", "overhead_ratio": "<= 1.25"},
    }
    for r in per_scene:
        print(
            f"scene {r['scene_seed']}: env {r['env_steps_per_s']:.0f} steps/s | physics {r['physics_steps_per_s']:.0f} "
            f"steps/s | render {r['render_frames_per_s']:.0f} frames/s | overhead {r['overhead_ratio']:.2f} | "
            f"bare physics+render loop {r['physics_then_render_steps_per_s']:.0f} steps/s "
            f"(env takes {r['env_over_physics_then_render']:.2f}x its time) | "
            f"new-scene reset {r['new_scene_reset_ms']:.0f} ms"
        )
    print(
        f"median: env {summary['env_steps_per_s']:.0f} control steps/s with {args.image_size}x{args.image_size} "
        f"rendering (target >= 150), physics {summary['physics_steps_per_s']:.0f} steps/s, render "
        f"{summary['render_frames_per_s']:.0f} frames/s, overhead ratio {summary['overhead_ratio']:.2f} "
        f"(target <= 1.25); a bare physics-then-render loop without env code runs "
        f"{summary['physics_then_render_steps_per_s']:.0f} steps/s (env time / its time = "
        f"{summary['env_over_physics_then_render']:.2f}); {result['machine']}"
    )
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        tmp = args.out.with_suffix(args.out.suffix + ".tmp")
        tmp.write_text(json.dumps(result, indent=2))
        tmp.replace(args.out)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
