"""Where and how the CAE runs, apart from what it computes.

- :func:`pick_device`: the torch device.
- :func:`cpu_has_fast_bf16`, :func:`resolve_precision`: whether the CPU computes in bfloat16
  natively, and what a precision of :data:`~devdraw.viewpoint.learning.settings.PRECISIONS` means
  on a device.
- :func:`tune_allocator`: glibc's malloc kept from returning every large tensor to the kernel.
- The training loop's helpers: a background thread that prepares the next batches (``_Prefetcher``,
  ``_Synchronous`` its reference path) and Ctrl-C deferred to the end of an update
  (``_DeferredInterrupt``).
"""

from __future__ import annotations

import os
import queue
import signal
import sys
import threading
from collections.abc import Callable
from typing import Any

import torch

from devdraw.errors import ConfigError
from devdraw.machine import cpu_flags
from devdraw.viewpoint.learning.settings import PRECISIONS

__all__ = ["pick_device", "cpu_has_fast_bf16", "resolve_precision", "tune_allocator"]


def pick_device(device: str) -> torch.device:
    """``"cpu"`` or ``"cuda"`` (raises :class:`~devdraw.ConfigError` when CUDA is not available)."""
    if device == "cpu":
        return torch.device("cpu")
    if device == "cuda":
        if not torch.cuda.is_available():
            raise ConfigError("device 'cuda' was asked for but torch sees no CUDA device")
        return torch.device("cuda")
    raise ConfigError(f"device must be 'cpu' or 'cuda', got {device!r}")


_FAST_BF16_FLAGS = ("amx_bf16", "amx_tile", "avx512_bf16")


def cpu_has_fast_bf16() -> bool:
    """True where the CPU computes in bfloat16 natively: AMX (``amx_bf16``/``amx_tile``) or
    AVX-512-BF16 (``avx512_bf16``). Asks torch's cpuinfo-based queries
    (``torch.cpu._is_amx_tile_supported``, ``torch.cpu._is_avx512_bf16_supported``; private, so
    guarded) and falls back to the flags of ``/proc/cpuinfo``. Not
    ``torch.ops.mkldnn._is_mkldnn_bf16_supported``: that is true on every AVX-512 CPU (it checks
    avx512bw/vl/dq only), also on those that emulate bfloat16 — where bf16 autocast halves the
    CAE's rate instead of doubling it."""
    try:
        return bool(torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported())
    except (AttributeError, RuntimeError):
        return bool(cpu_flags() & set(_FAST_BF16_FLAGS))


def resolve_precision(precision: str, device: torch.device) -> str:
    """``"float32"`` or ``"bfloat16"``: what ``precision`` (one of :data:`PRECISIONS`) means on
    ``device``. ``"auto"``: bfloat16 on a CPU with :func:`cpu_has_fast_bf16` and on a CUDA device
    that supports it (``torch.cuda.is_bf16_supported``), float32 elsewhere (no float16 autocast:
    it would need loss scaling). An explicit ``"bfloat16"`` is honoured on any CPU (slow where
    emulated); on a CUDA device without bfloat16 it raises :class:`~devdraw.ConfigError`."""
    if precision not in PRECISIONS:
        raise ConfigError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    if device.type == "cuda":
        bf16 = bool(torch.cuda.is_bf16_supported())
        if precision == "bfloat16" and not bf16:
            raise ConfigError("precision 'bfloat16' was asked for but this CUDA device does not support it")
    else:
        bf16 = cpu_has_fast_bf16()
    if precision == "auto":
        return "bfloat16" if bf16 else "float32"
    return precision


_DTYPES = {"float32": None, "bfloat16": torch.bfloat16}


_ALLOCATOR_TUNED = False
_PREFETCH_DEPTH = 2  # batches the worker may have ready ahead of the one training


