"""A run directory: where each phase puts its artifacts, and which phases are already done.

  <run_dir>/config.yaml          the fully resolved recipe
  <run_dir>/run.log              the log of every invocation
  <run_dir>/<phase>/DONE.json    written last by a phase: its summary; a rerun skips the phase
  <run_dir>/<phase>/...          the phase's artifacts (model/, checkpoint/, metrics.jsonl, ...)
  <run_dir>/report/              metrics JSON, plots, grids, summary.md
  <run_dir>/.lock                held by the val-train working in it (its pid inside)
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from val_lerobot.options import to_dict
from val_lerobot.errors import UserError
from val_lerobot.recipes.config import PHASES, RecipeConfig

log = logging.getLogger(__name__)


@dataclass
class Run:
    """The run directory of a recipe and its phase bookkeeping."""

    cfg: RecipeConfig
    device: Any = "cpu"
    """The torch device the models, replay buffers and batches live on: cfg.device resolved
    (policies/common/device.py: resolve_device), once, before the run dir is written."""

    @property
    def dir(self) -> Path:
        assert self.cfg.run_dir is not None
        return Path(self.cfg.run_dir)

    def phase_dir(self, phase: str) -> Path:
        d = self.dir / phase
        d.mkdir(parents=True, exist_ok=True)
        return d

    def done(self, phase: str) -> dict[str, Any] | None:
        """The summary a finished phase left, or None if it has not finished."""
        path = self.dir / phase / "DONE.json"
        if not path.is_file():
            return None
        try:
            done = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError, OSError) as e:
            done = e
        if not isinstance(done, dict):  # damaged (written atomically, so not by a kill): the phase runs again
            log.warning("%s is damaged (%s); the %s phase runs again from its last checkpoint", path,
                        done if isinstance(done, Exception) else type(done).__name__, phase)
            return None
        return done

    def mark_done(self, phase: str, summary: dict[str, Any]) -> None:
        path = self.phase_dir(phase) / "DONE.json"
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(summary, indent=2, default=str))
        os.replace(tmp, path)

    def lock(self) -> None:
        """Hold <run_dir>/.lock while this process lives, or stop: a second val-train in the same run
        dir would interleave its checkpoints and episodes with the first's. The kernel releases the
        lock when the process ends, however it ends (a SIGKILLed run can be rerun at once)."""
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock
            return
        f = open(self.dir / LOCK_FILE, "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if not isinstance(e, BlockingIOError):  # e.g. a filesystem without flock
                log.warning("%s: could not lock the run dir (%s); nothing stops a second val-train in it", self.dir, e)
                f.close()
                return
            f.seek(0)
            holder = f.read().strip() or "unknown"
            f.close()
            raise UserError(f"{self.dir} is in use by another val-train (pid {holder}): wait for it to end or "
                            "stop it, or give another run_dir=") from None
        f.seek(0)
        f.truncate()
        f.write(f"{os.getpid()}\n")
        f.flush()
        self._lock_file = f  # kept open: closing it would release the lock

    def close(self) -> None:
        """The end of a run: stop writing run.log and release the run dir (a process's end does both too)."""
        handler = getattr(self, "_log_handler", None)
        if handler is not None:
            logging.getLogger("val_lerobot").removeHandler(handler)
            handler.close()
            self._log_handler = None
        f = getattr(self, "_lock_file", None)
        if f is not None:
            f.close()
            self._lock_file = None

    def prepare(self) -> None:
        """Create the run dir, refuse one in use or made by a different recipe, write the resolved config.
        From here until close(), val_lerobot's log also goes to <run_dir>/run.log."""
        self.dir.mkdir(parents=True, exist_ok=True)
        self.lock()
        # Attached first, so that what prepare itself logs (a continued run, a changed thread count) is in run.log.
        self._log_handler = logging.FileHandler(self.dir / "run.log")
        self._log_handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        logging.getLogger("val_lerobot").addHandler(self._log_handler)
        try:
            self._check_config()
        except BaseException:
            self.close()
            raise

    def _check_config(self) -> None:
        """Compare the resolved config with the run's config.yaml: refuse a different run, continue a longer
        one (_extend), and (re)write config.yaml."""
        resolved = to_dict(self.cfg)
        path = self.dir / "config.yaml"
        try:
            previous = yaml.safe_load(path.read_text()) if path.is_file() else None
        except (yaml.YAMLError, UnicodeDecodeError) as e:
            raise UserError(f"{path} is damaged ({' '.join(str(e).split())[:160]}); restore it, or delete it to go "
                            "on with this command's configuration") from None
        if previous is not None and not isinstance(previous, dict):
            raise UserError(f"{path} is damaged (it holds {type(previous).__name__}, not a configuration); restore "
                            "it, or delete it to go on with this command's configuration")
        added: set[str] = set()
        runtime: set[str] = set()
        unused: set[str] = set()
        if previous is not None and previous != resolved:
            changed = _diff(previous, resolved)
            # Keys this version has and the run's config.yaml lacks, left at their defaults, are
            # settings added to val_lerobot since the run started: the run goes on unchanged.
            defaults = to_dict(RecipeConfig())
            added = {k for k in changed if _at(previous, k) is _ABSENT and _at(resolved, k) == _at(defaults, k)}
            # How to run, not what: a resumed run may take another thread count or metrics backend.
            runtime = {k for k in changed if k.split(".")[0] in RUNTIME_KEYS}
            # How a model would be trained, in a phase that was given one: unused (e.g. a default that changed).
            unused = {k for k in changed if _unused_training_key(previous, resolved, k)}
            extended = {k for k in changed if k in EXTENDABLE and _raised(_at(previous, k), _at(resolved, k))}
            refused = sorted(changed - added - runtime - unused - extended)
            changed = [k + (" (new since this run)" if _at(previous, k) is _ABSENT else "") for k in refused]
            if changed:
                shorter = [k for k in changed if k in EXTENDABLE]
                as_was = _as_overrides(previous, resolved, refused)
                raise UserError(
                    f"{self.dir} holds a run with a different configuration ({', '.join(changed[:6])}"
                    f"{' ...' if len(changed) > 6 else ''} differ); give another run_dir= or delete it"
                    + (f" ({', '.join(shorter)} may be raised to continue the run, never lowered)" if shorter else "")
                    + (f", or give {' '.join(as_was)} to go on with the run as it was" if as_was else "")
                )
            if extended:
                self._extend(previous, resolved, extended)
        if previous != resolved:
            tmp = path.with_suffix(".tmp")
            tmp.write_text(yaml.safe_dump(resolved, sort_keys=False))
            os.replace(tmp, path)
        if added:  # the only record that this run's config.yaml was rewritten
            log.info("%s: settings added since this run started, at their defaults: %s", path, ", ".join(sorted(added)))
        for k in sorted(runtime):
            was, now = (v if v is not _ABSENT else "(unset)" for v in (_at(previous, k), _at(resolved, k)))
            log.info("%s: %s was %s, now %s (%s)", path, k, was, now, RUNTIME_KEYS[k.split(".")[0]])
        for k in sorted(unused):
            log.info("%s: %s was %s, now %s (unused: the %s phase took a given model)", path, k, _at(previous, k),
                     _at(resolved, k), k.split(".")[0])

    def _extend(self, previous: dict, resolved: dict, extended: set[str]) -> None:
        """Continue a run whose training phases were asked for more steps than it ran (e.g. offline.steps
        5000 -> 6500). The earliest such phase resumes from its last checkpoint: a finished one loses its
        DONE.json, so the rerun trains on to the new count and ends with the weights of a run given that
        count from the start. Every later phase was made from the shorter training: its folder moves to
        <run_dir>/superseded/<time>/, kept, not deleted, and it runs again. Safe to kill at any moment:
        the rerun of the same command finds what is left to do."""
        first = min((EXTENDABLE[k] for k in extended), key=PHASES.index)
        steps = ", ".join(f"{k} {_at(previous, k)} -> {_at(resolved, k)}" for k in sorted(extended))
        done = self.done(first)
        if done is not None and done.get("trained") is False:  # a given model (`<phase>.path=`): nothing trained here
            log.info("%s: %s, but the %s phase took a given model; nothing to continue", self.dir, steps, first)
            return
        if done is not None:
            from val_lerobot.recipes.checkpoint import find_checkpoint  # here: it imports torch

            if find_checkpoint(self.dir / first / "checkpoint") is None:
                raise UserError(f"{self.dir}: {steps} asks the finished {first} phase to train on, but "
                                f"{self.dir / first / 'checkpoint'} holds no checkpoint to continue from; "
                                "give another run_dir=")
        later = [p for p in PHASES[PHASES.index(first) + 1:] if (self.dir / p).is_dir()]
        if later:
            aside = self.dir / "superseded" / time.strftime("%Y%m%dT%H%M%S", time.gmtime())
            aside.mkdir(parents=True, exist_ok=True)
            for p in later:
                os.replace(self.dir / p, aside / p)
            log.warning("%s: %s; the %s phase(s) came from the shorter run and will run again (the old "
                        "ones are in %s)", self.dir, steps, ", ".join(later), aside)
        if done is not None:
            (self.dir / first / "DONE.json").unlink()
            log.info("%s: %s; the %s phase continues from its last checkpoint", self.dir, steps, first)


LOCK_FILE = ".lock"
"""Held (flock) by the process working in a run dir."""

RUNTIME_KEYS = {
    "threads": "how the run runs; threads may change the last bits of floats",
    "device": "how the run runs; checkpoints hold CPU tensors, so a run goes on on another device (a GPU's "
              "kernels round differently from the CPU's)",
    "tracking": "where metrics go",
    "run_dir": "the run dir was copied or moved; the model paths its finished phases recorded still name where "
               "they were made, so keep that folder",
}
"""Top-level config keys a rerun of a run may change (how it runs, not what it computes), with the note
logged when one does."""

EXTENDABLE = {"represent.steps": "represent", "afford.steps": "afford", "offline.steps": "offline"}
"""Training lengths a rerun may raise to continue a run (Run._extend), and the phase each belongs to.
online.env_steps is not one: the replay buffer's capacity and the learning curve's forced last point follow
from it, so a longer practice is a new run (offline.path= to start it from this run's offline policy)."""


def _as_overrides(previous: dict, resolved: dict, changed: list[str]) -> list[str]:
    """`key=value` options that restore the run's values of the changed keys, when each is a key this
    version knows with a number or a true/false (e.g. a default changed since the run started); []
    otherwise (paths and names: the run's old value may be the mistake)."""
    out = []
    for k in changed:
        v = _at(previous, k)
        if _at(resolved, k) is _ABSENT or not isinstance(v, (bool, int, float)):
            return []
        out.append(f"{k}={str(v).lower() if isinstance(v, bool) else v}")
    return out


TRAINING_KEYS = ("steps", "batch_size", "lr", "bf16")
"""Settings of the represent and afford phases that only say how to train their model: unused when the
phase is given one (`<phase>.path=`, the same in the run and the rerun)."""


def _unused_training_key(previous: dict, resolved: dict, key: str) -> bool:
    phase, _, name = key.partition(".")
    if phase not in ("represent", "afford") or name not in TRAINING_KEYS:
        return False
    given = _at(previous, f"{phase}.path")
    return given not in (None, _ABSENT) and given == _at(resolved, f"{phase}.path")


def _raised(before: Any, after: Any) -> bool:
    return isinstance(before, int) and isinstance(after, int) and after > before


_ABSENT = object()
"""A key one of two configs does not have (unlike a key whose value is None)."""


def _diff(a: Any, b: Any, prefix: str = "") -> set[str]:
    """Dotted keys whose values differ, keys present on one side only included."""
    if isinstance(a, dict) and isinstance(b, dict):
        out: set[str] = set()
        for k in set(a) | set(b):
            out |= _diff(a.get(k, _ABSENT), b.get(k, _ABSENT), f"{prefix}{k}.")
        return out
    return set() if a == b else {prefix.rstrip(".")}


def _at(config: dict, dotted: str) -> Any:
    for k in dotted.split("."):
        if not isinstance(config, dict) or k not in config:
            return _ABSENT
        config = config[k]
    return config
