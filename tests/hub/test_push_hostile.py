"""val-dataset push uploads the LeRobot layout's own files only, never what a symlink points to outside."""

from __future__ import annotations

SECRET = "the contents of a file outside the dataset folder"


def test_push_leaves_out_stray_files_and_symlinks_to_outside(hub_env, tiny_dataset, file_bytes, repo_id, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET)
    (tiny_dataset / "meta" / "notes.txt").symlink_to(secret)
    (tiny_dataset / "private_notes.txt").write_text("my private notes")
    (tiny_dataset / "data" / "chunk-000" / "also_secret.txt").symlink_to(secret)

    # Dry run: the list, and nothing sent (the repo is not even created).
    dry = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", "dry_run=true")
    assert dry.returncode == 0, dry.output
    assert "dry run: would upload" in dry.stdout and "nothing was sent" in dry.stdout
    listed = {line.strip() for line in dry.stdout.splitlines() if line.startswith("  ")}
    assert "meta/info.json" in listed and "README.md" in listed
    assert not listed & {"meta/notes.txt", "private_notes.txt", "data/chunk-000/also_secret.txt"}
    assert "private_notes.txt" in dry.stdout  # named among the files left out
    assert not hub_env.hub.store.exists("dataset", repo_id)

    push = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert push.returncode == 0, push.output
    remote = hub_env.hub.files(repo_id, "v3.0")
    assert set(remote) == listed
    assert not any(SECRET.encode() in data or b"my private notes" in data for data in remote.values())


def test_a_layout_file_that_links_out_of_the_folder_is_refused(hub_env, tiny_dataset, repo_id, tmp_path):
    secret = tmp_path / "secret.json"
    secret.write_text('{"secret": "%s"}' % SECRET)
    stats = tiny_dataset / "meta" / "stats.json"
    stats.unlink()
    stats.symlink_to(secret)
    push = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert push.returncode == 2, push.output
    assert "meta/stats.json is a symlink" in push.stderr and "outside the dataset folder" in push.stderr
    assert len(push.stderr.strip().splitlines()) == 1
    assert not hub_env.hub.store.exists("dataset", repo_id)
