"""A run directory refuses a different configuration, names what differs, and lets a run started
before a setting existed go on."""

import logging

import pytest
import yaml

from val_lerobot.errors import UserError
from val_lerobot.recipes.config import OnlineConfig, RecipeConfig
from val_lerobot.recipes.run import Run


@pytest.fixture(autouse=True)
def _no_run_log_handlers():
    """Run.prepare attaches a file handler per run dir; detach them so tmp dirs can go."""
    logger = logging.getLogger("val_lerobot")
    before = list(logger.handlers)
    yield
    for h in logger.handlers[len(before):]:
        logger.removeHandler(h)
        h.close()


def _started(tmp_path, **online) -> tuple[RecipeConfig, dict]:
    cfg = RecipeConfig(run_dir=tmp_path / "run", online=OnlineConfig(**online))
    run = Run(cfg)
    run.prepare()
    run.unlock()
    return cfg, yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())


def _rewrite(tmp_path, saved: dict) -> None:
    (tmp_path / "run" / "config.yaml").write_text(yaml.safe_dump(saved, sort_keys=False))


def test_the_same_config_goes_on_and_a_changed_one_is_named(tmp_path):
    cfg, _ = _started(tmp_path, env_steps=100)
    Run(cfg).prepare()  # the same command again: resume
    with pytest.raises(UserError, match=r"different configuration \(online\.env_steps differ\)"):
        Run(RecipeConfig(run_dir=tmp_path / "run", online=OnlineConfig(env_steps=200))).prepare()


def test_a_setting_added_since_the_run_started_is_no_difference_at_its_default(tmp_path):
    cfg, saved = _started(tmp_path)
    del saved["online"]["policy_lr"]  # the run's config.yaml predates online.policy_lr
    _rewrite(tmp_path, saved)
    Run(cfg).prepare()
    assert yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["online"]["policy_lr"] is None  # recorded now


def test_a_setting_added_since_but_set_is_a_difference_and_is_named(tmp_path):
    _, saved = _started(tmp_path)
    del saved["online"]["policy_lr"]
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError, match=r"\(online\.policy_lr \(new since this run\) differ\)"):
        Run(RecipeConfig(run_dir=tmp_path / "run", online=OnlineConfig(policy_lr=1e-5))).prepare()


def test_a_setting_that_no_longer_exists_is_named(tmp_path):
    cfg, saved = _started(tmp_path)
    saved["online"]["retired_key"] = 3
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError, match=r"\(online\.retired_key differ\)"):
        Run(cfg).prepare()


def test_a_rerun_may_change_the_thread_count_and_says_so(tmp_path, caplog):
    cfg, _ = _started(tmp_path)
    again = RecipeConfig(run_dir=tmp_path / "run", threads=1)
    with caplog.at_level(logging.INFO, logger="val_lerobot"):
        Run(again).prepare()
    assert "threads was 0, now 1" in caplog.text
    assert yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["threads"] == 1
    with pytest.raises(UserError, match=r"\(seed differ\)"):  # what the run computes still may not change
        Run(RecipeConfig(run_dir=tmp_path / "run", threads=2, seed=5)).prepare()


def test_a_second_process_in_a_run_dir_in_use_is_refused(tmp_path):
    import os
    import subprocess
    import sys

    cfg, _ = _started(tmp_path)
    holder = Run(cfg)
    holder.prepare()  # this process holds the run dir now
    code = ("from val_lerobot.recipes.config import RecipeConfig; from val_lerobot.recipes.run import Run\n"
            f"Run(RecipeConfig(run_dir={str(tmp_path / 'run')!r})).prepare()")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and f"is in use by another val-train (pid {os.getpid()})" in r.stderr
    holder.unlock()  # released: the same command goes on
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
