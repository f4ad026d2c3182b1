"""A run directory refuses a different configuration, names what differs, and lets a run started
before a setting existed go on."""

import logging

import pytest
import yaml

from val_lerobot.errors import UserError
from val_lerobot.policies.awac.knobs import PracticeKnobs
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
    run.close()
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
    del saved["online"]["policy"]["beta"]  # the run's config.yaml predates online.policy.beta
    _rewrite(tmp_path, saved)
    Run(cfg).prepare()
    assert yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["online"]["policy"]["beta"] is None  # recorded now


def test_a_setting_added_since_but_set_is_a_difference_and_is_named(tmp_path):
    _, saved = _started(tmp_path)
    del saved["online"]["policy"]["beta"]
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError, match=r"\(online\.policy\.beta \(new since this run\) differ\)"):
        Run(RecipeConfig(run_dir=tmp_path / "run", online=OnlineConfig(policy=PracticeKnobs(beta=3.0)))).prepare()


def test_a_setting_that_no_longer_exists_is_named(tmp_path):
    cfg, saved = _started(tmp_path)
    saved["online"]["retired_key"] = 3
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError, match=r"\(online\.retired_key differ\)"):
        Run(cfg).prepare()


def test_a_run_dir_from_before_the_relabel_and_reward_keys_moved_is_refused_naming_the_old_keys(tmp_path):
    cfg, saved = _started(tmp_path)
    offline = saved["offline"]
    offline["epsilon"] = offline.pop("reward")["epsilon"]  # offline.reward.epsilon was offline.epsilon
    relabel = offline.pop("relabel")
    offline.update(keep=relabel["keep"], future=relabel["future"], affordance=relabel["affordance"])
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError) as e:
        Run(cfg).prepare()
    for key in ("offline.epsilon", "offline.keep", "offline.future", "offline.affordance"):
        assert key in str(e.value)


def test_a_rerun_may_change_the_thread_count_and_says_so(tmp_path, caplog):
    cfg, _ = _started(tmp_path)
    again = RecipeConfig(run_dir=tmp_path / "run", threads=1)
    with caplog.at_level(logging.INFO, logger="val_lerobot"):
        Run(again).prepare()
    assert "threads was 0, now 1" in caplog.text
    assert yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["threads"] == 1
    with pytest.raises(UserError, match=r"\(seed differ\)"):  # what the run computes still may not change
        Run(RecipeConfig(run_dir=tmp_path / "run", threads=2, seed=5)).prepare()


def test_a_copied_run_dir_goes_on_in_its_new_place(tmp_path, caplog):
    import shutil

    _started(tmp_path)
    shutil.copytree(tmp_path / "run", tmp_path / "copy")
    with caplog.at_level(logging.INFO, logger="val_lerobot"):
        Run(RecipeConfig(run_dir=tmp_path / "copy")).prepare()
    assert "run_dir was" in caplog.text and "copied or moved" in caplog.text
    assert yaml.safe_load((tmp_path / "copy" / "config.yaml").read_text())["run_dir"] == str(tmp_path / "copy")


def test_a_second_process_in_a_run_dir_in_use_is_refused(tmp_path):
    import os
    import subprocess
    import sys

    cfg, _ = _started(tmp_path)
    holder = Run(cfg)
    holder.prepare()  # this process holds the run dir now
    # One other process (one interpreter start) tries twice: now, and again once told the holder let go.
    code = ("import sys\nfrom val_lerobot.errors import UserError\n"
            "from val_lerobot.recipes.config import RecipeConfig; from val_lerobot.recipes.run import Run\n"
            "def attempt():\n"
            "    try:\n"
            f"        Run(RecipeConfig(run_dir={str(tmp_path / 'run')!r})).prepare()\n"
            "    except UserError as e:\n"
            "        print('refused:', e, flush=True)\n"
            "    else:\n"
            "        print('prepared', flush=True)\n"
            "attempt()\nsys.stdin.readline()\nattempt()\n")
    other = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        first = other.stdout.readline()
        assert first.startswith("refused:") and f"is in use by another val-train (pid {os.getpid()})" in first, first
        holder.close()  # released: the same command goes on
        out, err = other.communicate("go\n", timeout=120)
    finally:
        if other.poll() is None:
            other.kill()
            other.wait()
    assert other.returncode == 0 and out == "prepared\n", err[-2000:]


