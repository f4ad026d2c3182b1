"""Fixtures for the recipe tests: the smoke recipe's prior data, collected once per seed for the session.

Collecting the smoke recipe's 3 play episodes is the slowest part of a smoke run, and many tests make
runs that differ only after it (offline steps, online workers, kills). `smoke_prior(seed, run_dir)` gives
such a run dir the collect phase exactly as the run would have left it (prior/ and collect/DONE.json, its
root pointing into this run dir), so the run skips the collect phase and goes on from there. The data is
collected by the product's own collect phase, once per seed, shared by the xdist workers through a file
lock under the session's common base temp dir; each test gets its own copy and never touches the master.
Tests of the collect phase itself (the end-to-end smoke run, kills at collect:done) still collect.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import shutil
from pathlib import Path

import pytest


def _session_root(tmp_path_factory) -> Path:
    """A folder every xdist worker of this session sees: the parent of the workers' own base temps."""
    base = tmp_path_factory.getbasetemp()
    root = (base.parent if base.name.startswith("popen-gw") else base) / "shared_smoke_prior"
    root.mkdir(parents=True, exist_ok=True)
    return root


@contextlib.contextmanager
def _locked(path: Path):
    with open(path, "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _collect(seed: int, run_dir: Path) -> None:
    """The smoke recipe's collect phase for `seed`, as run_recipe runs it, into `run_dir`."""
    from val_lerobot.options import parse_args  # noqa: F401  (imported first: the recipe parser uses it)
    from val_lerobot.recipes.phases.collect import phase_collect
    from val_lerobot.recipes.phases.common import Artifacts
    from val_lerobot.recipes.registry import load_recipe
    from val_lerobot.recipes.run import Run
    from val_lerobot.recipes.runner import seed_phase

    cfg = load_recipe(["recipe=smoke", f"seed={seed}", "threads=1", f"run_dir={run_dir}"])
    run = Run(cfg)
    seed_phase(cfg.seed, "collect")
    summary = phase_collect(run, Artifacts())
    run.mark_done("collect", summary)


@pytest.fixture(scope="session")
def smoke_prior(tmp_path_factory):
    """smoke_prior(seed, run_dir): `run_dir` (new) gets the smoke recipe's finished collect phase for `seed`."""
    root = _session_root(tmp_path_factory)

    def give(seed: int, run_dir: Path) -> Path:
        master = root / f"seed{seed}"
        with _locked(root / f"seed{seed}.lock"):
            if not (master / "collect" / "DONE.json").is_file():
                shutil.rmtree(master, ignore_errors=True)
                _collect(seed, master)
        run_dir = Path(run_dir)
        assert not run_dir.exists(), f"{run_dir} exists: smoke_prior makes a new run dir"
        shutil.copytree(master / "prior", run_dir / "prior")
        shutil.copytree(master / "collect", run_dir / "collect")
        done = json.loads((master / "collect" / "DONE.json").read_text())
        assert Path(done["root"]) == master / "prior"
        done["root"] = str(run_dir / "prior")  # as the collect phase run in run_dir writes it
        (run_dir / "collect" / "DONE.json").write_text(json.dumps(done, indent=2, default=str))
        return run_dir

    return give


@pytest.fixture
def in_process(capsys, monkeypatch):
    """in_process(cli="train")(*args, stdin=None): val-<cli>'s main(args) run in this process, as the
    console script runs it (its log lines on stderr at INFO, as its logging.basicConfig puts them;
    stdin from `stdin` when given): returncode, stdout, stderr. No new interpreter per command."""
    import io
    import logging
    import sys
    from importlib import import_module
    from types import SimpleNamespace

    formats = {"train": "%(asctime)s %(levelname)s %(name)s: %(message)s", "eval": "%(levelname)s %(name)s: %(message)s"}

    def make(cli: str = "train"):
        main = import_module(f"val_lerobot.cli.{cli}").main

        def run(*args, stdin: str | None = None):
            capsys.readouterr()  # what ran before is not this command's output
            if stdin is not None:
                monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
            root = logging.getLogger()
            handler = logging.StreamHandler(sys.stderr)  # sys.stderr is capsys's now
            handler.setFormatter(logging.Formatter(formats.get(cli, formats["train"])))
            level = root.level
            root.addHandler(handler)
            root.setLevel(logging.INFO)
            try:
                rc = main(list(args))
            finally:
                root.removeHandler(handler)
                root.setLevel(level)
            out = capsys.readouterr()
            return SimpleNamespace(returncode=rc, stdout=out.out, stderr=out.err)

        return run

    return make


@pytest.fixture(scope="session")
def copy_finished_phases():
    """copy_finished_phases(src, dst, phases): see _copy_finished_phases."""
    return _copy_finished_phases


def _copy_finished_phases(src: Path, dst: Path, phases: tuple[str, ...]) -> Path:
    """Give `dst` (a run dir made by smoke_prior for the same command as `src`) the finished `phases` of `src`,
    as a run of that command killed right after the last of them leaves its dir: the phase folders, config.yaml
    and the prior's latent cache, every path in their JSON/YAML pointing into `dst`. A test whose kill lands in a
    later phase starts there, instead of training the same models again bit for bit."""
    for name in (*phases, "prior.latents"):
        if (src / name).is_dir():
            shutil.copytree(src / name, dst / name)
    shutil.copyfile(src / "config.yaml", dst / "config.yaml")
    for path in [dst / "config.yaml", *(p for name in phases for p in (dst / name).rglob("*.json"))]:
        path.write_text(path.read_text().replace(str(src), str(dst)))
    return dst
