"""Phase 2 of paper 1, incremental imitation: the drawing agent and the Steps 1–7 loop.

A :class:`DrawingAgent` is the robot: its self-model (a drawing-preset MTRNN over the channels
ShoulderRoll, ElbowRoll, pen x, pen y), the normalizer that maps them into the sigmoid's range,
and its body (arm, motor model, tablet). ``agent.draw(pen_trajectory)`` performs Steps 2–5 for
one shown trajectory:

2. **recognize**: find initial states (Cf0, Cs0) whose free-running output reproduces the shown
   pen channels; the joint channels are not observed (masked). The network sees, at frame 0, the
   pose the robot starts from and the shown start point (see below), and afterwards feeds its
   own outputs back (``closed_loop`` = 0 by default), so recognition optimizes exactly the
   trajectory that generation will produce;
3. **generate** the joint trajectory from those states (the same computation, association);
4. **execute** it on the arm through the motor model, led by ``command_lead`` frames (the motor's
   lag, see :func:`lead_commands`), and read the pen on the tablet;
5. **errors**: squared distance between the drawn pen path and the MTRNN's predicted one (Step 5,
   the quantity the selection uses), and against the shown trajectory.

Frame 0: the MTRNN's first output y_1 depends on the initial states only (the input x_0 reaches
the io layer a step later, through the fast context), and the robot starts from it. By default
(``start = "demonstration"``) the experimenter places the pen on the shown start point before the
drawing, so the start pose is the arm's inverse kinematics of that point and the network is told
it: all channels are observed at frame 0, as in training (the MTRNN is a predictor whose first
input is the current state), and with the default ``io_start="observed"`` network the io layer
starts at that state (y_0 = x_0). ``hold_start`` = k (default 3) also asks the first k − 1
predictions to stay at the start pose, so that recognition ties y_1's joints to where the arm is.
With paper 1's eq. 1 (``io_start="zero"``) the io units start from u = 0 (σ = 0.5, the middle of
every joint range) and integrate with τ_io = 2, so y_1 is pulled towards the middle of the joint
ranges and, unobserved, the arm jerks there at its first step (docs/deviations.md, D1.5). With
``start = "rest"`` (or when the start point is out of reach) the joints are not observed at all
and the arm starts at y_1.

:func:`incremental_imitation` repeats Steps 2–7 for several rounds: draw every demonstration,
keep the experiences with medial Step-5 errors (:func:`devdraw.drawing.selection.select_medial`),
retrain the MTRNN on them together with the babbling data (experiences accumulate over rounds),
and draw again.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from devdraw._checks import check_memory, integer, real_array
from devdraw.arm import Execution, MotorModel, NaoArm, PenTablet
from devdraw.drawing import metrics
from devdraw.drawing.config import RecognitionSettings, RetrainSettings
from devdraw.drawing.normalize import Normalizer
from devdraw.drawing.selection import select_medial
from devdraw.drawing.shapes import canonical_name, shape_spec
from devdraw.errors import ConfigError, FormatError, NonFiniteError, ShapeError, UnreachableError
from devdraw.io import load_versioned_npz, save_versioned_npz
from devdraw.mtrnn import MTRNN, MTRNNOutput
from devdraw.seeds import derive_seed

__all__ = [
    "RecognitionSettings",
    "RetrainSettings",
    "Attempt",
    "lead_commands",
    "DrawingAgent",
    "RoundResult",
    "incremental_imitation",
    "AGENT_FORMAT",
    "AGENT_VERSION",
]

AGENT_FORMAT = "devdraw.drawing.agent"
"""The format name in a saved agent's metadata (see :meth:`DrawingAgent.save`)."""
AGENT_VERSION = 2
"""The agent file layout this devdraw writes and reads (1: the MTRNN's bytes beside raw JSON)."""
_BYTES_PER_FRAME = 1024
"""A generous bound on what drawing needs per frame of a trajectory: network inputs and masks,
the core's states of a small network, the execution's outputs."""


