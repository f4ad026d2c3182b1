"""Lab: which tasks' effects a latent shows, one linear probe per task on the VQ-VAE latent.

Not part of the product: it was `val-eval affordance prior=` at commit 0c29086 and was taken out after
the controls of lab/notes/affordance-v4-judges.md showed it scores scene-consistent noise as highly as
the PixelCNN's goals (the first frame with 20% of its codes replaced at random: coverage 0.83).

A probe per task (class-balanced logistic regression on the standardized 720-d latent z) is trained on
prior frames labelled by the simulator's `Task.effect(env_state)`. Scores of K goals per scene:
    effect coverage  = fraction of the scene's afforded tasks whose effect at least one goal shows,
    effect precision = fraction of goals that show the effect of at least one task the scene affords,
where a goal counts only if it is of its own scene (its nearest first frame is that scene's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor

from val_lerobot.sim.tasks import TASKS


def effect_labels(env_states: np.ndarray, tasks: list[str]) -> np.ndarray:
    """(N, S) environment states -> (N, T) bool: does state i show task t's effect."""
    return np.array([[TASKS[t].effect(s) for t in tasks] for s in env_states], dtype=bool).reshape(len(env_states), len(tasks))


@dataclass
class EffectProbe:
    """Per task, a linear read-out of whether a latent shows that task's effect."""

    tasks: list[str]
    mean: Tensor
    """(D,) mean of the training latents."""
    std: Tensor
    """(D,) their standard deviation (at least 1e-3)."""
    weight: Tensor
    """(D, T) weights on the standardized latent."""
    bias: Tensor
    """(T,) biases."""
    positives: list[int]
    """Training frames that show each task's effect."""
    frames: int
    """Training frames in all."""

    def logits(self, z: Tensor) -> Tensor:
        """(N, D) latents -> (N, T) logits of "shows task t's effect"."""
        z = z.float().to(self.mean.device)
        return ((z - self.mean) / self.std) @ self.weight + self.bias

    def shows(self, z: Tensor) -> Tensor:
        """(N, D) latents -> (N, T) bool."""
        return self.logits(z) > 0


def fit_effect_probe(z: Tensor, labels: np.ndarray | Tensor, tasks: list[str], *, steps: int = 500,
                     batch_size: int = 4096, l2: float = 1e-4, lr: float = 0.02, seed: int = 0) -> EffectProbe:
    """Class-balanced logistic regression per task (Adam on minibatches) of `labels` (N, T) on `z` (N, D).

    Each task's positives and negatives weigh half each, so a rare effect (the object lifted in a few
    percent of play frames) is not learned as "never". A task with no positive or no negative frame
    gets a probe that never fires (weight 0, a large negative bias) rather than a guess. Minibatches,
    because a (N, 720) x (720, T) product with T = 6 runs at a few GFLOP/s on a CPU: the full-batch fit of
    60,000 frames took 196 s here, this one a few seconds.
    """
    y = torch.as_tensor(labels, dtype=torch.float32)
    z = z.float()
    mean, std = z.mean(0), z.std(0).clamp(min=1e-3)
    x = (z - mean) / std
    pos = y.sum(0)
    neg = len(y) - pos
    usable = (pos > 0) & (neg > 0)
    w_pos = torch.where(usable, 0.5 * len(y) / pos.clamp(min=1), torch.zeros_like(pos))
    w_neg = torch.where(usable, 0.5 * len(y) / neg.clamp(min=1), torch.zeros_like(neg))
    weight = torch.zeros(x.shape[1], len(tasks), requires_grad=True)
    bias = torch.zeros(len(tasks), requires_grad=True)
    opt = torch.optim.Adam([weight, bias], lr=lr)
    g = torch.Generator().manual_seed(seed)
    for _ in range(steps):
        rows = torch.randint(0, len(x), (min(batch_size, len(x)),), generator=g)
        yb = y[rows]
        opt.zero_grad(set_to_none=True)
        loss = torch.nn.functional.binary_cross_entropy_with_logits(x[rows] @ weight + bias, yb,
                                                                    weight=yb * w_pos + (1 - yb) * w_neg)
        (loss + l2 * weight.pow(2).sum()).backward()
        opt.step()
    weight, bias = weight.detach(), bias.detach()
    weight[:, ~usable] = 0.0
    bias[~usable] = -30.0
    return EffectProbe(list(tasks), mean, std, weight, bias, [int(p) for p in pos], len(y))


