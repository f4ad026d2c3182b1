"""The headline benchmark: VAL vs offline-only vs CCRIG vs online-from-scratch, per task and seed.

    .venv/bin/python benchmarks/headline/run.py recipe=headline out_dir=runs/headline [jobs=2] \
        [tasks=open_drawer,press_button,lift_object] [seeds=0,1,2] [online.env_steps=1000 ...]

The learner and the models' sizes are a recipe (recipes/headline.yaml: the best measured setting) and
`key=value` recipe overrides, as `val-train` takes them, applied to every run of the table; the keys
without a dot (BenchOptions below) say what the table runs. From nothing (or from `reuse=DIR`, an
earlier table's models/ folder or a bench_affordance run, whose prior data and trained models are
used as they are), it
  1. collects the prior data (play trajectories on training seeds), then trains the VQ-VAE and the
     PixelCNN (one job) beside the CCRIG CVAE (another) once,
  2. trains offline AWAC once per seed for VAL (VQ-VAE latents, PixelCNN goals) and for CCRIG
     (CVAE latents and goals),
  3. for every task and seed, drops each method into the first held-out scene affording the task
     and practises online for a fixed env-step budget (online-from-scratch: no prior data, no
     offline training), evaluating on that task's expert goal images before and after
     (offline-only = VAL's "offline" row) and along the way (the learning curve),
  4. writes outputs/headline.json (the commit, this command, every figure) and regenerates the
     headline section of docs/headline.md and the plots from it (benchmarks/headline/report.py).

Every step is a `val-train` run in its own run directory: a killed benchmark resumes where it
stopped when the same command is run again. `--jobs 2` runs two at a time, one torch thread each,
each run as soon as the runs it needs are done (schedule.py): CCRIG's offline runs start once the
CVAE is trained, while the VQ-VAE and PixelCNN still train; a practice run once its seed's offline
policy is there.
The same command with `gather_only=true` starts no run and writes the table from the runs finished so
far, marked partial.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from schedule import Job, run_jobs, span  # noqa: E402  (benchmarks/headline/schedule.py)

from val_lerobot.errors import ArgsError  # noqa: E402
from val_lerobot.options import parse_args, split_argv  # noqa: E402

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


def model_paths(base: Path, trained_here: bool = False) -> tuple[Path, Path, Path, Path]:
    """(prior data, VQ-VAE, PixelCNN, CVAE) of a models folder: this script's layout (val/ collects,
    vqvae/ and ccrig/ train), always when `trained_here` (its vqvae/ folder may not exist yet), or, for a
    reused folder without vqvae/, bench_affordance.py's (val/ collects and trains both VAL models)."""
    val = base / "vqvae" if trained_here or (base / "vqvae").is_dir() else base / "val"
    return base / "val/prior", val / "represent/model", val / "afford/model", base / "ccrig/represent/model"


def require(paths: list[Path], then: str = "") -> None:
    for p in paths:
        if not p.exists():
            raise SystemExit(f"{p} is missing: the models stage has not finished there (drop reuse= to train them)"
                             + (f"; {then}" if then else ""))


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


def model_jobs(base: Path, recipe: list[str], train: list[str], logs: Path) -> tuple[float, list[Job]]:
    """Collect the prior data (now, on every core: its own worker processes), and return its seconds and
    the jobs that train VAL's VQ-VAE + PixelCNN (one run) and CCRIG's CVAE (another) on it, at the
    recipe's sizes (data.num_episodes, represent.*, afford.*)."""
    collect = run([*train, *recipe, "skip=represent,afford,offline,online,evaluate", f"run_dir={base / 'val'}"],
                  logs / "collect.log")
    common = [*train, *recipe, "skip=offline,online,evaluate", f"data.root={base / 'val/prior'}"]
    vqvae = [*common, f"run_dir={base / 'vqvae'}"]
    # The CVAE trains in fp32, represent.bf16's default for it (recipes/config.py RepresentConfig.bf16).
    ccvae = [*common, f"run_dir={base / 'ccrig'}", "represent.model=ccvae", "afford.model=ccvae"]
    return collect, [Job("models/vqvae_and_pixelcnn", lambda: run(vqvae, logs / "models-vqvae_and_pixelcnn.log")),
                     Job("models/ccvae", lambda: run(ccvae, logs / "models-ccvae.log"))]


