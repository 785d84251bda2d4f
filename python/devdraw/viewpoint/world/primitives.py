"""The renderer's inputs (:func:`~devdraw.viewpoint.world.render.render`): the pinhole camera, the
analytic primitives (ellipsoid, oriented box, capsule, capped cylinder, disc), the soft blob
shadows on the surfaces that receive them, and the scene that holds them all.

Frames: world coordinates in metres; a :class:`Camera` has a position and a rotation whose
columns are its forward (optical axis), left and up directions. Image coordinates: u to the
right, v down, pixel (i, j) centred at (i + 0.5, j + 0.5), principal point at the image centre.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from devdraw.errors import ConfigError, ShapeError

__all__ = [
    "Camera",
    "Ellipsoid",
    "Box",
    "Capsule",
    "Cylinder",
    "Disk",
    "Primitive",
    "BlobShadow",
    "Scene",
    "LABEL_BACKGROUND",
]

LABEL_BACKGROUND = 0
"""The label of pixels that see no primitive (floor or backdrop)."""


@dataclass(frozen=True)
class Camera:
    """A pinhole camera.

    ``position`` (3,) metres; ``rotation`` (3, 3), columns forward, left, up; ``width`` and
    ``height`` in pixels; ``hfov`` and ``vfov`` the full horizontal and vertical fields of view
    in radians (focal lengths fx = (width/2)/tan(hfov/2), fy = (height/2)/tan(vfov/2) pixels).
    """

    position: np.ndarray
    rotation: np.ndarray
    width: int
    height: int
    hfov: float
    vfov: float

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ConfigError(f"image size must be positive, got {self.width}x{self.height}")
        if not (0.0 < self.hfov < np.pi and 0.0 < self.vfov < np.pi):
            raise ConfigError("fields of view must lie in (0, pi) radians")

    @property
    def focal(self) -> tuple[float, float]:
        """Focal lengths (fx, fy) in pixels."""
        return (0.5 * self.width / np.tan(0.5 * self.hfov), 0.5 * self.height / np.tan(0.5 * self.vfov))

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Project world points (N, 3) to pixels: returns (uv (N, 2), depth (N,)) in pixels and metres.

        ``depth`` is the distance along the optical axis; points with depth <= 0 lie behind the
        camera and their uv are meaningless.
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if p.shape[-1] != 3:
            raise ShapeError(f"points must have shape (N, 3), got {p.shape}")
        c = (p - self.position) @ self.rotation
        fx, fy = self.focal
        depth = c[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = 0.5 * self.width - fx * c[:, 1] / depth
            v = 0.5 * self.height - fy * c[:, 2] / depth
        return np.stack([u, v], axis=1), depth


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid (a sphere when the half sizes agree): centre (3,), half sizes (3,) along the
    columns of ``rotation`` (3, 3); ``color`` RGB in [0, 1]; ``label`` an integer id."""

    center: np.ndarray
    half_sizes: np.ndarray
    rotation: np.ndarray
    color: tuple[float, float, float]
    label: int = 1


@dataclass(frozen=True)
class Box:
    """An oriented box: centre (3,), half sizes (3,) along the columns of ``rotation`` (3, 3)."""

    center: np.ndarray
    half_sizes: np.ndarray
    rotation: np.ndarray
    color: tuple[float, float, float]
    label: int = 1


@dataclass(frozen=True)
class Capsule:
    """A capsule: the points within ``radius`` metres of the segment from ``a`` (3,) to ``b`` (3,)."""

    a: np.ndarray
    b: np.ndarray
    radius: float
    color: tuple[float, float, float]
    label: int = 1


@dataclass(frozen=True)
class Cylinder:
    """A capped cylinder of ``radius`` whose axis runs from ``a`` (3,) to ``b`` (3,).

    ``receives_shadows``: whether the scene's blob shadows darken its surface (the table).
    """

    a: np.ndarray
    b: np.ndarray
    radius: float
    color: tuple[float, float, float]
    label: int = 1
    receives_shadows: bool = False


@dataclass(frozen=True)
class Disk:
    """A horizontal disc facing up (a table top): centre (3,) metres, ``radius`` metres.

    ``receives_shadows``: whether the scene's blob shadows darken it.
    """

    center: np.ndarray
    radius: float
    color: tuple[float, float, float]
    label: int = 1
    receives_shadows: bool = False


Primitive = Ellipsoid | Box | Capsule | Cylinder | Disk


@dataclass(frozen=True)
class BlobShadow:
    """A soft dark disc cast straight down on the surfaces that receive shadows: centre (x, y)
    metres, radius metres, strength in [0, 1], and the height (metres) of the receiving surface."""

    center: tuple[float, float]
    radius: float
    strength: float
    height: float = 0.0


@dataclass
class Scene:
    """What to draw: primitives, shadows on receiving surfaces, a ground plane and a backdrop."""

    primitives: list[Primitive] = field(default_factory=list)
    shadows: list[BlobShadow] = field(default_factory=list)
    floor_height: float = -0.45
    floor_color: tuple[float, float, float] = (0.42, 0.42, 0.45)
    backdrop_color: tuple[float, float, float] = (0.80, 0.82, 0.85)
