"""One command for the representation and affordance metrics (reconstruction, likelihood, goal precision and coverage).

Runs the scripted experts in held-out scenes (held-out objects) and in a few training scenes,
then writes `report.json` (reconstruction MSE train vs held-out, codebook perplexity, PixelCNN
test NLL in bits per code, affordance precision/coverage at K for every sampler, and the same samples
judged by each scene's own labelled frames, val_lerobot/eval/scene_frames.py) and the PNG
grids `affordance_grid.png` and `reconstruction_grid.png` into `out_dir`.

    python -m val_lerobot.cli.eval_affordance vqvae=RUN/represent/model pixelcnn=RUN/afford/model \\
        ccvae=CCRIG_RUN/represent/model heldout_scenes=8 k=32 out_dir=runs/affordance
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from val_lerobot.errors import UserError
from val_lerobot.eval import affordance as A
from val_lerobot.eval.goals import GoalFrame

log = logging.getLogger(__name__)


@dataclass
class AffordanceEvalConfig:
    vqvae: str = ""
    """Directory of the trained val_vqvae checkpoint (required)."""
    pixelcnn: str = ""
    """Directory of the trained val_pixelcnn checkpoint (VAL's sampler); empty: skip."""
    ccvae: str = ""
    """Directory of a trained val_ccvae checkpoint (CCRIG's sampler); empty: skip."""
    out_dir: str = "runs/affordance_eval"
    """Where report.json and the PNG grids are written."""
    heldout_scenes: int = 8
    """Held-out scenes (held-out seeds, held-out objects) to evaluate."""
    first_heldout_seed: int = 1_000_000
    """First held-out scene seed (consecutive seeds from here)."""
    train_scenes: int = 4
    """Training scenes: seen-object reconstructions and the marginal-code reference sampler."""
    first_train_seed: int = 0
    """First training scene seed."""
    k: int = 32
    """Goals sampled per scene."""
    eps: float = 4.0
    """Hit threshold on the 720-d latent distance (the reward's epsilon)."""
    eps_relative: float = 0.0
    """If > 0, use eps = eps_relative x the median distance between outcome latents of different
    held-out scenes instead of `eps` (the latent scale depends on the VQ-VAE's training)."""
    outcome_radius: float = 0.0
    """> 0: also score each outcome with its own hit radius, this x its latent distance from the scene's
    first frame (report key affordance_per_outcome; docs/models.md); 0: the global eps only."""
    temperature: float = 1.0
    """PixelCNN sampling temperature."""
    experts_per_task: int = 1
    """Expert runs (seeds) per task and scene; each success is one reachable outcome."""
    goal_frame: GoalFrame = "home"
    """Which frame of an expert run is the outcome: 'home' (the hand back at the reset pose; on the
    headline's VQ-VAE often within eps of the first frame) or 'at_object' (the hand where the task
    left it: the frames `val-eval`'s goal images are)."""
    scene_frames: int = 40
    """Play episodes in each held-out scene's pool of real frames for the scene-frame judge (report key
    affordance_scene_frames; val_lerobot/eval/scene_frames.py, docs/models.md); 0: skip it."""
    show: int = 4
    """Samples per model shown in the affordance grid."""
    seed: int = 0
    """Seed of the samplers and the experts."""
    device: str = "auto"
    """Where the models run: auto (CUDA when torch sees a GPU, else cpu), cpu, cuda or cuda:N."""

    def __post_init__(self) -> None:
        from val_lerobot.policies.common.device import check_device_spec

        check_device_spec("device", self.device)
        if not self.outcome_radius >= 0:
            raise UserError(f"outcome_radius must be >= 0 (x an outcome's distance from the first frame), got {self.outcome_radius}")
        if self.scene_frames < 0:
            raise UserError(f"scene_frames must be >= 0 (play episodes per scene pool; 0 skips the judge), got {self.scene_frames}")


def _frames(scenes: list[A.SceneOutcomes]) -> np.ndarray:
    return np.concatenate([np.concatenate([s.initial_image[None], *s.outcomes.values()]) for s in scenes])


def _scene_frame_judge(cfg: AffordanceEvalConfig, heldout: list[A.SceneOutcomes], kept: dict[str, torch.Tensor],
                       vqvae, eps: float) -> dict:
    """The samples scored above, and real frames of the same scenes, judged by each scene's pool."""
    import gymnasium as gym

    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval import scene_frames as F

    env = gym.make(GYM_ENV_ID, image_size=vqvae.config.image_size, max_episode_steps=200)
    try:
        pools = F.collect_scene_pools(env, [s.scene_seed for s in heldout], cfg.scene_frames,
                                      max(cfg.experts_per_task, 1), cfg.seed)
        samplers = {name: (lambda x0, k, seed, z=z: z) for name, z in kept.items()}
        samplers["ref_scene_frames"] = F.real_frames_sampler(env, pools, vqvae, seed=cfg.seed)
    finally:
        env.close()
    judged = F.evaluate_on_scene_frames(pools, samplers, vqvae, cfg.k, eps, cfg.seed)
    for name, m in judged["models"].items():
        log.info("%s, judged by the scene's frames: precision %.3f coverage %.3f real %.3f, median nearest frame %.2f eps",
                 name, m["precision"], m["coverage"], m["real"], m["nearest_eps"])
    return judged


def run_affordance_eval(cfg: AffordanceEvalConfig) -> dict:
    """Collect outcomes, compute every metric, write the report and grids; returns the report."""
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env id
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.policies.vqvae.modeling_vqvae import load_vqvae

    if not cfg.vqvae:
        raise UserError("vqvae=DIR is required (a val_vqvae checkpoint directory)")
    from val_lerobot.policies.common.device import resolve_device

    device = resolve_device(cfg.device)
    t0 = time.perf_counter()
    vqvae = load_vqvae(cfg.vqvae).eval().to(device)
    pixelcnn = ccvae = None
    if cfg.pixelcnn:
        from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy

        pixelcnn = PixelCNNPolicy.from_pretrained(cfg.pixelcnn).eval().to(device)
    if cfg.ccvae:
        from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

        ccvae = CCVAEPolicy.from_pretrained(cfg.ccvae).eval().to(device)
    out = Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)

    env = gym.make(GYM_ENV_ID, image_size=vqvae.config.image_size, max_episode_steps=200)
    try:
        heldout = A.collect_scene_outcomes(
            env, list(range(cfg.first_heldout_seed, cfg.first_heldout_seed + cfg.heldout_scenes)),
            cfg.experts_per_task, cfg.seed, cfg.goal_frame)
        train = A.collect_scene_outcomes(
            env, list(range(cfg.first_train_seed, cfg.first_train_seed + cfg.train_scenes)),
            cfg.experts_per_task, cfg.seed, cfg.goal_frame)
    finally:
        env.close()
    heldout = [s for s in heldout if s.outcomes]
    if not heldout:
        raise UserError("no held-out scene had a successful expert run: nothing to evaluate")

    train_frames, heldout_frames = _frames(train), _frames(heldout)
    heldout_codes = vqvae.encode_indices(A.to_tensor(heldout_frames))
    report: dict = {
        "config": asdict(cfg),
        "vqvae": {
            "recon_mse_train_scenes": A.reconstruction_mse(vqvae, train_frames),
            "recon_mse_heldout_scenes_heldout_objects": A.reconstruction_mse(vqvae, heldout_frames),
            "perplexity_heldout": vqvae.codebook_usage(heldout_codes)["perplexity"],
            "frames": {"train": len(train_frames), "heldout": len(heldout_frames)},
        },
    }
    samplers: dict[str, A.Sampler] = {}
    if pixelcnn is not None:
        c0 = torch.cat([vqvae.encode_indices(A.to_tensor(s.initial_image[None])).expand(
            sum(len(f) for f in s.outcomes.values()), -1, -1) for s in heldout])
        ct = torch.cat([vqvae.encode_indices(A.to_tensor(np.concatenate(list(s.outcomes.values())))) for s in heldout])
        report["pixelcnn"] = {"test_nll_bits_per_code": A.nll_bits_per_code(pixelcnn, c0, ct), "pairs": len(c0)}
        samplers["val_pixelcnn"] = A.pixelcnn_sampler(pixelcnn, cfg.temperature)
    if ccvae is not None:
        samplers["ccrig_ccvae"] = A.ccvae_sampler(ccvae, vqvae)
    samplers["ref_initial_frame"] = A.initial_frame_sampler(vqvae)
    samplers["ref_noisy_initial_frame"] = A.noisy_initial_frame_sampler(vqvae)
    samplers["ref_marginal_codes"] = A.marginal_sampler(vqvae, vqvae.encode_indices(A.to_tensor(train_frames)))
    if len(heldout) > 1:
        pool = {s.scene_seed: vqvae.encode(A.to_tensor(_frames([s]))) for s in heldout}
        samplers["ref_other_scenes"] = A.other_scenes_sampler(pool, [s.scene_seed for s in heldout])
    report["latent_scale"] = A.latent_scale(heldout, vqvae)
    eps = cfg.eps
    if cfg.eps_relative > 0:
        eps = cfg.eps_relative * report["latent_scale"]["median_distance_across_scenes"]
    kept: dict[str, torch.Tensor] = {}
    report["affordance"] = A.evaluate_affordances(heldout, samplers, vqvae, cfg.k, eps, cfg.seed, keep_samples=kept)
    if cfg.outcome_radius > 0:
        same = {name: (lambda x0, k, seed, z=z: z) for name, z in kept.items()}  # the samples scored above
        report["affordance_per_outcome"] = A.evaluate_affordances(heldout, same, vqvae, cfg.k, eps, cfg.seed,
                                                                  outcome_radius=cfg.outcome_radius)
        for name, m in report["affordance_per_outcome"]["models"].items():
            log.info("%s, per-outcome radius %g x ||z_o - z_0||: precision %.3f coverage %.3f", name,
                     cfg.outcome_radius, m["precision"], m["coverage"])

    if cfg.scene_frames > 0:
        report["affordance_scene_frames"] = _scene_frame_judge(cfg, heldout, kept, vqvae, eps)

    decoded = {name: vqvae.decode(z) for name, z in kept.items() if name != "ref_initial_frame"}  # row 1 shows it
    initial = np.stack([s.initial_image for s in heldout])
    report["figures"] = {
        "affordance_grid": str(A.affordance_grid(initial, A.decoded_blocks(decoded, len(heldout), cfg.show),
                                                 out / "affordance_grid.png")),
        "reconstruction_grid": str(A.reconstruction_grid(
            vqvae, {"train scenes (seen objects)": train_frames, "held-out scenes (unseen objects)": heldout_frames},
            out / "reconstruction_grid.png")),
    }
    report["wall_time_s"] = time.perf_counter() - t0
    tmp = out / "report.json.tmp"
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    os.replace(tmp, out / "report.json")
    for name, m in report["affordance"]["models"].items():
        log.info("%s: precision %.3f coverage %.3f, median nearest outcome %.2f eps (K=%d, eps=%.3f)",
                 name, m["precision"], m["coverage"], m["nearest_eps"], cfg.k, eps)
    return report
