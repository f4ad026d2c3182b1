"""`val-train ... env=real` against the rosbridge test robot: the recipe's online and evaluate phases
drive the product Sawyer driver through RobotEnv, with operator prompts answered on stdin. Each command is
the CLI's main() run in this process (the `in_process` fixture), its stdin given as text."""

from __future__ import annotations

import json

import numpy as np
import pytest

from val_lerobot import constants as K
from val_lerobot.datasets.open import open_dataset
from val_lerobot.record.goals import save_goal
from val_lerobot.testing.rosbridge_server import RosbridgeTestServer
from val_lerobot.testing.synthetic_dataset import EpisodeSpec, SyntheticSpec, make_synthetic_dataset


@pytest.fixture
def server():
    srv = RosbridgeTestServer(publish_hz=100.0).start()
    yield srv
    srv.stop()


def robot_args(port: int) -> list[str]:
    return [
        "robot.type=val_sawyer", "robot.host=127.0.0.1", f"robot.port={port}",
        "robot.cameras={front: {type: val_synthetic, width: 64, height: 48}}",
        "robot.discover_packages_path=val_lerobot.testing.synthetic_camera",
        "robot.connect_timeout_s=3", "robot.topic_timeout_s=1", "robot.enable_timeout_s=1",
        "robot.workspace_low=[0.2, -0.3, -0.2]", "robot.workspace_high=[0.8, 0.5, 0.5]",
    ]


@pytest.fixture
def real_data(tmp_path):
    """A 'recorded on the robot' prior dataset (no env state) and one captured goal image."""
    prior = make_synthetic_dataset(tmp_path / "prior", SyntheticSpec(
        robot_type="val_sawyer",
        episodes=[EpisodeSpec("teleop", scene_seed=0, frames=8), EpisodeSpec("teleop", scene_seed=0, frames=7)]))
    goals = tmp_path / "goals_ds"
    image = np.random.default_rng(0).integers(0, 256, (48, 48, 3), dtype=np.uint8)
    save_goal(goals, 0, {"front": image}, {"task": "open the drawer"})
    return prior, goals


def test_offline_then_online_on_the_bridge_robot(tmp_path, server, real_data, in_process):
    prior, goals = real_data
    val_train, val_eval = in_process("train"), in_process("eval")
    run_dir = tmp_path / "run"
    args = ["recipe=smoke", "env=real", f"run_dir={run_dir}", f"data.root={prior}", f"evaluate.goal_images={goals}",
            "real.scene_seed=7", *robot_args(server.port)]
    # Prompts, in order: reset before sampling the scene's goals, before online episodes 1 and 2
    # (12 steps of 6), then evaluation of the offline and the online policy on the one goal:
    # reset + "reached?" each. The operator says yes to the first and no to the second.
    answers = "\n" * 3 + "\ny\n" + "\nn\n"
    r = val_train(*args, stdin=answers)
    assert r.returncode == 0, r.stderr[-4000:]
    assert r.stderr.count("reset the scene, then press Enter") == 5
    assert r.stderr.count("did the robot reach the goal (open the drawer)?") == 2

    # The online phase drove the arm: velocity commands reached the robot's joint_command topic.
    assert len(server.velocity_commands()) > 0

    # Online experience is a LeRobot dataset of the real robot: its robot type, the scene label,
    # the goal; no simulator state.
    online = open_dataset(run_dir / "online" / "experience")
    assert online.meta.robot_type == "val_sawyer"
    assert K.OBS_ENV_STATE not in online.meta.features and K.GOAL_LATENT in online.meta.features
    assert online.meta.total_episodes == 2
    assert {int(s) for s in online.hf_dataset[K.SCENE_SEED]} == {7}

    results = json.loads((run_dir / "evaluate" / "results.json").read_text())
    assert results["judged_by"] == "operator"
    offline = results["policies"]["offline"]["practised"]["summary"]["open the drawer"]
    online_s = results["policies"]["online"]["practised"]["summary"]["open the drawer"]
    assert (offline["successes"], offline["episodes"]) == (1, 1)
    assert (online_s["successes"], online_s["episodes"]) == (0, 1)

    # val-eval on the robot with the captured goal, twice: the operator's answers are the result.
    out = tmp_path / "eval.json"
    r = val_eval(f"policy={run_dir / 'online' / 'model'}", "env=real", f"goal_images={goals}", "repeats=2",
                 "episode_steps=3", f"out={out}", *robot_args(server.port), stdin="\ny\n\nn\n")
    assert r.returncode == 0, r.stderr[-3000:]
    report = json.loads(out.read_text())
    assert report["judged_by"] == "operator" and report["summary"]["open the drawer"]["successes"] == 1
    assert [e["steps"] for e in report["episodes"]] == [3, 3]


