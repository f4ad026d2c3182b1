"""Numeric options carry their ranges and task names are checked: one line, exit 2, nothing written."""

import pytest

from val_lerobot.cli.eval import main as eval_main
from val_lerobot.cli.train import main as train_main


@pytest.mark.parametrize(
    "bad, expected",
    [
        ("offline.steps=-5", "offline.steps must be a finite number >= 0"),
        ("online.env_steps=-3", "online.env_steps must be a finite number >= 0"),
        ("offline.reward.epsilon=inf", "offline.reward.epsilon must be a finite number > 0"),
        ("offline.reward.epsilon=-1", "offline.reward: reward epsilon must be > 0"),
        ("offline.batch_size=0", "offline.batch_size must be a finite number >= 1"),
        ("offline.relabel.keep=0.5", "offline.relabel: relabelling fractions must be >= 0 and sum to 1"),
        ("online.episode_steps=0", "online.episode_steps must be a finite number >= 1"),
        ("online.goal_pool=0", "online.goal_pool must be a finite number >= 1"),
        ("online.updates_per_env_step=-1", "online.updates_per_env_step must be a finite number >= 0"),
        ("offline.policy.beta=0", "invalid configuration for offline.policy: beta must be > 0"),
        ("online.policy.exploration_scale=-1", "invalid configuration for online.policy: exploration_scale must be >= 0"),
        ("offline.beta=1e6", "option 'offline.beta' is now offline.policy.beta"),
        ("online.online_fraction=0.5", "option 'online.online_fraction' is now online.practice_share"),
        ("online.practice_share=1.5", "online.practice_share must be in [0, 1]"),
        ("afford.temperature=0", "afford.temperature must be a finite number > 0"),
        ("afford.rest_quantile=0", "afford.rest_quantile must be in (0, 1]"),
        ("represent.lr=inf", "lr must be a finite number > 0"),
        ("evaluate.episodes_per_task=0", "evaluate.episodes_per_task must be a finite number >= 1"),
        ("evaluate.tasks=[fly]", "evaluate.tasks: unknown task(s) 'fly'; the tasks are open_drawer, close_drawer"),
    ],
)
def test_val_train_refuses_out_of_range_values_before_writing_anything(tmp_path, capsys, bad, expected):
    run_dir = tmp_path / "run"
    code = train_main(["recipe=smoke", bad, f"run_dir={run_dir}"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("val-train: error: ") and expected in err and len(err.strip().splitlines()) == 1, err
    assert not run_dir.exists()


def test_val_eval_names_the_unknown_task_and_the_known_ones(tmp_path, capsys):
    code = eval_main(["policy=some/policy", "tasks=[fly]", f"out={tmp_path / 'r.json'}"])
    err = capsys.readouterr().err
    assert code == 2 and "unknown task(s) 'fly'" in err and "open_drawer" in err, err
    assert "no evaluation scene affords" not in err and len(err.strip().splitlines()) == 1
