"""LeRobot policy plugins of VAL: `val_vqvae`, `val_pixelcnn`, `val_ccvae` (and `val_awac`).

Load them into LeRobot's CLIs with `--policy.discover_packages_path=val_lerobot.policies`:
LeRobot imports this package and each direct sub-package, whose `__init__` registers the
config type. This module imports no plugin itself so that one plugin's import cost or failure
does not reach the others; `load_pretrained` imports them when it is called.
"""

from val_lerobot.policies.loading import MODEL_EXPECTED, load_pretrained, not_a_model

__all__ = ["MODEL_EXPECTED", "load_pretrained", "not_a_model"]
