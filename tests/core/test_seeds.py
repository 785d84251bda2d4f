"""devdraw.seeds: seeds derived from a root seed and a path of names."""

from __future__ import annotations

import hashlib
import itertools
import re

import numpy as np
import pytest
from devdraw.errors import ConfigError
from devdraw.seeds import derive_rng, derive_seed, seed_sequence


def test_derived_seeds_are_deterministic_and_in_range() -> None:
    assert derive_seed(3, "drawing", "run", 2) == derive_seed(3, "drawing", "run", 2)
    assert derive_seed(np.int64(3), "a") == derive_seed(3, "a")
    seeds = [derive_seed(s, n) for s in range(50) for n in ("a", "b", 0, 1)]
    assert all(isinstance(v, int) and 0 <= v < 2**63 for v in seeds)
    # 63 bits are used: across 200 seeds the top bit is set about half the time.
    assert 60 < sum(v >> 62 for v in seeds) < 140


def test_a_seed_is_the_documented_function_of_the_seed_sequence() -> None:
    """derive_seed = the first two 32-bit words of SeedSequence(seed, spawn_key), high first, >> 1."""
    hi, lo = np.random.SeedSequence(5, spawn_key=(0, 7)).generate_state(2, dtype=np.uint32)
    assert derive_seed(5, 0, 7) == (int(hi) << 32 | int(lo)) >> 1
    assert seed_sequence(5, 0, 7).spawn_key == (0, 7)


def test_different_names_roots_and_orders_give_different_seeds() -> None:
    names = [(), ("a",), ("b",), ("a", "b"), ("b", "a"), ("a", 0), ("a", 1), (0,), (1,), ("0",)]
    seeds = {(root, n): derive_seed(root, *n) for root in range(20) for n in names}
    assert len(set(seeds.values())) == len(seeds)
    # The ad hoc ``seed + 1`` collision cannot happen: stream "control" of root s is not
    # stream "run" of root s + 1.
    assert all(derive_seed(s, "control") != derive_seed(s + 1, "run") for s in range(100))


def test_string_names_are_stable_across_processes() -> None:
    """Strings enter through BLAKE2b, not Python's per-process hash: pinned values (the same in
    any process, whatever PYTHONHASHSEED), so saved runs stay reproducible."""
    assert derive_seed(0, "drawing") == 7594460851179757656
    assert derive_seed(7, "drawing", "run", 3) == 7919844920578644807
    key = seed_sequence(0, "drawing").spawn_key[0]
    assert key == int.from_bytes(hashlib.blake2b(b"drawing", digest_size=8).digest(), "little")


def test_derived_generators_are_independent_streams() -> None:
    a = derive_rng(1, "x").standard_normal(20000)
    b = derive_rng(1, "y").standard_normal(20000)
    np.testing.assert_array_equal(a, derive_rng(1, "x").standard_normal(20000))
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.03  # 4.2 standard errors of r at n = 20000


@pytest.mark.parametrize("seed", [-1, 1.5, "3", None, True, np.bool_(False)])
def test_bad_root_seeds_raise(seed: object) -> None:
    with pytest.raises(ConfigError, match=rf"^seed must be a non-negative integer, got {re.escape(repr(seed))}$"):
        derive_seed(seed, "a")  # type: ignore[arg-type]


@pytest.mark.parametrize("name", [-1, 2.0, None, True, b"a", ("a",)])
def test_bad_names_raise(name: object) -> None:
    expected = "integer seed names must be non-negative" if name == -1 else "seed names are strings or integers"
    with pytest.raises(ConfigError, match=rf"^{expected}, got {re.escape(repr(name))}$"):
        derive_seed(0, name)  # type: ignore[arg-type]


def test_many_names_and_large_integers_are_fine() -> None:
    names = [f"n{i}" for i in range(40)] + [2**64 + 5]
    assert 0 <= derive_seed(2**70, *names) < 2**63
    assert len({derive_seed(0, *p) for p in itertools.permutations(("a", "b", "c"))}) == 6
