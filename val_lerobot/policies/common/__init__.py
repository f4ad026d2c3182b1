"""Helpers shared by the model plugins: input checks on batches and atomic checkpoint writes."""

from val_lerobot.policies.common.batch_checks import check_finite, image_batch
from val_lerobot.policies.common.checkpoint import AtomicSaveMixin

__all__ = ["AtomicSaveMixin", "check_finite", "image_batch"]
