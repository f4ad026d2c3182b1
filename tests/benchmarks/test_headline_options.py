"""benchmarks/headline/run.py takes a recipe and `key=value` recipe overrides, checked before any run starts."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "headline"))
from run import main, parse, report_args  # noqa: E402


def test_the_table_options_and_the_recipe_overrides_are_told_apart():
    opts, overrides, cfg = parse(["recipe=headline", "tasks=open_drawer", "seeds=0,1", "online.env_steps=300",
                                  "offline.relabel.keep=0.3", "offline.relabel.future=0.7"])
    assert (opts.recipe, opts.tasks, opts.seeds) == ("headline", ["open_drawer"], [0, 1])
    assert overrides == ["online.env_steps=300", "offline.relabel.keep=0.3", "offline.relabel.future=0.7"]
    assert cfg.online.env_steps == 300 and cfg.online.policy.beta == 3.0 and cfg.offline.policy.beta == 1e6  # the recipe's learner
    args = report_args(opts, cfg)  # what report.py reads, in its older names
    assert (args["relabel"], args["online_steps"], args["missed_goals"]) == ("0.3,0.7,0", "300", "hindsight")


def test_a_bad_key_or_value_fails_before_any_run(capsys):
    assert main(["recipe=headline", "offline.policy.betaa=3"]) == 2
    assert "offline.policy.beta" in capsys.readouterr().err  # the did-you-mean
    assert main(["recipe=headline", "offline.beta=3"]) == 2
    assert "is now offline.policy.beta" in capsys.readouterr().err  # a key that moved
    assert main(["recipe=headline", "methods=val,foo"]) == 2
    assert main(["recipe=headline", "offline.relabel.keep=0.5"]) == 2  # the fractions no longer sum to 1
