"""The headline benchmark: VAL vs offline-only vs CCRIG vs online-from-scratch, per task and seed.

    .venv/bin/python benchmarks/headline/run.py --out-dir runs/headline [--jobs 2] \
        [--tasks open_drawer,press_button,lift_object] [--seeds 0,1,2] [--online-steps 1000] ...

From nothing (or from `--reuse DIR`, an earlier run's models/ folder or a bench_affordance run,
whose prior data and trained models are used as they are), it
  1. collects the prior data (play trajectories on training seeds), then trains the VQ-VAE and the
     PixelCNN (one job) beside the CCRIG CVAE (another) once,
  2. trains offline AWAC once per seed for VAL (VQ-VAE latents, PixelCNN goals) and for CCRIG
     (CVAE latents and goals),
  3. for every task and seed, drops each method into the first held-out scene affording the task
     and practises online for a fixed env-step budget (online-from-scratch: no prior data, no
     offline training), evaluating on that task's expert goal images before and after
     (offline-only = VAL's "offline" row) and along the way (the learning curve),
  4. writes outputs/headline.json (the commit, this command, every figure) and regenerates the
     headline section of docs/benchmarks.md and the plots from it (benchmarks/headline/report.py).

Every step is a `val-train` run in its own run directory: a killed benchmark resumes where it
stopped when the same command is run again. `--jobs 2` runs two at a time, one torch thread each,
each run as soon as the runs it needs are done (schedule.py): CCRIG's offline runs start once the
CVAE is trained, while the VQ-VAE and PixelCNN still train; a practice run once its seed's offline
policy is there.
The same command with `--gather-only` starts no run and writes the table from the runs finished so
far, marked partial (a table that does not fit one session is still reported).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from schedule import Job, run_jobs, span  # noqa: E402  (benchmarks/headline/schedule.py)

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
METHODS = ("val", "ccrig", "scratch")
"""Runs per (task, seed); offline-only is VAL's evaluation before practice."""


def scene_for(task: str, start: int = 1_000_000, tries: int = 500) -> int:
    """The first held-out scene whose reset reports `task` as possible."""
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID

    env = gym.make(GYM_ENV_ID, image_size=48)
    try:
        for seed in range(start, start + tries):
            _, info = env.reset(options={"scene_seed": seed})
            if task in info["tasks"]:
                return seed
    finally:
        env.close()
    raise SystemExit(f"no held-out scene in {start}..{start + tries} affords {task}")


def run(cmd: list[str], log: Path) -> float:
    t = time.perf_counter()
    with open(log, "ab") as f:
        f.write(("$ " + shlex.join(cmd) + "\n").encode())
        f.flush()
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)
    if rc != 0:
        raise RuntimeError(f"exit {rc}: {shlex.join(cmd)} (log: {log})")
    return time.perf_counter() - t


def pixelcnn_keys(args) -> list[str]:
    """The afford.* keys of the PixelCNN this table trains (its size, conditioning, batch and rate)."""
    return [f"afford.channels={args.pixelcnn_channels}", f"afford.num_layers={args.pixelcnn_layers}",
            f"afford.conditioning={args.pixelcnn_conditioning}", f"afford.batch_size={args.pixelcnn_batch}",
            f"afford.lr={args.pixelcnn_lr}"]


def model_paths(base: Path, trained_here: bool = False) -> tuple[Path, Path, Path, Path]:
    """(prior data, VQ-VAE, PixelCNN, CVAE) of a models folder: this script's layout (val/ collects,
    vqvae/ and ccrig/ train), always when `trained_here` (its vqvae/ folder may not exist yet), or, for a
    reused folder without vqvae/, bench_affordance.py's (val/ collects and trains both VAL models)."""
    val = base / "vqvae" if trained_here or (base / "vqvae").is_dir() else base / "val"
    return base / "val/prior", val / "represent/model", val / "afford/model", base / "ccrig/represent/model"


def require(paths: list[Path], then: str = "") -> None:
    for p in paths:
        if not p.exists():
            raise SystemExit(f"{p} is missing: the models stage has not finished there (drop --reuse to train them)"
                             + (f"; {then}" if then else ""))


