"""Online practice goes on with the offline phase's optimizer state when that state belongs to the policy."""

import copy

import torch

from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.recipes.checkpoint import checkpoint, training_generators
from val_lerobot.recipes.config import OfflineConfig, RecipeConfig
from val_lerobot.policies import load_pretrained
from val_lerobot.policies.common.config import reconfigure
from val_lerobot.recipes.phases.offline import offline_optimizer_state
from val_lerobot.recipes.run import Run
from val_lerobot.rl.update import AWACUpdater
from val_lerobot import constants as K


def _batch(b: int = 16, d: int = 6) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    return {K.OBS_LATENT: torch.randn(b, d, generator=g), K.NEXT_OBS_LATENT: torch.randn(b, d, generator=g),
            K.GOAL_LATENT: torch.randn(b, d, generator=g), K.ACTION: torch.rand(b, 4, generator=g) * 2 - 1,
            K.REWARD: -torch.ones(b), K.DONE: torch.zeros(b)}


def _trained_offline_run(tmp_path):
    """An offline phase's layout: offline/model and offline/checkpoint after 3 updates."""
    policy = AWACPolicy(AWACConfig(device="cpu", latent_dim=6, policy_hidden=[16], q_hidden=[16], bf16=False))
    updater = AWACUpdater(policy)
    for _ in range(3):
        updater.step(_batch())
    offline = tmp_path / "run" / "offline"
    checkpoint(offline / "checkpoint", policy, 3, updater.state_dict(), training_generators(policy, torch.Generator()))
    policy.save_pretrained(offline / "model")
    return offline, updater


def test_the_offline_optimizer_state_is_found_beside_offline_path(tmp_path):
    offline, updater = _trained_offline_run(tmp_path)
    run = Run(RecipeConfig(run_dir=tmp_path / "other", offline=OfflineConfig(path=str(offline / "model"))))
    policy = load_pretrained(str(offline / "model"), "val_awac")
    state = offline_optimizer_state(run, policy)
    assert state is not None and state["num_updates"] == 3
    fresh = AWACUpdater(policy)
    fresh.load_state_dict(state)
    moments = [s["exp_avg"] for s in fresh.optimizer.state.values()]
    trained = sum(len(g["params"]) for g in policy.get_optim_params())  # the target critics are not
    assert len(moments) == trained and all(m.abs().sum() > 0 for m in moments)
    expected = [s["exp_avg"] for s in updater.optimizer.state.values()]
    assert all(torch.equal(a, b) for a, b in zip(moments, expected))


def test_other_weights_or_no_checkpoint_give_no_state(tmp_path):
    offline, _ = _trained_offline_run(tmp_path)
    run = Run(RecipeConfig(run_dir=tmp_path / "other", offline=OfflineConfig(path=str(offline / "model"))))
    policy = load_pretrained(str(offline / "model"), "val_awac")
    with torch.no_grad():
        next(policy.pi.parameters()).add_(1e-3)  # not the checkpoint's policy any more
    assert offline_optimizer_state(run, policy) is None
    alone = tmp_path / "alone"
    policy.save_pretrained(alone / "model")  # a model folder with no checkpoint beside it
    run = Run(RecipeConfig(run_dir=tmp_path / "third", offline=OfflineConfig(path=str(alone / "model"))))
    assert offline_optimizer_state(run, policy) is None


def _step_sizes(policy: AWACPolicy, optimizer_state: dict) -> torch.Tensor:
    """Hand `optimizer_state` over to `policy`, take one update, and return how far each policy weight moved."""
    updater = AWACUpdater(policy)
    updater.load_moments(copy.deepcopy(optimizer_state))  # Adam steps the loaded moment tensors in place
    before = torch.cat([p.detach().flatten().clone() for p in policy.pi.parameters()])
    torch.manual_seed(0)  # the same sampled actions in the losses
    updater.step(_batch())
    return torch.cat([p.detach().flatten() for p in policy.pi.parameters()]) - before


def test_practice_learning_rate_replaces_the_saved_one_and_keeps_the_moments(tmp_path):
    """torch's Adam.load_state_dict restores the saved lr; the policy's configured policy_lr must win over it."""
    offline, updater = _trained_offline_run(tmp_path)
    saved = updater.optimizer.state_dict()
    slow = reconfigure(load_pretrained(str(offline / "model"), "val_awac"), policy_lr=3e-5)
    fresh = AWACUpdater(slow)
    fresh.load_moments(saved)
    assert [g["lr"] for g in fresh.optimizer.param_groups] == [3e-5, slow.config.q_lr]
    moved = [s["exp_avg"] for s in fresh.optimizer.state.values()]
    assert all(torch.equal(a, b) for a, b in zip(moved, [s["exp_avg"] for s in updater.optimizer.state.values()]))
    # From the same moments and batch, Adam's step is proportional to the lr: a tenth of the offline one's.
    small = _step_sizes(slow, saved)
    full = _step_sizes(load_pretrained(str(offline / "model"), "val_awac"), saved)
    assert full.abs().max() > 0
    assert torch.allclose(small, full * 0.1, rtol=1e-2, atol=1e-9)  # float32 rounding of w + step - w
