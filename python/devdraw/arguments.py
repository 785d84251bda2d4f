"""The argument types of the ``devdraw`` subcommands: each parses one command-line value and
rejects a bad one with a one-line argparse message naming what was expected. The command modules
import them from here (not from :mod:`devdraw.cli`, which imports the command modules)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

__all__ = [
    "MAX_WORKERS",
    "bounded_int",
    "positive_int",
    "worker_count",
    "non_negative_int",
    "positive_float",
    "fraction",
    "add_override_arguments",
    "apply_override_arguments",
]

T = TypeVar("T")


def _number(kind: Callable[[str], float], test: Callable[[float], bool], what: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if not test(v):
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return v

    parse.__name__ = what  # argparse names the type in its messages
    return parse


MAX_WORKERS = 1024
"""The most processes or threads a command may be asked for (the MTRNN core's thread limit)."""


def bounded_int(low: int, high: int) -> Callable[[str], float]:
    """The argument type of an integer from ``low`` to ``high``."""
    return _number(int, lambda v: low <= v <= high, f"an integer from {low} to {high}")


positive_int = _number(int, lambda v: v >= 1, "an integer ≥ 1")
worker_count = bounded_int(1, MAX_WORKERS)
non_negative_int = _number(int, lambda v: v >= 0, "an integer ≥ 0")
positive_float = _number(float, lambda v: math.isfinite(v) and v > 0, "a number > 0")
fraction = _number(float, lambda v: 0.0 <= v <= 1.0, "a number in [0, 1]")


def add_override_arguments(parser: argparse.ArgumentParser) -> None:
    """``--config FILE`` and ``--set KEY=VALUE`` on a single run's command: any setting of its
    configuration dataclass, by its dotted name (:mod:`devdraw.overrides`)."""
    parser.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="a TOML or JSON file of settings (the configuration's fields, nested tables or dotted names), applied "
        "after the other options",
    )
    parser.add_argument(
        "--set",
        dest="assignments",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        help="one setting by its dotted name, e.g. --set recognition.hold_start=5 or --set mtrnn.optimizer.clip=none "
        "(a TOML value; 'none' is no value); applied last, may repeat",
    )


def apply_override_arguments(config: T, args: argparse.Namespace) -> T:
    """``config`` with the ``--config`` file and then the ``--set`` assignments of ``args`` merged
    in (:func:`devdraw.overrides.merge`)."""
    from devdraw.overrides import from_assignments, merge, read_file

    if getattr(args, "config", None):
        config = merge(config, read_file(args.config))
    if getattr(args, "assignments", None):
        config = merge(config, from_assignments(args.assignments))
    return config