def parse_relabel(spec: str | None) -> tuple[float, float, float] | None:
    """`--relabel KEEP,FUTURE,AFFORDANCE` (None: the recipe's defaults)."""
    if spec is None:
        return None
    try:
        keep, future, affordance = (float(x) for x in spec.split(","))
    except ValueError:
        raise SystemExit(f"--relabel {spec!r}: expected three comma-separated fractions KEEP,FUTURE,AFFORDANCE") from None
    return keep, future, affordance


def model_sizes(paths: tuple[Path, ...]) -> dict:
    """What the table's shared models are: the prior's episodes and frames, and each model's training
    steps, read from the run that trained it (reused models need not match this script's defaults)."""
    import yaml

    prior, *models = paths
    info = json.loads((prior / "meta" / "info.json").read_text())
    sizes: dict = {"prior": {"episodes": info["total_episodes"], "frames": info["total_frames"]}}
    for name, path, phase in zip(("vqvae", "pixelcnn", "cvae"), models, ("represent", "afford", "represent")):
        config = path.resolve().parents[1] / "config.yaml"
        if path.exists() and config.is_file():
            run_cfg = yaml.safe_load(config.read_text())
            cfg = run_cfg[phase]
            sizes[name] = {"steps": cfg["steps"], "path": str(path)}
            trained_on = trained_episodes(config, run_cfg.get("data", {}).get("root"))
            if trained_on is not None and trained_on != sizes["prior"]["episodes"]:
                sizes[name]["trained_on_episodes"] = trained_on
            if name == "pixelcnn":
                sizes[name].update({k: cfg[k] for k in ("channels", "num_layers", "conditioning", "batch_size") if k in cfg})
    return sizes


def trained_episodes(config: Path, root: str | None) -> int | None:
    """Episodes of the dataset a model was trained on (its run's data.root, relative to the repo or the
    run's folder), or None when the run does not name one that is still there."""
    if not root:
        return None
    for candidate in (Path(root), ROOT / root, config.parent / root):
        info = candidate / "meta" / "info.json"
        if info.is_file():
            return int(json.loads(info.read_text())["total_episodes"])
    return None


def goal_distances(out: Path, scenes: dict[str, int], seed: int, vqvae: Path, cvae: Path, skip: set[str]) -> dict:
    """Per method and task: ||z(goal image) - z(scene's first frame)|| of the evaluation goals, in the
    run's latent and in units of its eps (not for the run dirs named in `skip`, unfinished). Near or below 1,
    "doing nothing" already earns the reward."""
    import gymnasium as gym
    import numpy as np
    import torch

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import ENV_OBS_IMAGE, GYM_ENV_ID
    from val_lerobot.eval.goals import load_goals
    from val_lerobot.policies import load_pretrained
    from val_lerobot.rl.agent import images_to_tensor
    from val_lerobot.rl.latent_space import CVAELatents, VQLatents

    spaces = {"val": VQLatents(load_pretrained(str(vqvae), "val_vqvae")),
              "ccrig": CVAELatents(load_pretrained(str(cvae), "val_ccvae"))}
    env = gym.make(GYM_ENV_ID, image_size=48)
    result: dict = {}
    try:
        for method, space in spaces.items():
            for task, scene in scenes.items():
                run_dir = out / "online" / f"{method}-{task}-seed{seed}"
                if run_dir.name in skip:
                    continue
                goals = [g for g in load_goals(run_dir / "evaluate" / "goals_practised.npz") if g.task == task]
                eps = json.loads((run_dir / "online" / "DONE.json").read_text())["epsilon"]
                obs, _ = env.reset(options={"scene_seed": scene})
                x0 = images_to_tensor(obs[ENV_OBS_IMAGE])[None]
                with torch.no_grad():
                    z0 = space.encode(x0, x0).float()
                    zg = space.encode(images_to_tensor(np.stack([g.image for g in goals])), x0).float()
                d = torch.linalg.vector_norm(zg - z0, dim=-1)
                result.setdefault(method, {})[task] = {"mean": float(d.mean()), "min": float(d.min()),
                                                       "eps": eps, "mean_over_eps": float(d.mean()) / eps}
    finally:
        env.close()
    return result


