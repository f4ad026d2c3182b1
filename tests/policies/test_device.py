"""device=auto|cpu|cuda[:N]: resolved once, a CUDA request without CUDA is one line (exit 2), bf16 only where native."""

import pytest
import torch

from val_lerobot.errors import ArgsError, UserError
from val_lerobot.policies.common import device as D
from val_lerobot.policies.common import precision


def _cuda(monkeypatch, count: int) -> None:
    monkeypatch.setattr(torch.cuda, "is_available", lambda: count > 0)
    monkeypatch.setattr(torch.cuda, "device_count", lambda: count)
    monkeypatch.setattr(torch.cuda, "current_device", lambda: 0)


def test_auto_picks_cuda_when_present_else_cpu(monkeypatch):
    _cuda(monkeypatch, 0)
    assert D.resolve_device("auto") == torch.device("cpu")
    assert D.resolve_device("cpu") == torch.device("cpu")
    _cuda(monkeypatch, 2)
    assert D.resolve_device("auto") == torch.device("cuda")
    assert D.resolve_device("cuda") == torch.device("cuda", 0)
    assert D.resolve_device("cuda:1") == torch.device("cuda", 1)
    assert D.resolve_device("CPU") == torch.device("cpu")


def test_cuda_without_cuda_and_index_beyond_count_name_what_exists(monkeypatch):
    _cuda(monkeypatch, 0)
    with pytest.raises(UserError, match=r"device=cuda asks for a CUDA GPU, but this machine has no CUDA device") as e:
        D.resolve_device("cuda")
    assert "\n" not in str(e.value) and "device=cpu" in str(e.value)
    _cuda(monkeypatch, 2)
    with pytest.raises(UserError, match=r"device=cuda:2 asks for CUDA device 2, but this machine has 2 CUDA "
                                        r"device\(s\) \(cuda:0 \.\. cuda:1\)"):
        D.resolve_device("cuda:2")


@pytest.mark.parametrize("spec", ["gpu", "cuda:", "cuda:x", "mps", ""])
def test_bad_spec_is_an_args_error(spec):
    with pytest.raises(ArgsError, match="device must be one of auto, cpu, cuda or cuda:N"):
        D.check_device_spec("device", spec)


def test_bf16_on_cuda_only_where_the_gpu_has_it(monkeypatch):
    monkeypatch.setattr(precision, "cuda_has_bf16", lambda: False)
    assert not precision.use_bf16(True, "cuda:0")
    monkeypatch.setattr(precision, "cuda_has_bf16", lambda: True)
    assert precision.use_bf16(True, torch.device("cuda", 0))
    assert not precision.use_bf16(False, "cuda")


def test_to_device_keeps_tensors_already_there():
    x = torch.zeros(3)
    out = D.to_device({"x": x, "n": 1}, "cpu")
    assert out["x"] is x and out["n"] == 1
    assert D.module_device(torch.nn.Linear(2, 2)) == torch.device("cpu")
    assert D.module_device(torch.nn.ReLU()) == torch.device("cpu")
