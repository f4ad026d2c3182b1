"""`val-dataset push | pull | info | card`: share LeRobot datasets on the Hugging Face Hub.

    val-dataset push repo_id=you/val_play root=data/val_play [branch=dev] [private=true]
    val-dataset pull repo_id=you/val_play [revision=v3.0] [root=PATH]
    val-dataset info repo_id=you/val_play | root=PATH  [remote=true] [json=true]
    val-dataset card root=PATH [repo_id=you/val_play] [output=README.md]

`val-dataset <command> --help` lists each command's options. The Hub address is HF_ENDPOINT
(default https://huggingface.co); the token comes from HF_TOKEN or `hf auth login`.
"""

from __future__ import annotations

import json
import logging
import sys
from pathlib import Path

from val_lerobot.options import EXIT_USAGE, run_cli
from val_lerobot.datasets import hub

COMMANDS = {
    "push": (hub.PushConfig, "Push a local dataset and its card to the Hub (one commit), then tag v3.0."),
    "pull": (hub.PullConfig, "Download a dataset revision (resumable) and check it opens with LeRobotDataset."),
    "info": (hub.InfoConfig, "Summarize a local or remote dataset: episodes, frames, fps, features, tasks, scenes."),
    "card": (hub.CardConfig, "Render the dataset card of a local dataset (without pushing)."),
}


def _say(line: str) -> None:
    print(line, flush=True)


def _push(cfg: hub.PushConfig) -> int:
    r = hub.push_dataset(cfg, log=_say)
    if r.dry_run:
        for name in r.files:
            _say(f"  {name}")
        _say(f"dry run: would upload {r.n_files} files ({r.n_bytes / 1e6:.2f} MB) to {r.repo_id} branch {r.branch!r}; "
             "nothing was sent")
        return 0
    _say(f"pushed {r.n_files} files ({r.n_bytes / 1e6:.2f} MB) to {r.repo_id} branch {r.branch!r}: {r.commit_url}")
    if r.tagged:
        _say(f"tagged {hub.CODEBASE_VERSION}: LeRobotDataset('{r.repo_id}') loads this commit")
    return 0


def _pull(cfg: hub.PullConfig) -> int:
    r = hub.pull_dataset(cfg, log=_say)
    _say(f"pulled {r.repo_id}@{r.revision}: {r.n_files} files ({r.n_bytes / 1e6:.2f} MB) in {r.root}")
    return 0


def _info(cfg: hub.InfoConfig) -> int:
    summary, source = hub.dataset_info(cfg)
    if cfg.json:
        _say(json.dumps({"source": source, **summary.as_dict()}, indent=2))
    else:
        _say(f"source       {source}")
        _say(summary.text())
    return 0


def _card(cfg: hub.CardConfig) -> int:
    text = hub.card_text(cfg)
    if cfg.output is None:
        sys.stdout.write(text)
        return 0
    out = Path(cfg.output)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(out)
    _say(f"wrote {out}")
    return 0


RUNNERS = {"push": _push, "pull": _pull, "info": _info, "card": _card}


def usage() -> str:
    lines = ["usage: val-dataset {push,pull,info,card} [key=value ...]", ""]
    lines += [f"  {name:5s} {doc}" for name, (_, doc) in COMMANDS.items()]
    lines += ["", "`val-dataset <command> --help` lists the command's options."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0 if argv else EXIT_USAGE
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"val-dataset: error: unknown command {command!r}; expected one of {', '.join(COMMANDS)}",
              file=sys.stderr)
        return EXIT_USAGE
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    cls, doc = COMMANDS[command]
    try:
        return run_cli(cls, RUNNERS[command], rest, prog=f"val-dataset {command}", description=doc)
    except KeyboardInterrupt:
        print(f"val-dataset {command}: interrupted. {INTERRUPTED[command]}", file=sys.stderr)
        return 130


INTERRUPTED = {
    "push": "A commit is all-or-nothing: rerun the same command; files already on the Hub are skipped.",
    "pull": "Finished files are kept and a partial file resumes: rerun the same command to finish.",
    "info": "Nothing was written.",
    "card": "Nothing was written.",
}


if __name__ == "__main__":
    raise SystemExit(main())
