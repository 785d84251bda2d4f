"""Sweeps over seeds, arms, ablations and settings of both papers (``devdraw sweep SPEC``).

A declarative TOML spec (:mod:`~devdraw.sweep.spec`) expands into runs; each run is exactly what
the single-run command does with its overrides (:mod:`~devdraw.sweep.experiments`), in its own
folder; the runs execute on a backend (:mod:`~devdraw.sweep.backends`: a local process pool or
Ray, on this machine or a cluster), resumably (:mod:`~devdraw.sweep.runner`), and the finished
runs are aggregated into one table with intervals and plots (:mod:`~devdraw.sweep.aggregate`).
"""

from __future__ import annotations

from devdraw.sweep.aggregate import Aggregate, CellStats, aggregate
from devdraw.sweep.backends import BACKENDS, Failure, LocalBackend, RayBackend, make_backend
from devdraw.sweep.runner import SweepOutcome, run_sweep
from devdraw.sweep.spec import RunSpec, SweepSpec, load_spec, parse_spec

__all__ = [
    "Aggregate",
    "CellStats",
    "aggregate",
    "BACKENDS",
    "Failure",
    "LocalBackend",
    "RayBackend",
    "make_backend",
    "SweepOutcome",
    "run_sweep",
    "RunSpec",
    "SweepSpec",
    "load_spec",
    "parse_spec",
]
