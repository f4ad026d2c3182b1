"""val-collect as a command: interruption (Ctrl-C, SIGKILL) and resume, refusals, bad options."""

import json
import os
import signal
import subprocess
import sys
import time

import psutil
import pytest

from val_lerobot.options import parse_args
from val_lerobot.cli.collect import main
from val_lerobot.datasets.collect import CollectConfig, collect
from val_lerobot.testing.datasets import assert_stats_close, dataset_content, fake_args
from val_lerobot.testing.fake_env import STEP_DELAY_VAR
from val_lerobot.testing.signals import interruptible

N = 40


def _episodes_on_disk(root):
    info = root / "meta" / "info.json"
    return json.loads(info.read_text())["total_episodes"] if info.is_file() else 0


def _start(args, log):
    env = dict(os.environ, **{STEP_DELAY_VAR: "0.02"})  # ~0.25 s per episode: time to interrupt it
    # Output to a file, not a pipe: the forkserver keeps inherited pipes open a while after we stop.
    with open(log, "w") as f:
        return subprocess.Popen([sys.executable, "-m", "val_lerobot.cli.collect", *args], stdout=f, stderr=f, env=env,
                                preexec_fn=interruptible)


def _wait_for_episodes(proc, root, n, log, timeout=120):
    t0 = time.monotonic()
    while _episodes_on_disk(root) < n:
        assert proc.poll() is None, f"val-collect ended early: {log.read_text()[-2000:]}"
        assert time.monotonic() - t0 < timeout, "val-collect made no progress"
        time.sleep(0.01)


def _open(root):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(f"local/{root.name}", root=root)


def test_interrupted_collection_opens_and_resumes_to_the_same_dataset(tmp_path):
    ref = collect(parse_args(CollectConfig, fake_args(tmp_path / "ref", num_episodes=N)), progress=False)
    args = fake_args(tmp_path / "cut", num_episodes=N, commit_every_s=0.2)

    # Ctrl-C: a clean stop with a message, every finished episode kept.
    log = tmp_path / "collect.log"
    proc = _start(args, log)
    _wait_for_episodes(proc, tmp_path / "cut", 2, log)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    err = log.read_text()
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err and "Rerun the same command" in err
    k1 = _episodes_on_disk(tmp_path / "cut")
    assert 2 <= k1 < N and _open(tmp_path / "cut").num_episodes == k1

    # SIGKILL of the resumed run: no chance to clean up; workers must not outlive it.
    proc = _start(args, log)
    _wait_for_episodes(proc, tmp_path / "cut", k1 + 3, log)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 3  # the forkserver and the two workers
    proc.kill()
    proc.wait(timeout=60)
    _, alive = psutil.wait_procs(children, timeout=30)
    assert not alive, f"workers outlived the killed parent: {alive}"
    k2 = _episodes_on_disk(tmp_path / "cut")
    assert k1 + 3 <= k2 < N
    ds = _open(tmp_path / "cut")
    assert ds.num_episodes == k2 and len(ds) == ds.meta.total_frames
    assert int(ds[len(ds) - 1]["episode_index"]) == k2 - 1

    # The same command again completes the dataset, identical to an uninterrupted run.
    result = collect(parse_args(CollectConfig, args), progress=False)
    assert result.num_episodes == N and result.new_episodes == N - k2
    assert dataset_content(tmp_path / "cut") == dataset_content(ref.root)
    assert_stats_close(tmp_path / "cut", ref.root)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    root = tmp_path_factory.mktemp("small") / "ds"
    collect(parse_args(CollectConfig, fake_args(root, num_episodes=2)), progress=False)
    return root


def _run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_rerun_of_a_complete_dataset_does_nothing(small, capsys):
    before = dataset_content(small)
    code, out, _ = _run(fake_args(small, num_episodes=2), capsys)
    assert code == 0 and "nothing to do" in out
    assert dataset_content(small) == before


