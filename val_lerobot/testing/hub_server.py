"""A local Hugging Face Hub-compatible HTTP server for tests and benchmarks (127.0.0.1 only).

It speaks the subset of the Hub's HTTP API that the real `huggingface_hub` client (0.35)
calls to create repos, commit files, manage branches and tags, list trees and download
files, so product code can run unchanged with `HF_ENDPOINT=http://127.0.0.1:PORT`.

Storage is git-like and on disk: content-addressed blobs (git blob sha1), immutable commits
(each holds the full `path -> blob` tree and its parent), and refs (branches, tags) that
point at commits. Files are served by any revision: a branch, a tag or a commit sha.

Fault injection: `hub.faults.add("commit", nth=2)` makes the 2nd commit request answer 500;
`hub.faults.add("resolve", kind="truncate", path="data/", method="GET")` sends half of the first
matching file and drops the connection. The same
can be given as `VAL_HUB_FAULTS="commit:2,resolve:1:truncate"` when the server runs as a
script: `python -m val_lerobot.testing.hub_server --root DIR [--port 0]`.

Not implemented (not needed by the client paths we use): LFS / Xet uploads (preupload
always answers "regular", which the client honours at any size), pull requests,
pagination of trees, gated repos, super-squash, Spaces.
"""

from __future__ import annotations

import argparse
import base64
import datetime as _dt
import hashlib
import json
import logging
import os
import re
import shutil
import tempfile
import threading
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, unquote, urlsplit

import yaml

logger = logging.getLogger(__name__)

REPO_TYPES = {"models": "model", "datasets": "dataset", "spaces": "space"}
"""URL segment -> repo type, as the Hub spells them."""
DEFAULT_BRANCH = "main"
USER_NAME = "val-test-user"
"""The user every accepted token belongs to (answered by /api/whoami-v2)."""
_SHA_RE = re.compile(r"^[0-9a-f]{40}$")
_CHUNK = 1 << 20


def git_blob_sha1(data: bytes) -> str:
    """The git object id of a blob, as `git hash-object` computes it (and the Hub uses as oid)."""
    h = hashlib.sha1()
    h.update(b"blob %d\0" % len(data))
    h.update(data)
    return h.hexdigest()


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.000Z")


class HubError(Exception):
    """An HTTP error answer: status, the Hub's X-Error-Code and a message."""

    def __init__(self, status: int, message: str, code: str | None = None, body: dict | None = None):
        super().__init__(message)
        self.status = status
        self.message = message
        self.code = code
        self.body = body


# --------------------------------------------------------------------------- storage


