"""Share LeRobotDataset v3.0 datasets on the Hugging Face Hub: push, pull, info.

`push_dataset` keeps the semantics of LeRobot's `LeRobotDataset.push_to_hub` (create the repo
with exist_ok, optional branch, upload the dataset folder minus `images/`, then re-create the
`v3.0` tag that LeRobot's loader looks for) with two differences, both on purpose:

- the data and the rendered dataset card (README.md) go up in ONE commit through
  `HfApi.create_commit`, so a failed push never leaves a half-updated repo;
- the card is not pushed with `DatasetCard.push_to_hub`, which validates the card against a
  hard-coded public Hub address whatever HF_ENDPOINT says (see PLATFORM_NOTES): our card is
  validated by `create_commit` at the configured endpoint.

`pull_dataset` downloads a revision with `snapshot_download` into the LeRobot cache
(HF_LEROBOT_HOME/<repo_id>) or a given root; files already there are skipped and a partly
downloaded file resumes, so rerunning an interrupted pull finishes it. It then opens the result
with `LeRobotDataset` to check it.

The token comes from huggingface_hub's usual places (HF_TOKEN, or the token saved by
`hf auth login`); it is passed to nothing but HfApi's own requests and never printed or written.
"""

from __future__ import annotations

import contextlib
import logging
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator, TypeVar

import packaging.version

from val_lerobot.datasets.card import (
    DEFAULT_LICENSE,
    DatasetSummary,
    dataset_files,
    render_card,
    summarize_dataset,
)
from val_lerobot.datasets.layout import is_layout_file, upload_files
from val_lerobot.errors import UserError

logger = logging.getLogger(__name__)

CODEBASE_VERSION = "v3.0"
"""The dataset format version LeRobot 0.4 reads, and the tag its loader downloads."""
REPO_TYPE = "dataset"
CARD_NAME = "README.md"
T = TypeVar("T")


# --------------------------------------------------------------------------- options


@dataclass
class PushConfig:
    repo_id: str
    """Hub repo id, `namespace/name`."""
    root: Path | None = None
    """Local dataset folder (default: the LeRobot cache, HF_LEROBOT_HOME/<repo_id>)."""
    branch: str | None = None
    """Branch to push to (created if missing); none = the repo's main branch."""
    revision: str | None = None
    """Where a new `branch` starts from (a branch, tag or commit); none = main."""
    private: bool = False
    """Create the repo as private (like LeRobot: ignored for a repo that already exists)."""
    license: str | None = DEFAULT_LICENSE
    """Licence of the dataset, written into the card (a Hub licence id such as apache-2.0, cc-by-4.0):
    required, there is no default."""
    tags: list[str] = field(default_factory=list)
    """Extra card tags (LeRobot, val_lerobot and the robot type are always added)."""
    collection: str | None = None
    """'How it was collected' text for the card; none = a sentence inferred from the episodes."""
    tag_version: bool = True
    """(Re)create the `v3.0` tag at the pushed commit; LeRobotDataset(repo_id) needs it."""
    push_videos: bool = True
    """Upload `videos/` (false: data and metadata only)."""
    delete_stale: bool = True
    """In the same commit, delete files under data/, meta/ (and videos/ when pushing videos) that the
    branch has but the local dataset does not: LeRobot loads every data/*/*.parquet it finds, so a
    leftover file from an earlier push would add frames."""
    message: str | None = None
    """Commit message; none = 'Upload dataset <repo_id> (N episodes, M frames)'."""
    template: Path | None = None
    """Card template (default: dataset_cards/val_dataset_card.md.j2)."""
    dry_run: bool = False
    """List the files that would be uploaded (and those left out) and stop: no network, no token needed."""


@dataclass
class PullConfig:
    repo_id: str
    """Hub repo id, `namespace/name`."""
    revision: str | None = None
    """Branch, tag or commit to download; none = the `v3.0` tag LeRobot's loader uses."""
    root: Path | None = None
    """Where to put it (default: the LeRobot cache, HF_LEROBOT_HOME/<repo_id>)."""
    force: bool = False
    """Download into `root` even if it holds a local dataset that was not pulled from the Hub."""
    verify: bool = True
    """Open the downloaded dataset with LeRobotDataset and read its first and last frame."""