@dataclass
class Attempt:
    """One drawing (Steps 2–5) of a shown pen trajectory. Arrays are (T, 2) unless noted.

    ``demonstration`` the shown path (m); ``u0_fast`` (n_fast,) and ``u0_slow`` (n_slow,) the
    recognized initial states; ``commands`` the generated joints, the plan (rad, one per frame;
    the motor got ``lead_commands(commands, command_lead)`` of the recognition settings);
    ``predicted_pen`` the MTRNN's pen prediction (m); ``joints`` the executed joints (rad);
    ``pen`` the true pen tip (m); ``reading`` the tablet's reading (m, NaN where none);
    ``in_proximity`` (T,) bool; ``start_joints`` (2,) the pose the drawing started from;
    ``slow`` (T, n_slow) and ``fast`` (T, n_fast) the context activations of the generation;
    ``commanded_pen`` (T, 2) m where the commands put the pen on a perfect motor (the arm's
    forward kinematics of ``commands``, the plan; empty when not computed).
    Scalars: ``recognition_loss`` (network units²),
    ``error_prediction`` (Step 5, m²: reading vs prediction), ``error_demonstration`` (m²: reading
    vs shown), ``chamfer`` (m, shape distance to the shown path), ``roundness`` (0 when the
    tablet read fewer than 2 points), ``completeness`` (the fraction of a turn the drawing sweeps
    around the shown path's centre, 0 without readings), ``corner_sharpness`` (NaN unless the
    shape has corners), ``proximity`` (fraction of frames
    with a reading), ``start_jump_deg`` (how far the first command lies from the start pose,
    degrees) and ``start_alignment`` (cosine between the true pen's and the shown path's
    displacement over the first 5 frames: 1 = the drawing sets off the way the shown one does).
    The error budget, three RMS distances (m) that split the drawing's error to the shown path:
    ``rms_fit`` (the MTRNN's predicted pen vs the shown path: how well recognition fits it),
    ``rms_consistency`` (the commanded pen vs the predicted pen: how far the self-model's joints
    disagree with its own pen prediction) and ``rms_motor`` (the true pen vs the commanded pen: the
    motor's lag and noise); the last two are NaN without ``commanded_pen``.
    ``name`` is the shape's name, or None for a user trajectory. :class:`~devdraw.drawing.results.Score`
    holds the scalars in the run folder's units.
    """

    name: str | None
    demonstration: np.ndarray
    u0_fast: np.ndarray
    u0_slow: np.ndarray
    recognition_loss: float
    commands: np.ndarray
    predicted_pen: np.ndarray
    joints: np.ndarray
    pen: np.ndarray
    reading: np.ndarray
    in_proximity: np.ndarray
    start_joints: np.ndarray
    slow: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    fast: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    commanded_pen: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    error_prediction: float = float("nan")
    error_demonstration: float = float("nan")
    chamfer: float = float("nan")
    roundness: float = float("nan")
    completeness: float = float("nan")
    corner_sharpness: float = float("nan")
    proximity: float = float("nan")
    start_jump_deg: float = float("nan")
    start_alignment: float = float("nan")
    rms_fit: float = float("nan")
    rms_consistency: float = float("nan")
    rms_motor: float = float("nan")

    def score(self) -> Attempt:
        """Fill in the scalar measures from the trajectories; returns self."""
        drawn = self.reading
        ok = np.all(np.isfinite(drawn), axis=1)
        self.proximity = float(ok.mean())
        self.error_prediction = metrics.mse(drawn, self.predicted_pen)
        self.error_demonstration = metrics.mse(drawn, self.demonstration)
        self.rms_fit = math.sqrt(metrics.mse(self.predicted_pen, self.demonstration))
        if len(self.commanded_pen) == len(self.pen):
            self.rms_consistency = math.sqrt(metrics.mse(self.commanded_pen, self.predicted_pen))
            self.rms_motor = math.sqrt(metrics.mse(self.pen, self.commanded_pen))
        self.start_jump_deg = float(np.rad2deg(np.linalg.norm(self.commands[0] - self.start_joints)))
        k = min(5, len(self.pen) - 1)
        a, b = self.pen[k] - self.pen[0], self.demonstration[k] - self.demonstration[0]
        na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
        self.start_alignment = float(a @ b / (na * nb)) if na > 0 and nb > 0 else float("nan")
        self.roundness, self.completeness = 0.0, 0.0  # a drawing the tablet did not see scores 0
        if ok.sum() >= 2:
            self.chamfer = metrics.chamfer(drawn, self.demonstration, missing="drop")
            self.roundness = metrics.roundness(drawn, missing="drop")
            self.completeness = metrics.completeness(drawn, self.demonstration.mean(axis=0), missing="drop")
            k = shape_spec(self.name).n_corners if self.name is not None else 0
            if k > 0:
                self.corner_sharpness = metrics.corner_sharpness(drawn, k, missing="drop")
        return self

    def experience(self, normalizer: Normalizer) -> tuple[np.ndarray, np.ndarray]:
        """This attempt as training data: x (T, 4) network units and mask (T, 4) (pen masked where no reading)."""
        raw = np.concatenate([self.joints, self.reading], axis=1)
        x = normalizer.transform(raw)
        mask = np.ones_like(x)
        missing = ~np.all(np.isfinite(self.reading), axis=1)
        mask[missing, 2:] = 0.0
        x[mask == 0] = 0.5
        return x, mask


