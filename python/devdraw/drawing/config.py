"""Everything one run of paper 1 depends on: :class:`DrawingConfig` and the settings of its steps
(:class:`RecognitionSettings` for Step 2, :class:`RetrainSettings` for Step 6; babbling's own
:class:`~devdraw.drawing.babbling.BabblingConfig` lives with babbling).

Every optimiser of paper 1 — training the self-model on babbling, recognition, retraining — is
described by one :class:`devdraw.optim.OptimizerSettings`. All settings are frozen dataclasses
that round-trip through plain dicts (:meth:`DrawingConfig.to_dict` / :meth:`DrawingConfig.from_dict`,
what a run folder's ``results.json`` holds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from devdraw._checks import integer, number
from devdraw.arm import MotorModel, NaoArm, PenTablet
from devdraw.codec import Codec
from devdraw.drawing.babbling import BabblingConfig
from devdraw.drawing.shapes import DEMO_STARTS
from devdraw.errors import ConfigError
from devdraw.mtrnn.config import MTRNNConfig
from devdraw.optim import OptimizerSettings
from devdraw.overrides import merge

__all__ = [
    "ARMS",
    "SELF_MODELS",
    "ADAM_SETTINGS",
    "SGD_SETTINGS",
    "OPTIMIZER_METHODS",
    "DrawingConfig",
    "RecognitionSettings",
    "RetrainSettings",
]

SGD_LR = 20.0
"""Paper 1's α (weights) for plain gradient descent, chosen here (see :data:`SGD_SETTINGS`)."""
SGD_LR_U0 = 300.0
"""Paper 1's β (initial states) for plain gradient descent, chosen here."""

SELF_MODELS: dict[str, dict[str, Any]] = {
    "paper": {},
    "large": {"network": {"n_fast": 40}, "train_updates": 16000, "recognition": {"n_iterations": 1000}},
}
"""The self-models a run can use (:meth:`DrawingConfig.with_self_model`), as overrides of the
fast units, the training updates and the recognition iterations; "paper" is the default
configuration's (paper 1's network)."""

N_IO = 4
"""The drawing network's frame: the two arm joints and the pen's two coordinates."""

_FLAT_NETWORK = ("n_fast", "n_slow", "tau_io", "tau_fast", "tau_slow", "io_start", "io_input")
"""The network's settings that files written before the config tree hold flat in the run's
config (:meth:`DrawingConfig._upgrade` gathers them into ``network``)."""

ARMS: tuple[str, ...] = ("right", "left")
"""The arms that draw, in the order reports list them."""

_RECOGNITION_OPTIMIZER = OptimizerSettings(lr=0.1)

OPTIMIZER_METHODS: tuple[str, ...] = ("adam", "sgd")
"""The optimisers a run can use for all its steps (:meth:`DrawingConfig.with_optimizer`)."""

ADAM_SETTINGS: dict[str, OptimizerSettings] = {
    "training": OptimizerSettings(),
    "recognition": _RECOGNITION_OPTIMIZER,
}
"""devdraw's default optimisers: Adam at rate 0.01 for training and retraining (weights and
initial states), Adam at rate 0.1 on the initial states for recognition."""

SGD_SETTINGS: dict[str, OptimizerSettings] = {
    "training": OptimizerSettings(method="sgd", lr=SGD_LR, lr_u0=SGD_LR_U0),
    "recognition": OptimizerSettings(method="sgd", lr=SGD_LR_U0),
}
"""Paper 1's plain gradient descent (eq. 4–5): rate α for the weights and β for the initial
states (the paper gives no values; these were chosen on the babbling loss of validation seeds,
see docs/drawing.md)."""


