"""bf16 autocast vs fp32 on this CPU, for the hot paths: is bf16 native here, and what does it cost?

    .venv/bin/python benchmarks/bench_precision.py [--repeats 3]

Times, at one thread, with autocast forced on and off (VAL_CPU_BF16=on / off, so the product's
own check does not decide): an AWAC update at the paper's sizes (batch 1024, 720-d latents,
policy 4x256, twin Q 2x256), a VQ-VAE training step (batch 32, 48x48, no augmentation) and VQ-VAE
encoding of 256 frames. Prints the CPU's capability and what `use_bf16(True)` decides here.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import torch


def _time(fn, repeats: int) -> float:
    fn()  # warm-up
    t = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - t) / repeats


def awac_update(bf16: bool):
    from val_lerobot import constants as K
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.rl.update import AWACUpdater

    B, D = 1024, 720
    updater = AWACUpdater(AWACPolicy(AWACConfig(device="cpu", latent_dim=D, bf16=bf16)))
    g = torch.Generator().manual_seed(0)
    batch = {K.OBS_LATENT: torch.randn(B, D, generator=g), K.NEXT_OBS_LATENT: torch.randn(B, D, generator=g),
             K.GOAL_LATENT: torch.randn(B, D, generator=g), K.ACTION: torch.rand(B, 4, generator=g) * 2 - 1,
             K.REWARD: -torch.ones(B), K.DONE: torch.zeros(B)}
    return lambda: updater.step(batch)


def vqvae(bf16: bool):
    from val_lerobot import constants as K
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    policy = VQVAEPolicy(VQVAEConfig(device="cpu", bf16=bf16, augment=False))
    x = torch.rand(32, 3, 48, 48, generator=torch.Generator().manual_seed(0))

    def train_step():
        loss, _ = policy.forward({K.OBS_IMAGE: x})
        loss.backward()

    frames = torch.rand(256, 3, 48, 48, generator=torch.Generator().manual_seed(1))

    @torch.no_grad()
    def encode():
        policy.encode(frames)

    return train_step, encode


def main() -> int:
    from val_lerobot.policies.common.precision import ENV_VAR, cpu_has_native_bf16, use_bf16

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    torch.set_num_threads(1)
    decided = use_bf16(True)
    rows = {}
    for mode in ("off", "on"):
        os.environ[ENV_VAR] = mode
        train_step, encode = vqvae(bf16=True)
        rows[mode] = {"awac_update_s": _time(awac_update(bf16=True), args.repeats),
                      "vqvae_train_step_s": _time(train_step, args.repeats),
                      "vqvae_encode_256_s": _time(encode, args.repeats)}
    out = {"cpu_capability": torch.backends.cpu.get_cpu_capability(), "native_bf16": cpu_has_native_bf16(),
           "product_uses_bf16": decided, "torch": torch.__version__, "threads": 1,
           "fp32": rows["off"], "bf16": rows["on"],
           "bf16_over_fp32_time": {k: rows["on"][k] / rows["off"][k] for k in rows["off"]}}
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