def validate_probe(probe: EffectProbe, initial_z: Tensor, outcome_z: list[dict[str, Tensor]]) -> dict:
    """How well the probe reads real held-out frames, per task: `tpr`, the fraction of the task's expert
    outcomes (over scenes) it says show the effect; `fpr`, the fraction of the first frames of scenes
    affording the task (the effect not yet there) it says show it; `outcomes_in_own_scene`, the fraction
    of those outcomes whose nearest first frame is their own scene's (what `evaluate_effects` asks of a
    goal). `initial_z` (S, D); `outcome_z` per scene task -> (n, D)."""
    col = {t: i for i, t in enumerate(probe.tasks)}
    first = probe.shows(initial_z)
    out = {}
    for t in probe.tasks:
        hits = [probe.shows(oz[t])[:, col[t]] for oz in outcome_z if t in oz]
        false = [bool(first[i, col[t]]) for i, oz in enumerate(outcome_z) if t in oz]
        own = [v for i, oz in enumerate(outcome_z) if t in oz for v in (own_scene(oz[t], initial_z) == i).tolist()]
        out[t] = {
            "outcomes": int(sum(len(h) for h in hits)),
            "tpr": float(torch.cat(hits).float().mean()) if hits else math.nan,
            "scenes": len(false),
            "fpr": float(np.mean(false)) if false else math.nan,
            "train_positives": probe.positives[col[t]],
            "outcomes_in_own_scene": float(np.mean(own)) if own else math.nan,
        }
    return out


def own_scene(z: Tensor, initial_z: Tensor) -> Tensor:
    """(N, D) latents, (S, D) the evaluated scenes' first frames -> (N,) index of the nearest first frame:
    the scene a latent is taken to be of."""
    return torch.cdist(z.float(), initial_z.float()).argmin(dim=1)


def effect_scores(probe: EffectProbe, samples: Tensor, afforded: list[str], in_scene: Tensor | None = None) -> dict:
    """samples (K, D) of one scene; the tasks the scene affords; `in_scene` (K,) bool, which samples are of
    this scene (None: all) -> {"precision", "coverage", "tasks_shown", "in_scene"}.

    A sample counts for task t when it shows t's effect and is of this scene."""
    in_scene = torch.ones(len(samples), dtype=torch.bool) if in_scene is None else in_scene
    cols = [probe.tasks.index(t) for t in afforded if t in probe.tasks]
    if not cols:
        return {"precision": math.nan, "coverage": math.nan, "tasks_shown": [], "in_scene": float(in_scene.float().mean())}
    shown = probe.shows(samples)[:, cols] & in_scene[:, None]  # (K, A)
    names = [probe.tasks[c] for c in cols]
    return {
        "precision": float(shown.any(dim=1).float().mean()),
        "coverage": float(shown.any(dim=0).float().mean()),
        "tasks_shown": [n for n, s in zip(names, shown.any(dim=0).tolist()) if s],
        "in_scene": float(in_scene.float().mean()),
    }


