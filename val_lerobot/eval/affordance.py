"""Affordance metrics on held-out scenes: do sampled goals land on outcomes the scene affords?

For each scene: the initial image x_0, and for every task possible there the final frames of
the scripted expert (the reachable outcomes, from the simulator's ground truth). A goal
sampler proposes K goal latents from x_0. With every latent in the VQ-VAE's 720-d space and
the reward threshold eps:
    precision = fraction of samples within eps of some reachable outcome of the scene,
    coverage  = fraction of the scene's tasks with at least one sample within eps of one of
                that task's outcomes.
Samplers: VQ-VAE + PixelCNN (VAL), CC-VAE (its decoded goals, re-encoded by the VQ-VAE so all
models are judged in one latent space), and four references: the initial frame itself (the goal
"change nothing"), the same with a fifth of its codes random, codes drawn independently per position
from their marginal over training frames, and latents of frames of other scenes. Beside precision and coverage at one eps: the
median distance of the samples to their nearest outcome, in latent units and in eps.
Also: VQ-VAE reconstruction MSE, PixelCNN test NLL in bits per code, and PNG grids.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import Tensor
from tqdm.auto import tqdm

from val_lerobot.constants import ENV_OBS_IMAGE
from val_lerobot.eval.goals import GoalFrame, expert_park

log = logging.getLogger(__name__)

Sampler = Callable[[Tensor, int, int], Tensor]
"""(initial images (B, 3, H, W) in [0, 1], K, seed) -> goal latents (B*K, D), grouped by image."""


@dataclass
class SceneOutcomes:
    """A scene's initial frame and the expert outcomes of each task it affords."""

    scene_seed: int
    initial_image: np.ndarray
    """uint8 (H, W, 3)."""
    outcomes: dict[str, np.ndarray] = field(default_factory=dict)
    """task -> uint8 (n, H, W, 3) final frames of successful expert runs."""


def to_tensor(images: np.ndarray) -> Tensor:
    """uint8 (..., H, W, 3) -> float (..., 3, H, W) in [0, 1]."""
    return torch.from_numpy(np.ascontiguousarray(images)).movedim(-1, -3).float() / 255.0


def collect_scene_outcomes(env, scene_seeds: list[int], experts_per_task: int = 1, seed: int = 0,
                           goal_frame: GoalFrame = "home") -> list[SceneOutcomes]:
    """Run every possible task's expert in each scene; keep the final frames of successes.

    `goal_frame` (val_lerobot.eval.goals): "home", the expert's own ending with the hand back at the
    reset pose (the default, that of the measurements in lab/notes/headline-history.md before 2026-12-18), or
    "at_object", the hand left where the task put it: the frames evaluation's goal images are.
    """
    from val_lerobot.sim.experts import run_expert

    park = expert_park(goal_frame)

    scenes = []
    for s in tqdm(scene_seeds, desc="expert outcomes", leave=False):
        obs, info = env.reset(options={"scene_seed": int(s)})
        scene = SceneOutcomes(int(s), np.asarray(obs[ENV_OBS_IMAGE]).copy())
        for task in info["tasks"]:
            frames = []
            for k in range(experts_per_task):
                run = run_expert(env, task, int(s), seed + k, park=park)
                if run.success:
                    frames.append(np.asarray(run.episode.final_observation[ENV_OBS_IMAGE]))
            if frames:
                scene.outcomes[task] = np.stack(frames)
            else:
                log.warning("scene %d: the %s expert failed; task left out of its coverage", s, task)
        scenes.append(scene)
    return scenes


def outcome_distances(samples: Tensor, outcomes: dict[str, Tensor]) -> dict[str, Tensor]:
    """samples (K, D); outcomes task -> (n, D) -> task -> (K, n) distance of each sample to each outcome."""
    return {t: torch.cdist(samples.float(), z.float()) for t, z in outcomes.items()}


def distances_by_task(samples: Tensor, outcomes: dict[str, Tensor]) -> dict[str, Tensor]:
    """samples (K, D); outcomes task -> (n, D) -> task -> (K,) distance of each sample to that task's
    nearest outcome."""
    return {t: d.min(dim=1).values for t, d in outcome_distances(samples, outcomes).items()}


