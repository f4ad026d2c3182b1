"""Checkpoints written atomically: every file goes to a temporary name first, then is renamed.

A crash or a full disk during `save_pretrained` leaves the previous files (or nothing) in the
target directory, never a truncated `model.safetensors` that looks complete.

Every saved model also holds its processor pipelines (`policy_preprocessor.json`,
`policy_postprocessor.json`, from the plugin's `make_<type>_pre_post_processors`), so that LeRobot's
`make_pre_post_processors(cfg, pretrained_path=<the folder or its Hub repo>)` loads them.
"""

from __future__ import annotations

import importlib
import os
import shutil
import tempfile
from pathlib import Path


def write_processors(policy, directory: Path) -> None:
    """Save `policy`'s pre/post-processor pipelines into `directory` (the plugin's own factory, found
    as LeRobot finds it: `processor_<x>.make_<type>_pre_post_processors` beside `modeling_<x>`)."""
    module = importlib.import_module(type(policy).__module__.replace(".modeling_", ".processor_"))
    make = getattr(module, f"make_{policy.name}_pre_post_processors")
    pre, post = make(policy.config)
    pre.save_pretrained(directory)
    post.save_pretrained(directory)


def model_folder(name_or_path, **kwargs) -> Path:
    """A saved model's folder: `name_or_path` itself if it is one, else the Hub repo of that id fetched
    whole (a model may hold sub-folders, e.g. its VQ-VAE); kwargs as `from_pretrained`'s."""
    path = Path(os.path.expanduser(str(name_or_path)))
    if path.is_dir():
        return path
    from huggingface_hub import snapshot_download

    return Path(snapshot_download(
        repo_id=str(name_or_path), revision=kwargs.get("revision"), cache_dir=kwargs.get("cache_dir"),
        token=kwargs.get("token"), local_files_only=kwargs.get("local_files_only", False),
    ))


def read_config(name_or_path, **kwargs):
    """The config of a saved model (a folder, or a Hub repo id: its config.json fetched; kwargs as
    `from_pretrained`'s), the object LeRobot's `PreTrainedConfig.from_pretrained` returns: config.json
    decoded into the class its "type" names. LeRobot's call builds a command-line parser twice, its help
    text read from the config classes' source, which costs ~0.3 s per model load; decoding takes ~1 ms."""
    import json

    import draccus
    from lerobot.configs.policies import PreTrainedConfig

    path = Path(os.path.expanduser(str(name_or_path)))
    if path.is_dir():
        config_file = path / "config.json"
        if not config_file.is_file():
            raise FileNotFoundError(f"config.json not found in {path}")
    else:
        from huggingface_hub import hf_hub_download

        config_file = Path(hf_hub_download(
            repo_id=str(name_or_path), filename="config.json", revision=kwargs.get("revision"),
            cache_dir=kwargs.get("cache_dir"), token=kwargs.get("token"),
            local_files_only=kwargs.get("local_files_only", False),
        ))
    with draccus.config_type("json"):
        return draccus.decode(PreTrainedConfig, json.loads(config_file.read_text()))


class AtomicSaveMixin:
    """Mixin for a `PreTrainedPolicy`: `_save_pretrained` writes into a temp dir, then renames.

    The weights are renamed last, so a directory with `model.safetensors` has a complete config.
    Subclasses may override `_write_extra(tmp_dir)` to add more files (also renamed into place).
    `from_pretrained` without a config reads it with `read_config` (the same object, ~0.3 s sooner).
    """

    @classmethod
    def from_pretrained(cls, pretrained_name_or_path, *, config=None, **kwargs):
        if config is None:
            config = read_config(pretrained_name_or_path, **kwargs)
        return super().from_pretrained(pretrained_name_or_path, config=config, **kwargs)  # type: ignore[misc]

    def _write_extra(self, tmp_dir: Path) -> None:
        """Write additional files into `tmp_dir` (default: none)."""

    def _save_pretrained(self, save_directory: Path) -> None:  # type: ignore[override]
        save_directory = Path(save_directory)
        save_directory.mkdir(parents=True, exist_ok=True)
        tmp_dir = Path(tempfile.mkdtemp(prefix=".tmp-save-", dir=save_directory))
        try:
            super()._save_pretrained(tmp_dir)  # type: ignore[misc]  # config.json + model.safetensors
            write_processors(self, tmp_dir)
            self._write_extra(tmp_dir)
            names = sorted(os.listdir(tmp_dir), key=lambda n: n == "model.safetensors")
            for name in names:
                target = save_directory / name
                if (tmp_dir / name).is_dir():
                    if target.exists():
                        shutil.rmtree(target)
                os.replace(tmp_dir / name, target)
        finally:
            shutil.rmtree(tmp_dir, ignore_errors=True)