@dataclass
class InfoConfig:
    repo_id: str | None = None
    """Hub repo id; its local copy in the LeRobot cache is used if there is one (see remote)."""
    root: Path | None = None
    """A local dataset folder (takes precedence over repo_id)."""
    revision: str | None = None
    """Remote revision (with remote=true or no local copy); none = the `v3.0` tag."""
    remote: bool = False
    """Summarize the Hub's copy even if a local copy exists (downloads meta/ only)."""
    json: bool = False
    """Print the summary as JSON instead of text."""


@dataclass
class CardConfig:
    root: Path | None = None
    """Local dataset folder (default: the LeRobot cache, HF_LEROBOT_HOME/<repo_id>)."""
    repo_id: str | None = None
    """The repo id the card will name (default: <root's parent name>/<root's name>)."""
    output: Path | None = None
    """Write the card here (default: print it)."""
    license: str | None = DEFAULT_LICENSE
    """Licence written into the card: required (a Hub licence id, e.g. apache-2.0)."""
    tags: list[str] = field(default_factory=list)
    """Extra card tags."""
    collection: str | None = None
    """'How it was collected' text; none = inferred from the episodes."""
    template: Path | None = None
    """Card template (default: dataset_cards/val_dataset_card.md.j2)."""


@dataclass
class PushResult:
    repo_id: str
    commit: str
    commit_url: str
    branch: str
    n_files: int
    n_bytes: int
    tagged: bool
    card: str
    files: list[str] = field(default_factory=list)
    """Paths in the repo of what was (or, with dry_run, would be) uploaded, README.md last."""
    left_out: list[str] = field(default_factory=list)
    """Files of the folder that are not part of the dataset layout, so were not uploaded."""
    dry_run: bool = False


@dataclass
class PullResult:
    repo_id: str
    revision: str
    root: Path
    n_files: int
    n_bytes: int
    summary: DatasetSummary


# --------------------------------------------------------------------------- helpers


def lerobot_home() -> Path:
    """LeRobot's dataset cache (HF_LEROBOT_HOME, read by LeRobot at import time)."""
    from lerobot.utils.constants import HF_LEROBOT_HOME

    return Path(HF_LEROBOT_HOME)


def default_root(repo_id: str) -> Path:
    return lerobot_home() / repo_id


def endpoint() -> str:
    from huggingface_hub import constants

    return constants.ENDPOINT


def _token() -> str | None:
    from huggingface_hub import get_token

    return get_token()


def _scrub(text: str) -> str:
    """Remove the token from a message, should a server or library ever echo it."""
    token = _token()
    return text.replace(token, "<token>") if token else text


def _check_online() -> None:
    from huggingface_hub import constants

    if constants.HF_HUB_OFFLINE:
        raise UserError("HF_HUB_OFFLINE=1 is set, so the Hub cannot be reached: unset it (or set it to 0)")


def _check_repo_id(repo_id: str) -> None:
    parts = repo_id.split("/")
    if len(parts) != 2 or not all(parts) or any(c.isspace() for c in repo_id):
        raise UserError(f"repo_id {repo_id!r} must be 'namespace/name' (e.g. your-user/val_drawer_play)")


def _describe(err: BaseException) -> str:
    """One line saying what the Hub (or the network) answered."""
    from huggingface_hub.errors import HfHubHTTPError
    from requests import ConnectionError as RequestsConnectionError
    from requests import Timeout

    if isinstance(err, HfHubHTTPError) and err.response is not None:
        server = (err.server_message or "").strip().replace("\n", " ")
        return f"HTTP {err.response.status_code}" + (f" ({server})" if server else "")
    if isinstance(err, (RequestsConnectionError, Timeout)):
        return f"cannot reach {endpoint()} ({type(err).__name__})"
    return f"{type(err).__name__}: {err}"


