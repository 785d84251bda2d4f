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
# --- end mtrnn ---
