"""How visible each task's effect is in the camera image: `val-eval visibility ...`.

For every task, over `scenes` held-out scenes that afford it, this rolls out the task's scripted
expert (the evaluation's goal images: `goal_frame`), then puts the task's items back as the scene's
reset had them (`sim/tasks.py: TASK_ITEMS`; the arm and everything else stay where they are) and
re-renders. What differs between the goal image and the undone one is the task's effect alone. It
reports per task

- pixels changed: pixels of the 48x48 image whose value moved by more than `pixel_threshold`
  (of 255) in any channel, median and 10th percentile over the scenes;
- given a VQ-VAE, the latent contrast ||z(goal) - z(undone)|| in units of eps, the reward's
  threshold as the recipes calibrate it (`offline.epsilon_scale` x the median latent step between
  consecutive frames of a prior dataset, `rl/reward.py: consecutive_distance`), or a given eps.

If a task's contrast is below 1 eps, a frame with the hand where the goal has it but without the
effect already counts as reaching the goal. Writes `visibility.json` and `visibility_grid.png`
(rows of goal | undone | difference) into `out_dir`. Ground truth is used here only to undo.

    val-eval visibility out_dir=runs/visibility scenes=50
    val-eval visibility vqvae=RUN/represent/model prior=RUN/prior out_dir=runs/visibility
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from val_lerobot.errors import UserError
from val_lerobot.eval.goals import GoalFrame, expert_park

log = logging.getLogger(__name__)


@dataclass
class VisibilityConfig:
    """Options of `val-eval visibility`."""

    out_dir: str = "runs/visibility"
    """Where visibility.json and visibility_grid.png are written."""
    scenes: int = 50
    """Held-out scenes per task (the first ones from first_heldout_seed that afford it)."""
    first_heldout_seed: int = 1_000_000
    """First held-out scene seed searched."""
    max_seeds: int = 2_000
    """Consecutive seeds searched at most for scenes that afford a task."""
    tasks: list[str] = field(default_factory=list)
    """Tasks to measure; empty: every task."""
    goal_frame: GoalFrame = "at_object"
    """The expert's hand left where the task left it (the evaluation's goal images) or returned home."""
    expert_tries: int = 3
    """Expert seeds tried per scene until one succeeds (a scene whose expert never succeeds is skipped)."""
    pixel_threshold: int = 8
    """A pixel counts as changed when a channel moves by more than this (of 255)."""
    vqvae: str = ""
    """A val_vqvae checkpoint directory: also report the latent contrast in eps (empty: pixels only)."""
    prior: str = ""
    """A prior dataset (LeRobot root) to calibrate eps on, as the recipes do; needed with vqvae unless eps is given."""
    epsilon_scale: float = 1.0
    """eps = this x the median latent step between consecutive prior frames (the recipes' offline.epsilon_scale)."""
    eps: float = 0.0
    """> 0: use this eps (latent distance) instead of calibrating on a prior."""
    eps_episodes: int = 300
    """Prior episodes (the first ones) whose consecutive frames calibrate eps."""
    contrast_target: float = 1.5
    """Report the fraction of scenes whose latent contrast is at least this many eps."""
    grid_scenes: int = 4
    """Scenes per task shown in the PNG grid."""
    image_size: int = 48
    """Camera image size (pixels); the VQ-VAE's own size when one is given."""

    device: str = "auto"
    """Where the VQ-VAE encodes (with vqvae=): auto (CUDA when torch sees a GPU, else cpu), cpu, cuda or cuda:N."""

    def __post_init__(self) -> None:
        from val_lerobot.policies.common.device import check_device_spec
        from val_lerobot.sim.tasks import TASK_NAMES

        check_device_spec("device", self.device)
        if self.scenes < 1:
            raise UserError(f"scenes must be >= 1, got {self.scenes}")
        unknown = [t for t in self.tasks if t not in TASK_NAMES]
        if unknown:
            raise UserError(f"unknown task(s) {', '.join(unknown)}; expected some of: {', '.join(TASK_NAMES)}")
        if not 0 <= self.pixel_threshold < 255:
            raise UserError(f"pixel_threshold must be in [0, 255), got {self.pixel_threshold}")
        if self.eps < 0 or self.epsilon_scale <= 0:
            raise UserError(f"eps must be >= 0 and epsilon_scale > 0, got eps={self.eps}, epsilon_scale={self.epsilon_scale}")
        if self.vqvae and not self.eps and not self.prior:
            raise UserError("vqvae= needs eps calibrated: give prior=<the prior dataset's root> (or eps=<latent distance>)")
        expert_park(self.goal_frame)  # validates the name


@dataclass
class Pair:
    """One scene's goal image and the same frame with the task's effect undone."""

    task: str
    scene_seed: int
    expert_seed: int
    goal: np.ndarray
    undone: np.ndarray


def changed_pixels(a: np.ndarray, b: np.ndarray, threshold: int = 8) -> int:
    """Pixels of two uint8 (H, W, 3) images that differ by more than `threshold` in any channel."""
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16))
    return int((diff > threshold).any(axis=-1).sum())


