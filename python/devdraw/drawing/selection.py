"""Paper 1's Step 6: which of the robot's own drawing experiences it retrains on.

The paper keeps "those with medial errors, since data with small errors are needless to retrain,
while those with large errors are untrainable", without numbers. devdraw's rule:

1. experiences whose error is not finite (nothing measured) are untrainable and dropped;
2. the remaining n are ranked by error (ties by their order, so the rule is deterministic);
3. those with rank r (0-based) in ``floor(low · n) ≤ r ≤ ceil(high · n) − 1`` are kept;
   with the defaults low = 1/6, high = 5/6 and the paper's six shapes, that drops the single best
   and the single worst attempt and keeps the four in the middle;
4. if that leaves none (n = 1 or 2 with narrow bounds), the median-ranked one is kept.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from devdraw.errors import ConfigError, ShapeError

__all__ = ["select_medial"]


def select_medial(errors: npt.ArrayLike, *, low: float = 1.0 / 6.0, high: float = 5.0 / 6.0) -> np.ndarray:
    """Indices (sorted ascending) of the experiences with medial errors; ``errors`` is (n,).

    ``low`` and ``high`` (0 ≤ low < high ≤ 1) are the rank fractions kept; see the module
    docstring. Returns an empty array only if no error is finite.
    """
    e = np.asarray(errors, dtype=np.float64)
    if e.ndim != 1:
        raise ShapeError(f"errors must be 1-D (n,), got shape {e.shape}")
    if not (0.0 <= low < high <= 1.0):
        raise ConfigError(f"need 0 ≤ low < high ≤ 1, got low={low}, high={high}")
    finite = np.flatnonzero(np.isfinite(e))
    n = len(finite)
    if n == 0:
        return np.empty(0, dtype=np.int64)
    order = finite[np.argsort(e[finite], kind="stable")]
    first = int(math.floor(low * n + 1e-12))
    last = int(math.ceil(high * n - 1e-12)) - 1
    kept = order[first : last + 1]
    if len(kept) == 0:
        kept = order[(n - 1) // 2 : (n - 1) // 2 + 1]
    return np.sort(kept).astype(np.int64)
