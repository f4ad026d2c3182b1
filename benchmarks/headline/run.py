"""The headline benchmark: does practice in a new scene raise VAL's success there? (docs/headline.md)

    .venv/bin/python benchmarks/headline/run.py [out_dir=runs/headline] [jobs=2] [seeds=0,1] [scenes=4] \
        [tasks=open_drawer,press_button,lift_object] [arms=...] [long_steps=0] [online.env_steps=1500 ...]

Every arm is a recipe (recipes/<name>.yaml) run by `val-train`; `key=value` options with a dot are
recipe overrides for every run of the table, the others (BenchOptions below) say what it runs. The
protocol (docs/headline.md, "Protocol"):
  - scenes: the first `scenes` evaluation seeds (1,900,000 on) that afford every task, by the rule of
    val_lerobot/eval/protocol.py; nothing in development uses them;
  - shared models, trained once from nothing: 4,000 play trajectories on training scenes, the VQ-VAE
    and PixelCNN (one job) and CCRIG's CVAE (another);
  - per seed: one offline policy per method (VAL, CCRIG, the paper-settings ablation), then one
    practice run per (scene, seed) for VAL, CCRIG and online-from-scratch, which serves every task the
    table has (VAL's practice is task-agnostic: its goals come from the PixelCNN, not from the task), and
    one prior-only control run (the same updates as practice, on the prior data alone);
  - with long_steps=N, one longer VAL practice run (first scene, first seed) and its curve, outside the table;
  - evaluation: `evaluate.episodes_per_task` episodes per task, scene and policy on goal images of
    noisy expert rollouts; success of the state at the horizon (primary) and at the agent's own stop.
Each run is a `val-train` run dir under out_dir; a run whose phases are all done is not started again,
so a killed table resumes where it stopped, and `seeds=`/`arms=` run a part of it. `jobs=2` runs two
at a time, one torch thread each, each as soon as the runs it needs are done (schedule.py). Then the
table's JSON (the commit, this command, every figure, the compute profile) is written and
benchmarks/headline/report.py regenerates docs/headline.md's result section and the plots from it;
`gather_only=true` starts no run and does only that, from the runs finished so far.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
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

ARMS = {
    "val": "offline_then_online",
    "prior_only": "prior_only",
    "ccrig": "ccrig",
    "scratch": "online_scratch",
    "paper": "paper",
}
"""Arm -> its recipe. VAL's offline policy before practice is the offline-only arm (recipes/offline_only.yaml
is the same run stopped there), evaluated in every practice run of VAL."""


@dataclasses.dataclass
class BenchOptions:
    """What the table runs (every `key=value` with a dot is a recipe override for all of its runs)."""

    out_dir: Path = Path("runs/headline")
    """Where the table's run dirs, logs and models go."""
    tasks: list[str] = dataclasses.field(default_factory=lambda: ["open_drawer", "press_button", "lift_object"])
    """Tasks of the table: every evaluation scene affords each of them."""
    scenes: int = 4
    """Evaluation scenes: the first this many evaluation seeds that afford every task (eval/protocol.py)."""
    seeds: list[int] = dataclasses.field(default_factory=lambda: [0, 1])
    """Seeds of every run; units of the intervals are (scene, seed)."""
    arms: list[str] = dataclasses.field(default_factory=lambda: list(ARMS))
    """Run only these arms (a part of the table; the table is written from what has finished)."""
    jobs: int = 2
    """val-train runs at a time (one torch thread each)."""
    long_steps: int = 0
    """One more VAL practice run of this many env steps (0: none), in the first scene with the first seed, its
    learning curve at every quarter of it: would practice beyond the table's budget change the answer? Kept out
    of the table's cells, its compute and its time from nothing (arm `val_long`, run dir long/...)."""
    gather_only: bool = False
    """Start no run: write the JSON and the docs from the runs finished so far (marked partial)."""
    json: Path = Path("outputs/headline.json")
    """The table's JSON."""
    doc: Path = ROOT / "docs" / "headline.md"
    """The Markdown page whose result section is regenerated from the JSON."""

    def __post_init__(self) -> None:
        if not self.arms or set(self.arms) - set(ARMS):
            raise ArgsError(f"arms={','.join(self.arms)}: expected a comma-separated subset of {', '.join(ARMS)}")
        if self.jobs < 1:
            raise ArgsError(f"jobs must be >= 1, got {self.jobs}")
        if self.scenes < 1:
            raise ArgsError(f"scenes must be >= 1, got {self.scenes}")
        if self.long_steps < 0 or (self.long_steps and "val" not in self.arms):
            raise ArgsError(f"long_steps={self.long_steps}: expected 0, or > 0 with the val arm in arms=")
        if not self.seeds or not self.tasks:
            raise ArgsError("seeds= and tasks= must each name at least one")


