"""How a person varies from one recording to the next: the demonstrator of paper 2's world.

The paper recorded each sequence of combinations five times by a person, so no two recordings of
one combination are the same demonstration. :class:`DemonstratorVariation` says how far each
recording's demonstration may differ from the designed one (the ranges and their reasons are in
``docs/world.md``); :meth:`DemonstratorVariation.draw` draws one recording's
:class:`Demonstrator` from its random stream. A :class:`Performance` is how one phase of the
demonstrator's hand is performed: when it starts (``onset``), how fast it goes (``speed``), how
far it moves the toy (``amplitude``) and how its hand's free path bends (``offsets`` of its
via-points). :data:`NOMINAL` performs every phase as designed (the fixed demonstrator).

Nothing here depends on the action or the object: a recording's draw is the same whatever it
shows, so the variation carries no label.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from devdraw.codec import Codec
from devdraw.errors import ConfigError

__all__ = [
    "WORLD_NAMES",
    "Performance",
    "NOMINAL",
    "Demonstrator",
    "DemonstratorVariation",
    "FIXED_DEMONSTRATOR",
    "MAX_VIA_POINTS",
]

WORLD_NAMES: tuple[str, ...] = ("varied", "fixed")
"""The named worlds (:data:`devdraw.viewpoint.world.physics.WORLDS` holds what each sets)."""

MAX_VIA_POINTS = 8
"""How many via-points of a phase's free hand path can be perturbed (each track uses its first ones)."""

_MOTION_START = 0.10  # the fraction of a phase at which the designed hand motions leave the rest
_LAST_KEY = 0.98  # the latest designed keyframe of any of the demonstrator's phases
_MOTION_END = 0.995  # ... and where it may fall at the latest once warped


@dataclass(frozen=True)
class Performance:
    """How one phase of the demonstrator's hand is performed.

    ``onset``: the motion starts this fraction of the phase later (negative: earlier);
    ``speed``: the motion's duration is divided by it (clipped so that the last designed
    keyframe, at 98 % of the phase, falls by 99.5 %); ``amplitude``: the factor on how far the toy
    is slid or lifted; ``offsets`` (:data:`MAX_VIA_POINTS`, 2) metres: (u, v) added to the free
    via-points of the hand's path in its plane (the points where the hand is neither resting nor
    touching the toy), in order.
    """

    onset: float = 0.0
    speed: float = 1.0
    amplitude: float = 1.0
    offsets: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        if not (np.isfinite(self.onset) and abs(self.onset) < 0.1):
            raise ConfigError(f"a performance's onset must lie in (-0.1, 0.1) of the phase, got {self.onset}")
        if not (np.isfinite(self.speed) and 0.5 <= self.speed <= 2.0):
            raise ConfigError(f"a performance's speed must lie in [0.5, 2], got {self.speed}")
        if not (np.isfinite(self.amplitude) and 0.5 <= self.amplitude <= 1.5):
            raise ConfigError(f"a performance's amplitude must lie in [0.5, 1.5], got {self.amplitude}")
        off = tuple((float(u), float(v)) for u, v in self.offsets)
        if len(off) > MAX_VIA_POINTS or not np.all(np.isfinite(np.asarray(off, dtype=np.float64))):
            raise ConfigError(f"at most {MAX_VIA_POINTS} finite via-point offsets, got {len(off)}")
        object.__setattr__(self, "offsets", off)

    def warp(self, fraction: float) -> float:
        """Where a designed fraction of the phase falls in this performance: the rest before the
        motion (the first 10 % of the phase) ends ``onset`` later, and the motion after it is
        stretched by 1 / speed (a continuous, increasing map; the identity for :data:`NOMINAL`)."""
        f = float(fraction)
        start = _MOTION_START + self.onset
        scale = min(1.0 / self.speed, (_MOTION_END - start) / (_LAST_KEY - _MOTION_START))
        if self.onset == 0.0 and scale == 1.0:
            return f  # the designed fraction itself, bit for bit
        if f <= _MOTION_START:  # the rest before the motion, shortened or lengthened by the onset
            return f * start / _MOTION_START
        return start + (f - _MOTION_START) * scale

    def offset(self, i: int) -> np.ndarray:
        """The (u, v) offset of the ``i``-th free via-point (zero past the drawn ones)."""
        return np.asarray(self.offsets[i], dtype=np.float64) if i < len(self.offsets) else np.zeros(2)


