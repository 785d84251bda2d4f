"""devdraw's exception classes: defined by the Rust extension, re-exported by ``devdraw.errors``.

The classes must be the very objects ``devdraw.errors`` exposes (their ``__module__``), so that
``pickle`` (and with it the process pools, which send a worker's exception back to the parent)
finds them again; an error the Rust core raises must be an instance of them and of the matching
builtin; and their docstrings in the hand-written stub ``_core.pyi`` (which the documentation
reads) must be the ones Python sees.
"""

from __future__ import annotations

import ast
import pickle
from pathlib import Path

import devdraw
import devdraw.errors as E
import numpy as np
import pytest
from devdraw import _core, pool

BASES = {
    "DevdrawError": (Exception,),
    "ShapeError": (E.DevdrawError, ValueError),
    "NonFiniteError": (E.DevdrawError, ValueError),
    "ConfigError": (E.DevdrawError, ValueError),
    "UnreachableError": (E.DevdrawError, ValueError),
    "DivergenceError": (E.DevdrawError, FloatingPointError),
    "FormatError": (E.DevdrawError, ValueError),
    "StageError": (E.DevdrawError, RuntimeError),
    "MissingExtraError": (E.DevdrawError, ImportError),
}


def test_every_exported_class_has_its_bases_and_home() -> None:
    assert sorted(E.__all__) == sorted(BASES)
    for name, bases in BASES.items():
        cls = getattr(E, name)
        assert cls is getattr(_core, name) is getattr(devdraw, name)
        assert cls.__bases__ == bases, name
        assert (cls.__module__, cls.__qualname__, cls.__name__) == ("devdraw.errors", name, name)


@pytest.mark.parametrize("name", sorted(BASES))
def test_pickle_round_trips_each_class(name: str) -> None:
    cls = getattr(E, name)
    assert pickle.loads(pickle.dumps(cls)) is cls
    error = cls(f"a {name} message")
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is cls
    assert back.args == (f"a {name} message",)


def test_docstrings_match_the_stub() -> None:
    stub = ast.parse((Path(_core.__file__).parent / "_core.pyi").read_text(encoding="utf-8"))
    docs = {node.name: ast.get_docstring(node) for node in stub.body if isinstance(node, ast.ClassDef)}
    for name in BASES:
        runtime = getattr(E, name).__doc__
        assert runtime is not None and docs[name] is not None, name
        assert " ".join(runtime.split()) == " ".join(docs[name].split()), name


def test_errors_the_core_raises_are_devdraws_classes() -> None:
    # Straight from the Rust binding, with no Python check in front of it.
    arm = _core.NaoArmCore("right", (0.0, 0.0), (0.0, 0.0))
    with pytest.raises(E.ShapeError, match=r"must have shape \(N, 2\)") as shape:
        arm.forward(np.zeros((3, 3)))
    assert isinstance(shape.value, ValueError) and type(shape.value) is E.ShapeError
    with pytest.raises(E.ConfigError, match="middle") as config:
        _core.NaoArmCore("middle", (0.0, 0.0), (0.0, 0.0))
    assert isinstance(config.value, ValueError) and type(config.value) is E.ConfigError
    # Through the public network with a bad array.
    net = devdraw.MTRNN(devdraw.MTRNNConfig.seq2seq(3, 4, 2), 1, seed=0)
    with pytest.raises(E.ShapeError, match="frames must have 3 dimensions") as bad:
        net.forward(np.zeros((1, 5, 2)))
    assert isinstance(bad.value, ValueError) and isinstance(bad.value, devdraw.DevdrawError)


def test_an_error_raised_in_a_worker_arrives_as_its_class() -> None:
    # A spawned worker (devdraw's process pools) raises in the Rust core; the parent gets the
    # exception back by pickle, as devdraw.errors' own class.
    with pool.process_pool(1) as workers:
        future = workers.submit(_core.NaoArmCore, "middle", (0.0, 0.0), (0.0, 0.0))
        with pytest.raises(E.ConfigError, match="middle") as raised:
            future.result(timeout=120)
    assert type(raised.value) is E.ConfigError
