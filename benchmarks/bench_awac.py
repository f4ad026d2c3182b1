"""AWAC update speed at the paper's sizes, side by side with d3rlpy's AWAC; and bf16 vs fp32 learning.

    .venv/bin/python benchmarks/bench_awac.py [--rounds 5] [--updates 20] [--learning-updates 1500]

Sizes (VAL Table IV): batch 1024, z and z_g 720-d each (1440-d input), action 4, policy MLP
[256]x4, twin Q MLP [256, 256]. Variants, timed in interleaved rounds in one run (medians):

- val_awac bf16 / fp32: `AWACUpdater.step` on a fixed batch (autocast on / off);
- val_awac bf16 + sampling: the same, each batch drawn and relabelled from a 100k-frame buffer;
- val_awac fp32, no critics: `policy.critic=False`, goal-conditioned behaviour cloning (the beta -> inf
  limit) with the critics skipped;
- d3rlpy AWAC: `AWAC.impl.update` on a prebuilt `TorchMiniBatch` (no numpy conversion), at the
  same sizes, in a separate venv (`.venv-bench`, d3rlpy installed there only), driven over a pipe.

FLOPs per update are counted with torch's FlopCounterMode (matmuls, forward and backward); the
matmul peak is measured in the same run (a 1024 x 1440 x 512 GEMM). The learning check trains the
paper-size networks on a point mass embedded isometrically in 720-d latents, once in fp32 and
once under bf16 autocast from the same seed, and compares loss curves and goal-reaching success.
Writes JSON to --out (default: outputs/bench_awac.json) and prints a Markdown summary.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
B, D, A = 1024, 720, 4
POLICY_HIDDEN, Q_HIDDEN = [256] * 4, [256, 256]


def gemm_peak(dtype: torch.dtype, reps: int = 20) -> float:
    """GFLOP/s of a (1024 x 1440) @ (1440 x 512) matmul in `dtype`."""
    a, b = torch.randn(1024, 1440, dtype=dtype), torch.randn(1440, 512, dtype=dtype)
    for _ in range(3):
        a @ b
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(reps):
            a @ b
        best = min(best, (time.perf_counter() - t) / reps)
    return 2 * 1024 * 1440 * 512 / best / 1e9


def count_flops(fn) -> int:
    from torch.utils.flop_counter import FlopCounterMode

    with FlopCounterMode(display=False) as counter:
        fn()
    return int(counter.get_total_flops())


# ============================================================================ d3rlpy worker


def d3rlpy_worker() -> None:
    """Runs inside .venv-bench: builds d3rlpy's AWAC at the paper's sizes, answers timing requests."""
    import d3rlpy
    from d3rlpy.models.encoders import VectorEncoderFactory
    from d3rlpy.torch_utility import TorchMiniBatch

    cfg = d3rlpy.algos.AWACConfig(
        actor_encoder_factory=VectorEncoderFactory(hidden_units=POLICY_HIDDEN),
        critic_encoder_factory=VectorEncoderFactory(hidden_units=Q_HIDDEN),
        batch_size=B, n_critics=2, lam=0.3,
    )
    algo = cfg.create(device="cpu:0")
    algo.create_impl((2 * D,), A)
    g = torch.Generator().manual_seed(0)
    batch = TorchMiniBatch(
        observations=torch.randn(B, 2 * D, generator=g), actions=torch.rand(B, A, generator=g) * 2 - 1,
        rewards=-torch.ones(B, 1), next_observations=torch.randn(B, 2 * D, generator=g),
        next_actions=torch.zeros(B, A), returns_to_go=torch.zeros(B, 1), terminals=torch.zeros(B, 1),
        intervals=torch.ones(B, 1), device="cpu:0",
    )
    step = 0

    def update() -> None:
        nonlocal step
        algo.impl.update(batch, step)
        step += 1

    print(json.dumps({"ready": True, "d3rlpy": d3rlpy.__version__, "torch": torch.__version__,
                      "threads": torch.get_num_threads()}), flush=True)
    for line in sys.stdin:
        cmd, *rest = line.split()
        if cmd == "time":
            n = int(rest[0])
            t = time.perf_counter()
            for _ in range(n):
                update()
            print(json.dumps({"seconds": time.perf_counter() - t}), flush=True)
        elif cmd == "flops":
            print(json.dumps({"flops": count_flops(update)}), flush=True)
        elif cmd == "quit":
            return


class D3rlpyClient:
    def __init__(self, python: Path, threads: int):
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        self.proc = subprocess.Popen([str(python), __file__, "--worker-d3rlpy", "--threads", str(threads)],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
        self.info = self._read()

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the d3rlpy worker exited (is d3rlpy installed in .venv-bench?)")
        return json.loads(line)

    def ask(self, cmd: str) -> dict:
        self.proc.stdin.write(cmd + "\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        self.proc.stdin.write("quit\n")
        self.proc.stdin.flush()
        self.proc.wait(timeout=30)


# ============================================================================ our variants


def make_ours(bf16: bool, seed: int = 0, action_dim: int = A, **cfg_kwargs):
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.rl import AWACUpdater

    torch.manual_seed(seed)
    cfg = AWACConfig(device="cpu", bf16=bf16, latent_dim=D, action_dim=action_dim, policy_hidden=POLICY_HIDDEN,
                     q_hidden=Q_HIDDEN, batch_size=B, **cfg_kwargs)
    return AWACUpdater(AWACPolicy(cfg))


def fixed_batch() -> dict[str, torch.Tensor]:
    from val_lerobot.constants import ACTION, DONE, GOAL_LATENT, NEXT_OBS_LATENT, OBS_LATENT, REWARD

    g = torch.Generator().manual_seed(0)
    return {OBS_LATENT: torch.randn(B, D, generator=g), NEXT_OBS_LATENT: torch.randn(B, D, generator=g),
            GOAL_LATENT: torch.randn(B, D, generator=g), ACTION: torch.rand(B, A, generator=g) * 2 - 1,
            REWARD: -torch.ones(B), DONE: torch.zeros(B)}


def buffer_sampler(frames: int = 100_000, episode_len: int = 50):
    """A 100k-frame buffer of 720-d latents; the paper-text relabelling mix, affordance goals drawn
    from stored frames (standing in for PixelCNN samples, which are presampled in VAL)."""
    from val_lerobot.rl import LatentReplayBuffer, RelabelConfig, TransitionSampler

    g = torch.Generator().manual_seed(0)
    z = torch.randn(frames, D, generator=g)
    ep = torch.arange(frames) // episode_len
    buf = LatentReplayBuffer.from_arrays(z, ep, torch.rand(frames, A, generator=g) * 2 - 1, capacity=frames)
    bank = z[torch.randint(0, frames, (5000,), generator=g)]

    def affordance(z0):
        return bank[torch.randint(0, len(bank), (z0.shape[0],), generator=g)]

    return TransitionSampler(buf, B, RelabelConfig(), affordance=affordance, generator=g)


def time_ours(updater, n: int, batch=None, sampler=None) -> float:
    t = time.perf_counter()
    for _ in range(n):
        updater.step(sampler.sample() if sampler is not None else batch)
    return time.perf_counter() - t


# ============================================================================ learning check


def learning_check(n_updates: int, batch_size: int = 256, log_every: int = 100, seeds: tuple[int, ...] = (0, 1)) -> dict:
    """Paper-size networks on a point mass in 720-d latent space, fp32 vs bf16, same seed and data.

    Batch 256 (the paper's is 1024) keeps the check to a minute or two; the per-sample arithmetic,
    which is what bf16 changes, is the same at any batch size."""
    from val_lerobot.constants import GOAL_LATENT, OBS_LATENT
    from val_lerobot.rl import LatentReplayBuffer, RelabelConfig, RewardConfig, TransitionSampler
    from val_lerobot.rl.toy import PointMass, random_actor

    radius = 0.15
    out: dict = {"n_updates": n_updates, "batch_size": batch_size, "radius": radius, "episodes": 400,
                 "episode_len": 25, "seeds": list(seeds), "runs": []}
    for seed in seeds:
        pm = PointMass(latent_dim=D, seed=seed)
        for name, bf16 in (("fp32", False), ("bf16", True)):
            gen = torch.Generator().manual_seed(seed)
            data = pm.random_data(400, 25, gen)
            buf = LatentReplayBuffer.from_arrays(data["z"], data["episode_index"], data["actions"])
            sampler = TransitionSampler(buf, batch_size, RelabelConfig(keep=0.0, future=0.7, affordance=0.0, rollout=0.3),
                                        RewardConfig(epsilon=radius), generator=gen)
            # Note: lr 1e-3 (paper 3e-4) so that the check learns within a benchmark's minutes,
            # and 2-d actions: the point mass has no dz or gripper.
            updater = make_ours(bf16, seed=seed, action_dim=2, policy_lr=1e-3, q_lr=1e-3)
            policy = updater.policy
            curve = []
            t = time.perf_counter()
            for i in range(0, n_updates, log_every):
                sums: dict[str, float] = {}
                for _ in range(log_every):
                    stats = updater.step(sampler.sample())
                    for k in ("loss_q", "loss_pi", "q_mean"):
                        sums[k] = sums.get(k, 0.0) + float(stats[k])
                curve.append({"updates": i + log_every, **{k: v / log_every for k, v in sums.items()}})
            seconds = time.perf_counter() - t

            def act(z, z_g, policy=policy):
                return policy.select_action({OBS_LATENT: z, GOAL_LATENT: z_g}, deterministic=True)

            success = pm.success_rate(act, 1000, 30, radius, torch.Generator().manual_seed(123 + seed))
            out["runs"].append({"precision": name, "seed": seed, "curve": curve, "success": success, "seconds": seconds})
            print(f"  learning seed {seed} {name}: success {success:.3f}, final loss_q {curve[-1]['loss_q']:.4f}, "
                  f"loss_pi {curve[-1]['loss_pi']:.3f} ({seconds:.0f} s)", flush=True)
        out.setdefault("random_success", []).append(pm.success_rate(
            random_actor(torch.Generator().manual_seed(7)), 1000, 30, radius, torch.Generator().manual_seed(123 + seed)))
    return out


# ============================================================================ main


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="interleaved timing rounds (medians reported)")
    ap.add_argument("--updates", type=int, default=20, help="updates per variant per round")
    ap.add_argument("--threads", type=int, default=torch.get_num_threads(), help="intra-op threads (all variants)")
    ap.add_argument("--learning-updates", type=int, default=1000, help="updates per precision in the learning check (0: skip)")
    ap.add_argument("--learning-batch", type=int, default=256, help="batch size of the learning check")
    ap.add_argument("--bench-python", type=Path, default=ROOT / ".venv-bench" / "bin" / "python",
                    help="python of the separate venv that has d3rlpy")
    ap.add_argument("--no-d3rlpy", action="store_true", help="skip the d3rlpy side")
    ap.add_argument("--out", type=Path, default=ROOT / "outputs" / "bench_awac.json")
    ap.add_argument("--report", type=Path, help="only print the Markdown summary of a saved JSON")
    ap.add_argument("--worker-d3rlpy", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.report:
        res = json.loads(args.report.read_text())
        add_speedups(res)
        print(markdown(res))
        return
    torch.set_num_threads(args.threads)
    if args.worker_d3rlpy:
        return d3rlpy_worker()

    res: dict = {"command": " ".join([Path(sys.executable).name, *sys.argv]), "threads": args.threads,
                 "torch": torch.__version__, "cpu_count": os.cpu_count(), "load_avg_start": os.getloadavg()}
    res["peak_gflops"] = {"fp32": gemm_peak(torch.float32), "bf16": gemm_peak(torch.bfloat16)}
    print(f"matmul peak: fp32 {res['peak_gflops']['fp32']:.0f}, bf16 {res['peak_gflops']['bf16']:.0f} GFLOP/s", flush=True)

    batch = fixed_batch()
    ours = {"val_awac bf16": (make_ours(True), None), "val_awac fp32": (make_ours(False), None),
            "val_awac bf16 + sampling": (make_ours(True), buffer_sampler()),
            "val_awac fp32, no critics": (make_ours(False, critic=False), None)}
    # Counted on the fp32 updater: the arithmetic is the same under bf16, but FlopCounterMode misses
    # some of the backward matmuls that autocast dispatches (measured: 8.2 vs 9.8 GFLOP).
    updater_fp32 = ours["val_awac fp32"][0]
    bc = ours["val_awac fp32, no critics"][0]
    res["flops_per_update"] = {"val_awac": count_flops(lambda: updater_fp32.step(batch)),
                               "val_awac, no critics": count_flops(lambda: bc.step(batch))}
    client = None if args.no_d3rlpy else D3rlpyClient(args.bench_python, args.threads)
    if client is not None:
        res["d3rlpy_env"] = client.info
        res["flops_per_update"]["d3rlpy"] = client.ask("flops")["flops"]
    for upd, sampler in ours.values():  # warm-up
        time_ours(upd, 3, batch, sampler)
    if client is not None:
        client.ask("time 3")

    names = [*ours, *([] if client is None else ["d3rlpy AWAC"])]
    times: dict[str, list[float]] = {k: [] for k in names}
    for r in range(args.rounds):
        for name in names[r % len(names):] + names[: r % len(names)]:  # rotate: no variant always first
            if name == "d3rlpy AWAC":
                times[name].append(args.updates / client.ask(f"time {args.updates}")["seconds"])
            else:
                upd, sampler = ours[name]
                times[name].append(args.updates / time_ours(upd, args.updates, batch, sampler))
        print(f"round {r + 1}/{args.rounds}: " + ", ".join(f"{k} {v[-1]:.1f}/s" for k, v in times.items()), flush=True)
    if client is not None:
        client.close()
    res["load_avg_end"] = os.getloadavg()

    speed = {}
    for name, v in times.items():
        ups = statistics.median(v)
        flops = res["flops_per_update"][flops_key(name)]
        precision = "bf16" if "bf16" in name else "fp32"
        speed[name] = {"updates_per_s": ups, "all_rounds": v, "gflops_per_s": ups * flops / 1e9,
                       "fraction_of_peak": ups * flops / 1e9 / res["peak_gflops"][precision],
                       "fraction_of_notes_peak": ups * flops / 1e9 / {"fp32": 330.0, "bf16": 1430.0}[precision]}
    res["speed"] = speed
    add_speedups(res)

    if args.learning_updates:
        res["learning"] = learning_check(args.learning_updates, args.learning_batch)

    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2))
    print(markdown(res))


def flops_key(variant: str) -> str:
    """The entry of res["flops_per_update"] that counts `variant`'s arithmetic."""
    if variant.startswith("d3rlpy"):
        return "d3rlpy"
    return "val_awac, no critics" if "no critics" in variant else "val_awac"


def add_speedups(res: dict) -> None:
    """Speed-ups over d3rlpy: ratio of medians, and the median of per-round ratios (the rounds run
    back to back, so a round's ratio is taken under one load)."""
    speed = res["speed"]
    if "d3rlpy AWAC" not in speed:
        return
    base = speed["d3rlpy AWAC"]
    res["speedup_vs_d3rlpy"] = {k: v["updates_per_s"] / base["updates_per_s"] for k, v in speed.items()}
    res["speedup_vs_d3rlpy_per_round_median"] = {
        k: statistics.median(a / b for a, b in zip(v["all_rounds"], base["all_rounds"])) for k, v in speed.items()}


def markdown(res: dict) -> str:
    lines = [f"threads {res['threads']}, torch {res['torch']}, load average {res['load_avg_start'][0]:.1f} -> "
             f"{res['load_avg_end'][0]:.1f}; matmul peak measured in the run: fp32 "
             f"{res['peak_gflops']['fp32']:.0f}, bf16 {res['peak_gflops']['bf16']:.0f} GFLOP/s", "",
             "| variant | updates/s (median) | rounds | GFLOP/update | GFLOP/s | of run peak | of notes peak | "
             "vs d3rlpy (ratio of medians; median of per-round ratios) |",
             "|---|---|---|---|---|---|---|---|"]
    for name, s in res["speed"].items():
        flops = res["flops_per_update"].get(flops_key(name), res["flops_per_update"]["val_awac"]) / 1e9
        vs = res.get("speedup_vs_d3rlpy", {}).get(name)
        vs_round = res.get("speedup_vs_d3rlpy_per_round_median", {}).get(name)
        lines.append(f"| {name} | {s['updates_per_s']:.1f} | {', '.join(f'{x:.1f}' for x in s['all_rounds'])} | "
                     f"{flops:.2f} | {s['gflops_per_s']:.0f} | {s['fraction_of_peak']:.0%} | "
                     f"{s['fraction_of_notes_peak']:.0%} | {'' if vs is None else f'{vs:.2f}x; {vs_round:.2f}x'} |")
    if "learning" in res:
        L = res["learning"]
        chance = ", ".join(f"{x:.1%}" for x in L["random_success"])
        lines += ["", f"Learning check ({L['n_updates']} updates of batch {L['batch_size']} per run, paper-size networks, "
                  f"point mass in 720-d latents, success radius {L['radius']}, 1000 start/goal pairs per run; "
                  f"random actions: {chance}):", "",
                  "| seed | precision | success | loss_q (first -> last 100) | loss_pi (first -> last 100) | seconds |",
                  "|---|---|---|---|---|---|"]
        for run in L["runs"]:
            c = run["curve"]
            lines.append(f"| {run['seed']} | {run['precision']} | {run['success']:.1%} | {c[0]['loss_q']:.3f} -> "
                         f"{c[-1]['loss_q']:.3f} | {c[0]['loss_pi']:.3f} -> {c[-1]['loss_pi']:.3f} | {run['seconds']:.0f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
