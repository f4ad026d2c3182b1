"""Goal-conditioned AWAC on VQ-VAE latents, LeRobot policy type `val_awac`."""

from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.knobs import AWACKnobs, PracticeKnobs

__all__ = ["AWACConfig", "AWACKnobs", "PracticeKnobs"]
