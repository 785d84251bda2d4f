"""The cycles the imitation test runs on, and where things sit in them.

- :data:`ARM_COLUMNS`, :data:`HEAD_COLUMNS`, :data:`VISION_COLUMNS`: a sensorimotor frame's channels
  (the ten joints, head first, then the CAE's visual features).
- :func:`phase_bounds`: the steps of a cycle's four phases (demonstration, passing, the robot's
  imitation, the passing back).
- :func:`cycle_id`: which recorded cycle a label names.
- :func:`conditions_of`, :class:`EvaluationCycles`: the trained relations' and the held-out
  relations' whole cycles, each with its imitation condition (:data:`~.results.CONDITIONS`) and
  where the passing left the toy.

Step indexing: ``outputs[:, t]`` predicts frame t, having consumed frames 0 … t − 1.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from devdraw.viewpoint.learning.sequences import combination_key, is_trained
from devdraw.viewpoint.learning.training import N_JOINTS, sensorimotor_frames
from devdraw.viewpoint.world.dataset import ViewpointDataset

__all__ = [
    "ARM_COLUMNS",
    "HEAD_COLUMNS",
    "VISION_COLUMNS",
    "phase_bounds",
    "cycle_id",
    "conditions_of",
    "EvaluationCycles",
]


ARM_COLUMNS = slice(2, 10)
"""Where the eight arm joints sit in a frame (after HeadYaw, HeadPitch)."""

HEAD_COLUMNS = slice(0, 2)
"""Where the two head joints (HeadYaw, HeadPitch) sit in a frame."""

VISION_COLUMNS = slice(N_JOINTS, None)
"""Where the visual features sit in a frame (after the ten joints)."""


def phase_bounds(phase_steps: Sequence[int]) -> tuple[int, int, int, int]:
    """(n_demo, n_pass, n_imit, n_back): the steps of the cycle's four phases."""
    nd, npass, ni, nb = (int(p) for p in phase_steps)
    return nd, npass, ni, nb


def _unit(images: np.ndarray) -> np.ndarray:
    """uint8 images in [0, 255] as float64 in [−1, 1] (the CAE's scale)."""
    return np.asarray(images, dtype=np.float64) / 127.5 - 1.0


def cycle_id(label: Mapping[str, Any]) -> tuple[str, str, str, float, int]:
    """Which recorded cycle a label names: (dataset, object, action, position, recording); a
    dataset's labels without ``dataset`` are ``"main"``'s."""
    return (
        str(label.get("dataset", "main")),
        str(label["object"]),
        str(label["action"]),
        float(label["position"]),
        int(label["recording"]),
    )


def conditions_of(labels: Sequence[Mapping[str, Any]], roles: Mapping[str, Sequence[int]] | None = None) -> list[str]:
    """The imitation condition (:data:`~.results.CONDITIONS`) of each evaluated cycle: ``labels``
    with ``dataset`` ``"main"`` (first, in the main dataset's order, so that ``roles`` from
    :func:`~.training.mtrnn_split` index them) or ``"heldout"``. See :meth:`EvaluationCycles.of`."""
    test = None if roles is None else {int(i) for i in roles["test"]}
    validation = set() if roles is None else {int(i) for i in roles["validation"]}
    out = []
    for i, lab in enumerate(labels):
        if lab["dataset"] == "heldout":
            out.append("heldout_relation")
        elif not is_trained(*combination_key(lab)):
            out.append("untrained_combination")
        elif test is None or i in test:
            out.append("trained_combination")
        else:
            out.append("validation" if i in validation else "seen_recording")
    return out


@dataclass(frozen=True)
class EvaluationCycles:
    """The whole cycles the imitation test runs on: the trained relations' recordings, then the
    held-out relations'. ``frames`` (M, T, 10 + F) the sensorimotor frames; ``labels`` M dataset
    labels with ``dataset`` (``"main"`` or ``"heldout"``) added; ``conditions`` M of
    :data:`~.results.CONDITIONS`; ``object_starts`` (M, 3) where the passing left the toy
    (metres), where the robot's imitation starts."""

    frames: np.ndarray
    labels: list[dict[str, Any]]
    conditions: list[str]
    object_starts: np.ndarray

    @classmethod
    def of(
        cls,
        main: ViewpointDataset,
        heldout: ViewpointDataset,
        features_main: np.ndarray,
        features_heldout: np.ndarray,
        *,
        roles: Mapping[str, Sequence[int]] | None = None,
    ) -> EvaluationCycles:
        """The cycles of both datasets, with their CAE features (N, T, F) each. ``roles`` (from
        :func:`~.training.mtrnn_split` of ``main``) names what the MTRNN made of each recording of a
        trained combination: its ``"test"`` recordings are the condition ``trained_combination``
        (new recordings), its ``"validation"`` ones ``validation`` and those it only trained on
        ``seen_recording``; without ``roles`` every such recording is ``trained_combination``
        (runs from before the split)."""
        frames = np.concatenate(
            [sensorimotor_frames(main, features_main), sensorimotor_frames(heldout, features_heldout)]
        )
        labels = [dict(lab, dataset="main") for lab in main.labels] + [
            dict(lab, dataset="heldout") for lab in heldout.labels
        ]
        conditions = conditions_of(labels, roles)
        nd, npass, _, _ = phase_bounds(main.config.phase_steps)
        starts = np.stack([inst.object_positions[nd + npass] for ds in (main, heldout) for inst in ds])
        return cls(frames, labels, conditions, starts)

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def position(self) -> np.ndarray:
        """(M,) float relations, degrees."""
        return np.array([lab["position"] for lab in self.labels])

    @property
    def action(self) -> np.ndarray:
        """(M,) object array of actions."""
        return np.array([lab["action"] for lab in self.labels], dtype=object)

    @property
    def object(self) -> np.ndarray:
        """(M,) object array of objects."""
        return np.array([lab["object"] for lab in self.labels], dtype=object)

    @property
    def on_trained(self) -> np.ndarray:
        """(M,) bool: recorded at a trained relation."""
        return np.array([lab["dataset"] == "main" for lab in self.labels])