def _hub_call(what: str, fn: Callable[[], T], rerun_hint: str = "") -> T:
    """Run one Hub call; turn its failure into a UserError that says what failed."""
    from huggingface_hub.errors import HfHubHTTPError, OfflineModeIsEnabled, RepositoryNotFoundError
    from requests import RequestException

    try:
        return fn()
    except OfflineModeIsEnabled as e:
        raise UserError("HF_HUB_OFFLINE=1 is set, so the Hub cannot be reached: unset it") from e
    except RepositoryNotFoundError as e:
        raise UserError(_scrub(f"{what} failed: {_describe(e)}: the repo does not exist at {endpoint()}, or it "
                               "is private and your token cannot see it")) from e
    except (HfHubHTTPError, RequestException, OSError) as e:
        msg = f"{what} failed: {_describe(e)}"
        if isinstance(e, HfHubHTTPError) and e.response is not None and e.response.status_code == 401:
            msg += ": the token was refused (set HF_TOKEN or run `hf auth login` with a write token)"
        raise UserError(_scrub(msg + (f". {rerun_hint}" if rerun_hint else ""))) from e
    except ValueError as e:  # huggingface_hub's answer to a card the Hub's validate-yaml rejects
        if "README.md" not in str(e):
            raise
        raise UserError(_scrub(f"{what} failed: the Hub rejected the dataset card's YAML front matter "
                               f"({' '.join(str(e).split())}); check the card template")) from e


def _api():
    from huggingface_hub import HfApi

    return HfApi()


def _ref_names(repo_id: str) -> tuple[list[str], list[str]]:
    refs = _hub_call(f"listing the refs of {repo_id}",
                     lambda: _api().list_repo_refs(repo_id, repo_type=REPO_TYPE))
    return [b.name for b in refs.branches], [t.name for t in refs.tags]


def resolve_revision(repo_id: str, revision: str | None) -> str:
    """The revision to download: the given one (checked to exist), or the `v3.0` tag.

    Without a revision, this follows LeRobot's loader: a branch or tag named after the codebase
    version (v3.0, or the newest compatible v3.x below it) must exist.
    """
    from huggingface_hub.errors import RevisionNotFoundError

    if revision is not None:

        def exists() -> bool:
            try:
                _api().repo_info(repo_id, repo_type=REPO_TYPE, revision=revision)
                return True
            except RevisionNotFoundError:
                return False

        if not _hub_call(f"looking up {repo_id} at {revision!r}", exists):
            branches, tags = _ref_names(repo_id)
            raise UserError(f"{repo_id} has no revision {revision!r} (branches: {', '.join(branches) or 'none'}; "
                            f"tags: {', '.join(tags) or 'none'})")
        return revision

    branches, tags = _ref_names(repo_id)
    target = packaging.version.parse(CODEBASE_VERSION)
    versions: dict[packaging.version.Version, str] = {}
    for name in branches + tags:
        with contextlib.suppress(packaging.version.InvalidVersion):
            versions[packaging.version.parse(name)] = name
    compatible = [v for v in versions if v.major == target.major and v.minor <= target.minor]
    if compatible:
        return versions[max(compatible)]
    found = ", ".join(sorted(versions.values())) or "none"
    raise UserError(
        f"{repo_id} has no '{CODEBASE_VERSION}' tag (version tags or branches found: {found}; "
        f"tags: {', '.join(tags) or 'none'}). LeRobot's loader downloads the revision tagged with the "
        f"dataset format version, so LeRobotDataset('{repo_id}') cannot load it. Fix: push it with "
        f"`val-dataset push repo_id={repo_id}` (it tags {CODEBASE_VERSION}), or have the owner run "
        f"HfApi().create_tag('{repo_id}', tag='{CODEBASE_VERSION}', repo_type='dataset') on a commit that "
        f"holds a {CODEBASE_VERSION} dataset; or pull an explicit revision: "
        f"`val-dataset pull repo_id={repo_id} revision=main`"
    )


DATASET_DIRS = ("data", "meta")
"""Top-level folders a LeRobot dataset owns (plus videos/): stale files there are deleted."""


def stale_files(present: list[str], wanted: set[str], owned: tuple[str, ...]) -> list[str]:
    """Paths of `present` under an `owned` top-level folder that are not in `wanted`."""
    return sorted(f for f in present if f.split("/", 1)[0] in owned and "/" in f and f not in wanted)


def _summarize_local(root: Path, repo_id: str | None) -> DatasetSummary:
    """Summary of a local dataset after `validate_dataset` (damaged files: one line, not a traceback)."""
    from val_lerobot.datasets.validate import validate_dataset

    validate_dataset(Path(root))
    return summarize_dataset(root, repo_id)


