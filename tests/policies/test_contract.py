"""The contract every VAL model plugin keeps: build from defaults, forward/backward, save/load
gives identical outputs, one optimizer step changes the parameters."""

from __future__ import annotations

import importlib

import pytest
import torch
from lerobot.configs.policies import PreTrainedConfig
from lerobot.policies.factory import get_policy_class, make_policy_config

from val_lerobot.constants import OBS_IMAGE


def _single(b: int = 2) -> dict:
    return {OBS_IMAGE: torch.rand(b, 3, 48, 48, generator=torch.Generator().manual_seed(0))}


def _pairs(b: int = 2) -> dict:
    return {OBS_IMAGE: torch.rand(b, 2, 3, 48, 48, generator=torch.Generator().manual_seed(0))}


BATCHES = {"val_vqvae": _single, "val_pixelcnn": _pairs, "val_ccvae": _pairs}
"""A training batch for each model type this test covers."""
NOT_OURS = {"val_awac"}  # tested by the RL part with its own latent batches


def _register_all() -> set[str]:
    for sub in ("vqvae", "pixelcnn", "ccvae"):
        importlib.import_module(f"val_lerobot.policies.{sub}")
    return {n for n in PreTrainedConfig.get_known_choices() if n.startswith("val_")}


def test_every_registered_model_is_covered():
    assert _register_all() - NOT_OURS == set(BATCHES)


@pytest.mark.parametrize("policy_type", sorted(BATCHES))
def test_model_contract(policy_type, tmp_path):
    _register_all()
    cfg = make_policy_config(policy_type, device="cpu")
    policy = get_policy_class(policy_type)(cfg)
    batch = BATCHES[policy_type]()

    # forward/backward: a finite scalar loss, gradients on every trainable parameter
    policy.train()
    torch.manual_seed(0)
    loss, info = policy.forward(batch)
    assert loss.ndim == 0 and torch.isfinite(loss)
    assert isinstance(info, dict) and all(isinstance(v, (int, float)) for v in info.values())
    loss.backward()
    params = [p for p in policy.get_optim_params() if p.requires_grad]
    assert params and all(p.grad is not None for p in params)
    assert any(float(p.grad.abs().sum()) > 0 for p in params)

    # one optimizer step changes the parameters
    before = [p.detach().clone() for p in params]
    opt = cfg.get_optimizer_preset().build(params)
    opt.step()
    assert any(not torch.equal(b, p) for b, p in zip(before, params))

    # save/load: identical outputs
    policy.eval()
    policy.save_pretrained(tmp_path / "ckpt")
    assert (tmp_path / "ckpt" / "model.safetensors").is_file()
    assert not list((tmp_path / "ckpt").glob("*.bin")) and not list((tmp_path / "ckpt").glob(".tmp-*"))
    loaded = get_policy_class(policy_type).from_pretrained(tmp_path / "ckpt")
    assert loaded.config.type == policy_type
    with torch.no_grad():
        torch.manual_seed(1)
        out_a, _ = policy.forward(batch)
        torch.manual_seed(1)
        out_b, _ = loaded.forward(batch)
    assert torch.equal(out_a, out_b)
    sd_a, sd_b = policy.state_dict(), loaded.state_dict()
    assert sd_a.keys() == sd_b.keys() and all(torch.equal(sd_a[k], sd_b[k]) for k in sd_a)

    # not an action policy: says so instead of returning garbage
    with pytest.raises(NotImplementedError):
        policy.select_action(batch)


@pytest.mark.parametrize("policy_type", sorted(BATCHES))
def test_a_dataset_without_the_camera_key_is_refused_by_name(policy_type):
    from lerobot.configs.types import FeatureType, PolicyFeature

    _register_all()
    cfg = make_policy_config(policy_type, device="cpu")
    cfg.input_features = {"observation.images.wrist": PolicyFeature(type=FeatureType.VISUAL, shape=(3, 48, 48))}
    with pytest.raises(ValueError, match=r"no camera key 'observation.images.front' \(its cameras: \['observation.images.wrist'\]\)"):
        get_policy_class(policy_type)(cfg)


@pytest.mark.parametrize("policy_type", sorted(BATCHES | dict.fromkeys(NOT_OURS)))
def test_read_config_gives_what_lerobots_loader_gives(policy_type, tmp_path):
    """A saved config.json read by read_config (our loads) and by LeRobot's PreTrainedConfig.from_pretrained
    (LeRobot's CLIs) is the same object; a key the class does not have is refused by both."""
    import json

    import val_lerobot.policies.awac  # noqa: F401  (registers val_awac)
    from val_lerobot.policies.common.checkpoint import read_config

    _register_all()
    cfg = make_policy_config(policy_type, device="cpu")
    cfg._save_pretrained(tmp_path)
    ours, theirs = read_config(tmp_path), PreTrainedConfig.from_pretrained(tmp_path)
    assert type(ours) is type(theirs) is type(cfg) and ours == theirs

    raw = json.loads((tmp_path / "config.json").read_text())
    (tmp_path / "config.json").write_text(json.dumps({**raw, "no_such_field": 1}))
    for load in (read_config, PreTrainedConfig.from_pretrained):
        with pytest.raises(Exception, match="no_such_field"):
            load(tmp_path)
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="config.json not found"):
        read_config(tmp_path / "empty")
