"""The smoke recipe runs every phase end to end through the CLI, and a rerun skips finished phases."""

import json
import subprocess
import sys

import numpy as np
import yaml

from val_lerobot import constants as K
from val_lerobot.datasets.open import open_dataset


def val_train(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "val_lerobot.cli.train", *args], capture_output=True, text=True,
                          timeout=600, cwd=cwd)


def test_smoke_recipe_end_to_end(tmp_path, capsys, in_process):
    run_dir = tmp_path / "run"
    # A softer AWAC temperature offline, another one and less exploration noise for practice, half an
    # update per env step; the PixelCNN conditioned per position and validated on the last prior episode;
    # every online and evaluation episode starts the hand at its own offset from home.
    args = ("recipe=smoke", f"run_dir={run_dir}", "seed=1", "offline.policy.beta=3.0", "online.policy.beta=10",
            "online.policy.exploration_scale=0.5", "online.updates_per_env_step=0.5", "afford.conditioning=spatial",
            "afford.val_episodes=1", "sim.start_noise=0.03")
    r = val_train(*args)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "the optimizer goes on from the offline phase's" in r.stderr  # one run from offline to online
    assert "online: AWAC temperature 10 (the offline policy's: 3)" in r.stderr
    for phase in ("collect", "represent", "afford", "offline", "online", "evaluate"):
        assert (run_dir / phase / "DONE.json").is_file(), phase
    resolved = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert resolved["name"] == "smoke" and resolved["seed"] == 1 and resolved["online"]["env_steps"] == 12

    # Online experience is an ordinary LeRobot dataset with the goal of each episode.
    online = open_dataset(run_dir / "online" / "experience")
    done = json.loads((run_dir / "online" / "DONE.json").read_text())
    assert online.meta.total_episodes == done["episodes"] >= 2
    assert K.GOAL_IMAGE in online.meta.features and K.GOAL_LATENT in online.meta.features
    assert done["env_steps"] >= 12
    from val_lerobot.sim.scene import EE_HOME

    frames = online.hf_dataset.with_format("numpy")
    first = np.stack(frames[K.OBS_STATE])[np.asarray(frames["frame_index"]) == 0][:, :3]
    assert len(first) == done["episodes"] and np.all(np.abs(first - EE_HOME).max(1) > 2e-3)  # not at home
    assert np.abs(first - EE_HOME).max() <= 0.03 + 2e-3
    assert json.loads((run_dir / "evaluate" / "results.json").read_text())["start_noise"] == 0.03
    # Each practice episode's metrics row says how far from its goal it ended, in eps units.
    rows = [json.loads(line) for line in (run_dir / "online" / "metrics.jsonl").read_text().splitlines()]
    rows = [r for r in rows if "goal_distance_eps" in r]
    assert len(rows) == done["episodes"] and all(r["goal_distance_eps"] > 0 for r in rows)

    # The PixelCNN's NLL on the held-out episode is logged at its checkpoint and reported at the end.
    afford = json.loads((run_dir / "afford" / "DONE.json").read_text())
    assert afford["final"]["val_nll_bits_per_code"] > 0
    rows = [json.loads(line) for line in (run_dir / "afford" / "metrics.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows if "val_nll_bits_per_code" in r] == [2]

    # Models load back as the plugin types LeRobot knows.
    for phase, kind in (("represent", "val_vqvae"), ("afford", "val_pixelcnn"), ("offline", "val_awac")):
        cfg = json.loads((run_dir / phase / "model" / "config.json").read_text())
        assert cfg["type"] == kind
        if kind == "val_pixelcnn":
            assert cfg["conditioning"] == "spatial"
    # offline.policy.* made the offline policy; online.policy.* changed practice's, and only what it names
    assert (cfg["beta"], cfg["exploration_scale"], cfg["critic"], cfg["trunk"]) == (3.0, 1.0, True, "mlp")
    cfg = json.loads((run_dir / "online" / "model" / "config.json").read_text())
    assert (cfg["beta"], cfg["exploration_scale"], cfg["critic"], cfg["trunk"]) == (10.0, 0.5, True, "mlp")

    # The report: metrics, plots, the affordance goals practised on, evaluation episodes, summary.
    report = run_dir / "report"
    for name in ("metrics.json", "learning_curve.png", "success.png", "affordance_goals.png",
                 "evaluation_episodes.rrd", "summary.md"):
        assert (report / name).is_file() and (report / name).stat().st_size > 0, name
    metrics = json.loads((report / "metrics.json").read_text())
    assert [p["env_steps"] for p in metrics["learning_curve"]] == [0, 6, 12]  # online.eval_every=6
    assert set(metrics["evaluation"]) == {"offline", "online"}
    summary = (report / "summary.md").read_text()
    tasks = [t for t in metrics["evaluation"]["online"]["practised"] if t != "mean"]
    assert tasks and all(f"| {t} |" in summary for t in tasks)

    # A rerun of the same command finds every phase done.
    again = in_process()(*args)  # main() in this process: the same command, its log on stderr
    assert again.returncode == 0 and again.stderr.count("already done, skipping") == 6

    # The same run dir with another configuration is refused, naming what differs.
    other = in_process()(*["seed=2" if a == "seed=1" else a for a in args])  # refused before any phase
    assert other.returncode == 2 and "different configuration (seed differ)" in other.stderr


def test_unknown_recipe_and_key_fail_clearly(tmp_path, capsys, in_process):
    val_train = in_process()  # refusals: the same main(), without a new interpreter per case
    r = val_train("recipe=nope")
    assert r.returncode == 2 and "unknown recipe 'nope'" in r.stderr and "smoke" in r.stderr
    r = val_train("recipe=smoke", "offline.stpes=3")
    assert r.returncode == 2 and "unknown option 'offline.stpes'; did you mean offline.steps" in r.stderr
    r = val_train("recipe=smoke", "skip=represent,teleport")
    assert r.returncode == 2 and "unknown phase(s) teleport" in r.stderr
    # A key that moved names its new home; one that went says so (one line, exit 2, before any phase runs).
    r = val_train("recipe=smoke", "offline.beta=1e6")
    assert r.returncode == 2 and "option 'offline.beta' is now offline.policy.beta" in r.stderr
    assert "Traceback" not in r.stderr
    for old, new in (("online.beta", "online.policy.beta"), ("offline.critic", "offline.policy.critic"),
                     ("online.critic", "online.policy.critic"), ("offline.bf16", "offline.policy.bf16"),
                     ("online.exploration_scale", "online.policy.exploration_scale"), ("offline.keep", "offline.relabel.keep"),
                     ("online.online_fraction", "online.practice_share")):
        r = val_train("recipe=smoke", f"--{old}=1")
        assert r.returncode == 2 and f"option '{old}' is now {new}" in r.stderr, old
    for gone in ("offline.n_step", "offline.trunk", "offline.policy_avg_tau", "online.policy_lr"):
        r = val_train("recipe=smoke", f"{gone}=1")
        assert r.returncode == 2 and f"option '{gone}' was removed" in r.stderr, gone
    # A task the evaluation scenes cannot show is refused before anything trains or is written.
    r = val_train("recipe=smoke", f"run_dir={tmp_path / 'no_drawer'}", "evaluate.tasks=[close_drawer]")
    assert r.returncode == 2 and "close_drawer is possible in none of the practised evaluation scenes [1000000]" in r.stderr
    assert "evaluate.scene_seeds" in r.stderr and not (tmp_path / "no_drawer").exists()
    # A given model that is not there: refused before the run dir pins the wrong path in its config.yaml.
    r = val_train("recipe=smoke", f"run_dir={tmp_path / 'typo'}", f"represent.path={tmp_path / 'no_such_model'}")
    assert r.returncode == 2 and f"represent.path={tmp_path / 'no_such_model'}: model not found" in r.stderr
    assert not (tmp_path / "typo").exists()
    r = val_train("recipe=smoke", "afford.model=none")  # online practice would have no goals
    assert r.returncode == 2 and "afford.model=none leaves online practice without goals" in r.stderr
    r = val_train("recipe=smoke", "offline.policy.beta=0")
    assert r.returncode == 2 and "for offline.policy: beta must be > 0" in r.stderr
    r = val_train("recipe=smoke", "online.policy.beta=-1")
    assert r.returncode == 2 and "for online.policy: beta must be > 0" in r.stderr
    r = val_train("recipe=smoke", "evaluate.stop_at_goal=-1")
    assert r.returncode == 2 and "evaluate.stop_at_goal must be >= 0" in r.stderr
    r = val_train("recipe=smoke", "online.stop_at_goal=-1")
    assert r.returncode == 2 and "online.stop_at_goal must be >= 0" in r.stderr
    r = val_train("recipe=smoke", "online.policy.exploration_scale=-1")
    assert r.returncode == 2 and "for online.policy: exploration_scale must be >= 0" in r.stderr
    r = val_train("recipe=smoke", "sim.start_noise=0.5")
    assert r.returncode == 2 and "sim.start_noise must be within 0..0.1 m" in r.stderr
    r = val_train("recipe=smoke", "env=real", "sim.start_noise=0.02")
    assert r.returncode == 2 and "a real robot starts where its reset puts it" in r.stderr
    r = val_train("recipe=smoke", "offline.policy.critic=false", "online.policy.beta=3")
    assert r.returncode == 2 and "but offline.policy.critic=false trains none" in r.stderr
    r = val_train("recipe=smoke", "online.policy.critic=false", "online.policy.beta=3")
    assert r.returncode == 2 and "but online.policy.critic=false trains none" in r.stderr
    r = val_train("recipe=smoke", "online.missed_goals=forget")
    assert r.returncode == 2 and "online.missed_goals" in r.stderr and "hindsight" in r.stderr


def test_a_zero_calibrated_epsilon_is_refused_with_the_way_out(tmp_path, capsys, smoke_prior, in_process):
    # the untrained VQ-VAE of seed 0 maps every smoke frame to the same codes: median step 0
    r = in_process()("recipe=smoke", "seed=0", "represent.steps=0", f"run_dir={smoke_prior(0, tmp_path / 'run')}",
                  "offline.epsilon_scale=0.5", "threads=1")
    assert r.returncode == 2 and "it is 0 in these vqvae latents" in r.stderr
    assert "offline.epsilon_scale=0 offline.reward.epsilon=E" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "run" / "offline" / "DONE.json").exists()


def test_help_lists_recipes_and_keys(capsys, in_process):
    r = in_process()("--help")
    assert r.returncode == 0 and "smoke" in r.stdout and "offline.reward.epsilon" in r.stdout


def test_ccrig_baseline_runs_every_phase_on_cvae_latents(tmp_path, capsys, smoke_prior, in_process):
    run_dir = smoke_prior(0, tmp_path / "ccrig")  # the prior data of seed 0, collected once; every later phase runs
    val_eval = in_process("eval")  # val-eval's main() in this process: each case without a new interpreter
    # The agent stops at its goal in practice and in evaluation; at 1e4 x eps every goal is "reached" at once.
    r = in_process()("recipe=smoke", f"run_dir={run_dir}", "represent.model=ccvae", "afford.model=ccvae",
                  "offline.epsilon_scale=1.0", "online.stop_at_goal=1e4", "evaluate.stop_at_goal=1e4")
    assert r.returncode == 0, r.stderr[-3000:]
    # eps calibrated to the CVAE latent once, and the same eps used online
    offline_done = json.loads((run_dir / "offline" / "DONE.json").read_text())
    eps = offline_done["epsilon"]
    assert eps > 0 and eps != 1.0 and json.loads((run_dir / "online" / "DONE.json").read_text())["epsilon"] == eps
    assert "reward eps = " in (run_dir / "run.log").read_text()
    rep = json.loads((run_dir / "represent" / "model" / "config.json").read_text())
    awac = json.loads((run_dir / "offline" / "model" / "config.json").read_text())
    assert rep["type"] == "val_ccvae" and awac["type"] == "val_awac"
    goal_dim = rep["latent_dim"] + rep["context_dim"]
    assert awac["latent_dim"] == goal_dim and awac["vqvae_path"] is None  # acts on CVAE latents
    assert awac["ccvae_path"]
    online = open_dataset(run_dir / "online" / "experience")
    assert online.meta.features[K.GOAL_LATENT]["shape"] in ([goal_dim], (goal_dim,))
    assert (run_dir / "report" / "affordance_goals.png").is_file()  # the CVAE's goals, decoded
    # the prior's CVAE latents, encoded once, are kept beside the prior for every later run with this CVAE
    [cache] = (run_dir / "prior.latents").glob("cvae-z-*.safetensors")
    assert f"latent cache: 33 frames -> {cache}" in r.stderr
    from safetensors.torch import load_file

    assert load_file(cache)["z"].shape == (33, goal_dim)
    results = json.loads((run_dir / "evaluate" / "results.json").read_text())
    assert set(results["policies"]) == {"offline", "online"}
    # Stopping: each practice episode ended after its first action, by the agent's own choice; each evaluation
    # episode noted its stop there and ran on to the horizon, scored at both.
    assert results["stop_within"] == 1e4 * eps
    episodes = [e for p in results["policies"].values() for g in p.values() for e in g["episodes"]]
    assert episodes and all(e["steps"] == 6 and e["stop_step"] == 1 and e["stopped"] for e in episodes)
    assert all(isinstance(e["success_at_stop"], bool) for e in episodes)
    practice = [json.loads(line) for line in (run_dir / "online" / "metrics.jsonl").read_text().splitlines()]
    practice = [row for row in practice if "stopped" in row]
    assert len(practice) == 12 and all(row["stopped"] for row in practice)  # 12 env steps of 1-step episodes
    for phase in ("offline", "online"):  # the eps an agent stops within travels with the policy
        assert json.loads((run_dir / phase / "model" / "config.json").read_text())["goal_epsilon"] == eps

    # val-eval evaluates a CCRIG checkpoint given its CVAE; without it, or with the wrong model, it says so.
    policy, cvae = run_dir / "online" / "model", run_dir / "represent" / "model"
    out = tmp_path / "eval.json"
    common = ["scene_seeds=[1000000]", "tasks=[open_drawer]", "episodes_per_task=2", "episode_steps=4"]
    r = val_eval(f"policy={policy}", f"ccvae={cvae}", *common, f"out={out}")
    assert r.returncode == 0, r.stderr[-3000:]
    report = json.loads(out.read_text())
    assert report["ccvae"] == str(cvae) and report["summary"]["open_drawer"]["episodes"] == 2
    assert [e["steps"] for e in report["episodes"]] == [4, 4]  # fixed-length episodes by default
    r = val_eval(f"policy={policy}", f"ccvae={cvae}", *common, "stop_at_goal=1e4", f"out={out}")
    assert r.returncode == 0, r.stderr[-3000:]
    report = json.loads(out.read_text())
    assert report["stop_within"] == 1e4 * eps and report["summary"]["open_drawer"]["stopped"] == 2
    assert [(e["steps"], e["stop_step"]) for e in report["episodes"]] == [(4, 1), (4, 1)]  # scored at both
    assert "success_rate_at_stop" in report["summary"]["open_drawer"]
    # A checkpoint that does not record its eps needs goal_epsilon= to stop.
    import shutil

    old_policy = tmp_path / "old_policy"
    shutil.copytree(policy, old_policy)
    cfg = json.loads((old_policy / "config.json").read_text())
    del cfg["goal_epsilon"]
    (old_policy / "config.json").write_text(json.dumps(cfg))
    r = val_eval(f"policy={old_policy}", f"ccvae={cvae}", *common, "stop_at_goal=1", f"out={out}")
    assert r.returncode == 2 and "does not record one" in r.stderr and "goal_epsilon=" in r.stderr
    r = val_eval(f"policy={old_policy}", f"ccvae={cvae}", *common, "stop_at_goal=1e4", "goal_epsilon=1", f"out={out}")
    assert r.returncode == 0 and json.loads(out.read_text())["stop_within"] == 1e4
    # The policy carries a copy of its CVAE: without ccvae= it acts with that one.
    assert (policy / "ccvae" / "model.safetensors").is_file()
    r = val_eval(f"policy={policy}", *common, f"out={out}")
    assert r.returncode == 0, r.stderr[-3000:]
    assert json.loads(out.read_text())["ccvae"] == str(policy / "ccvae")
    # A checkpoint that holds no encoder (saved before policies carried theirs) needs it named.
    shutil.rmtree(old_policy / "ccvae")
    cfg["ccvae_path"] = None
    (old_policy / "config.json").write_text(json.dumps(cfg))
    r = val_eval(f"policy={old_policy}", *common)
    assert r.returncode == 2 and "names no VQ-VAE" in r.stderr and "ccvae=<val_ccvae checkpoint>" in r.stderr
    r = val_eval(f"policy={policy}", f"vqvae={cvae}", *common)
    assert r.returncode == 2 and "val_vqvae" in r.stderr and "Traceback" not in r.stderr


QUICKSTART_REDUCED = [
    "data.num_episodes=4", "data.max_steps=10", "represent.steps=2", "represent.batch_size=8",
    "represent.first_channels=8", "represent.hidden_channels=16", "afford.steps=2", "afford.batch_size=4",
    "afford.channels=16", "afford.num_layers=3", "offline.steps=2", "offline.batch_size=64", "online.env_steps=12",
    "online.episode_steps=6", "online.goal_pool=2", "online.eval_every=6", "online.eval_episodes_per_task=1",
    "evaluate.episodes_per_task=1", "evaluate.episode_steps=6",
    "offline.epsilon_scale=0", "offline.reward.epsilon=3.5",  # a 2-update VQ-VAE gives no latent step to calibrate on
]
"""The README's main job with every size shrunk: everything else (2 collection workers, the scenes,
the other-scenes evaluation, the learner, checkpointing) is the quickstart recipe's own."""


def test_quickstart_recipe_in_reduced_form(tmp_path, in_process):
    run_dir = tmp_path / "qs"
    r = in_process()("recipe=quickstart", f"run_dir={run_dir}", *QUICKSTART_REDUCED)
    assert r.returncode == 0, r.stderr[-3000:]
    resolved = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert resolved["name"] == "quickstart" and resolved["data"]["workers"] == 2
    assert resolved["evaluate"]["other_scenes"] == 1  # the quickstart's own value, not shrunk
    # offline_then_online's learner, but cloned without critics offline and critics trained in practice
    assert resolved["offline"]["policy"] == {"beta": 1e6, "critic": False, "bf16": True}
    assert resolved["online"]["policy"]["critic"] is True and resolved["online"]["policy"]["beta"] == 3.0
    offline_cfg = json.loads((run_dir / "offline" / "model" / "config.json").read_text())
    online_cfg = json.loads((run_dir / "online" / "model" / "config.json").read_text())
    assert (offline_cfg["critic"], online_cfg["critic"], online_cfg["beta"]) == (False, True, 3.0)
    summary = (run_dir / "report" / "summary.md").read_text()
    assert "recipe `quickstart`" in summary and "practised scenes" in summary and "other scenes" in summary
    assert summary.index("What practice changed") < summary.index("## Phases")  # the first lines say it


def test_a_list_override_that_replaces_the_recipes_list_is_announced(caplog):
    from val_lerobot.recipes.registry import load_recipe

    with caplog.at_level("WARNING"):
        cfg = load_recipe(["recipe=offline_only", "skip=evaluate"])
    assert cfg.skip == ["evaluate"]  # replaced, not merged...
    assert "replaces recipe offline_only's skip ['online']" in caplog.text  # ...and the user is told
