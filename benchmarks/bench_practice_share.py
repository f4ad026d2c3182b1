"""What online.practice_share costs per training batch: TransitionSampler.sample() at batch 1,024 on a buffer of
4,000 prior episodes of 64 latent frames (720-d) and 24 practice episodes, share 0 (uniform) and 0.5.

    .venv/bin/python benchmarks/bench_practice_share.py
"""

import time, torch
from val_lerobot.rl import LatentReplayBuffer, RelabelConfig, TransitionSampler
torch.set_num_threads(1)
n_ep, L = 4000, 64
z = torch.randn(n_ep * L, 720); ep = torch.arange(n_ep).repeat_interleave(L); a = torch.zeros(n_ep * L, 4)
buf = LatentReplayBuffer.from_arrays(z, ep, a, capacity=len(z) + 2000)
rel = RelabelConfig(keep=0.2, future=0.8, affordance=0.0)
for share in (0.0, 0.5):
    s = TransitionSampler(buf, 1024, rel, generator=torch.Generator().manual_seed(0), practice_share=share)
    if share:
        for _ in range(24): buf.add_episode(torch.randn(65, 720), torch.zeros(65, 4))
    for _ in range(5): s.sample()
    t = time.perf_counter()
    for _ in range(50): s.sample()
    print(share, f"{(time.perf_counter() - t) / 50 * 1e3:.2f} ms per batch")
