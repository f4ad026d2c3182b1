"""The run report's success tables name the scene groups by what the run did in them."""

from val_lerobot.recipes.report import _success_table


def _results() -> dict:
    summary = {"open_drawer": {"episodes": 50, "successes": 28, "success_rate": 0.56, "ci95": [0.42, 0.69]},
               "mean": {"success_rate": 0.56}}
    return {"scenes": {"practised": [1000002], "other": [1000007]},
            "policies": {"offline": {"practised": {"summary": summary}, "other": {"summary": summary}}}}


def test_scenes_of_a_run_without_practice_are_not_called_practised():
    text = "\n".join(_success_table(_results(), practised=False))
    assert "**evaluation scenes (no online phase ran)** [1000002]" in text and "practised scenes" not in text
    assert "**other scenes** [1000007]" in text
    assert "| open_drawer | 56.0% (28/50, 42-69) |" in text


def test_scenes_of_a_run_with_practice_are_called_practised():
    text = "\n".join(_success_table(_results(), practised=True))
    assert "**practised scenes** [1000002]" in text and "no online phase" not in text
