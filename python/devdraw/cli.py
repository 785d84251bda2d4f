"""The ``devdraw`` command. Each experiment module registers its own subcommands."""

from __future__ import annotations

import argparse
import importlib
import sys

# Modules with a ``register(subparsers)`` function that adds their subcommands; each subcommand
# sets ``func`` (called with the parsed namespace, returning an exit code).
COMMAND_MODULES: tuple[str, ...] = (
    "devdraw.drawing.commands",
    "devdraw.viewpoint.commands",
    "devdraw.viewpoint.learning_commands",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="devdraw",
        description="Developmental robot imitation learning with MTRNNs (NAO drawing; viewpoint seq2seq).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
