"""The visual decision: the generated visual features, decoded through the CAE, set against the
mean recorded images of each (object, action).

- :func:`visual_steps`: the steps of the imitation phase it compares.
- :class:`VisualTemplates`: the mean recorded images of each (object, action) over the CAE's
  training cycles; a decided cycle is left out of its own template.
- :class:`VisualDecider`: decodes (through a :class:`Decoder`, the CAE) and decides with a margin
  (:func:`~.evaluation.decisions.decide_with_margin`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from devdraw.errors import ConfigError, ShapeError
from devdraw.viewpoint.learning.evaluation.cycles import (
    VISION_COLUMNS,
    EvaluationCycles,
    _unit,
    cycle_id,
    phase_bounds,
)
from devdraw.viewpoint.learning.evaluation.decisions import DECISION_RATIO, MarginDecision, decide_with_margin
from devdraw.viewpoint.learning.results import DecisionInfo
from devdraw.viewpoint.learning.training import N_JOINTS
from devdraw.viewpoint.world import tasks
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS

__all__ = ["Decoder", "visual_steps", "VisualTemplates", "VisualDecider"]


class Decoder(Protocol):
    """What the visual decision needs of the CAE: features (..., F) → images (..., H, W, C) in [−1, 1]."""

    def decode(self, features: np.ndarray, *, batch_size: int = ...) -> np.ndarray: ...


def visual_steps(phase_steps: Sequence[int], stride: int) -> np.ndarray:
    """The steps (n',) of a cycle the visual decision compares: the imitation phase, every
    ``stride``-th step from its first."""
    if isinstance(stride, bool) or int(stride) < 1:
        raise ConfigError(f"the visual decision's stride must be >= 1, got {stride!r}")
    nd, npass, ni, _ = phase_bounds(phase_steps)
    return np.arange(nd + npass, nd + npass + ni, int(stride))


@dataclass(frozen=True, eq=False)
class VisualTemplates:
    """The recorded images of each (object, action) over the robot's imitation: ``sums``
    (K, n', H, W, C) float64 of the images in [−1, 1] at ``steps`` (n', every ``stride``-th step
    of the imitation) of the ``counts`` (K,)
    training cycles of ``keys`` (every relation: the robot's own view while it imitates does not
    depend on where the demonstrator sat); ``members`` maps each summed cycle's :func:`cycle_id`
    to (its key's index, its index in ``images``), the recordings (N, T, H, W, C) uint8 it came
    from, so that a cycle being decided is left out of its own template (:meth:`template`)."""

    keys: list[tuple[str, str]]
    stride: int
    steps: np.ndarray
    sums: np.ndarray
    counts: np.ndarray
    members: dict[tuple[str, str, str, float, int], tuple[int, int]]
    images: np.ndarray
    means: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "means",
            (self.sums / np.maximum(self.counts, 1).reshape(-1, *[1] * (self.sums.ndim - 1))).astype(np.float32),
        )

    @classmethod
    def of(
        cls,
        images: np.ndarray,
        labels: Sequence[Mapping[str, Any]],
        instances: Sequence[int],
        phase_steps: Sequence[int],
        *,
        stride: int = 1,
    ) -> VisualTemplates:
        """The templates of the training cycles ``instances`` of a dataset (its ``images`` (N, T,
        H, W, C) uint8 and ``labels``): the CAE's training recordings at the trained relations
        (:func:`~.training.cae_split`), never the recordings kept back or the held-out relations.
        Each (object, action) needs two cycles, so that one left out leaves a template."""
        x = np.asarray(images) if not isinstance(images, np.ndarray) else images
        if x.ndim != 5 or x.dtype != np.uint8:
            raise ShapeError(f"images must be uint8 (cycles, steps, H, W, C), got {x.dtype} {x.shape}")
        if len(labels) != len(x):
            raise ShapeError(f"{len(labels)} labels for {len(x)} recorded cycles")
        steps = visual_steps(phase_steps, stride)
        if x.shape[1] != sum(int(p) for p in phase_steps):
            raise ShapeError(f"cycles of {x.shape[1]} steps do not match phases {tuple(phase_steps)}")
        keys = [(o, a) for o in OBJECTS for a in ACTIONS]
        sums = np.zeros((len(keys), len(steps), *x.shape[2:]), dtype=np.float64)
        counts = np.zeros(len(keys), dtype=np.int64)
        members: dict[tuple[str, str, str, float, int], tuple[int, int]] = {}
        for i in instances:
            lab = labels[int(i)]
            k = keys.index((tasks.parse_object(lab["object"]), tasks.parse_action(lab["action"])))
            sums[k] += _unit(x[int(i)][steps])
            counts[k] += 1
            members[cycle_id(lab)] = (k, int(i))
        short = [f"{o}/{a}" for (o, a), n in zip(keys, counts, strict=True) if n < 2]
        if short:
            raise ConfigError(
                f"the visual templates need >= 2 training cycles per (object, action); {', '.join(short)} have fewer"
            )
        return cls(keys, int(stride), steps, sums, counts, members, x)

    def template(self, k: int, *, leave_out: tuple[str, str, str, float, int] | None = None) -> np.ndarray:
        """The mean image sequence (n', H, W, C) of key ``k``, without the cycle ``leave_out`` (a
        :func:`cycle_id`) when it is one of the key's."""
        member = self.members.get(leave_out) if leave_out is not None else None
        if member is not None and member[0] == k:
            own = _unit(self.images[member[1]][self.steps])
            return ((self.sums[k] - own) / (self.counts[k] - 1)).astype(np.float32)
        return self.means[k]

    def distances(self, images: np.ndarray, *, leave_out: tuple[str, str, str, float, int] | None = None) -> np.ndarray:
        """(K,) pixel MSE between ``images`` (n', H, W, C) in [−1, 1] and each key's template
        (leaving out ``leave_out``'s cycle, see :meth:`template`)."""
        y = np.asarray(images, dtype=np.float32)
        if y.shape != self.sums.shape[1:]:
            raise ShapeError(f"images must have shape {self.sums.shape[1:]} (the templates' steps), got {y.shape}")
        return np.array(
            [
                np.mean(np.square(y - self.template(k, leave_out=leave_out)), dtype=np.float64)
                for k in range(len(self.keys))
            ]
        )


class VisualDecider:
    """The visual decision: the generated visual features of the robot's imitation, at the
    templates' steps, decoded through ``decoder`` (the CAE) in batches of ``batch_size`` images,
    compared by pixel MSE with the :class:`VisualTemplates` of each (object, action); a cycle
    that trained the templates is compared with templates that leave it out. Counts what it
    decoded: ``decoded_images``, ``decode_seconds`` and ``compare_seconds`` over all its calls."""

    def __init__(self, decoder: Decoder, templates: VisualTemplates, *, batch_size: int = 500) -> None:
        if isinstance(batch_size, bool) or int(batch_size) < 1:
            raise ConfigError(f"batch_size must be >= 1, got {batch_size!r}")
        self.decoder = decoder
        self.templates = templates
        self.batch_size = int(batch_size)
        self.decoded_images = 0
        self.decode_seconds = 0.0
        self.compare_seconds = 0.0

    def distances(self, generated: np.ndarray, cycles: EvaluationCycles) -> np.ndarray:
        """(M, K) pixel MSE of each cycle's decoded generated imitation to each template; NaN for
        a cycle whose generated features are not finite."""
        g = np.asarray(generated)
        if g.ndim != 3 or g.shape[0] != len(cycles) or g.shape[2] <= N_JOINTS:
            raise ShapeError(f"generated frames must be ({len(cycles)}, steps, > {N_JOINTS}), got {g.shape}")
        steps = self.templates.steps
        feats = g[:, steps, VISION_COLUMNS].astype(np.float32)
        out = np.full((len(g), len(self.templates.keys)), np.nan)
        ok = [i for i in range(len(g)) if np.all(np.isfinite(feats[i]))]
        per_batch = max(1, self.batch_size // max(len(steps), 1))
        for s in range(0, len(ok), per_batch):
            idx = ok[s : s + per_batch]
            t0 = time.perf_counter()
            images = self.decoder.decode(feats[idx], batch_size=self.batch_size)
            self.decode_seconds += time.perf_counter() - t0
            self.decoded_images += len(idx) * len(steps)
            t0 = time.perf_counter()
            for j, i in enumerate(idx):
                out[i] = self.templates.distances(images[j], leave_out=cycle_id(cycles.labels[i]))
            self.compare_seconds += time.perf_counter() - t0
        return out

    def decide(
        self, generated: np.ndarray, cycles: EvaluationCycles, *, ratio: float = DECISION_RATIO
    ) -> MarginDecision:
        """:func:`decide_with_margin` on :meth:`distances`."""
        return decide_with_margin(self.distances(generated, cycles), self.templates.keys, ratio=ratio)

    def info(self, *, ratio: float = DECISION_RATIO) -> DecisionInfo:
        """The rule and what this decider decoded so far, for :class:`~.results.Imitation`."""
        t = self.templates
        return DecisionInfo(
            ratio=float(ratio),
            visual_stride=t.stride,
            visual_steps=len(t.steps),
            template_cycles={f"{o}/{a}": int(n) for (o, a), n in zip(t.keys, t.counts, strict=True)},
            decoded_images=self.decoded_images,
            decode_seconds=self.decode_seconds,
            compare_seconds=self.compare_seconds,
        )
