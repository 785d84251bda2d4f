"""The optimiser settings every trainer of devdraw takes: the MTRNN's training and recognition,
and the CAE.

One frozen dataclass, :class:`OptimizerSettings`, checked when it is built; the Rust core receives
it as one struct (``mtrnn::OptimizerSettings``), never as positional numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

from devdraw._checks import number
from devdraw.codec import Codec
from devdraw.errors import ConfigError

__all__ = ["OptimizerSettings", "METHODS"]

METHODS: tuple[str, ...] = ("adam", "sgd")
"""The optimisers: Adam (paper 2, and devdraw's default for paper 1) and plain gradient descent
(paper 1's eq. 4–5, with separate rates for the weights and the initial states)."""


def _finite_positive(name: str, v: float, *, allow_zero: bool = False) -> float:
    v = number(v, name)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ConfigError(f"{name} must be a finite number {'≥' if allow_zero else '>'} 0, got {v}")
    return v


@dataclass(frozen=True)
class OptimizerSettings(Codec):
    """``method`` ``"adam"`` or ``"sgd"``; ``lr`` the rate of the weights (and biases), ``lr_u0``
    the rate of the initial states (``None``: the same as ``lr``); Adam's ``betas`` and ``eps``;
    ``clip`` rescales the whole gradient to at most that global L2 norm (``None``: no clipping).
    Defaults: Adam α = 0.01, β = (0.9, 0.99), paper 2's settings."""

    method: str = "adam"
    lr: float = 0.01
    lr_u0: float | None = None
    betas: tuple[float, float] = (0.9, 0.99)
    eps: float = 1e-8
    clip: float | None = None

    _codec_name: ClassVar[str] = "optimizer"

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ConfigError(f"optimizer must be one of {', '.join(METHODS)}, got {self.method!r}")
        set_ = object.__setattr__
        set_(self, "lr", _finite_positive("lr", self.lr, allow_zero=True))
        if self.lr_u0 is not None:
            set_(self, "lr_u0", _finite_positive("lr_u0", self.lr_u0, allow_zero=True))
        try:
            b1, b2 = (float(b) for b in self.betas)
        except (TypeError, ValueError):
            raise ConfigError(f"betas must be two numbers, got {self.betas!r}") from None
        if not (0.0 <= b1 < 1.0 and 0.0 <= b2 < 1.0):
            raise ConfigError(f"betas must lie in [0, 1), got {self.betas!r}")
        set_(self, "betas", (b1, b2))
        set_(self, "eps", _finite_positive("eps", self.eps))
        if self.clip is not None:
            set_(self, "clip", _finite_positive("clip", self.clip))

    @property
    def initial_state_lr(self) -> float:
        """The rate of the initial states: ``lr_u0``, or ``lr`` when that is ``None``."""
        return self.lr if self.lr_u0 is None else float(self.lr_u0)

    def with_(self, **changes: Any) -> OptimizerSettings:
        """A copy with ``changes`` (checked again)."""
        return replace(self, **changes)
