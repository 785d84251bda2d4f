"""Property-based fuzzing of every entry point of the Rust core, through the public API.

Random shapes, dtypes, memory layouts and values (NaN, infinities, huge and tiny numbers, empty
arrays, sizes no machine holds) go into the MTRNN (construction, forward, loss_and_gradients,
fit, recognize, generate, initial states), the arm (forward, inverse, elbow, jacobian, limits,
reachable, execute, reach_fraction), the pen tablet (read, contains) and the motor model. The only
outcomes allowed are a correct result or a :class:`devdraw.DevdrawError`: no panic (pyo3's
PanicException is a BaseException, so ``_outcome`` catches BaseException), no other exception, no
warning (pytest turns them into errors), no abort, no hang. The examples are derandomized, so a
run is the same on every machine; "correct" is judged only by facts that do not depend on
floating-point details (shapes, finiteness on moderate inputs, ranges of bounded functions).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")  # the test extra

import devdraw  # noqa: E402
from devdraw import MTRNN, MotorModel, MTRNNConfig, NaoArm, PenTablet  # noqa: E402
from hypothesis import HealthCheck, event, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

FUZZ = settings(
    max_examples=500,
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)

HUGE_SIZES = [2**40, 2**61, 2**63, 2**64, 10**15]
"""Sizes refused on any machine (a few TiB at the least, whatever else is small)."""
HUGE_ROWS = [2**40, 2**44]
"""Rows of initial states refused on any machine, yet small enough for a numpy broadcast view."""
SPECIAL = [np.nan, np.inf, -np.inf, 0.0, -0.0, 1e300, -1e300, 5e-324, 3.4e38, 65504.0, 1e-7]
MODERATE = 1e3


@pytest.fixture(autouse=True, scope="module")
def _same_examples_everywhere() -> Iterator[None]:
    """Hypothesis mixes literals found in the code under test ("local constants") into its
    examples; which modules count depends on what the run imported and on whether devdraw is
    installed or run from a checkout. Left out here, the examples are the same in every run (an
    internal of the pinned hypothesis; skipped, at the cost of that sameness, where it is gone)."""
    try:
        from hypothesis.internal.conjecture import providers
        from hypothesis.internal.constants_ast import Constants
    except ImportError:
        yield
        return
    cached = getattr(getattr(providers, "CONSTANTS_CACHE", None), "cache", None)  # an LRUCache's OrderedDict
    if not hasattr(providers, "_get_local_constants") or not hasattr(cached, "clear"):
        yield
        return
    with pytest.MonkeyPatch.context() as mp:
        empty = Constants()
        mp.setattr(providers, "_get_local_constants", lambda: empty)
        cached.clear()  # constants drawn before, local ones included
        yield
    cached.clear()


def _outcome(call: Callable[[], Any]) -> tuple[str, Any]:
    """("ok", result) or ("error", the DevdrawError); anything else fails the test."""
    try:
        result = call()
    except devdraw.DevdrawError as e:
        assert "\n" not in str(e), f"a multi-line message: {e!r}"
        event(type(e).__name__)
        return "error", e
    except BaseException as e:  # PanicException derives from BaseException
        if isinstance(e, KeyboardInterrupt):
            raise
        pytest.fail(f"{type(e).__module__}.{type(e).__name__} instead of a result or a DevdrawError: {e}")
    event("a result")
    return "ok", result


# --- arrays of every kind ---------------------------------------------------------------------------

FLOATS = st.one_of(st.floats(-2.0, 2.0, width=32), st.sampled_from(SPECIAL))
KINDS = [
    "float64",
    "float64",
    "float32",
    "float16",
    "longdouble",
    "int64",
    "int8",
    "uint8",
    "bool",
    "complex",
    "str",
    "object",
    "object-none",
    "timedelta",
]
LAYOUTS = ["c", "c", "fortran", "strided", "reversed", "broadcast"]


@st.composite
def arrays(
    draw: st.DrawFn, shape: tuple[int, ...], *, kinds: list[str] = KINDS, elements: st.SearchStrategy[float] = FLOATS
) -> np.ndarray:
    """An array of ``shape``: any dtype of ``kinds``, any memory layout, values from ``elements``."""
    kind = draw(st.sampled_from(kinds))
    base = draw(hnp.arrays(np.float64, shape, elements=elements))
    with np.errstate(all="ignore"):
        if kind in ("float64", "float32", "float16", "longdouble"):
            a = base.astype(kind)
        elif kind in ("int64", "int8", "uint8"):
            info = np.iinfo(kind)
            a = (
                np.nan_to_num(np.round(base), nan=0.0, posinf=info.max, neginf=info.min)
                .clip(info.min, info.max)
                .astype(kind)
            )
        elif kind == "bool":
            a = base > 0
        elif kind == "complex":
            a = base + 1j * draw(st.sampled_from([0.0, 1.0]))
        elif kind == "str":
            a = base.astype(str)
        elif kind == "object":
            a = base.astype(object)
        elif kind == "object-none":
            a = base.astype(object)
            if a.size:
                a.flat[0] = None
        else:
            a = np.zeros(shape, "m8[s]")
    layout = draw(st.sampled_from(LAYOUTS))
    if layout == "fortran":
        a = np.asfortranarray(a)
    elif layout == "strided" and a.ndim:
        wide = np.repeat(a, 2, axis=-1)
        a = wide[..., ::2]
    elif layout == "reversed" and a.ndim:
        a = a[::-1]
    elif layout == "broadcast" and a.ndim and a.shape[0] > 0:
        a = np.broadcast_to(a[:1], a.shape)
    return a


def _moderate(*arrays_: Any) -> bool:
    """Whether every input is a finite real array of moderate values (where results must be finite)."""
    for a in arrays_:
        if a is None:
            continue
        b = np.asarray(a)
        if b.dtype.kind not in "biuf":
            return False
        with np.errstate(all="ignore"):
            if not (np.all(np.isfinite(b.astype(np.float64))) and np.all(np.abs(b.astype(np.float64)) <= MODERATE)):
                return False
    return True


def shapes(min_ndim: int = 0, max_ndim: int = 4, max_side: int = 5) -> st.SearchStrategy[tuple[int, ...]]:
    return hnp.array_shapes(min_dims=min_ndim, max_dims=max_ndim, min_side=0, max_side=max_side)


NUMERIC = ["float64", "float64", "float64", "float32", "float16", "longdouble", "int64", "uint8"]
"""The dtypes an MTRNN converts (more often drawn than in :data:`KINDS`)."""


def sometimes(good: st.SearchStrategy[Any], bad: st.SearchStrategy[Any], *, weight: int = 3) -> st.SearchStrategy[Any]:
    """``good`` ``weight`` times as often as ``bad`` (a repeated branch of ``one_of`` would not weigh more)."""
    return st.sampled_from([True] * weight + [False]).flatmap(lambda ok: good if ok else bad)


SIZES = sometimes(st.integers(1, 6), st.one_of(st.integers(-2, 0), st.sampled_from(HUGE_SIZES)), weight=12)
"""Mostly valid layer sizes, sometimes non-positive, sometimes no machine's."""