@dataclasses.dataclass
class BenchOptions:
    """What the table runs (every other `key=value` is a recipe override for all of its runs)."""

    recipe: str = "headline"
    """The recipe of every run (recipes/<name>.yaml): the learner, the budgets and the models' sizes."""
    out_dir: Path = Path("runs/headline")
    """Where the table's run dirs, logs and models go."""
    reuse: Path | None = None
    """An earlier table's models/ folder (or a benchmarks/bench_affordance.py run dir): its prior data and
    trained models are used as they are."""
    tasks: list[str] = dataclasses.field(default_factory=lambda: ["open_drawer", "press_button", "lift_object"])
    """Tasks of the table: each practised in the first held-out scene that affords it."""
    seeds: list[int] = dataclasses.field(default_factory=lambda: [0, 1, 2])
    """Seeds of every run."""
    jobs: int = 2
    """val-train runs at a time (one torch thread each)."""
    methods: list[str] = dataclasses.field(default_factory=lambda: list(METHODS))
    """Run only these methods' offline and online runs (a part of the table; the JSON and the docs are
    written by a run with all of them)."""
    gather_only: bool = False
    """Start no run: write the JSON and the docs from the runs finished so far (marked partial)."""
    json: Path = Path("outputs/headline.json")
    """The table's JSON."""
    doc: Path = ROOT / "docs" / "headline.md"
    """The Markdown page regenerated from the JSON."""

    def __post_init__(self) -> None:
        if not self.methods or set(self.methods) - set(METHODS):
            raise ArgsError(f"methods={','.join(self.methods)}: expected a comma-separated subset of {', '.join(METHODS)}")
        if self.jobs < 1:
            raise ArgsError(f"jobs must be >= 1, got {self.jobs}")


def parse(argv: list[str]):
    """(BenchOptions, recipe overrides, the resolved RecipeConfig): the overrides are checked by the recipe
    parser itself, so a typo fails here, not hours later in the first val-train."""
    from val_lerobot.recipes.registry import load_recipe

    given = split_argv(argv)
    bench = {k: v for k, v in given.items() if "." not in k and k in {f.name for f in dataclasses.fields(BenchOptions)}}
    overrides = [f"{k}={v}" for k, v in given.items() if k not in bench]
    opts = parse_args(BenchOptions, [f"{k}={v}" for k, v in bench.items()])
    cfg = load_recipe([f"recipe={opts.recipe}", *overrides])
    return opts, overrides, cfg


