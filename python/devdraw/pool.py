"""Process pools that leave nothing behind.

Workers are spawned (a forked child could inherit locks held by the parent's Rust and torch
thread pools) and, on Linux, ask the kernel to kill them when the parent dies: a ``kill -9`` of
``devdraw drawing`` or ``devdraw dataset`` takes its workers with it instead of orphaning them.
:func:`default_workers` is every parallel command's default: the cores this process may use.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

__all__ = ["process_pool", "default_workers", "can_spawn", "run_calls"]

_PR_SET_PDEATHSIG = 1


def default_workers() -> int:
    """The cores this process may run on (its affinity mask; at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _die_with_parent(parent: int) -> None:
    """Worker initializer: SIGKILL this worker when its parent dies (Linux), and exit at once if
    the parent is already gone."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:
        os._exit(1)


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes that die with this one. Use it (submit, map) from
    the main thread: workers start on demand in the submitting thread, and the kernel ties a
    worker's death signal to the thread that started it."""
    return ProcessPoolExecutor(
        max_workers=int(workers),
        mp_context=mp.get_context("spawn"),
        initializer=_die_with_parent,
        initargs=(os.getpid(),),
    )


def can_spawn() -> bool:
    """Whether spawned workers can start: they re-import ``__main__`` from its file, which a
    script read from stdin does not have."""
    import __main__

    path = getattr(__main__, "__file__", None)
    return path is None or os.path.exists(path)


def run_calls(fn: Callable[..., Any], calls: Sequence[tuple[Any, ...]], processes: int) -> Iterator[tuple[int, Any]]:
    """``fn(*call)`` for every call, in at most ``processes`` spawned workers (:func:`process_pool`;
    in this process when that is 1, when there is one call, or when workers cannot spawn,
    :func:`can_spawn`); yields (index, value) as each call finishes, in the order they finish. The
    first exception propagates and the calls not yet started are cancelled. ``fn`` and the
    calls' arguments must be picklable (``fn`` a module-level function)."""
    n = min(int(processes), len(calls))
    if n <= 1 or not can_spawn():
        for i, args in enumerate(calls):
            yield i, fn(*args)
        return
    with process_pool(n) as pool:
        futures: dict[Future[Any], int] = {pool.submit(fn, *args): i for i, args in enumerate(calls)}
        try:
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=lambda f: futures[f]):
                    yield futures[fut], fut.result()
        finally:
            for fut in futures:
                fut.cancel()