# --- the MTRNN ---------------------------------------------------------------------------------------


@FUZZ
@given(
    preset=st.sampled_from(["drawing", "seq2seq"]),
    n_io=SIZES,
    n_fast=SIZES,
    n_slow=SIZES,
    tau=sometimes(st.floats(1.0, 100.0), st.sampled_from([0.5, np.nan, np.inf, -1.0])),
    n_sequences=SIZES,
    dtype=sometimes(st.sampled_from(["float64", "float32"]), st.sampled_from(["float16", "int"])),
    n_threads=sometimes(st.sampled_from([None, 1, 2, 1024]), st.sampled_from([0, -1, 1025, 2**64, 1.5, "2"])),
)
def test_mtrnn_construction(
    preset: str, n_io: int, n_fast: int, n_slow: int, tau: float, n_sequences: int, dtype: str, n_threads: Any
) -> None:
    def build() -> MTRNN:
        make = MTRNNConfig.drawing if preset == "drawing" else MTRNNConfig.seq2seq
        return MTRNN(
            make(n_io, n_fast, n_slow, tau_fast=max(tau, 1.0) if tau == tau else tau, tau_slow=tau),
            n_sequences,
            dtype=dtype,
            n_threads=n_threads,
        )

    kind, net = _outcome(build)
    if kind == "ok":
        assert net.n_sequences == n_sequences and net.config.n_io == n_io and net.dtype == np.dtype(dtype)
        sd = net.state_dict()
        assert sd["u0_fast"].shape == (n_sequences, n_fast) and all(np.all(np.isfinite(v)) for v in sd.values())
    else:
        assert isinstance(net, devdraw.ConfigError)


