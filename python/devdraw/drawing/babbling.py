"""Phase 1 of paper 1, body babbling: random arm motion in joint space, recorded at 30 fps.

"Random joint angles are sent to NAO to move its arm with a constant velocity. If current angles
were equal to those sent, new random joint angles are sent." devdraw's command generator does
exactly that in joint space: from the current commanded pose it moves along the straight line
to a random target at ``speed`` rad/s (Euclidean norm of the joint-velocity vector, so both
joints arrive together), and draws a new target the frame the command reaches the old one. The
command chain is executed once, as one long motion, through the arm's motor model (lag, noise,
outward roughness, pen bounce) and read by the tablet; then it is cut into ``n_sequences``
consecutive windows of ``n_steps`` frames (paper: 80 × 100).

Targets are drawn uniformly in a box of joint space (shrunk by ``margin`` × its size at both
ends) with ``distribution="joint"`` (the paper's way). The box is, with ``box="tablet"`` (the
default), the smallest one holding every pose within the joint limits that puts the pen on the
tablet (for NAO's right arm ShoulderRoll −32.6°…18°, ElbowRoll 8.9°…88.5°; about half of its
poses are over the tablet); with ``box="limits"`` it is the full joint range, where only about a
quarter of the frames are over the tablet. ``distribution="pen"`` instead draws targets whose *pen
position* is uniform over the part of the tablet the arm reaches (an ablation: a babbler that
explores the canvas evenly).

The tablet gives no reading when the pen is out of proximity; those frames are kept, with the
pen channels masked out (``mask = 0``), never dropped.

The paper's babbling is time-reversible: a chain played backwards is as likely as forwards, so
it cannot prefer a turning direction. ``turning_bias`` b ≠ 0 (an experiment, not a default) makes
it prefer one: at each target reached, the next target is taken from the random ones so that the
pen turns anticlockwise (to the left of its heading on the tablet) with probability (1 + b) / 2,
clockwise otherwise; the experience bias paper 1 §VI-B proposes as the cause of its shapes'
direction effect. b = 0 draws exactly the paper's chain (no extra random numbers).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from devdraw._checks import integer
from devdraw.arm import MotorModel, NaoArm, PenTablet
from devdraw.codec import Codec
from devdraw.drawing.normalize import Normalizer
from devdraw.errors import ConfigError
from devdraw.io import PathLike
from devdraw.seeds import derive_seed

__all__ = ["BabblingConfig", "Babbling", "babble", "command_chain", "joint_box"]


@dataclass(frozen=True)
class BabblingConfig(Codec):
    """Settings of body babbling; see the module docstring."""

    n_sequences: int = 80
    n_steps: int = 100
    speed: float = 0.5
    distribution: str = "joint"
    box: str = "tablet"
    margin: float = 0.0
    pause: int = 0
    turning_bias: float = 0.0

    def validate(self) -> None:
        """Raises :class:`~devdraw.ConfigError` for settings babbling cannot use."""
        if int(self.n_sequences) < 1 or int(self.n_steps) < 2:
            raise ConfigError(f"need n_sequences ≥ 1 and n_steps ≥ 2, got {self.n_sequences}, {self.n_steps}")
        if not (np.isfinite(self.speed) and self.speed > 0):
            raise ConfigError(f"babbling speed must be positive (rad/s), got {self.speed}")
        if self.distribution not in ("joint", "pen"):
            raise ConfigError(f"babbling distribution must be 'joint' or 'pen', got {self.distribution!r}")
        if self.box not in ("tablet", "limits"):
            raise ConfigError(f"babbling box must be 'tablet' or 'limits', got {self.box!r}")
        if not 0.0 <= self.margin < 0.5:
            raise ConfigError(f"babbling margin must lie in [0, 0.5), got {self.margin}")
        integer(self.pause, "babbling pause", low=0)
        if not (np.isfinite(self.turning_bias) and -1.0 <= self.turning_bias <= 1.0):
            raise ConfigError(f"babbling turning_bias must lie in [-1, 1], got {self.turning_bias}")


@dataclass
class Babbling:
    """A recorded babbling chain of N = n_sequences × n_steps frames.

    ``commands`` (N, 2) the joint targets sent (rad), ``targets`` (K, 2) the random targets drawn,
    ``joints`` (N, 2) the measured joints (rad), ``pen`` (N, 2) the true pen tip (m),
    ``reading`` (N, 2) the tablet's reading (m; NaN when out of proximity), ``in_proximity`` (N,).
    """

    config: BabblingConfig
    commands: np.ndarray
    targets: np.ndarray
    joints: np.ndarray
    pen: np.ndarray
    reading: np.ndarray
    in_proximity: np.ndarray

    @property
    def n_frames(self) -> int:
        """N, the number of frames of the chain."""
        return len(self.joints)

    def _cut(self, a: np.ndarray) -> np.ndarray:
        c = self.config
        return a.reshape(c.n_sequences, c.n_steps, *a.shape[1:])

    def sequences(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(joints (S, T, 2), reading (S, T, 2) with NaN, in_proximity (S, T)) cut from the chain."""
        return self._cut(self.joints), self._cut(self.reading), self._cut(self.in_proximity)

    def dataset(self, normalizer: Normalizer) -> tuple[np.ndarray, np.ndarray]:
        """MTRNN training data: x (S, T, 4) in network units and mask (S, T, 4) of 0/1.

        Channels are (ShoulderRoll, ElbowRoll, pen x, pen y). Where there is no reading the pen
        channels are masked and hold the network's neutral value 0.5 (never used).
        """
        joints, reading, prox = self.sequences()
        raw = np.concatenate([joints, reading], axis=-1)
        x = normalizer.transform(raw)
        mask = np.ones_like(x)
        missing = ~prox | ~np.all(np.isfinite(reading), axis=-1)
        mask[..., 2:][missing] = 0.0
        x[mask == 0] = 0.5
        return x, mask

    def proximity_fraction(self) -> float:
        """Fraction of frames with a tablet reading."""
        return float(np.mean(self.in_proximity))

    def export(self, out: PathLike, format: str, *, test_sequences: int = 0, overwrite: bool = False) -> Path:
        """Writes the chain, cut into its sequences, as ``format`` (``"eipl"``: a folder in eipl's
        layout; ``"hdf5"``: one file; :mod:`devdraw.formats`), the last ``test_sequences`` of them
        as the test split. Streams (S, T, ·): ``joints`` float32 rad (ShoulderRoll, ElbowRoll),
        ``commands`` float32 rad (the targets sent), ``pen`` float32 m (the true tip, tablet
        frame), ``reading`` float32 m (NaN when out of proximity), ``proximity`` int8."""
        from devdraw import formats

        c = self.config
        k = integer(test_sequences, "test_sequences", low=0, high=c.n_sequences - 1)
        streams: dict[str, np.ndarray] = {
            "joints": self._cut(self.joints).astype(np.float32),
            "commands": self._cut(self.commands).astype(np.float32),
            "pen": self._cut(self.pen).astype(np.float32),
            "reading": self._cut(self.reading).astype(np.float32),
            "proximity": self._cut(self.in_proximity).astype(np.int8),
        }
        split = np.zeros(c.n_sequences, dtype=np.int8)
        split[c.n_sequences - k :] = 1
        labels = [{"sequence": i} for i in range(c.n_sequences)]
        meta = {
            "source": "devdraw.drawing.babbling",
            "babbling": self.config.to_dict(),
            "units": {"joints": "rad", "commands": "rad", "pen": "m", "reading": "m, NaN: no reading"},
            "fps": 30,
        }
        if format == "eipl":
            return formats.write_eipl(out, streams, split, labels=labels, meta=meta, overwrite=overwrite)
        if format == "hdf5":
            return formats.write_hdf5(out, streams, split, labels=labels, attrs=meta, overwrite=overwrite)
        raise ConfigError(f"format must be 'eipl' or 'hdf5', got {format!r}")