def _check_local_dataset(root: Path, repo_id: str) -> DatasetSummary:
    summary = _summarize_local(root, repo_id)
    if summary.codebase_version != CODEBASE_VERSION:
        raise UserError(f"{root / 'meta' / 'info.json'} says codebase_version {summary.codebase_version!r}; "
                        f"only {CODEBASE_VERSION} datasets can be pushed (convert it with LeRobot's converter)")
    if not any((root / "data").glob("*/*.parquet")):
        raise UserError(f"{root / 'data'} has no parquet files: was the dataset finalized?")
    return summary


# --------------------------------------------------------------------------- push


def push_dataset(cfg: PushConfig, log: Callable[[str], None] = logger.info) -> PushResult:
    """Push a local LeRobotDataset v3.0 and its card to the Hub in one commit, then tag v3.0."""
    from huggingface_hub import CommitOperationAdd, CommitOperationDelete

    _check_repo_id(cfg.repo_id)
    root = Path(cfg.root) if cfg.root is not None else default_root(cfg.repo_id)
    summary = _check_local_dataset(root, cfg.repo_id)
    render_card(summary, cfg.repo_id, license=cfg.license, template=cfg.template)  # a missing licence: before the network
    # Only the layout's own files go up, never what a symlink points to outside the folder.
    files, left_out = upload_files(root, push_videos=cfg.push_videos)
    card = render_card(summary, cfg.repo_id, license=cfg.license, tags=cfg.tags, collection=cfg.collection,
                       template=cfg.template)
    n_bytes = sum(p.stat().st_size for p in files) + len(card.encode())
    names = [p.relative_to(root).as_posix() for p in files] + [CARD_NAME]
    if left_out:
        log(f"not uploading {len(left_out)} file(s) outside the LeRobot dataset layout: {', '.join(left_out[:8])}"
            + (" ..." if len(left_out) > 8 else ""))
    if cfg.dry_run:
        return PushResult(cfg.repo_id, "", "", cfg.branch or "main", len(names), n_bytes, False, card, names,
                          left_out, dry_run=True)
    _check_online()
    if _token() is None:
        raise UserError("no Hugging Face token found: set HF_TOKEN or run `hf auth login` (a write token)")
    api = _api()
    where = f"{endpoint()}/datasets/{cfg.repo_id}"

    log(f"creating {where} (exists_ok, {'private' if cfg.private else 'public'})")
    _hub_call(f"creating the dataset repo {cfg.repo_id}",
              lambda: api.create_repo(cfg.repo_id, repo_type=REPO_TYPE, private=cfg.private, exist_ok=True),
              "Rerun the same command once the Hub answers")
    if cfg.private:
        info = _hub_call(f"reading {cfg.repo_id}", lambda: api.repo_info(cfg.repo_id, repo_type=REPO_TYPE))
        if not getattr(info, "private", True):
            log(f"warning: {cfg.repo_id} already exists and is PUBLIC; private=true only applies to new repos "
                "(change the visibility in the repo's settings)")
    if cfg.branch:
        log(f"creating branch {cfg.branch!r} from {cfg.revision or 'main'} (if missing)")
        _hub_call(f"creating branch {cfg.branch!r} of {cfg.repo_id}",
                  lambda: api.create_branch(cfg.repo_id, branch=cfg.branch, revision=cfg.revision,
                                            repo_type=REPO_TYPE, exist_ok=True),
                  "Rerun the same command once the Hub answers")

    branch = cfg.branch or "main"
    ops: list = [CommitOperationAdd(path_in_repo=p.relative_to(root).as_posix(), path_or_fileobj=str(p))
                 for p in files]
    ops.append(CommitOperationAdd(path_in_repo=CARD_NAME, path_or_fileobj=card.encode()))
    if cfg.delete_stale:
        remote = _hub_call(f"listing the files of {cfg.repo_id}@{branch}",
                           lambda: api.list_repo_files(cfg.repo_id, repo_type=REPO_TYPE, revision=branch))
        owned = DATASET_DIRS + (("videos",) if cfg.push_videos else ())
        stale = stale_files(remote, {op.path_in_repo for op in ops}, owned)
        if stale:
            log(f"deleting {len(stale)} stale file(s) the local dataset no longer has: {', '.join(stale[:5])}"
                + (" ..." if len(stale) > 5 else ""))
            ops += [CommitOperationDelete(path_in_repo=f) for f in stale]
    message = cfg.message or (f"Upload dataset {cfg.repo_id} ({summary.total_episodes} episodes, "
                              f"{summary.total_frames} frames)")
    log(f"committing {len(ops)} files ({n_bytes / 1e6:.2f} MB, data + {CARD_NAME}) to {branch!r} in one commit; "
        "unchanged files are skipped")
    commit = _hub_call(
        f"uploading {cfg.repo_id} (the commit of {len(ops)} files to branch {branch!r})",
        lambda: api.create_commit(cfg.repo_id, operations=ops, commit_message=message, repo_type=REPO_TYPE,
                                  revision=cfg.branch),
        "Nothing was committed (a commit is all-or-nothing), the repo is as it was. Rerun the same command "
        "to resume: files already on the Hub are skipped",
    )

    tagged = False
    if cfg.tag_version:
        from huggingface_hub.errors import RevisionNotFoundError

        hint = (f"The data and card are committed ({commit.oid[:12]}) but LeRobotDataset('{cfg.repo_id}') needs the "
                f"{CODEBASE_VERSION} tag. Rerun the same command: unchanged files are skipped and the tag is made")

        def retag() -> None:
            with contextlib.suppress(RevisionNotFoundError):
                api.delete_tag(cfg.repo_id, tag=CODEBASE_VERSION, repo_type=REPO_TYPE)
            api.create_tag(cfg.repo_id, tag=CODEBASE_VERSION, revision=commit.oid, repo_type=REPO_TYPE)

        log(f"tagging {commit.oid[:12]} as {CODEBASE_VERSION}")
        _hub_call(f"tagging {cfg.repo_id} as {CODEBASE_VERSION}", retag, hint)
        tagged = True
    return PushResult(cfg.repo_id, commit.oid, commit.commit_url, branch, len(ops), n_bytes, tagged, card, names,
                      left_out)


