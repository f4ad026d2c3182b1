import subprocess
import sys

import numpy as np
from PIL import Image

from val_lerobot.cli.viz import main
from val_lerobot.datasets.open import open_dataset
from val_lerobot.viz.contact_sheet import pick_frames
from val_lerobot.viz.episode import load_episode


def test_pick_frames_keeps_ends_and_count():
    assert pick_frames(5, 12).tolist() == [0, 1, 2, 3, 4]
    idx = pick_frames(75, 12)
    assert idx[0] == 0 and idx[-1] == 74 and len(idx) == 12
    assert np.all(np.diff(idx) > 0)


def test_load_episode_returns_exact_frames(tiny_dataset):
    root, frames = tiny_dataset
    view = load_episode(open_dataset(root), 1)
    assert view.length == 6 and view.task == "play 1" and view.scene_seed == 101
    (cam,) = view.images
    np.testing.assert_array_equal(view.images[cam], frames[1])


def test_val_viz_writes_png_and_rrd(tiny_dataset, tmp_path):
    root, _ = tiny_dataset
    out = tmp_path / "viz"
    assert main([f"root={root}", "episodes=0,1", f"out_dir={out}"]) == 0
    png = Image.open(out / "contact_sheet.png")
    assert png.size[0] > 300 and png.size[1] > 200
    assert np.asarray(png).std() > 10  # frames were drawn, not a blank canvas
    rrd = out / "episodes.rrd"
    assert rrd.stat().st_size > 6 * 48 * 48  # holds the frames


def test_val_viz_bad_episode_is_clear(tiny_dataset, tmp_path, capsys):
    root, _ = tiny_dataset
    assert main([f"root={root}", "episodes=7", f"out_dir={tmp_path}"]) == 2
    assert "episode 7 does not exist" in capsys.readouterr().err


def test_val_viz_console_script_on_missing_dataset(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "val_lerobot.cli.viz", f"root={tmp_path / 'nope'}"], capture_output=True, text=True
    )
    assert r.returncode == 2
    assert "does not exist" in r.stderr and "Traceback" not in r.stderr
