"""bf16 autocast runs only where bf16 is native; VAL_CPU_BF16 overrides; models follow the decision."""

from __future__ import annotations

import logging

import pytest
import torch

from val_lerobot.errors import UserError
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.policies.common import precision


@pytest.fixture
def cpu(monkeypatch):
    """Pretend the CPU has (native=True) or lacks native bf16."""
    def pretend(native: bool):
        monkeypatch.setattr(precision, "cpu_has_native_bf16", lambda: native)
    monkeypatch.delenv(precision.ENV_VAR, raising=False)
    return pretend


def test_bf16_only_where_native_unless_forced(cpu, monkeypatch):
    cpu(native=False)
    assert not precision.use_bf16(True)
    assert not precision.use_bf16(False)
    monkeypatch.setattr(precision, "cuda_has_bf16", lambda: True)
    assert precision.use_bf16(True, device="cuda")  # a GPU with native bf16 (tests/policies/test_device.py: one without)
    monkeypatch.setenv(precision.ENV_VAR, "on")
    assert precision.use_bf16(True) and not precision.use_bf16(False)
    cpu(native=True)
    monkeypatch.setenv(precision.ENV_VAR, "off")
    assert not precision.use_bf16(True)
    monkeypatch.setenv(precision.ENV_VAR, "auto")
    assert precision.use_bf16(True)
    monkeypatch.setenv(precision.ENV_VAR, "sometimes")
    with pytest.raises(UserError, match="VAL_CPU_BF16.*auto, on, off"):
        precision.use_bf16(True)


def test_fallback_is_logged_once(cpu, caplog):
    cpu(native=False)
    precision._warn_emulated.cache_clear()
    with caplog.at_level(logging.WARNING, logger=precision.__name__):
        precision.use_bf16(True)
        precision.use_bf16(True)
    assert [r.message.count("no native bfloat16") for r in caplog.records] == [1]


@pytest.mark.parametrize("native", [False, True])
def test_awac_computes_in_the_chosen_precision(cpu, native):
    cpu(native=native)
    policy = AWACPolicy(AWACConfig(device="cpu", latent_dim=8, policy_hidden=[16], q_hidden=[16], bf16=True))
    s = policy.state(torch.zeros(2, 8), torch.zeros(2, 8))
    assert s.dtype == (torch.bfloat16 if native else torch.float32)
    with policy.autocast():  # a matmul of fp32 inputs comes out in the autocast dtype
        product = torch.ones(2, 4) @ torch.ones(4, 3)
    assert product.dtype == (torch.bfloat16 if native else torch.float32)