def _nearest(dist: dict[str, Tensor]) -> Tensor:
    """task -> (K, n) distances, at least one task -> (K,) distance to the nearest outcome of any task."""
    return torch.stack([d.min(dim=1).values for d in dist.values()]).min(dim=0).values


def nearest_outcome(samples: Tensor, outcomes: dict[str, Tensor]) -> Tensor:
    """samples (K, D); outcomes task -> (n, D), at least one -> (K,) distance of each sample to its
    nearest outcome of any task."""
    return _nearest(outcome_distances(samples, outcomes))


def precision_coverage(samples: Tensor, outcomes: dict[str, Tensor], eps: float,
                       radii: dict[str, Tensor] | None = None) -> dict:
    """samples (K, D); outcomes task -> (n, D) -> {"precision", "coverage", "tasks_hit", "nearest"}.

    A sample hits an outcome within `eps` of it, or, with `radii` (task -> (n,)), within that outcome's
    own radius. `nearest` is the median over the samples of the distance to their nearest outcome (any
    task): how far the samples miss by, which precision at one eps does not say.
    """
    return _scores(outcome_distances(samples, outcomes), eps, radii)


def _scores(dist: dict[str, Tensor], eps: float, radii: dict[str, Tensor] | None) -> dict:
    """precision_coverage from the distance matrices task -> (K, n)."""
    if not dist:
        return {"precision": float("nan"), "coverage": float("nan"), "tasks_hit": [], "nearest": float("nan")}
    bound = {t: eps if radii is None else radii[t][None].float() for t in dist}
    hits = {t: (d <= bound[t]).any(dim=1) for t, d in dist.items()}  # (K,) per task
    tasks_hit = sorted(t for t, h in hits.items() if bool(h.any()))
    hit_any = torch.stack(list(hits.values())).any(dim=0)  # (K,)
    return {
        "precision": float(hit_any.float().mean()),
        "coverage": len(tasks_hit) / len(dist),
        "tasks_hit": tasks_hit,
        "nearest": float(_nearest(dist).median()),
    }


# ----------------------------------------------------------------------------- samplers
def pixelcnn_sampler(pixelcnn, temperature: float | None = None) -> Sampler:
    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        return pixelcnn.sample_goals(x0, num_samples=k, temperature=temperature, seed=seed)["z"]

    return sample


def ccvae_sampler(ccvae, vqvae) -> Sampler:
    """CC-VAE goals decoded to images, then encoded by the VQ-VAE (one latent space for all)."""

    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        return vqvae.encode(ccvae.sample_goals(x0, num_samples=k, seed=seed)["images"])

    return sample


def marginal_sampler(vqvae, codes: Tensor) -> Sampler:
    """Each position's code drawn independently from its frequency over `codes` (N, G, G)."""
    K = vqvae.config.num_embeddings
    G = codes.shape[-1]
    codes = codes.cpu()
    counts = torch.zeros(G * G, K)
    counts.scatter_add_(1, codes.reshape(-1, G * G).t().long(), torch.ones(G * G, codes.shape[0]))
    probs = counts / counts.sum(1, keepdim=True)

    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        g = torch.Generator().manual_seed(seed)
        n = x0.shape[0] * k
        drawn = torch.multinomial(probs, n, replacement=True, generator=g).t().reshape(n, G, G)
        return vqvae.indices_to_latent(drawn.to(vqvae.code_usage.device))

    return sample


def initial_frame_sampler(vqvae) -> Sampler:
    """The scene as it starts, k times: the goal "change nothing", the distance any useful goal must beat."""

    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        return vqvae.encode(x0).repeat_interleave(k, dim=0)

    return sample


def noisy_initial_frame_sampler(vqvae, fraction: float = 0.2) -> Sampler:
    """The scene's first frame with `fraction` of its codes replaced by random ones: goals of the right
    scene that show nothing the scene affords, the control a judge of imagined goals must score low."""

    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        g = torch.Generator().manual_seed(seed)
        codes = vqvae.encode_indices(x0).cpu().repeat_interleave(k, dim=0)
        swap = torch.rand(codes.shape, generator=g) < fraction
        codes[swap] = torch.randint(0, vqvae.config.num_embeddings, (int(swap.sum()),), generator=g)
        return vqvae.indices_to_latent(codes.to(vqvae.code_usage.device))

    return sample


