"""Type stubs of the Rust extension ``devdraw._core`` (hand-written; keep in step with crates/devdraw_py)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

# --- nao ---
NAO: dict[str, Any]

def head_pitch_limits(head_yaw: float) -> tuple[float, float]: ...

# --- end nao ---

# --- arm ---
# --- end arm ---

# --- mtrnn ---
# --- end mtrnn ---