def _finished(tmp_path, phases: dict[str, bool], **offline) -> RecipeConfig:
    """A run dir whose `phases` are finished (True: with a checkpoint left, as training phases leave one)."""
    from val_lerobot.recipes.config import OfflineConfig

    cfg = RecipeConfig(run_dir=tmp_path / "run", offline=OfflineConfig(**offline))
    run = Run(cfg)
    run.prepare()
    run.close()
    for phase, with_checkpoint in phases.items():
        run.mark_done(phase, {"model": str(tmp_path / "run" / phase / "model"), "trained": True})
        if with_checkpoint:
            (run.phase_dir(phase) / "checkpoint" / "model").mkdir(parents=True)
            (run.phase_dir(phase) / "checkpoint" / "state.pt").write_bytes(b"x")
            (run.phase_dir(phase) / "checkpoint" / "model" / "model.safetensors").write_bytes(b"x")
    return cfg


def test_raising_offline_steps_continues_the_phase_and_sets_later_phases_aside(tmp_path, caplog):
    _finished(tmp_path, {"represent": True, "afford": True, "offline": True, "online": True, "evaluate": False},
              steps=50)
    (tmp_path / "run" / "online" / "experience.txt").write_text("practice made from the 50-step policy")
    from val_lerobot.recipes.config import OfflineConfig

    longer = RecipeConfig(run_dir=tmp_path / "run", offline=OfflineConfig(steps=80))
    with caplog.at_level(logging.INFO, logger="val_lerobot"):
        Run(longer).prepare()
    run = tmp_path / "run"
    assert not (run / "offline" / "DONE.json").exists() and (run / "offline" / "checkpoint").is_dir()
    assert (run / "represent" / "DONE.json").exists() and (run / "afford" / "DONE.json").exists()  # untouched
    assert not (run / "online").exists() and not (run / "evaluate").exists()
    [aside] = (run / "superseded").iterdir()
    assert sorted(p.name for p in aside.iterdir()) == ["evaluate", "online"]
    assert (aside / "online" / "experience.txt").read_text() == "practice made from the 50-step policy"  # kept
    assert yaml.safe_load((run / "config.yaml").read_text())["offline"]["steps"] == 80
    assert "offline.steps 50 -> 80" in caplog.text and "continues from its last checkpoint" in caplog.text
    Run(longer).prepare()  # the same command again: nothing more to set aside
    assert len(list((run / "superseded").iterdir())) == 1


def test_raising_represent_steps_sets_every_later_phase_aside_even_one_raised_too(tmp_path):
    _finished(tmp_path, {"represent": True, "afford": True, "offline": True}, steps=50)
    from dataclasses import replace

    from val_lerobot.recipes.config import OfflineConfig

    represent = RecipeConfig().represent
    cfg = RecipeConfig(run_dir=tmp_path / "run", offline=OfflineConfig(steps=80),
                       represent=replace(represent, steps=represent.steps + 10))
    Run(cfg).prepare()
    run = tmp_path / "run"
    assert not (run / "represent" / "DONE.json").exists() and (run / "represent" / "checkpoint").is_dir()
    [aside] = (run / "superseded").iterdir()
    assert sorted(p.name for p in aside.iterdir()) == ["afford", "offline"]  # trained on the shorter VQ-VAE


def test_steps_may_not_be_lowered_and_a_finished_phase_needs_its_checkpoint(tmp_path):
    from val_lerobot.recipes.config import OfflineConfig

    _finished(tmp_path, {"offline": False}, steps=50)
    with pytest.raises(UserError, match=r"\(offline\.steps differ\).*may be raised to continue the run, never lowered"):
        Run(RecipeConfig(run_dir=tmp_path / "run", offline=OfflineConfig(steps=40))).prepare()
    with pytest.raises(UserError, match=r"offline\.steps 50 -> 80 asks the finished offline phase to train on, but "
                                        r".*holds no checkpoint to continue from"):
        Run(RecipeConfig(run_dir=tmp_path / "run", offline=OfflineConfig(steps=80))).prepare()
    assert (tmp_path / "run" / "offline" / "DONE.json").exists()  # refused: nothing changed
    assert yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())["offline"]["steps"] == 50
    with pytest.raises(UserError, match=r"\(seed differ\)"):  # raising steps excuses no other difference
        Run(RecipeConfig(run_dir=tmp_path / "run", seed=7, offline=OfflineConfig(steps=80))).prepare()


