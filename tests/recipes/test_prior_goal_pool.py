"""Prior transitions get affordance goals only when relabelling asks for them."""

import torch

from val_lerobot.recipes.config import AffordConfig, OfflineConfig, RecipeConfig, RepresentConfig
from val_lerobot.recipes.phases.common import Artifacts
from val_lerobot.recipes.phases.offline import prior_goal_pool
from val_lerobot.recipes.run import Run
from val_lerobot.rl.relabel import RelabelConfig


class _Tripwire(Artifacts):
    """Artifacts that fail the test if anything is loaded: no prior frames, latents or models."""

    def __getattribute__(self, name):
        if name in ("frames", "representation", "latents", "affordance", "prior_root"):
            raise AssertionError(f"the goal pool read art.{name}")
        return super().__getattribute__(name)


def test_no_affordance_goals_means_no_sampling(tmp_path):
    # CCRIG always has its CVAE to sample from, so only offline.relabel.affordance=0 can stop the sampling.
    cfg = RecipeConfig(run_dir=tmp_path / "run", represent=RepresentConfig(model="ccvae"),
                       afford=AffordConfig(model="ccvae"), offline=OfflineConfig(relabel=RelabelConfig(keep=0.2, future=0.8, affordance=0.0)))
    run = Run(cfg)
    assert prior_goal_pool(run, _Tripwire(), torch.Generator()) is None
    assert not (tmp_path / "run" / "offline" / "prior_goals.safetensors").exists()


def test_a_loaded_pixelcnn_samples_at_the_recipes_temperature(tmp_path):
    from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.recipes.phases.common import affordance_model

    pixelcnn = PixelCNNPolicy(PixelCNNConfig(device="cpu", channels=8, num_layers=2, head_channels=8, temperature=1.0))
    codes_0 = torch.randint(0, 512, (2, 12, 12))
    cold = pixelcnn.sample_goals(codes_0=codes_0, num_samples=2, temperature=0.25, seed=3)["codes"]
    cfg = RecipeConfig(run_dir=tmp_path / "run", afford=AffordConfig(path="from-the-hub", temperature=0.25))
    art = Artifacts()
    art.affordance = pixelcnn  # as the afford phase leaves a model loaded from afford.path
    assert affordance_model(Run(cfg), art) is pixelcnn and pixelcnn.config.temperature == 0.25
    assert torch.equal(pixelcnn.sample_goals(codes_0=codes_0, num_samples=2, seed=3)["codes"], cold)
