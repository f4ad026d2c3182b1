"""The deletion gate: only empty folders or ones carrying this tool's marker, never ~, /, cwd or a run's parent."""

import pytest

from val_lerobot.datasets.remove import remove_tree
from val_lerobot.datasets.writer import remove_dataset
from val_lerobot.errors import UserError


def test_removes_an_empty_folder_or_one_with_the_marker(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    remove_tree(empty, ("meta/info.json",), "test")
    marked = tmp_path / "marked"
    (marked / "meta").mkdir(parents=True)
    (marked / "meta" / "info.json").write_text("{}")
    remove_dataset(marked, "test")
    assert not empty.exists() and not marked.exists()


def test_refuses_foreign_folders_symlinks_and_folders_holding_protected_paths(tmp_path):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(UserError, match="did not write"):
        remove_dataset(foreign, "test")
    link = tmp_path / "link"
    link.symlink_to(foreign, target_is_directory=True)
    with pytest.raises(UserError, match="is a symlink"):
        remove_tree(link, ("notes.txt",), "test")
    run = tmp_path / "runs" / "r1"
    (run / "online").mkdir(parents=True)
    (tmp_path / "runs" / "meta").mkdir()
    (tmp_path / "runs" / "meta" / "info.json").write_text("{}")
    with pytest.raises(UserError, match="refusing to delete .*it holds"):
        remove_dataset(tmp_path / "runs", "test", protect=(run,))
    with pytest.raises(UserError, match="refusing to delete"):
        remove_tree(tmp_path.anchor, ("",), "test")
    assert (foreign / "notes.txt").exists() and run.is_dir()


def test_pull_force_never_replaces_the_files_of_home_or_the_working_directory(tmp_path, monkeypatch):
    from val_lerobot.datasets.hub import PullConfig, pull_dataset

    home = tmp_path / "home"
    (home / "meta").mkdir(parents=True)
    (home / "meta" / "info.json").write_text("{}")
    monkeypatch.setenv("HOME", str(home))
    with pytest.raises(UserError, match="force=true: refusing to delete .*home folder"):
        pull_dataset(PullConfig(repo_id="someone/data", root=home, force=True))
    monkeypatch.setenv("HOME", str(tmp_path / "elsewhere"))
    monkeypatch.chdir(home)
    with pytest.raises(UserError, match="working directory"):
        pull_dataset(PullConfig(repo_id="someone/data", root=home.parent / "home", force=True))
