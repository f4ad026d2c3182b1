"""The local Hub server's HTTP contract: the status codes and headers the real client relies on.

Plain `requests` calls (in-process; requests is not affected by HF_HUB_OFFLINE).
"""

from __future__ import annotations

import base64
import json

import pytest
import requests

from val_lerobot.testing.hub_server import Faults, LocalHub, git_blob_sha1

TOKEN = "hf_server_test_token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
HTTP = requests.Session()
HTTP.trust_env = False  # talk to 127.0.0.1 directly even if a proxy is configured


@pytest.fixture
def hub(tmp_path):
    with LocalHub(tmp_path / "store", tokens={TOKEN}) as h:
        yield h


def _create(hub, name="r", private=False):
    return HTTP.post(f"{hub.url}/api/repos/create", headers=AUTH,
                         json={"name": name, "organization": "u", "type": "dataset", "private": private})


def _commit(hub, files: dict[str, bytes], rev="main", parent=None):
    header = {"summary": "c", "description": ""}
    if parent:
        header["parentCommit"] = parent
    lines = [{"key": "header", "value": header}] + [
        {"key": "file", "value": {"path": p, "content": base64.b64encode(b).decode(), "encoding": "base64"}}
        for p, b in files.items()]
    return HTTP.post(f"{hub.url}/api/datasets/u/r/commit/{rev}", headers={**AUTH, "Content-Type":
                         "application/x-ndjson"}, data=b"\n".join(json.dumps(x).encode() for x in lines))


def test_create_commit_and_resolve_headers(hub):
    assert _create(hub).json()["url"].endswith("/datasets/u/r")
    again = _create(hub)
    assert again.status_code == 409 and again.json()["url"].endswith("/datasets/u/r")
    assert HTTP.post(f"{hub.url}/api/repos/create", json={"name": "x", "type": "dataset"}).status_code == 401

    r = _commit(hub, {"a/b.bin": b"0123456789"})
    assert r.status_code == 200
    sha = r.json()["commitOid"]
    info = HTTP.get(f"{hub.url}/api/datasets/u/r/revision/main").json()
    assert info["sha"] == sha and info["siblings"] == [{"rfilename": "a/b.bin"}] and info["xetEnabled"] is False

    head = HTTP.head(f"{hub.url}/datasets/u/r/resolve/main/a/b.bin")
    assert head.status_code == 200
    assert head.headers["X-Repo-Commit"] == sha
    assert head.headers["ETag"] == f'"{git_blob_sha1(b"0123456789")}"'
    assert head.headers["Content-Length"] == "10"
    part = HTTP.get(f"{hub.url}/datasets/u/r/resolve/{sha}/a/b.bin", headers={"Range": "bytes=4-"})
    assert part.status_code == 206 and part.content == b"456789"
    assert part.headers["Content-Range"] == "bytes 4-9/10"

    # preupload reports the oid of a file already there (so a re-push skips it)
    pre = HTTP.post(f"{hub.url}/api/datasets/u/r/preupload/main", headers=AUTH,
                        json={"files": [{"path": "a/b.bin", "size": 10, "sample": ""},
                                        {"path": "new", "size": 1, "sample": ""}]}).json()["files"]
    assert pre[0]["oid"] == git_blob_sha1(b"0123456789") and pre[0]["uploadMode"] == "regular"
    assert "oid" not in pre[1]
    # a stale parent commit is refused, as on the Hub
    assert _commit(hub, {"c": b"x"}, parent="0" * 40).status_code == 412


def test_error_codes_the_client_maps(hub):
    missing_repo = HTTP.head(f"{hub.url}/datasets/u/nope/resolve/main/x")
    assert missing_repo.status_code == 404 and missing_repo.headers["X-Error-Code"] == "RepoNotFound"
    _create(hub)
    missing_file = HTTP.head(f"{hub.url}/datasets/u/r/resolve/main/x")
    assert missing_file.status_code == 404 and missing_file.headers["X-Error-Code"] == "EntryNotFound"
    missing_rev = HTTP.get(f"{hub.url}/api/datasets/u/r/revision/v9.9")
    assert missing_rev.status_code == 404 and missing_rev.headers["X-Error-Code"] == "RevisionNotFound"
    missing_tag = HTTP.delete(f"{hub.url}/api/datasets/u/r/tag/v3.0", headers=AUTH)
    assert missing_tag.status_code == 404 and missing_tag.headers["X-Error-Code"] == "RevisionNotFound"
    assert HTTP.post(f"{hub.url}/api/datasets/u/r/tag/main", headers=AUTH, json={"tag": "v3.0"}).ok
    dup = HTTP.post(f"{hub.url}/api/datasets/u/r/tag/main", headers=AUTH, json={"tag": "v3.0"})
    assert dup.status_code == 409
    refs = HTTP.get(f"{hub.url}/api/datasets/u/r/refs").json()
    assert [t["name"] for t in refs["tags"]] == ["v3.0"] and refs["converts"] == []
    bad_yaml = HTTP.post(f"{hub.url}/api/validate-yaml", json={"content": "---\na: [1\n---\n"})
    assert bad_yaml.status_code == 400 and bad_yaml.json()["errors"]
    assert HTTP.post(f"{hub.url}/api/validate-yaml", json={"content": "---\na: 1\n---\n"}).json() == {
        "errors": [], "warnings": []}


def test_private_repos_are_hidden_without_a_valid_token(hub):
    _create(hub, private=True)
    anon = HTTP.get(f"{hub.url}/api/datasets/u/r")
    assert anon.status_code == 404 and anon.headers["X-Error-Code"] == "RepoNotFound"
    assert HTTP.get(f"{hub.url}/api/datasets/u/r", headers=AUTH).json()["private"] is True


def test_faults_fire_once_on_the_planned_request(hub):
    _create(hub)
    hub.faults.add("commit", nth=2)
    assert _commit(hub, {"a": b"1"}).status_code == 200
    failed = _commit(hub, {"a": b"2"})
    assert failed.status_code == 500 and "injected fault" in failed.headers["X-Error-Message"]
    assert _commit(hub, {"a": b"3"}).status_code == 200
    assert hub.files("u/r") == {"a": b"3"}
    parsed = Faults.parse("commit:2,resolve:1:truncate")
    assert [(f.endpoint, f.nth, f.kind, f.method) for f in parsed.planned] == [
        ("commit", 2, "500", None), ("resolve", 1, "truncate", "GET")]
    with pytest.raises(ValueError):
        Faults.parse("commit")