# --------------------------------------------------------------------------- pull


def _is_pulled(root: Path) -> bool:
    """Whether `root` was written by snapshot_download (it leaves .cache/huggingface/ there)."""
    return (root / ".cache" / "huggingface").is_dir()


def pull_dataset(cfg: PullConfig, log: Callable[[str], None] = logger.info) -> PullResult:
    """Download a dataset revision (resumable), then check it opens with LeRobotDataset."""
    from huggingface_hub import snapshot_download

    _check_repo_id(cfg.repo_id)
    root = Path(cfg.root) if cfg.root is not None else default_root(cfg.repo_id)
    if cfg.force and (root / "meta" / "info.json").exists() and not _is_pulled(root):
        from val_lerobot.datasets.remove import check_removable

        # force replaces the dataset's files (never other files): still never in ~, /, or the working directory
        check_removable(root, ("meta/info.json",), "force=true")
    _check_online()
    if (root / "meta" / "info.json").exists() and not _is_pulled(root) and not cfg.force:
        raise UserError(f"{root} already holds a local dataset that was not pulled from the Hub; pulling would "
                        "overwrite its files. Give another root=..., or force=true to replace them with the Hub's")
    revision = resolve_revision(cfg.repo_id, cfg.revision)
    log(f"downloading {cfg.repo_id}@{revision} from {endpoint()} into {root}")
    root.mkdir(parents=True, exist_ok=True)
    _hub_call(
        f"downloading {cfg.repo_id}@{revision}",
        lambda: snapshot_download(cfg.repo_id, repo_type=REPO_TYPE, revision=revision, local_dir=root),
        f"Files finished so far are kept in {root} and a partly downloaded file resumes where it stopped: "
        "rerun the same command to finish",
    )
    # Files of an earlier pull that this revision does not have would be read by LeRobot
    # (it loads every data/*/*.parquet): remove them.
    info = _hub_call(f"reading {cfg.repo_id}@{revision}",
                     lambda: _api().repo_info(cfg.repo_id, repo_type=REPO_TYPE, revision=revision))
    local = [p.relative_to(root).as_posix() for p in dataset_files(root)]
    stale = [f for f in stale_files(local, {s.rfilename for s in info.siblings or []}, DATASET_DIRS + ("videos",))
             if is_layout_file(f)]  # only the layout's own files: a user's notes in meta/ stay
    for rel in stale:
        (root / rel).unlink()
    if stale:
        log(f"removed {len(stale)} file(s) of an earlier download that {revision} does not have")
    files = dataset_files(root)
    summary = summarize_dataset(root, cfg.repo_id)
    if cfg.verify:
        verify_opens(cfg.repo_id, root, revision, summary)
        log(f"verified: LeRobotDataset('{cfg.repo_id}', root='{root}') opens, "
            f"{summary.total_episodes} episodes, {summary.total_frames} frames")
    return PullResult(cfg.repo_id, revision, root, len(files), sum(p.stat().st_size for p in files), summary)


