"""Context-conditioned VAE (CCRIG baseline), LeRobot policy type `val_ccvae`."""

from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig

__all__ = ["CCVAEConfig"]
