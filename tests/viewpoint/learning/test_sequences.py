"""Paper 2's Table 2 split and the training-sequence builder: holds, splits, determinism, errors."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw import ConfigError, NonFiniteError, ShapeError
from devdraw.viewpoint.learning.sequences import (
    HOLD_PHASE,
    TABLE2,
    SequenceSet,
    build_sequences,
    is_trained,
    trained_combinations,
    untrained_combinations,
)
from devdraw.viewpoint.world.tasks import ACTIONS, HELD_OUT_POSITIONS, OBJECTS, TRAINED_POSITIONS

T = 12  # steps of one toy cycle


def _cycles(recordings: int = 2, positions=TRAINED_POSITIONS) -> tuple[np.ndarray, list[dict]]:
    """One cycle per (object, action, position, recording); frame t of cycle i is (i, t, i + t/100)."""
    labels = [
        {"object": o, "action": a, "position": float(p), "recording": r}
        for o in OBJECTS
        for a in ACTIONS
        for p in positions
        for r in range(recordings)
    ]
    x = np.zeros((len(labels), T, 3), dtype=np.float32)
    for i in range(len(labels)):
        x[i, :, 0] = i
        x[i, :, 1] = np.arange(T)
        x[i, :, 2] = i + np.arange(T) / 100.0
    return x, labels


def test_table2_is_the_papers():
    assert len(TABLE2) == 10 and len(trained_combinations()) == 10
    assert len(untrained_combinations()) == 10
    # Row move-side: C W C W C; row move-up: W C W C W.
    side = [TABLE2[("move-side", p)] for p in TRAINED_POSITIONS]
    up = [TABLE2[("move-up", p)] for p in TRAINED_POSITIONS]
    assert side == ["chick", "watering-can", "chick", "watering-can", "chick"]
    assert up == ["watering-can", "chick", "watering-can", "chick", "watering-can"]
    assert is_trained("chick", "move-side", 150.0) is False  # Fig. 6's untrained pattern
    assert is_trained("chick", "move_side", 120) is True
    assert not any(is_trained(o, a, p) for o in OBJECTS for a in ACTIONS for p in HELD_OUT_POSITIONS)
    both = set(trained_combinations()) | set(untrained_combinations())
    assert len(both) == 20


def test_sequences_join_four_trained_cycles_with_holds():
    x, labels = _cycles()
    s = build_sequences(x, labels, n_sequences=30, seed=3, phases=np.repeat(np.arange(4), 3))
    assert isinstance(s, SequenceSet) and len(s) == 30 and s.split == "trained"
    assert s.cycles.shape == (30, 4) and s.holds.shape == (30, 3)
    assert s.holds.min() >= 5 and s.holds.max() <= 30
    assert s.trained.all()
    for seq in range(30):
        for k in range(4):
            lab = labels[s.cycles[seq, k]]
            assert is_trained(lab["object"], lab["action"], lab["position"])
            np.testing.assert_array_equal(s.cycle_frames(seq, k), x[s.cycles[seq, k]])
        for k in range(3):
            # the hold repeats the last frame of the cycle before it: the robot keeps its pose
            a = s.starts[seq, k] + T
            b = s.starts[seq, k + 1]
            assert b - a == s.holds[seq, k]
            np.testing.assert_array_equal(s.x[seq, a:b], np.repeat(x[s.cycles[seq, k], -1:], b - a, axis=0))
            assert (s.phase[seq, a:b] == HOLD_PHASE).all()
        n = s.lengths[seq]
        assert n == 4 * T + s.holds[seq].sum()
        assert (s.mask[seq, :n] == 1).all() and (s.mask[seq, n:] == 0).all()
        assert (s.phase[seq, n:] == -1).all()
        assert list(s.phase[seq, s.starts[seq, 0] : s.starts[seq, 0] + T]) == [0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3]
    # every trained combination gets drawn, repeats happen
    drawn = {tuple(labels[i][k] for k in ("object", "action", "position")) for i in s.cycles.ravel()}
    assert drawn == set(trained_combinations())


def test_other_splits():
    x, labels = _cycles()
    un = build_sequences(x, labels, n_sequences=20, split="untrained", seed=1)
    assert not un.trained.any()
    mixed = build_sequences(x, labels, n_sequences=40, split="mixed", seed=1)
    assert (~mixed.trained).any(axis=1).all()
    assert mixed.trained.any()  # the other slots draw from all twenty
    held_x, held_labels = _cycles(1, HELD_OUT_POSITIONS)
    allh = build_sequences(held_x, held_labels, n_sequences=5, split="all", tasks_per_sequence=2, hold=(0, 0))
    assert allh.holds.shape == (5, 1) and (allh.holds == 0).all() and (allh.lengths == 2 * T).all()


def test_determinism_and_round_trip():
    x, labels = _cycles()
    a = build_sequences(x, labels, n_sequences=8, seed=5)
    b = build_sequences(x, labels, n_sequences=8, seed=5)
    c = build_sequences(x, labels, n_sequences=8, seed=6)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.cycles, b.cycles)
    assert not np.array_equal(a.cycles, c.cycles) or not np.array_equal(a.holds, c.holds)
    back = SequenceSet.from_arrays({f"p/{k}": v for k, v in a.to_arrays().items()}, prefix="p/")
    np.testing.assert_array_equal(back.x, a.x)
    assert back.cycle_length == T and back.split == "trained"


def test_clear_errors():
    x, labels = _cycles()
    untrained_only = [
        i for i, lab in enumerate(labels) if not is_trained(lab["object"], lab["action"], lab["position"])
    ]
    with pytest.raises(ConfigError, match="untrained"):
        build_sequences(x[untrained_only], [labels[i] for i in untrained_only], split="trained")
    trained_only = [i for i in range(len(labels)) if i not in untrained_only]
    with pytest.raises(ConfigError, match="trained"):
        build_sequences(x[trained_only], [labels[i] for i in trained_only], split="mixed")
    with pytest.raises(ShapeError, match=r"frames must be \(cycles, steps, width\) and non-empty, got shape \(12, 3\)"):
        build_sequences(x[0], labels[:1])
    with pytest.raises(ShapeError, match="39 labels for 40 cycles"):
        build_sequences(x, labels[:-1])
    bad = x.copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(NonFiniteError, match="frames hold NaN or infinity"):
        build_sequences(bad, labels)
    with pytest.raises(ConfigError, match=r"hold must be a range \(min, max\) with 0 <= min <= max, got \(10, 5\)"):
        build_sequences(x, labels, hold=(10, 5))
    with pytest.raises(ConfigError, match="split must be one of .*, got 'some'"):
        build_sequences(x, labels, split="some")
    with pytest.raises(ConfigError, match="unknown object 'duck'"):
        build_sequences(x, [dict(labels[0], object="duck")] + labels[1:])
    with pytest.raises(ShapeError, match=r"phases must have shape \(12,\), got \(13,\)"):
        build_sequences(x, labels, phases=np.zeros(T + 1))
