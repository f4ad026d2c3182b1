"""Fixtures for the model tests: a tiny on-disk LeRobotDataset and fixed image batches."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from val_lerobot.testing.model_fixtures import write_tiny_dataset


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> Path:
    return write_tiny_dataset(tmp_path_factory.mktemp("ds") / "tiny")


@pytest.fixture(autouse=True)
def one_thread():
    """One intra-op thread: on the shared 2-core machine this is faster and steadier than two."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture
def bf16_everywhere(monkeypatch):
    """bf16 autocast even on a CPU without native bf16 (emulated, slower): for tests of bf16 numerics."""
    monkeypatch.setenv("VAL_CPU_BF16", "on")