def test_real_recipe_failures_are_clear(tmp_path, server, real_data, in_process):
    """Each failure is val-train's main() run in this process (no new interpreter per case)."""
    prior, goals = real_data
    base = ["recipe=smoke", "env=real", f"data.root={prior}", "real.scene_seed=7", *robot_args(server.port)]
    val_train_here = in_process("train")

    # No captured goals: refused before the robot is touched.
    r = val_train_here(*base, f"run_dir={tmp_path / 'a'}", "skip=online", stdin="\n" * 10)
    assert r.returncode == 2 and "evaluate.goal_images=" in r.stderr and "Traceback" not in r.stderr
    # Captured goals that are not there: refused before the run dir is written.
    r = val_train_here(*base, f"run_dir={tmp_path / 'a2'}", f"evaluate.goal_images={tmp_path / 'no_goals'}",
                       stdin="\n" * 10)
    assert r.returncode == 2 and "no goals/ folder there" in r.stderr and not (tmp_path / "a2").exists()

    # Nobody at the terminal (stdin closed): a clear message, not a silent "yes".
    r = val_train_here(*base, f"run_dir={tmp_path / 'b'}", f"evaluate.goal_images={goals}", stdin="")
    assert r.returncode == 2 and "standard input is closed" in r.stderr and "real.reset=none" in r.stderr

    # An unreachable robot names where it looked.
    bad = [a for a in base if not a.startswith("robot.port=")] + ["robot.port=1"]
    r = val_train_here(*bad, f"run_dir={tmp_path / 'c'}", f"evaluate.goal_images={goals}", stdin="\n" * 10)
    assert r.returncode == 2 and "127.0.0.1:1" in r.stderr and "Traceback" not in r.stderr


def test_robot_option_typo_fails_before_the_run_starts(tmp_path, real_data, in_process):
    prior, goals = real_data
    run_dir = tmp_path / "run"
    val_train = in_process("train")
    r = val_train("recipe=real_finetune", f"data.root={prior}", f"run_dir={run_dir}", "robot.hots=10.0.0.2", stdin="")
    assert r.returncode == 2 and "hots" in r.stderr and "SawyerConfig" in r.stderr
    assert not run_dir.exists()  # nothing trained, nothing written
    r = val_train("recipe=real_finetune", f"run_dir={run_dir}", stdin="")
    assert r.returncode == 2 and "prior data recorded on the robot" in r.stderr


def test_real_finetune_preset_is_the_papers_ten_trials():
    from val_lerobot.recipes.registry import load_recipe

    cfg = load_recipe(["recipe=real_finetune", "data.root=/data/prior", "robot.host=10.0.0.2"])
    assert cfg.env == "real" and cfg.robot == {"type": "val_sawyer", "host": "10.0.0.2"}
    assert cfg.online.env_steps // cfg.online.episode_steps == 10 and cfg.online.env_steps % cfg.online.episode_steps == 0
    assert cfg.real.reset == "prompt" and cfg.offline.steps == 25_000


def test_operator_stop_then_the_same_command_resumes(tmp_path, server, real_data, in_process):
    prior, _ = real_data
    val_train = in_process("train")
    run_dir = tmp_path / "run"
    args = ["recipe=smoke", "env=real", f"run_dir={run_dir}", f"data.root={prior}", "skip=evaluate",
            *robot_args(server.port)]
    r = val_train(*args, stdin="\n\nq\n")  # goals sampled, episode 1 practised, then q at the next reset
    assert r.returncode == 2 and "stopped at the operator's request" in r.stderr
    assert not (run_dir / "online" / "DONE.json").exists()
    assert open_dataset(run_dir / "online" / "experience").meta.total_episodes == 1

    r = val_train(*args, stdin="\n\n")  # resumes: the goals' reset, then the one episode left
    assert r.returncode == 0, r.stderr[-3000:]
    assert "resuming after episode 1" in r.stderr
    assert json.loads((run_dir / "online" / "DONE.json").read_text())["episodes"] == 2
    assert open_dataset(run_dir / "online" / "experience").meta.total_episodes == 2

