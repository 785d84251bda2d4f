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
from concurrent.futures import ProcessPoolExecutor

__all__ = ["process_pool", "default_workers", "can_spawn"]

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
