"""val-record resume=true on a dataset whose meta/info.json points its data outside the folder: refused."""

import json
import shutil

from val_lerobot.cli.record import main

FAST = ["dataset.fps=20", "dataset.episode_time_s=0.25", "view.mode=off", "progress=false", "teleop.policy=random"]


def test_resume_refuses_a_data_path_outside_the_dataset(tmp_path, capsys):
    root = tmp_path / "ds"
    assert main([f"dataset.root={root}", "dataset.num_episodes=1", *FAST]) == 0
    victim = tmp_path / "victim"
    victim.mkdir()
    target = victim / "file-000.parquet"
    shutil.copy(root / "data" / "chunk-000" / "file-000.parquet", target)
    before = target.read_bytes()
    info = json.loads((root / "meta" / "info.json").read_text())
    info["data_path"] = str(victim / "file-{file_index:03d}.parquet")
    (root / "meta" / "info.json").write_text(json.dumps(info))
    shutil.rmtree(root / "data")
    capsys.readouterr()

    rc = main([f"dataset.root={root}", "resume=true", "dataset.num_episodes=1", *FAST])
    err = capsys.readouterr().err
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("val-record: error:")]
    assert rc == 2 and len(lines) == 1, err
    assert "data_path" in lines[0] and "outside the dataset folder" in lines[0]
    assert target.read_bytes() == before and [p.name for p in victim.iterdir()] == ["file-000.parquet"]
