"""Fixtures for the Hub tests: a local Hub-compatible server, a tiny dataset, a CLI runner.

The product CLI runs in a subprocess with HF_ENDPOINT pointing at the local server,
HF_HUB_OFFLINE=0 and a planted fake token (huggingface_hub reads these at import time, and the
suite itself runs with HF_HUB_OFFLINE=1). Nothing in huggingface_hub or LeRobot is patched.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from val_lerobot.testing.hub_server import LocalHub
from val_lerobot.testing.synthetic_dataset import EpisodeSpec, SyntheticSpec, make_synthetic_dataset

PLANTED_TOKEN = "hf_PlantedFakeToken_4d1f0c9a7b3e5512_val"
"""The only token the test server accepts; a test greps every output and file for it."""
REPO_ID = "val-test/tiny_play"
TINY_SPEC = SyntheticSpec(
    repo_id=REPO_ID,
    episodes=[
        EpisodeSpec("play", scene_seed=100, split="train", frames=6),
        EpisodeSpec("expert:open_drawer", scene_seed=9001, split="heldout", frames=5),
    ],
)


@dataclass
class CliResult:
    args: list[str]
    returncode: int
    stdout: str
    stderr: str

    @property
    def output(self) -> str:
        return self.stdout + self.stderr


class HubEnv:
    """A running local Hub plus the environment that points subprocesses at it."""

    def __init__(self, hub: LocalHub, home: Path):
        self.hub = hub
        self.home = home
        self.lerobot_home = home / "lerobot"
        self.results: list[CliResult] = []
        self.env = {
            **os.environ,
            "HF_ENDPOINT": hub.url,
            "HF_HUB_OFFLINE": "0",
            "HF_TOKEN": PLANTED_TOKEN,
            "HF_HOME": str(home / "hf"),
            "HF_LEROBOT_HOME": str(self.lerobot_home),
            "HF_HUB_DISABLE_TELEMETRY": "1",
            "HF_HUB_DISABLE_PROGRESS_BARS": "1",
            "NO_PROXY": "127.0.0.1,localhost",
            "no_proxy": "127.0.0.1,localhost",
        }

    def run(self, *args: str, env: dict[str, str] | None = None, timeout: float = 120) -> CliResult:
        """Run `val-dataset ARGS` (as `python -m val_lerobot.cli.dataset`) against the local Hub."""
        if args and args[0] in ("push", "card") and not any(a.startswith("license=") for a in args):
            args = (*args, "license=apache-2.0")  # the licence is the uploader's choice; these tests choose this one
        cmd = [sys.executable, "-m", "val_lerobot.cli.dataset", *args]
        proc = subprocess.run(cmd, env={**self.env, **(env or {})}, capture_output=True, text=True, timeout=timeout)
        result = CliResult(list(args), proc.returncode, proc.stdout, proc.stderr)
        self.results.append(result)
        return result

    def python(self, script: Path, *args: str, env: dict[str, str] | None = None, timeout: float = 120) -> CliResult:
        proc = subprocess.run([sys.executable, str(script), *args], env={**self.env, **(env or {})},
                              capture_output=True, text=True, timeout=timeout)
        result = CliResult([str(script), *args], proc.returncode, proc.stdout, proc.stderr)
        self.results.append(result)
        return result


@pytest.fixture
def hub_env(tmp_path):
    hub = LocalHub(tmp_path / "hub_store", tokens={PLANTED_TOKEN}).start()
    try:
        yield HubEnv(hub, tmp_path / "home")
    finally:
        hub.stop()


@pytest.fixture(scope="session")
def tiny_dataset_master(tmp_path_factory) -> Path:
    """A 2-episode dataset (48x48 image frames, state/action (4,), scene seed/split) built once."""
    return make_synthetic_dataset(tmp_path_factory.mktemp("tiny") / "tiny_play", TINY_SPEC)


@pytest.fixture
def tiny_dataset(tiny_dataset_master, tmp_path) -> Path:
    """A private copy of the tiny dataset for one test."""
    import shutil

    dst = tmp_path / "src" / "tiny_play"
    shutil.copytree(tiny_dataset_master, dst)
    return dst


def _dataset_file_bytes(root: Path) -> dict[str, bytes]:
    """Every file of a dataset folder except huggingface_hub's .cache/ and the card."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if p.is_file() and not rel.startswith(".cache/") and rel != "README.md":
            out[rel] = p.read_bytes()
    return out


@pytest.fixture
def file_bytes():
    """`file_bytes(root)` -> {relative path: bytes} of a dataset folder (no .cache/, no README.md)."""
    return _dataset_file_bytes


@pytest.fixture
def planted_token() -> str:
    return PLANTED_TOKEN


@pytest.fixture
def repo_id() -> str:
    return REPO_ID
