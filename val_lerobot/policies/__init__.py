"""LeRobot policy plugins of VAL: `val_vqvae`, `val_pixelcnn`, `val_ccvae` and `val_awac`.

Importing this package registers the four config types (each sub-package's `__init__` imports its
configuration module only; the models load when LeRobot's factory asks for them). LeRobot's CLIs
import it through the `lerobot_policy_val` plugin distribution (plugins/ in the repository), or with
`--policy.discover_packages_path=val_lerobot.policies`. `load_pretrained` loads any of them from a
folder or a Hub repo id.
"""

from val_lerobot.draccus_help import cache_help_sources
from val_lerobot.policies import awac, ccvae, pixelcnn, vqvae  # noqa: F401
from val_lerobot.policies.loading import MODEL_EXPECTED, load_pretrained, not_a_model

cache_help_sources()  # LeRobot's CLIs parse after importing this: ~10x faster (val_lerobot/draccus_help.py)

__all__ = ["MODEL_EXPECTED", "load_pretrained", "not_a_model"]