def verify_opens(repo_id: str, root: Path, revision: str | None, summary: DatasetSummary) -> None:
    """Open `root` with LeRobotDataset and read its first and last frame; UserError if it cannot."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    has_video = any(f.dtype == "video" for f in summary.features)
    try:
        # Note: torchcodec (LeRobot's default video backend) does not load here; pyav does.
        ds = LeRobotDataset(repo_id, root=root, revision=revision, video_backend="pyav" if has_video else None)
        n = len(ds)
        if n != summary.total_frames or ds.num_episodes != summary.total_episodes:
            raise UserError(f"{root} opens but has {n} frames / {ds.num_episodes} episodes where meta/info.json "
                            f"says {summary.total_frames} / {summary.total_episodes}")
        if n:
            ds[0], ds[n - 1]
    except UserError:
        raise
    except Exception as e:
        raise UserError(f"{root} was downloaded but does not open with LeRobotDataset: "
                        f"{type(e).__name__}: {e}") from e


# --------------------------------------------------------------------------- info


@contextlib.contextmanager
def _remote_meta(repo_id: str, revision: str | None) -> Iterator[tuple[Path, str, int]]:
    """Download only meta/ of a remote dataset into a temporary folder."""
    from huggingface_hub import snapshot_download

    _check_online()
    rev = resolve_revision(repo_id, revision)
    tmp = Path(tempfile.mkdtemp(prefix="val_dataset_info_"))
    try:
        _hub_call(f"downloading meta/ of {repo_id}@{rev}",
                  lambda: snapshot_download(repo_id, repo_type=REPO_TYPE, revision=rev, local_dir=tmp,
                                            allow_patterns="meta/*"))
        info = _hub_call(f"reading {repo_id}@{rev}",
                         lambda: _api().repo_info(repo_id, repo_type=REPO_TYPE, revision=rev, files_metadata=True))
        size = sum((s.size or 0) for s in (info.siblings or []) if s.rfilename != CARD_NAME)
        yield tmp, rev, size
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def dataset_info(cfg: InfoConfig) -> tuple[DatasetSummary, str]:
    """Summary of a local or remote dataset, and a line saying which copy was read."""
    if cfg.root is not None:
        return _summarize_local(cfg.root, cfg.repo_id), f"local dataset {cfg.root}"
    if not cfg.repo_id:
        raise UserError("give repo_id=namespace/name (a Hub or cached dataset) or root=PATH (a local folder)")
    _check_repo_id(cfg.repo_id)
    local = default_root(cfg.repo_id)
    if not cfg.remote and cfg.revision is None and (local / "meta" / "info.json").is_file():
        return _summarize_local(local, cfg.repo_id), f"local copy {local} (remote=true reads the Hub's)"
    with _remote_meta(cfg.repo_id, cfg.revision) as (tmp, rev, size):
        summary = summarize_dataset(tmp, cfg.repo_id)
        summary.files_bytes = size
        return summary, f"{endpoint()}/datasets/{cfg.repo_id} at {rev} (meta/ only)"


def card_text(cfg: CardConfig) -> str:
    """Render the card of a local dataset without pushing it."""
    if cfg.root is None and cfg.repo_id is None:
        raise UserError("give root=PATH (a local dataset) or repo_id=namespace/name (one in the LeRobot cache)")
    root = Path(cfg.root) if cfg.root is not None else default_root(cfg.repo_id or "")
    repo_id = cfg.repo_id or f"{root.parent.name}/{root.name}"
    summary = _summarize_local(root, repo_id)
    return render_card(summary, repo_id, license=cfg.license, tags=cfg.tags, collection=cfg.collection,
                       template=cfg.template)
