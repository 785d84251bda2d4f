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
DEFAULT_TABLET_CENTRE: list[float]

def motor_model_defaults() -> dict[str, float]: ...
def pen_tablet_defaults() -> dict[str, float]: ...

class NaoArmCore:
    """planar_arm::NaoArm; arrays are (N, 2) float64 (radians / metres, tablet frame)."""

    def __init__(
        self, side: str, pen_offset: tuple[float, float], tablet_centre: tuple[float, float]
    ) -> None: ...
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

class PenTabletCore:
    """planar_arm::PenTablet, centred on the tablet frame's origin (metres)."""

    def __init__(
        self, width: float, height: float, resolution: float, proximity_height: float
    ) -> None: ...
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
# Arrays cross flat and C-contiguous, shapes beside them; devdraw/mtrnn.py reshapes.
_Named = dict[str, tuple[npt.NDArray[Any], tuple[int, int]]]

class BatchF64:
    def __init__(
        self,
        x: npt.NDArray[np.float64],
        shape: tuple[int, int, int],
        mask: npt.NDArray[np.float64] | None,
        ratio: npt.NDArray[np.float64],
    ) -> None: ...
    @property
    def shape(self) -> tuple[int, int, int]: ...

class BatchF32:
    def __init__(
        self,
        x: npt.NDArray[np.float32],
        shape: tuple[int, int, int],
        mask: npt.NDArray[np.float32] | None,
        ratio: npt.NDArray[np.float32],
    ) -> None: ...
    @property
    def shape(self) -> tuple[int, int, int]: ...

class NetworkF64:
    def __init__(
        self,
        preset: str,
        n_io: int,
        n_fast: int,
        n_slow: int,
        tau_io: float,
        tau_fast: float,
        tau_slow: float,
        use_bias: bool,
        n_seq: int,
        seed: int,
        n_threads: int,
    ) -> None: ...
    n_threads: int
    @property
    def n_sequences(self) -> int: ...
    def names(self) -> list[str]: ...
    def state(self) -> _Named: ...
    def set(self, name: str, values: npt.NDArray[Any], shape: tuple[int, int]) -> None: ...
    def set_initial_states(self, u0: npt.NDArray[Any], n_seq: int) -> None: ...
    def loss_and_gradients(self, batch: BatchF64 | BatchF32) -> tuple[float, _Named]: ...
    def forward(
        self, batch: BatchF64 | BatchF32, u0: npt.NDArray[Any] | None = None
    ) -> tuple[float, npt.NDArray[Any], npt.NDArray[Any], npt.NDArray[Any]]: ...
    def train(
        self,
        batch: BatchF64 | BatchF32,
        n_updates: int,
        method: str,
        lr: float,
        lr_u0: float,
        beta1: float,
        beta2: float,
        eps: float,
        clip: float | None,
    ) -> list[float]: ...
    def recognize(
        self,
        batch: BatchF64 | BatchF32,
        u0_init: npt.NDArray[Any],
        n_iterations: int,
        method: str,
        lr: float,
        beta1: float,
        beta2: float,
        eps: float,
        clip: float | None,
        infer_fast: bool,
        infer_slow: bool,
    ) -> tuple[npt.NDArray[Any], list[float], float]: ...
    def optimizer_state(
        self,
    ) -> tuple[int, npt.NDArray[Any], npt.NDArray[Any], npt.NDArray[Any], npt.NDArray[Any]]: ...
    def set_optimizer_state(
        self,
        step: int,
        m_w: npt.NDArray[Any],
        v_w: npt.NDArray[Any],
        m_u0: npt.NDArray[Any],
        v_u0: npt.NDArray[Any],
    ) -> None: ...

class NetworkF32(NetworkF64): ...

# --- end mtrnn ---
