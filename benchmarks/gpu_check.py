"""The GPU check: on a CUDA machine, in under 10 minutes, every GPU figure of docs/benchmarks.md as JSON.

    benchmarks/gpu_check.sh OUT_DIR            # on a GPU machine (device=cuda throughout)
    benchmarks/gpu_check.sh OUT_DIR --dry      # anywhere, tiny sizes on the CPU: the script works

Steps, each with its own time limit (the sum stays under 10 minutes; 6x that with --dry), each recorded in
OUT_DIR/gpu_check.json with its command, exit status and seconds, whether or not it succeeds:

1. `env`: the GPU (nvidia-smi), torch and CUDA versions, native bf16;
2. `bench`: benchmarks/bench_device.py --device cuda: AWAC updates/s at the paper's sizes (batch 1024,
   fixed and sampled batches), the relabelling sampler, VQ-VAE training images/s, PixelCNN training
   pairs/s and seconds for 64 goals -> OUT_DIR/bench_device.json;
3. `quickstart`: val-train recipe=quickstart device=cuda (evaluation reduced to fit), then
   `quickstart_cpu_eval`: val-eval of its GPU-trained policy with device=cpu (checkpoints are CPU tensors);
4. `headline`: benchmarks/headline/run.py at reduced size (one task, one seed) with device=cuda ->
   OUT_DIR/headline.json and OUT_DIR/headline.md (the product's docs/headline.md is left alone).

The figures to compare with the targets (AWAC >= 1,000 updates/s at batch 1024, VQ-VAE >= 20,000
images/s, the headline table from nothing <= 15 min) are gathered under "figures".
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

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable

QUICKSTART = ["evaluate.episodes_per_task=5", "evaluate.other_scenes=1", "data.workers=8"]
"""The quickstart, its evaluation reduced (10 -> 5 goals per task, 2 -> 1 other scene) to fit the check."""

HEADLINE = ["tasks=open_drawer", "seeds=0", "scenes=1", "jobs=3", "data.num_episodes=400", "data.workers=4",
            "represent.steps=500", "afford.steps=300", "offline.steps=3000", "online.env_steps=375",
            "evaluate.episodes_per_task=10"]
"""The headline table at reduced size: one task, one scene, one seed, a tenth of the prior data and of the offline
updates."""

TINY = ["data.num_episodes=3", "data.workers=1", "data.max_steps=10", "represent.steps=2", "represent.batch_size=8",
        "represent.first_channels=8", "represent.hidden_channels=16", "afford.steps=2", "afford.batch_size=4",
        "afford.channels=16", "afford.num_layers=2", "offline.steps=2", "offline.batch_size=64",
        "offline.epsilon_scale=0",  # a 2-step VQ-VAE maps neighbouring frames alike: no latent step to scale
        "online.env_steps=6", "online.episode_steps=6", "online.eval_episodes_per_task=1", "online.goal_pool=2",
        "evaluate.episodes_per_task=1", "evaluate.episode_steps=6"]
"""--dry: every network and budget tiny (the smoke recipe's sizes), for a check of the script on the CPU."""


def step(name: str, cmd: list[str], limit: int, out: Path, record: dict) -> int:
    """Run `cmd` with a time limit, its output in OUT/logs/<name>.log; record its status and seconds."""
    log = out / "logs" / f"{name}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    t = time.perf_counter()
    with open(log, "w") as f:
        f.write("$ " + shlex.join(cmd) + "\n")
        f.flush()
        try:
            rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT, timeout=limit).returncode
        except subprocess.TimeoutExpired:
            rc = 124
    record["steps"][name] = {"command": shlex.join(cmd), "rc": rc, "seconds": round(time.perf_counter() - t, 1),
                             "limit_s": limit, "log": str(log)}
    print(f"gpu_check: {name}: exit {rc} in {record['steps'][name]['seconds']} s (log {log})", flush=True)
    (out / "gpu_check.json").write_text(json.dumps(record, indent=2) + "\n")
    return rc


def environment(device: str) -> dict:
    import torch

    info = {"torch": torch.__version__, "cuda": torch.version.cuda, "cuda_available": torch.cuda.is_available(),
            "device": device}
    if torch.cuda.is_available():
        info.update(gpu=torch.cuda.get_device_name(0), gpus=torch.cuda.device_count(),
                    bf16=torch.cuda.is_bf16_supported(including_emulation=False),
                    memory_gib=round(torch.cuda.get_device_properties(0).total_memory / 2**30, 1))
        try:
            info["nvidia_smi"] = subprocess.run(["nvidia-smi", "--query-gpu=name,driver_version,memory.total",
                                                 "--format=csv,noheader"], capture_output=True, text=True,
                                                timeout=20).stdout.strip()
        except (OSError, subprocess.TimeoutExpired):
            pass
    return info