class RepoStore:
    """Repos on disk: `root/blobs/<oid>`, `root/repos/<type>/<ns>/<name>/{repo.json,commits/}`."""

    def __init__(self, root: Path):
        self.root = Path(root)
        (self.root / "blobs").mkdir(parents=True, exist_ok=True)
        (self.root / "repos").mkdir(parents=True, exist_ok=True)
        self.lock = threading.RLock()

    # -- paths and atomic writes
    def _repo_dir(self, repo_type: str, repo_id: str) -> Path:
        return self.root / "repos" / repo_type / repo_id

    @staticmethod
    def _write_json(path: Path, data: Any) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps(data, indent=1, sort_keys=True))
        os.replace(tmp, path)

    def blob_path(self, oid: str) -> Path:
        return self.root / "blobs" / oid[:2] / oid

    def put_blob(self, data: bytes) -> str:
        oid = git_blob_sha1(data)
        path = self.blob_path(oid)
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f"{oid}.{threading.get_ident()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        return oid

    # -- repos
    def exists(self, repo_type: str, repo_id: str) -> bool:
        return (self._repo_dir(repo_type, repo_id) / "repo.json").exists()

    def meta(self, repo_type: str, repo_id: str) -> dict:
        path = self._repo_dir(repo_type, repo_id) / "repo.json"
        if not path.exists():
            raise HubError(404, f"Repository Not Found: {repo_type}/{repo_id}", "RepoNotFound")
        return json.loads(path.read_text())

    def _save_meta(self, repo_type: str, repo_id: str, meta: dict) -> None:
        self._write_json(self._repo_dir(repo_type, repo_id) / "repo.json", meta)

    def create(self, repo_type: str, repo_id: str, private: bool) -> bool:
        """Create a repo with an initial empty commit on `main`; False if it already exists."""
        with self.lock:
            if self.exists(repo_type, repo_id):
                return False
            now = _now()
            meta = {"id": repo_id, "private": bool(private), "createdAt": now, "lastModified": now,
                    "branches": {}, "tags": {}}
            self._save_meta(repo_type, repo_id, meta)
            sha = self._new_commit(repo_type, repo_id, parent=None, tree={}, message="initial commit")
            meta["branches"][DEFAULT_BRANCH] = sha
            self._save_meta(repo_type, repo_id, meta)
            return True

    def delete(self, repo_type: str, repo_id: str) -> None:
        with self.lock:
            self.meta(repo_type, repo_id)
            shutil.rmtree(self._repo_dir(repo_type, repo_id))

    # -- commits
    def _new_commit(self, repo_type: str, repo_id: str, parent: str | None, tree: dict, message: str,
                    description: str = "") -> str:
        date = _now()
        body = json.dumps({"parent": parent, "tree": tree, "message": message, "date": date,
                           "description": description}, sort_keys=True).encode()
        sha = hashlib.sha1(b"commit %d\0" % len(body) + body).hexdigest()
        self._write_json(self._repo_dir(repo_type, repo_id) / "commits" / f"{sha}.json",
                         {"parent": parent, "tree": tree, "message": message, "description": description,
                          "date": date})
        return sha

    def commit_data(self, repo_type: str, repo_id: str, sha: str) -> dict:
        path = self._repo_dir(repo_type, repo_id) / "commits" / f"{sha}.json"
        if not path.exists():
            raise HubError(404, f"Invalid rev id: {sha}", "RevisionNotFound")
        return json.loads(path.read_text())

    def resolve(self, repo_type: str, repo_id: str, rev: str | None) -> str:
        """Branch, tag or commit sha -> commit sha (404 RevisionNotFound otherwise)."""
        meta = self.meta(repo_type, repo_id)
        rev = rev or DEFAULT_BRANCH
        if rev in meta["branches"]:
            return meta["branches"][rev]
        if rev in meta["tags"]:
            return meta["tags"][rev]
        for prefix, table in (("refs/heads/", "branches"), ("refs/tags/", "tags")):
            if rev.startswith(prefix) and rev[len(prefix):] in meta[table]:
                return meta[table][rev[len(prefix):]]
        if _SHA_RE.match(rev) and (self._repo_dir(repo_type, repo_id) / "commits" / f"{rev}.json").exists():
            return rev
        raise HubError(404, f"Invalid rev id: {rev}", "RevisionNotFound")

    def tree(self, repo_type: str, repo_id: str, rev: str | None) -> tuple[str, dict[str, str]]:
        sha = self.resolve(repo_type, repo_id, rev)
        return sha, self.commit_data(repo_type, repo_id, sha)["tree"]

    def commit(self, repo_type: str, repo_id: str, branch: str, message: str, description: str,
               additions: dict[str, bytes], deletions: list[str], deleted_folders: list[str],
               parent_commit: str | None) -> str:
        with self.lock:
            meta = self.meta(repo_type, repo_id)
            if branch not in meta["branches"]:
                raise HubError(404, f"Invalid rev id: {branch} (commits go to a branch)", "RevisionNotFound")
            head = meta["branches"][branch]
            if parent_commit and parent_commit != head:
                raise HubError(412, "A commit has happened since. Please refresh and try again.")
            tree = dict(self.commit_data(repo_type, repo_id, head)["tree"])
            for path in deletions:
                if path not in tree:
                    raise HubError(404, f"A file with this name doesn't exist: {path}", "EntryNotFound")
                del tree[path]
            for folder in deleted_folders:
                prefix = folder.rstrip("/") + "/"
                gone = [p for p in tree if p.startswith(prefix)]
                if not gone:
                    raise HubError(404, f"A folder with this name doesn't exist: {folder}", "EntryNotFound")
                for p in gone:
                    del tree[p]
            for path, data in additions.items():
                tree[path] = self.put_blob(data)
            sha = self._new_commit(repo_type, repo_id, head, tree, message, description)
            meta = self.meta(repo_type, repo_id)
            meta["branches"][branch] = sha
            meta["lastModified"] = _now()
            self._save_meta(repo_type, repo_id, meta)
            return sha

    # -- refs
    def create_ref(self, repo_type: str, repo_id: str, kind: str, name: str, rev: str | None) -> None:
        with self.lock:
            meta = self.meta(repo_type, repo_id)
            if name in meta[kind]:
                label = "Tag" if kind == "tags" else "Reference"
                raise HubError(409, f"{label} already exists: {name}")
            meta[kind][name] = self.resolve(repo_type, repo_id, rev)
            self._save_meta(repo_type, repo_id, meta)

    def delete_ref(self, repo_type: str, repo_id: str, kind: str, name: str) -> None:
        with self.lock:
            meta = self.meta(repo_type, repo_id)
            if name not in meta[kind]:
                raise HubError(404, f"Invalid rev id: {name}", "RevisionNotFound")
            if kind == "branches" and name == DEFAULT_BRANCH:
                raise HubError(403, "You cannot delete the default branch.")
            del meta[kind][name]
            self._save_meta(repo_type, repo_id, meta)

    def history(self, repo_type: str, repo_id: str, rev: str | None) -> list[tuple[str, dict]]:
        sha: str | None = self.resolve(repo_type, repo_id, rev)
        out = []
        while sha:
            data = self.commit_data(repo_type, repo_id, sha)
            out.append((sha, data))
            sha = data["parent"]
        return out