def joint_box(arm: NaoArm, config: BabblingConfig, tablet: PenTablet | None = None) -> np.ndarray:
    """The (2, 2) [[min, max] per joint] box babbling targets are drawn from (radians); with
    ``box="tablet"`` over ``tablet`` (default :meth:`PenTablet.default`)."""
    lim = np.asarray(arm.limits, dtype=np.float64)
    if config.box == "tablet":
        tablet = PenTablet.default() if tablet is None else tablet
        g0 = np.linspace(lim[0, 0], lim[0, 1], 301)
        g1 = np.linspace(lim[1, 0], lim[1, 1], 301)
        g = np.stack(np.meshgrid(g0, g1, indexing="ij"), -1).reshape(-1, 2)
        on = np.asarray(tablet.contains(arm.forward(g)), dtype=np.bool_)
        if not on.any():
            raise ConfigError("no pose within the joint limits puts the pen on the tablet")
        lim = np.column_stack([g[on].min(axis=0), g[on].max(axis=0)])
    span = lim[:, 1] - lim[:, 0]
    return np.column_stack([lim[:, 0] + config.margin * span, lim[:, 1] - config.margin * span])


def _random_targets(
    arm: NaoArm, config: BabblingConfig, rng: np.random.Generator, n: int, box: np.ndarray, tablet: PenTablet | None
) -> np.ndarray:
    """``n`` babbling targets (n, 2) rad inside ``box`` (2, 2), drawn as ``config.distribution`` says."""
    lo, hi = box[:, 0], box[:, 1]
    if config.distribution == "joint":
        return lo + rng.random((n, 2)) * (hi - lo)
    # "pen": rejection-sample joint poses so that their pen positions are uniform over the part
    # of the tablet the arm reaches. Uniform joints give pen density ∝ 1/|det J|, so accept each
    # pose with probability ∝ |det J| (and 0 off the tablet).
    grid = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 64), np.linspace(lo[1], hi[1], 64)), -1).reshape(-1, 2)
    det_max = 1.05 * float(np.abs(np.linalg.det(arm.jacobian(grid))).max())
    out = np.empty((0, 2))
    while len(out) < n:
        q = lo + rng.random((4 * n, 2)) * (hi - lo)
        accept = np.minimum(np.abs(np.linalg.det(arm.jacobian(q))) / det_max, 1.0)
        if tablet is not None:
            accept = accept * np.asarray(tablet.contains(arm.forward(q)), dtype=np.float64)
        out = np.vstack([out, q[rng.random(len(q)) < accept]])
    return out[:n]