def test_run_log_records_a_continued_run_and_stops_at_close(tmp_path, caplog):
    import shutil

    from val_lerobot.recipes.config import OfflineConfig

    _finished(tmp_path, {"offline": True}, steps=50)
    shutil.copytree(tmp_path / "run", tmp_path / "other")
    caplog.set_level(logging.INFO, logger="val_lerobot")  # as the CLI sets it
    run = Run(RecipeConfig(run_dir=tmp_path / "run", offline=OfflineConfig(steps=80)))
    run.prepare()
    run.close()
    text = (tmp_path / "run" / "run.log").read_text()
    assert "offline.steps 50 -> 80" in text and "continues from its last checkpoint" in text
    other = Run(RecipeConfig(run_dir=tmp_path / "other", offline=OfflineConfig(steps=90)))
    other.prepare()
    other.close()
    assert "50 -> 90" in (tmp_path / "other" / "run.log").read_text()
    assert "50 -> 90" not in (tmp_path / "run" / "run.log").read_text()  # a closed run's log stays closed
    handlers = [h for h in logging.getLogger("val_lerobot").handlers if isinstance(h, logging.FileHandler)]
    assert not any(str(tmp_path) in h.baseFilename for h in handlers)


def test_a_refused_config_leaves_no_handler_and_no_lock(tmp_path):
    cfg, _ = _started(tmp_path, env_steps=100)
    before = list(logging.getLogger("val_lerobot").handlers)
    with pytest.raises(UserError, match="different configuration"):
        Run(RecipeConfig(run_dir=tmp_path / "run", online=OnlineConfig(env_steps=200))).prepare()
    assert logging.getLogger("val_lerobot").handlers == before
    run = Run(cfg)
    run.prepare()  # not locked by the refused one
    run.close()


def test_a_changed_default_is_refused_with_the_overrides_that_keep_the_run_as_it_was(tmp_path):
    from val_lerobot.recipes.config import RepresentConfig

    assert RepresentConfig().bf16 is True and RepresentConfig(model="ccvae").bf16 is False
    assert RepresentConfig(model="ccvae", bf16=True).bf16 is True
    cvae = RecipeConfig(run_dir=tmp_path / "run", represent=RepresentConfig(model="ccvae"))
    run = Run(cvae)
    run.prepare()
    run.close()
    saved = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    assert saved["represent"]["bf16"] is False
    saved["represent"]["bf16"] = True  # a CVAE run started when bf16 was every model's default
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError, match=r"\(represent\.bf16 differ\).*or give represent\.bf16=true to go on"):
        Run(cvae).prepare()
    as_was = RecipeConfig(run_dir=tmp_path / "run", represent=RepresentConfig(model="ccvae", bf16=True))
    Run(as_was).prepare()


def test_no_override_is_offered_for_a_key_this_version_does_not_know(tmp_path):
    cfg, saved = _started(tmp_path)
    saved["online"]["retired_key"] = 3
    _rewrite(tmp_path, saved)
    with pytest.raises(UserError) as e:
        Run(cfg).prepare()
    assert "or give" not in str(e.value)


def test_a_given_models_training_settings_are_no_difference(tmp_path, caplog):
    """A CCRIG run given its CVAE (represent.path=) and saved when represent.bf16 defaulted to true
    goes on: the phase trains nothing, so how it would train is unused."""
    from val_lerobot.recipes.config import RepresentConfig

    given = RecipeConfig(run_dir=tmp_path / "run", represent=RepresentConfig(model="ccvae", path=str(tmp_path)))
    run = Run(given)
    run.prepare()
    run.close()
    saved = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    saved["represent"]["bf16"] = True
    _rewrite(tmp_path, saved)
    with caplog.at_level(logging.INFO, logger="val_lerobot"):
        Run(given).prepare()
    assert "represent.bf16 was True, now False (unused: the represent phase took a given model)" in caplog.text
