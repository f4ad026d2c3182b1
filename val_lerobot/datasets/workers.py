"""Worker processes that each own one env and run episodes; results come back in submission order.

Each worker calls `init(*init_args)` once (build the env and its renderer) and then
`run(state, task)` per task. The parent submits tasks, receives results strictly in the order it
submitted them (whatever order workers finish in), and stays in control of shutdown:

- workers ignore SIGINT, so Ctrl-C reaches only the parent, which then kills them;
- a watchdog thread in each worker ends it within WATCH_S of the parent's death, so a
  SIGKILLed parent leaves no orphans running (the forkserver then exits by itself);
- a worker that dies or raises turns into an exception in the parent, not a hang.
"""

from __future__ import annotations

import collections
import ctypes
import multiprocessing as mp
import os
import queue
import signal
import threading
import time
import traceback
from typing import Any, Callable

from val_lerobot.errors import UserError

POLL_S = 0.5
"""How often a waiting parent checks that its workers are still alive."""
WATCH_S = 0.2
"""How often a worker checks that the parent is still alive."""


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent process dies."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def _portable(e: BaseException) -> BaseException:
    """An exception that survives pickling to the parent with its message (and traceback text)."""
    if isinstance(e, UserError):
        return e
    return RuntimeError(f"{type(e).__name__}: {e}\n--- in the worker ---\n{traceback.format_exc()}")


def _watch_parent(parent: int) -> None:
    """Exit as soon as the collecting process is gone (it may have been SIGKILLed)."""
    while process_alive(parent):
        time.sleep(WATCH_S)
    os._exit(1)


def _worker_main(init: Callable, init_args: tuple, run: Callable, tasks: Any, results: Any, parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    _die_with_parent()
    # Our OS parent is the forkserver, and it only exits once every worker has (workers hold its
    # "alive" pipe), so the death signal alone would wait forever: a watchdog thread ends us.
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="watch-parent").start()
    try:
        state, hello = init(*init_args)
    except BaseException as e:  # noqa: BLE001  (reported to the parent, which raises it)
        results.put(("error", None, _portable(e)))
        return
    results.put(("ready", None, hello))
    while True:
        item = tasks.get()
        if item is None:
            return
        ticket, task = item
        try:
            results.put(("done", ticket, run(state, task)))
        except BaseException as e:  # noqa: BLE001
            results.put(("error", ticket, _portable(e)))


def forkserver_context(preload: list[str]) -> Any:
    """The forkserver multiprocessing context, its server asked to import `preload` once, so that each
    worker forks with those modules loaded instead of importing them itself (plain fork is unsafe once
    the parent has torch threads; spawn would re-import everything in every worker).

    A process has one forkserver, and it keeps the preload of the pool that started it: a later pool's
    workers import what that server lacks themselves (correct, only slower to start)."""
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(preload)
    return ctx


class EpisodeWorkers:
    """A fixed set of worker processes; `submit(task)` and `next_result()` in submission order."""

    def __init__(self, n: int, init: Callable, init_args: tuple, run: Callable, context: Any = None):
        self.ctx = context or mp.get_context("forkserver")
        self.tasks = self.ctx.Queue()
        self.results = self.ctx.Queue()
        self.procs = [
            self.ctx.Process(
                target=_worker_main,
                args=(init, init_args, run, self.tasks, self.results, os.getpid()),
                daemon=True,
                name=f"val-collect-worker-{i}",
            )
            for i in range(n)
        ]
        self._ticket = 0
        self._next = 0
        self._done: dict[int, Any] = {}
        self._hellos: collections.deque = collections.deque()
        self.outstanding: collections.deque = collections.deque()
        """Tasks submitted and not yet returned by next_result, in order."""
        for p in self.procs:
            p.start()

    def _receive(self, timeout: float = POLL_S) -> None:
        try:
            kind, ticket, payload = self.results.get(timeout=max(timeout, 0.0))
        except queue.Empty:
            dead = [p for p in self.procs if p.exitcode is not None]
            if dead:
                raise UserError(
                    f"collection worker {dead[0].name} (pid {dead[0].pid}) died with exit code {dead[0].exitcode}"
                ) from None
            return
        if kind == "error":
            raise payload
        if kind == "ready":
            self._hellos.append(payload)
        else:
            self._done[ticket] = payload

    def wait_ready(self) -> Any:
        """Block until one worker has initialised; returns what its `init` said (its hello)."""
        while not self._hellos:
            self._receive()
        return self._hellos.popleft()

    def submit(self, task: Any) -> None:
        self.tasks.put((self._ticket, task))
        self.outstanding.append(task)
        self._ticket += 1

    def ready(self) -> bool:
        """Whether next_result() would return without waiting."""
        while True:
            try:
                kind, ticket, payload = self.results.get_nowait()
            except queue.Empty:
                break
            if kind == "error":
                raise payload
            if kind == "ready":
                self._hellos.append(payload)
            else:
                self._done[ticket] = payload
        return self._next in self._done

    def next_result(self, timeout: float | None = None) -> tuple[Any, Any] | None:
        """(task, result) of the oldest outstanding task, waiting for it if needed.

        With a timeout (seconds), None when it is not done by then.
        """
        if not self.outstanding:
            raise RuntimeError("next_result() with no task outstanding")
        deadline = None if timeout is None else time.monotonic() + timeout
        while self._next not in self._done:
            if deadline is None:
                self._receive()
            else:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._receive(min(left, POLL_S))
        result = self._done.pop(self._next)
        self._next += 1
        return self.outstanding.popleft(), result

    def close(self) -> None:
        """Stop every worker now (unfinished tasks are dropped)."""
        for p in self.procs:
            if p.is_alive():
                p.kill()
        for p in self.procs:
            p.join(timeout=5)
        for q in (self.tasks, self.results):
            q.cancel_join_thread()
            q.close()

    def __enter__(self) -> "EpisodeWorkers":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
