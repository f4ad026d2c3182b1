"""Pre/post-processing pipelines of `val_vqvae` for LeRobot's CLIs: batch dim and device only.

Images stay in [0, 1] (the model centres them itself), so no normalization step is needed.
"""

from __future__ import annotations

from typing import Any

import torch
from lerobot.processor import (
    AddBatchDimensionProcessorStep,
    DeviceProcessorStep,
    PolicyAction,
    PolicyProcessorPipeline,
    RenameObservationsProcessorStep,
)
from lerobot.processor.converters import policy_action_to_transition, transition_to_policy_action
from lerobot.utils.constants import POLICY_POSTPROCESSOR_DEFAULT_NAME, POLICY_PREPROCESSOR_DEFAULT_NAME


def make_pipelines(device: str | None) -> tuple[PolicyProcessorPipeline, PolicyProcessorPipeline]:
    """The shared pipelines of VAL's representation models: rename (none), batch, device."""
    pre = PolicyProcessorPipeline[dict[str, Any], dict[str, Any]](
        steps=[
            RenameObservationsProcessorStep(rename_map={}),
            AddBatchDimensionProcessorStep(),
            DeviceProcessorStep(device=device or "cpu"),
        ],
        name=POLICY_PREPROCESSOR_DEFAULT_NAME,
    )
    post = PolicyProcessorPipeline[PolicyAction, PolicyAction](
        steps=[DeviceProcessorStep(device="cpu")],
        name=POLICY_POSTPROCESSOR_DEFAULT_NAME,
        to_transition=policy_action_to_transition,
        to_output=transition_to_policy_action,
    )
    return pre, post


def make_val_vqvae_pre_post_processors(config, dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None):
    """Factory LeRobot looks up by name (`make_<type>_pre_post_processors`)."""
    return make_pipelines(config.device)