def test_a_folder_killed_before_its_first_episode_starts_again(small, tmp_path, capsys):
    root = tmp_path / "early"
    (root / "meta").mkdir(parents=True)
    (root / "meta" / "val_collect.json").write_text((small / "meta" / "val_collect.json").read_text())
    code, _, err = _run(fake_args(root, num_episodes=2), capsys)
    assert code == 0, err
    assert dataset_content(root) == dataset_content(small)


def test_refuses_a_dataset_collected_with_other_options(small, capsys):
    code, _, err = _run(fake_args(small, num_episodes=2, seed_start=7), capsys)
    assert code == 2
    assert str(small) in err and "seed_start" in err and "overwrite=true" in err
    assert len(err.strip().splitlines()) == 1
    code, _, err = _run(fake_args(small, num_episodes=1), capsys)
    assert code == 2 and "already holds 2 episodes" in err


def test_refuses_a_foreign_folder_unless_overwrite(tmp_path, capsys):
    root = tmp_path / "mine"
    root.mkdir()
    (root / "notes.txt").write_text("keep me")
    code, _, err = _run(fake_args(root, num_episodes=1), capsys)
    assert code == 2 and str(root) in err and "not written by val-collect" in err
    assert (root / "notes.txt").read_text() == "keep me"
    # overwrite=true deletes only what val-collect made: a folder of the user's stays, with one line
    code, _, err = _run(fake_args(root, num_episodes=1, overwrite="true", workers=1), capsys)
    assert code == 2 and str(root) in err and "did not write (notes.txt)" in err, err
    assert len(err.strip().splitlines()) == 1
    assert (root / "notes.txt").read_text() == "keep me"


def test_overwrite_replaces_a_dataset_val_collect_made(small, tmp_path, capsys):
    import shutil

    root = tmp_path / "again"
    shutil.copytree(small, root)
    code, _, err = _run(fake_args(root, num_episodes=1, overwrite="true", workers=1, seed_start=7), capsys)
    assert code == 0, err
    assert _open(root).num_episodes == 1


@pytest.mark.parametrize("where", ["home", "cwd", "parent of cwd"])
def test_overwrite_never_deletes_home_or_the_working_directory(small, tmp_path, monkeypatch, capsys, where):
    import shutil

    root = tmp_path / "place"
    shutil.copytree(small, root)  # even one holding val-collect's marker
    (root / "sub").mkdir()
    if where == "home":
        monkeypatch.setenv("HOME", str(root))
    else:
        monkeypatch.chdir(root if where == "cwd" else root / "sub")
    code, _, err = _run(fake_args(root, num_episodes=1, overwrite="true", workers=1, seed_start=7), capsys)
    assert code == 2 and "refusing to delete" in err and len(err.strip().splitlines()) == 1, err
    assert (root / "sub").is_dir() and (root / "meta" / "val_collect.json").is_file()


@pytest.mark.parametrize(
    "bad, expected",
    [
        (["num_episode=3"], "unknown option 'num_episode'; did you mean num_episodes"),
        (["workers=0"], "workers must be >= 1"),
        (["split=test"], "accepted values are train, heldout"),
        (["policy=dance"], "'policy': accepted values are play, random, expert:<task>"),
        (["policy=expert:juggle"], "unknown task 'juggle'"),
        (["video=maybe"], "expected true or false"),
        (["video=true", "image_size=49"], "needs an even image_size"),
        (["seed_start=999998", "num_episodes=5"], "scene seeds 999998..1000002 are outside split 'train'"),
        (["split=heldout", "seed_start=5"], "outside split 'heldout'"),
    ],
)
def test_bad_options_fail_with_one_line_and_exit_2(tmp_path, capsys, bad, expected):
    code, _, err = _run([f"root={tmp_path / 'x'}", *bad], capsys)
    assert code == 2
    assert err.startswith("val-collect: error: ") and expected in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()