def compute_profile(out: Path, base: Path) -> dict[str, float]:
    """Wall seconds per phase summed over every val-train run of the table (from their DONE.json),
    whichever invocation of this script ran them: where the time goes."""
    total: dict[str, float] = {}
    seen: set[Path] = set()
    for done in [*base.glob("*/*/DONE.json"), *out.glob("offline/*/*/DONE.json"), *out.glob("online/*/*/DONE.json")]:
        if done.resolve() in seen:  # a reused model linked into the models folder twice
            continue
        seen.add(done.resolve())
        kind = "models" if base in done.parents else done.parents[2].name
        seconds = json.loads(done.read_text()).get("seconds")
        if seconds:
            key = f"{kind}/{done.parent.name}"
            total[key] = total.get(key, 0.0) + float(seconds)
    return dict(sorted(total.items()))


def model_jobs(base: Path, args, train: list[str], logs: Path) -> tuple[float, list[Job]]:
    """Collect the prior data (now, on every core: its own worker processes), and return its seconds and
    the jobs that train VAL's VQ-VAE + PixelCNN (one run) and CCRIG's CVAE (another) on it."""
    collect = run([*train, "recipe=offline_then_online", "skip=represent,afford,offline,online,evaluate",
                   f"run_dir={base / 'val'}", f"data.num_episodes={args.episodes}"], logs / "collect.log")
    common = [*train, "recipe=offline_then_online", "skip=offline,online,evaluate", f"data.root={base / 'val/prior'}"]
    vqvae = [*common, f"run_dir={base / 'vqvae'}", f"represent.steps={args.vqvae_steps}",
             f"afford.steps={args.pixelcnn_steps}", *pixelcnn_keys(args)]
    # The CVAE trains in fp32, represent.bf16's default for it (recipes/config.py RepresentConfig.bf16).
    ccvae = [*common, f"run_dir={base / 'ccrig'}", "represent.model=ccvae", "afford.model=ccvae",
             f"represent.steps={args.ccvae_steps}"]
    return collect, [Job("models/vqvae_and_pixelcnn", lambda: run(vqvae, logs / "models-vqvae_and_pixelcnn.log")),
                     Job("models/ccvae", lambda: run(ccvae, logs / "models-ccvae.log"))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", type=Path, default=Path("runs/headline"))
    ap.add_argument("--reuse", type=Path, default=None,
                    help="a benchmarks/bench_affordance.py run dir: reuse its prior data and trained models")
    ap.add_argument("--episodes", type=int, default=1000, help="prior play trajectories (when not reusing)")
    ap.add_argument("--tasks", default="open_drawer,press_button,lift_object")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--offline-steps", type=int, default=3000, help="offline AWAC updates (paper: 25,000)")
    ap.add_argument("--online-steps", type=int, default=1000, help="online env steps per run (paper: up to 150k)")
    ap.add_argument("--curve-points", type=int, default=4, help="learning-curve evaluations during practice")
    ap.add_argument("--eval-episodes", type=int, default=50, help="evaluation episodes per task (before and after)")
    ap.add_argument("--curve-episodes", type=int, default=10, help="episodes per learning-curve point")
    ap.add_argument("--vqvae-steps", type=int, default=5000, help="VQ-VAE updates of batch 128 (when not reusing)")
    ap.add_argument("--pixelcnn-steps", type=int, default=2500, help="PixelCNN updates of --pixelcnn-batch pairs (when not reusing)")
    ap.add_argument("--pixelcnn-channels", type=int, default=144, help="PixelCNN channels (paper: 144)")
    ap.add_argument("--pixelcnn-layers", type=int, default=15, help="PixelCNN gated layers (paper: 15)")
    ap.add_argument("--pixelcnn-conditioning", choices=("global", "spatial"), default="global",
                    help="how the first frame enters the PixelCNN (afford.conditioning; global: the paper's)")
    ap.add_argument("--pixelcnn-batch", type=int, default=32, help="PixelCNN pairs per update (paper: 32)")
    ap.add_argument("--pixelcnn-lr", type=float, default=3e-4, help="PixelCNN Adam learning rate (paper: 3e-4)")
    ap.add_argument("--ccvae-steps", type=int, default=4000, help="CVAE updates of batch 128 (when not reusing)")
    ap.add_argument("--epsilon-scale", type=float, default=1.0,
                    help="reward eps = this x the median latent step between consecutive prior frames, per method")
    ap.add_argument("--goal-frame", default="at_object", choices=("at_object", "home"),
                    help="where the expert's hand is in the evaluation goal images")
    ap.add_argument("--batch-size", type=int, default=1024, help="AWAC batch (paper: 1024)")
    ap.add_argument("--offline-beta", type=float, default=0.3,
                    help="AWAC temperature offline (paper: 0.3; 1e6 = goal-conditioned behaviour cloning)")
    ap.add_argument("--online-beta", type=float, default=None,
                    help="AWAC temperature during practice (default: the offline one)")
    ap.add_argument("--online-fraction", type=float, default=0.0,
                    help="share of each practice batch from the online episodes (online.online_fraction; 0: the "
                         "paper's uniform sampling over the whole buffer)")
    ap.add_argument("--exploration-scale", type=float, default=1.0,
                    help="practice actions are mu + this x sigma x noise (online.exploration_scale; 1: sample the "
                         "policy, the paper's)")
    ap.add_argument("--relabel", default=None, metavar="KEEP,FUTURE,AFFORDANCE",
                    help="fractions of relabelled goals, offline and online (offline.keep/future/affordance; default "
                         "the paper's 0.2,0.4,0.4; 0.2,0.8,0 drops affordance goals, as behaviour cloning wants)")
    ap.add_argument("--policy-avg-tau", type=float, default=0.0,
                    help="act with an average of the policy's weights (offline.policy_avg_tau; 0: off, the paper's)")
    ap.add_argument("--stop-at-goal", type=float, default=0.0,
                    help="evaluation (and learning curves): the agent ends an episode at its first frame within this "
                         "x eps of the goal (evaluate.stop_at_goal; 0: fixed-length episodes, the paper's)")
    ap.add_argument("--practice-stop-at-goal", type=float, default=0.0,
                    help="practice episodes end within this x eps of their goal (online.stop_at_goal; 0: the paper's)")
    ap.add_argument("--updates-per-env-step", type=float, default=1.0,
                    help="practice updates per env step (online.updates_per_env_step; 1: the paper's)")
    ap.add_argument("--start-noise", type=float, default=0.0,
                    help="each practice and evaluation episode starts the hand at its own offset within +-this m per "
                         "axis of home (sim.start_noise; 0: always at home)")
    ap.add_argument("--missed-goals", choices=("keep", "hindsight", "drop"), default="keep",
                    help="what the replay buffer does with a practice episode that missed its goal "
                         "(online.missed_goals; keep: the paper's)")
    ap.add_argument("--no-critic", action="store_true",
                    help="offline.critic=false for every method: behaviour cloning without critics (what a large "
                         "--offline-beta gives, about 3.6x the updates/s); not with --online-beta")
    ap.add_argument("--jobs", type=int, default=2, help="val-train runs at a time (one torch thread each)")
    ap.add_argument("--methods", default=",".join(METHODS),
                    help="run only these methods' offline and online runs (a part of the table; the JSON and the "
                         "docs are written when every method is done, by a run with all of them)")
    ap.add_argument("--gather-only", action="store_true",
                    help="start no run: write the JSON and the docs from the runs finished so far (a partial table, "
                         "marked as such, while the rest runs or before a later invocation finishes it)")
    ap.add_argument("--json", type=Path, default=Path("outputs/headline.json"))
    ap.add_argument("--doc", type=Path, default=ROOT / "docs" / "benchmarks.md", help="regenerated from the JSON")
    args = ap.parse_args()

    t_start = time.perf_counter()
    out = args.out_dir.resolve()
    out.mkdir(parents=True, exist_ok=True)
    logs = out / "logs"
    logs.mkdir(exist_ok=True)
    tasks, seeds = args.tasks.split(","), [int(s) for s in args.seeds.split(",")]
    methods = [m for m in METHODS if m in args.methods.split(",")]
    if not methods or set(args.methods.split(",")) - set(METHODS):
        raise SystemExit(f"--methods {args.methods!r}: expected a comma-separated subset of {', '.join(METHODS)}")
    if args.stop_at_goal < 0 or args.practice_stop_at_goal < 0:
        raise SystemExit("--stop-at-goal and --practice-stop-at-goal: expected >= 0 (x eps; 0: fixed-length episodes)")
    if not args.updates_per_env_step > 0:
        raise SystemExit(f"--updates-per-env-step {args.updates_per_env_step}: expected > 0")
    if not 0 <= args.start_noise <= 0.1:
        raise SystemExit(f"--start-noise {args.start_noise}: expected 0..0.1 (m)")
    if args.exploration_scale < 0:
        raise SystemExit(f"--exploration-scale {args.exploration_scale}: expected >= 0 (1: sample the policy; 0: its mean)")
    if args.no_critic and args.online_beta is not None:
        raise SystemExit("--no-critic trains no critics, and --online-beta weights practice by them: drop one")
    fractions = parse_relabel(args.relabel)
    relabel = [] if fractions is None else [f"offline.{k}={v}" for k, v in zip(("keep", "future", "affordance"), fractions)]
    train = [str(BIN / "val-train"), "threads=1", "checkpoint_every=500"]
    stages: dict[str, float] = {}

    # 1. prior data and models, once
    base = args.reuse.resolve() if args.reuse else out / "models"
    jobs: list[Job] = []
    if not args.reuse and not args.gather_only:
        stages["collect"], jobs = model_jobs(base, args, train, logs)
    # From nothing, the VQ-VAE job has not made vqvae/ yet: the layout is this script's, not guessed from what exists.
    prior, vqvae, pixelcnn, cvae = model_paths(base, trained_here=bool(jobs))
    # Offline relabelling without affordance goals needs no PixelCNN: VAL's offline runs can go before it is trained.
    offline_pixelcnn = fractions is None or fractions[2] > 0
    vq_methods, cc_methods = {"val", "scratch"} & set(methods), "ccrig" in methods
    if not jobs:  # reused models: they must be there already
        require([prior, *([vqvae] if vq_methods else []), *([pixelcnn] if "val" in methods and offline_pixelcnn else []),
                 *([cvae] if cc_methods else [])])
    trains = {j.name for j in jobs}  # the model jobs of this invocation, which later jobs wait for
    needs_vq = tuple(trains & {"models/vqvae_and_pixelcnn"})
    needs_cc = tuple(trains & {"models/ccvae"})
    eps = f"offline.epsilon_scale={args.epsilon_scale}"
    val_data = [f"data.root={prior}", f"represent.path={vqvae}"]
    val_models = [*val_data, f"afford.path={pixelcnn}", eps]
    val_offline_models = val_models if offline_pixelcnn else [*val_data, "afford.model=none", eps]
    ccrig_models = [f"data.root={prior}", "represent.model=ccvae", f"represent.path={cvae}", "afford.model=ccvae", eps]
    betas = [f"offline.beta={args.offline_beta}", *([f"online.beta={args.online_beta}"] if args.online_beta is not None else [])]
    averaging = [f"offline.policy_avg_tau={args.policy_avg_tau}"] if args.policy_avg_tau else []
    learner = ["offline.critic=false"] if args.no_critic else []
    common = [f"offline.batch_size={args.batch_size}", f"offline.steps={args.offline_steps}", betas[0], *averaging,
              *learner, *relabel]

    # 2. offline AWAC once per seed and method. Resolved: a variant of the table may link another table's
    # offline/ folder, and a run dir's config.yaml names the path it was made under.
    offline_root = (out / "offline").resolve()

    def offline_job(method: str, seed: int) -> float:
        models = val_offline_models if method == "val" else ccrig_models
        return run([*train, "recipe=offline_only", f"run_dir={offline_root / f'{method}-seed{seed}'}", f"seed={seed}",
                    *models, *common, "skip=online,evaluate"], logs / f"offline-{method}-seed{seed}.log")

    scenes = {t: scene_for(t) for t in tasks}
    for s in seeds:
        for m in ("val", "ccrig"):
            if m in methods:
                jobs.append(Job(f"offline/{m}-seed{s}", lambda m=m, s=s: offline_job(m, s),
                                after=needs_vq if m == "val" else needs_cc))

    # 3. online practice per task, seed, method
    def online_job(method: str, seed: int, task: str) -> float:
        scene = scenes[task]
        run_dir = out / "online" / f"{method}-{task}-seed{seed}"
        per_run = [f"run_dir={run_dir}", f"seed={seed}", f"online.scene_seeds=[{scene}]",
                   f"online.env_steps={args.online_steps}", f"online.eval_every={max(1, args.online_steps // args.curve_points)}",
                   f"online.eval_episodes_per_task={args.curve_episodes}", f"evaluate.tasks=[{task}]",
                   f"evaluate.episodes_per_task={args.eval_episodes}", "evaluate.other_scenes=0",
                   f"evaluate.goal_frame={args.goal_frame}",
                   f"offline.batch_size={args.batch_size}", *betas, *averaging, *learner, *relabel]
        if args.online_fraction:
            per_run.append(f"online.online_fraction={args.online_fraction}")
        if args.exploration_scale != 1.0:
            per_run.append(f"online.exploration_scale={args.exploration_scale}")
        if args.stop_at_goal:
            per_run.append(f"evaluate.stop_at_goal={args.stop_at_goal}")
        if args.practice_stop_at_goal:
            per_run.append(f"online.stop_at_goal={args.practice_stop_at_goal}")
        if args.updates_per_env_step != 1.0:
            per_run.append(f"online.updates_per_env_step={args.updates_per_env_step}")
        if args.start_noise:
            per_run.append(f"sim.start_noise={args.start_noise}")
        if args.missed_goals != "keep":
            per_run.append(f"online.missed_goals={args.missed_goals}")
        if method == "scratch":
            cmd = [*train, "recipe=online_scratch", *val_models, *per_run]
        else:
            models = val_models if method == "val" else ccrig_models
            trained = offline_root / f"{method}-seed{seed}" / "offline" / "model"
            cmd = [*train, "recipe=offline_then_online", *models, f"offline.path={trained}", *per_run]
        return run(cmd, logs / f"online-{method}-{task}-seed{seed}.log")

    practice = [(m, s, t) for t in tasks for s in seeds for m in METHODS if m in methods]
    for m, s, t in practice:
        after = {"val": (f"offline/val-seed{s}", *needs_vq), "ccrig": (f"offline/ccrig-seed{s}",), "scratch": needs_vq}[m]
        jobs.append(Job(f"online/{m}-{t}-seed{s}", lambda m=m, s=s, t=t: online_job(m, s, t), after=after))
    if not args.gather_only:
        # A reused models folder whose PixelCNN is still training elsewhere: the offline runs go now (they
        # need no PixelCNN), and VAL's and scratch's practice, which samples its goals, waits for a rerun.
        waiting = vq_methods and not needs_vq and not pixelcnn.exists()
        if waiting:
            jobs = [j for j in jobs if not j.name.startswith(("online/val-", "online/scratch-"))]
        timings = run_jobs(jobs, args.jobs)
        stages.update({group: span(timings, group + "/") for group in ("models", "offline", "online")})
        if waiting:
            require([pixelcnn], then="the other runs are done: rerun this command once it is")
    if methods != list(METHODS):
        print(f"done: {', '.join(methods)}; rerun without --methods to run the rest and write the table")
        return 0

    # 4. gather
    results: dict = {"commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                              text=True).stdout.strip(),
                     "command": shlex.join([sys.executable, *sys.argv]), "args": {k: str(v) for k, v in vars(args).items()},
                     "machine": {"cpus": os.cpu_count(), "load_at_end": os.getloadavg()[0]},
                     "scenes": scenes, "stage_seconds": stages, "compute_seconds": compute_profile(out, base),
                     "runs": [], "missing": []}
    for method, seed, task in practice:
        run_dir = out / "online" / f"{method}-{task}-seed{seed}"
        if not (run_dir / "evaluate" / "results.json").is_file():  # only with --gather-only
            results["missing"].append(run_dir.name)
            continue
        res = json.loads((run_dir / "evaluate" / "results.json").read_text())
        curve = [json.loads(line) for line in (run_dir / "online" / "curve.jsonl").read_text().splitlines() if line]
        online_done = json.loads((run_dir / "online" / "DONE.json").read_text())
        row = {"method": method, "task": task, "seed": seed, "scene": scenes[task], "curve": curve,
               "epsilon": online_done.get("epsilon")}
        for phase, per in res["policies"].items():
            row[phase] = per["practised"]["summary"].get(task)
        results["runs"].append(row)
    results["models"] = model_sizes((prior, vqvae, pixelcnn, cvae))
    results["goal_distance"] = goal_distances(out, scenes, seeds[0], vqvae, cvae, skip=set(results["missing"]))
    results["total_seconds"] = time.perf_counter() - t_start
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {args.json}")
    return subprocess.call([sys.executable, str(Path(__file__).with_name("report.py")), str(args.json), "--doc", str(args.doc)],
                           cwd=ROOT)


if __name__ == "__main__":
    raise SystemExit(main())
