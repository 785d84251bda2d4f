"""Seeds: every random stream of devdraw comes from one root seed and a path of names.

``derive_seed(seed, "drawing", "association")`` is a 63-bit integer drawn from
``numpy.random.SeedSequence(seed, spawn_key=<the names as integers>)``. Streams with different
names are independent, whatever the root seeds (``seed + 1`` of one stream never collides with
``seed`` of another, as ad hoc arithmetic like ``seed + 1`` or ``seed * 7 + 11`` would), and a
stream depends only on its own name, not on what else a run draws. Names are strings or integers;
strings enter through a stable hash (BLAKE2b), never Python's per-process ``hash``.
"""

from __future__ import annotations

import hashlib

import numpy as np

from devdraw.errors import ConfigError

__all__ = ["seed_sequence", "derive_seed", "derive_rng"]


def _key(name: str | int) -> int:
    if isinstance(name, (bool, np.bool_)):
        raise ConfigError(f"seed names are strings or integers, got {name!r}")
    if isinstance(name, (int, np.integer)):
        if name < 0:
            raise ConfigError(f"integer seed names must be non-negative, got {name}")
        return int(name)
    if isinstance(name, str):
        return int.from_bytes(hashlib.blake2b(name.encode("utf-8"), digest_size=8).digest(), "little")
    raise ConfigError(f"seed names are strings or integers, got {name!r}")


def seed_sequence(seed: int, *names: str | int) -> np.random.SeedSequence:
    """The :class:`numpy.random.SeedSequence` of the stream ``names`` under the root ``seed`` (≥ 0)."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(int(seed), spawn_key=tuple(_key(n) for n in names))


def derive_seed(seed: int, *names: str | int) -> int:
    """A non-negative 63-bit integer seed for the stream ``names`` under the root ``seed``: what the
    Rust cores (MTRNN initialisation, the motor model) and other integer-seeded code take."""
    hi, lo = seed_sequence(seed, *names).generate_state(2, dtype=np.uint32)
    return int((int(hi) << 32 | int(lo)) >> 1)


def derive_rng(seed: int, *names: str | int) -> np.random.Generator:
    """A numpy ``Generator`` for the stream ``names`` under the root ``seed``."""
    return np.random.default_rng(seed_sequence(seed, *names))