def report_args(opts: BenchOptions, cfg) -> dict[str, str]:
    """The table's settings under the names benchmarks/headline/report.py reads (they predate recipes)."""
    off, on, ev = cfg.offline, cfg.online, cfg.evaluate
    r = off.relabel
    values = {
        "recipe": opts.recipe, "out_dir": opts.out_dir, "reuse": opts.reuse, "tasks": ",".join(opts.tasks),
        "seeds": ",".join(map(str, opts.seeds)), "jobs": opts.jobs, "methods": ",".join(opts.methods),
        "episodes": cfg.data.num_episodes, "vqvae_steps": cfg.represent.steps, "ccvae_steps": cfg.represent.steps,
        "pixelcnn_steps": cfg.afford.steps, "pixelcnn_channels": cfg.afford.channels,
        "pixelcnn_layers": cfg.afford.num_layers, "pixelcnn_conditioning": cfg.afford.conditioning,
        "pixelcnn_batch": cfg.afford.batch_size, "pixelcnn_lr": cfg.afford.lr,
        "offline_steps": off.steps, "online_steps": on.env_steps,
        "curve_points": on.env_steps // on.eval_every if on.eval_every else 0, "eval_episodes": ev.episodes_per_task,
        "curve_episodes": on.eval_episodes_per_task, "epsilon_scale": off.epsilon_scale, "goal_frame": ev.goal_frame,
        "batch_size": off.batch_size, "offline_beta": off.policy.beta, "online_beta": on.policy.beta,
        "exploration_scale": on.policy.exploration_scale, "relabel": f"{r.keep:g},{r.future:g},{r.affordance:g}",
        "stop_at_goal": ev.stop_at_goal, "practice_stop_at_goal": on.stop_at_goal,
        "updates_per_env_step": on.updates_per_env_step, "start_noise": cfg.sim.start_noise,
        "missed_goals": on.missed_goals, "no_critic": not off.policy.critic, "json": opts.json,
    }
    return {k: str(v) for k, v in values.items()}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    try:
        args, overrides, cfg = parse(argv)
    except ArgsError as e:
        print(f"run.py: error: {e}", file=sys.stderr)
        return 2
    t_start = time.perf_counter()
    out = args.out_dir.resolve()
    out.mkdir(parents=True, exist_ok=True)
    logs = out / "logs"
    logs.mkdir(exist_ok=True)
    tasks, seeds = list(args.tasks), list(args.seeds)
    methods = [m for m in METHODS if m in args.methods]
    recipe = [f"recipe={args.recipe}", *overrides]
    train = [str(BIN / "val-train"), "threads=1", "checkpoint_every=500"]
    stages: dict[str, float] = {}

    # 1. prior data and models, once
    base = args.reuse.resolve() if args.reuse else out / "models"
    jobs: list[Job] = []
    if not args.reuse and not args.gather_only:
        stages["collect"], jobs = model_jobs(base, recipe, train, logs)
    # From nothing, the VQ-VAE job has not made vqvae/ yet: the layout is this script's, not guessed from what exists.
    prior, vqvae, pixelcnn, cvae = model_paths(base, trained_here=bool(jobs))
    # Offline relabelling without affordance goals needs no PixelCNN: VAL's offline runs can go before it is trained.
    offline_pixelcnn = cfg.offline.relabel.affordance > 0
    vq_methods, cc_methods = {"val", "scratch"} & set(methods), "ccrig" in methods
    if not jobs:  # reused models: they must be there already
        require([prior, *([vqvae] if vq_methods else []), *([pixelcnn] if "val" in methods and offline_pixelcnn else []),
                 *([cvae] if cc_methods else [])])
    trains = {j.name for j in jobs}  # the model jobs of this invocation, which later jobs wait for
    needs_vq = tuple(trains & {"models/vqvae_and_pixelcnn"})
    needs_cc = tuple(trains & {"models/ccvae"})
    val_data = [f"data.root={prior}", f"represent.path={vqvae}"]
    val_models = [*val_data, f"afford.path={pixelcnn}"]
    val_offline_models = val_models if offline_pixelcnn else [*val_data, "afford.model=none"]
    ccrig_models = [f"data.root={prior}", "represent.model=ccvae", f"represent.path={cvae}", "afford.model=ccvae"]

    # 2. offline AWAC once per seed and method. Resolved: a variant of the table may link another table's
    # offline/ folder, and a run dir's config.yaml names the path it was made under.
    offline_root = (out / "offline").resolve()

    def offline_job(method: str, seed: int) -> float:
        models = val_offline_models if method == "val" else ccrig_models
        return run([*train, *recipe, f"run_dir={offline_root / f'{method}-seed{seed}'}", f"seed={seed}",
                    *models, "skip=online,evaluate"], logs / f"offline-{method}-seed{seed}.log")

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
        per_run = [f"run_dir={run_dir}", f"seed={seed}", f"online.scene_seeds=[{scene}]", f"evaluate.tasks=[{task}]",
                   "evaluate.other_scenes=0"]
        if method == "scratch":  # no offline phase, no prior data in the buffer
            cmd = [*train, *recipe, *val_models, "skip=offline", "online.prior_in_buffer=false", *per_run]
        else:
            models = val_models if method == "val" else ccrig_models
            trained = offline_root / f"{method}-seed{seed}" / "offline" / "model"
            cmd = [*train, *recipe, *models, f"offline.path={trained}", *per_run]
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
        print(f"done: {', '.join(methods)}; rerun without methods= to run the rest and write the table")
        return 0

    # 4. gather
    results: dict = {"commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                              text=True).stdout.strip(),
                     "command": shlex.join([sys.executable, *sys.argv]), "args": report_args(args, cfg),
                     "overrides": overrides,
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