def other_scenes_sampler(pool: dict[int, Tensor], scene_of_row: list[int]) -> Sampler:
    """Latents of random frames of *other* scenes; `pool` scene -> (n, D), `scene_of_row` the
    scene of each initial image the sampler will be called with (in order)."""

    def sample(x0: Tensor, k: int, seed: int) -> Tensor:
        g = torch.Generator().manual_seed(seed)
        out = []
        for s in scene_of_row[: x0.shape[0]]:
            others = torch.cat([z for t, z in pool.items() if t != s])
            out.append(others[torch.randint(0, len(others), (k,), generator=g)])
        return torch.cat(out)

    return sample


# ----------------------------------------------------------------------------- metrics
@torch.no_grad()
def evaluate_affordances(
    scenes: list[SceneOutcomes],
    samplers: dict[str, Sampler],
    vqvae,
    k: int = 32,
    eps: float = 4.0,
    seed: int = 0,
    keep_samples: dict[str, Tensor] | None = None,
    outcome_radius: float = 0.0,
) -> dict:
    """Precision and coverage per sampler, mean over scenes and per scene, and the median distance
    of the samples to their scene's nearest outcome (`nearest`, in latent units; `nearest_eps` in eps).

    `outcome_radius` > 0: each outcome o is hit within outcome_radius x ||z_o - z_0|| of it (z_0: the
    scene's first frame), its own radius, instead of one global eps: outcomes lie at different
    distances from the start, and at one eps the start itself "hits" the near ones (docs/models.md).

    `keep_samples`, if given, receives each sampler's goal latents (S*K, D) (for the grids).
    """
    x0 = to_tensor(np.stack([s.initial_image for s in scenes]))
    outcome_z = [{t: vqvae.encode(to_tensor(f)) for t, f in s.outcomes.items()} for s in scenes]
    radii = None
    if outcome_radius > 0:
        z0 = vqvae.encode(x0)
        radii = [{t: outcome_radius * torch.linalg.vector_norm(z.float() - z0[i].float(), dim=-1) for t, z in oz.items()}
                 for i, oz in enumerate(outcome_z)]
    report: dict = {"k": k, "eps": eps, "outcome_radius": outcome_radius, "scenes": [s.scene_seed for s in scenes],
                    "models": {}}
    for name, sampler in samplers.items():
        z_flat = sampler(x0, k, seed)
        if keep_samples is not None:
            keep_samples[name] = z_flat
        z = z_flat.view(len(scenes), k, -1)
        dists = [outcome_distances(z[i], outcome_z[i]) for i in range(len(scenes))]  # each scene's, once
        per_scene = [_scores(dists[i], eps, None if radii is None else radii[i]) | {"scene_seed": s.scene_seed}
                     for i, s in enumerate(scenes)]
        valid = [r for r in per_scene if not math.isnan(r["precision"])]
        nearest = [_nearest(d) for d in dists if d]
        median = float(torch.cat(nearest).median()) if nearest else float("nan")
        report["models"][name] = {
            "precision": float(np.mean([r["precision"] for r in valid])) if valid else float("nan"),
            "coverage": float(np.mean([r["coverage"] for r in valid])) if valid else float("nan"),
            "nearest": median,
            "nearest_eps": median / eps,
            "per_scene": per_scene,
        }
    return report


def latent_scale(scenes: list[SceneOutcomes], vqvae) -> dict[str, float]:
    """Median latent distances between outcomes: of different tasks within a scene, and across
    scenes. A hit threshold eps means little without them (precision 1 at an eps above both)."""
    z = [vqvae.encode(to_tensor(np.concatenate(list(s.outcomes.values())))) for s in scenes if s.outcomes]
    within = [torch.pdist(zi) for zi in z if len(zi) > 1]
    across = [torch.cdist(z[i], z[j]).flatten() for i in range(len(z)) for j in range(i + 1, len(z))]
    med = lambda ds: float(torch.cat(ds).median()) if ds else float("nan")  # noqa: E731
    return {"median_distance_within_scene": med(within), "median_distance_across_scenes": med(across)}


