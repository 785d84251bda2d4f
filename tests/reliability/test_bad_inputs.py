"""A table of bad inputs to devdraw's public API and its command line.

Every case must end in the exact devdraw exception that names the problem (its one-line message
matching a keyword of what was expected), quickly (absurd sizes are refused before anything is
allocated), without a panic of the Rust core (pyo3's PanicException is a BaseException, so the
cases catch BaseException) and without leaving a file behind in the case's tmp_path. Every
``load`` answers a corrupt, truncated, empty or foreign file with :class:`devdraw.FormatError`.
The command-line cases run ``python -m devdraw.cli`` in a subprocess and expect one line on
stderr, exit code 2, and no work started.
"""

from __future__ import annotations

import importlib.util
import io
import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from devdraw import (
    MTRNN,
    ConfigError,
    FormatError,
    MotorModel,
    MTRNNConfig,
    NaoArm,
    NonFiniteError,
    PenTablet,
    ShapeError,
    UnreachableError,
)
from devdraw.drawing import metrics, shapes
from devdraw.drawing.config import RecognitionSettings
from devdraw.drawing.imitation import DrawingAgent
from devdraw.drawing.normalize import Normalizer
from support import PACKAGE_PARENT

HAS_VIEWPOINT = all(importlib.util.find_spec(m) is not None for m in ("torch", "pymunk"))
HUGE = 10**12  # rows, steps or points: more memory than any machine has, in any dtype
SECONDS = 10.0  # every case is refused within this (most take a millisecond)


# --- what the cases share ---------------------------------------------------------------------------


