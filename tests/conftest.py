"""Suite-wide test settings: no network, headless rendering, a private HF cache.

These are set before any test module imports huggingface_hub or mujoco (both read their
environment at import time). Tests that talk to the local Hub server run the product's CLIs
in a subprocess with HF_ENDPOINT pointing at it and HF_HUB_OFFLINE=0.
"""

import os
import tempfile

os.environ["HF_HUB_OFFLINE"] = "1"  # an accidental Hub call fails fast instead of hanging
os.environ["WANDB_MODE"] = "offline"  # no W&B run ever leaves the machine
os.environ["WANDB_ERROR_REPORTING"] = "false"  # nor wandb's crash reports
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("HF_HOME", tempfile.mkdtemp(prefix="val_lerobot_test_hf_"))
os.environ.setdefault("HF_HUB_DISABLE_TELEMETRY", "1")
os.environ.setdefault("WANDB_MODE", "disabled")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
