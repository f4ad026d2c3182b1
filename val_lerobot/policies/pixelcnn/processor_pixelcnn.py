"""Pre/post-processing pipelines of `val_pixelcnn` for LeRobot's CLIs: batch dim and device only."""

from __future__ import annotations

import torch

from val_lerobot.policies.vqvae.processor_vqvae import make_pipelines


def make_val_pixelcnn_pre_post_processors(config, dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None):
    """Factory LeRobot looks up by name (`make_<type>_pre_post_processors`)."""
    return make_pipelines(config.device)