class Given:
    """Objects and files the cases share, built once per module, each on first use."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.x = np.full((2, 5, 4), 0.5)

    @cached_property
    def net(self) -> MTRNN:
        return MTRNN(MTRNNConfig.drawing(4, 6, 3), 2, n_threads=1)

    @cached_property
    def net_file(self) -> Path:
        """A network saved after one update (so its optimiser moments are not empty)."""
        net = MTRNN(MTRNNConfig.drawing(4, 6, 3), 2, n_threads=1).fit(self.x, n_updates=1, progress=False)
        net.save(self.root / "net.npz")
        return self.root / "net.npz"

    @cached_property
    def arm(self) -> NaoArm:
        return NaoArm("right")

    @cached_property
    def agent(self) -> DrawingAgent:
        norm = Normalizer.for_arm(self.arm.limits, [-0.046, -0.0736], [0.046, 0.0736])
        net = MTRNN(MTRNNConfig.drawing(4, 6, 3), 2, n_threads=1)
        return DrawingAgent(net, norm, self.arm, recognition=RecognitionSettings(n_iterations=1))

    @cached_property
    def agent_file(self) -> Path:
        return self.agent.save(self.root / "agent.npz")

    @cached_property
    def cae(self) -> Any:
        from devdraw.viewpoint.learning.cae import CAE, CAEConfig

        return CAE(CAEConfig.tiny(), n_threads=1)

    @cached_property
    def cae_file(self) -> Path:
        self.cae.save(self.root / "cae.pt")
        return self.root / "cae.pt"

    @cached_property
    def dataset(self) -> Path:
        from devdraw.viewpoint import CycleConfig, build_dataset

        path = self.root / "dataset"
        build_dataset(
            path,
            config=CycleConfig(phase_steps=(4, 4, 4, 4), demonstrator=None),
            recordings=1,
            positions=(180.0,),
            objects=("chick",),
            actions=("move-up",),
            progress=False,
        )
        return path


@pytest.fixture(scope="module")
def given(tmp_path_factory: pytest.TempPathFactory) -> Given:
    return Given(tmp_path_factory.mktemp("given"))


@dataclass(frozen=True)
class Case:
    """``call(given, arg)`` must raise exactly ``error`` with a message matching ``match``; ``arg``
    is what ``setup(given, tmp_path)`` returned (default: tmp_path)."""

    call: Callable[[Given, Any], object]
    error: type[BaseException]
    match: str
    setup: Callable[[Given, Path], Any] | None = None
    viewpoint: bool = False


CASES: list[Any] = []


def case(
    id: str,
    call: Callable[[Given, Any], object],
    error: type[BaseException],
    match: str,
    *,
    setup: Callable[[Given, Path], Any] | None = None,
    viewpoint: bool = False,
) -> None:
    CASES.append(pytest.param(Case(call, error, match, setup, viewpoint), id=id))


def _files(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


# --- MTRNN: sequences, masks, ratios ---------------------------------------------------------------

X = np.full((2, 5, 4), 0.5)
X_NAN = X.copy()
X_NAN[0, 1, 2] = np.nan
X_INF = X.copy()
X_INF[1, 2, 0] = np.inf

case("mtrnn/x-2-dims", lambda g, _: g.net.forward(X[0]), ShapeError, r"\(S, T, n\)")
case("mtrnn/x-4-dims", lambda g, _: g.net.forward(X[None]), ShapeError, r"\(S, T, n\)")
case("mtrnn/x-scalar", lambda g, _: g.net.forward(np.float64(0.5)), ShapeError, r"\(S, T, n\)")
case("mtrnn/x-wrong-width", lambda g, _: g.net.forward(np.zeros((2, 5, 3))), ShapeError, "4 dimensions")
case("mtrnn/x-no-steps", lambda g, _: g.net.forward(np.zeros((2, 0, 4))), ShapeError, "empty")
case("mtrnn/x-no-sequences", lambda g, _: g.net.forward(np.zeros((0, 5, 4))), ShapeError, "empty")
case("mtrnn/x-ragged-list", lambda g, _: g.net.forward([[[0.5] * 4] * 5, [[0.5] * 4] * 4]), ShapeError, "rectangular")
case("mtrnn/x-nan-forward", lambda g, _: g.net.forward(X_NAN), NonFiniteError, "NaN")
case("mtrnn/x-inf-fit", lambda g, _: g.net.fit(X_INF, n_updates=1, progress=False), NonFiniteError, "inf")
case("mtrnn/x-nan-loss", lambda g, _: g.net.loss_and_gradients(X_NAN), NonFiniteError, "NaN")
case("mtrnn/x-nan-recognize", lambda g, _: g.net.recognize(X_NAN, n_iterations=1), NonFiniteError, "NaN")
case("mtrnn/x-strings", lambda g, _: g.net.forward(X.astype(str)), ShapeError, "real numbers")
case("mtrnn/x-complex", lambda g, _: g.net.forward(X + 1j), ShapeError, "real numbers")
case("mtrnn/x-timedelta", lambda g, _: g.net.forward(np.zeros((2, 5, 4), "m8[s]")), ShapeError, "real numbers")
case("mtrnn/x-bool", lambda g, _: g.net.forward(np.ones((2, 5, 4), bool)), ShapeError, "real numbers")
case("mtrnn/x-objects", lambda g, _: g.net.forward(np.full((2, 5, 4), "a", dtype=object)), ShapeError, "real numbers")
case("mtrnn/x-huge-steps", lambda g, _: g.net.forward(np.broadcast_to(0.5, (2, HUGE, 4))), ConfigError, "GiB")
case("mtrnn/mask-2", lambda g, _: g.net.forward(X, mask=np.full(4, 2.0)), ConfigError, "0 or 1")
case("mtrnn/mask-half", lambda g, _: g.net.forward(X, mask=np.full(4, 0.5)), ConfigError, "0 or 1")
case("mtrnn/mask-nan", lambda g, _: g.net.forward(X, mask=np.full(4, np.nan)), ConfigError, "0 or 1")
case("mtrnn/mask-width", lambda g, _: g.net.forward(X, mask=np.ones(3)), ShapeError, r"mask must have shape")
case("mtrnn/mask-2-dims", lambda g, _: g.net.forward(X, mask=np.ones((2, 5))), ShapeError, r"mask must have shape")
case("mtrnn/mask-strings", lambda g, _: g.net.forward(X, mask=np.array(["1"] * 4)), ShapeError, "mask must hold real")
case("mtrnn/ratio-above-1", lambda g, _: g.net.forward(X, closed_loop=1.5), ConfigError, r"\[0, 1\]")
case("mtrnn/ratio-negative", lambda g, _: g.net.forward(X, closed_loop=-0.1), ConfigError, r"\[0, 1\]")
case("mtrnn/ratio-nan", lambda g, _: g.net.forward(X, closed_loop=np.nan), ConfigError, r"\[0, 1\]")
case("mtrnn/ratio-one-bad-dim", lambda g, _: g.net.forward(X, closed_loop=[0, 0.5, 2, 1]), ConfigError, r"\[0, 1\]")
case(
    "mtrnn/ratio-wrong-shape", lambda g, _: g.net.forward(X, closed_loop=np.ones(3)), ShapeError, "scalar or have shape"
)
case("mtrnn/ratio-text", lambda g, _: g.net.forward(X, closed_loop="half"), ConfigError, r"closed_loop .*\[0, 1\]")
case("mtrnn/ratio-complex", lambda g, _: g.net.forward(X, closed_loop=0.5j), ConfigError, "real numbers")

# --- MTRNN: configuration, sizes, threads ------------------------------------------------------------

case("mtrnn/huge-fast-layer", lambda g, _: MTRNN(MTRNNConfig.drawing(4, 10**9, 3), 4), ConfigError, "GiB")
case("mtrnn/huge-sequences", lambda g, _: MTRNN(MTRNNConfig.drawing(4, 6, 3), HUGE), ConfigError, "GiB")
case("mtrnn/fast-2**61", lambda g, _: MTRNN(MTRNNConfig.drawing(4, 2**61, 3), 1), ConfigError, "GiB")
case("mtrnn/io-2**64", lambda g, _: MTRNN(MTRNNConfig.seq2seq(2**64, 2, 3), 1), ConfigError, "GiB")
case("mtrnn/zero-io", lambda g, _: MTRNNConfig.drawing(0, 6, 3), ConfigError, "n_io must be a positive integer")
case("mtrnn/float-size", lambda g, _: MTRNNConfig.drawing(4, 6.0, 3), ConfigError, "n_fast must be a positive integer")
case(
    "mtrnn/tau-text",
    lambda g, _: MTRNNConfig.drawing(4, 6, 3, tau_fast="fast"),
    ConfigError,
    "tau_fast must be a number",
)
case(
    "mtrnn/tau-nan", lambda g, _: MTRNNConfig.seq2seq(4, 6, 3, tau_slow=float("nan")), ConfigError, "finite number ≥ 1"
)
case("mtrnn/tau-below-1", lambda g, _: MTRNNConfig.drawing(4, 6, 3, tau_slow=0.5), ConfigError, "finite number ≥ 1")
case("mtrnn/unknown-preset", lambda g, _: MTRNNConfig("lstm", 4, 6, 3, 2.0, 5.0, 70.0), ConfigError, "unknown preset")
case(
    "mtrnn/config-unknown-key",
    lambda g, _: MTRNNConfig.from_dict({**MTRNNConfig.drawing(4, 6, 3).to_dict(), "colour": "red"}),
    ConfigError,
    "unknown.*colour",
)
case("mtrnn/config-not-a-config", lambda g, _: MTRNN({"preset": "drawing"}, 1), ConfigError, "must be an MTRNNConfig")
case(
    "mtrnn/dtype-float16",
    lambda g, _: MTRNN(MTRNNConfig.drawing(4, 6, 3), 1, dtype="float16"),
    ConfigError,
    "float64' or 'float32",
)
case("mtrnn/zero-sequences", lambda g, _: MTRNN(MTRNNConfig.drawing(4, 6, 3), 0), ConfigError, "positive integer")
case(
    "mtrnn/seed-negative",
    lambda g, _: MTRNN(MTRNNConfig.drawing(4, 6, 3), 1, seed=-1),
    ConfigError,
    "seed must be an integer",
)
case(
    "mtrnn/seed-2**64",
    lambda g, _: MTRNN(MTRNNConfig.drawing(4, 6, 3), 1, seed=2**64),
    ConfigError,
    "seed must be an integer",
)
case(
    "mtrnn/seed-float",
    lambda g, _: MTRNN(MTRNNConfig.drawing(4, 6, 3), 1, seed=1.5),
    ConfigError,
    "seed must be an integer",
)
for bad in (0, -1, 1.5, "two", 10**6, 2**64):
    case(
        f"mtrnn/threads-{bad}",
        lambda g, _, bad=bad: MTRNN(MTRNNConfig.drawing(4, 6, 3), 1, n_threads=bad),
        ConfigError,
        "n_threads must be an integer from 1 to 1024",
    )
case("mtrnn/threads-setter-0", lambda g, _: setattr(g.net, "n_threads", 0), ConfigError, "n_threads must be an integer")

# --- MTRNN: training, recognition, generation, initial states ---------------------------------------

case("mtrnn/updates-negative", lambda g, _: g.net.fit(X, n_updates=-1, progress=False), ConfigError, "n_updates")
case("mtrnn/updates-float", lambda g, _: g.net.fit(X, n_updates=1.5, progress=False), ConfigError, "n_updates")
case("mtrnn/updates-text", lambda g, _: g.net.fit(X, n_updates="10", progress=False), ConfigError, "n_updates")
case(
    "mtrnn/unknown-optimizer",
    lambda g, _: g.net.fit(X, n_updates=1, optimizer="lbfgs", progress=False),
    ConfigError,
    "adam, sgd",
)
case(
    "mtrnn/optimizer-number",
    lambda g, _: g.net.fit(X, n_updates=1, optimizer=3, progress=False),
    ConfigError,
    "method name",
)
case(
    "mtrnn/lr-text",
    lambda g, _: g.net.fit(X, n_updates=1, lr="fast", progress=False),
    ConfigError,
    "lr must be a number",
)
case(
    "mtrnn/lr-nan",
    lambda g, _: g.net.fit(X, n_updates=1, lr=float("nan"), progress=False),
    ConfigError,
    "lr must be a finite",
)
case(
    "mtrnn/betas-1",
    lambda g, _: g.net.fit(X, n_updates=1, betas=(1.0, 0.9), progress=False),
    ConfigError,
    r"betas must lie in \[0, 1\)",
)
case(
    "mtrnn/checkpoint-every-0",
    lambda g, _: g.net.fit(X, n_updates=1, checkpoint_every=0, progress=False),
    ConfigError,
    "checkpoint_every",
)
case(
    "mtrnn/checkpoint-every-text",
    lambda g, _: g.net.fit(X, n_updates=1, checkpoint_every="x", progress=False),
    ConfigError,
    "checkpoint_every",
)
case(
    "mtrnn/fit-wrong-sequences",
    lambda g, _: g.net.fit(np.full((3, 5, 4), 0.5), n_updates=1, progress=False),
    ShapeError,
    "3 sequences",
)
case("mtrnn/iterations-negative", lambda g, _: g.net.recognize(X, n_iterations=-1), ConfigError, "n_iterations")
case("mtrnn/iterations-float", lambda g, _: g.net.recognize(X, n_iterations=1.5), ConfigError, "n_iterations")
case("mtrnn/iterations-2**64", lambda g, _: g.net.recognize(X, n_iterations=2**64), ConfigError, "n_iterations")
case(
    "mtrnn/unknown-infer",
    lambda g, _: g.net.recognize(X, n_iterations=1, infer="fast"),
    ConfigError,
    'infer must be "both" or "slow"',
)
case(
    "mtrnn/recognize-optimizer",
    lambda g, _: g.net.recognize(X, n_iterations=1, optimizer="newton"),
    ConfigError,
    "adam, sgd",
)
case(
    "mtrnn/recognize-u0-nan",
    lambda g, _: g.net.recognize(X, n_iterations=1, u0_fast=np.full((2, 6), np.nan)),
    NonFiniteError,
    "initial state holds NaN",
)
case(
    "mtrnn/set-u0-nan",
    lambda g, _: g.net.set_initial_states(np.full((2, 6), np.nan), np.zeros((2, 3))),
    NonFiniteError,
    "NaN",
)
case(
    "mtrnn/set-u0-inf",
    lambda g, _: g.net.set_initial_states(np.zeros((2, 6)), np.full((2, 3), np.inf)),
    NonFiniteError,
    "inf",
)
case(
    "mtrnn/set-u0-width",
    lambda g, _: g.net.set_initial_states(np.zeros((2, 5)), np.zeros((2, 3))),
    ShapeError,
    r"\(S, 6\)",
)
case(
    "mtrnn/set-u0-rows",
    lambda g, _: g.net.set_initial_states(np.zeros((2, 6)), np.zeros((3, 3))),
    ShapeError,
    "same, non-zero number of rows",
)
case(
    "mtrnn/set-u0-no-rows",
    lambda g, _: g.net.set_initial_states(np.zeros((0, 6)), np.zeros((0, 3))),
    ShapeError,
    "non-zero number of rows",
)
case(
    "mtrnn/set-u0-strings",
    lambda g, _: g.net.set_initial_states(np.full((2, 6), "a"), np.zeros((2, 3))),
    ShapeError,
    "real numbers",
)
case(
    "mtrnn/set-u0-complex",
    lambda g, _: g.net.set_initial_states(np.zeros((2, 6)) + 1j, np.zeros((2, 3))),
    ShapeError,
    "real numbers",
)
case(
    "mtrnn/set-u0-huge",
    lambda g, _: g.net.set_initial_states(np.broadcast_to(0.0, (HUGE, 6)), np.broadcast_to(0.0, (HUGE, 3))),
    ConfigError,
    "GiB",
)
case(
    "mtrnn/forward-u0-nan",
    lambda g, _: g.net.forward(X, u0_fast=np.full((2, 6), np.nan), u0_slow=np.zeros((2, 3))),
    NonFiniteError,
    "NaN",
)
case("mtrnn/forward-one-u0", lambda g, _: g.net.forward(X, u0_fast=np.zeros((2, 6))), ConfigError, "give both")
case(
    "mtrnn/generate-u0-nan",
    lambda g, _: g.net.generate(np.full((2, 6), np.nan), np.zeros((2, 3)), 5),
    NonFiniteError,
    "NaN",
)
case(
    "mtrnn/generate-u0-inf",
    lambda g, _: g.net.generate(np.zeros((2, 6)), np.full((2, 3), -np.inf), 5),
    NonFiniteError,
    "inf",
)
case(
    "mtrnn/generate-0-steps", lambda g, _: g.net.generate(np.zeros((2, 6)), np.zeros((2, 3)), 0), ConfigError, "n_steps"
)
case(
    "mtrnn/generate-huge-steps",
    lambda g, _: g.net.generate(np.zeros((2, 6)), np.zeros((2, 3)), HUGE),
    ConfigError,
    "GiB",
)
case(
    "mtrnn/generate-2**64-steps",
    lambda g, _: g.net.generate(np.zeros((2, 6)), np.zeros((2, 3)), 2**64),
    ConfigError,
    "GiB",
)
case(
    "mtrnn/generate-mask-no-x",
    lambda g, _: g.net.generate(np.zeros((2, 6)), np.zeros((2, 3)), 5, mask=np.ones(4)),
    ConfigError,
    "needs the observations",
)
case(
    "mtrnn/generate-x-no-mask",
    lambda g, _: g.net.generate(np.zeros((2, 6)), np.zeros((2, 3)), 5, x=X),
    ConfigError,
    "needs a mask",
)
case(
    "mtrnn/state-nan",
    lambda g, _: g.net.load_state_dict({**g.net.state_dict(), "u0_slow": np.full((2, 3), np.nan)}),
    NonFiniteError,
    "u0_slow",
)
case(
    "mtrnn/state-missing-key", lambda g, _: g.net.load_state_dict({"u0_fast": np.zeros((2, 6))}), ConfigError, "missing"
)
case(
    "mtrnn/history-strings",
    lambda g, _: setattr(g.net, "history_", np.array(["a"])),
    ShapeError,
    "history must hold real numbers",
)

# --- the arm, the tablet, the motor model -----------------------------------------------------------

case("arm/unknown-side", lambda g, _: NaoArm("up"), ConfigError, '"right" or "left"')
case("arm/side-capitalised", lambda g, _: NaoArm("Right"), ConfigError, '"right" or "left"')
case("arm/side-none", lambda g, _: NaoArm(None), ConfigError, '"right" or "left"')
case("arm/pen-offset-3", lambda g, _: NaoArm(pen_offset=(0.0, 0.0, 0.0)), ShapeError, "pair of numbers")
case("arm/pen-offset-nan", lambda g, _: NaoArm(pen_offset=(np.nan, 0.0)), NonFiniteError, "pen_offset must be finite")
case("arm/pen-offset-text", lambda g, _: NaoArm(pen_offset=("a", "b")), ShapeError, "real numbers")
case(
    "arm/tablet-centre-inf",
    lambda g, _: NaoArm(tablet_centre=(np.inf, 0.0)),
    NonFiniteError,
    "tablet_centre must be finite",
)
case("arm/from-dict-unknown", lambda g, _: NaoArm.from_dict({"hand": "left"}), ConfigError, "unknown NaoArm settings")
case("arm/from-dict-offset-number", lambda g, _: NaoArm.from_dict({"pen_offset": 3}), ShapeError, "pair of numbers")
case("arm/forward-3", lambda g, _: g.arm.forward(np.zeros(3)), ShapeError, r"\(\.\.\., 2\)")
case("arm/forward-scalar", lambda g, _: g.arm.forward(1.0), ShapeError, r"\(\.\.\., 2\)")
case("arm/forward-nan", lambda g, _: g.arm.forward([np.nan, 0.0]), NonFiniteError, "finite")
case(
    "arm/forward-inf", lambda g, _: g.arm.forward([[0.0, 0.0], [0.0, np.inf]]), NonFiniteError, r"q\[1\] must be finite"
)
case("arm/forward-strings", lambda g, _: g.arm.forward(["0.1", "0.2"]), ShapeError, "real numbers")
case("arm/forward-complex", lambda g, _: g.arm.forward(np.array([1j, 0.0])), ShapeError, "real numbers")
case("arm/forward-huge", lambda g, _: g.arm.forward(np.broadcast_to(0.0, (HUGE, 2))), ConfigError, "GiB")
case("arm/inverse-unreachable", lambda g, _: g.arm.inverse([5.0, 5.0]), UnreachableError, "out of .*reach")
case("arm/inverse-nan", lambda g, _: g.arm.inverse([np.nan, 0.0]), NonFiniteError, "finite")
case("arm/jacobian-nan", lambda g, _: g.arm.jacobian([0.0, np.nan]), NonFiniteError, "finite")
case("arm/reachable-shape", lambda g, _: g.arm.reachable(np.zeros((3, 3))), ShapeError, r"\(\.\.\., 2\)")
for bad in (0, -1, 1.5, "x", 10**6):
    case(
        f"arm/reach-samples-{bad}",
        lambda g, _, bad=bad: g.arm.reach_fraction(samples=bad),
        ConfigError,
        "samples must be an integer",
    )
case(
    "arm/reach-tablet-dict",
    lambda g, _: g.arm.reach_fraction({"width": 1.0}),
    ConfigError,
    "tablet must be a PenTablet",
)
case("arm/execute-empty", lambda g, _: g.arm.execute(np.zeros((0, 2))), ShapeError, "T >= 1")
case("arm/execute-1-dim", lambda g, _: g.arm.execute(np.zeros(2)), ShapeError, r"\(T, 2\)")
case("arm/execute-nan", lambda g, _: g.arm.execute([[0.0, 0.0], [np.nan, 0.0]]), NonFiniteError, r"targets\[1\]")
case("arm/execute-inf", lambda g, _: g.arm.execute([[0.0, 0.0], [np.inf, 0.0]]), NonFiniteError, r"targets\[1\]")
case("arm/execute-complex", lambda g, _: g.arm.execute(np.zeros((3, 2)) + 1j), ShapeError, "real numbers")
case("arm/execute-huge", lambda g, _: g.arm.execute(np.broadcast_to(0.0, (HUGE, 2))), ConfigError, "GiB")
case(
    "arm/execute-seed-negative",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), seed=-1),
    ConfigError,
    "seed must be an integer",
)
case(
    "arm/execute-seed-2**64",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), seed=2**64),
    ConfigError,
    "seed must be an integer",
)
case(
    "arm/execute-seed-float",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), seed=1.5),
    ConfigError,
    "seed must be an integer",
)
case(
    "arm/execute-start-nan",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), start=(np.nan, 0.0)),
    NonFiniteError,
    "start must be finite",
)
case(
    "arm/execute-start-3",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), start=(0.0, 0.0, 0.0)),
    ShapeError,
    "start must be a pair",
)
case(
    "arm/execute-motor-text",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), motor="fast"),
    ConfigError,
    "motor must be a MotorModel",
)
case(
    "arm/execute-tablet-text",
    lambda g, _: g.arm.execute(np.zeros((3, 2)), tablet="big"),
    ConfigError,
    "tablet must be a PenTablet",
)
case("tablet/width-0", lambda g, _: PenTablet(width=0), ConfigError, "width must be finite and > 0")
case("tablet/width-nan", lambda g, _: PenTablet(width=float("nan")), ConfigError, "width must be finite")
case("tablet/height-inf", lambda g, _: PenTablet(height=float("inf")), ConfigError, "height must be finite")
case("tablet/width-text", lambda g, _: PenTablet(width="wide"), ConfigError, "width must be a number")
case("tablet/resolution-huge", lambda g, _: PenTablet(resolution=1e10), ConfigError, "larger than its active area")
case(
    "tablet/proximity-negative",
    lambda g, _: PenTablet(proximity_height=-1.0),
    ConfigError,
    "proximity_height must be finite and >= 0",
)
case(
    "tablet/from-dict-unknown",
    lambda g, _: PenTablet.from_dict({"colour": 1}),
    ConfigError,
    "unknown PenTablet settings",
)
case("tablet/contains-3", lambda g, _: PenTablet().contains(np.zeros(3)), ShapeError, r"\(\.\.\., 2\)")
case("tablet/contains-nan", lambda g, _: PenTablet().contains([np.nan, 0.0]), NonFiniteError, "finite")
case(
    "tablet/read-nan",
    lambda g, _: PenTablet().read([[0.0, 0.0], [np.nan, 0.0]]),
    NonFiniteError,
    r"pen\[1\] must be finite",
)
case(
    "tablet/read-height-nan",
    lambda g, _: PenTablet().read([0.0, 0.0], height=np.nan),
    NonFiniteError,
    "height holds NaN",
)
case(
    "tablet/read-height-shape",
    lambda g, _: PenTablet().read(np.zeros((3, 2)), height=np.zeros(2)),
    ShapeError,
    "height must be a number or have shape",
)
case(
    "tablet/read-height-text",
    lambda g, _: PenTablet().read(np.zeros((3, 2)), height="a"),
    ShapeError,
    "height must hold real numbers",
)
case("motor/fps-0", lambda g, _: MotorModel(fps=0), ConfigError, "fps must be finite and > 0")
case("motor/fps-nan", lambda g, _: MotorModel(fps=float("nan")), ConfigError, "fps must be finite")
case("motor/fps-text", lambda g, _: MotorModel(fps="x"), ConfigError, "fps must be a number")
case("motor/fps-none", lambda g, _: MotorModel(fps=None), ConfigError, "fps must be a number")
case("motor/lag-negative", lambda g, _: MotorModel(lag=-1), ConfigError, "lag must be finite and >= 0")
case("motor/noise-inf", lambda g, _: MotorModel(noise_sd=float("inf")), ConfigError, "noise_sd must be finite")
case("motor/max-speed-0", lambda g, _: MotorModel(max_speed=0), ConfigError, "max_speed must be finite and > 0")
case(
    "motor/from-dict-unknown",
    lambda g, _: MotorModel.from_dict({"speed": 1}),
    ConfigError,
    "unknown MotorModel settings",
)

# --- the drawing agent, its shapes and measures -------------------------------------------------------

LINE = np.column_stack([np.linspace(0.0, 0.02, 10), np.zeros(10)])

case("agent/two-frames", lambda g, _: g.agent.draw(LINE[:2]), ShapeError, "at least 3 frames")
case("agent/batch-to-draw", lambda g, _: g.agent.draw(np.stack([LINE, LINE])), ShapeError, "use draw_all")
case("agent/empty", lambda g, _: g.agent.draw(np.zeros((0, 2))), ShapeError, "empty")
case("agent/three-columns", lambda g, _: g.agent.draw(np.zeros((10, 3))), ShapeError, r"\(T, 2\)")
case(
    "agent/nan",
    lambda g, _: g.agent.draw(np.where(np.arange(20).reshape(10, 2) == 7, np.nan, LINE)),
    NonFiniteError,
    "NaN",
)
case("agent/strings", lambda g, _: g.agent.draw(LINE.astype(str)), ShapeError, "real numbers")
case("agent/complex", lambda g, _: g.agent.draw(LINE + 0j), ShapeError, "real numbers")
case("agent/ragged", lambda g, _: g.agent.draw([[0.0, 0.0], [0.01]]), ShapeError, "rectangular")
case("agent/huge", lambda g, _: g.agent.draw(np.broadcast_to(np.zeros(2), (HUGE, 2))), ConfigError, "GiB")
case(
    "agent/seed-negative", lambda g, _: g.agent.draw(LINE, seed=-1), ConfigError, "seed must be a non-negative integer"
)
case("agent/unknown-shape", lambda g, _: g.agent.draw(LINE, name="hexagon"), ConfigError, "known shapes")
case("agent/draw-all-nothing", lambda g, _: g.agent.draw_all({}), ShapeError, "no trajectories")
case(
    "agent/draw-all-ragged",
    lambda g, _: g.agent.draw_all({"circle_R": LINE, "square_R": LINE[:5]}),
    ShapeError,
    "same shape",
)
case(
    "agent/generate-u0-width",
    lambda g, _: g.agent.generate(np.zeros((1, 5)), np.zeros((1, 3)), LINE),
    ShapeError,
    r"\(S, 6\)",
)
case(
    "agent/generate-u0-nan",
    lambda g, _: g.agent.generate(np.full((1, 6), np.nan), np.zeros((1, 3)), LINE),
    NonFiniteError,
    "NaN",
)
case(
    "agent/execute-start-1",
    lambda g, _: g.agent.execute(np.zeros((3, 2)), start=np.zeros(1)),
    ShapeError,
    "start must be a pair",
)
case(
    "agent/net-not-mtrnn",
    lambda g, _: DrawingAgent("net", g.agent.normalizer, g.arm),
    ConfigError,
    "net must be a MTRNN",
)
case(
    "agent/arm-text",
    lambda g, _: DrawingAgent(g.agent.net, g.agent.normalizer, "right"),
    ConfigError,
    "arm must be a NaoArm",
)
case(
    "agent/three-io-net",
    lambda g, _: DrawingAgent(MTRNN(MTRNNConfig.drawing(3, 6, 3), 2), g.agent.normalizer, g.arm),
    ConfigError,
    "4-channel",
)
case(
    "agent/recognition-text", lambda g, _: RecognitionSettings(n_iterations="x").validate(), ConfigError, "n_iterations"
)
case("agent/recognition-ratio", lambda g, _: RecognitionSettings(closed_loop=2.0).validate(), ConfigError, r"\[0, 1\]")
case("normalizer/nan", lambda g, _: Normalizer(np.array([np.nan]), np.array([1.0])), NonFiniteError, "finite")
case("normalizer/strings", lambda g, _: Normalizer(np.array(["a"]), np.array([1.0])), ShapeError, "real numbers")
case(
    "normalizer/target-text",
    lambda g, _: Normalizer(np.zeros(1), np.ones(1), "low"),
    ConfigError,
    "target_low must be a number",
)
case("normalizer/channels", lambda g, _: g.agent.normalizer.transform(np.zeros(3)), ShapeError, "4 channels")
case("normalizer/complex", lambda g, _: g.agent.normalizer.transform(np.zeros(4) + 1j), ShapeError, "real numbers")
case("normalizer/from-dict-missing", lambda g, _: Normalizer.from_dict({}), FormatError, "lacks 'low'")
case("normalizer/from-dict-list", lambda g, _: Normalizer.from_dict([1]), FormatError, "mapping")
case(
    "shapes/unknown",
    lambda g, _: shapes.demonstration("hexagon_R", center=(0, 0), radius=0.01),
    ConfigError,
    "known shapes",
)
case(
    "shapes/radius-0",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=0),
    ConfigError,
    "radius must be positive",
)
case(
    "shapes/radius-nan",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=float("nan")),
    NonFiniteError,
    "finite",
)
case(
    "shapes/radius-text",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius="x"),
    ConfigError,
    "radius must be a number",
)
case(
    "shapes/center-3",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0, 0), radius=0.01),
    ShapeError,
    r"\(2,\)",
)
case(
    "shapes/center-text",
    lambda g, _: shapes.demonstration("circle_R", center=("a", "b"), radius=0.01),
    ShapeError,
    "real numbers",
)
case(
    "shapes/steps-2",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=0.01, n_steps=2),
    ConfigError,
    "n_steps",
)
case(
    "shapes/steps-huge",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=0.01, n_steps=HUGE),
    ConfigError,
    "GiB",
)
case(
    "shapes/speed",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=0.01, speed="fast"),
    ConfigError,
    "uniform' or 'human",
)
case(
    "shapes/noise-negative",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=0.01, noise=-1),
    ConfigError,
    "noise must be ≥ 0",
)
case(
    "shapes/seed-negative",
    lambda g, _: shapes.demonstration("circle_R", center=(0, 0), radius=0.01, noise=0.001, seed=-1),
    ConfigError,
    "seed must be an integer",
)
case(
    "shapes/fit-resolution-0",
    lambda g, _: shapes.fit_to_arm(g.arm, resolution=0),
    ConfigError,
    "resolution must be a finite",
)
case(
    "shapes/fit-resolution-tiny",
    lambda g, _: shapes.fit_to_arm(g.arm, resolution=1e-12, n_joint=20),
    ConfigError,
    "GiB",
)
case("shapes/fit-joints-huge", lambda g, _: shapes.fit_to_arm(g.arm, n_joint=10**7), ConfigError, "GiB")
case("metrics/one-dim", lambda g, _: metrics.roundness(np.zeros(4)), ShapeError, r"\(T, 2\)")
case("metrics/empty", lambda g, _: metrics.roundness(np.zeros((0, 2))), ShapeError, "empty")
case("metrics/nan", lambda g, _: metrics.roundness(np.full((4, 2), np.nan)), NonFiniteError, "missing='drop'")
case(
    "metrics/all-nan-dropped",
    lambda g, _: metrics.roundness(np.full((4, 2), np.nan), missing="drop"),
    NonFiniteError,
    "no finite rows",
)
case(
    "metrics/missing-mode",
    lambda g, _: metrics.roundness(np.zeros((4, 2)), missing="skip"),
    ConfigError,
    "'raise' or 'drop'",
)
case("metrics/strings", lambda g, _: metrics.path_length(np.full((4, 2), "a")), ShapeError, "real numbers")
case("metrics/complex", lambda g, _: metrics.mse(np.zeros((3, 2)) + 1j, np.zeros((3, 2))), ShapeError, "real numbers")
case("metrics/mse-lengths", lambda g, _: metrics.mse(np.zeros((3, 2)), np.zeros((4, 2))), ShapeError, "same T")
case("metrics/corners-0", lambda g, _: metrics.corner_sharpness(LINE, 0), ConfigError, "n_corners")
case("metrics/corner-samples-0", lambda g, _: metrics.corner_sharpness(LINE, 3, n_samples=0), ConfigError, "n_samples")
case(
    "metrics/chamfer-huge",
    lambda g, _: metrics.chamfer(np.broadcast_to(0.0, (10**7, 2)), np.broadcast_to(0.0, (10**7, 2))),
    ConfigError,
    "limit",
)

# --- paper 2's world and dataset ---------------------------------------------------------------------


def _tasks() -> Any:
    from devdraw.viewpoint.world import tasks

    return tasks


def _build(out: Any, **kw: Any) -> Any:
    from devdraw.viewpoint import CycleConfig, build_dataset

    args: dict[str, Any] = dict(
        config=CycleConfig(phase_steps=(4, 4, 4, 4), demonstrator=None),
        recordings=1,
        positions=(180.0,),
        objects=("chick",),
        actions=("move-up",),
        progress=False,
    )
    args.update(kw)
    return build_dataset(out, **args)


def _folder_with_a_file(_g: Given, tmp: Path) -> Path:
    (tmp / "mine").mkdir()
    (tmp / "mine" / "notes.txt").write_text("keep me")
    return tmp / "mine"


WORLD: list[tuple[str, Callable[[Given, Any], object], type[BaseException], str]] = [
    ("world/unknown-object", lambda g, _: _tasks().parse_object("duck"), ConfigError, "chick, watering-can"),
    ("world/object-number", lambda g, _: _tasks().parse_object(3), ConfigError, "unknown object"),
    ("world/unknown-action", lambda g, _: _tasks().parse_action("jump"), ConfigError, "move-side, move-up"),
    ("world/position-nan", lambda g, _: _tasks().parse_position(float("nan")), ConfigError, r"\[0, 360\)"),
    ("world/position-360", lambda g, _: _tasks().parse_position(360), ConfigError, r"\[0, 360\)"),
    ("world/position-negative", lambda g, _: _tasks().parse_position(-1e-9), ConfigError, r"\[0, 360\)"),
    ("world/position-inf", lambda g, _: _tasks().parse_position(float("inf")), ConfigError, r"\[0, 360\)"),
    ("world/position-text", lambda g, _: _tasks().parse_position("north"), ConfigError, "number of degrees"),
    ("world/position-none", lambda g, _: _tasks().parse_position(None), ConfigError, "number of degrees"),
    ("dataset/recordings-0", lambda g, t: _build(t / "ds", recordings=0), ConfigError, "recordings must be an integer"),
    (
        "dataset/recordings-text",
        lambda g, t: _build(t / "ds", recordings="5"),
        ConfigError,
        "recordings must be an integer",
    ),
    ("dataset/recordings-huge", lambda g, t: _build(t / "ds", recordings=HUGE), ConfigError, "GB free"),
    ("dataset/workers-0", lambda g, t: _build(t / "ds", workers=0), ConfigError, "workers must be an integer"),
    ("dataset/seed-negative", lambda g, t: _build(t / "ds", seed=-1), ConfigError, "seed must be an integer"),
    ("dataset/position-400", lambda g, t: _build(t / "ds", positions=(400.0,)), ConfigError, r"\[0, 360\)"),
    ("dataset/no-positions", lambda g, t: _build(t / "ds", positions=()), ConfigError, "non-empty list"),
    ("dataset/position-twice", lambda g, t: _build(t / "ds", positions=(150.0, 150.0)), ConfigError, "without repeats"),
    ("dataset/unknown-object", lambda g, t: _build(t / "ds", objects=("duck",)), ConfigError, "unknown object"),
    ("dataset/unknown-action", lambda g, t: _build(t / "ds", actions=("jump",)), ConfigError, "unknown action"),
    (
        "dataset/quick-and-config",
        lambda g, t: _build(t / "ds", quick=True),
        ConfigError,
        "either quick=True or a config",
    ),
]
for _id, _call, _error, _match in WORLD:
    case(_id, _call, _error, _match, viewpoint=True)
case(
    "dataset/out-holds-files",
    lambda g, out: _build(out),
    ConfigError,
    "exists",
    setup=_folder_with_a_file,
    viewpoint=True,
)
case(
    "dataset/overwrite-foreign",
    lambda g, out: _build(out, overwrite=True),
    ConfigError,
    "not a devdraw dataset",
    setup=_folder_with_a_file,
    viewpoint=True,
)
case(
    "dataset/out-is-a-file",
    lambda g, out: _build(out),
    ConfigError,
    "exists",
    setup=lambda g, t: (t / "file").write_text("x") and t / "file",
    viewpoint=True,
)

# --- the CAE -----------------------------------------------------------------------------------------


def _cae_module() -> Any:
    from devdraw.viewpoint.learning import cae

    return cae


CAE_CASES: list[tuple[str, Callable[[Given, Any], object], type[BaseException], str]] = [
    ("cae/image-size", lambda g, _: g.cae.encode(np.zeros((2, 120, 160, 3), np.uint8)), ShapeError, r"\(24, 32, 3\)"),
    ("cae/image-2-dims", lambda g, _: g.cae.encode(np.zeros((24, 32), np.uint8)), ShapeError, r"\(24, 32, 3\)"),
    (
        "cae/image-4-channels",
        lambda g, _: g.cae.encode(np.zeros((1, 24, 32, 4), np.uint8)),
        ShapeError,
        r"\(24, 32, 3\)",
    ),
    ("cae/no-images", lambda g, _: g.cae.encode(np.zeros((0, 24, 32, 3), np.uint8)), ShapeError, "no images"),
    ("cae/image-nan", lambda g, _: g.cae.encode(np.full((1, 24, 32, 3), np.nan, np.float32)), NonFiniteError, "NaN"),
    (
        "cae/image-inf-reconstruct",
        lambda g, _: g.cae.reconstruct(np.full((1, 24, 32, 3), np.inf)),
        NonFiniteError,
        "infinity",
    ),
    ("cae/image-int64", lambda g, _: g.cae.encode(np.zeros((1, 24, 32, 3), np.int64)), ShapeError, "uint8 or float"),
    ("cae/image-strings", lambda g, _: g.cae.encode(np.zeros((1, 24, 32, 3), "U1")), ShapeError, "uint8 or float"),
    ("cae/image-complex", lambda g, _: g.cae.encode(np.zeros((1, 24, 32, 3), complex)), ShapeError, "uint8 or float"),
    ("cae/image-objects", lambda g, _: g.cae.encode(np.zeros((1, 24, 32, 3), object)), ShapeError, "uint8 or float"),
    (
        "cae/batch-size-0",
        lambda g, _: g.cae.encode(np.zeros((2, 24, 32, 3), np.uint8), batch_size=0),
        ConfigError,
        "batch_size",
    ),
    (
        "cae/batch-size-negative",
        lambda g, _: g.cae.reconstruction_mse(np.zeros((2, 24, 32, 3), np.uint8), batch_size=-1),
        ConfigError,
        "batch_size",
    ),
    ("cae/features-width", lambda g, _: g.cae.decode(np.zeros((2, 5))), ShapeError, "dimension of 4"),
    ("cae/features-nan", lambda g, _: g.cae.decode(np.full((2, 4), np.nan)), NonFiniteError, "NaN"),
    ("cae/features-strings", lambda g, _: g.cae.decode(np.array(["a"] * 4)), ShapeError, "real numbers"),
    ("cae/features-complex", lambda g, _: g.cae.decode(np.zeros(4, complex)), ShapeError, "real numbers"),
    ("cae/decode-batch-0", lambda g, _: g.cae.decode(np.zeros((2, 4)), batch_size=0), ConfigError, "batch_size"),
    (
        "cae/fit-frames",
        lambda g, _: g.cae.fit(np.zeros((8, 24, 32, 3), np.uint8), n_updates=1, progress=False),
        ShapeError,
        r"\(N, T, H, W, C\)",
    ),
    (
        "cae/fit-window",
        lambda g, _: g.cae.fit(
            np.zeros((1, 8, 24, 32, 3), np.uint8), n_updates=1, batch_size=16, window=16, progress=False
        ),
        ConfigError,
        "longer than the recordings",
    ),
    (
        "cae/fit-updates-float",
        lambda g, _: g.cae.fit(np.zeros((1, 8, 24, 32, 3), np.uint8), n_updates=1.5, progress=False),
        ConfigError,
        "n_updates",
    ),
    (
        "cae/fit-eta-text",
        lambda g, _: g.cae.fit(np.zeros((1, 8, 24, 32, 3), np.uint8), n_updates=1, eta="x", progress=False),
        ConfigError,
        "eta must be a number",
    ),
    (
        "cae/fit-instances-text",
        lambda g, _: g.cae.fit(
            np.zeros((1, 8, 24, 32, 3), np.uint8), n_updates=1, batch_size=4, window=4, instances=["a"], progress=False
        ),
        ConfigError,
        "instances",
    ),
    (
        "cae/fit-instance-out-of-range",
        lambda g, _: g.cae.fit(
            np.zeros((1, 8, 24, 32, 3), np.uint8), n_updates=1, batch_size=4, window=4, instances=[5], progress=False
        ),
        ConfigError,
        "indices into 1",
    ),
    (
        "cae/seed-2**64",
        lambda g, _: _cae_module().CAE(_cae_module().CAEConfig.tiny(), seed=2**64),
        ConfigError,
        "seed must be an integer",
    ),
    (
        "cae/threads-text",
        lambda g, _: _cae_module().CAE(_cae_module().CAEConfig.tiny(), n_threads="two"),
        ConfigError,
        "n_threads",
    ),
    (
        "cae/unknown-device",
        lambda g, _: _cae_module().CAE(_cae_module().CAEConfig.tiny(), device="tpu"),
        ConfigError,
        "'cpu' or 'cuda'",
    ),
    (
        "cae/unknown-precision",
        lambda g, _: _cae_module().CAE(_cae_module().CAEConfig.tiny(), precision="float8"),
        ConfigError,
        "precision",
    ),
    ("cae/huge-hidden-layer", lambda g, _: _cae_module().CAE(_cae_module().CAEConfig(hidden=HUGE)), ConfigError, "GiB"),
    ("cae/image-shape-text", lambda g, _: _cae_module().CAEConfig(image_shape="abc"), ConfigError, "image_shape"),
    ("cae/hidden-text", lambda g, _: _cae_module().CAEConfig(hidden="x"), ConfigError, "hidden must be an integer"),
    (
        "cae/config-missing-keys",
        lambda g, _: _cae_module().CAEConfig.from_dict({}),
        ConfigError,
        "not a CAE architecture",
    ),
]
for _id, _call, _error, _match in CAE_CASES:
    case(_id, _call, _error, _match, viewpoint=True)

# --- every load: corrupt, truncated, empty, foreign files --------------------------------------------


def _mtrnn_load(g: Given, p: Any) -> object:
    return MTRNN.load(p)


def _agent_load(g: Given, p: Any) -> object:
    return DrawingAgent.load(p)


def _cae_load(g: Given, p: Any) -> object:
    return _cae_module().CAE.load(p)


def _dataset_load(g: Given, p: Any) -> object:
    from devdraw.viewpoint import ViewpointDataset

    return ViewpointDataset.load(p)


def _write(name: str, data: Callable[[Given], bytes]) -> Callable[[Given, Path], Path]:
    def setup(g: Given, tmp: Path) -> Path:
        (tmp / name).write_bytes(data(g))
        return tmp / name

    return setup


def _npz_bytes(**arrays: Any) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _variant(
    source: Callable[[Given], Path],
    meta: Callable[[dict[str, Any]], object] | None = None,
    arrays: Callable[[dict[str, np.ndarray]], object] | None = None,
) -> Callable[[Given], bytes]:
    """A devdraw ``.npz`` file with its metadata or arrays changed."""

    def data(g: Given) -> bytes:
        with np.load(source(g)) as f:
            content = {k: f[k] for k in f.files}
        m = json.loads(str(content.pop("meta")))
        if meta is not None:
            meta(m)
        if arrays is not None:
            arrays(content)
        return _npz_bytes(**content, meta=np.array(json.dumps(m)))

    return data


GARBAGE = bytes(range(256)) * 8


def _zip_bytes() -> bytes:
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("hello.txt", "hi")
    return buf.getvalue()


def _set(path: str, value: Any) -> Callable[[dict[str, Any]], None]:
    """Sets ``d[a][b]...`` for ``path`` "a/b/..."."""
    keys = path.split("/")

    def f(d: dict[str, Any]) -> None:
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value

    return f


def _nan_array(name: str) -> Callable[[dict[str, np.ndarray]], None]:
    def f(a: dict[str, np.ndarray]) -> None:
        a[name] = np.full_like(a[name], np.nan)

    return f


MTRNN_FILE = lambda g: g.net_file  # noqa: E731
for _id, _meta, _arrays in [
    ("config-huge-layer", _set("config/n_fast", 10**9), None),
    ("config-unknown-key", _set("config/colour", "red"), None),
    ("config-tau-text", _set("config/tau_fast", "slow"), None),
    ("dtype-float16", _set("dtype", "float16"), None),
    ("seed-2**70", _set("seed", 2**70), None),
    ("threads-2**70", _set("n_threads", 2**70), None),
    ("optimizer-step-negative", _set("optimizer_step", -1), None),
    ("optimizer-step-2**70", _set("optimizer_step", 2**70), None),
    ("parameters-nan", None, _nan_array("param/u0_slow")),
    ("parameter-missing", None, lambda a: a.pop("param/w_slow_slow")),
    ("parameter-strings", None, lambda a: a.__setitem__("param/u0_slow", np.full((2, 3), "a"))),
    ("moments-nan", None, _nan_array("opt/v_w")),
    ("moments-strings", None, lambda a: a.__setitem__("opt/m_w", np.full(a["opt/m_w"].shape, "a"))),
    ("moments-wrong-size", None, lambda a: a.__setitem__("opt/m_w", np.zeros(5))),
    ("history-strings", None, lambda a: a.__setitem__("history", np.array(["a"]))),
    ("history-2-dims", None, lambda a: a.__setitem__("history", np.zeros((1, 1)))),
]:
    case(
        f"load-mtrnn/{_id}",
        _mtrnn_load,
        FormatError,
        "not a consistent devdraw MTRNN file",
        setup=_write("net.npz", _variant(MTRNN_FILE, _meta, _arrays)),
    )
AGENT_FILE = lambda g: g.agent_file  # noqa: E731
for _id, _meta, _arrays in [
    ("normalizer-null", _set("normalizer/low", [None, 0.0, 0.0, 0.0]), None),
    ("normalizer-missing", lambda m: m.pop("normalizer"), None),
    ("normalizer-text", _set("normalizer/target_low", "low"), None),
    ("arm-side", _set("arm/side", "middle"), None),
    ("arm-offset-number", _set("arm/pen_offset", 3), None),
    ("motor-negative-fps", _set("motor", {"fps": -1.0}), None),
    ("tablet-unknown-key", _set("tablet", {"colour": 1}), None),
    ("recognition-unknown-key", _set("recognition/speed", 1), None),
    ("model-garbage", None, lambda a: a.__setitem__("model", np.frombuffer(GARBAGE, np.uint8))),
]:
    case(
        f"load-agent/{_id}",
        _agent_load,
        FormatError,
        "not a consistent devdraw drawing agent",
        setup=_write("agent.npz", _variant(AGENT_FILE, _meta, _arrays)),
    )


def _cae_state(change: Callable[[dict[str, Any]], object]) -> Callable[[Given], bytes]:
    def data(g: Given) -> bytes:
        import torch

        state = g.cae.state_dict()
        change(state)
        buf = io.BytesIO()
        torch.save(state, buf)
        return buf.getvalue()

    return data


def _nan_weights(s: dict[str, Any]) -> None:
    for v in s["model"].values():
        v.fill_(float("nan"))


for _id, _change, _match in [
    ("huge-hidden-layer", _set("config/hidden", HUGE), "GiB"),
    ("huge-channels", _set("config/conv_channels", [4, 8, 10**9]), "GiB"),
    ("architecture-text", _set("config/image_shape", "abc"), "architecture"),
    ("version-9", _set("version", 9), "version 9"),
    ("weights-missing", lambda s: s.pop("model"), "model"),
    ("weights-nan", _nan_weights, "NaN"),
    ("sampler-garbage", _set("sampler", {"bit_generator": "MT19937?"}), "consistent"),
    ("history-list", _set("history", [1.0]), "consistent"),
]:
    case(f"load-cae/{_id}", _cae_load, FormatError, _match, setup=_write("cae.pt", _cae_state(_change)), viewpoint=True)


def _dataset_copy(change: Callable[[Path], object]) -> Callable[[Given, Path], Path]:
    def setup(g: Given, tmp: Path) -> Path:
        shutil.copytree(g.dataset, tmp / "ds")
        change(tmp / "ds")
        return tmp / "ds"

    return setup


def _manifest(change: Callable[[dict[str, Any]], object]) -> Callable[[Path], None]:
    def f(folder: Path) -> None:
        m = json.loads((folder / "manifest.json").read_text())
        change(m)
        (folder / "manifest.json").write_text(json.dumps(m))

    return f


for _id, _setup in [
    ("missing", lambda g, t: t / "nothing.here"),
    ("empty-folder", lambda g, t: (t / "empty").mkdir() or t / "empty"),
    ("a-file", lambda g, t: (t / "file").write_bytes(GARBAGE) and t / "file"),
    ("manifest-empty", _dataset_copy(lambda p: (p / "manifest.json").write_text(""))),
    ("manifest-garbage", _dataset_copy(lambda p: (p / "manifest.json").write_bytes(GARBAGE))),
    ("manifest-list", _dataset_copy(lambda p: (p / "manifest.json").write_text("[]"))),
    ("manifest-a-folder", _dataset_copy(lambda p: ((p / "manifest.json").unlink(), (p / "manifest.json").mkdir()))),
    ("other-format", _dataset_copy(_manifest(_set("format", "devdraw.mtrnn")))),
    ("version-2", _dataset_copy(_manifest(_set("version", 2)))),
    ("no-arrays", _dataset_copy(_manifest(lambda m: m.pop("arrays")))),
    ("array-outside", _dataset_copy(_manifest(_set("arrays/joints/file", "/etc/passwd")))),
    ("array-missing", _dataset_copy(lambda p: (p / "joints.npy").unlink())),
    (
        "array-truncated",
        _dataset_copy(lambda p: (p / "images.npy").write_bytes((p / "images.npy").read_bytes()[:1000])),
    ),
    ("array-empty", _dataset_copy(lambda p: (p / "joints.npy").write_bytes(b""))),
    ("array-garbage", _dataset_copy(lambda p: (p / "joints.npy").write_bytes(GARBAGE))),
    ("array-shape", _dataset_copy(lambda p: np.save(p / "joints.npy", np.zeros((1, 3, 10), np.float32)))),
    ("instances-mismatch", _dataset_copy(_manifest(_set("instances", [])))),
    ("phase-steps-mismatch", _dataset_copy(_manifest(_set("phase_steps", [4, 4, 4, 5])))),
    ("seed-text", _dataset_copy(_manifest(_set("seed", "x")))),
]:
    case(
        f"load-dataset/{_id}",
        _dataset_load,
        FormatError,
        "manifest|not a|cannot|format version|does not|steps",
        setup=_setup,
        viewpoint=True,
    )


# --- the test of the table ---------------------------------------------------------------------------


@pytest.mark.parametrize("bad", CASES)
def test_bad_input_gives_a_clear_devdraw_error(bad: Case, given: Given, tmp_path: Path) -> None:
    if bad.viewpoint and not HAS_VIEWPOINT:
        pytest.skip("needs the viewpoint extra (torch, pymunk)")
    if bad.viewpoint:
        _cae_module(), _tasks()  # imported before the clock starts: the time limit is for refusing, not importing torch
    arg = tmp_path if bad.setup is None else bad.setup(given, tmp_path)
    before = _files(tmp_path)
    t0 = time.perf_counter()
    # BaseException: pyo3's PanicException is one. The message must match the case's keyword.
    with pytest.raises(BaseException, match=re.compile(bad.match, re.IGNORECASE)) as caught:
        bad.call(given, arg)
    elapsed = time.perf_counter() - t0
    err = caught.value
    assert type(err) is bad.error, (
        f"expected {bad.error.__name__}, got {type(err).__module__}.{type(err).__name__}: {err}"
    )
    message = str(err)
    assert "\n" not in message, f"the message is not one line: {message!r}"
    assert _files(tmp_path) == before, "a file was left behind"
    assert elapsed < SECONDS, f"took {elapsed:.1f} s to refuse"


def test_the_table_is_large() -> None:
    assert len(CASES) >= 45


# --- saving where a folder stands: the temporary file is removed ----------------------------------


@pytest.mark.parametrize("what", ["mtrnn", "agent", "cae"])
def test_saving_over_a_folder_leaves_no_temporary_file(what: str, given: Given, tmp_path: Path) -> None:
    if what == "cae" and not HAS_VIEWPOINT:
        pytest.skip("needs the viewpoint extra (torch)")
    target = tmp_path / "target"
    (target / "inside").mkdir(parents=True)
    obj = {"mtrnn": lambda: given.net, "agent": lambda: given.agent, "cae": lambda: given.cae}[what]()
    with pytest.raises(IsADirectoryError, match="Is a directory"):
        obj.save(target)
    assert _files(tmp_path) == {"target", "target/inside"}


# --- the command line ----------------------------------------------------------------------------------


def _cli_env() -> dict[str, str]:
    """This process's environment with the devdraw under test first on the path (the source tree
    in a checkout, site-packages after ``pip install``)."""
    env = dict(os.environ)
    src = str(PACKAGE_PARENT)
    env["PYTHONPATH"] = os.pathsep.join([src, *filter(None, [env.get("PYTHONPATH")])])
    env.pop("DEVDRAW_DEBUG", None)
    return env


def _file(name: str) -> Callable[[Path], None]:
    return lambda cwd: (cwd / name).write_text("not a folder")


def _foreign_folder(name: str) -> Callable[[Path], None]:
    def make(cwd: Path) -> None:
        (cwd / name).mkdir()
        (cwd / name / "notes.txt").write_text("keep me")

    return make


DS = ["dataset", "--quick", "--no-progress", "--out"]
VP = ["viewpoint", "--quick", "--no-progress"]
CLI: list[Any] = [
    # (id, arguments, a keyword of the one stderr line, what to create in the working folder first, viewpoint extra)
    ("unknown-command", ["frobnicate"], "invalid choice: 'frobnicate'", None, False),
    ("no-command", [], "required: COMMAND", None, False),
    ("unknown-option", ["drawing", "--colour", "red"], "unrecognized arguments: --colour", None, False),
    ("seeds-0", ["drawing", "--seeds", "0"], "--seeds: expected an integer from 1", None, False),
    ("seeds-negative", ["drawing", "--seeds", "-3"], "--seeds: expected an integer", None, False),
    ("seeds-nan", ["drawing", "--seeds", "nan"], "--seeds: expected an integer", None, False),
    ("seeds-text", ["drawing", "--seeds", "five"], "--seeds: expected an integer", None, False),
    ("seeds-huge", ["drawing", "--seeds", "100000000000000"], "--seeds: expected an integer from 1 to", None, False),
    (
        "processes-huge",
        ["drawing", "--processes", "100000000000"],
        "--processes: expected an integer from 1 to 1024",
        None,
        False,
    ),
    ("unknown-arm", ["drawing", "--arm", "middle"], "--arm: invalid choice", None, False),
    (
        "drawing-out-a-file",
        ["drawing", "--quick", "--no-progress", "--out", "taken"],
        "is a file",
        _file("taken"),
        False,
    ),
    ("drawing-out-unwritable", ["drawing", "--quick", "--no-progress", "--out", "/proc/x/run"], "/proc/x", None, False),
    ("position-nan", ["world", "--position", "nan"], r"--position: .*\[0, 360\)", None, False),
    ("position-text", ["world", "--position", "north"], "--position: .*number of degrees", None, False),
    ("world-seed-negative", ["world", "--seed", "-1"], "--seed: expected an integer ≥ 0", None, False),
    ("unknown-object", ["world", "--object", "duck"], "--object: invalid choice", None, False),
    ("sheet-unwritable", ["world", "--quick", "--sheet", "/proc/x/sheet.png"], "/proc/x", None, True),
    ("sheet-a-folder", ["world", "--quick", "--sheet", "."], "is a folder", None, True),
    ("dataset-no-out", ["dataset"], "required: --out", None, False),
    ("dataset-out-holds-files", [*DS, "mine"], "exists", _foreign_folder("mine"), True),
    ("dataset-out-a-file", [*DS, "taken"], "exists", _file("taken"), True),
    ("dataset-out-unwritable", [*DS, "/proc/x"], "/proc", None, True),
    ("recordings-0", [*DS, "new", "--recordings", "0"], "--recordings: expected an integer ≥ 1", None, False),
    ("recordings-huge", [*DS, "new", "--recordings", "100000000000000"], "GB free", None, True),
    ("positions-400", [*DS, "new", "--positions", "150,400"], r"--positions: .*\[0, 360\)", None, False),
    ("positions-twice", [*DS, "new", "--positions", "150,150"], "names a value twice", None, False),
    ("workers-0", [*DS, "new", "--workers", "0"], "--workers: expected an integer from 1 to 1024", None, False),
    ("unknown-action", [*DS, "new", "--actions", "throw"], "--actions: invalid choice 'throw'", None, False),
    ("cae-lr-nan", [*VP, "--cae-lr", "nan"], "--cae-lr: expected a number > 0", None, False),
    ("closed-loop-1.5", [*VP, "--closed-loop", "1.5"], r"--closed-loop: expected a number in \[0, 1\]", None, False),
    (
        "threads-huge",
        [*VP, "--threads", "100000000000000"],
        "--threads: expected an integer from 1 to 1024",
        None,
        False,
    ),
    ("mtrnn-updates-negative", [*VP, "--mtrnn-updates", "-5"], "--mtrnn-updates: expected an integer ≥ 0", None, False),
    ("quick-and-full", ["viewpoint", "--quick", "--full"], "not allowed with", None, False),
    ("unknown-stage", [*VP, "--redo", "everything"], "--redo: invalid choice", None, False),
    ("viewpoint-out-a-file", [*VP, "--out", "taken"], "is a file", _file("taken"), True),
    (
        "viewpoint-out-foreign",
        [*VP, "--out", "mine"],
        "something other than a viewpoint run",
        _foreign_folder("mine"),
        True,
    ),
    ("viewpoint-out-unwritable", [*VP, "--out", "/proc/x"], "/proc/x", None, True),
]


@pytest.mark.parametrize(("args", "match", "prepare", "viewpoint"), [pytest.param(*c[1:], id=c[0]) for c in CLI])
def test_bad_command_line_is_one_line_and_exit_2(
    args: list[str], match: str, prepare: Callable[[Path], None] | None, viewpoint: bool, tmp_path: Path
) -> None:
    if viewpoint and not HAS_VIEWPOINT:
        pytest.skip("needs the viewpoint extra (torch, pymunk)")
    if prepare is not None:
        prepare(tmp_path)
    before = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*")}
    # In tmp_path: a default output folder (runs/...) could never land in the repository.
    r = subprocess.run(
        [sys.executable, "-m", "devdraw.cli", *args],
        cwd=tmp_path,
        env=_cli_env(),
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=60,
    )
    lines = r.stderr.splitlines()
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert re.search(match, lines[0]), lines[0]
    assert lines[0].startswith("devdraw"), lines[0]
    assert r.stdout == "", f"work started before the error: {r.stdout[-500:]!r}"
    assert {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*")} == before, "the command left or changed a file"