def lead_commands(commands: npt.ArrayLike, lead: int) -> np.ndarray:
    """The motor's targets for a plan ``commands`` (..., T, n): frame t gets the plan's frame
    t + ``lead``, the last frames the plan's last (``lead`` = 0 returns a copy)."""
    c = np.array(commands, dtype=np.float64)
    lead = integer(lead, "command_lead", low=0)
    if lead == 0 or c.shape[-2] == 0:
        return c
    idx = np.minimum(np.arange(c.shape[-2]) + lead, c.shape[-2] - 1)
    return c[..., idx, :]


def _check_trajectories(trajectories: npt.ArrayLike) -> np.ndarray:
    """Pen trajectories as a (B, T, 2) float64 array, metres; (T, 2) becomes (1, T, 2)."""
    p = real_array(trajectories, "a pen trajectory")
    if p.ndim == 2:
        p = p[None]
    if p.ndim != 3 or p.shape[-1] != 2:
        raise ShapeError(f"a pen trajectory must be (T, 2) metres (or (B, T, 2)), got shape {p.shape}")
    if p.shape[0] == 0 or p.shape[1] == 0:
        raise ShapeError(f"pen trajectory is empty (shape {p.shape})")
    if p.shape[1] < 3:
        raise ShapeError(f"a pen trajectory needs at least 3 frames, got {p.shape[1]}")
    check_memory(f"drawing {p.shape[0]} × {p.shape[1]} frames", p.shape[0] * p.shape[1] * _BYTES_PER_FRAME)
    if not np.all(np.isfinite(p)):
        raise NonFiniteError("pen trajectory holds NaN or infinity")
    return p


def _expect(value: object, cls: type, name: str, *, optional: bool = False) -> None:
    """A :class:`ConfigError` unless ``value`` is a ``cls`` (or None, when ``optional``)."""
    if not (isinstance(value, cls) or (optional and value is None)):
        raise ConfigError(
            f"{name} must be a {cls.__name__}{' or None' if optional else ''}, got {type(value).__name__}"
        )