@dataclass(frozen=True)
class RecognitionSettings(Codec):
    """Step 2: ``n_iterations`` steps of ``optimizer`` (default Adam, rate 0.1) on the initial
    states (``infer`` "both" or "slow"; the rate is the optimiser's initial-state rate);
    ``closed_loop`` is the ratio of the shown pen fed as input after frame 0 (0 = the network's own
    predictions, 1 = the shown trajectory); ``start`` "demonstration" or "rest"; ``hold_start`` the
    number of frames (from 0) whose joints are observed at the start pose; ``initial_guess``
    where the inferred states start: "nearest" (for each trajectory, the learned initial state
    whose free run under the same inputs fits the observed channels best; chosen on validation
    seeds 100–104, docs/deviations.md D1.6) or "mean" (the mean learned initial state).
    ``command_lead`` (Step 4) the frames by which the joint target sent to the motor leads the plan:
    at frame t the motor gets the generated joints of frame t + ``command_lead`` (the last held), so
    that the motor's lag (about one frame) is spent before the plan's time (default 1, chosen on
    validation seeds 100–104, docs/deviations.md D1.9; 0 sends each frame's joints at that
    frame)."""

    n_iterations: int = 500
    optimizer: OptimizerSettings = _RECOGNITION_OPTIMIZER
    closed_loop: float = 0.0
    infer: str = "both"
    start: str = "demonstration"
    hold_start: int = 3
    initial_guess: str = "nearest"
    command_lead: int = 1

    _codec_name: ClassVar[str] = "recognition"

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # settings written before command_lead existed (agents and run folders of before
        # docs/deviations.md D1.9) ran without a lead: a missing command_lead reads as 0, so they
        # keep drawing as they did
        return {**d, "command_lead": d.get("command_lead", 0)}

    def validate(self) -> None:
        """Raises :class:`~devdraw.ConfigError` for settings this step cannot use."""
        integer(self.n_iterations, "recognition's n_iterations", low=1)
        if not isinstance(self.optimizer, OptimizerSettings):
            raise ConfigError(
                f"recognition's optimizer must be an OptimizerSettings, got {type(self.optimizer).__name__}"
            )
        if not self.optimizer.initial_state_lr > 0:
            raise ConfigError(f"recognition's rate must be positive, got {self.optimizer.initial_state_lr}")
        if not 0.0 <= number(self.closed_loop, "closed_loop") <= 1.0:
            raise ConfigError(f"closed_loop must lie in [0, 1], got {self.closed_loop}")
        if self.infer not in ("both", "slow"):
            raise ConfigError(f"infer must be 'both' or 'slow', got {self.infer!r}")
        if self.start not in ("demonstration", "rest"):
            raise ConfigError(f"start must be 'demonstration' or 'rest', got {self.start!r}")
        integer(self.hold_start, "hold_start", low=1)
        if self.initial_guess not in ("mean", "nearest"):
            raise ConfigError(f"initial_guess must be 'mean' or 'nearest', got {self.initial_guess!r}")
        integer(self.command_lead, "command_lead", low=0)


@dataclass(frozen=True)
class RetrainSettings(Codec):
    """Step 6: ``n_updates`` updates of ``optimizer`` (default Adam, rate 0.01) on babbling + kept
    experiences, with the training ``closed_loop`` ratio; experiences with rank fractions in
    [``low``, ``high``] are kept; ``accumulate`` keeps the experiences of earlier rounds in the
    retraining set."""

    n_updates: int = 1000
    optimizer: OptimizerSettings = field(default_factory=OptimizerSettings)
    closed_loop: float = 0.5
    low: float = 1.0 / 6.0
    high: float = 5.0 / 6.0
    accumulate: bool = True

    _codec_name: ClassVar[str] = "retrain"

    def validate(self) -> None:
        """Raises :class:`~devdraw.ConfigError` for settings this step cannot use."""
        if int(self.n_updates) < 0:
            raise ConfigError(f"retraining needs n_updates ≥ 0, got {self.n_updates}")
        if not 0.0 <= self.low <= self.high <= 1.0:
            raise ConfigError(f"need 0 ≤ low ≤ high ≤ 1 for the kept rank fractions, got {self.low}, {self.high}")


