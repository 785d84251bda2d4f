"""Type stubs of the Rust extension ``devdraw._core`` (hand-written; keep in step with crates/devdraw_py)."""

from typing import Any, Generic, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from devdraw.mtrnn import MTRNNConfig
from devdraw.optim import OptimizerSettings

__version__: str

# --- errors ---
# Defined by crates/devdraw_py/src/errors.rs (with these docstrings; tests/core/test_errors.py keeps the
# two equal), each with ``__module__ == "devdraw.errors"``, and re-exported by devdraw/errors.py.

class DevdrawError(Exception):
    """Base class of every error devdraw raises on purpose."""

class ShapeError(DevdrawError, ValueError):
    """An array has the wrong number of dimensions, the wrong sizes, or is empty."""

class NonFiniteError(DevdrawError, ValueError):
    """An input holds NaN or infinity."""

class ConfigError(DevdrawError, ValueError):
    """A setting is out of range (e.g. a time constant below 1) or an option is unknown."""

class UnreachableError(DevdrawError, ValueError):
    """A target lies outside what the arm can reach within its joint limits."""

class DivergenceError(DevdrawError, FloatingPointError):
    """Training or recognition produced NaN or infinity and was stopped."""

class FormatError(DevdrawError, ValueError):
    """A saved file is not a devdraw file, or has a format version this devdraw cannot read."""

class StageError(DevdrawError, RuntimeError):
    """A staged object's step was called before the step it needs (the message names the call to
    make first)."""

class MissingExtraError(DevdrawError, ImportError):
    """A command or function needs an optional dependency that is not installed (the message names
    the extra to install, e.g. ``pip install 'devdraw[viewpoint]'``)."""

# --- end errors ---

# --- nao ---
# Every constant of planar_arm::nao by name: float, list[float] (vectors), list[int] (sizes),
# dict[str, tuple[float, float]] (joint limits) or list[list[float]] (tables); devdraw/nao.py types each.
NAO: dict[str, Any]

def head_pitch_limits(head_yaw: float) -> tuple[float, float]: ...

# --- end nao ---

# --- arm ---
DEFAULT_TABLET_CENTRE: list[float]

def motor_model_defaults() -> dict[str, float]: ...
def pen_tablet_defaults() -> dict[str, float]: ...