@st.composite
def batches(draw: st.DrawFn) -> dict[str, Any]:
    """A small network and a random call's arguments: x, mask, closed_loop (often valid, often not)."""
    preset = draw(st.sampled_from(["drawing", "seq2seq"]))
    dtype = draw(st.sampled_from(["float64", "float32"]))
    n_io, n_seq = draw(st.integers(1, 4)), draw(st.integers(1, 3))
    good = (n_seq, draw(st.integers(1, 6)), n_io)
    shape = draw(sometimes(st.just(good), shapes(max_side=6)))
    values = sometimes(st.floats(0.0, 1.0), st.sampled_from(SPECIAL), weight=20)
    x = draw(sometimes(arrays(shape, kinds=NUMERIC, elements=values), arrays(shape, elements=FLOATS)))
    mask_shape = draw(st.sampled_from(["none", "none", "channels", "full", "other"]))
    mask: Any = None
    if mask_shape != "none":
        mshape = {"channels": (n_io,), "full": tuple(np.shape(x)), "other": draw(shapes(max_side=4))}[mask_shape]
        bits = sometimes(st.sampled_from([0.0, 1.0]), st.sampled_from([0.5, 2.0, np.nan]), weight=30)
        mask = draw(arrays(mshape, kinds=[*NUMERIC, "bool", "str", "complex"], elements=bits))
    ratio = draw(
        sometimes(
            st.floats(0.0, 1.0),
            st.one_of(
                st.sampled_from([1.5, -0.1, np.nan, "half"]),
                arrays((n_io,), elements=st.one_of(st.floats(0.0, 1.0), st.just(2.0))),
                arrays((3,)),
            ),
        )
    )
    method = draw(st.sampled_from(["forward", "loss_and_gradients", "fit", "recognize"]))
    extra: dict[str, Any] = {}
    if method == "fit":
        extra = {
            "n_updates": draw(st.sampled_from([0, 1, 2, -1, 1.5])),
            "progress": False,
            "optimizer": draw(st.sampled_from(["adam", "sgd", "lbfgs"])),
            "clip": draw(st.sampled_from([None, 1.0, 0.0])),
        }
    elif method == "recognize":
        extra = {
            "n_iterations": draw(st.sampled_from([0, 1, 2, -1, 2**64])),
            "infer": draw(st.sampled_from(["both", "slow", "all"])),
        }
    return dict(
        preset=preset, dtype=dtype, n_io=n_io, n_seq=n_seq, x=x, mask=mask, ratio=ratio, method=method, extra=extra
    )


@FUZZ
@given(b=batches())
def test_mtrnn_passes(b: dict[str, Any]) -> None:
    make = MTRNNConfig.drawing if b["preset"] == "drawing" else MTRNNConfig.seq2seq
    net = MTRNN(make(b["n_io"], 3, 2), b["n_seq"], seed=1, dtype=b["dtype"], n_threads=1)
    call = getattr(net, b["method"])
    kind, out = _outcome(lambda: call(b["x"], mask=b["mask"], closed_loop=b["ratio"], **b["extra"]))
    if kind == "error":
        return
    s, t, n = np.shape(b["x"])
    moderate = _moderate(b["x"], b["mask"], b["ratio"])
    if b["method"] == "forward":
        assert out.outputs.shape == (s, t, n) and out.fast.shape == (s, t, 3) and out.slow.shape == (s, t, 2)
        if moderate:
            assert np.all(np.isfinite(out.outputs)) and np.isfinite(out.loss)
            low = 0.0 if b["preset"] == "drawing" else -1.0
            assert np.all((out.outputs >= low) & (out.outputs <= 1.0))
    elif b["method"] == "loss_and_gradients":
        loss, grads = out
        assert set(grads) == set(net.state_dict())
        assert all(grads[k].shape == v.shape for k, v in net.state_dict().items())
        if moderate:
            assert np.isfinite(loss) and all(np.all(np.isfinite(g)) for g in grads.values())
    elif b["method"] == "fit":
        assert out is net and len(net.history_) == net.n_updates_ == b["extra"]["n_updates"]
    else:
        assert out.u0_fast.shape == (s, 3) and out.u0_slow.shape == (s, 2)
        assert out.history_.shape == (b["extra"]["n_iterations"],)


