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


def test_the_practice_plot_reads_goal_distances_and_older_runs_without_them(tmp_path, monkeypatch):
    """Episodes with goal_distance_eps are plotted as distances; a run recorded before it existed still plots."""
    from PIL import Image

    from val_lerobot.recipes import report

    panels = {}
    save = report._save

    def keep_panel(fig, path):  # what the practice panel shows, read before the figure is closed
        ax = fig.axes[1]
        panels[path.stem] = (ax.get_title(), ax.get_ylabel(), [list(line.get_ydata()) for line in ax.get_lines()])
        return save(fig, path)

    monkeypatch.setattr(report, "_save", keep_panel)
    curve = [{"env_steps": s, "summary": {"open_drawer": {"success_rate": r}, "mean": {"success_rate": r}}}
             for s, r in ((0, 0.6), (130, 0.4))]
    new = [{"env_steps": 65 * (i + 1), "latent_goal_reached": d <= 1.0, "goal_distance_eps": d}
           for i, d in enumerate((2.5, 0.8, 1.7))]
    old = [{k: v for k, v in e.items() if k != "goal_distance_eps"} for e in new]
    for name, episodes in (("new", new), ("old", old)):
        path = report._plot_curve(curve, episodes, tmp_path / f"{name}.png")
        assert path == tmp_path / f"{name}.png" and Image.open(path).size[0] > 500
    assert not list(tmp_path.glob("*.tmp.png"))
    title, ylabel, lines = panels["new"]
    assert "(1/3 reached)" in title and "eps" in ylabel
    assert [2.5, 0.8, 1.7] in lines and [1.0, 1.0] in lines  # the episodes and the threshold
    title, ylabel, lines = panels["old"]
    assert title == "practice: affordance goals reached (latent)" and "%" in ylabel and len(lines) == 1


def test_the_first_lines_say_what_practice_changed_largest_gain_first():
    from val_lerobot.recipes.report import practice_effect

    def summary(**rates):
        out = {t: {"episodes": 10, "successes": round(10 * r), "success_rate": r, "ci95": [0, 1]} for t, r in rates.items()}
        return {**out, "mean": {"success_rate": sum(rates.values()) / len(rates)}}

    results = {"scenes": {"practised": [1000000], "other": [1000001]},
               "policies": {"offline": {"practised": {"summary": summary(open_drawer=0.3, press_button=0.5)},
                                        "other": {"summary": summary(open_drawer=0.2, press_button=0.6)}},
                            "online": {"practised": {"summary": summary(open_drawer=0.4, press_button=0.9)},
                                       "other": {"summary": summary(open_drawer=0.2, press_button=0.5)}}}}
    practised, other = practice_effect(results)
    assert practised == ("practised scenes [1000000]: press_button 50% -> 90% (+40 points, 9/10); "
                         "open_drawer 30% -> 40% (+10 points, 4/10); mean +25.0 points")
    assert other.startswith("other scenes [1000001]: open_drawer 20% -> 20% (+0 points, 2/10); press_button 60% -> 50% (-10")
    assert practice_effect({"policies": {"offline": results["policies"]["offline"]}}) == []