def parse(argv: list[str]):
    """(BenchOptions, recipe overrides, the resolved VAL recipe): the overrides are checked by the recipe
    parser of every arm, so a typo fails here, not hours later in the first val-train."""
    from val_lerobot.recipes.registry import load_recipe

    given = split_argv(argv)
    names = {f.name for f in dataclasses.fields(BenchOptions)}
    bench = {k: v for k, v in given.items() if "." not in k and k in names}
    overrides = [f"{k}={v}" for k, v in given.items() if k not in bench]
    opts = parse_args(BenchOptions, [f"{k}={v}" for k, v in bench.items()])
    cfgs = {arm: load_recipe([f"recipe={ARMS[arm]}", *overrides]) for arm in ARMS}
    return opts, overrides, cfgs


def run(cmd: list[str], log: Path) -> float:
    t = time.perf_counter()
    with open(log, "ab") as f:
        f.write(("$ " + shlex.join(cmd) + "\n").encode())
        f.flush()
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)
    if rc != 0:
        raise RuntimeError(f"exit {rc}: {shlex.join(cmd)} (log: {log})")
    return time.perf_counter() - t


def finished(run_dir: Path, last_phase: str) -> bool:
    return (run_dir / last_phase / "DONE.json").is_file()


def evaluation_scenes(tasks: list[str], count: int) -> list[int]:
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval.protocol import evaluation_scenes as rule

    env = gym.make(GYM_ENV_ID, image_size=48)
    try:
        return rule(env, tasks, count)
    finally:
        env.close()


def model_paths(base: Path) -> dict[str, Path]:
    return {"prior": base / "val/prior", "vqvae": base / "vqvae/represent/model",
            "pixelcnn": base / "vqvae/afford/model", "cvae": base / "ccrig/represent/model"}


def plan(opts: BenchOptions, overrides: list[str], scenes: list[int], out: Path) -> list[tuple[Job, Path, str]]:
    """Every run of the table as (job, run dir, its last phase), in the order a free slot takes them."""
    logs = out / "logs"
    train = [str(BIN / "val-train"), "threads=1", "checkpoint_every=500"]
    m = model_paths(out / "models")
    val, ccrig = ARMS["val"], ARMS["ccrig"]
    tasks = f"evaluate.tasks=[{','.join(opts.tasks)}]"
    every_scene = [f"evaluate.scene_seeds=[{','.join(map(str, scenes))}]", "evaluate.other_scenes=0", tasks]
    vq = [f"data.root={m['prior']}", f"represent.path={m['vqvae']}"]
    vq_goals = [*vq, f"afford.path={m['pixelcnn']}"]
    cc = [f"data.root={m['prior']}", f"represent.path={m['cvae']}"]
    runs: list[tuple[str, list[str], Path, str, tuple[str, ...]]] = []  # name, command, run dir, last phase, after

    def add(name: str, recipe: str, args: list[str], last: str, after: tuple[str, ...] = ()) -> None:
        run_dir = out / name
        runs.append((name, [*train, f"recipe={recipe}", *overrides, *args, f"run_dir={run_dir}"], run_dir, last, after))

    # The shared models: the prior data first (on every core, its own worker processes), then two jobs.
    add("models/val", val, ["skip=represent,afford,offline,online,evaluate"], "collect")
    common = ["skip=offline,online,evaluate", f"data.root={m['prior']}"]
    add("models/vqvae", val, common, "afford", ("models/val",))
    add("models/ccrig", val, [*common, "represent.model=ccvae", "afford.model=ccvae"], "afford", ("models/val",))
    arms = set(opts.arms)
    for s in opts.seeds:
        seed = f"seed={s}"
        off = {a: out / "offline" / f"{a}-seed{s}" / "offline" / "model" for a in ("val", "ccrig")}
        if arms & {"val", "prior_only"}:
            add(f"offline/val-seed{s}", val, [seed, *vq, "afford.model=none", "skip=online,evaluate"], "offline",
                ("models/vqvae",))
        if "ccrig" in arms:
            add(f"offline/ccrig-seed{s}", ccrig, [seed, *cc, "skip=online,evaluate"], "offline", ("models/ccrig",))
        if "prior_only" in arms:  # practice episodes in the first scene, learned from by no update
            add(f"online/prior_only-seed{s}", ARMS["prior_only"],
                [seed, *vq_goals, f"offline.path={off['val']}", f"online.scene_seeds=[{scenes[0]}]", *every_scene,
                 "evaluate.checkpoints=[online]"], "evaluate", (f"offline/val-seed{s}",))
        for scene in scenes:
            here = [seed, f"online.scene_seeds=[{scene}]", f"evaluate.scene_seeds=[{scene}]", "evaluate.other_scenes=0",
                    tasks]
            if "val" in arms:
                add(f"online/val-{scene}-seed{s}", val, [*here, *vq_goals, f"offline.path={off['val']}"], "evaluate",
                    (f"offline/val-seed{s}",))
            if "ccrig" in arms:
                add(f"online/ccrig-{scene}-seed{s}", ccrig, [*here, *cc, f"offline.path={off['ccrig']}"], "evaluate",
                    (f"offline/ccrig-seed{s}",))
            if "scratch" in arms:
                add(f"online/scratch-{scene}-seed{s}", ARMS["scratch"], [*here, *vq_goals], "evaluate", ("models/vqvae",))
        if "paper" in arms:  # offline only, the ablation: last of its seed (its relabelling samples PixelCNN goals)
            add(f"offline/paper-seed{s}", ARMS["paper"], [seed, *vq_goals, "skip=online", *every_scene,
                                                          "evaluate.checkpoints=[offline]"], "evaluate", ("models/vqvae",))
    if opts.long_steps:
        s, scene = opts.seeds[0], scenes[0]
        add(long_run(opts, scenes), val, [
            f"seed={s}", f"online.scene_seeds=[{scene}]", f"evaluate.scene_seeds=[{scene}]", "evaluate.other_scenes=0",
            tasks, *vq_goals, f"offline.path={out / 'offline' / f'val-seed{s}' / 'offline' / 'model'}",
            f"online.env_steps={opts.long_steps}", f"online.eval_every={max(1, opts.long_steps // 4)}"],
            "evaluate", (f"offline/val-seed{s}",))
    names = {name for name, *_ in runs}
    jobs = []
    for name, cmd, run_dir, last, after in runs:
        def fn(cmd=cmd, run_dir=run_dir, last=last, name=name) -> float:
            if finished(run_dir, last):
                return 0.0
            return run(cmd, logs / f"{name.replace('/', '-')}.log")

        jobs.append((Job(name, fn, tuple(a for a in after if a in names)), run_dir, last))
    return jobs


