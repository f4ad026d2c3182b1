"""LeRobot imports this package by its distribution's name: it registers VAL's policy types
(`val_vqvae`, `val_pixelcnn`, `val_ccvae`, `val_awac`) and the `val_sawyer` env config, so
`lerobot-train --policy.type=val_vqvae ...` and `lerobot-eval --env.type=val_sawyer ...` need no
`--*.discover_packages_path`."""

import val_lerobot.policies  # noqa: F401  (registers the policy config types)
import val_lerobot.sim.lerobot_env  # noqa: F401  (registers the val_sawyer EnvConfig)