def undone_pairs(env, task: str, scene_seeds, goal_frame: GoalFrame = "at_object", expert_tries: int = 3) -> list[Pair]:
    """(goal, undone) image pairs of `task` in each scene (scenes whose expert never succeeds are skipped)."""
    from val_lerobot.constants import ENV_OBS_IMAGE
    from val_lerobot.sim.experts import run_expert
    from val_lerobot.sim.tasks import TASK_ITEMS

    u = env.unwrapped
    out = []
    for scene in scene_seeds:
        env.reset(options={"scene_seed": int(scene)})
        at_reset = u.item_state()
        for expert_seed in range(expert_tries):
            run = run_expert(env, task, int(scene), expert_seed, park=expert_park(goal_frame))
            if run.success:
                goal = np.asarray(run.episode.final_observation[ENV_OBS_IMAGE])
                out.append(Pair(task, int(scene), expert_seed, goal, u.restore_items(at_reset, TASK_ITEMS[task])))
                break
    return out


def calibrate_eps(vqvae, prior: str, episodes: int, scale: float) -> dict:
    """eps as the recipes calibrate it: `scale` x the median ||z_{t+1} - z_t|| over consecutive frames of the
    first `episodes` episodes of the prior dataset at `prior`."""
    import torch

    from val_lerobot.datasets.frames import load_frames
    from val_lerobot.rl.reward import consecutive_distance

    frames = load_frames(Path(prior), vector_keys=())
    keep = frames.episode_index < np.unique(frames.episode_index)[: max(1, episodes)].max() + 1
    images, episode_index = frames.images[keep], frames.episode_index[keep]
    z = encode(vqvae, images)
    step = consecutive_distance(z, torch.from_numpy(episode_index))
    if not step > 0:
        raise UserError(f"the median latent step between consecutive frames of {prior} is {step:g}: eps would be 0; "
                        "give eps=<latent distance>")
    return {"eps": scale * step, "median_step": step, "epsilon_scale": scale, "prior": str(prior),
            "frames": int(len(images)), "episodes": int(len(np.unique(episode_index)))}


def encode(vqvae, images: np.ndarray, batch: int = 512):
    """z (N, D) float32 of uint8 (N, H, W, 3) frames, on the CPU (whatever device the VQ-VAE is on)."""
    import torch

    from val_lerobot.rl.agent import images_to_tensor

    out = []
    with torch.no_grad():
        for i in range(0, len(images), batch):
            out.append(vqvae.encode(images_to_tensor(images[i : i + batch])).reshape(min(batch, len(images) - i), -1).float().cpu())
    return torch.cat(out)


def _quantiles(v) -> dict:
    v = np.asarray(v, dtype=np.float64)
    return {"median": float(np.median(v)), "p10": float(np.percentile(v, 10)), "min": float(v.min()),
            "max": float(v.max())}


