"""LeRobot policy plugins of VAL: `val_vqvae`, `val_pixelcnn`, `val_ccvae` (and `val_awac`).

Load them into LeRobot's CLIs with `--policy.discover_packages_path=val_lerobot.policies`:
LeRobot imports this package and each direct sub-package, whose `__init__` registers the
config type. This module imports nothing itself so that one plugin's import cost or failure
does not reach the others.
"""
