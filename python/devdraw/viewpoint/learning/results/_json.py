"""What every result type's ``from_dict`` shares: a number JSON cannot hold (NaN), written as
``null``, read back as NaN."""

from __future__ import annotations

import math
from typing import Any


def _num(v: Any) -> float:
    """A JSON number back as a float (``null``, written for NaN, as NaN)."""
    return math.nan if v is None else float(v)