def visibility_grid(pairs_by_task: dict[str, list[Pair]], path: Path, per_task: int, threshold: int,
                    scale: int = 4, pad: int = 2) -> Path:
    """Rows of goal | undone | difference (changed pixels white over the dimmed goal), `per_task` per task,
    each task's rows under its name."""
    from PIL import Image, ImageDraw

    rows = [(t, p) for t, ps in pairs_by_task.items() for p in ps[:per_task]]
    if not rows:
        raise UserError("no expert goal to show: every expert run failed")
    H, W, _ = rows[0][1].goal.shape
    cell_w, cell_h, label_w = W * scale, H * scale, 150
    img = Image.new("RGB", (label_w + 3 * (cell_w + pad) + pad, len(rows) * (cell_h + pad) + pad + 14), "white")
    draw = ImageDraw.Draw(img)
    for k, name in enumerate(("goal", "undone", "changed pixels")):
        draw.text((label_w + pad + k * (cell_w + pad), 1), name, fill="black")
    for r, (task, p) in enumerate(rows):
        y = 14 + pad + r * (cell_h + pad)
        changed = (np.abs(p.goal.astype(np.int16) - p.undone.astype(np.int16)) > threshold).any(-1)
        diff = (p.goal // 3).astype(np.uint8)
        diff[changed] = 255
        for k, a in enumerate((p.goal, p.undone, diff)):
            tile = Image.fromarray(np.ascontiguousarray(a)).resize((cell_w, cell_h), Image.NEAREST)
            img.paste(tile, (label_w + pad + k * (cell_w + pad), y))
        draw.text((4, y + 4), f"{task}\nscene {p.scene_seed}\n{int(changed.sum())} px changed", fill="black")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp.png")
    img.save(tmp)
    os.replace(tmp, path)
    return path


def run_visibility(cfg: VisibilityConfig) -> dict:
    """Measure every task's visibility (module docstring); writes the JSON and the grid, returns the report."""
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env id
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval.goals import scene_tasks
    from val_lerobot.sim.scene import SCENE_VERSION
    from val_lerobot.sim.tasks import TASK_NAMES

    t0 = time.perf_counter()
    vqvae, eps_info = None, None
    size = cfg.image_size
    if cfg.vqvae:
        import torch

        from val_lerobot.policies.vqvae.modeling_vqvae import load_vqvae

        from val_lerobot.policies.common.device import resolve_device

        vqvae = load_vqvae(cfg.vqvae).eval().to(resolve_device(cfg.device))
        size = vqvae.config.image_size
        eps_info = {"eps": cfg.eps, "given": True} if cfg.eps > 0 else calibrate_eps(
            vqvae, cfg.prior, cfg.eps_episodes, cfg.epsilon_scale)
        log.info("eps = %.4g (%s)", eps_info["eps"], "given" if cfg.eps > 0 else f"{cfg.epsilon_scale:g} x the median "
                 f"latent step {eps_info['median_step']:.4g} of {eps_info['frames']} prior frames")
    tasks = list(cfg.tasks) or list(TASK_NAMES)
    env = gym.make(GYM_ENV_ID, image_size=size, max_episode_steps=200)
    pairs: dict[str, list[Pair]] = {}
    try:
        afford: dict[str, list[int]] = {t: [] for t in tasks}
        for seed in range(cfg.first_heldout_seed, cfg.first_heldout_seed + cfg.max_seeds):
            if all(len(v) >= cfg.scenes for v in afford.values()):
                break
            for t in scene_tasks(env, seed):
                if t in afford and len(afford[t]) < cfg.scenes:
                    afford[t].append(seed)
        bar = tqdm(total=sum(len(v) for v in afford.values()), desc="visibility: expert goals", leave=False)
        for task in tasks:
            pairs[task] = []
            for scene in afford[task]:
                pairs[task] += undone_pairs(env, task, [scene], cfg.goal_frame, cfg.expert_tries)
                bar.update(1)
        bar.close()
    finally:
        env.close()
    report: dict = {"config": asdict(cfg), "scene_version": SCENE_VERSION, "image_size": size, "tasks": {}}
    if eps_info is not None:
        report["eps"] = eps_info
    for task in tasks:
        ps = pairs[task]
        if not ps:
            report["tasks"][task] = {"scenes": 0, "scenes_affording": len(afford[task])}
            log.warning("%s: no scene where the expert succeeded", task)
            continue
        px = [changed_pixels(p.goal, p.undone, cfg.pixel_threshold) for p in ps]
        entry = {"scenes": len(ps), "scenes_affording": len(afford[task]), "pixels_changed": _quantiles(px),
                 "rows": [{"scene_seed": p.scene_seed, "expert_seed": p.expert_seed, "pixels_changed": n}
                          for p, n in zip(ps, px)]}
        if vqvae is not None:
            zg = encode(vqvae, np.stack([p.goal for p in ps]))
            zu = encode(vqvae, np.stack([p.undone for p in ps]))
            contrast = (zg - zu).norm(dim=1).numpy() / eps_info["eps"]
            entry["latent_contrast_eps"] = _quantiles(contrast)
            entry["fraction_at_least_target"] = float((contrast >= cfg.contrast_target).mean())
            for row, c in zip(entry["rows"], contrast):
                row["latent_contrast_eps"] = float(c)
        report["tasks"][task] = entry
    out = Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    report["figures"] = {"grid": str(visibility_grid(pairs, out / "visibility_grid.png", cfg.grid_scenes,
                                                     cfg.pixel_threshold))}
    report["wall_time_s"] = round(time.perf_counter() - t0, 1)
    tmp = out / "visibility.json.tmp"
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    os.replace(tmp, out / "visibility.json")
    return report