class DrawingAgent:
    """The drawing robot: self-model ``net`` (a drawing-preset MTRNN with 4 io units),
    ``normalizer`` (4 channels), ``arm``, ``motor`` (None: :class:`MotorModel()`), ``tablet``
    (None: :meth:`PenTablet.default`), ``recognition`` settings."""

    def __init__(
        self,
        net: MTRNN,
        normalizer: Normalizer,
        arm: NaoArm,
        *,
        motor: MotorModel | None = None,
        tablet: PenTablet | None = None,
        recognition: RecognitionSettings | None = None,
    ) -> None:
        _expect(net, MTRNN, "net")
        _expect(normalizer, Normalizer, "normalizer")
        _expect(arm, NaoArm, "arm")
        _expect(motor, MotorModel, "motor", optional=True)
        _expect(tablet, PenTablet, "tablet", optional=True)
        _expect(recognition, RecognitionSettings, "recognition", optional=True)
        if net.config.n_io != 4 or normalizer.n_channels != 4:
            raise ConfigError(
                f"the agent needs a 4-channel network and normalizer (2 joints, pen x, y), got "
                f"{net.config.n_io} io units and {normalizer.n_channels} channels"
            )
        self.net = net
        self.normalizer = normalizer
        self.arm = arm
        self.motor = motor
        self.tablet = tablet
        self.recognition = recognition or RecognitionSettings()

    # --- Step 2 and 3 -------------------------------------------------------------------------

    def start_pose(self, point: npt.ArrayLike) -> np.ndarray | None:
        """Joints (2,) rad that put the pen on ``point`` (2,) m, or None if unreachable / ``start="rest"``."""
        if self.recognition.start == "rest":
            return None
        try:
            return np.asarray(self.arm.inverse(np.asarray(point, dtype=np.float64)), dtype=np.float64)
        except UnreachableError:
            return None

    def _inputs(self, pens: np.ndarray, starts: Sequence[np.ndarray | None]) -> tuple[np.ndarray, np.ndarray]:
        """Network inputs x (B, T, 4) and mask (B, T, 4) for pens (B, T, 2) m: the pen observed
        throughout, the joints at the first ``hold_start`` frames where a start pose is known."""
        b, t, _ = pens.shape
        x = np.full((b, t, 4), 0.5)
        x[..., 2:] = self.normalizer.channels(slice(2, 4)).transform(pens)
        mask = np.zeros((b, t, 4))
        mask[..., 2:] = 1.0
        k = min(int(self.recognition.hold_start), t)
        for i, q in enumerate(starts):
            if q is not None:
                x[i, :k, :2] = self.normalizer.channels(slice(0, 2)).transform(q)
                mask[i, :k, :2] = 1.0
        return x, mask

    def _initial_guess(self, x: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Recognition's start for inputs x (B, T, 4) with mask, (B, n_fast) and (B, n_slow):
        the mean learned initial state ("mean"), or for each trajectory the learned initial state
        whose free run under the same inputs has the lowest recognition loss ("nearest")."""
        sd = self.net.state_dict()
        f = np.asarray(sd["u0_fast"], dtype=np.float64)
        s = np.asarray(sd["u0_slow"], dtype=np.float64)
        b = len(x)
        if self.recognition.initial_guess == "mean":
            return np.repeat(f.mean(axis=0, keepdims=True), b, 0), np.repeat(s.mean(axis=0, keepdims=True), b, 0)
        n = len(f)
        check_memory(f"the nearest initial guess of {b} × {n} trajectories", b * n * x.shape[1] * _BYTES_PER_FRAME)
        xs, ms = np.repeat(x, n, axis=0), np.repeat(mask, n, axis=0)
        y = np.asarray(self._generate(np.tile(f, (b, 1)), np.tile(s, (b, 1)), xs, ms).outputs, dtype=np.float64)
        err = (((y[:, 1:] - xs[:, 1:]) ** 2) * ms[:, 1:]).sum(axis=(1, 2)).reshape(b, n)
        best = np.argmin(err, axis=1)
        return f[best], s[best]

    def recognize(self, trajectories: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Step 2 for pen trajectories (B, T, 2) or (T, 2), metres.

        Returns (u0_fast (B, n_fast), u0_slow (B, n_slow), loss (B,) per trajectory in network
        units², the mean squared pen error of the recognized states' free run).
        """
        pens = _check_trajectories(trajectories)
        starts = [self.start_pose(p[0]) for p in pens]
        return self._recognize(pens, starts)

    def _recognize(
        self, pens: np.ndarray, starts: Sequence[np.ndarray | None]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rs = self.recognition
        rs.validate()
        x, mask = self._inputs(pens, starts)
        f0, s0 = self._initial_guess(x, mask)
        rec = self.net.recognize(
            x,
            mask=mask,
            closed_loop=rs.closed_loop,
            n_iterations=int(rs.n_iterations),
            infer=rs.infer,
            u0_fast=f0,
            u0_slow=s0,
            optimizer=rs.optimizer,
            progress=False,
        )
        u0f = np.asarray(rec.u0_fast, dtype=np.float64)
        u0s = np.asarray(rec.u0_slow, dtype=np.float64)
        y = self._generate(u0f, u0s, x, mask).outputs
        loss = np.mean((y[:, 1:, 2:] - x[:, 1:, 2:]) ** 2, axis=(1, 2))
        return u0f, u0s, loss

    def _generate(self, u0f: np.ndarray, u0s: np.ndarray, x: np.ndarray, mask: np.ndarray) -> MTRNNOutput:
        return self.net.generate(u0f, u0s, x.shape[1], x=x, mask=mask, closed_loop=self.recognition.closed_loop)

    def generate(
        self, u0_fast: np.ndarray, u0_slow: np.ndarray, trajectories: npt.ArrayLike
    ) -> tuple[np.ndarray, np.ndarray]:
        """Step 3: (joint commands (B, T, 2) rad, predicted pen (B, T, 2) m) from initial states
        (B, n_fast) and (B, n_slow) for the shown ``trajectories`` (B, T, 2) m.

        Frame 0 repeats frame 1 (y_0 is the untrained constant output of the initial state).
        """
        pens = _check_trajectories(trajectories)
        starts = [self.start_pose(p[0]) for p in pens]
        commands, predicted, _ = self._commands(np.atleast_2d(u0_fast), np.atleast_2d(u0_slow), pens, starts)
        return commands, predicted

    def _commands(
        self, u0f: np.ndarray, u0s: np.ndarray, pens: np.ndarray, starts: Sequence[np.ndarray | None]
    ) -> tuple[np.ndarray, np.ndarray, MTRNNOutput]:
        x, mask = self._inputs(pens, starts)
        out = self._generate(u0f, u0s, x, mask)
        y = np.array(out.outputs, dtype=np.float64)
        y[:, 0] = y[:, 1]
        phys = self.normalizer.inverse(y)
        return phys[..., :2], phys[..., 2:], out

    # --- Step 4 and 5 -------------------------------------------------------------------------

    def execute(self, commands: np.ndarray, *, start: np.ndarray | None = None, seed: int = 0) -> Execution:
        """Step 4: run joint commands (T, 2) rad on the arm from the pose ``start`` (2,) rad
        (default the first command), motor noise seeded by ``seed``."""
        return self.arm.execute(commands, motor=self.motor, tablet=self.tablet, seed=seed, start=start)

    def draw(self, trajectory: npt.ArrayLike, *, seed: int = 0, name: str | None = None) -> Attempt:
        """Steps 2–5 for one pen trajectory (T, 2) metres; ``name`` a shape name (for corner
        sharpness) or None. The motor noise of the execution is seeded by ``seed``."""
        pen = _check_trajectories(trajectory)
        if pen.shape[0] != 1:
            raise ShapeError(f"draw takes one trajectory (T, 2); use draw_all for a batch of {pen.shape[0]}")
        return self.draw_all({name: pen[0]} if name is not None else [pen[0]], seed=seed)[0]

    def draw_all(
        self, trajectories: Mapping[str, np.ndarray] | Sequence[np.ndarray] | np.ndarray, *, seed: int = 0
    ) -> list[Attempt]:
        """Steps 2–5 for several trajectories of the same length at once (recognition batched).

        ``trajectories`` maps shape names to (T, 2) paths, or is a sequence / (B, T, 2) array of
        user paths (names None). Trajectory i is executed with the motor seed
        ``derive_seed(seed, "execution", i)``.
        """
        names: list[str | None]
        if isinstance(trajectories, Mapping):
            names = [canonical_name(n) for n in trajectories]
            paths = [real_array(v, f"trajectory {n!r}") for n, v in zip(names, trajectories.values(), strict=True)]
            if not paths:
                raise ShapeError("no trajectories given: expected at least one (T, 2) pen trajectory")
            if len({p.shape for p in paths}) > 1:
                raise ShapeError(
                    f"trajectories drawn together must have the same shape, got {sorted({p.shape for p in paths})}"
                )
            pens = _check_trajectories(np.stack(paths))
        else:
            pens = _check_trajectories(np.asarray(trajectories, dtype=np.float64))
            names = [None] * len(pens)
        starts = [self.start_pose(p[0]) for p in pens]
        u0f, u0s, loss = self._recognize(pens, starts)
        commands, predicted, out = self._commands(u0f, u0s, pens, starts)
        slow = np.asarray(out.slow, dtype=np.float64)
        fast = np.asarray(out.fast, dtype=np.float64)
        attempts = []
        targets = lead_commands(commands, self.recognition.command_lead)
        for i, name in enumerate(names):
            q0 = starts[i]
            start = commands[i, 0] if q0 is None else q0
            ex = self.execute(targets[i], start=start, seed=derive_seed(seed, "execution", i))
            attempts.append(
                Attempt(
                    name=name,
                    demonstration=pens[i],
                    u0_fast=u0f[i],
                    u0_slow=u0s[i],
                    recognition_loss=float(loss[i]),
                    commands=commands[i],
                    predicted_pen=predicted[i],
                    joints=np.asarray(ex.joints, dtype=np.float64),
                    pen=np.asarray(ex.pen, dtype=np.float64),
                    reading=np.asarray(ex.reading, dtype=np.float64),
                    in_proximity=np.asarray(ex.in_proximity, dtype=np.bool_),
                    start_joints=start,
                    slow=slow[i],
                    fast=fast[i],
                    commanded_pen=self.arm.forward(commands[i]),
                ).score()
            )
        return attempts

    # --- Step 6 -------------------------------------------------------------------------------

    def retrain(
        self,
        x: np.ndarray,
        mask: np.ndarray,
        u0_fast: np.ndarray,
        u0_slow: np.ndarray,
        settings: RetrainSettings,
        *,
        callback: Callable[[int, float], bool | None] | None = None,
    ) -> np.ndarray:
        """Retrain the self-model on x (S, T, 4) with mask, starting its per-sequence initial
        states from u0_fast (S, n_fast) / u0_slow (S, n_slow); returns the loss history (updates,)."""
        self.net.set_initial_states(u0_fast, u0_slow)
        before = len(self.net.history_)
        self.net.fit(
            x,
            mask=mask,
            closed_loop=settings.closed_loop,
            n_updates=int(settings.n_updates),
            optimizer=settings.optimizer,
            progress=False,
            callback=callback,
        )
        return np.asarray(self.net.history_, dtype=np.float64)[before:]

    # --- persistence --------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """Everything but the weights, JSON-ready."""
        return {
            "normalizer": self.normalizer.to_dict(),
            "arm": self.arm.to_dict(),
            "motor": None if self.motor is None else self.motor.to_dict(),
            "tablet": None if self.tablet is None else self.tablet.to_dict(),
            "recognition": self.recognition.to_dict(),
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the agent (model, normalizer, arm/motor/tablet settings) to one ``.npz`` file,
        atomically: the MTRNN's own file as the ``model`` bytes, the rest as metadata."""
        model = io.BytesIO()
        self.net.save(model)
        arrays = {"model": np.frombuffer(model.getvalue(), dtype=np.uint8)}
        save_versioned_npz(path, arrays, format=AGENT_FORMAT, version=AGENT_VERSION, meta=self.to_dict())
        return Path(path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> DrawingAgent:
        """Read an agent written by :meth:`save`; anything else raises :class:`~devdraw.FormatError`."""
        arrays, meta = load_versioned_npz(path, format=AGENT_FORMAT, version=AGENT_VERSION)
        try:
            net = MTRNN.load(io.BytesIO(arrays["model"].tobytes()))
            return cls(
                net,
                Normalizer.from_dict(meta["normalizer"]),
                NaoArm.from_dict(meta["arm"]),
                motor=None if meta["motor"] is None else MotorModel.from_dict(meta["motor"]),
                tablet=None if meta["tablet"] is None else PenTablet.from_dict(meta["tablet"]),
                recognition=RecognitionSettings.from_dict(meta["recognition"]),
            )
        except (KeyError, TypeError, AttributeError, OverflowError, ValueError) as e:
            # ValueError covers devdraw's ConfigError, ShapeError and NonFiniteError: settings that do not fit.
            raise FormatError(f"{os.fspath(path)} is not a consistent devdraw drawing agent: {e}") from e


@dataclass
class RoundResult:
    """One round of Steps 2–7: the attempts (in demonstration order), the indices kept for
    retraining (``selected``), and the retraining loss history (empty after the last round)."""

    round: int
    attempts: list[Attempt]
    selected: np.ndarray
    retrain_history: np.ndarray = field(default_factory=lambda: np.empty(0))


def _retrain(
    agent: DrawingAgent,
    chosen: Sequence[Attempt],
    kept: list[tuple[np.ndarray, np.ndarray]],
    babbling_x: np.ndarray,
    babbling_mask: np.ndarray,
    settings: RetrainSettings,
) -> np.ndarray:
    """Step 6: add the ``chosen`` attempts to the ``kept`` experiences (x, mask) (emptied first
    unless ``settings.accumulate``) and retrain the agent on babbling + ``kept``; returns the loss
    history. The model's initial-state table is [babbling rows, kept experiences' rows] in the
    order of ``kept``; new experiences start from the states that recognized them."""
    sd = agent.net.state_dict()
    n_rows = len(babbling_x) + (len(kept) if settings.accumulate else 0)
    u0f = [np.asarray(sd["u0_fast"], dtype=np.float64)[:n_rows]]
    u0s = [np.asarray(sd["u0_slow"], dtype=np.float64)[:n_rows]]
    if not settings.accumulate:
        kept.clear()
    for a in chosen:
        kept.append(a.experience(agent.normalizer))
        u0f.append(a.u0_fast[None])
        u0s.append(a.u0_slow[None])
    x = np.concatenate([babbling_x, *[xe[None] for xe, _ in kept]])
    m = np.concatenate([babbling_mask, *[me[None] for _, me in kept]])
    return agent.retrain(x, m, np.concatenate(u0f), np.concatenate(u0s), settings)


def incremental_imitation(
    agent: DrawingAgent,
    demonstrations: Mapping[str, np.ndarray],
    babbling_x: np.ndarray,
    babbling_mask: np.ndarray,
    *,
    rounds: int = 3,
    retrain: RetrainSettings | None = None,
    seed: int = 0,
    on_round: Callable[[RoundResult], object] | None = None,
) -> list[RoundResult]:
    """Steps 2–7 for ``rounds`` rounds; the agent's model is retrained in place between rounds.

    ``babbling_x`` / ``babbling_mask`` (S, T, 4) are the Phase-1 data the model was trained on
    (its current per-sequence initial states are kept for them). Round r draws every
    demonstration with the seed ``derive_seed(seed, "round", r)`` (see :meth:`DrawingAgent.draw_all`
    for each execution's); after every round but the last it keeps the medial experiences and
    retrains (Step 6). ``on_round`` is called with each finished round.
    """
    if int(rounds) < 1:
        raise ConfigError(f"rounds must be ≥ 1, got {rounds}")
    retrain = retrain or RetrainSettings()
    n_states = np.asarray(agent.net.state_dict()["u0_fast"]).shape[0]
    if n_states != len(babbling_x):
        raise ShapeError(f"the model holds {n_states} initial states, babbling has {len(babbling_x)} sequences")
    kept: list[tuple[np.ndarray, np.ndarray]] = []
    results: list[RoundResult] = []
    for r in range(int(rounds)):
        attempts = agent.draw_all(demonstrations, seed=derive_seed(seed, "round", r))
        selected = select_medial([a.error_prediction for a in attempts], low=retrain.low, high=retrain.high)
        result = RoundResult(round=r, attempts=attempts, selected=selected)
        if r < int(rounds) - 1:
            result.retrain_history = _retrain(
                agent, [attempts[i] for i in selected], kept, babbling_x, babbling_mask, retrain
            )
        results.append(result)
        if on_round is not None:
            on_round(result)
    return results
