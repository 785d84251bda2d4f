"""Prediction error, eq. 5–6 (section 4.2): one-step prediction with the inputs observed.

- :func:`mean_initial_state`: where a sequence the network never trained on starts.
- :func:`prediction_errors`: eq. 5–6 per sequence, the paper's "worst case" being the maximum over
  sequences; :func:`hold_last_errors` the same for the trivial predictor x̂_t = x_{t−1}, as a
  yardstick.
- :func:`evaluate_prediction`: both for every split (:class:`~.results.SplitPrediction`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from devdraw.errors import ShapeError
from devdraw.viewpoint.learning.models import SequenceNetwork
from devdraw.viewpoint.learning.results import PredictionStats, SplitPrediction
from devdraw.viewpoint.learning.sequences import SequenceSet

__all__ = ["mean_initial_state", "prediction_errors", "hold_last_errors", "evaluate_prediction"]


def mean_initial_state(net: SequenceNetwork, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(u0_fast (n, n_fast), u0_slow (n, n_slow)): the mean of the trained sequences' initial
    states, repeated — where a new sequence starts."""
    sd = net.state_dict()
    f = np.asarray(sd["u0_fast"], dtype=np.float64).mean(axis=0, keepdims=True)
    s = np.asarray(sd["u0_slow"], dtype=np.float64).mean(axis=0, keepdims=True)
    return np.repeat(f, n, axis=0), np.repeat(s, n, axis=0)


def _per_sequence_mse(y: np.ndarray, x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Eq. 5–6 for each sequence: mean over its real steps t ≥ 1 and its channels, (S,)."""
    err = (y[:, 1:] - x[:, 1:]) ** 2 * mask[:, 1:]
    return err.sum(axis=(1, 2)) / np.maximum(mask[:, 1:].sum(axis=(1, 2)), 1.0)


def prediction_errors(
    net: SequenceNetwork,
    sequences: SequenceSet,
    *,
    closed_loop: float | np.ndarray = 1.0,
    trained: bool = False,
) -> np.ndarray:
    """Eq. 5–6 per sequence (S,): the network predicts every frame from the observed previous
    ones (ratio ``closed_loop``, as in training). ``trained``: the sequences are the training
    ones and start from their learned initial states; otherwise from :func:`mean_initial_state`."""
    if trained:
        if len(sequences) != net.n_sequences:
            raise ShapeError(f"{len(sequences)} sequences for a network trained on {net.n_sequences}")
        out = net.forward(sequences.x, mask=sequences.mask, closed_loop=closed_loop)
    else:
        f0, s0 = mean_initial_state(net, len(sequences))
        out = net.forward(sequences.x, mask=sequences.mask, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)
    return _per_sequence_mse(np.asarray(out.outputs, dtype=np.float64), sequences.x.astype(np.float64), sequences.mask)


def hold_last_errors(sequences: SequenceSet) -> np.ndarray:
    """The per-sequence error (S,) of predicting each frame by the previous one — what a network
    that learned nothing but "nothing changes" would score."""
    y = np.concatenate([sequences.x[:, :1], sequences.x[:, :-1]], axis=1).astype(np.float64)
    return _per_sequence_mse(y, sequences.x.astype(np.float64), sequences.mask)


def evaluate_prediction(
    net: SequenceNetwork | None, sequences: Mapping[str, SequenceSet], *, closed_loop: float
) -> tuple[dict[str, SplitPrediction], dict[str, np.ndarray]]:
    """Eq. 5–6 for every split of ``sequences`` (``"train"`` from its learned initial states, the
    others from the mean one) with the ratio ``closed_loop``, with r = 1 and for hold-last: (the
    summaries, the per-sequence errors (S,) with ``closed_loop``). ``net`` None (a model that does
    not predict, the nearest-neighbour recaller): the network's errors NaN, hold-last's measured."""
    summaries: dict[str, SplitPrediction] = {}
    per_sequence: dict[str, np.ndarray] = {}
    for name, s in sequences.items():
        trained = name == "train"
        if net is None:
            e = e1 = np.full(len(s), np.nan)
        else:
            e = prediction_errors(net, s, closed_loop=closed_loop, trained=trained)
            e1 = e if closed_loop == 1.0 else prediction_errors(net, s, closed_loop=1.0, trained=trained)
        per_sequence[name] = e
        summaries[name] = SplitPrediction(
            PredictionStats.of(e), PredictionStats.of(e1), PredictionStats.of(hold_last_errors(s))
        )
    return summaries, per_sequence
