"""What the plugins' configs share (`val_vqvae`, `val_pixelcnn`, `val_ccvae`; `val_awac` for the deltas)."""

from __future__ import annotations

from lerobot.configs.types import NormalizationMode
from lerobot.optim.optimizers import AdamConfig


def identity_normalization() -> dict[str, NormalizationMode]:
    """No normalization of any feature type: images are used in [0, 1], latents and actions as they are."""
    return {kind: NormalizationMode.IDENTITY for kind in ("VISUAL", "STATE", "ENV", "ACTION")}


class NoActionRewardDeltasMixin:
    """No action or reward history in a batch: LeRobot's loader gives the current frame's only.
    Put it before PreTrainedConfig in the bases."""

    @property
    def action_delta_indices(self) -> None:
        return None

    @property
    def reward_delta_indices(self) -> None:
        return None


class ImageModelConfigMixin(NoActionRewardDeltasMixin):
    """Adam from `optimizer_lr` / `optimizer_grad_clip_norm`, no scheduler, a camera-key check on the
    dataset's features, and no action or reward history. Put it before PreTrainedConfig in the bases."""

    def get_optimizer_preset(self) -> AdamConfig:
        return AdamConfig(lr=self.optimizer_lr, grad_clip_norm=self.optimizer_grad_clip_norm)  # type: ignore[attr-defined]

    def get_scheduler_preset(self) -> None:
        return None

    def validate_features(self) -> None:
        features = self.input_features  # type: ignore[attr-defined]
        if features and self.image_key not in features:  # type: ignore[attr-defined]
            cams = sorted(k for k in features if k.startswith("observation.images."))
            raise ValueError(
                f"the dataset has no camera key '{self.image_key}' (its cameras: {cams}); "  # type: ignore[attr-defined]
                "set --policy.image_key to one of them"
            )


def reconfigure(policy, **changes):
    """`policy` with its config replaced by a copy holding `changes` (dataclasses.replace: the copy is
    validated by the config's __post_init__, and the config the policy was built or loaded with is
    never edited in place). Only for settings read at use, not at construction (rates, temperatures,
    the reward's eps); returns the policy."""
    import dataclasses

    if changes:
        policy.config = dataclasses.replace(policy.config, **changes)
    return policy
