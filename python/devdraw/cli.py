"""The ``devdraw`` command: the subcommands of both papers, registered here in one place.

Each module in :data:`COMMAND_MODULES` has a ``register(subparsers)`` function that adds its
subcommands; each subcommand sets ``func`` (called with the parsed namespace, returning an exit
code). Bad input is caught at parse time where argparse can see it (the argument types of
:mod:`devdraw.arguments`, re-exported here) and
reported as one line on stderr (no usage block: ``--help`` shows it), exit code 2; every
:class:`~devdraw.DevdrawError` raised later, and every file system error, ends the same way
(``--debug`` shows the traceback instead). Ctrl-C exits with 130.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import NoReturn

from devdraw import __version__
from devdraw.arguments import (
    MAX_WORKERS,
    bounded_int,
    fraction,
    non_negative_int,
    positive_float,
    positive_int,
    worker_count,
)
from devdraw.errors import DevdrawError

__all__ = [
    "COMMAND_MODULES",
    "MAX_WORKERS",
    "build_parser",
    "main",
    "positive_int",
    "non_negative_int",
    "positive_float",
    "fraction",
    "worker_count",
    "bounded_int",
]

COMMAND_MODULES: tuple[str, ...] = (
    "devdraw.drawing.commands",  # drawing
    "devdraw.viewpoint.world.commands",  # world, dataset
    "devdraw.viewpoint.learning.commands",  # viewpoint
    "devdraw.sweep.commands",  # sweep
)
"""Modules that register subcommands, in the order ``devdraw --help`` lists them."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr, exit code 2 (subcommands' parsers
    are of the same class)."""

    def error(self, message: str) -> NoReturn:
        one_line = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {one_line} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="devdraw",
        description="Developmental robot imitation learning with MTRNNs (NAO drawing; viewpoint seq2seq).",
    )
    parser.add_argument("--debug", action="store_true", help="show the full traceback of an error")
    parser.add_argument("--version", action="version", version=f"devdraw {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs ``devdraw`` with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except (DevdrawError, OSError) as e:
        if args.debug:
            raise
        print(f"devdraw {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