@FUZZ
@given(
    rows=sometimes(st.integers(1, 3), st.sampled_from([0, *HUGE_ROWS])),
    width_fast=sometimes(st.just(3), st.sampled_from([2, 4])),
    width_slow=sometimes(st.just(2), st.sampled_from([1, 3])),
    values=sometimes(
        st.just("normal"), st.sampled_from(["nan", "inf", "huge", "strings", "complex", "objects"]), weight=6
    ),
    n_steps=sometimes(st.integers(1, 6), st.sampled_from([0, -1, 1.5, 2**40, 2**64])),
    what=st.sampled_from(["set", "generate", "forward"]),
    dtype=st.sampled_from(["float64", "float32"]),
)
def test_mtrnn_initial_states(
    rows: int, width_fast: int, width_slow: int, values: str, n_steps: Any, what: str, dtype: str
) -> None:
    net = MTRNN(MTRNNConfig.drawing(2, 3, 2), 2, dtype=dtype, n_threads=1)
    fill = {"normal": 0.5, "nan": np.nan, "inf": np.inf, "huge": 1e300, "strings": "a", "complex": 1j, "objects": None}[
        values
    ]
    dt = {"strings": "U1", "complex": complex, "objects": object}.get(values, np.float64)
    u0f = np.broadcast_to(np.array(fill, dtype=dt), (rows, width_fast))
    u0s = np.broadcast_to(np.array(0.0), (rows, width_slow))
    if what == "set":
        kind, out = _outcome(lambda: net.set_initial_states(u0f, u0s))
        if kind == "ok":
            assert net.n_sequences == rows and np.array_equal(net.state_dict()["u0_fast"], np.asarray(u0f, dtype=dtype))
    elif what == "generate":
        kind, out = _outcome(lambda: net.generate(u0f, u0s, n_steps))
        if kind == "ok":
            assert out.outputs.shape == (rows, n_steps, 2)
            if values == "normal":
                assert np.all(np.isfinite(out.outputs))
    else:
        kind, out = _outcome(
            lambda: net.forward(np.full((rows if rows <= 3 else 2, 3, 2), 0.5), u0_fast=u0f, u0_slow=u0s)
        )
        if kind == "ok":
            assert out.outputs.shape == (rows, 3, 2)
    if kind == "ok":
        assert 1 <= rows <= 3 and width_fast == 3 and width_slow == 2 and values in ("normal", "huge")


# --- the arm, the tablet, the motor model -----------------------------------------------------------

ARM_METHODS = ["forward", "inverse", "elbow", "jacobian", "within_limits", "clip", "reachable"]
POSITIONS = st.one_of(st.floats(-0.3, 0.3), st.floats(-3.0, 3.0), st.sampled_from(SPECIAL))


@FUZZ
@given(
    side=st.sampled_from(["right", "left", "right", "up", None, 3]), method=st.sampled_from(ARM_METHODS), data=st.data()
)
def test_arm_kinematics(side: Any, method: str, data: st.DataObject) -> None:
    kind, arm = _outcome(lambda: NaoArm(side))
    if kind == "error":
        assert side not in ("right", "left")
        return
    shape = data.draw(st.one_of(shapes(1, 3).map(lambda s: (*s[:-1], 2)), shapes(0, 3)))
    p = data.draw(arrays(shape, elements=POSITIONS))
    kind, out = _outcome(lambda: getattr(arm, method)(p))
    if kind == "error":
        return
    lead = np.shape(p)[:-1]
    expected = {"jacobian": lead + (2, 2), "within_limits": lead, "reachable": lead}.get(method, lead + (2,))
    assert out.shape == expected
    if method in ("forward", "elbow", "jacobian", "clip") and _moderate(p):
        assert np.all(np.isfinite(out))


@st.composite
def motors(draw: st.DrawFn) -> dict[str, Any]:
    names = MotorModel._names()
    bad = st.sampled_from([0.0, -1.0, np.nan, np.inf, 1e308, 5e-324, "x", None])
    picks = draw(st.lists(st.sampled_from(names), max_size=2, unique=True))
    return {name: draw(st.one_of(st.floats(0.0, 50.0), bad)) for name in picks}


@st.composite
def tablets(draw: st.DrawFn) -> dict[str, Any]:
    bad = st.sampled_from([0.0, -1.0, np.nan, np.inf, 1e308, 5e-324, 1e-300, "x"])
    picks = draw(st.lists(st.sampled_from(list(PenTablet._NAMES)), max_size=2, unique=True))
    return {name: draw(st.one_of(st.floats(1e-6, 0.5), bad)) for name in picks}


