"""A full disk (ENOSPC, simulated) while val-collect commits: one line naming the path and the space
needed, no temp file left, every episode that fit is kept, and the rerun completes the same dataset."""

import errno

import pyarrow.parquet as pq

from val_lerobot.cli.collect import main as collect_main
from val_lerobot.datasets import writer as writer_mod
from val_lerobot.testing.datasets import dataset_content, fake_args


def test_a_full_disk_mid_collection_is_one_line_and_the_rerun_completes(tmp_path, monkeypatch, capsys):
    ref = tmp_path / "ref"
    assert collect_main(fake_args(ref, num_episodes=4, workers=1)) == 0
    capsys.readouterr()

    root = tmp_path / "ds"
    real_write = pq.write_table
    calls = {"n": 0}

    def write_until_full(table, where, **kw):
        calls["n"] += 1
        if calls["n"] == 5:  # the second commit's episode index (data, index, tasks, data, index): half written
            with open(where, "wb") as f:
                f.write(b"PAR1" + b"\0" * 100)
            raise OSError(errno.ENOSPC, "No space left on device", str(where))
        return real_write(table, where, **kw)

    monkeypatch.setattr(writer_mod.pq, "write_table", write_until_full)
    code = collect_main(fake_args(root, num_episodes=4, workers=1))
    err = capsys.readouterr().err
    assert code == 2, err[-2000:]
    lines = [ln for ln in err.splitlines() if "error:" in ln]
    assert len(lines) == 1 and "Traceback" not in err, err[-2000:]
    assert "no space left on the device writing" in lines[0] and str(root) in lines[0], lines[0]
    assert "B free there" in lines[0] and "more needed" in lines[0] and "rerun the same command" in lines[0]
    assert not [p for p in root.rglob("*") if p.name.endswith(".tmp")]
    import json

    assert json.loads((root / "meta" / "info.json").read_text())["total_episodes"] == 1  # what fit is kept

    monkeypatch.setattr(writer_mod.pq, "write_table", real_write)
    assert collect_main(fake_args(root, num_episodes=4, workers=1)) == 0
    assert dataset_content(root) == dataset_content(ref)