def tune_allocator() -> bool:
    """Makes glibc's malloc keep freed memory for reuse instead of returning it to the kernel:
    ``mallopt(M_MMAP_MAX, 0)`` (no block of its own mapping, which glibc uses for every block of
    32 MiB or more — one CAE batch of 200 float32 images is 46 MB) and ``M_TRIM_THRESHOLD`` 1 GiB.
    Without it every large tensor of every update is mapped afresh and zero-filled page by page
    (about 230,000 page faults per 3 updates of 200 images); with it the CAE (and plain torch in
    the same process) trains 20–25 % faster on a 2-core CPU (bench/cae_vs_torch.py). Process-wide
    and once; glibc only (elsewhere, or with ``DEVDRAW_MALLOC_TUNING=0`` in the environment, it
    does nothing). Returns whether the setting is in force."""
    global _ALLOCATOR_TUNED
    if _ALLOCATOR_TUNED:
        return True
    if os.environ.get("DEVDRAW_MALLOC_TUNING", "1") == "0" or not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        libc.gnu_get_libc_version  # noqa: B018  # glibc, not musl
        m_trim_threshold, m_mmap_max = -1, -4
        _ALLOCATOR_TUNED = bool(libc.mallopt(m_trim_threshold, 1 << 30)) and bool(libc.mallopt(m_mmap_max, 0))
    except (OSError, AttributeError):
        return False
    return _ALLOCATOR_TUNED


class _DeferredInterrupt:
    """Ctrl-C while a CAE update runs: the handler only notes it, and :meth:`raise_pending`
    raises the KeyboardInterrupt between updates, so no update is left half applied and the
    history, the sampler state and the update count always agree. Installed only on the main
    thread (Python runs signal handlers nowhere else) and only over Python's own handlers (not
    over SIG_IGN, or one set outside Python); :meth:`restore` puts the old handler back."""

    _UNSET = object()

    def __init__(self) -> None:
        self._pending = False
        self._previous: Any = self._UNSET
        if threading.current_thread() is threading.main_thread():
            current = signal.getsignal(signal.SIGINT)
            if callable(current) or current is signal.SIG_DFL:
                self._previous = signal.signal(signal.SIGINT, self._note)

    def _note(self, signum: int, frame: Any) -> None:
        self._pending = True

    def raise_pending(self) -> None:
        if self._pending:
            self._pending = False
            raise KeyboardInterrupt

    def restore(self) -> None:
        if self._previous is not self._UNSET:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = self._UNSET


class _Prefetcher:
    """Makes up to ``n`` items with ``make()`` in a background thread, at most ``depth`` ahead of
    :meth:`get`. An exception in ``make`` is raised by the :meth:`get` that would have returned
    its item; :meth:`close` stops the thread (within one ``make``) and never blocks for long."""

    def __init__(self, make: Callable[[], Any], n: int, depth: int = 2) -> None:
        self._q: queue.Queue[tuple[bool, Any]] = queue.Queue(maxsize=max(1, int(depth)))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(make, int(n)), daemon=True, name="devdraw-cae-batches")
        self._thread.start()

    def _put(self, item: tuple[bool, Any]) -> bool:
        while not self._stop.is_set():
            try:
                self._q.put(item, timeout=0.05)
                return True
            except queue.Full:
                continue
        return False

    def _run(self, make: Callable[[], Any], n: int) -> None:
        try:
            for _ in range(n):
                if self._stop.is_set() or not self._put((True, make())):
                    return
        except BaseException as e:  # handed to the consumer, raised there
            self._put((False, e))

    def get(self) -> Any:
        while True:
            try:
                ok, item = self._q.get(timeout=0.1)
            except queue.Empty:
                if not self._thread.is_alive() and self._q.empty():
                    raise RuntimeError("the CAE's batch worker stopped without a batch") from None
                continue
            if not ok:
                raise item
            return item

    def close(self) -> None:
        self._stop.set()
        while True:  # unblock a worker waiting on a full queue
            try:
                self._q.get_nowait()
            except queue.Empty:
                break
        self._thread.join(timeout=10.0)


class _Synchronous:
    """:class:`_Prefetcher`'s interface, each item made when asked for (the reference path)."""

    def __init__(self, make: Callable[[], Any]) -> None:
        self._make = make

    def get(self) -> Any:
        return self._make()

    def close(self) -> None:
        pass
