"""Prior transitions get affordance goals only when relabelling asks for them."""

import torch

from val_lerobot.recipes.config import AffordConfig, OfflineConfig, RecipeConfig, RepresentConfig
from val_lerobot.recipes.phases.common import Artifacts
from val_lerobot.recipes.phases.offline import prior_goal_pool
from val_lerobot.recipes.run import Run


class _Tripwire(Artifacts):
    """Artifacts that fail the test if anything is loaded: no prior frames, latents or models."""

    def __getattribute__(self, name):
        if name in ("frames", "representation", "latents", "affordance", "prior_root"):
            raise AssertionError(f"the goal pool read art.{name}")
        return super().__getattribute__(name)


def test_no_affordance_goals_means_no_sampling(tmp_path):
    # CCRIG always has its CVAE to sample from, so only offline.affordance=0 can stop the sampling.
    cfg = RecipeConfig(run_dir=tmp_path / "run", represent=RepresentConfig(model="ccvae"),
                       afford=AffordConfig(model="ccvae"), offline=OfflineConfig(keep=0.2, future=0.8, affordance=0.0))
    run = Run(cfg)
    assert prior_goal_pool(run, _Tripwire(), torch.Generator()) is None
    assert not (tmp_path / "run" / "offline" / "prior_goals.safetensors").exists()