@torch.no_grad()
def reconstruction_mse(vqvae, images: np.ndarray | Tensor, batch_size: int = 512) -> float:
    """Mean squared error per pixel value (images in [0, 1]) of encode-quantize-decode."""
    x = to_tensor(images) if isinstance(images, np.ndarray) else images
    total = 0.0
    for i in range(0, len(x), batch_size):
        xb = x[i : i + batch_size]
        rec = vqvae.reconstruct(xb)
        total += float(((rec - xb.to(rec.device)) ** 2).sum())
    return total / x.numel()


@torch.no_grad()
def nll_bits_per_code(pixelcnn, codes_0: Tensor, codes_t: Tensor, batch_size: int = 64) -> float:
    """Test NLL of codes_t given codes_0 (both (N, G, G)), in bits per code."""
    from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T

    pixelcnn.eval()
    total, n = 0.0, 0
    for i in range(0, len(codes_0), batch_size):
        loss, _ = pixelcnn.forward({LATENT_CODES_0: codes_0[i : i + batch_size], LATENT_CODES_T: codes_t[i : i + batch_size]})
        m = len(codes_0[i : i + batch_size])
        total, n = total + loss.item() * m, n + m
    return total / n / math.log(2)


# ----------------------------------------------------------------------------- figures
def _to_uint8(x: Tensor) -> np.ndarray:
    """(..., 3, H, W) float in [0, 1] -> (..., H, W, 3) uint8."""
    return (x.clamp(0, 1).movedim(-3, -1) * 255).round().to(torch.uint8).cpu().numpy()


def _save_png(grid: np.ndarray, path: Path, scale: int) -> Path:
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    img = Image.fromarray(grid)
    if scale > 1:
        img = img.resize((grid.shape[1] * scale, grid.shape[0] * scale), Image.NEAREST)
    tmp = path.with_name(path.stem + ".tmp.png")
    img.save(tmp)
    tmp.replace(path)
    return path


def affordance_grid(
    initial: np.ndarray, blocks: dict[str, np.ndarray], path: str | Path, pad: int = 2, scale: int = 2
) -> Path:
    """A column per scene: the initial image on top, then one block of samples per model.

    initial: uint8 (S, H, W, 3); blocks: model -> uint8 (S, n, H, W, 3) decoded samples.
    Blocks are separated by a wider gap; returns the PNG path.
    """
    S, H, W, _ = initial.shape
    rows = 1 + sum(b.shape[1] for b in blocks.values())
    gaps = len(blocks) * 3 * pad
    grid = np.full((rows * (H + pad) + gaps + pad, S * (W + pad) + pad, 3), 255, np.uint8)
    for s in range(S):
        x = pad + s * (W + pad)
        y = pad
        grid[y : y + H, x : x + W] = initial[s]
        y += H + pad
        for b in blocks.values():
            y += 3 * pad
            for img in b[s]:
                grid[y : y + H, x : x + W] = img
                y += H + pad
    return _save_png(grid, path, scale)


def reconstruction_grid(vqvae, images: dict[str, np.ndarray], path: str | Path, n: int = 8, scale: int = 2) -> Path:
    """Rows in pairs per group (e.g. "seen objects", "unseen objects"): originals, reconstructions."""
    rows = []
    for imgs in images.values():
        imgs = imgs[:n]
        rec = _to_uint8(vqvae.reconstruct(to_tensor(imgs)))
        rows += [imgs, rec]
    H, W = rows[0].shape[1:3]
    grid = np.full((len(rows) * (H + 2) + 2, n * (W + 2) + 2, 3), 255, np.uint8)
    for r, row in enumerate(rows):
        for c, img in enumerate(row):
            grid[2 + r * (H + 2) : 2 + r * (H + 2) + H, 2 + c * (W + 2) : 2 + c * (W + 2) + W] = img
    return _save_png(grid, path, scale)


def decoded_blocks(samplers_images: dict[str, Tensor], num_scenes: int, n_show: int) -> dict[str, np.ndarray]:
    """model -> (S*K, 3, H, W) decoded goal images -> model -> uint8 (S, n_show, H, W, 3)."""
    out = {}
    for name, imgs in samplers_images.items():
        imgs = imgs.view(num_scenes, -1, *imgs.shape[1:])[:, :n_show]
        out[name] = _to_uint8(imgs)
    return out