def _json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def figures(out: Path) -> dict:
    """The figures the targets are read against, from what the steps wrote."""
    fig: dict = {}
    bench = _json(out / "bench_device.json") or {}
    awac = bench.get("awac", {})
    for prec in ("fp32", "bf16"):
        if isinstance(awac.get(prec), dict):
            fig[f"awac_updates_per_s_{prec}_sampled"] = awac[prec]["updates_per_s_sampled"]
            fig[f"awac_updates_per_s_{prec}_fixed"] = awac[prec]["updates_per_s_fixed_batch"]
    if "vqvae" in bench:
        fig["vqvae_train_images_per_s"] = bench["vqvae"]["train_images_per_s"]
    if "pixelcnn" in bench:
        fig["pixelcnn_train_pairs_per_s"] = bench["pixelcnn"]["train_pairs_per_s"]
    if "sampler" in bench:
        fig["sampler_batches_per_s"] = bench["sampler"]["batches_per_s"]
    run = out / "runs" / "quickstart"
    phases = {p: (_json(run / p / "DONE.json") or {}).get("seconds") for p in
              ("collect", "represent", "afford", "offline", "online", "evaluate")}
    if any(v is not None for v in phases.values()):
        fig["quickstart_phase_seconds"] = phases
    headline = _json(out / "headline.json")
    if headline:
        fig["headline_reduced_total_seconds"] = headline.get("from_nothing_seconds")
    return fig


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="folder for the JSON, the logs and the runs (e.g. $OUT)")
    ap.add_argument("--dry", action="store_true", help="tiny sizes on the CPU: checks the script, measures nothing")
    ap.add_argument("--only", default="bench,quickstart,headline", help="a comma-separated subset of the steps "
                    "bench, quickstart (with its CPU evaluation), headline; the JSON keeps earlier steps' records")
    args = ap.parse_args(argv)
    only = set(args.only.split(","))
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    device = "cpu" if args.dry else "cuda"
    earlier = _json(out / "gpu_check.json") or {}
    partial = only != {"bench", "quickstart", "headline"}  # a rerun of some steps keeps the others' records
    record: dict = {"dry": args.dry, "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                    "env": environment(device), "steps": earlier.get("steps", {}) if partial else {}}
    t0 = time.perf_counter()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    os.environ.update(env)

    slack = 6 if args.dry else 1  # --dry checks the script on a (maybe busy) CPU: no time budget to prove
    bench = [PY, "benchmarks/bench_device.py", f"--device={device}", f"--out={out / 'bench_device.json'}"]
    if "bench" in only:
        step("bench", bench + (["--tiny", "--rounds=2"] if args.dry else ["--rounds=5"]), 150 * slack, out, record)

    train = [PY, "-m", "val_lerobot.cli.train", f"device={device}"]
    qs_dir = out / "runs" / "quickstart"
    qs = train + (["recipe=smoke"] if args.dry else ["recipe=quickstart", *QUICKSTART]) + [f"run_dir={qs_dir}"]
    if "quickstart" in only and step("quickstart", qs, 200 * slack, out, record) == 0:
        ev = [PY, "-m", "val_lerobot.cli.eval", f"policy={qs_dir / 'online' / 'model'}", "device=cpu",
              "scene_seeds=1000000", f"episodes_per_task={1 if args.dry else 2}", "episode_steps=" +
              ("6" if args.dry else "65"), f"out={out / 'quickstart_cpu_eval.json'}"]
        step("quickstart_cpu_eval", ev, 60 * slack, out, record)

    hl = [PY, "benchmarks/headline/run.py", f"out_dir={out / 'runs' / 'headline'}",
          f"json={out / 'headline.json'}", f"doc={out / 'headline.md'}", f"device={device}"]
    hl += ["tasks=open_drawer", "seeds=0", "scenes=1", "jobs=2", *TINY] if args.dry else HEADLINE
    if "headline" in only:
        step("headline", hl, 170 * slack, out, record)

    record["figures"] = figures(out)
    record["total_seconds"] = round(time.perf_counter() - t0, 1)
    (out / "gpu_check.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record["figures"], indent=2))
    print(f"gpu_check: {out / 'gpu_check.json'} ({record['total_seconds']} s)")
    return 0 if all(s["rc"] == 0 for s in record["steps"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
