"""The imitation test's controls, run through the same cycles, decision and world check as the
real network: vision removed and head joints removed while observed (:func:`control_frames`: the
channels replaced by their mean over the training sequences, :func:`training_mean`), an untrained
network and a network trained on demonstrations shuffled between cycles
(:func:`control_imitation_rows`). :meth:`~.results.Evaluation.control_verdicts` sets their
summaries against the real network's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from devdraw.errors import ConfigError, ShapeError
from devdraw.mtrnn import MTRNNOutput
from devdraw.viewpoint.learning.evaluation.cycles import HEAD_COLUMNS, VISION_COLUMNS, EvaluationCycles
from devdraw.viewpoint.learning.evaluation.execution import Execution, reference_executions
from devdraw.viewpoint.learning.evaluation.imitation import imitate, imitation_rows
from devdraw.viewpoint.learning.evaluation.visual import VisualDecider
from devdraw.viewpoint.learning.models import SequenceNetwork
from devdraw.viewpoint.learning.results import ImitationRow
from devdraw.viewpoint.learning.sequences import SequenceSet
from devdraw.viewpoint.world.physics import CycleConfig

__all__ = [
    "INPUT_CONTROLS",
    "CONTROLS",
    "training_mean",
    "remove_channels",
    "control_frames",
    "control_imitation_rows",
]


INPUT_CONTROLS: dict[str, slice] = {"vision_removed": VISION_COLUMNS, "head_removed": HEAD_COLUMNS}
"""The controls that remove channels from the observed part of a cycle, and which channels:
``vision_removed`` the visual features, ``head_removed`` the two head joints (through which the
neck's tracking of the toy shows the action)."""

CONTROLS: tuple[str, ...] = (*INPUT_CONTROLS, "untrained_network", "demonstration_shuffled")
"""The controls the imitation test runs beside the real network, through the same cycles, decision
and world check: :data:`INPUT_CONTROLS` (the trained network fed cycles with channels replaced by
their training mean while observed), ``untrained_network`` (a network of the same sizes that
never trained, from the same mean-initial-state rule) and ``demonstration_shuffled`` (a network
trained like the real one on the same sequences with their demonstrations shuffled between
cycles, :func:`~.sequences.shuffle_demonstrations`, fed the unaltered cycles: what the rest of a
cycle alone teaches)."""


def training_mean(sequences: SequenceSet) -> np.ndarray:
    """(n,) float64: each channel's mean over the real (mask 1) steps of the training
    ``sequences`` — the frames the network trained on, holds included, never the test cycles."""
    x = np.asarray(sequences.x, dtype=np.float64)
    m = np.asarray(sequences.mask, dtype=np.float64)
    if x.ndim != 3 or m.shape != x.shape:
        raise ShapeError(f"sequences must have frames and mask of one shape (S, T, n), got {x.shape} and {m.shape}")
    weight = m.sum(axis=(0, 1))
    if np.any(weight <= 0):
        raise ShapeError("every channel needs at least one real training step for its mean")
    return (x * m).sum(axis=(0, 1)) / weight


def remove_channels(frames: np.ndarray, columns: slice, mean: np.ndarray, *, observe_steps: int) -> np.ndarray:
    """A copy of ``frames`` (M, T, n) whose ``columns`` hold their training ``mean`` ((n,), from
    :func:`training_mean`) at every step t < ``observe_steps``; the later steps (never fed to the
    network by :func:`imitate`) and the other channels are unchanged."""
    x = np.asarray(frames)
    mu = np.asarray(mean, dtype=np.float64)
    if x.ndim != 3:
        raise ShapeError(f"frames must be (cycles, steps, width), got shape {x.shape}")
    if mu.shape != (x.shape[2],):
        raise ShapeError(f"mean must have shape ({x.shape[2]},), one value per channel, got {mu.shape}")
    if not 1 <= int(observe_steps) <= x.shape[1]:
        raise ConfigError(f"observe_steps must lie in [1, {x.shape[1]}], got {observe_steps}")
    cols = np.arange(x.shape[2])[columns]
    if cols.size == 0:
        raise ShapeError(f"columns {columns} select no channel of frames {x.shape[2]} wide")
    out = x.copy()
    out[:, : int(observe_steps), cols] = mu[cols].astype(x.dtype)
    return out


def control_frames(name: str, frames: np.ndarray, mean: np.ndarray, *, observe_steps: int) -> np.ndarray:
    """The cycles ``frames`` as the input control ``name`` of :data:`INPUT_CONTROLS` feeds them:
    its channels replaced by their training ``mean`` while observed (:func:`remove_channels`)."""
    if name not in INPUT_CONTROLS:
        raise ConfigError(f"input control must be one of {', '.join(INPUT_CONTROLS)}, got {name!r}")
    return remove_channels(frames, INPUT_CONTROLS[name], mean, observe_steps=observe_steps)


def control_imitation_rows(
    net: SequenceNetwork,
    untrained: SequenceNetwork | None,
    cycles: EvaluationCycles,
    *,
    train_mean: np.ndarray,
    config: CycleConfig,
    observe_steps: int,
    closed_loop: float | np.ndarray = 1.0,
    untrained_output: MTRNNOutput | None = None,
    vision: VisualDecider | None = None,
    reference: Sequence[Execution] | None = None,
    shuffled: SequenceNetwork | None = None,
    sensor_steps: int | None = None,
) -> dict[str, list[ImitationRow]]:
    """Each control of :data:`CONTROLS` run through the real network's imitation test: the same
    ``cycles``, the same :func:`imitate` (``observe_steps``, ``sensor_steps``, ``closed_loop``;
    an input control replaces its channels while they are observed), decision and world
    check (:func:`imitation_rows`, scored against the unaltered recorded cycles). The input controls
    feed the trained ``net`` the cycles of :func:`control_frames` (``train_mean`` from
    :func:`training_mean` of the training sequences); ``untrained_network`` runs ``untrained``
    (``untrained_output``: its imitation, when already computed; left out where both are None:
    the nearest-neighbour recaller has no untrained form); ``demonstration_shuffled`` runs
    ``shuffled`` on the unaltered cycles (left out where ``shuffled`` is None); ``vision``: the
    visual decision the real network's rows had (:func:`imitation_rows`); ``reference``: the
    recorded joints' executions (:func:`reference_executions`, computed once here when not given).
    Rows per control name."""
    refs = reference_executions(cycles, config) if reference is None else list(reference)
    rows: dict[str, list[ImitationRow]] = {}
    for name in CONTROLS:
        if name == "demonstration_shuffled":
            if shuffled is None:
                continue
            out = imitate(
                shuffled,
                cycles.frames,
                config.phase_steps,
                observe_steps=observe_steps,
                sensor_steps=sensor_steps,
                closed_loop=closed_loop,
            )
        elif name == "untrained_network":
            if untrained_output is not None:
                out = untrained_output
            elif untrained is not None:
                out = imitate(
                    untrained,
                    cycles.frames,
                    config.phase_steps,
                    observe_steps=observe_steps,
                    sensor_steps=sensor_steps,
                    closed_loop=closed_loop,
                )
            else:
                continue
        else:
            removed = observe_steps if sensor_steps is None else sensor_steps  # head and vision: observed so long
            x = control_frames(name, cycles.frames, train_mean, observe_steps=removed)
            out = imitate(
                net,
                x,
                config.phase_steps,
                observe_steps=observe_steps,
                sensor_steps=sensor_steps,
                closed_loop=closed_loop,
            )
        rows[name] = imitation_rows(
            np.asarray(out.outputs, dtype=np.float64), cycles, config, vision=vision, reference=refs
        )
    return rows
