"""`val-train push`: a finished run's models to the Hub, one model repo per phase, each with a model card.

Each pushed folder is the model's own save_pretrained folder (weights, config, processor files and,
for the PixelCNN and the AWAC policy, the VQ-VAE it reads images with), so what is pulled acts on its
own: `lerobot-eval --policy.path=<namespace>/<name>-online --env.type=val_sawyer` or
`val-eval policy=<namespace>/<name>-online`.
"""

from __future__ import annotations

import json
import logging
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

MODEL_PHASES = ("represent", "afford", "offline", "online")
"""The phases that save a model (in this order)."""
_REPO_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*/[A-Za-z0-9][A-Za-z0-9._-]*$")
PAPER = "https://arxiv.org/abs/2106.00671"
"""Khazatsky, Nair, Jing, Levine: What Can I Do Here? Learning New Skills by Imagining Visual Affordances (ICRA 2021)."""

ROLES = {
    "val_vqvae": "the VQ-VAE that maps 48x48 camera frames to the 720-d latent the other models work in",
    "val_ccvae": "CCRIG's context-conditioned VAE: the latent space and goal sampler of the CCRIG baseline",
    "val_pixelcnn": "the conditional PixelCNN affordance model p(z_goal | z_0), with its VQ-VAE inside (vqvae/)",
    "val_awac": "the goal-conditioned AWAC policy pi(a | z, z_goal), with its image encoder inside (vqvae/ or ccvae/)",
}


@dataclass
class PushConfig:
    """Options of `val-train push`."""

    run_dir: Path | None = None
    """A run directory written by `val-train` (it holds config.yaml and <phase>/DONE.json)."""
    repo_id: str = ""
    """Hub `namespace/name`: each model goes to `<namespace>/<name>-<phase>`."""
    phases: list[str] = field(default_factory=lambda: list(MODEL_PHASES))
    """Which phases' models to push (those that have not finished, or gave no model, are skipped with a note)."""
    private: bool = False
    """Create the repos private."""
    license: str = "apache-2.0"
    """The licence written into each model card (an SPDX-style Hub licence id)."""

    def __post_init__(self) -> None:
        if self.run_dir is None:
            raise UserError("give run_dir=<a val-train run directory>")
        self.run_dir = Path(self.run_dir).expanduser()
        if not (self.run_dir / "config.yaml").is_file():
            raise UserError(f"run_dir={self.run_dir} holds no config.yaml: expected a directory written by val-train")
        if not _REPO_ID.match(self.repo_id):
            raise UserError(f"repo_id={self.repo_id!r}; expected a Hub repo id 'namespace/name'")
        bad = [p for p in self.phases if p not in MODEL_PHASES]
        if bad:
            raise UserError(f"phases {bad}: expected some of {', '.join(MODEL_PHASES)}")
        if not re.match(r"^[a-z0-9][a-z0-9.+-]*$", self.license):
            raise UserError(f"license={self.license!r}; expected a Hub licence id such as apache-2.0 or cc-by-4.0")