@FUZZ
@given(
    motor=motors(),
    tablet=tablets(),
    seed=st.sampled_from([0, 7, -1, 2**63, 2**64 - 1, 2**64, 1.5]),
    start=st.sampled_from([None, (0.0, 0.5), (np.nan, 0.0), (0.0, 0.0, 0.0), (10.0, -10.0)]),
    data=st.data(),
)
def test_arm_execute(motor: dict[str, Any], tablet: dict[str, Any], seed: Any, start: Any, data: st.DataObject) -> None:
    arm = NaoArm(data.draw(st.sampled_from(["right", "left"])))
    shape = data.draw(st.one_of(st.integers(0, 12).map(lambda t: (t, 2)), shapes(0, 3, max_side=4)))
    targets = data.draw(arrays(shape, elements=POSITIONS))
    kind, m = _outcome(lambda: MotorModel(**motor))
    kind2, tab = _outcome(lambda: PenTablet(**tablet))
    if kind == "error" or kind2 == "error":
        return
    kind, ex = _outcome(lambda: arm.execute(targets, motor=m, tablet=tab, seed=seed, start=start))
    if kind == "error":
        return
    t = np.shape(targets)[0]
    assert len(ex) == t and ex.joints.shape == ex.pen.shape == ex.reading.shape == (t, 2)
    assert ex.in_proximity.shape == ex.pen_height.shape == (t,) and ex.in_proximity.dtype == np.bool_
    assert np.array_equal(np.isnan(ex.reading).any(axis=1), ~ex.in_proximity)  # a reading exactly where in proximity
    assert np.all(np.isfinite(ex.joints)) and np.all(np.isfinite(ex.pen)) and np.all(ex.pen_height >= 0)
    lim = arm.limits
    assert np.all((ex.joints >= lim[:, 0]) & (ex.joints <= lim[:, 1]))  # the motor keeps the joints within limits


@FUZZ
@given(
    tablet=tablets(),
    samples=st.one_of(st.integers(-2, 40), st.sampled_from([10**6, 2**64, 1.5, "x", None])),
    side=st.sampled_from(["right", "left"]),
)
def test_reach_fraction(tablet: dict[str, Any], samples: Any, side: str) -> None:
    kind, tab = _outcome(lambda: PenTablet(**tablet))
    if kind == "error":
        return
    kind, f = _outcome(lambda: NaoArm(side).reach_fraction(tab, samples=samples))
    if kind == "ok":
        assert 0.0 <= f <= 1.0 and isinstance(samples, int) and 1 <= samples <= 10_000


@FUZZ
@given(
    tablet=tablets(),
    what=st.sampled_from(["read", "contains"]),
    height=st.sampled_from(["none", "scalar", "array", "wrong"]),
    data=st.data(),
)
def test_tablet_read_and_contains(tablet: dict[str, Any], what: str, height: str, data: st.DataObject) -> None:
    kind, tab = _outcome(lambda: PenTablet(**tablet))
    if kind == "error":
        return
    shape = data.draw(st.one_of(shapes(1, 3).map(lambda s: (*s[:-1], 2)), shapes(0, 3)))
    pen = data.draw(arrays(shape, elements=st.one_of(st.floats(-0.1, 0.1), st.sampled_from(SPECIAL))))
    if what == "contains":
        kind, inside = _outcome(lambda: tab.contains(pen))
        if kind == "ok":
            assert inside.shape == np.shape(pen)[:-1] and inside.dtype == np.bool_
        return
    lead = np.shape(pen)[:-1]
    h: Any = {
        "none": None,
        "scalar": data.draw(st.sampled_from([0.0, 0.001, 0.01, -0.001, np.nan, np.inf, "a"])),
        "array": data.draw(arrays(lead, elements=st.one_of(st.floats(0.0, 0.01), st.sampled_from(SPECIAL)))),
        "wrong": np.zeros((7,)),
    }[height]
    kind, out = _outcome(lambda: tab.read(pen, height=h))
    if kind == "error":
        return
    reading, near = out
    assert reading.shape == lead + (2,) and near.shape == lead
    assert np.array_equal(np.isnan(reading).any(axis=-1), ~near) and not np.isnan(reading[near]).any()
    (x0, x1), (y0, y1) = tab.x_range, tab.y_range
    r = reading[near]
    assert np.all((r[:, 0] >= x0) & (r[:, 0] <= x1) & (r[:, 1] >= y0) & (r[:, 1] <= y1))  # readings lie on the tablet
