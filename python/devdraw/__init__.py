"""devdraw: developmental robot imitation learning with Multiple Timescales RNNs.

A NAO robot that learns to draw by body babbling and incremental imitation (paper 1), and one that
turns a demonstrator's actions seen from any viewpoint into its own (paper 2).
"""

from __future__ import annotations

from devdraw._core import __version__
from devdraw.arm import Execution, MotorModel, NaoArm, PenTablet
from devdraw.errors import (
    ConfigError,
    DevdrawError,
    DivergenceError,
    FormatError,
    MissingExtraError,
    NonFiniteError,
    ShapeError,
    StageError,
    UnreachableError,
)
from devdraw.mtrnn import MTRNN, MTRNNConfig, MTRNNOutput, Recognition
from devdraw.optim import OptimizerSettings

__all__ = [
    "__version__",
    "MTRNN",
    "MTRNNConfig",
    "MTRNNOutput",
    "Recognition",
    "OptimizerSettings",
    "NaoArm",
    "PenTablet",
    "MotorModel",
    "Execution",
    "DevdrawError",
    "ShapeError",
    "NonFiniteError",
    "ConfigError",
    "UnreachableError",
    "DivergenceError",
    "FormatError",
    "MissingExtraError",
    "StageError",
]
