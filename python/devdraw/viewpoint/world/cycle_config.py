"""How a cycle of paper 2's world is simulated: :class:`CycleConfig` (the phases' steps, the
recording period, the physics substeps, the arm noise, the camera, the neck's :class:`PIDGains`,
the demonstrator's variation, the hand-over, the pixel noise), and the named worlds
(:data:`WORLDS`). Plain data: importing it needs no pymunk, so a run's ``config.json`` is read
without the ``viewpoint`` extra."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from devdraw.codec import Codec
from devdraw.errors import ConfigError
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.demonstrator import WORLD_NAMES, DemonstratorVariation
from devdraw.viewpoint.world.names import PHASE_STEPS, SAMPLES_PER_STEP, STEP_SECONDS

__all__ = ["MIN_VARIED_PHASE_STEPS", "PIDGains", "CycleConfig", "WORLDS"]

MIN_VARIED_PHASE_STEPS = 8
"""The shortest phase a varied demonstrator performs: a shifted, sped-up 4-step passing can leave
the hand no step to hold the toy (a dataset of such cycles diverged)."""


@dataclass(frozen=True)
class PIDGains(Codec):
    """Neck PID gains on the angular image offset: ``kp`` 1/s, ``ki`` 1/s^2, ``kd`` (dimensionless);
    ``max_speed`` rad/s limits each head joint's speed."""

    kp: float = 6.0
    ki: float = 2.0
    kd: float = 0.1
    max_speed: float = 2.0


@dataclass(frozen=True)
class CycleConfig(Codec):
    """How a cycle is simulated.

    ``phase_steps``: steps of (demonstration, pass_to_robot, imitation, pass_back);
    ``step_seconds``: the recording period; ``substeps``: physics steps per recorded step;
    ``noise_variance``: variance (rad^2) of the Gaussian noise added to every planned arm joint
    at every step (the paper's augmentation, 1e-4); ``camera``: ``"bottom"`` (the mouth camera,
    as in the paper) or ``"top"``; ``pid``: the neck's gains; ``demonstrator``: how each
    recording's demonstrator varies (:class:`~devdraw.viewpoint.world.demonstrator.DemonstratorVariation`),
    or None for a demonstrator who performs every recording as designed; ``handover``: how the
    demonstration joins the passing (:data:`~devdraw.viewpoint.world.tasks.HANDOVERS`);
    ``pixel_noise``: the standard deviation of the camera's Gaussian pixel noise, grey levels of
    255. The defaults are the varied world; :data:`WORLDS` names it and the fixed world of the
    earlier runs (which a config file without these keys describes).
    """

    phase_steps: tuple[int, int, int, int] = PHASE_STEPS
    step_seconds: float = STEP_SECONDS
    substeps: int = 20
    noise_variance: float = 1e-4
    camera: str = "bottom"
    pid: PIDGains = field(default_factory=PIDGains)
    demonstrator: DemonstratorVariation | None = field(default_factory=DemonstratorVariation)
    handover: str = "canonical"
    pixel_noise: float = 2.0

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # config.json of runs made before the demonstrator varied has none of the world's keys: it
        # describes the fixed world (results/viewpoint-full/before-issue-10 and older)
        return {**WORLDS["fixed"], **d}

    def __post_init__(self) -> None:
        steps = tuple(int(s) for s in self.phase_steps)
        if len(steps) != 4 or min(steps) < 4:
            raise ConfigError(f"phase_steps must be four counts of at least 4 steps, got {self.phase_steps}")
        object.__setattr__(self, "phase_steps", steps)
        if not (self.step_seconds > 0 and np.isfinite(self.step_seconds)):
            raise ConfigError(f"step_seconds must be positive, got {self.step_seconds}")
        if int(self.substeps) < SAMPLES_PER_STEP or int(self.substeps) % SAMPLES_PER_STEP:
            raise ConfigError(f"substeps must be a positive multiple of {SAMPLES_PER_STEP}, got {self.substeps}")
        if not (self.noise_variance >= 0 and np.isfinite(self.noise_variance)):
            raise ConfigError(f"noise_variance must be >= 0, got {self.noise_variance}")
        if self.camera not in robot.CAMERAS:
            raise ConfigError(f"unknown camera {self.camera!r}; expected one of {robot.CAMERAS}")
        if self.demonstrator is not None and min(steps) < MIN_VARIED_PHASE_STEPS:
            raise ConfigError(
                f"a varied demonstrator needs phases of at least {MIN_VARIED_PHASE_STEPS} steps (its timing varies by "
                f"fractions of a phase), got {steps}; use demonstrator=None for shorter cycles"
            )
        if self.handover not in tasks.HANDOVERS:
            raise ConfigError(f"handover must be one of {', '.join(tasks.HANDOVERS)}, got {self.handover!r}")
        if not (np.isfinite(self.pixel_noise) and 0.0 <= self.pixel_noise <= 64.0):
            raise ConfigError(f"pixel_noise must lie in [0, 64] grey levels, got {self.pixel_noise}")

    @classmethod
    def of_world(cls, world: str, **overrides: Any) -> CycleConfig:
        """The cycle of a named world (:data:`WORLDS`), with ``overrides``."""
        if world not in WORLDS:
            raise ConfigError(f"unknown world {world!r}; expected one of {', '.join(WORLDS)}")
        return dataclasses.replace(cls(**WORLDS[world]), **overrides)

    @property
    def world(self) -> str:
        """The name of this cycle's world (:data:`WORLDS`), or ``"custom"``."""
        for name, fields in WORLDS.items():
            if all(
                getattr(self, k) == getattr(CycleConfig(**fields), k)
                for k in ("demonstrator", "handover", "pixel_noise")
            ):
                return name
        return "custom"

    @classmethod
    def quick(cls, **overrides: Any) -> CycleConfig:
        """A short cycle (40 + 15 + 40 + 15 steps, the same motions four times faster) for tests;
        ``overrides`` set other fields (e.g. ``camera="top"``)."""
        return dataclasses.replace(cls(phase_steps=(40, 15, 40, 15)), **overrides)

    def quick_of(self) -> CycleConfig:
        """This cycle's world with the quick phases (:meth:`quick`)."""
        return dataclasses.replace(self, phase_steps=CycleConfig.quick().phase_steps)

    @property
    def total_steps(self) -> int:
        """Steps in one cycle."""
        return sum(self.phase_steps)


WORLDS: Mapping[str, Mapping[str, Any]] = {
    "varied": {},
    "fixed": {"demonstrator": None, "handover": "continuous", "pixel_noise": 0.0},
}
"""The named worlds, as the :class:`CycleConfig` fields that differ from its defaults: ``varied``
(the default: a demonstrator who varies from recording to recording, the canonical hand-over,
pixel noise) and ``fixed`` (one designed demonstration replayed by every recording, the passing
continuing from where the demonstration left the toy, no pixel noise: the world of the committed
runs that predate the varied world)."""
assert tuple(WORLDS) == WORLD_NAMES, "demonstrator.WORLD_NAMES names the worlds defined here"
