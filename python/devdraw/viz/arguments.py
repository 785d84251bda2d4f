"""The commands' ``--rerun off|spawn|serve|save PATH`` and ``--rerun-host`` options
(:func:`add_rerun_argument`) and the :class:`~devdraw.viz.viewer.Viewer` a parsed value gives
(:func:`viewer_from_arg`)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from devdraw.errors import ConfigError
from devdraw.viz.viewer import MODES, Viewer

__all__ = ["add_rerun_argument", "viewer_from_arg"]


class _RerunAction(argparse.Action):
    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        option_string: str | None = None,
    ) -> None:
        vals = list(values) if isinstance(values, list) else [values]
        mode = vals[0]
        if mode not in MODES:
            parser.error(f"{option_string}: unknown mode {mode!r}; expected off, spawn, serve or save PATH")
        if mode == "save" and len(vals) != 2:
            parser.error(f"{option_string} save needs a PATH")
        if mode != "save" and len(vals) != 1:
            parser.error(f"{option_string} {mode} takes no PATH")
        setattr(namespace, self.dest, tuple(vals))


def add_rerun_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--rerun off|spawn|serve|save PATH`` (default off) to a command's parser."""
    parser.add_argument(
        "--rerun",
        nargs="+",
        action=_RerunAction,
        default=("off",),
        metavar="MODE",
        help=(
            "stream to the rerun viewer: off (default), spawn, serve (a web viewer; prints its page), "
            "or save PATH (.rrd)"
        ),
    )
    parser.add_argument(
        "--rerun-host",
        default="127.0.0.1",
        metavar="HOST",
        help=(
            "the address --rerun serve listens on "
            "(default 127.0.0.1, this machine only; 0.0.0.0 shares it with the network)"
        ),
    )


def viewer_from_arg(value: Sequence[str], *, application_id: str = "devdraw", host: str = "127.0.0.1") -> Viewer:
    """The :class:`Viewer` for a parsed ``--rerun`` value, e.g. ``("save", "run.rrd")``, serving
    on ``host`` (``--rerun-host``) in mode ``serve``."""
    vals = list(value)
    if not vals:
        raise ConfigError("--rerun needs a mode")
    return Viewer(vals[0], path=vals[1] if len(vals) > 1 else None, application_id=application_id, host=host)
