"""numpy values in rerun's terms: rotation matrices as quaternions (:func:`matrix_to_quaternion`), a
rotation taking +z to a direction, colours as uint8."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from devdraw.errors import ShapeError

__all__ = ["matrix_to_quaternion"]


def matrix_to_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) as (x, y, z, w) of rotation matrices (..., 3, 3)."""
    m = np.asarray(rotation, dtype=np.float64)
    if m.shape[-2:] != (3, 3):
        raise ShapeError(f"rotations must be (..., 3, 3), got {m.shape}")
    flat = m.reshape(-1, 3, 3)
    out = np.empty((len(flat), 4))
    for i, r in enumerate(flat):
        tr = r[0, 0] + r[1, 1] + r[2, 2]
        if tr > 0:
            s = 2.0 * np.sqrt(tr + 1.0)
            q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
            q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
        elif r[1, 1] > r[2, 2]:
            s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
            q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
        else:
            s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
            q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
        out[i] = np.asarray(q) / np.linalg.norm(q)
    return out.reshape(*m.shape[:-2], 4)


def _z_to(v: np.ndarray) -> np.ndarray:
    """A rotation taking +z to the direction of ``v`` (3,)."""
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        return np.eye(3)
    z = np.asarray(v, dtype=np.float64) / n
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _colors(colors: npt.ArrayLike | None) -> np.ndarray | None:
    """Colours as uint8 (floats in [0, 1] are scaled to 0…255)."""
    if colors is None:
        return None
    c = np.asarray(colors)
    if c.dtype.kind == "f":
        c = np.clip(np.rint(c * 255.0), 0, 255).astype(np.uint8)
    return c
