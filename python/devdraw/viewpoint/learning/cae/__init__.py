"""Paper 2's convolutional autoencoder (section 2.3, Table 1): camera images → 10 visual features → images.

With :mod:`devdraw.torch` and :mod:`~devdraw.viewpoint.learning.gated` (the LSTM and GRU
baselines), the only modules of devdraw that import torch (the ``viewpoint``
extra; without it, importing this package raises :class:`~devdraw.errors.MissingExtraError`).
One module per idea:

- :mod:`~.cae.network`: Table 1 in torch — the architecture (:class:`CAEConfig`, with the
  paddings derived from its shapes), the network (:class:`CAENetwork`) and the slow penalty of
  eq. 3 (:func:`slow_penalty`).
- :mod:`~.cae.autoencoder`: :class:`CAE`, numpy in and out — training (eq. 1–3, Adam), features,
  decoding, reconstruction, and its checkpoint (:data:`FORMAT`, :data:`FORMAT_VERSION`).
- :mod:`~.cae.runtime`: where and how it runs — the device (:func:`pick_device`), bfloat16 detection
  and the precision (:func:`cpu_has_fast_bf16`, :func:`resolve_precision`), glibc's allocator
  (:func:`tune_allocator`), the batch-prefetch thread and Ctrl-C deferred between updates.

Every name of :data:`__all__` is importable from here.
"""

from __future__ import annotations

from devdraw.extras import require

# A one-line MissingExtraError naming the extra, before the imports below fail.
require("torch", purpose="paper 2's CAE")

from devdraw.viewpoint.learning.cae.autoencoder import CAE, FORMAT, FORMAT_VERSION  # noqa: E402
from devdraw.viewpoint.learning.cae.network import CAEConfig, CAENetwork, slow_penalty  # noqa: E402
from devdraw.viewpoint.learning.cae.runtime import (  # noqa: E402
    cpu_has_fast_bf16,
    pick_device,
    resolve_precision,
    tune_allocator,
)
from devdraw.viewpoint.learning.settings import PRECISIONS  # noqa: E402

__all__ = [
    "CAEConfig",
    "CAE",
    "CAENetwork",
    "slow_penalty",
    "pick_device",
    "PRECISIONS",
    "cpu_has_fast_bf16",
    "resolve_precision",
    "tune_allocator",
    "FORMAT",
    "FORMAT_VERSION",
]
