"""The Python face of the Rust MTRNN (``crates/mtrnn``): configs, numpy in and out, progress, save/load.

Shapes: a batch of sequences is ``x`` of shape ``(S, T, n)`` (sequences, steps, frame width). At step
``t = 1 … T−1`` the network consumes ``x̃_{t−1}`` and emits ``y_t``, a prediction of ``x_t``; ``y_0``
is the output of the initial state. ``closed_loop`` is the ratio r (scalar or one value per dimension;
1 = teacher forcing, 0 = free generation); ``mask`` (``(n,)`` or ``(S, T, n)``, 0/1) marks observed
entries: unobserved inputs are replaced by the network's own output and carry no loss. docs/mtrnn.md
gives the exact equations and the loss.

One module per idea: :mod:`~devdraw.mtrnn.config` (:class:`MTRNNConfig`), :mod:`~devdraw.mtrnn.outputs`
(what the network returns: :class:`MTRNNOutput`, :class:`MTRNNState`, :class:`VJP`,
:class:`Recognition`), :mod:`~devdraw.mtrnn.conversions` (the checked numpy ⇄ core conversions,
:class:`MTRNN`'s base) and :mod:`~devdraw.mtrnn.network` (:class:`MTRNN` and its file). Every name of
:data:`__all__` is importable from here.
"""

from __future__ import annotations

from devdraw.mtrnn.config import MTRNNConfig
from devdraw.mtrnn.network import FORMAT as FORMAT  # importable here as before, not in __all__
from devdraw.mtrnn.network import FORMAT_VERSION as FORMAT_VERSION
from devdraw.mtrnn.network import MTRNN
from devdraw.mtrnn.outputs import VJP, MTRNNOutput, MTRNNState, Recognition

__all__ = ["MTRNNConfig", "MTRNN", "MTRNNOutput", "MTRNNState", "Recognition", "VJP"]
