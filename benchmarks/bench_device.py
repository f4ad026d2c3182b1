"""Training speed on one device (`--device cpu|cuda[:N]`): AWAC updates, the relabelling sampler,
VQ-VAE training and PixelCNN training and sampling, at the paper's sizes (or `--tiny` ones).

    python benchmarks/bench_device.py --device cuda --out outputs/bench_device_cuda.json
    python benchmarks/bench_device.py --device cpu --parts sampler --threads 1     # the sampler alone
    python benchmarks/bench_device.py --device cpu --tiny                          # seconds: the script works

Parts (rates are the median of `--rounds` timed rounds after a warm-up; CUDA is synchronised
before every clock read):

- sampler: `TransitionSampler.sample()` batches/s from a 100k-frame `LatentReplayBuffer` on the device
  (batch 1024, 720-d latents, the paper text's relabelling mix, affordance goals from a `GoalPool`);
- awac: `AWACUpdater.step` updates/s at the paper's sizes (policy [256]x4, twin Q [256, 256]), on a
  fixed batch and on batches drawn by that sampler, bf16 autocast where the device has native bf16;
- vqvae: paper-size VQ-VAE training images/s (batch 128, augmentations on, bf16 where native);
- pixelcnn: paper-size conditional PixelCNN training pairs/s (batch 32) and seconds for 64 goals.

Writes one JSON object (the device's name, torch version, every rate) to --out and prints it.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import torch

from val_lerobot import constants as K


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def _rate(fn, items: int, n: int, rounds: int, device: torch.device) -> float:
    """Median items/s over `rounds` rounds of `n` calls of fn, after one warm-up round."""
    for _ in range(max(1, n // 4)):
        fn()
    _sync(device)
    rates = []
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        _sync(device)
        rates.append(items * n / (time.perf_counter() - t))
    return statistics.median(rates)


def make_sampler(device, frames: int, batch: int, latent_dim: int, action_dim: int = 4):
    from val_lerobot.rl import LatentReplayBuffer, RelabelConfig, TransitionSampler
    from val_lerobot.rl.goal_pool import GoalPool

    g = torch.Generator().manual_seed(0)
    episode_len = 50
    z = torch.randn(frames, latent_dim, generator=g)
    ep = torch.arange(frames) // episode_len
    on = {} if device.type == "cpu" else {"device": device}  # on the CPU: also runs on a checkout from before `device`
    buf = LatentReplayBuffer.from_arrays(z, ep, torch.rand(frames, action_dim, generator=g) * 2 - 1,
                                         capacity=frames, **on)
    firsts = torch.arange(0, frames, episode_len)
    goals = z[torch.randint(0, frames, (len(firsts), 4), generator=g)]
    pool = GoalPool(z[firsts], goals, g)
    pool = pool.to(device) if on else pool
    return TransitionSampler(buf, batch, RelabelConfig(), affordance=pool, generator=g)


def bench_sampler(device, tiny: bool, rounds: int) -> dict:
    frames, batch = (2_000, 64) if tiny else (100_000, 1024)
    sampler = make_sampler(device, frames, batch, 720)
    n = 5 if tiny else 50
    return {"frames": frames, "batch_size": batch, "batches_per_s": _rate(sampler.sample, 1, n, rounds, device)}


def bench_awac(device, tiny: bool, rounds: int) -> dict:
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.common.precision import use_bf16
    from val_lerobot.rl import AWACUpdater

    B, hidden, q_hidden = (64, [32] * 2, [32, 32]) if tiny else (1024, [256] * 4, [256, 256])
    D, A = 720, 4
    out: dict = {"batch_size": B, "policy_hidden": hidden, "q_hidden": q_hidden}
    sampler = make_sampler(device, 2_000 if tiny else 100_000, B, D, A)
    g = torch.Generator().manual_seed(0)
    fixed = {K.OBS_LATENT: torch.randn(B, D, generator=g), K.NEXT_OBS_LATENT: torch.randn(B, D, generator=g),
             K.GOAL_LATENT: torch.randn(B, D, generator=g), K.ACTION: torch.rand(B, A, generator=g) * 2 - 1,
             K.REWARD: -torch.ones(B), K.DONE: torch.zeros(B)}
    fixed = {k: v.to(device) for k, v in fixed.items()}
    n = 5 if tiny else 100
    for bf16 in (False, True):
        prec = "bf16" if bf16 else "fp32"
        if bf16 and not use_bf16(True, device):
            out[prec] = "no native bf16 on this device"
            continue
        torch.manual_seed(0)
        policy = AWACPolicy(AWACConfig(device="cpu", bf16=bf16, latent_dim=D, action_dim=A, policy_hidden=hidden,
                                       q_hidden=q_hidden, batch_size=B)).to(device)
        updater = AWACUpdater(policy, fused=True)
        out[prec] = {
            "updates_per_s_fixed_batch": _rate(lambda: updater.step(fixed), 1, n, rounds, device),
            "updates_per_s_sampled": _rate(lambda: updater.step(sampler.sample()), 1, n, rounds, device),
        }
    return out


def bench_vqvae(device, tiny: bool, rounds: int) -> dict:
    from val_lerobot.policies.common.precision import use_bf16
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    B = 8 if tiny else 128
    sizes = {"first_channels": 8, "hidden_channels": 16} if tiny else {}
    bf16 = use_bf16(True, device)
    torch.manual_seed(0)
    p = VQVAEPolicy(VQVAEConfig(device="cpu", bf16=bf16, **sizes)).to(device).train()
    opt = torch.optim.Adam(p.parameters(), lr=1e-3)
    frames = torch.randint(0, 256, (4 * B, 48, 48, 3), dtype=torch.uint8).to(device)  # the recipe's layout
    g = torch.Generator().manual_seed(0)

    def step():
        idx = torch.randint(len(frames), (B,), generator=g).to(device)
        loss, _ = p.forward({K.OBS_IMAGE: frames[idx].permute(0, 3, 1, 2).float().div_(255.0)})
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    n = 3 if tiny else 30
    return {"batch_size": B, "bf16": bf16, "train_images_per_s": _rate(step, B, n, rounds, device)}


def bench_pixelcnn(device, tiny: bool, rounds: int) -> dict:
    from val_lerobot.policies.common.precision import use_bf16
    from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy

    B = 4 if tiny else 32
    sizes = {"channels": 16, "num_layers": 3} if tiny else {}
    bf16 = use_bf16(True, device)
    torch.manual_seed(0)
    p = PixelCNNPolicy(PixelCNNConfig(device="cpu", bf16=bf16, **sizes)).to(device)
    opt = torch.optim.Adam(p.get_optim_params(), lr=3e-4)
    g = torch.Generator().manual_seed(0)
    codes = torch.randint(0, 512, (B, 2, 12, 12), generator=g).to(device)
    batch = {K.LATENT_CODES_0: codes[:, 0], K.LATENT_CODES_T: codes[:, 1]}

    def step():
        loss, _ = p.forward(batch)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    p.train()
    out = {"batch_size": B, "bf16": bf16, "train_pairs_per_s": _rate(step, B, 2 if tiny else 20, rounds, device)}
    p.eval()
    k = 4 if tiny else 64
    x0 = torch.rand(k, 3, 48, 48, generator=g)
    p.sample_goals(x0[:2], seed=0)
    times = []
    for r in range(rounds):
        _sync(device)
        t = time.perf_counter()
        p.sample_goals(x0, seed=r)
        _sync(device)
        times.append(time.perf_counter() - t)
    out[f"sample{k}_goals_s"] = statistics.median(times)
    return out


PARTS = {"sampler": bench_sampler, "awac": bench_awac, "vqvae": bench_vqvae, "pixelcnn": bench_pixelcnn}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="auto", help="auto, cpu, cuda or cuda:N")
    ap.add_argument("--parts", default=",".join(PARTS), help=f"comma-separated subset of {', '.join(PARTS)}")
    ap.add_argument("--rounds", type=int, default=5, help="timed rounds per rate (the median is reported)")
    ap.add_argument("--threads", type=int, default=0, help="torch intra-op threads (0: torch's default)")
    ap.add_argument("--tiny", action="store_true", help="tiny sizes: proves the script runs, measures nothing")
    ap.add_argument("--out", default=None, help="write the JSON here")
    args = ap.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    try:
        from val_lerobot.policies.common.device import resolve_device
    except ImportError:  # a checkout from before device=, for a before/after on the CPU
        def resolve_device(spec, key):
            return torch.device("cpu" if spec == "auto" else spec)
    device = resolve_device(args.device, "--device")
    res: dict = {"device": str(device), "torch": torch.__version__, "tiny": args.tiny, "threads": torch.get_num_threads(),
                 "device_name": torch.cuda.get_device_name(device) if device.type == "cuda" else "cpu"}
    for part in args.parts.split(","):
        t = time.perf_counter()
        res[part] = PARTS[part](device, args.tiny, args.rounds)
        res[part]["seconds"] = round(time.perf_counter() - t, 2)
        print(f"{part}: {json.dumps(res[part])}", flush=True)
    text = json.dumps(res, indent=2)
    print(text)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text + "\n")
    return res


if __name__ == "__main__":
    main()
