"""VQ-VAE representation model, LeRobot policy type `val_vqvae`."""

from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig

__all__ = ["VQVAEConfig"]