def long_run(opts: BenchOptions, scenes: list[int]) -> str:
    """The longer practice run's name (its run dir under out_dir)."""
    return f"long/val-{scenes[0]}-seed{opts.seeds[0]}-{opts.long_steps}"


def table_dones(out: Path, seeds: list[int] | None = None) -> list[Path]:
    """DONE.json of every phase of every run of the table: the shared models and, with `seeds`, the runs of those
    seeds only (a table gathered while other seeds run counts what it reports). The longer practice run is none."""
    def counted(run_dir: Path) -> bool:
        if run_dir.parent.name == "long":
            return False
        seed = re.search(r"-seed(\d+)$", run_dir.name)
        return seeds is None or seed is None or int(seed.group(1)) in seeds

    return [d for d in sorted(out.glob("*/*/*/DONE.json")) if counted(d.parents[1])]


def compute_profile(out: Path, seeds: list[int] | None = None) -> dict[str, float]:
    """Wall seconds per phase summed over every val-train run of the table (from their DONE.json),
    whichever invocation ran them: where the time goes."""
    total: dict[str, float] = {}
    for done in table_dones(out, seeds):
        kind, phase = done.parents[2].name, done.parent.name
        seconds = json.loads(done.read_text()).get("seconds")
        if seconds:
            total[f"{kind}/{phase}"] = total.get(f"{kind}/{phase}", 0.0) + float(seconds)
    return dict(sorted(total.items()))


def from_nothing_seconds(out: Path, seeds: list[int] | None = None) -> float:
    """From the first line the prior's collection logged to the last DONE.json of any run: the table's wall
    time from nothing, across every invocation that built it (0 before both exist)."""
    import datetime

    log, dones = out / "models" / "val" / "run.log", table_dones(out, seeds)
    if not log.is_file() or not dones:
        return 0.0
    with open(log) as f:
        first = f.readline()[:23]
    try:
        start = datetime.datetime.strptime(first, "%Y-%m-%d %H:%M:%S,%f").timestamp()
    except ValueError:
        return 0.0
    return max(d.stat().st_mtime for d in dones) - start