def model_card(phase: str, model_type: str, repo_id: str, run_cfg: dict[str, Any], done: dict[str, Any],
               license: str) -> str:
    """The README.md of a pushed model: YAML metadata, what it is, how to use it, how it was trained."""
    meta = {"library_name": "lerobot", "license": license, "pipeline_tag": "robotics",
            "tags": ["lerobot", "val_lerobot", model_type, "visuomotor-affordance-learning"]}
    use = {
        "val_awac": (f"lerobot-eval --policy.path={repo_id} --env.type=val_sawyer --env.task=open_drawer\n"
                     f"val-eval policy={repo_id}"),
        "val_pixelcnn": "from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy\n"
                        f"goals = PixelCNNPolicy.from_pretrained({repo_id!r}).sample_goals(first_frames, num_samples=4, seed=0)",
        "val_vqvae": "from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy\n"
                     f"z = VQVAEPolicy.from_pretrained({repo_id!r}).encode(images)  # (B, 3, 48, 48) in [0, 1]",
        "val_ccvae": "from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy\n"
                     f"z = CCVAEPolicy.from_pretrained({repo_id!r}).encode(images, first_frames)",
    }[model_type]
    figures = {k: v for k, v in done.items() if isinstance(v, (int, float, str)) and k not in ("model", "seconds")}
    final = done.get("final") if isinstance(done.get("final"), dict) else {}
    lines = [
        "---", yaml.safe_dump(meta, sort_keys=False).strip(), "---", "",
        f"# {repo_id}", "",
        f"`{model_type}`: {ROLES[model_type]}. Trained by the `{phase}` phase of the val_lerobot recipe "
        f"`{run_cfg.get('name')}` (seed {run_cfg.get('seed')}), an implementation of Visuomotor Affordance "
        f"Learning (VAL) on LeRobot: [paper]({PAPER}).", "",
        "The folder is self-contained: the weights (`model.safetensors`), `config.json`, LeRobot's processor "
        "files (`policy_preprocessor.json`, `policy_postprocessor.json`) and any model it reads images with.", "",
        "## Use", "", "Install val_lerobot (with its `plugins/`, so LeRobot's CLIs find the plugin types), then:", "",
        "```", use, "```", "",
        "## Training", "",
        f"- data: {run_cfg.get('data', {}).get('num_episodes', '?')} prior episodes, "
        f"{run_cfg.get('data', {}).get('image_size', 48)}x{run_cfg.get('data', {}).get('image_size', 48)} frames, "
        "simulated Sawyer scenes of the training split",
        *(f"- {k}: {v}" for k, v in figures.items()),
        *(f"- final {k}: {v:.4g}" if isinstance(v, float) else f"- final {k}: {v}" for k, v in final.items()),
        "", f"Licence: {license}.", "",
    ]
    return "\n".join(lines)


def push_run(cfg: PushConfig) -> dict[str, str]:
    """Push each finished phase's model; returns {phase: repo id}."""
    from huggingface_hub import HfApi

    run_cfg = yaml.safe_load((cfg.run_dir / "config.yaml").read_text()) or {}
    api = HfApi()
    pushed: dict[str, str] = {}
    for phase in cfg.phases:
        done_path = cfg.run_dir / phase / "DONE.json"
        done = json.loads(done_path.read_text()) if done_path.is_file() else None
        if not done or not done.get("model"):
            log.info("push: %s has no model (the phase has not finished or saves none): skipped", phase)
            continue
        model = Path(done["model"])
        if not model.is_absolute() and not model.is_dir():
            model = cfg.run_dir / phase / "model"
        if not (model / "config.json").is_file() or not (model / "model.safetensors").is_file():
            raise UserError(f"{phase}: {model} is not a saved model (no config.json / model.safetensors)")
        model_type = json.loads((model / "config.json").read_text()).get("type")
        if model_type not in ROLES:
            raise UserError(f"{phase}: {model} holds a {model_type!r} model; expected one of {', '.join(ROLES)}")
        repo_id = f"{cfg.repo_id}-{phase}"
        with tempfile.TemporaryDirectory(prefix="val-push-") as tmp:
            staged = Path(tmp) / "model"
            shutil.copytree(model, staged, ignore=shutil.ignore_patterns(".tmp-*"))
            (staged / "README.md").write_text(model_card(phase, model_type, repo_id, run_cfg, done, cfg.license))
            api.create_repo(repo_id, repo_type="model", private=cfg.private, exist_ok=True)
            api.upload_folder(folder_path=str(staged), repo_id=repo_id, repo_type="model",
                              commit_message=f"val-train push: {phase} model of run {cfg.run_dir.name}")
        log.info("push: %s -> %s", phase, repo_id)
        pushed[phase] = repo_id
    if not pushed:
        raise UserError(f"{cfg.run_dir}: no finished phase with a model among {', '.join(cfg.phases)}")
    return pushed