def command_chain(
    arm: NaoArm, config: BabblingConfig, *, fps: float = 30.0, tablet: PenTablet | None = None, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """The babbling command stream: (commands (N, 2) one joint target per frame, targets (K, 2)).

    Starts at the first random target and moves at ``config.speed`` rad/s towards each next one;
    with ``config.pause`` = k > 0 the command stops at each target it reaches and stays there k
    more frames before it sets off for the next (0, the paper's way: it goes on at once). With
    ``config.turning_bias`` ≠ 0 each next target is chosen to turn the pen as the module docstring
    says.
    """
    config.validate()
    rng = np.random.default_rng(seed)
    n = int(config.n_sequences) * int(config.n_steps)
    step = config.speed / fps
    lim = np.asarray(arm.limits, dtype=np.float64)
    box = joint_box(arm, config, tablet)
    pool = _random_targets(arm, config, rng, max(16, n // 40), box, tablet)
    commands = np.empty((n, 2))
    q = pool[0].copy()
    used = [pool[0]]
    k = 1
    hold = 0
    for t in range(n):
        commands[t] = q
        if hold > 0:
            hold -= 1
            continue
        remaining = step
        # Constant speed: a frame that reaches a target continues towards the next one (or,
        # with a pause, stops there).
        while remaining > 0:
            if k >= len(pool):
                pool = np.vstack([pool, _random_targets(arm, config, rng, len(pool), box, tablet)])
            if config.turning_bias and len(used) >= 2 and np.array_equal(q, used[-1]):  # at a target: pick the next
                if len(pool) - k < 16:  # enough random targets to choose from
                    pool = np.vstack([pool, _random_targets(arm, config, rng, len(pool), box, tablet)])
                pool = _turn(arm, pool, k, used[-2], q, rng.random() < (1.0 + config.turning_bias) / 2.0)
            d = pool[k] - q
            dist = float(np.linalg.norm(d))
            if dist <= remaining:
                q = pool[k].copy()
                used.append(pool[k])
                remaining -= dist
                k += 1
                if config.pause > 0:
                    hold = int(config.pause)
                    break
            else:
                q = q + d * (remaining / dist)
                remaining = 0.0
    commands = np.clip(commands, lim[:, 0], lim[:, 1])
    return commands, np.asarray(used)


def _turn(arm: NaoArm, pool: np.ndarray, k: int, previous: np.ndarray, q: np.ndarray, left: bool) -> np.ndarray:
    """``pool`` with its first target from index ``k`` on that turns the pen, arriving at ``q``
    from ``previous``, to the left (``left``) or to the right moved to index ``k`` (the order of
    the others kept); unchanged if none does."""
    pen = np.asarray(arm.forward(np.vstack([previous, q, pool[k:]])), dtype=np.float64)
    heading, ahead = pen[1] - pen[0], pen[2:] - pen[1]
    cross = heading[0] * ahead[:, 1] - heading[1] * ahead[:, 0]
    hits = np.flatnonzero(cross > 0 if left else cross < 0)
    if len(hits) == 0 or hits[0] == 0:
        return pool
    j = k + int(hits[0])
    return np.vstack([pool[:k], pool[j : j + 1], np.delete(pool[k:], hits[0], axis=0)])


def babble(
    arm: NaoArm,
    config: BabblingConfig | None = None,
    *,
    motor: MotorModel | None = None,
    tablet: PenTablet | None = None,
    seed: int = 0,
) -> Babbling:
    """Body babbling with ``arm``: commands, execution (``motor``, default :class:`MotorModel()`,
    at its ``fps``), readings on ``tablet`` (default :meth:`PenTablet.default`). ``seed`` seeds
    the random targets; the motor noise comes from the stream ``derive_seed(seed, "motor")``."""
    config = config or BabblingConfig()
    fps = float(motor.fps) if motor is not None else 30.0
    commands, targets = command_chain(arm, config, fps=fps, tablet=tablet, seed=seed)
    ex = arm.execute(commands, motor=motor, tablet=tablet, seed=derive_seed(seed, "motor"))
    reading = np.asarray(ex.reading, dtype=np.float64)
    return Babbling(
        config=config,
        commands=commands,
        targets=targets,
        joints=np.asarray(ex.joints, dtype=np.float64),
        pen=np.asarray(ex.pen, dtype=np.float64),
        reading=reading,
        in_proximity=np.asarray(ex.in_proximity, dtype=bool),
    )
