"""`val-eval visibility` as a user types it: the subcommand's entry point, in-process."""

import json

from val_lerobot.cli.eval import main


def test_val_eval_visibility_runs_and_prints_each_task(tmp_path, capsys):
    out = tmp_path / "vis"
    assert main(["visibility", f"out_dir={out}", "scenes=1", "tasks=[press_button]", "grid_scenes=1"]) == 0
    printed = capsys.readouterr().out
    report = json.loads((out / "visibility.json").read_text())
    assert "press_button" in printed and f"scene version {report['scene_version']}" in printed
    assert report["tasks"]["press_button"]["scenes"] == 1 and (out / "visibility_grid.png").exists()


def test_val_eval_visibility_refuses_a_bad_option_in_one_line(tmp_path, capsys):
    assert main(["visibility", f"out_dir={tmp_path}", "tasks=[fly]"]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown task" in err and "fly" in err and "\n" not in err
    assert not (tmp_path / "visibility.json").exists()
