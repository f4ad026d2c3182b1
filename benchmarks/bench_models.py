"""Throughput of VAL's models on this CPU: VQ-VAE training / encoding, PixelCNN training / sampling.

    .venv/bin/python benchmarks/bench_models.py [--threads 2] [--iters 5] [--out results.json]

Prints one line per measurement and a JSON summary: images/s, frames/s, pairs/s, seconds for 64
goals, FLOPs per item (counted with torch.utils.flop_counter) and the fraction of the machine's
measured matmul peak (fp32 ~330 GFLOP/s, bf16 ~1,430 GFLOP/s on 2 threads). Paper sizes
throughout. Naive PixelCNN sampling is estimated from one full pass x 144.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import time

import torch
from torch.utils.flop_counter import FlopCounterMode

from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T, OBS_IMAGE
from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

PEAK = {"fp32": 330e9, "bf16": 1430e9}
"""Measured 2-thread matmul peak of this machine (PLATFORM_NOTES.md), FLOP/s."""


def _autocast(bf16: bool):
    return torch.autocast("cpu", dtype=torch.bfloat16) if bf16 else contextlib.nullcontext()


def _flops(fn) -> int:
    with FlopCounterMode(display=False) as counter:
        fn()
    return counter.get_total_flops()


def _rate(fn, items: int, iters: int) -> float:
    """Items/s of the fastest of `iters` single calls after a warm-up call.

    Best-of rather than mean: on the shared machine other processes steal whole time slices,
    and the fastest call is the closest to what the code does on an idle core pair.
    """
    fn()  # warm-up (oneDNN primitive creation)
    best = float("inf")
    for _ in range(iters):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return items / best


def bench_vqvae(iters: int) -> dict:
    out: dict = {}
    x = torch.rand(128, 3, 48, 48)
    frames = torch.rand(512, 3, 48, 48)
    for bf16 in (False, True):
        prec = "bf16" if bf16 else "fp32"
        torch.manual_seed(0)
        p = VQVAEPolicy(VQVAEConfig(device="cpu", bf16=bf16))
        opt = torch.optim.Adam(p.parameters(), lr=1e-3)

        def step():
            loss, _ = p.forward({OBS_IMAGE: x})
            opt.zero_grad()
            loss.backward()
            opt.step()

        p.train()
        train_flops = _flops(step) / len(x)
        ips = _rate(step, len(x), iters)
        p.eval()
        enc_flops = _flops(lambda: p.encode_indices(frames[:8])) / 8
        fps = _rate(lambda: p.encode_indices(frames), len(frames), iters)
        out[prec] = {
            "train_images_per_s": ips,
            "train_flop_per_image": train_flops,
            "train_fraction_of_peak": ips * train_flops / PEAK[prec],
            "encode_frames_per_s": fps,
            "encode_flop_per_frame": enc_flops,
            "encode_fraction_of_peak": fps * enc_flops / PEAK[prec],
        }
        with torch.no_grad():
            out["forward_flop_per_image"] = _flops(lambda: p.model.decode(p.model.encode_continuous(frames[:8]))) / 8
        print(f"vqvae {prec}: train {ips:7.0f} img/s ({train_flops / 1e9:.2f} GFLOP/img, "
              f"{out[prec]['train_fraction_of_peak']:.0%} of peak) | encode {fps:7.0f} frames/s "
              f"({enc_flops / 1e9:.3f} GFLOP/frame, {out[prec]['encode_fraction_of_peak']:.0%} of peak)", flush=True)
    return out


def bench_pixelcnn(iters: int) -> dict:
    out: dict = {}
    g = torch.Generator().manual_seed(0)
    codes = torch.randint(0, 512, (32, 2, 12, 12), generator=g)
    batch = {LATENT_CODES_0: codes[:, 0], LATENT_CODES_T: codes[:, 1]}
    x0 = torch.rand(64, 3, 48, 48, generator=g)
    for bf16 in (False, True):
        prec = "bf16" if bf16 else "fp32"
        torch.manual_seed(0)
        p = PixelCNNPolicy(PixelCNNConfig(device="cpu", bf16=bf16))
        opt = torch.optim.Adam(p.get_optim_params(), lr=3e-4)

        def step():
            loss, _ = p.forward(batch)
            opt.zero_grad()
            loss.backward()
            opt.step()

        p.train()
        train_flops = _flops(step) / 32
        pps = _rate(step, 32, iters)
        out[prec] = {
            "train_pairs_per_s": pps,
            "train_flop_per_pair": train_flops,
            "train_fraction_of_peak": pps * train_flops / PEAK[prec],
        }
        print(f"pixelcnn {prec}: train {pps:6.1f} pairs/s ({train_flops / 1e9:.2f} GFLOP/pair, "
              f"{out[prec]['train_fraction_of_peak']:.0%} of peak)", flush=True)
    p = PixelCNNPolicy(PixelCNNConfig(device="cpu")).eval()
    codes_0 = p.vqvae.encode_indices(x0)
    z0 = p.vqvae.indices_to_grid(codes_0)
    with torch.no_grad():
        pass_flops = _flops(lambda: p.model(codes_0[:1], z0[:1]))
        sample_flops = _flops(lambda: p.model.sample(z0[:1], generator=torch.Generator().manual_seed(0)))
    for prec in ("fp32", "bf16"):
        with _autocast(prec == "bf16"):
            p.sample_goals(x0[:2], seed=0)  # warm-up
            times = []
            for k in range(iters):
                t = time.perf_counter()
                goals = p.sample_goals(x0, seed=k)
                times.append(time.perf_counter() - t)
        best = min(times)
        out[f"sample64_{prec}_s"] = best
        out[f"sample64_{prec}_s_all"] = times
        print(f"pixelcnn sample 64 goals ({prec}, cached incremental): best {best:.2f} s of {times}", flush=True)
    with torch.no_grad():
        t = time.perf_counter()
        p.model(codes_0, z0)
        full_pass_s = time.perf_counter() - t
    out.update({
        "goals_shape": list(goals["z"].shape),
        "full_pass_flop_per_goal": pass_flops,
        "incremental_sample_flop_per_goal": sample_flops,
        "naive_sample_flop_per_goal": 144 * pass_flops,
        "naive_sample64_s_estimate": 144 * full_pass_s,
        "sample64_fraction_of_peak_fp32": 64 * sample_flops / out["sample64_fp32_s"] / PEAK["fp32"],
    })
    print(f"pixelcnn: full pass {pass_flops / 1e9:.2f} GFLOP/goal; incremental sampler "
          f"{sample_flops / 1e9:.2f} GFLOP/goal; naive 64 goals ~ {144 * full_pass_s:.1f} s "
          f"(144 x one batch-64 pass of {full_pass_s:.2f} s)", flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2, help="torch intra-op threads (machine has 2 cores)")
    ap.add_argument("--iters", type=int, default=5, help="timed iterations per measurement")
    ap.add_argument("--out", default=None, help="also write the JSON summary to this file")
    ap.add_argument("--parts", default="vqvae,pixelcnn", help="comma-separated subset of: vqvae, pixelcnn")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()
    parts = set(args.parts.split(","))
    res: dict = {"threads": args.threads}
    if "vqvae" in parts:
        res["vqvae"] = bench_vqvae(args.iters)
    if "pixelcnn" in parts:
        res["pixelcnn"] = bench_pixelcnn(args.iters)
    res["loadavg_1min_before_after"] = [load_before[0], os.getloadavg()[0]]
    text = json.dumps(res, indent=2)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