# --------------------------------------------------------------------------- faults


@dataclass
class Fault:
    endpoint: str
    """Endpoint name: create, preupload, commit, tag, branch, refs, info, tree, paths-info, resolve."""
    nth: int
    """Which matching request fails (1-based, counted from when the fault was added)."""
    kind: str = "500"
    """"500" (an Internal Server Error answer); for resolve GETs also "truncate" (announce the full
    length, send half, drop the connection: the client loses its current read) or "short" (answer
    only the first half of the file as a complete response: the client keeps it, then sees the size
    disagree with what HEAD said)."""
    path: str | None = None
    """Only requests whose URL path contains this string match (e.g. a file name)."""
    method: str | None = None
    """Only requests with this HTTP method match (e.g. GET, to skip HEADs)."""
    seen: int = 0


@dataclass
class Faults:
    """Planned failures; each counts the requests that match it and fires on its nth."""

    planned: list[Fault] = field(default_factory=list)
    fired: list[Fault] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def add(self, endpoint: str, nth: int = 1, kind: str = "500", path: str | None = None,
            method: str | None = None) -> None:
        """Fail the `nth` request to `endpoint` (matching `path`/`method` if given) from now on."""
        if kind not in ("500", "truncate", "short"):
            raise ValueError(f"unknown fault kind {kind!r}: expected 500, truncate or short")
        with self.lock:
            self.planned.append(Fault(endpoint, nth, kind, path, method))

    def clear(self) -> None:
        with self.lock:
            self.planned.clear()

    def hit(self, endpoint: str, path: str, method: str) -> Fault | None:
        """Count one request; return the fault that fires on it, if any."""
        with self.lock:
            for f in list(self.planned):
                if f.endpoint != endpoint or (f.path and f.path not in path) or (f.method and f.method != method):
                    continue
                f.seen += 1
                if f.seen == f.nth:
                    self.planned.remove(f)
                    self.fired.append(f)
                    return f
            return None

    @classmethod
    def parse(cls, spec: str) -> "Faults":
        """`"commit:2,resolve:1:truncate"` -> Faults."""
        faults = cls()
        for item in filter(None, (s.strip() for s in spec.split(","))):
            parts = item.split(":")
            if len(parts) not in (2, 3) or not parts[1].isdigit():
                raise ValueError(f"bad fault {item!r}: expected endpoint:nth[:500|truncate|short]")
            kind = parts[2] if len(parts) == 3 else "500"
            # A cut-short file only makes sense on a GET (HEADs would use the fault up).
            faults.add(parts[0], int(parts[1]), kind, method="GET" if kind in ("truncate", "short") else None)
        return faults


# --------------------------------------------------------------------------- HTTP


