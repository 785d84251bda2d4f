"""Paper 2's Table 2 (which combinations the MTRNN trains on) and the training-sequence builder.

Table 2 — the object manipulated in each trained (action, positional relation) cell; the other ten
of the twenty combinations are never trained::

                 120°   150°   180°   210°   240°
    move-side     C      W      C      W      C        C = chick, W = watering-can
    move-up       W      C      W      C      W

A training sequence (section 3.3.2) joins four imitative interaction cycles drawn at random (with
repeats) from the trained combinations, each followed — except the last — by a hold of 5–30 steps
in which the robot keeps its pose: the last frame of the cycle is repeated. A frame is whatever
the caller gives per step (the 10 scaled joints and the 10 CAE features for the MTRNN).

:func:`shuffle_demonstrations` breaks the link between a cycle's demonstration and the rest of it,
for the control network trained on such cycles.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from devdraw.errors import ConfigError, NonFiniteError, ShapeError
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import ACTIONS, PHASES, TRAINED_POSITIONS, parse_action, parse_object, parse_position

__all__ = [
    "TABLE2",
    "SPLITS",
    "HOLD",
    "is_trained",
    "trained_combinations",
    "untrained_combinations",
    "combination_key",
    "SequenceSet",
    "build_sequences",
    "shuffle_demonstrations",
]

TABLE2: dict[tuple[str, float], str] = {
    ("move-side", 120.0): "chick",
    ("move-side", 150.0): "watering-can",
    ("move-side", 180.0): "chick",
    ("move-side", 210.0): "watering-can",
    ("move-side", 240.0): "chick",
    ("move-up", 120.0): "watering-can",
    ("move-up", 150.0): "chick",
    ("move-up", 180.0): "watering-can",
    ("move-up", 210.0): "chick",
    ("move-up", 240.0): "watering-can",
}
"""Table 2: (action, positional relation in degrees) → the object whose cycles the MTRNN trains on."""

SPLITS: tuple[str, ...] = ("trained", "untrained", "mixed", "all")
"""How :func:`build_sequences` draws its cycles: only Table 2's combinations; only the others;
any, with at least one untrained cycle per sequence; any."""

HOLD: tuple[int, int] = (5, 30)
"""Hold between two joined cycles, steps (inclusive range)."""

HOLD_PHASE = len(PHASES)
"""The phase code :class:`SequenceSet` gives hold steps (padding is −1)."""


def is_trained(object: str, action: str, position: float) -> bool:
    """Whether Table 2 trains this combination (held-out relations are never trained)."""
    obj, act, pos = parse_object(object), parse_action(action), parse_position(position)
    return TABLE2.get((act, pos)) == obj


def trained_combinations() -> list[tuple[str, str, float]]:
    """The ten trained (object, action, position) combinations, in Table 2's order."""
    return [(obj, act, pos) for (act, pos), obj in TABLE2.items()]


def untrained_combinations(positions: Sequence[float] = TRAINED_POSITIONS) -> list[tuple[str, str, float]]:
    """The (object, action, position) combinations at ``positions`` that Table 2 does not train."""
    return [(o, a, float(p)) for a in ACTIONS for p in positions for o in OBJECTS if not is_trained(o, a, p)]


def combination_key(label: Mapping[str, Any]) -> tuple[str, str, float]:
    """(object, action, position) of a dataset label dict."""
    return (parse_object(label["object"]), parse_action(label["action"]), parse_position(label["position"]))


