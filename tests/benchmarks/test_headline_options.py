"""benchmarks/headline/run.py: the table's options, its run graph, and its resumption, before any run starts."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "headline"))
from run import ARMS, main, parse, plan  # noqa: E402


def test_the_table_options_and_the_recipe_overrides_are_told_apart():
    opts, overrides, cfgs = parse(["tasks=open_drawer", "seeds=0,1", "scenes=2", "online.env_steps=300",
                                   "offline.steps=500"])
    assert (opts.tasks, opts.seeds, opts.scenes) == (["open_drawer"], [0, 1], 2)
    assert overrides == ["online.env_steps=300", "offline.steps=500"]  # for every arm's runs
    val = cfgs["val"]
    assert val.online.env_steps == 300 and val.online.policy.beta == 3.0 and val.offline.policy.beta == 1e6
    assert cfgs["prior_only"].online.learn_from_practice is False and cfgs["val"].online.learn_from_practice
    assert cfgs["ccrig"].represent.model == "ccvae" and cfgs["scratch"].skip == ["offline"]
    assert cfgs["paper"].offline.policy.beta == 0.3 and cfgs["paper"].offline.steps == 500


def test_a_bad_key_or_value_fails_before_any_run(capsys):
    assert main(["offline.policy.betaa=3"]) == 2
    assert "offline.policy.beta" in capsys.readouterr().err  # the did-you-mean
    assert main(["offline.beta=3"]) == 2
    assert "is now offline.policy.beta" in capsys.readouterr().err  # a key that moved
    assert main(["arms=val,foo"]) == 2
    assert main(["offline.relabel.keep=0.5"]) == 2  # the fractions no longer sum to 1


def test_every_arm_is_its_recipe_and_every_policy_is_scored_in_the_evaluation_scenes(tmp_path):
    opts, overrides, _ = parse([f"out_dir={tmp_path}", "seeds=0", "scenes=2"])
    scenes = [1_900_000, 1_900_001]
    jobs = plan(opts, overrides, scenes, tmp_path)
    names = [j.name for j, *_ in jobs]
    assert names[:3] == ["models/val", "models/vqvae", "models/ccrig"]
    per_scene = {f"online/{a}-{s}-seed0" for a in ("val", "ccrig", "scratch") for s in scenes}
    assert set(names) == {*names[:3], "offline/val-seed0", "offline/ccrig-seed0", "offline/paper-seed0",
                          "online/prior_only-seed0", *per_scene}
    commands = {j.name: j.fn.__defaults__[0] for j, *_ in jobs}
    for name, cmd in commands.items():
        arm = name.split("/")[1].rsplit("-seed", 1)[0].rsplit("-", 1)[0] if name.startswith("online/") else None
        if arm:
            assert f"recipe={ARMS[arm]}" in cmd
    # the arms scored in every scene say so; a practice run is scored in its own scene
    for name in ("offline/paper-seed0", "online/prior_only-seed0"):
        assert "evaluate.scene_seeds=[1900000,1900001]" in commands[name]
    assert "evaluate.scene_seeds=[1900001]" in commands["online/val-1900001-seed0"]
    assert "online.scene_seeds=[1900001]" in commands["online/val-1900001-seed0"]
    after = {j.name: j.after for j, *_ in jobs}
    assert after["online/val-1900000-seed0"] == ("offline/val-seed0",)
    assert after["online/prior_only-seed0"] == ("offline/val-seed0",)


def test_a_finished_run_is_not_started_again(tmp_path):
    opts, overrides, _ = parse([f"out_dir={tmp_path}", "seeds=0", "scenes=1", "arms=scratch"])
    jobs = {j.name: j for j, *_ in plan(opts, overrides, [1_900_000], tmp_path)}
    done = tmp_path / "online" / "scratch-1900000-seed0" / "evaluate" / "DONE.json"
    done.parent.mkdir(parents=True)
    done.write_text("{}")
    assert jobs["online/scratch-1900000-seed0"].fn() == 0.0  # no val-train started: it would fail here
    assert not (tmp_path / "logs").exists()


def test_the_longer_practice_run_is_one_val_run_kept_out_of_the_table(tmp_path):
    import json

    from run import compute_profile, gather, table_dones

    opts, overrides, _ = parse([f"out_dir={tmp_path}", "seeds=1,0", "scenes=2", "arms=val", "long_steps=6000"])
    scenes = [1_900_000, 1_900_001]
    jobs = {j.name: j for j, *_ in plan(opts, overrides, scenes, tmp_path)}
    long = jobs["long/val-1900000-seed1-6000"]  # the first scene, the first seed
    cmd = long.fn.__defaults__[0]
    assert long.after == ("offline/val-seed1",) and "recipe=offline_then_online" in cmd
    assert {"seed=1", "online.env_steps=6000", "online.eval_every=1500", "online.scene_seeds=[1900000]",
            "evaluate.scene_seeds=[1900000]", "evaluate.other_scenes=0"} <= set(cmd)
    assert f"offline.path={tmp_path / 'offline/val-seed1/offline/model'}" in cmd
    assert sum(name.startswith("long/") for name in jobs) == 1

    # Its phases count neither in the table's compute nor in its time from nothing; its rows are arm val_long.
    for name, seconds in (("online/val-1900000-seed1", 100.0), ("long/val-1900000-seed1-6000", 400.0)):
        (tmp_path / name / "online").mkdir(parents=True)
        (tmp_path / name / "online" / "DONE.json").write_text(json.dumps({"seconds": seconds}))
    assert compute_profile(tmp_path) == {"online/online": 100.0} and len(table_dones(tmp_path)) == 1
    (tmp_path / "online/val-1900000-seed0/online").mkdir(parents=True)  # another seed's run, still going on
    (tmp_path / "online/val-1900000-seed0/online/DONE.json").write_text(json.dumps({"seconds": 50.0}))
    assert compute_profile(tmp_path, [1]) == {"online/online": 100.0} and compute_profile(tmp_path)["online/online"] == 150.0
    run_dir = tmp_path / "long/val-1900000-seed1-6000"
    (run_dir / "evaluate").mkdir()
    episodes = [{"scene_seed": 1_900_000, "task": "open_drawer", "success": s, "success_at_stop": s} for s in (1, 0)]
    (run_dir / "evaluate" / "results.json").write_text(json.dumps({"policies": {
        "online": {"practised": {"episodes": episodes}}, "offline": {"practised": {"episodes": episodes}}}}))
    (run_dir / "online" / "curve.jsonl").write_text(json.dumps({"env_steps": 0, "summary": {}}) + "\n")
    rows, missing = gather(tmp_path, opts, scenes)
    [row] = [r for r in rows if r["arm"] == "val_long"]
    assert (row["seed"], row["scene"], row["task"], row["horizon"], len(row["curve"])) == (1, 1_900_000, "open_drawer", 0.5, 1)
    assert "long/val-1900000-seed1-6000" not in missing


def test_long_steps_needs_the_val_arm(capsys):
    assert main(["arms=ccrig", "long_steps=100"]) == 2
    assert "long_steps=100" in capsys.readouterr().err