def gather(out: Path, opts: BenchOptions, scenes: list[int]) -> tuple[list[dict], list[str]]:
    """One row per (arm, seed, scene, task) that has finished, and the run dirs still missing."""
    rows: list[dict] = []
    missing: list[str] = []

    def results(run_dir: Path) -> dict | None:
        path = run_dir / "evaluate" / "results.json"
        if not path.is_file():
            missing.append(str(run_dir.relative_to(out)))
            return None
        return json.loads(path.read_text())

    def add(arm: str, seed: int, res: dict, phase: str, curve: list | None = None, practised: int | None = None) -> None:
        episodes = res["policies"][phase]["practised"]["episodes"]
        for scene in sorted({e["scene_seed"] for e in episodes}):
            for task in opts.tasks:
                eps = [e for e in episodes if e["scene_seed"] == scene and e["task"] == task]
                if not eps:
                    continue
                rows.append({"arm": arm, "seed": seed, "scene": scene, "task": task, "episodes": len(eps),
                             "horizon": sum(e["success"] for e in eps) / len(eps),
                             "at_stop": (sum(bool(e["success_at_stop"]) for e in eps) / len(eps)
                                         if eps[0].get("success_at_stop") is not None else None),
                             "practised_in": practised,  # the curve is the run's, kept on the row of its scene
                             **({"curve": curve} if curve is not None and scene == practised else {})})

    def curve_of(run_dir: Path) -> list:
        path = run_dir / "online" / "curve.jsonl"
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.is_file() else []

    for s in opts.seeds:
        if "paper" in opts.arms and (res := results(out / "offline" / f"paper-seed{s}")):
            add("paper_offline", s, res, "offline")
        if "prior_only" in opts.arms and (res := results(run_dir := out / "online" / f"prior_only-seed{s}")):
            add("prior_only", s, res, "online", curve_of(run_dir), scenes[0])
        for scene in scenes:
            for arm in ("val", "ccrig", "scratch"):
                if arm not in opts.arms:
                    continue
                run_dir = out / "online" / f"{arm}-{scene}-seed{s}"
                if not (res := results(run_dir)):
                    continue
                if "offline" in res["policies"]:
                    add({"val": "offline", "ccrig": "ccrig_offline"}[arm], s, res, "offline")
                add(arm, s, res, "online", curve_of(run_dir), scene)
    if opts.long_steps and (res := results(run_dir := out / long_run(opts, scenes))):
        add("val_long", opts.seeds[0], res, "online", curve_of(run_dir), scenes[0])
    return rows, missing


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    try:
        opts, overrides, cfgs = parse(argv)
    except ArgsError as e:
        print(f"run.py: error: {e}", file=sys.stderr)
        return 2
    t_start = time.perf_counter()
    out = opts.out_dir.resolve()
    (out / "logs").mkdir(parents=True, exist_ok=True)
    scenes = evaluation_scenes(opts.tasks, opts.scenes)
    print(f"evaluation scenes (first {opts.scenes} from 1,900,000 affording {', '.join(opts.tasks)}): {scenes}")
    jobs = plan(opts, overrides, scenes, out)
    stages: dict[str, float] = {}
    if not opts.gather_only:
        todo = [j for j, run_dir, last in jobs if not finished(run_dir, last)]
        print(f"{len(todo)} of {len(jobs)} runs to go: {', '.join(j.name for j in todo) or 'none'}")
        timings = run_jobs([j for j, *_ in jobs], opts.jobs)
        stages = {group: span(timings, group + "/") for group in ("models", "offline", "online")}
    rows, missing = gather(out, opts, scenes)
    cfg = cfgs["val"]
    results = {
        "commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip(),
        "command": shlex.join([sys.executable, *sys.argv]), "overrides": overrides,
        "options": {k: str(v) for k, v in dataclasses.asdict(opts).items()},
        "recipes": ARMS, "scenes": scenes, "tasks": opts.tasks, "seeds": opts.seeds,
        "settings": {"episodes_per_task": cfg.evaluate.episodes_per_task, "episode_steps": cfg.evaluate.episode_steps,
                     "goal_noise": cfg.evaluate.goal_noise, "stop_at_goal": cfg.evaluate.stop_at_goal,
                     "online_env_steps": cfg.online.env_steps, "curve_episodes": cfg.online.eval_episodes_per_task, "updates_per_env_step": cfg.online.updates_per_env_step,
                     "offline_steps": cfg.offline.steps, "prior_episodes": cfg.data.num_episodes,
                     "start_noise": cfg.sim.start_noise},
        "machine": {"cpus": os.cpu_count(), "load_at_end": os.getloadavg()[0]},
        "stage_seconds": stages, "compute_seconds": compute_profile(out, opts.seeds),
        "from_nothing_seconds": from_nothing_seconds(out, opts.seeds),
        "rows": rows, "missing": missing,
        "total_seconds": time.perf_counter() - t_start,
    }
    opts.json.parent.mkdir(parents=True, exist_ok=True)
    opts.json.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {opts.json}" + (f" ({len(missing)} runs missing: partial)" if missing else ""))
    return subprocess.call([sys.executable, str(Path(__file__).with_name("report.py")), str(opts.json), "--doc",
                            str(opts.doc)], cwd=ROOT)


if __name__ == "__main__":
    raise SystemExit(main())
