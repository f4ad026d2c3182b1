"""benchmarks/headline/report.py: the result section is computed from the table's rows, per unit (scene x seed)."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "headline"))
import report  # noqa: E402


def table(rates: dict[str, dict[str, list[float]]]) -> dict:
    """A table JSON whose arm a on task t scores rates[a][t][i] in scene i (seed 0)."""
    scenes = [1_900_000, 1_900_001]
    curve = [{"env_steps": 0, "summary": {"open_drawer": {"success_rate": 0.2}}},
             {"env_steps": 100, "summary": {"open_drawer": {"success_rate": 0.6}}}]
    rows = [{"arm": arm, "seed": 0, "scene": scene, "task": task, "episodes": 50, "horizon": r, "at_stop": r / 2,
             **({"curve": curve} if arm == "val" else {})}
            for arm, per in rates.items() for task, rs in per.items() for scene, r in zip(scenes, rs)]
    return {"commit": "0123456789abcdef", "command": "run.py", "scenes": scenes, "seeds": [0],
            "tasks": ["open_drawer", "lift_object"], "rows": rows, "missing": [], "machine": {"cpus": 2},
            "compute_seconds": {"offline/offline": 600.0}, "from_nothing_seconds": 7200.0,
            "settings": {"episodes_per_task": 50, "episode_steps": 65, "goal_noise": 0.1, "stop_at_goal": 1.0,
                         "online_env_steps": 1500, "updates_per_env_step": 1.0, "offline_steps": 20000,
                         "prior_episodes": 4000, "start_noise": 0.03}}


def test_the_section_reports_means_over_units_and_paired_intervals(tmp_path, monkeypatch):
    res = table({"offline": {"open_drawer": [0.2, 0.4], "lift_object": [0.0, 0.0]},
                 "val": {"open_drawer": [0.9, 1.0], "lift_object": [0.6, 0.7]},
                 "prior_only": {"open_drawer": [0.3, 0.4], "lift_object": [0.0, 0.1]},
                 "ccrig": {"open_drawer": [0.1, 0.1], "lift_object": [0.0, 0.0]},
                 "scratch": {"open_drawer": [0.0, 0.0], "lift_object": [0.0, 0.0]}})
    path, doc = tmp_path / "t.json", tmp_path / "headline.md"
    path.write_text(json.dumps(res))
    doc.write_text("# Headline\n\nThe protocol.\n")
    monkeypatch.setattr(sys, "argv", ["report.py", str(path), "--doc", str(doc)])
    assert report.main() == 0
    text = doc.read_text()
    assert text.startswith("# Headline\n\nThe protocol.\n") and report.BEGIN in text and report.END in text
    # open_drawer VAL: mean of 0.9 and 1.0; the mean over tasks of the offline column: (0.3 + 0.0) / 2
    assert "| open_drawer | 30.0 | 95.0 | 35.0 | 10.0 | 0.0 |" in text
    assert "| **mean over tasks** | 15.0 | 80.0 |" in text
    # VAL - offline per unit: scene 0 (0.75 - 0.1), scene 1 (0.85 - 0.2): +65 points
    assert "+65.0 points" in text and "| open_drawer >= 90% after practice | 95.0% | yes |" in text
    assert "| lift_object >= 65% after practice | 65.0% | yes |" in text
    assert "| the table from nothing <= 3 h on 2 cores | 2.00 h | yes |" in text
    assert (tmp_path / "figures" / "headline_curves.png").is_file()
    # a second run replaces the section rather than adding one
    assert report.main() == 0 and doc.read_text().count(report.BEGIN) == 1


def test_the_longer_practice_run_gets_its_own_lines_and_curve(tmp_path, monkeypatch):
    res = table({"offline": {"open_drawer": [0.2, 0.4], "lift_object": [0.0, 0.0]},
                 "val": {"open_drawer": [0.9, 1.0], "lift_object": [0.6, 0.7]}})
    curve = [{"env_steps": k, "summary": {"open_drawer": {"success_rate": k / 6000}}} for k in (0, 3000, 6000)]
    res["rows"].append({"arm": "val_long", "seed": 0, "scene": 1_900_000, "task": "open_drawer", "episodes": 50,
                        "horizon": 0.96, "at_stop": 0.9, "curve": curve})
    res["settings"]["curve_episodes"] = 10
    lines = report.long_run_lines(res)
    assert "scene 1900000, seed 0, 6,000 env steps" in lines[0] and "10 goals per task" in lines[0]
    assert "| open_drawer | 20 | 0 | 50 | 100 | 96 |" in lines
    assert report.long_run_lines(table({"val": {"open_drawer": [1.0, 1.0]}})) == []  # none in the table
    path, doc = tmp_path / "t.json", tmp_path / "headline.md"
    path.write_text(json.dumps(res))
    monkeypatch.setattr(sys, "argv", ["report.py", str(path), "--doc", str(doc)])
    assert report.main() == 0 and "**One longer practice run**" in doc.read_text()
    assert "| mean over tasks" not in "\n".join(lines)  # the table's cells are the table's arms only


def test_a_table_without_a_baseline_says_which_it_was_compared_with(tmp_path, monkeypatch):
    base = {"offline": {"open_drawer": [0.2, 0.4], "lift_object": [0.0, 0.0]},
            "prior_only": {"open_drawer": [0.3, 0.4], "lift_object": [0.0, 0.1]}}
    losing = table({**base, "val": {"open_drawer": [0.5, 0.5], "lift_object": [0.0, 0.0]},
                    "ccrig": {"open_drawer": [0.6, 0.6], "lift_object": [0.0, 0.0]}})
    losing["from_nothing_seconds"] = 0.0  # shared models trained by earlier runs: no wall time from nothing
    rows = report.targets(losing)
    beats = next(r for r in rows if "beats CCRIG" in r)
    # VAL loses to CCRIG on the drawer: not met, whatever the arm that did not run would have scored
    assert "open_drawer: no" in beats and "(against ccrig only: scratch not run)" in beats and beats.endswith("| no |")
    assert "| the table from nothing <= 3 h on 2 cores | not measured | - |" in rows
    winning = table({**base, "val": {"open_drawer": [0.9, 0.9], "lift_object": [0.1, 0.1]},
                     "ccrig": {"open_drawer": [0.6, 0.6], "lift_object": [0.0, 0.0]}})
    beats = next(r for r in report.targets(winning) if "beats CCRIG" in r)
    # better than CCRIG on every task, but the scratch arm is unknown: not shown as met
    assert "open_drawer: yes, lift_object: yes (against ccrig only" in beats and beats.endswith("| - |")
