"""The demonstrator's designed motions in paper 2's cycle: the right hand's path in the
demonstration (:func:`demonstration_track`) and while it passes the toy (:func:`pass_track`), as
designed or as a recording's :class:`~devdraw.viewpoint.world.demonstrator.Performance` performs
them, and where the hands rest (:func:`demonstrator_rest`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from devdraw.viewpoint.world.demonstrator import NOMINAL, Performance
from devdraw.viewpoint.world.keyframes import HandTrack, Keyframes, closed_flags, keyframe_path, smooth
from devdraw.viewpoint.world.planes import Plane, demonstration_plane, object_yaw_demonstration, silhouette
from devdraw.viewpoint.world.scene import TABLE_HEIGHT, ObjectModel, demonstrator_frame

__all__ = ["DEMONSTRATOR_HAND_RADIUS", "demonstrator_rest", "demonstration_track", "pass_track"]

DEMONSTRATOR_HAND_RADIUS = 0.02
"""Half the thickness of the demonstrator's flat hand: its contact circle in a plane, metres."""

_SIDE_DISTANCE_DEMONSTRATOR = 0.08
_LIFT_DEMONSTRATOR = 0.07
_HOVER = 0.05
_CARRY_LIFT = 0.04


def demonstrator_rest(theta_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Resting positions (3,) of the demonstrator's right and left hands, on the table."""
    plane = demonstration_plane(theta_deg)
    hip, facing, right = demonstrator_frame(theta_deg)
    r = DEMONSTRATOR_HAND_RADIUS
    right_hand = plane.to_world(np.array([0.15, r, 0.0]))
    left_hand = plane.origin - 0.16 * right - 0.07 * facing + np.array([0.0, 0.0, r])
    return right_hand, left_hand


def _performed(keys: Keyframes, free: Sequence[int], performance: Performance, floor: Sequence[float]) -> Keyframes:
    """``keys`` as ``performance`` performs them: every fraction warped (:meth:`Performance.warp`),
    and the free via-points (indices ``free`` into ``keys``) moved by the performance's offsets in
    (u, v), each kept at least at its ``floor`` height (v)."""
    out: list[tuple[float, npt.ArrayLike]] = []
    for i, (f, p) in enumerate(keys):
        q = np.array(p, dtype=np.float64)
        if i in free:
            j = list(free).index(i)
            q[:2] += performance.offset(j)
            q[1] = max(q[1], floor[j])
        out.append((performance.warp(f), q))
    return out


def demonstration_track(
    model: ObjectModel,
    action: str,
    theta_deg: float,
    n_steps: int,
    *,
    performance: Performance = NOMINAL,
    toy_shift: tuple[float, float] = (0.0, 0.0),
    toy_turn: float = 0.0,
) -> tuple[Plane, HandTrack]:
    """The demonstrator's right hand during the demonstration, in its plane.

    The hand rests on the table to the right of the toy, rises, comes down on the toy's top,
    closes, then slides it 8 cm to the demonstrator's left (``move-side``) or lifts it 7 cm, holds
    it and puts it down (``move-up``), opens, and goes back to rest: as designed, or as a
    :class:`~devdraw.viewpoint.world.demonstrator.Performance` performs it (its timing, the
    distance slid or lifted times its amplitude, its free via-points moved). The toy starts
    ``toy_shift`` metres along the demonstrator's right and towards the table centre from its
    spot, turned by ``toy_turn`` radians (the plane goes through it, so the hand follows it).
    """
    base = demonstration_plane(theta_deg)
    _, facing, right = demonstrator_frame(theta_deg)
    plane = Plane(origin=base.origin + toy_shift[0] * right + toy_shift[1] * facing, e_u=base.e_u)
    sil = silhouette(model, object_yaw_demonstration(theta_deg) + toy_turn, plane.e_u)
    r = DEMONSTRATOR_HAND_RADIUS
    v_obj = -sil.bottom  # the toy's origin above the table while it rests
    touch = v_obj + sil.top_at(0.0) + r + 0.0005
    hover = touch + _HOVER
    rest = plane.to_plane(demonstrator_rest(theta_deg)[0])[:2]
    raised = [rest[0], hover]  # hands go up before they go over, and come down where they land
    keys: list[tuple[float, npt.ArrayLike]] = [
        (0.0, rest),
        (0.10, rest),
        (0.17, raised),
        (0.27, [0.0, hover]),
        (0.35, [0.0, touch]),
    ]
    amp = performance.amplitude
    if action == "move-side":
        d = -_SIDE_DISTANCE_DEMONSTRATOR * amp
        keys += [
            (0.45, [0.0, touch]),
            (0.70, [d, touch]),
            (0.76, [d, touch]),
            (0.82, [d, hover]),
            (0.90, raised),
            (0.97, rest),
        ]
        close, open_ = 0.37, 0.74
        free = (2, 3, 8, 9)
    else:
        lift = touch + _LIFT_DEMONSTRATOR * amp
        keys += [
            (0.42, [0.0, touch]),
            (0.55, [0.0, lift]),
            (0.65, [0.0, lift]),
            (0.78, [0.0, touch + 0.001]),
            (0.82, [0.0, touch + 0.001]),
            (0.86, [0.0, hover]),
            (0.92, raised),
            (0.98, rest),
        ]
        close, open_ = 0.37, 0.80
        free = (2, 3, 10, 11)
    floor = [touch + 0.6 * _HOVER] * len(free)  # a moved via-point stays well above the toy
    uv = keyframe_path(n_steps, _performed(keys, free, performance, floor))
    pos = plane.to_world(uv)
    flags = closed_flags(n_steps, performance.warp(close), performance.warp(open_))
    return plane, HandTrack(pos, flags, r)


def pass_track(
    model: ObjectModel,
    start: np.ndarray,
    goal: np.ndarray,
    start_yaw: float,
    rest: np.ndarray,
    n_steps: int,
    *,
    performance: Performance = NOMINAL,
) -> tuple[Plane, HandTrack, np.ndarray]:
    """The demonstrator's right hand carrying the toy from ``start`` to ``goal`` ((2,) or (3,) on
    the table, metres), from and back to the resting position ``rest`` (3,), as designed or as
    ``performance`` performs it (its timing and its free via-points; the toy is set down at
    ``goal`` whatever the performance).

    Returns (plane, track, carry): ``carry`` (n + 1,) in [0, 1] is how far the toy's turn from its
    start yaw to its goal yaw has gone at each step boundary (the hand turns it while carrying).
    """
    p0 = np.array([start[0], start[1], TABLE_HEIGHT])
    p1 = np.array([goal[0], goal[1], TABLE_HEIGHT])
    along = p1 - p0
    dist = float(np.linalg.norm(along))
    e_u = along / dist if dist > 1e-9 else np.array([1.0, 0.0, 0.0])
    plane = Plane(origin=p0, e_u=e_u)
    sil = silhouette(model, start_yaw, e_u)
    r = DEMONSTRATOR_HAND_RADIUS
    v_obj = -sil.bottom
    touch = v_obj + sil.top_at(0.0) + r + 0.0005
    hover, carry_v = touch + _HOVER, touch + _CARRY_LIFT
    rest_uvw = plane.to_plane(rest)
    raised = [rest_uvw[0], hover, rest_uvw[2]]  # up before over, and down only where it lands
    keys: Keyframes = [
        (0.0, rest_uvw),
        (0.04, rest_uvw),
        (0.10, raised),
        (0.17, [0.0, hover, 0.0]),
        (0.25, [0.0, touch, 0.0]),
        (0.29, [0.0, touch, 0.0]),
        (0.35, [0.0, carry_v, 0.0]),
        (0.62, [dist, carry_v, 0.0]),
        (0.69, [dist, touch + 0.001, 0.0]),
        (0.73, [dist, touch + 0.001, 0.0]),
        (0.79, [dist, hover, 0.0]),
        (0.87, raised),
        (0.94, rest_uvw),
    ]
    floor = [touch + 0.6 * _HOVER] * 4  # a moved via-point stays well above the toy
    uvw = keyframe_path(n_steps, _performed(keys, (2, 3, 10, 11), performance, floor))
    t = np.arange(n_steps + 1) / n_steps
    w = performance.warp
    carry = smooth((t - w(0.35)) / (w(0.62) - w(0.35)))
    return plane, HandTrack(plane.to_world(uvw), closed_flags(n_steps, w(0.27), w(0.71)), r), carry