@dataclass
class RequestRecord:
    method: str
    path: str
    endpoint: str
    status: int
    range: str | None = None


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    server: "_Server"

    # Note: the default logger prints request lines to stderr; we keep a structured log instead
    # (and never record headers, so a token never lands in it).
    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
        logger.debug("hub-server: " + format, *args)

    def do_GET(self) -> None:
        self._dispatch("GET")

    def do_HEAD(self) -> None:
        self._dispatch("HEAD")

    def do_POST(self) -> None:
        self._dispatch("POST")

    def do_DELETE(self) -> None:
        self._dispatch("DELETE")

    def do_PUT(self) -> None:
        self._dispatch("PUT")

    # -- plumbing
    def _read_body(self) -> bytes:
        if self.headers.get("Transfer-Encoding", "").lower() == "chunked":
            chunks = []
            while True:
                size = int(self.rfile.readline().split(b";")[0].strip() or b"0", 16)
                if size == 0:
                    self.rfile.readline()
                    break
                chunks.append(self.rfile.read(size))
                self.rfile.readline()
            return b"".join(chunks)
        length = int(self.headers.get("Content-Length") or 0)
        return self.rfile.read(length) if length else b""

    def _send(self, status: int, body: bytes = b"", headers: dict[str, str] | None = None,
              content_type: str = "application/json") -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        for k, v in (headers or {}).items():
            self.send_header(k, v)
        self.end_headers()
        if self.command != "HEAD" and body:
            self.wfile.write(body)
        self._status = status

    def _json(self, data: Any, status: int = 200, headers: dict[str, str] | None = None) -> None:
        self._send(status, json.dumps(data).encode(), headers)

    def _error(self, err: HubError) -> None:
        headers = {"X-Error-Message": err.message.replace("\n", " ")}
        if err.code:
            headers["X-Error-Code"] = err.code
        self._json(err.body or {"error": err.message}, err.status, headers)

    def _token(self) -> str | None:
        auth = self.headers.get("Authorization", "")
        return auth[7:].strip() if auth.lower().startswith("bearer ") else None

    def _authorized(self) -> bool:
        token = self._token()
        if self.server.tokens is None:
            return token is not None
        return token in self.server.tokens

    def _require_write(self) -> None:
        if not self._authorized():
            raise HubError(401, "Invalid credentials in Authorization header")

    def _check_read(self, repo_type: str, repo_id: str) -> dict:
        meta = self.server.store.meta(repo_type, repo_id)
        if meta["private"] and not self._authorized():
            raise HubError(404, f"Repository Not Found: {repo_id}", "RepoNotFound")
        return meta

    def _dispatch(self, method: str) -> None:
        self._status = 0
        url = urlsplit(self.path)
        query = parse_qs(url.query)
        parts = [unquote(p) for p in url.path.split("/") if p]
        body = self._read_body() if method in ("POST", "PUT", "DELETE") else b""
        endpoint = "unknown"
        try:
            route = self._route(method, parts)
            if route is None:
                raise HubError(404, f"Not found: {method} {url.path}")
            endpoint, handler, args = route
            fault = self.server.faults.hit(endpoint, url.path, method)
            if fault is not None and fault.kind == "500":
                raise HubError(500, f"Internal Error (injected fault on {endpoint} #{fault.nth})")
            handler(*args, query=query, body=body, fault=fault)
        except HubError as err:
            self._error(err)
        except (BrokenPipeError, ConnectionResetError):
            self.close_connection = True
        except Exception as err:  # a server bug: answer 500 rather than hang the client
            logger.exception("hub-server: %s %s failed", method, url.path)
            self._error(HubError(500, f"Internal Error: {type(err).__name__}: {err}"))
        finally:
            self.server.record(RequestRecord(method, url.path, endpoint, self._status,
                                             self.headers.get("Range")))

    def _route(self, method: str, p: list[str]):
        # /api/...
        if p[:1] == ["api"]:
            rest = p[1:]
            if method == "POST" and rest == ["repos", "create"]:
                return "create", self._create_repo, ()
            if method in ("POST", "DELETE") and rest == ["repos", "delete"]:
                return "delete", self._delete_repo, ()
            if method == "PUT" and len(rest) >= 4 and rest[-1] == "settings" and rest[0] in REPO_TYPES:
                return "settings", self._settings, (REPO_TYPES[rest[0]], "/".join(rest[1:3]))
            if method == "POST" and rest == ["validate-yaml"]:
                return "validate-yaml", self._validate_yaml, ()
            if method == "GET" and rest in (["whoami-v2"], ["whoami"]):
                return "whoami", self._whoami, ()
            if len(rest) >= 3 and rest[0] in REPO_TYPES:
                rtype, repo_id, tail = REPO_TYPES[rest[0]], "/".join(rest[1:3]), rest[3:]
                a = (rtype, repo_id)
                if not tail and method == "GET":
                    return "info", self._info, (*a, None)
                if tail[:1] == ["revision"] and len(tail) >= 2 and method == "GET":
                    return "info", self._info, (*a, "/".join(tail[1:]))
                if tail == ["refs"] and method == "GET":
                    return "refs", self._refs, a
                if tail[:1] == ["preupload"] and method == "POST":
                    return "preupload", self._preupload, (*a, "/".join(tail[1:]) or DEFAULT_BRANCH)
                if tail[:1] == ["commit"] and method == "POST":
                    return "commit", self._commit, (*a, "/".join(tail[1:]) or DEFAULT_BRANCH)
                if tail[:1] == ["commits"] and method == "GET":
                    return "commits", self._commits, (*a, "/".join(tail[1:]) or DEFAULT_BRANCH)
                if tail[:1] in (["branch"], ["tag"]) and len(tail) >= 2 and method in ("POST", "DELETE"):
                    kind = "branches" if tail[0] == "branch" else "tags"
                    return tail[0], self._ref_change, (*a, kind, "/".join(tail[1:]), method)
                if tail[:1] == ["tree"] and len(tail) >= 2 and method == "GET":
                    return "tree", self._tree, (*a, tail[1], "/".join(tail[2:]))
                if tail[:1] == ["paths-info"] and len(tail) >= 2 and method == "POST":
                    return "paths-info", self._paths_info, (*a, "/".join(tail[1:]))
                if tail == ["validate-yaml"] and method == "POST":
                    return "validate-yaml", self._validate_yaml, ()
            return None
        # /{datasets|spaces}/ns/name/resolve/rev/path  or /ns/name/resolve/rev/path (models)
        if method in ("GET", "HEAD"):
            if p[:1] and p[0] in ("datasets", "spaces"):
                rtype, p = REPO_TYPES[p[0]], p[1:]
            else:
                rtype = "model"
            if len(p) >= 5 and p[2] == "resolve":
                return "resolve", self._resolve, (rtype, "/".join(p[:2]), p[3], "/".join(p[4:]))
        return None

    # -- endpoint handlers
    def _create_repo(self, *, body: bytes, **_: Any) -> None:
        self._require_write()
        req = json.loads(body or b"{}")
        name, org = req.get("name"), req.get("organization") or USER_NAME
        rtype = req.get("type") or "model"
        if not name or rtype not in REPO_TYPES.values():
            raise HubError(400, "Invalid repo name or type")
        repo_id = f"{org}/{name}"
        url = self.server.repo_url(rtype, repo_id)
        if not self.server.store.create(rtype, repo_id, bool(req.get("private", False))):
            raise HubError(409, f"You already created this {rtype} repo", body={
                "error": f"You already created this {rtype} repo", "url": url})
        self._json({"url": url, "name": repo_id, "id": repo_id})

    def _delete_repo(self, *, body: bytes, **_: Any) -> None:
        self._require_write()
        req = json.loads(body or b"{}")
        repo_id = f"{req.get('organization') or USER_NAME}/{req.get('name')}"
        self.server.store.delete(req.get("type") or "model", repo_id)
        self._json({})

    def _settings(self, rtype: str, repo_id: str, *, body: bytes, **_: Any) -> None:
        self._require_write()
        req = json.loads(body or b"{}")
        store = self.server.store
        with store.lock:
            meta = store.meta(rtype, repo_id)
            if "private" in req:
                meta["private"] = bool(req["private"])
            store._save_meta(rtype, repo_id, meta)
        self._json({"private": meta["private"]})

    def _whoami(self, **_: Any) -> None:
        if not self._authorized():
            raise HubError(401, "Invalid credentials in Authorization header")
        self._json({"type": "user", "name": USER_NAME, "fullname": USER_NAME, "orgs": [],
                    "auth": {"type": "access_token", "accessToken": {"role": "write"}}})

    def _validate_yaml(self, *, body: bytes, **_: Any) -> None:
        content = json.loads(body or b"{}").get("content", "")
        errors: list[dict] = []
        match = re.match(r"^---\s*\n(.*?)\n---\s*(\n|$)", content, re.S)
        if match:
            try:
                data = yaml.safe_load(match.group(1))
                if data is not None and not isinstance(data, dict):
                    errors.append({"message": "metadata must be a YAML mapping"})
            except yaml.YAMLError as e:
                errors.append({"message": f"invalid YAML: {e}"})
        self.server.validated_cards.append(content)
        self._json({"errors": errors, "warnings": []}, 400 if errors else 200)

    def _info(self, rtype: str, repo_id: str, rev: str | None, *, query: dict, **_: Any) -> None:
        meta = self._check_read(rtype, repo_id)
        store = self.server.store
        sha, tree = store.tree(rtype, repo_id, rev)
        with_blobs = query.get("blobs", ["false"])[0].lower() in ("1", "true")
        siblings = []
        for path in sorted(tree):
            item: dict[str, Any] = {"rfilename": path}
            if with_blobs:
                item.update(size=store.blob_path(tree[path]).stat().st_size, blobId=tree[path])
            siblings.append(item)
        ns, name = repo_id.split("/", 1)
        self._json({
            "_id": hashlib.sha1(repo_id.encode()).hexdigest()[:24], "id": repo_id, "author": ns,
            "sha": sha, "private": meta["private"], "gated": False, "disabled": False,
            "createdAt": meta["createdAt"], "lastModified": meta["lastModified"],
            "tags": [], "downloads": 0, "likes": 0, "siblings": siblings, "xetEnabled": False,
            "usedStorage": sum(store.blob_path(o).stat().st_size for o in set(tree.values())),
        })

    def _refs(self, rtype: str, repo_id: str, *, query: dict, **_: Any) -> None:
        meta = self._check_read(rtype, repo_id)

        def refs(kind: str, prefix: str) -> list[dict]:
            return [{"name": n, "ref": f"{prefix}{n}", "targetCommit": s} for n, s in sorted(meta[kind].items())]

        data: dict[str, Any] = {"branches": refs("branches", "refs/heads/"), "tags": refs("tags", "refs/tags/"),
                                "converts": []}
        if query.get("include_prs"):
            data["pullRequests"] = []
        self._json(data)

    def _preupload(self, rtype: str, repo_id: str, rev: str, *, body: bytes, **_: Any) -> None:
        self._require_write()
        self._check_read(rtype, repo_id)
        _, tree = self.server.store.tree(rtype, repo_id, rev)
        files = []
        for f in json.loads(body or b"{}").get("files", []):
            item = {"path": f["path"], "uploadMode": "regular", "shouldIgnore": False}
            if f["path"] in tree:
                item["oid"] = tree[f["path"]]
            files.append(item)
        self._json({"files": files, "commitOid": self.server.store.resolve(rtype, repo_id, rev)})

    def _commit(self, rtype: str, repo_id: str, rev: str, *, body: bytes, query: dict, **_: Any) -> None:
        self._require_write()
        self._check_read(rtype, repo_id)
        if query.get("create_pr"):
            raise HubError(400, "pull requests are not supported by the local test Hub")
        header: dict = {}
        additions: dict[str, bytes] = {}
        deletions: list[str] = []
        folders: list[str] = []
        for line in body.splitlines():
            if not line.strip():
                continue
            item = json.loads(line)
            key, value = item.get("key"), item.get("value", {})
            if key == "header":
                header = value
            elif key == "file":
                if value.get("encoding", "base64") != "base64":
                    raise HubError(400, f"unsupported encoding {value.get('encoding')!r}")
                additions[value["path"]] = base64.b64decode(value["content"])
            elif key == "deletedFile":
                deletions.append(value["path"])
            elif key == "deletedFolder":
                folders.append(value["path"])
            else:
                raise HubError(400, f"unsupported commit operation {key!r} (LFS/Xet are not offered)")
        sha = self.server.store.commit(rtype, repo_id, rev, header.get("summary", ""),
                                       header.get("description", ""), additions, deletions, folders,
                                       header.get("parentCommit"))
        self._json({"success": True, "commitOid": sha, "hookOutput": "",
                    "commitUrl": f"{self.server.repo_url(rtype, repo_id)}/commit/{sha}"})

    def _commits(self, rtype: str, repo_id: str, rev: str, **_: Any) -> None:
        self._check_read(rtype, repo_id)
        self._json([{"id": sha, "title": c["message"], "message": c["description"], "date": c["date"],
                     "authors": [{"user": USER_NAME}]}
                    for sha, c in self.server.store.history(rtype, repo_id, rev)])

    def _ref_change(self, rtype: str, repo_id: str, kind: str, name: str, method: str, *, body: bytes,
                    **_: Any) -> None:
        self._require_write()
        self._check_read(rtype, repo_id)
        store = self.server.store
        if method == "DELETE":
            store.delete_ref(rtype, repo_id, kind, name)
        elif kind == "tags":  # POST /tag/{revision} with {"tag": name}
            req = json.loads(body or b"{}")
            store.create_ref(rtype, repo_id, "tags", req["tag"], name)
        else:  # POST /branch/{name} with {"startingPoint"?: rev}
            req = json.loads(body or b"{}")
            store.create_ref(rtype, repo_id, "branches", name, req.get("startingPoint"))
        self._json({})

    def _entries(self, rtype: str, repo_id: str, rev: str) -> tuple[str, dict[str, dict]]:
        """All files and folders of a revision: path -> tree entry (as /tree answers)."""
        store = self.server.store
        sha, tree = store.tree(rtype, repo_id, rev)
        entries: dict[str, dict] = {}
        for path, oid in tree.items():
            entries[path] = {"type": "file", "oid": oid, "size": store.blob_path(oid).stat().st_size, "path": path}
            parts = path.split("/")
            for i in range(1, len(parts)):
                d = "/".join(parts[:i])
                entries.setdefault(d, {"type": "directory", "oid": hashlib.sha1(d.encode()).hexdigest(),
                                       "size": 0, "path": d})
        return sha, entries

    def _tree(self, rtype: str, repo_id: str, rev: str, path: str, *, query: dict, **_: Any) -> None:
        self._check_read(rtype, repo_id)
        _, entries = self._entries(rtype, repo_id, rev)
        recursive = query.get("recursive", ["false"])[0].lower() in ("1", "true")
        base = path.strip("/")
        if base and (base not in entries or entries[base]["type"] != "directory"):
            raise HubError(404, f"Entry not found: {base}", "EntryNotFound")
        prefix = base + "/" if base else ""
        out = []
        for p in sorted(entries):
            if not p.startswith(prefix) or p == base:
                continue
            if not recursive and "/" in p[len(prefix):]:
                continue
            out.append(entries[p])
        self._json(out)

    def _paths_info(self, rtype: str, repo_id: str, rev: str, *, body: bytes, **_: Any) -> None:
        self._check_read(rtype, repo_id)
        _, entries = self._entries(rtype, repo_id, rev)
        ctype = self.headers.get("Content-Type", "")
        if "json" in ctype:
            paths = json.loads(body or b"{}").get("paths", [])
        else:
            paths = parse_qs(body.decode()).get("paths", [])
        self._json([entries[p.strip("/")] for p in paths if p.strip("/") in entries])

    def _resolve(self, rtype: str, repo_id: str, rev: str, path: str, *, fault: Fault | None, **_: Any) -> None:
        self._check_read(rtype, repo_id)
        store = self.server.store
        sha, tree = store.tree(rtype, repo_id, unquote(rev))
        if path not in tree:
            raise HubError(404, f"Entry not found: {path}", "EntryNotFound")
        oid = tree[path]
        blob = store.blob_path(oid)
        size = blob.stat().st_size
        start, end, status = 0, size - 1, 200
        headers = {"X-Repo-Commit": sha, "ETag": f'"{oid}"', "Accept-Ranges": "bytes"}
        rng = self.headers.get("Range")
        if rng and self.command == "GET":
            m = re.match(r"bytes=(\d*)-(\d*)$", rng.strip())
            if not m:
                raise HubError(416, f"bad Range {rng!r}")
            if m.group(1):
                start = int(m.group(1))
                end = min(int(m.group(2)), size - 1) if m.group(2) else size - 1
            elif m.group(2):  # suffix range: the last N bytes
                start = max(0, size - int(m.group(2)))
            if start >= size and size > 0:
                self._send(416, b"", {"Content-Range": f"bytes */{size}"})
                return
            status = 206
            headers["Content-Range"] = f"bytes {start}-{end}/{size}"
        length = max(0, end - start + 1)
        if fault is not None and fault.kind == "short" and self.command == "GET":
            length //= 2
            if status == 206:
                headers["Content-Range"] = f"bytes {start}-{start + length - 1}/{size}"
        self.send_response(status)
        self.send_header("Content-Type", "application/octet-stream")
        self.send_header("Content-Length", str(length))
        for k, v in headers.items():
            self.send_header(k, v)
        self.end_headers()
        self._status = status
        if self.command == "HEAD":
            return
        with blob.open("rb") as f:
            f.seek(start)
            remaining = length
            if fault is not None and fault.kind == "truncate":
                remaining = length // 2  # send half, then drop the connection
            while remaining > 0:
                chunk = f.read(min(_CHUNK, remaining))
                if not chunk:
                    break
                self.wfile.write(chunk)
                remaining -= len(chunk)
        if fault is not None and fault.kind == "truncate":
            self.wfile.flush()
            self.close_connection = True


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, addr, store: RepoStore, faults: Faults, tokens: set[str] | None):
        super().__init__(addr, _Handler)
        self.store = store
        self.faults = faults
        self.tokens = tokens
        self.requests: list[RequestRecord] = []
        self.validated_cards: list[str] = []
        self._log_lock = threading.Lock()

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}"

    def repo_url(self, repo_type: str, repo_id: str) -> str:
        return f"{self.url}/{repo_id}" if repo_type == "model" else f"{self.url}/{repo_type}s/{repo_id}"

    def record(self, rec: RequestRecord) -> None:
        with self._log_lock:
            self.requests.append(rec)