@dataclass(frozen=True)
class SequenceSet:
    """Joined sequences, padded to one length.

    ``x`` (S, T, n) float32 frames (after its last real step a sequence repeats its last frame);
    ``mask`` (S, T, n) float32, 1 on real steps, 0 on padding (the MTRNN's per-frame mask);
    ``lengths`` (S,) real steps; ``cycles`` (S, K) the source index of each joined cycle;
    ``starts`` (S, K) the step where each cycle begins; ``holds`` (S, K − 1) hold lengths;
    ``phase`` (S, T) int8: 0–3 the phase of :data:`~devdraw.viewpoint.world.tasks.PHASES`, 4 a hold,
    −1 padding; ``trained`` (S, K) bool, whether each cycle's combination is in Table 2;
    ``cycle_length`` steps of one cycle; ``split`` how the cycles were drawn.
    """

    x: np.ndarray
    mask: np.ndarray
    lengths: np.ndarray
    cycles: np.ndarray
    starts: np.ndarray
    holds: np.ndarray
    phase: np.ndarray
    trained: np.ndarray
    cycle_length: int
    split: str

    def __len__(self) -> int:
        return len(self.x)

    def cycle_frames(self, s: int, k: int) -> np.ndarray:
        """The frames (cycle_length, n) of the k-th cycle of sequence s."""
        a = int(self.starts[s, k])
        return self.x[s, a : a + self.cycle_length]

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Everything as arrays (for ``np.savez``); :meth:`from_arrays` inverts it."""
        return {
            "x": self.x,
            "mask": self.mask,
            "lengths": self.lengths,
            "cycles": self.cycles,
            "starts": self.starts,
            "holds": self.holds,
            "phase": self.phase,
            "trained": self.trained,
            "cycle_length": np.array(self.cycle_length),
            "split": np.array(self.split),
        }

    @classmethod
    def from_arrays(cls, d: Mapping[str, np.ndarray], *, prefix: str = "") -> SequenceSet:
        """Inverse of :meth:`to_arrays` (keys optionally under ``prefix``)."""
        g = {k: d[prefix + k] for k in ("x", "mask", "lengths", "cycles", "starts", "holds", "phase", "trained")}
        return cls(**g, cycle_length=int(d[prefix + "cycle_length"]), split=str(d[prefix + "split"]))


def build_sequences(
    frames: np.ndarray,
    labels: Sequence[Mapping[str, Any]],
    *,
    n_sequences: int = 100,
    tasks_per_sequence: int = 4,
    hold: tuple[int, int] = HOLD,
    split: str = "trained",
    phases: np.ndarray | None = None,
    seed: int = 0,
    instances: Sequence[int] | None = None,
) -> SequenceSet:
    """Join recorded cycles into sequences (section 3.3.2).

    ``frames`` (N, T, n): one row per recorded cycle (e.g. 10 scaled joints + 10 CAE features);
    ``labels`` N dicts with ``object``, ``action``, ``position`` (a dataset's labels); ``phases``
    (T,) the phase index of each step (default: none known, all 0). Each sequence draws
    ``tasks_per_sequence`` cycles: first a combination uniformly among those of ``split`` present
    in ``labels`` (:data:`SPLITS`; for ``"mixed"`` one random slot draws an untrained combination,
    the others any), then one of its recordings uniformly; between two cycles a hold of
    ``hold[0]…hold[1]`` steps repeats the last frame. ``instances`` (default all): the cycles it
    may draw from (``cycles`` still index ``frames``). Same inputs and ``seed``, same sequences.
    Raises :class:`~devdraw.ConfigError` when the split has nothing to draw from (e.g. trained
    sequences from a dataset of untrained combinations only).
    """
    x = np.asarray(frames)
    if x.ndim != 3 or 0 in x.shape:
        raise ShapeError(f"frames must be (cycles, steps, width) and non-empty, got shape {x.shape}")
    if not np.issubdtype(x.dtype, np.number):
        raise ShapeError(f"frames must be numeric, got {x.dtype}")
    if not np.all(np.isfinite(x)):
        raise NonFiniteError("frames hold NaN or infinity")
    if len(labels) != len(x):
        raise ShapeError(f"{len(labels)} labels for {len(x)} cycles")
    if split not in SPLITS:
        raise ConfigError(f"split must be one of {SPLITS}, got {split!r}")
    if isinstance(n_sequences, bool) or int(n_sequences) < 1 or int(tasks_per_sequence) < 1:
        raise ConfigError(f"n_sequences and tasks_per_sequence must be >= 1, got {n_sequences}, {tasks_per_sequence}")
    lo, hi = (int(h) for h in hold)
    if lo < 0 or hi < lo:
        raise ConfigError(f"hold must be a range (min, max) with 0 <= min <= max, got {hold}")
    n_cycles, t_cycle, width = x.shape
    ph = np.zeros(t_cycle, dtype=np.int8) if phases is None else np.asarray(phases, dtype=np.int8)
    if ph.shape != (t_cycle,):
        raise ShapeError(f"phases must have shape ({t_cycle},), got {ph.shape}")

    keys = [combination_key(lab) for lab in labels]
    trained_flags = np.array([is_trained(*key) for key in keys])
    allowed = range(len(keys)) if instances is None else sorted({int(i) for i in instances})
    if instances is not None and (not allowed or allowed[0] < 0 or allowed[-1] >= len(keys)):
        raise ConfigError(
            f"instances must be a non-empty set of cycle indices in [0, {len(keys)}), got {len(allowed)} of them"
        )
    by_combo: dict[tuple[str, str, float], list[int]] = {}
    for i in allowed:
        by_combo.setdefault(keys[i], []).append(i)
    combos = list(by_combo)
    trained_c = [c for c in combos if is_trained(*c)]
    untrained_c = [c for c in combos if not is_trained(*c)]
    pools = {"trained": trained_c, "untrained": untrained_c, "mixed": combos, "all": combos}
    pool = pools[split]
    if not pool or (split == "mixed" and not untrained_c):
        have = "untrained" if not trained_c else "trained"
        raise ConfigError(
            f"cannot draw {split!r} sequences: the {len(combos)} combinations given are all {have} "
            f"(Table 2 trains {len(TABLE2)} of the 20)"
        )

    rng = np.random.default_rng(seed)
    s_n, k_n = int(n_sequences), int(tasks_per_sequence)
    cycles = np.empty((s_n, k_n), dtype=np.int64)
    holds = rng.integers(lo, hi + 1, size=(s_n, max(k_n - 1, 0))) if k_n > 1 else np.zeros((s_n, 0), np.int64)
    for s in range(s_n):
        forced = int(rng.integers(0, k_n)) if split == "mixed" else -1
        for k in range(k_n):
            choices = untrained_c if k == forced else pool
            combo = choices[int(rng.integers(0, len(choices)))]
            recs = by_combo[combo]
            cycles[s, k] = recs[int(rng.integers(0, len(recs)))]
    lengths = k_n * t_cycle + holds.sum(axis=1)
    t_max = int(lengths.max())
    out = np.empty((s_n, t_max, width), dtype=np.float32)
    mask = np.zeros((s_n, t_max, width), dtype=np.float32)
    phase = np.full((s_n, t_max), -1, dtype=np.int8)
    starts = np.empty((s_n, k_n), dtype=np.int64)
    for s in range(s_n):
        t = 0
        for k in range(k_n):
            starts[s, k] = t
            out[s, t : t + t_cycle] = x[cycles[s, k]]
            phase[s, t : t + t_cycle] = ph
            t += t_cycle
            if k < k_n - 1:
                h = int(holds[s, k])
                out[s, t : t + h] = x[cycles[s, k], -1]
                phase[s, t : t + h] = HOLD_PHASE
                t += h
        mask[s, :t] = 1.0
        out[s, t:] = out[s, t - 1]
    return SequenceSet(
        x=out,
        mask=mask,
        lengths=lengths.astype(np.int64),
        cycles=cycles,
        starts=starts,
        holds=holds.astype(np.int64),
        phase=phase,
        trained=trained_flags[cycles],
        cycle_length=t_cycle,
        split=split,
    )


def shuffle_demonstrations(frames: np.ndarray, instances: Sequence[int], *, demo_steps: int, seed: int) -> np.ndarray:
    """A copy of ``frames`` (N, T, n) in which each cycle of ``instances`` has, over its first
    ``demo_steps`` steps (the demonstration phase), the demonstration of another cycle of
    ``instances``: a uniformly random permutation of their demonstrations (seeded by ``seed``), so
    that which demonstration a cycle carries says nothing about its hand-over, imitation and
    pass-back (a cycle may by chance keep its own, or get one of its own combination, as often as
    the permutation gives it). Every other step and every cycle outside ``instances`` is unchanged.
    For the control network that learns the rest of the cycle without the demonstration that
    caused it: if its imitation is as good as the real network's, the real network does not need
    to read the demonstration."""
    x = np.asarray(frames)
    if x.ndim != 3 or 0 in x.shape:
        raise ShapeError(f"frames must be (cycles, steps, width) and non-empty, got shape {x.shape}")
    idx = np.array(sorted({int(i) for i in instances}), dtype=np.int64)
    if idx.size < 2 or idx[0] < 0 or idx[-1] >= len(x):
        raise ConfigError(f"instances must be at least two cycle indices in [0, {len(x)}), got {idx.size} of them")
    n = int(demo_steps)
    if not 1 <= n < x.shape[1]:
        raise ConfigError(f"demo_steps must lie in [1, {x.shape[1]}), got {demo_steps}")
    perm = np.random.default_rng(seed).permutation(idx.size)
    out = x.copy()
    out[idx, :n] = x[idx[perm], :n]
    return out