@dataclass(frozen=True)
class DrawingConfig(Codec):
    """Everything one run of paper 1 depends on.

    Network: ``network``, an :class:`devdraw.mtrnn.MTRNNConfig` of the ``drawing`` preset
    (:data:`N_IO` io units; paper 1's 20 fast and 8 slow context units of time constants 5 and 70,
    io units of 2; the io layer starting from the observed frame, ``io_start="observed"``;
    ``io_input`` drives the io layer by the input too: a one-frame prediction horizon),
    trained on babbling with ``train_updates`` updates of ``optimizer`` (default Adam, rate 0.01)
    and closed-loop ratio ``train_closed_loop`` (1 = teacher forcing). Demonstrations: the six
    shapes, ``demo_steps`` frames, sized to ``shape_scale`` × the radius of the largest disc the arm
    reaches on the tablet, with speed profile ``demo_speed``, noise ``demo_noise`` (m) and start
    point ``demo_start`` ("top", "bottom", or "mirrored": the left arm draws the mirror images of
    the right arm's shapes, which start at the top). ``joint_scaling`` "babbling" (the default) maps
    the babbling box to the sigmoid's [0.1, 0.9], "limits" each joint's limits (so the network's
    neutral output 0.5 is the middle of the joint range). Body: ``arm`` "right"/"left",
    ``pen_offset`` (m), ``motor`` (overrides of :class:`devdraw.arm.MotorModel`'s settings),
    ``tablet`` (overrides of :class:`devdraw.arm.PenTablet`'s). ``n_threads`` is the MTRNN's thread
    count and ``dtype`` its arithmetic ("float64" or "float32").
    """

    arm: str = "right"
    seed: int = 0
    babbling: BabblingConfig = field(default_factory=BabblingConfig)
    network: MTRNNConfig = MTRNNConfig.drawing(N_IO, 20, 8, io_start="observed")
    train_updates: int = 4000
    optimizer: OptimizerSettings = field(default_factory=OptimizerSettings)
    train_closed_loop: float = 0.5
    recognition: RecognitionSettings = field(default_factory=RecognitionSettings)
    retrain: RetrainSettings = field(default_factory=RetrainSettings)
    rounds: int = 3
    shape_scale: float = 0.8
    demo_steps: int = 100
    demo_speed: str = "uniform"
    demo_noise: float = 0.0
    demo_start: str = "top"
    joint_scaling: str = "babbling"
    pen_offset: tuple[float, float] = (0.0, 0.0)
    motor: dict[str, float] = field(default_factory=dict)
    tablet: dict[str, float] = field(default_factory=dict)
    n_threads: int = 1
    dtype: str = "float32"

    _codec_name: ClassVar[str] = "DrawingConfig"

    def with_optimizer(self, method: str) -> DrawingConfig:
        """This configuration with every optimiser of the run (training, recognition,
        retraining) switched to ``method``: "adam" (devdraw's default settings) or "sgd", paper 1's
        plain gradient descent (eq. 4–5) with the rates of :data:`SGD_SETTINGS` (separate rates
        for the weights and the initial states). Other settings are kept."""
        if method not in OPTIMIZER_METHODS:
            raise ConfigError(f"optimizer must be one of {', '.join(OPTIMIZER_METHODS)}, got {method!r}")
        chosen = ADAM_SETTINGS if method == "adam" else SGD_SETTINGS
        return replace(
            self,
            optimizer=chosen["training"],
            recognition=replace(self.recognition, optimizer=chosen["recognition"]),
            retrain=replace(self.retrain, optimizer=chosen["training"]),
        )

    def paper_condition(self) -> DrawingConfig:
        """Paper 1's own system, as far as the paper specifies it: recognition from the shown pen
        only (no joints observed at any frame: ``start="rest"``), each frame's joints sent at that
        frame (no command lead) and paper 1's gradient descent everywhere (:meth:`with_optimizer`
        ``"sgd"``). What the paper leaves open keeps devdraw's choice (the sizes, the time
        constants, the io layer's start, recognition's initial guess; docs/deviations.md)."""
        cfg = self.with_optimizer("sgd")
        return replace(cfg, recognition=replace(cfg.recognition, start="rest", command_lead=0))

    @classmethod
    def quick(cls, **overrides: Any) -> DrawingConfig:
        """A small, fast configuration for tests and smoke runs (seconds, not minutes)."""
        base = cls(
            babbling=BabblingConfig(n_sequences=16, n_steps=100),
            train_updates=150,
            recognition=RecognitionSettings(n_iterations=60),
            retrain=RetrainSettings(n_updates=40),
            rounds=2,
        )
        return replace(base, **overrides)

    def with_self_model(self, size: str) -> DrawingConfig:
        """This configuration with the self-model of ``size`` (:data:`SELF_MODELS`): "paper" (paper
        1's 20 fast and 8 slow units, 4,000 training updates, 500 recognition iterations: the
        defaults) or "large" (40 fast units, 16,000 training updates, 1,000 recognition
        iterations: chosen on validation seeds 100–104, where it lowered the median error to the
        shown path from 4.46 to 3.54 mm; about 5× the run time; see docs/drawing.md). Other
        settings are kept."""
        if size not in SELF_MODELS:
            raise ConfigError(f"self-model must be one of {', '.join(SELF_MODELS)}, got {size!r}")
        d = DrawingConfig()
        defaults = {  # what a self-model sets, at the default configuration's values
            "network": {"n_fast": d.network.n_fast},
            "train_updates": d.train_updates,
            "recognition": {"n_iterations": d.recognition.n_iterations},
        }
        return merge(merge(self, defaults), SELF_MODELS[size])

    def validate(self) -> None:
        """Raises :class:`~devdraw.ConfigError` for settings no run can use."""
        if self.arm not in ARMS:
            raise ConfigError(f"arm must be 'right' or 'left', got {self.arm!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed!r}")
        if int(self.rounds) < 1:
            raise ConfigError(f"rounds must be ≥ 1, got {self.rounds}")
        if int(self.train_updates) < 0:
            raise ConfigError(f"train_updates must be ≥ 0, got {self.train_updates}")
        integer(self.demo_steps, "demo_steps", low=3)
        if self.dtype not in ("float64", "float32"):
            raise ConfigError(f"dtype must be 'float64' or 'float32', got {self.dtype!r}")
        if self.demo_start not in DEMO_STARTS:
            raise ConfigError(f"demo_start must be one of {', '.join(DEMO_STARTS)}, got {self.demo_start!r}")
        if not isinstance(self.network, MTRNNConfig) or self.network.preset != "drawing":
            raise ConfigError(f"paper 1's network must be a drawing-preset MTRNNConfig, got {self.network!r}")
        if self.network.n_io != N_IO:
            raise ConfigError(f"network.n_io must be {N_IO} (two joints and the pen's x, y), got {self.network.n_io}")
        if self.joint_scaling not in ("limits", "babbling"):
            raise ConfigError(f"joint_scaling must be 'limits' or 'babbling', got {self.joint_scaling!r}")
        if not (math.isfinite(self.shape_scale) and 0.0 < self.shape_scale <= 1.0):
            raise ConfigError(f"shape_scale must lie in (0, 1], got {self.shape_scale}")
        self.babbling.validate()
        self.recognition.validate()
        self.retrain.validate()

    # --- the body this configuration describes ---------------------------------------------------

    def nao_arm(self) -> NaoArm:
        """The drawing arm, with the pen at ``pen_offset``."""
        return NaoArm(self.arm, pen_offset=self.pen_offset)

    def motor_model(self) -> MotorModel:
        """The motor model: defaults with ``motor``'s overrides."""
        return MotorModel.from_dict(self.motor) if self.motor else MotorModel()

    def pen_tablet(self) -> PenTablet:
        """The pen tablet: the default one with ``tablet``'s overrides."""
        return PenTablet.from_dict(self.tablet) if self.tablet else PenTablet.default()

    # --- files ----------------------------------------------------------------------------------

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # a run folder's config written before the config tree: the network's settings flat
        flat = {k: d[k] for k in _FLAT_NETWORK if k in d}
        if not flat or "network" in d:
            return d
        rest = {k: v for k, v in d.items() if k not in flat}
        return {**rest, "network": {**cls().network.to_dict(), **flat}}
