"""val-dataset push / pull / info against the local Hub server, through the real client stack.

Every product call runs in a subprocess (`python -m val_lerobot.cli.dataset ...`) with
HF_ENDPOINT pointing at the server started by the `hub_env` fixture.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import yaml

from val_lerobot.constants import ACTION, OBS_IMAGE, OBS_STATE, SCENE_SEED, SCENE_SPLIT

HERE = Path(__file__).parent


def _front_matter(card: str) -> dict:
    assert card.startswith("---\n"), card[:80]
    return yaml.safe_load(card.split("---\n", 2)[1])


def test_push_pull_round_trip_is_byte_identical_and_loads_same_frames(hub_env, tiny_dataset, file_bytes, repo_id,
                                                                       tmp_path):
    hub = hub_env.hub
    push = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert push.returncode == 0, push.output
    assert "tagged v3.0" in push.stdout

    # One data commit on top of the initial one, holding data + card; v3.0 tags it.
    refs = hub.refs(repo_id)
    assert refs["tags"]["v3.0"] == refs["branches"]["main"]
    assert hub.commit_count(repo_id) == 2
    remote = hub.files(repo_id, "v3.0")
    source = file_bytes(tiny_dataset)
    assert {k: v for k, v in remote.items() if k != "README.md"} == source
    # The card was validated at HF_ENDPOINT (our server), and is what `val-dataset card` renders.
    assert remote["README.md"].decode() in hub.validated_cards
    card = hub_env.run("card", f"root={tiny_dataset}", f"repo_id={repo_id}")
    assert card.returncode == 0, card.output
    assert card.stdout == remote["README.md"].decode()

    # Pull into the LeRobot cache (HF_LEROBOT_HOME/<repo_id>): byte-identical files, verified to open.
    pull = hub_env.run("pull", f"repo_id={repo_id}")
    assert pull.returncode == 0, pull.output
    assert "verified" in pull.stdout
    pulled_root = hub_env.lerobot_home / repo_id
    assert file_bytes(pulled_root) == source
    assert (pulled_root / "README.md").read_bytes() == remote["README.md"]

    # LeRobotDataset(repo_id) gives the same frames: from the pulled cache, and when LeRobot itself
    # downloads it from the Hub into an empty cache (its v3.0-tag lookup + snapshot_download).
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    src = LeRobotDataset(repo_id, root=tiny_dataset)
    expected = {k: np.stack([src[i][k].numpy() for i in range(len(src))])
                for k in (OBS_IMAGE, OBS_STATE, ACTION, SCENE_SEED, SCENE_SPLIT, "index", "episode_index")}
    fresh = tmp_path / "fresh" / repo_id
    loaded = hub_env.python(HERE / "load_frames.py", repo_id, str(tmp_path / "frames"), "-", str(fresh))
    assert loaded.returncode == 0, loaded.output
    metas = [json.loads(line) for line in loaded.stdout.strip().splitlines()[-2:]]
    assert metas[0]["root"] == str(pulled_root) and metas[1]["root"] == str(fresh)
    for i, label in enumerate(("pulled cache", "LeRobot's own download")):
        assert (metas[i]["frames"], metas[i]["episodes"]) == (11, 2), label
        got = np.load(tmp_path / "frames" / f"{i}.npz")
        for key, value in expected.items():
            np.testing.assert_array_equal(got[key], value, err_msg=f"{label}: {key}")
    assert file_bytes(fresh) == source


def test_push_to_branch_private_then_pull_that_revision(hub_env, tiny_dataset, file_bytes, repo_id, tmp_path):
    leftover = tiny_dataset / "meta" / "info.json.tmp"  # a writer's temporary file: never pushed
    leftover.write_text("{}")
    push = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", "branch=dev", "private=true",
                       "tags=[sim,play]", "license=cc-by-4.0")
    assert push.returncode == 0, push.output
    refs = hub_env.hub.refs(repo_id)
    assert set(refs["branches"]) == {"main", "dev"}
    assert refs["tags"]["v3.0"] == refs["branches"]["dev"] != refs["branches"]["main"]
    assert hub_env.hub.store.meta("dataset", repo_id)["private"] is True
    assert "meta/info.json.tmp" not in hub_env.hub.files(repo_id, "dev")
    leftover.unlink()
    card = hub_env.hub.files(repo_id, "dev")["README.md"].decode()
    front = _front_matter(card)
    assert front["license"] == "cc-by-4.0"
    assert front["tags"][:2] == ["LeRobot", "val_lerobot"] and {"sim", "play"} <= set(front["tags"])
    # A private repo is invisible without the token.
    anon = hub_env.run("info", f"repo_id={repo_id}", "remote=true", env={"HF_TOKEN": ""})
    assert anon.returncode == 2 and "does not exist" in anon.stderr and "private" in anon.stderr
    # Pull the branch explicitly (no verification: keeps this test fast).
    root = tmp_path / "pulled_dev"
    pull = hub_env.run("pull", f"repo_id={repo_id}", "revision=dev", f"root={root}", "verify=false")
    assert pull.returncode == 0, pull.output
    assert file_bytes(root) == file_bytes(tiny_dataset)
    missing = hub_env.run("pull", f"repo_id={repo_id}", "revision=nope", f"root={tmp_path / 'x'}")
    assert missing.returncode == 2
    assert "has no revision 'nope'" in missing.stderr and "dev" in missing.stderr and "v3.0" in missing.stderr


def test_server_error_mid_push_is_explained_and_a_rerun_completes(hub_env, tiny_dataset, file_bytes, repo_id):
    hub = hub_env.hub
    hub.faults.add("commit", nth=1)
    failed = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert failed.returncode == 2
    err = failed.stderr
    assert "uploading" in err and "HTTP 500" in err and "injected fault on commit" in err
    assert "Nothing was committed" in err and "Rerun the same command" in err
    assert "Traceback" not in err
    assert hub.commit_count(repo_id) == 1 and "v3.0" not in hub.refs(repo_id)["tags"]

    rerun = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert rerun.returncode == 0, rerun.output
    assert hub.commit_count(repo_id) == 2
    assert hub.refs(repo_id)["tags"]["v3.0"] == hub.refs(repo_id)["branches"]["main"]
    assert {k: v for k, v in hub.files(repo_id, "v3.0").items() if k != "README.md"} == file_bytes(tiny_dataset)

    # A failure after the commit (while re-creating the tag): the rerun skips the unchanged files
    # (no new commit) and only makes the tag.
    hub.faults.add("tag", nth=1)
    failed = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert failed.returncode == 2
    assert "tagging" in failed.stderr and "HTTP 500" in failed.stderr
    assert "are committed" in failed.stderr and "Rerun the same command" in failed.stderr
    rerun = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert rerun.returncode == 0, rerun.output
    assert hub.commit_count(repo_id) == 2
    assert hub.refs(repo_id)["tags"]["v3.0"] == hub.refs(repo_id)["branches"]["main"]


def test_pull_without_v3_tag_explains_what_is_wrong(hub_env, tiny_dataset, file_bytes, repo_id, tmp_path):
    push = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", "tag_version=false")
    assert push.returncode == 0, push.output
    assert hub_env.hub.refs(repo_id)["tags"] == {}
    root = tmp_path / "pulled"
    pull = hub_env.run("pull", f"repo_id={repo_id}", f"root={root}")
    assert pull.returncode == 2
    err = pull.stderr
    assert "has no 'v3.0' tag" in err and "LeRobotDataset" in err
    assert "create_tag" in err and "val-dataset push" in err and "revision=main" in err
    assert "Traceback" not in err
    assert not (root / "data").exists()
    # The suggested explicit revision works.
    pull = hub_env.run("pull", f"repo_id={repo_id}", f"root={root}", "revision=main", "verify=false")
    assert pull.returncode == 0, pull.output
    assert file_bytes(root) == file_bytes(tiny_dataset)


def test_interrupted_pull_resumes_on_rerun(hub_env, tiny_dataset, file_bytes, repo_id, tmp_path):
    hub = hub_env.hub
    assert hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}").returncode == 0
    data_file = "data/chunk-000/file-000.parquet"
    hub.faults.add("resolve", kind="short", path=data_file, method="GET")
    root = tmp_path / "pulled"
    first = hub_env.run("pull", f"repo_id={repo_id}", f"root={root}", "verify=false")
    assert first.returncode == 2
    assert "downloading" in first.stderr and "rerun the same command to finish" in first.stderr
    assert not (root / data_file).exists()
    partial = list((root / ".cache" / "huggingface" / "download").rglob("*.incomplete"))
    assert partial and partial[0].stat().st_size > 0

    rerun = hub_env.run("pull", f"repo_id={repo_id}", f"root={root}", "verify=false")
    assert rerun.returncode == 0, rerun.output
    assert file_bytes(root) == file_bytes(tiny_dataset)
    ranged = [r for r in hub.requests if r.method == "GET" and r.path.endswith(data_file) and r.range]
    assert ranged and ranged[-1].status == 206, "the rerun should resume the partial file with a Range request"


def test_info_local_and_remote_agree(hub_env, tiny_dataset, repo_id):
    assert hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}").returncode == 0
    local = hub_env.run("info", f"root={tiny_dataset}", f"repo_id={repo_id}", "json=true")
    remote = hub_env.run("info", f"repo_id={repo_id}", "remote=true", "json=true")
    assert local.returncode == 0 and remote.returncode == 0, local.output + remote.output
    a, b = json.loads(local.stdout), json.loads(remote.stdout)
    assert "meta/ only" in b["source"]
    for key in ("total_episodes", "total_frames", "fps", "robot_type", "features", "tasks", "scene_splits"):
        assert a[key] == b[key], key
    assert (a["total_episodes"], a["total_frames"], a["fps"]) == (2, 11, 5)
    assert a["tasks"] == [{"task": "play", "episodes": 1, "frames": 6},
                          {"task": "expert:open_drawer", "episodes": 1, "frames": 5}]
    assert a["scene_splits"] == [{"split": "train", "episodes": 1, "n_seeds": 1, "seed_ranges": [[100, 100]]},
                                 {"split": "heldout", "episodes": 1, "n_seeds": 1, "seed_ranges": [[9001, 9001]]}]
    text = hub_env.run("info", f"repo_id={repo_id}", "remote=true")
    assert "episodes     2" in text.stdout and "heldout: 1 episode, 1 seed (9001)" in text.stdout


def test_token_is_never_printed_logged_or_written(hub_env, tiny_dataset, planted_token, repo_id, tmp_path):
    hub = hub_env.hub
    hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    hub.faults.add("preupload", nth=1)  # a failing push prints its error: it must not carry the token
    hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", "branch=b2")
    hub_env.run("info", f"repo_id={repo_id}", "remote=true")
    hub_env.run("pull", f"repo_id={repo_id}", f"root={tmp_path / 'pulled'}", "verify=false")
    hub_env.run("card", f"root={tiny_dataset}", f"output={tmp_path / 'card.md'}")
    assert [r.returncode for r in hub_env.results] == [0, 2, 0, 0, 0], [r.output for r in hub_env.results]
    # The token was sent (the server accepts only it for writes) ...
    assert hub.refs(repo_id)["tags"]["v3.0"]
    # ... but appears in no output, no file the push/pull wrote, and no stored Hub file.
    for r in hub_env.results:
        assert planted_token not in r.output, r.args
    for folder in (tiny_dataset, tmp_path / "pulled", hub.root, hub_env.home):
        for p in Path(folder).rglob("*"):
            if p.is_file():
                assert planted_token.encode() not in p.read_bytes(), p
    assert planted_token not in (tmp_path / "card.md").read_text()
    for card in hub.validated_cards:
        assert planted_token not in card


def test_push_without_or_with_a_wrong_token_fails_clearly(hub_env, tiny_dataset, repo_id):
    none = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", env={"HF_TOKEN": ""})
    assert none.returncode == 2 and "no Hugging Face token found" in none.stderr and "HF_TOKEN" in none.stderr
    wrong = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", env={"HF_TOKEN": "hf_wrong"})
    assert wrong.returncode == 2 and "HTTP 401" in wrong.stderr and "token was refused" in wrong.stderr
    assert "hf_wrong" not in wrong.output
    assert not hub_env.hub.store.exists("dataset", repo_id)


def test_pull_refuses_to_overwrite_a_local_dataset_and_bad_input_is_one_line(hub_env, tiny_dataset, repo_id,
                                                                              file_bytes):
    before = file_bytes(tiny_dataset)
    pull = hub_env.run("pull", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert pull.returncode == 2 and "already holds a local dataset" in pull.stderr and "force=true" in pull.stderr
    assert file_bytes(tiny_dataset) == before
    bad = hub_env.run("push", "repo_id=no_namespace", f"root={tiny_dataset}")
    assert bad.returncode == 2 and "namespace/name" in bad.stderr
    missing = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset.parent / 'nope'}")
    assert missing.returncode == 2 and "meta/info.json is missing" in missing.stderr
    for r in (pull, bad, missing):
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not hub_env.hub.store.exists("dataset", repo_id)
    # A card template whose front matter the Hub's validate-yaml rejects: clear message, no commit.
    template = tiny_dataset.parent / "bad_card.md.j2"
    template.write_text("---\nlicense: [unclosed\n---\n# {{ repo_id }}\n")
    rejected = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}", f"template={template}")
    assert rejected.returncode == 2 and "rejected the dataset card's YAML" in rejected.stderr, rejected.output
    assert hub_env.hub.commit_count(repo_id) == 1


def test_stale_files_are_deleted_on_push_and_on_pull(hub_env, tiny_dataset, file_bytes, repo_id, tmp_path):
    """LeRobot loads every data/*/*.parquet: a file left from an earlier version would add frames."""
    import shutil

    # An earlier version on the Hub with one data file more (push refuses a folder whose data disagrees
    # with its metadata, so the extra file goes up by itself, through the client).
    assert hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}").returncode == 0
    extra = "data/chunk-000/file-001.parquet"
    upload = tmp_path / "upload_extra.py"
    upload.write_text(
        "import sys\nfrom huggingface_hub import HfApi\n"
        "HfApi().upload_file(path_or_fileobj=sys.argv[1], path_in_repo=sys.argv[2], repo_id=sys.argv[3], "
        "repo_type='dataset')\n"
        "HfApi().delete_tag(sys.argv[3], tag='v3.0', repo_type='dataset')\n"
        "HfApi().create_tag(sys.argv[3], tag='v3.0', repo_type='dataset')\n"
    )
    up = hub_env.python(upload, str(tiny_dataset / "data/chunk-000/file-000.parquet"), extra, repo_id)
    assert up.returncode == 0, up.output
    root = tmp_path / "pulled"
    assert hub_env.run("pull", f"repo_id={repo_id}", f"root={root}", "verify=false").returncode == 0
    assert (root / extra).exists()

    push = hub_env.run("push", f"repo_id={repo_id}", f"root={tiny_dataset}")
    assert push.returncode == 0, push.output
    assert "deleting 1 stale file(s)" in push.stdout and extra in push.stdout
    remote = hub_env.hub.files(repo_id, "v3.0")
    assert extra not in remote and {k: v for k, v in remote.items() if k != "README.md"} == file_bytes(tiny_dataset)
    assert hub_env.hub.commit_count(repo_id) == 4  # initial, v1, the extra file, v2 (the deletion rode along in v2's)

    pull = hub_env.run("pull", f"repo_id={repo_id}", f"root={root}", "verify=false")
    assert pull.returncode == 0, pull.output
    assert "removed 1 file(s) of an earlier download" in pull.stdout
    assert file_bytes(root) == file_bytes(tiny_dataset)