class LocalHub:
    """A running local Hub: `with LocalHub(root) as hub: ... hub.url ...`.

    Args:
        root: where repos and blobs are stored (a temporary folder if None, removed on stop).
        tokens: accepted tokens; None accepts any bearer token for writes (reads need none
            except for private repos).
        faults: planned failures (see `Faults`); more can be added while running.
        port: 0 picks a free port.
    """

    def __init__(self, root: str | Path | None = None, tokens: set[str] | None = None,
                 faults: Faults | None = None, port: int = 0):
        self._tmp = None if root is not None else tempfile.mkdtemp(prefix="val_local_hub_")
        self.root = Path(root if root is not None else self._tmp)
        self.store = RepoStore(self.root)
        self.faults = faults or Faults()
        self._server = _Server(("127.0.0.1", port), self.store, self.faults, tokens)
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        return self._server.url

    @property
    def requests(self) -> list[RequestRecord]:
        return self._server.requests

    @property
    def validated_cards(self) -> list[str]:
        return self._server.validated_cards

    def start(self) -> "LocalHub":
        self._thread = threading.Thread(target=self._server.serve_forever, name="local-hub", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._server.shutdown()
        self._server.server_close()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> "LocalHub":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()

    # -- test conveniences (read the store directly, no HTTP)
    def refs(self, repo_id: str, repo_type: str = "dataset") -> dict[str, dict[str, str]]:
        meta = self.store.meta(repo_type, repo_id)
        return {"branches": dict(meta["branches"]), "tags": dict(meta["tags"])}

    def files(self, repo_id: str, rev: str | None = None, repo_type: str = "dataset") -> dict[str, bytes]:
        _, tree = self.store.tree(repo_type, repo_id, rev)
        return {p: self.store.blob_path(o).read_bytes() for p, o in tree.items()}

    def commit_count(self, repo_id: str, rev: str | None = None, repo_type: str = "dataset") -> int:
        return len(self.store.history(repo_type, repo_id, rev))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Run a local Hub-compatible server on 127.0.0.1.")
    parser.add_argument("--root", type=Path, required=True, help="folder that stores repos and blobs")
    parser.add_argument("--port", type=int, default=0, help="port (0: a free one)")
    args = parser.parse_args(argv)
    faults = Faults.parse(os.environ.get("VAL_HUB_FAULTS", ""))
    hub = LocalHub(args.root, faults=faults, port=args.port).start()
    print(hub.url, flush=True)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        hub.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
