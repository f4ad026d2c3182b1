"""Conditional gated PixelCNN affordance model, LeRobot policy type `val_pixelcnn`."""

from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig

__all__ = ["PixelCNNConfig"]