def evaluate_effects(probe: EffectProbe, samples: dict[str, Tensor], afforded: list[list[str]],
                     scene_seeds: list[int], initial_z: Tensor) -> dict:
    """Effect precision and coverage per sampler; `samples` name -> (S*K, D) grouped by scene, `afforded`
    the tasks of each scene, `initial_z` (S, D) the scenes' first frames. A goal counts only if it is of
    its own scene (its nearest first frame is that scene's; `in_scene`, the fraction that are) and shows
    an afforded task's effect; `*_any_scene` drop the first condition. Mean over scenes, per task (the
    fraction of the scenes affording it where some goal counts for it), and per scene."""
    report = {}
    for name, z_flat in samples.items():
        z = z_flat.view(len(afforded), -1, z_flat.shape[-1])
        per_scene, anywhere = [], []
        for i, s in enumerate(scene_seeds):
            mine = own_scene(z[i], initial_z) == i
            per_scene.append(effect_scores(probe, z[i], afforded[i], mine) | {"scene_seed": s})
            anywhere.append(effect_scores(probe, z[i], afforded[i]))
        valid = [i for i, r in enumerate(per_scene) if not math.isnan(r["coverage"])]
        mean = lambda rows, key: float(np.mean([rows[i][key] for i in valid])) if valid else math.nan  # noqa: E731
        per_task = {}
        for t in probe.tasks:
            rows = [r for r, a in zip(per_scene, afforded) if t in a]
            if rows:
                per_task[t] = float(np.mean([t in r["tasks_shown"] for r in rows]))
        report[name] = {
            "precision": mean(per_scene, "precision"),
            "coverage": mean(per_scene, "coverage"),
            "in_scene": mean(per_scene, "in_scene"),
            "precision_any_scene": mean(anywhere, "precision"),
            "coverage_any_scene": mean(anywhere, "coverage"),
            "coverage_by_task": per_task,
            "per_scene": per_scene,
        }
    return report


def rates(probe: EffectProbe, z: Tensor, labels: np.ndarray | Tensor) -> dict[str, dict[str, float]]:
    """Per task, on latents `z` with true `labels` (N, T): `tpr` (effect there and read) and `fpr` (read
    where it is not)."""
    y = torch.as_tensor(labels, dtype=torch.bool)
    shown = probe.shows(z)
    out = {}
    for i, t in enumerate(probe.tasks):
        p, n = y[:, i], ~y[:, i]
        out[t] = {"tpr": float(shown[p, i].float().mean()) if p.any() else math.nan,
                  "fpr": float(shown[n, i].float().mean()) if n.any() else math.nan}
    return out


def probe_from_prior(prior_root, vqvae, tasks: list[str], *, max_frames: int = 60_000,
                     seed: int = 0) -> tuple[EffectProbe, dict]:
    """Fit the probe on up to `max_frames` random frames of a prior dataset (its latent cache for this
    VQ-VAE, built if missing, and its recorded environment states); also return its `rates` on up to
    20,000 other frames of the prior, mid-motion ones included (harder than first and final frames)."""
    from pathlib import Path

    from val_lerobot import constants as K
    from val_lerobot.datasets.frames import load_frames
    from val_lerobot.datasets.latent_cache import build_latent_cache

    from val_lerobot.datasets.open import check_dataset_root
    from val_lerobot.errors import UserError
    from val_lerobot.sim.state import ENV_STATE_NAMES

    root = Path(prior_root)
    feature = check_dataset_root(root)["features"].get(K.OBS_ENV_STATE)
    if feature is None or list(feature.get("names") or []) != list(ENV_STATE_NAMES):
        have = "no environment state" if feature is None else f"an environment state of {feature.get('names')}"
        raise UserError(f"prior {root} has {have}; the effect probes are labelled from the simulator's "
                        f"'{K.OBS_ENV_STATE}' ({len(ENV_STATE_NAMES)} entries: {', '.join(ENV_STATE_NAMES[:3])}, ...): "
                        "give a prior collected in the simulator")
    frames = load_frames(root, image_key=vqvae.config.image_key, vector_keys=(K.OBS_ENV_STATE,))
    states = frames.vectors[K.OBS_ENV_STATE]
    cache = build_latent_cache(root, vqvae, frames=frames)  # read if there, else encoded from memory
    g = torch.Generator().manual_seed(seed)
    order = torch.randperm(len(cache), generator=g)
    fit_rows, check_rows = order[:max_frames].sort().values, order[max_frames : max_frames + 20_000].sort().values
    probe = fit_effect_probe(cache.z(fit_rows), effect_labels(states[fit_rows.numpy()], tasks), tasks, seed=seed)
    check = rates(probe, cache.z(check_rows), effect_labels(states[check_rows.numpy()], tasks)) if len(check_rows) else {}
    return probe, check
