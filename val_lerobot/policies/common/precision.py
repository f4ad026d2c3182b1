"""When to run under bfloat16 autocast: only where bf16 arithmetic is native.

A model's `bf16: true` asks for speed. CUDA GPUs and CPUs with AVX512-BF16 or AMX tiles multiply
bf16 several times faster than fp32; on a CPU without them (AVX2 only, e.g. many AMD EPYC and
most laptops) PyTorch emulates bf16 and the same update runs 8-40x *slower* than fp32
(docs/benchmarks.md, "Precision: bf16 autocast needs a CPU with native bf16"). So on such a CPU a bf16 request runs
fp32 instead, with one warning in the log. fp32 is the more precise of the two, so results can
only differ by rounding.

The environment variable VAL_CPU_BF16 overrides the check: `auto` (default) as above, `on` to
use bf16 autocast on any CPU (emulated where not native: for tests of bf16 numerics), `off` to
never use it on the CPU.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os

import torch

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

ENV_VAR = "VAL_CPU_BF16"
MODES = ("auto", "on", "off")


@functools.cache
def cpu_has_native_bf16() -> bool:
    """Does this CPU have bf16 matrix instructions (AVX512-BF16 or AMX tiles)?"""
    cpu = getattr(torch, "cpu", None)
    checks = [getattr(cpu, name, None) for name in ("_is_avx512_bf16_supported", "_is_amx_tile_supported")]
    return any(bool(check()) for check in checks if check is not None)


@functools.cache
def cuda_has_bf16() -> bool:
    """Does the CUDA GPU multiply bf16 natively (compute capability 8.0 and newer)?"""
    return bool(torch.cuda.is_available() and torch.cuda.is_bf16_supported(including_emulation=False))


@functools.cache
def _warn_emulated() -> None:
    capability = torch.backends.cpu.get_cpu_capability()
    log.warning("bf16 autocast was asked for, but this CPU (%s) has no native bfloat16 (AVX512-BF16 or AMX): "
                "running fp32, which is about 8-40x faster here. Set %s=on to force bf16.", capability, ENV_VAR)


def use_bf16(requested: bool, device: str = "cpu") -> bool:
    """Whether a model configured with `bf16=requested` on `device` runs under bf16 autocast."""
    if not requested:
        return False
    if str(device).startswith("cuda"):  # Ampere and newer; an older GPU runs fp32 rather than emulate
        return cuda_has_bf16()
    mode = os.environ.get(ENV_VAR, "auto").strip().lower()
    if mode not in MODES:
        raise UserError(f"{ENV_VAR}={mode!r}; expected one of: {', '.join(MODES)}")
    if mode == "on" or (mode == "auto" and cpu_has_native_bf16()):
        return True
    if mode == "auto":
        _warn_emulated()
    return False


def bf16_autocast(requested: bool, device: str = "cpu"):
    """bf16 autocast on `device` where `use_bf16` says so, else a no-op context."""
    if not use_bf16(requested, device):
        return contextlib.nullcontext()
    return torch.autocast("cuda" if str(device).startswith("cuda") else "cpu", dtype=torch.bfloat16)