NOMINAL = Performance()
"""A phase performed exactly as designed."""


@dataclass(frozen=True)
class Demonstrator:
    """One recording's demonstrator: the ``demonstration``'s, the passing's (``pass_to_robot``) and
    the taking back's (``pass_back``) performances; the toy's start on the demonstrator's spot,
    ``toy_shift`` (along the demonstrator's right, towards the table centre) metres and
    ``toy_turn`` radians about the vertical; ``stance`` degrees: where the demonstrator stands
    around the table, added to the positional relation (which stays the recording's label)."""

    demonstration: Performance = NOMINAL
    pass_to_robot: Performance = NOMINAL
    pass_back: Performance = NOMINAL
    toy_shift: tuple[float, float] = (0.0, 0.0)
    toy_turn: float = 0.0
    stance: float = 0.0


FIXED_DEMONSTRATOR = Demonstrator()
"""The demonstrator of the fixed world: every recording performs the designed motions."""


@dataclass(frozen=True)
class DemonstratorVariation(Codec):
    """How far a recording's demonstrator may differ from the designed one (uniform ranges
    ``±`` each half-width, or ``[lo, hi]``); the reasons for each range are in ``docs/world.md``.

    ``onset``: half-width of the motion's start shift, a fraction of the phase (±0.04: ±2.6 s of
    the 64 s demonstration); ``speed``: the range of the speed factor; ``amplitude``: the range of
    the factor on the slide's distance and the lift's height; ``path``: the standard deviation of
    the via-points' offsets, metres; ``toy_shift``: half-width of the toy's start shift, metres, in
    each of two horizontal directions; ``toy_turn``: half-width of its start turn, degrees;
    ``stance``: half-width of where the demonstrator stands around its relation, degrees.
    """

    onset: float = 0.04
    speed: tuple[float, float] = (0.85, 1.15)
    amplitude: tuple[float, float] = (0.75, 1.25)
    path: float = 0.008
    toy_shift: float = 0.01
    toy_turn: float = 10.0
    stance: float = 3.0

    _codec_name: ClassVar[str] = "demonstrator-variation"

    def __post_init__(self) -> None:
        speed = (float(self.speed[0]), float(self.speed[1]))
        amplitude = (float(self.amplitude[0]), float(self.amplitude[1]))
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "amplitude", amplitude)
        if not (0.5 <= speed[0] <= speed[1] <= 2.0):
            raise ConfigError(f"speed must be a range within [0.5, 2], got {self.speed}")
        if not (0.5 <= amplitude[0] <= amplitude[1] <= 1.5):
            raise ConfigError(f"amplitude must be a range within [0.5, 1.5], got {self.amplitude}")
        bounds = {"onset": 0.08, "path": 0.03, "toy_shift": 0.03, "toy_turn": 30.0, "stance": 7.5}
        for name, hi in bounds.items():
            v = float(getattr(self, name))
            if not (np.isfinite(v) and 0.0 <= v <= hi):
                raise ConfigError(f"{name} must lie in [0, {hi}], got {getattr(self, name)}")

    def _performance(self, rng: np.random.Generator, *, moves_toy: bool) -> Performance:
        return Performance(
            onset=float(rng.uniform(-self.onset, self.onset)),
            speed=float(rng.uniform(*self.speed)),
            amplitude=float(rng.uniform(*self.amplitude)) if moves_toy else 1.0,
            offsets=tuple((float(u), float(v)) for u, v in rng.normal(0.0, self.path, size=(MAX_VIA_POINTS, 2))),
        )

    def draw(self, rng: np.random.Generator) -> Demonstrator:
        """One recording's demonstrator, from its own random stream (the same number of draws
        whatever the recording shows)."""
        demo = self._performance(rng, moves_toy=True)
        passing = self._performance(rng, moves_toy=False)
        back = self._performance(rng, moves_toy=False)
        shift = rng.uniform(-self.toy_shift, self.toy_shift, size=2)
        turn = float(np.deg2rad(rng.uniform(-self.toy_turn, self.toy_turn)))
        stance = float(rng.uniform(-self.stance, self.stance))
        return Demonstrator(demo, passing, back, (float(shift[0]), float(shift[1])), turn, stance)