class NaoArmCore:
    """planar_arm::NaoArm; arrays are (N, 2) float64 (radians / metres, tablet frame)."""

    def __init__(self, side: str, pen_offset: tuple[float, float], tablet_centre: tuple[float, float]) -> None: ...
    @property
    def side(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def limits(self) -> list[list[float]]: ...
    @property
    def pen_offset(self) -> list[float]: ...
    @property
    def tablet_centre(self) -> list[float]: ...
    @property
    def shoulder(self) -> list[float]: ...
    @property
    def reach(self) -> tuple[float, float]: ...
    def forward(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def elbow(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def inverse(self, p: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def jacobian(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def within_limits(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]: ...
    def clip(self, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def reachable(self, p: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]: ...
    def reach_fraction(self, tablet: PenTabletCore, samples: int) -> float: ...
    def execute(
        self,
        targets: npt.NDArray[np.float64],
        motor: MotorModelCore,
        tablet: PenTabletCore,
        seed: int,
        start: tuple[float, float] | None = None,
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
    ]:
        """(joints (T,2), pen (T,2), pen_height (T,), reading (T,2) NaN where none,
        in_proximity (T,))."""
        ...

_Frame = tuple[list[float], list[float], float, list[float], bool]

class ArmRunCore:
    """planar_arm::ArmRun: frames are (joints, pen, pen_height, reading (NaN when none), in_proximity)."""

    def __init__(
        self,
        arm: NaoArmCore,
        motor: MotorModelCore,
        tablet: PenTabletCore,
        seed: int,
        start: tuple[float, float],
    ) -> None: ...
    def first(self) -> _Frame: ...
    def step(self, target: tuple[float, float]) -> _Frame: ...
    @property
    def n_steps(self) -> int: ...

class PenTabletCore:
    """planar_arm::PenTablet, centred on the tablet frame's origin (metres)."""

    def __init__(self, width: float, height: float, resolution: float, proximity_height: float) -> None: ...
    @property
    def x_range(self) -> tuple[float, float]: ...
    @property
    def y_range(self) -> tuple[float, float]: ...
    def contains(self, p: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]: ...
    def read(
        self, pen: npt.NDArray[np.float64], lift: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """(reading (N,2) NaN where none, in_proximity (N,)); empty lift = pen on the surface."""
        ...

class MotorModelCore:
    """A validated planar_arm::MotorModel."""

    def __init__(
        self,
        fps: float,
        max_speed: float,
        lag: float,
        noise_sd: float,
        outward_roughness_sd: float,
        roughness_speed: float,
        lift_sd: float,
        outward_lift_sd: float,
    ) -> None: ...

# --- end arm ---

# --- mtrnn ---
# Arrays cross flat and C-contiguous in the class's own dtype, shapes beside them; devdraw/mtrnn.py
# reshapes. Settings cross as the Python dataclasses, read by attribute in crates/devdraw_py.
_F = TypeVar("_F", np.float32, np.float64)
_Named = dict[str, tuple[npt.NDArray[_F], tuple[int, int]]]

class _Batch(Generic[_F]):
    """Stub-only base of BatchF64 / BatchF32 (mtrnn::Batch): x (S·T·n) in (S, T, n) order, mask
    None, (n,) or (S·T·n,) of 0/1, ratio (1,) or (n,) in [0, 1]."""

    def __init__(
        self,
        x: npt.NDArray[_F],
        shape: tuple[int, int, int],
        mask: npt.NDArray[_F] | None,
        ratio: npt.NDArray[_F],
    ) -> None: ...
    @property
    def shape(self) -> tuple[int, int, int]: ...

class BatchF64(_Batch[np.float64]): ...
class BatchF32(_Batch[np.float32]): ...

class _Network(Generic[_F]):
    """Stub-only base of NetworkF64 / NetworkF32 (mtrnn::Network). A batch of the other dtype
    raises TypeError."""

    def __init__(self, config: MTRNNConfig, n_seq: int, seed: int, n_threads: int) -> None: ...
    @property
    def n_threads(self) -> int: ...
    @n_threads.setter
    def n_threads(self, n: int) -> None: ...
    @property
    def n_sequences(self) -> int: ...
    @property
    def n_updates(self) -> int: ...
    @property
    def history(self) -> npt.NDArray[np.float64]: ...
    @history.setter
    def history(self, history: npt.NDArray[np.float64]) -> None: ...
    def names(self) -> list[str]: ...
    def state(self) -> _Named[_F]: ...
    def set(self, name: str, values: npt.NDArray[_F], shape: tuple[int, int]) -> None: ...
    def set_initial_states(self, u0: npt.NDArray[_F], n_seq: int) -> None: ...
    def loss_and_gradients(self, batch: BatchF64 | BatchF32) -> tuple[float, _Named[_F]]: ...
    def forward(
        self, batch: BatchF64 | BatchF32, u0: npt.NDArray[_F] | None = None
    ) -> tuple[float, npt.NDArray[_F], npt.NDArray[_F], npt.NDArray[_F], npt.NDArray[_F]]:
        """(loss, outputs (S·T·n), fast (S·T·n_fast), slow (S·T·n_slow), final states (S·n_rec))."""
        ...
    def vjp(
        self,
        batch: BatchF64 | BatchF32,
        u0: npt.NDArray[_F] | None,
        own: float,
        upstream: npt.NDArray[_F] | None,
    ) -> tuple[float, _Named[_F], npt.NDArray[_F]]:
        """(loss, gradients by name, gradient of the frames (S·T·n)) of own × loss + Σ upstream ⊙ y."""
        ...
    def start(
        self, frame: BatchF64 | BatchF32, u0: npt.NDArray[_F] | None = None
    ) -> tuple[npt.NDArray[_F], npt.NDArray[_F]]:
        """(u (S·n_rec), y (S·n)) at t = 0 of a step-by-step run."""
        ...
    def step(
        self, u: npt.NDArray[_F], y: npt.NDArray[_F], t: int, frame: BatchF64 | BatchF32
    ) -> tuple[npt.NDArray[_F], npt.NDArray[_F]]:
        """(u, y) one step after the state (u, y) at t, fed frame."""
        ...
    def train(
        self,
        batch: BatchF64 | BatchF32,
        n_updates: int,
        optimizer: OptimizerSettings,
        shared_initial_state: bool = False,
    ) -> list[float]: ...
    def recognize(
        self,
        batch: BatchF64 | BatchF32,
        u0_init: npt.NDArray[_F],
        optimizer: OptimizerSettings,
        n_iterations: int,
        infer: Literal["both", "slow"] | str,
    ) -> tuple[npt.NDArray[_F], list[float], float]:
        """(u0 (S·n_ctx), loss before each iteration, final loss)."""
        ...
    def optimizer_state(
        self,
    ) -> tuple[int, npt.NDArray[_F], npt.NDArray[_F], npt.NDArray[_F], npt.NDArray[_F]]:
        """(step, m_w, v_w, m_u0, v_u0); the moments are empty before any Adam step."""
        ...
    def set_optimizer_state(
        self,
        step: int,
        m_w: npt.NDArray[_F],
        v_w: npt.NDArray[_F],
        m_u0: npt.NDArray[_F],
        v_u0: npt.NDArray[_F],
    ) -> None: ...

class NetworkF64(_Network[np.float64]): ...
class NetworkF32(_Network[np.float32]): ...

# --- end mtrnn ---
