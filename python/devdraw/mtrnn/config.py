"""An MTRNN's sizes and time constants (:class:`MTRNNConfig`, built with :meth:`MTRNNConfig.drawing`
or :meth:`MTRNNConfig.seq2seq`), and how many weights a network of a config has."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from devdraw._checks import number
from devdraw.codec import Codec, from_dict
from devdraw.errors import ConfigError

__all__ = ["MTRNNConfig"]

_PRESETS = ("drawing", "seq2seq")
_IO_STARTS = ("zero", "observed")


@dataclass(frozen=True)
class MTRNNConfig(Codec):
    """Sizes and time constants of an MTRNN. Build it with :meth:`drawing` or :meth:`seq2seq`.

    ``n_io`` is the frame width: io units for ``drawing``, inputs (= outputs) for ``seq2seq``.
    ``tau_io`` is used by ``drawing`` only. ``bias=False`` keeps every bias at 0. ``io_start``
    (``drawing`` only) is where the io layer's internal state starts: ``"zero"`` (paper 1's eq. 1,
    u_io(0) = 0, so y_0 = 0.5) or ``"observed"`` (u_io(0) = logit(x_0) on the dimensions observed at
    frame 0, x_0 clamped to [1e-6, 1 − 1e-6]; y_0 = x_0 there and the io layer integrates from the
    current state).
    """

    preset: str
    n_io: int
    n_fast: int
    n_slow: int
    tau_io: float
    tau_fast: float
    tau_slow: float
    bias: bool = True
    io_start: str = "zero"
    io_input: bool = False

    def __post_init__(self) -> None:
        if self.preset not in _PRESETS:
            raise ConfigError(f"unknown preset {self.preset!r} (expected one of {_PRESETS})")
        if self.io_start not in _IO_STARTS:
            raise ConfigError(f"unknown io_start {self.io_start!r} (expected one of {_IO_STARTS})")
        if self.preset != "drawing" and self.io_start != "zero":
            raise ConfigError(f"io_start {self.io_start!r} needs the drawing preset (seq2seq has no io layer)")
        if not isinstance(self.io_input, bool):
            raise ConfigError(f"io_input must be True or False, got {self.io_input!r}")
        if self.preset != "drawing" and self.io_input:
            raise ConfigError("io_input needs the drawing preset (seq2seq has no io layer)")
        for name in ("n_io", "n_fast", "n_slow"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ConfigError(f"{name} must be a positive integer, got {v!r}")
        taus = ("tau_fast", "tau_slow") + (("tau_io",) if self.preset == "drawing" else ())
        for name in taus:
            v = number(getattr(self, name), name)
            if not math.isfinite(v) or v < 1.0:
                raise ConfigError(f"{name} must be a finite number ≥ 1, got {v}")

    @classmethod
    def drawing(
        cls,
        n_io: int,
        n_fast: int,
        n_slow: int,
        tau_io: float = 2.0,
        tau_fast: float = 5.0,
        tau_slow: float = 70.0,
        *,
        bias: bool = True,
        io_start: str = "zero",
        io_input: bool = False,
    ) -> MTRNNConfig:
        """Paper 1's form: io, fast and slow leaky sigmoid layers (Yamashita–Tani). ``io_input``
        also drives the io layer by the input (the block ``w_io_in``): the output y_t then sees the
        frames up to t − 1 instead of t − 2 (docs/mtrnn.md)."""
        taus = number(tau_io, "tau_io"), number(tau_fast, "tau_fast"), number(tau_slow, "tau_slow")
        return cls("drawing", n_io, n_fast, n_slow, *taus, bool(bias), io_start, bool(io_input))

    @classmethod
    def seq2seq(
        cls,
        n_in: int,
        n_fast: int,
        n_slow: int,
        tau_fast: float = 2.0,
        tau_slow: float = 64.0,
        *,
        bias: bool = True,
    ) -> MTRNNConfig:
        """Paper 2's form (eq. 4): inputs drive the fast layer, tanh, readout from the fast layer."""
        return cls(
            "seq2seq", n_in, n_fast, n_slow, 1.0, number(tau_fast, "tau_fast"), number(tau_slow, "tau_slow"), bool(bias)
        )

    @property
    def n_in(self) -> int:
        """Frame width (the name paper 2 uses)."""
        return self.n_io

    @property
    def n_context(self) -> int:
        """Fast plus slow units: the size of one sequence's initial state."""
        return self.n_fast + self.n_slow

    @property
    def n_weights(self) -> int:
        """Weights and biases, initial states not counted, as docs/mtrnn.md lays them out (for
        ``seq2seq`` that counts the slow units' input block, which stays 0: 47,820 for paper 2's
        network, 47,420 of them connected)."""
        return _n_weights(self)

    _codec_name: ClassVar[str] = "MTRNN config"

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> MTRNNConfig:
        """The config :meth:`to_dict` wrote (:mod:`devdraw.codec`); missing or unknown keys raise
        :class:`devdraw.ConfigError`."""
        if not isinstance(d, Mapping):
            raise ConfigError(f"an MTRNN config must be a mapping, got {type(d).__name__}")
        return from_dict(cls, d)


def _n_weights(c: MTRNNConfig) -> int:
    """Weights and biases of a network of config ``c`` (docs/mtrnn.md's layout)."""
    n_ctx = c.n_fast + c.n_slow
    if c.preset == "drawing":
        n_rec = c.n_io + n_ctx
        return n_rec * (n_rec + 1)
    return n_ctx * (c.n_io + n_ctx + 1) + c.n_io * (c.n_fast + 1)
