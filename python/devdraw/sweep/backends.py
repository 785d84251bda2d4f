"""Where a sweep's runs execute: :class:`LocalBackend` (a pool of processes on this machine, the
pool ``devdraw drawing`` runs its arms and seeds in) or :class:`RayBackend` (Ray tasks: a local
Ray instance started here, or an existing cluster).

A backend's :meth:`run` takes one picklable top-level function and the argument tuples of the
calls, and yields ``(index, value)`` as each call finishes, in the order they finish. With
``guard`` (the sweep's way) an exception raised by a call comes back as a :class:`Failure` value
and the others go on; without it (``devdraw drawing``'s way) the first exception propagates.

Ray's own mechanisms do Ray's part: each call is a task declaring its CPUs and GPUs
(``num_cpus``, ``num_gpus``), a task whose worker process or node dies is re-run by Ray
(``max_retries``; errors raised by the run itself are not retried, runs being deterministic),
scheduling and queueing are Ray's, and Ray's dashboard runs where the installed Ray has it
(``pip install 'ray[default]'``). A Ray instance the backend started itself is bound to the
loopback interface (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, Ray's switch for single-machine use)
and shut down by :meth:`close`.
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from devdraw.errors import ConfigError
from devdraw.pool import default_workers, run_calls

__all__ = ["Failure", "guarded", "LocalBackend", "RayBackend", "BACKENDS", "make_backend"]

BACKENDS: tuple[str, ...] = ("local", "ray")


@dataclass(frozen=True)
class Failure:
    """A call that raised: ``error`` the exception as one line (``Type: message``), ``detail``
    its traceback."""

    error: str
    detail: str = ""

    def to_dict(self) -> dict[str, str]:
        return {"error": self.error, "detail": self.detail}


def _one_line(e: BaseException) -> str:
    msg = " ".join(str(e).split())
    return f"{type(e).__name__}: {msg}" if msg else type(e).__name__


def guarded(fn: Callable[..., Any], args: tuple[Any, ...]) -> Any:
    """``fn(*args)``, or a :class:`Failure` if it raised an :class:`Exception` (a KeyboardInterrupt
    or SystemExit still propagates)."""
    try:
        return fn(*args)
    except Exception as e:  # the sweep reports any run's error and goes on
        return Failure(_one_line(e), traceback.format_exc())


class LocalBackend:
    """``processes`` spawned worker processes on this machine (default: the usable cores divided
    by the CPUs one run asks for), or this process itself when that is 1."""

    name = "local"

    def __init__(self, processes: int | None = None) -> None:
        if processes is not None and (isinstance(processes, bool) or int(processes) < 1):
            raise ConfigError(f"processes must be >= 1, got {processes!r}")
        self.processes = processes

    def describe(self) -> str:
        if self.processes is None:
            return (
                f"local process pool (as many processes as the usable cores, {default_workers()}, "
                "divided by the CPUs each run asks for)"
            )
        return f"local process pool ({self.processes} processes)"

    def run(
        self,
        fn: Callable[..., Any],
        calls: Sequence[tuple[Any, ...]],
        *,
        cpus: int = 1,
        gpus: float = 0.0,
        retries: int = 0,
        names: Sequence[str] | None = None,
        guard: bool = True,
    ) -> Iterator[tuple[int, Any]]:
        """Runs ``fn(*call)`` for every call; yields (index, value) as they finish. ``cpus`` per
        call sets the default pool size; ``gpus``, ``retries`` and ``names`` are Ray's and are
        ignored here (a call whose worker died fails the sweep's pool: run it again)."""
        del gpus, retries, names
        n = self.processes or max(1, default_workers() // max(1, int(cpus)))
        if guard:
            yield from run_calls(guarded, [(fn, args) for args in calls], n)
        else:
            yield from run_calls(fn, calls, n)

    def close(self) -> None:
        pass


class RayBackend:
    """Ray tasks. With no ``address`` a local Ray instance is started here (``num_cpus``: default
    the usable cores; loopback only) and shut down by :meth:`close`; with one (``"auto"``,
    ``"ray://host:10001"``, ``"host:6379"``) the backend joins that cluster. A Ray already
    initialised in this process is used as it is."""

    name = "ray"

    def __init__(self, address: str | None = None, *, num_cpus: int | None = None) -> None:
        if address is None:
            # Read by ray when it is imported: a local instance then listens on 127.0.0.1 only (in a
            # process that imported ray before, the setting it had then holds).
            os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
        from devdraw.extras import require

        self._ray = require("ray", purpose="devdraw sweep --backend ray")
        ray = self._ray
        self._owned = False
        if not ray.is_initialized():
            kw: dict[str, Any] = {"log_to_driver": False, "configure_logging": False}
            if address is None:
                kw["num_cpus"] = int(num_cpus or default_workers())
            else:
                kw["address"] = address
            try:
                self._context = ray.init(**kw)
            except (ConnectionError, ValueError, RuntimeError) as e:
                raise ConfigError(
                    f"cannot start or reach Ray{'' if address is None else f' at {address}'}: {_one_line(e)}"
                ) from None
            self._owned = True
        else:
            self._context = None
        self.address = address

    def describe(self) -> str:
        ray = self._ray
        where = "local Ray instance" if self.address is None else f"Ray cluster at {self.address}"
        try:
            cpus = ray.cluster_resources().get("CPU", 0)
            where += f" ({cpus:g} CPUs"
            gpus = ray.cluster_resources().get("GPU", 0)
            where += f", {gpus:g} GPUs)" if gpus else ")"
        except Exception:  # the description is informational only
            pass
        url = getattr(self._context, "dashboard_url", None) if self._context is not None else None
        return where + (f"; dashboard http://{url}" if url else "")

    def run(
        self,
        fn: Callable[..., Any],
        calls: Sequence[tuple[Any, ...]],
        *,
        cpus: int = 1,
        gpus: float = 0.0,
        retries: int = 2,
        names: Sequence[str] | None = None,
        guard: bool = True,
    ) -> Iterator[tuple[int, Any]]:
        """Submits one task per call (``cpus``/``gpus`` each, ``retries`` re-runs on a worker's or
        node's death, named ``names[i]`` in Ray's dashboard) and yields (index, value) as tasks
        finish. A task Ray gave up on comes back as a :class:`Failure` (``guard``) or raises."""
        ray = self._ray
        task = ray.remote(guarded)
        refs: dict[Any, int] = {}
        for i, args in enumerate(calls):
            opts: dict[str, Any] = {
                "num_cpus": int(cpus),
                "num_gpus": float(gpus),
                "max_retries": int(retries),
                "retry_exceptions": False,
            }
            if names is not None:
                opts["name"] = str(names[i])
            refs[task.options(**opts).remote(fn, args)] = i
        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    try:
                        value = ray.get(ref)
                    except ray.exceptions.RayError as e:
                        if not guard:
                            raise
                        value = Failure(_one_line(e), str(e))
                    if not guard and isinstance(value, Failure):
                        raise RuntimeError(value.error)
                    yield refs[ref], value
        finally:
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # already finished or gone: nothing to cancel
                    pass

    def close(self) -> None:
        if self._owned and self._ray.is_initialized():
            self._ray.shutdown()
        self._owned = False


def make_backend(name: str, *, address: str | None = None, processes: int | None = None) -> LocalBackend | RayBackend:
    """The backend called ``name`` (:data:`BACKENDS`); ``address`` is Ray's, ``processes`` the
    local pool's size (or the CPUs of a local Ray instance)."""
    if name == "local":
        if address is not None:
            raise ConfigError("--address is for --backend ray")
        return LocalBackend(processes)
    if name == "ray":
        return RayBackend(address, num_cpus=processes)
    raise ConfigError(f"unknown backend {name!r}; choose from {', '.join(BACKENDS)}")
