"""Paper 2's world: one imitative interaction cycle, stepped one recorded step at a time.

:class:`CycleRun` runs a cycle's four phases (:mod:`~devdraw.viewpoint.world.contacts` simulates
each phase's contacts): the demonstrator scripted by the combination and the recording, the
robot's arms given one step ahead, the neck PID turning the head and the camera rendering what it
sees. :func:`simulate_cycle` is that loop fed the recording's arms, and the Gymnasium environment
``devdraw/Viewpoint-v0`` is the same loop fed an agent's actions.

One module per idea, every name of :data:`__all__` importable from here:
:mod:`~devdraw.viewpoint.world.cycle_config` (how a cycle is simulated, :class:`CycleConfig`, and
the named worlds), :mod:`~devdraw.viewpoint.world.cycle` (the recorded :class:`Cycle`, its seed,
and what the head camera sees of the room), :mod:`~devdraw.viewpoint.world.neck` (the neck PID)
and this module (the stepped cycle). Importing this module needs pymunk (the ``viewpoint`` extra:
without it, a one-line :class:`~devdraw.MissingExtraError`). The world as a whole, its frames and
its deviations from the paper: ``docs/world.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from devdraw.errors import ConfigError, NonFiniteError, ShapeError, StageError
from devdraw.viewpoint.world import robot, tasks
from devdraw.viewpoint.world.contacts import (
    SAMPLES_PER_STEP,
    PhaseContacts,
    PhaseResult,
    simulate_phase,
    substep_targets,
)
from devdraw.viewpoint.world.cycle import (
    GRASP_DEMONSTRATOR,
    GRASP_NONE,
    GRASP_ROBOT,
    Cycle,
    cycle_seed,
    head_camera,
    room_scene,
)
from devdraw.viewpoint.world.cycle_config import MIN_VARIED_PHASE_STEPS as MIN_VARIED_PHASE_STEPS
from devdraw.viewpoint.world.cycle_config import WORLDS, CycleConfig, PIDGains
from devdraw.viewpoint.world.demonstrator import FIXED_DEMONSTRATOR
from devdraw.viewpoint.world.neck import Neck
from devdraw.viewpoint.world.render import render
from devdraw.viewpoint.world.scene import (
    ROBOT_WORKSPOT,
    TABLE_HEIGHT,
    demonstrator_workspot,
    object_model,
    rot_axis,
    rot_z,
)
from devdraw.viewpoint.world.tasks import HandTrack, Plane

__all__ = [
    "PIDGains",
    "WORLDS",
    "CycleConfig",
    "PhaseResult",
    "simulate_phase",
    "Cycle",
    "CycleRun",
    "simulate_cycle",
    "cycle_seed",
    "GRASP_NONE",
    "GRASP_DEMONSTRATOR",
    "GRASP_ROBOT",
]


def _tilted(plane: Plane, tilt: float, yaw: float) -> np.ndarray:
    """The rotation (3, 3) of a toy turned by ``yaw`` about the vertical, then tilted by ``tilt``
    in the plane."""
    return rot_axis(plane.normal, float(tilt)) @ rot_z(float(yaw))


def _blend_yaw(a: float, b: float, s: np.ndarray) -> np.ndarray:
    d = (b - a + np.pi) % (2.0 * np.pi) - np.pi  # the shorter way round
    return a + s * d


def _robot_hands(arms: np.ndarray) -> np.ndarray:
    """The robot's hand positions (N, 2, 3) metres (left first) for arm joints (N, 8)."""
    return np.stack(
        [
            robot.arm_points(arms[:, robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)[:, 3]
            for s in ("left", "right")
        ],
        axis=1,
    )


@dataclass
class _Phase:
    """The phase under way: its plane, its contacts, the toy's yaw at every PID sample, the
    scripted hand's path (None in the robot's phase), and who holds the toy when it is held."""

    index: int
    plane: Plane
    contacts: PhaseContacts
    yaw: np.ndarray
    track: HandTrack | None
    targets: np.ndarray | None
    holder: int


class CycleRun:
    """One imitative interaction cycle stepped one recorded step (400 ms) at a time: the
    demonstrator scripted by the combination (``object``, ``action``, ``position``) and the
    recording's demonstrator, the robot's arms given step by step.

    After construction and after each :meth:`step`, :attr:`joints` (10,) and :attr:`image`
    (120, 160, 3) uint8 (None without ``render_images``) are what the robot senses at the start of
    step :attr:`k`; :meth:`step` takes the robot's eight arm joints at the end of that step
    (radians, clipped into their limits) and whether its hands grip (it matters only in the
    imitation phase, the one phase in which the robot's hands touch the toy). After
    :attr:`total` steps :attr:`done` is True and :meth:`cycle` gives the recording.
    :func:`simulate_cycle` is this loop fed :meth:`recording_arms` and the plan's grip, so a run
    given the same arms and grip records the same cycle, bit for bit. The arguments are
    :func:`simulate_cycle`'s; ``arms`` (8,) are the arm joints at the start (default: the
    recording's, :meth:`recording_arms` ``[0]``); with ``final_frame`` the last step also senses
    the state after the cycle (not part of the recording). :attr:`imitation_path` is the toy's
    (u, v, tilt) in the robot's plane at every PID sample of the imitation phase so far.
    """

    def __init__(
        self,
        object: str,
        action: str,
        position: float,
        *,
        recording: int = 0,
        seed: int = 0,
        config: CycleConfig | None = None,
        render_images: bool = True,
        arms: np.ndarray | None = None,
        final_frame: bool = False,
    ) -> None:
        self.object, self.action = tasks.parse_object(object), tasks.parse_action(action)
        self.position = tasks.parse_position(position)
        self.config = cfg = config if config is not None else CycleConfig()
        if int(recording) < 0:
            raise ConfigError(f"recording must be >= 0, got {recording}")
        self.recording, self.seed = int(recording), int(seed)
        self._seq = cycle_seed(self.seed, self.object, self.action, self.position, self.recording)
        demo_seq, pixel_seq = (
            np.random.SeedSequence(self._seq.entropy, spawn_key=(*self._seq.spawn_key, i)) for i in (1, 2)
        )
        rng = np.random.default_rng(demo_seq)
        self.demonstrator = FIXED_DEMONSTRATOR if cfg.demonstrator is None else cfg.demonstrator.draw(rng)
        self._pixel_rng = np.random.default_rng(pixel_seq)
        self.plan = tasks.robot_plan(self.object, self.action, cfg.phase_steps, cfg.handover)
        self.render_images, self.final_frame = bool(render_images), bool(final_frame)
        self.imitation_path: list[tuple[float, float, float]] = []
        self.model = object_model(self.object)
        self.stance = self.position + self.demonstrator.stance
        self._rest_right, self._rest_left = tasks.demonstrator_rest(self.stance)
        self._yaw_designed = tasks.object_yaw_demonstration(self.stance)
        self._settle_at = (0, cfg.phase_steps[0]) if cfg.handover == "canonical" else (0,)
        self._limits = robot.joint_limits()[2:]
        self.total = cfg.total_steps
        self.k = 0
        self._arms = self.recording_arms()[0] if arms is None else self._clip(arms)
        self._record: dict[str, list[np.ndarray]] = {
            name: []
            for name in (
                "joints",
                "object_positions",
                "object_rotations",
                "object_pixels",
                "hands",
                "grasped",
                "images",
            )
        }
        self._phase = self._begin(0, np.zeros(3))
        self._observe()

    def recording_arms(self) -> np.ndarray:
        """The robot's arms in this cycle's recording (T + 1, 8) radians at every step boundary: the
        plan's joints plus the augmentation noise (variance ``config.noise_variance``, from the
        recording's own stream), clipped into the joint limits; the state after the cycle (not
        recorded) stays as designed."""
        rng = np.random.default_rng(self._seq)
        plan = self.plan
        arms = plan.arms + rng.normal(0.0, math.sqrt(self.config.noise_variance), size=plan.arms.shape)
        arms = np.clip(arms, self._limits[:, 0], self._limits[:, 1])
        arms[-1] = plan.arms[-1]
        return arms

    def recording_grip(self) -> np.ndarray:
        """Whether the robot's hands grip during each step of this cycle's recording (T,) bool:
        the plan's grip in the imitation phase, open elsewhere."""
        n_demo, n_pass, n_imit, _ = self.config.phase_steps
        grip = np.zeros(self.total, dtype=bool)
        grip[n_demo + n_pass : n_demo + n_pass + n_imit] = self.plan.closed
        return grip

    @property
    def done(self) -> bool:
        """Whether every step of the cycle has been taken."""
        return self.k >= self.total

    @property
    def phase(self) -> int:
        """The phase of step :attr:`k` (an index into :data:`~devdraw.viewpoint.world.tasks.PHASES`)."""
        return self._phase.index

    def _clip(self, arms: np.ndarray) -> np.ndarray:
        a = np.asarray(arms, dtype=np.float64)
        if a.shape != (8,):
            raise ShapeError(f"the robot's arms are eight joints, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise NonFiniteError("the robot's arm joints must be finite")
        return np.clip(a, self._limits[:, 0], self._limits[:, 1])

    def _begin(self, index: int, start_xyz: np.ndarray) -> _Phase:
        """Start phase ``index`` with the toy at ``start_xyz`` (3,) (ignored by the demonstration,
        which starts at the toy's designed spot, and by the canonical hand-over)."""
        cfg, model, who, k = self.config, self.model, self.demonstrator, SAMPLES_PER_STEP
        n = cfg.phase_steps[index]
        yaw_robot = tasks.OBJECT_YAW_ROBOT
        track: HandTrack | None
        if index == 0:  # (i) the demonstration
            yaw_demo = self._yaw_designed + who.toy_turn
            plane, track = tasks.demonstration_track(
                model,
                self.action,
                self.stance,
                n,
                performance=who.demonstration,
                toy_shift=who.toy_shift,
                toy_turn=who.toy_turn,
            )
            sil = tasks.silhouette(model, yaw_demo, plane.e_u)
            start_xyz = plane.to_world(np.array([0.0, -sil.bottom]))
            yaw = np.full(n * k + 1, yaw_demo)
        elif index in (1, 3):  # (ii) passed to the robot's spot, (iv) taken back to the demonstrator's
            if (
                index == 1 and cfg.handover == "canonical"
            ):  # from the toy's designed start, whatever the demonstration did
                designed = tasks.demonstration_plane(self.stance)
                sil0 = tasks.silhouette(model, self._yaw_designed, designed.e_u)
                start_xyz, yaw_from = designed.to_world(np.array([0.0, -sil0.bottom])), self._yaw_designed
            elif index == 1:
                yaw_from = self._yaw_designed + who.toy_turn
            else:
                yaw_from = yaw_robot
            spot, yaw_to = (
                (ROBOT_WORKSPOT, yaw_robot) if index == 1 else (demonstrator_workspot(self.stance), self._yaw_designed)
            )
            performance = who.pass_to_robot if index == 1 else who.pass_back
            plane, track, carry = tasks.pass_track(
                model, start_xyz, spot, yaw_from, self._rest_right, n, performance=performance
            )
            sil = tasks.silhouette(model, yaw_from, plane.e_u)
            yaw = _blend_yaw(yaw_from, yaw_to, np.interp(np.arange(n * k + 1) / k, np.arange(n + 1), carry))
        else:  # (iii) the robot imitates with both hands, in its own plane through the toy
            plane = Plane(origin=np.array([start_xyz[0], start_xyz[1], TABLE_HEIGHT]), e_u=np.array([0.0, 1.0, 0.0]))
            sil = tasks.silhouette(model, yaw_robot, plane.e_u)
            track, yaw = None, np.full(n * k + 1, yaw_robot)
        start = plane.to_plane(start_xyz)
        toy = (float(start[0]), max(float(start[1]), -sil.bottom), 0.0)
        if track is not None:
            uvw = plane.to_plane(track.positions)
            targets, hands, radii = substep_targets(uvw, cfg.substeps), [uvw[0]], [track.radius]
        else:  # the robot's hands from its arms now (as a pair of rows, as in every later step)
            pair = _robot_hands(np.stack([self._arms, self._arms]))
            targets, hands, radii = (
                None,
                [plane.to_plane(pair[:, i])[0] for i in range(2)],
                [tasks.ROBOT_HAND_RADIUS] * 2,
            )
        contacts = PhaseContacts(
            plane, sil, model.mass, toy, hands, radii, step_seconds=cfg.step_seconds, substeps=cfg.substeps
        )
        if track is None:
            self.imitation_path.append(contacts.pose())
        self._toy(plane, contacts.pose(), yaw[0])
        holder = GRASP_ROBOT if track is None else GRASP_DEMONSTRATOR
        return _Phase(index, plane, contacts, yaw, track, targets, holder)

    def _toy(self, plane: Plane, pose: tuple[float, float, float] | np.ndarray, yaw: float) -> None:
        """The toy now, from its pose in ``plane`` and its yaw."""
        self._toy_position = plane.to_world(np.asarray(pose[:2], dtype=np.float64))
        self._toy_rotation = _tilted(plane, pose[2], yaw)

    def _observe(self) -> None:
        """Record what the robot senses at the start of step :attr:`k`."""
        if self.k in self._settle_at:  # a new segment: a neck that remembers nothing before it
            self._neck = Neck(self.config.camera, self.config.pid, self.config.step_seconds / SAMPLES_PER_STEP)
            self._neck.settle(self._toy_position)
        head = np.array([self._neck.yaw, self._neck.pitch])
        self.joints = np.concatenate([head, self._arms])
        ph = self._phase
        j = self.k - sum(self.config.phase_steps[: ph.index])
        right = ph.track.positions[j] if ph.track is not None else self._rest_right
        hands = np.stack([right, self._rest_left])
        rec = self._record
        rec["joints"].append(self.joints)
        rec["object_positions"].append(self._toy_position)
        rec["object_rotations"].append(self._toy_rotation)
        rec["object_pixels"].append(np.array(self._neck.pixel(self._toy_position)))
        rec["hands"].append(hands)
        self.image: np.ndarray | None = None
        if self.render_images:
            arm_points = np.stack(
                [
                    robot.arm_points(self._arms[robot.ARM_JOINTS[s].start - 2 : robot.ARM_JOINTS[s].stop - 2], s)
                    for s in ("left", "right")
                ]
            )
            image = render(
                room_scene(self.model, self._toy_position, self._toy_rotation, self.stance, hands, arm_points),
                head_camera(head, self.config.camera),
            )
            if self.config.pixel_noise > 0:
                noisy = image + self._pixel_rng.normal(0.0, self.config.pixel_noise, size=image.shape)
                image = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
            self.image = image
            rec["images"].append(image)

    def step(self, arms: np.ndarray, grip: bool = False) -> None:
        """Take step :attr:`k`: the robot's arms move to ``arms`` (8,) radians by its end, its hands
        gripping if ``grip``; the toy, the demonstrator and the neck move with them."""
        if self.done:
            raise StageError(f"the cycle is over after {self.total} steps: start a new CycleRun")
        nxt = self._clip(arms)
        ph, cfg = self._phase, self.config
        first = sum(cfg.phase_steps[: ph.index])
        j = self.k - first
        if ph.targets is not None:
            rows = slice(j * cfg.substeps, (j + 1) * cfg.substeps)
            targets, closed = [ph.targets[rows]], bool(ph.track.closed[j])  # type: ignore[union-attr]
        else:
            pair = _robot_hands(np.stack([self._arms, nxt]))
            targets = [substep_targets(ph.plane.to_plane(pair[:, i]), cfg.substeps) for i in range(2)]
            closed = bool(grip)
        self._neck.update(self._toy_position)
        samples = ph.contacts.step(targets, closed)
        if ph.track is None:
            self.imitation_path += [(float(p[0]), float(p[1]), float(p[2])) for p in samples]
        for s in samples[:-1]:
            self._neck.update(ph.plane.to_world(s[:2]))
        self._record["grasped"].append(np.array(ph.holder if ph.contacts.grasped else GRASP_NONE, dtype=np.int8))
        self._arms, self.k = nxt, self.k + 1
        end = samples[-1]
        if j + 1 == cfg.phase_steps[ph.index] and ph.index < 3:
            self._phase = self._begin(ph.index + 1, ph.plane.to_world(end[:2]))
        else:
            self._toy(ph.plane, end, ph.yaw[(j + 1) * SAMPLES_PER_STEP])
        if not self.done or self.final_frame:
            self._observe()

    def cycle(self) -> Cycle:
        """The recording of the whole cycle (:class:`Cycle`), once :attr:`done`."""
        if not self.done:
            raise StageError(f"the cycle has {self.total - self.k} steps to go: call step() until done")
        rec = {name: rows[: self.total] for name, rows in self._record.items()}
        return Cycle(
            object=self.object,
            action=self.action,
            position=self.position,
            recording=self.recording,
            seed=self.seed,
            config=self.config,
            joints=np.stack(rec["joints"]),
            phases=np.repeat(np.arange(4, dtype=np.int8), self.config.phase_steps),
            object_positions=np.stack(rec["object_positions"]),
            object_rotations=np.stack(rec["object_rotations"]),
            object_pixels=np.stack(rec["object_pixels"]),
            demonstrator_hands=np.stack(rec["hands"]),
            grasped=np.array(rec["grasped"], dtype=np.int8),
            images=np.stack(rec["images"]) if self.render_images else None,
            demonstrator=self.demonstrator,
        )


def simulate_cycle(
    object: str,
    action: str,
    position: float,
    *,
    recording: int = 0,
    seed: int = 0,
    config: CycleConfig | None = None,
    render_images: bool = True,
) -> Cycle:
    """Simulate one imitative interaction cycle.

    ``object`` ("chick" | "watering-can"), ``action`` ("move-side" | "move-up"), ``position``:
    the positional relation in degrees, [0, 360); ``recording``: which of the repeated recordings
    (each draws its own arm noise, and in the varied world its own demonstrator and pixel
    noise); ``seed``: the base seed (with the combination and the recording it keys the cycle's
    random streams, :func:`cycle_seed`: the arm noise from the stream itself, the demonstrator
    and the pixel noise from two streams spawned from it). Same arguments, same cycle, bit for
    bit. ``render_images=False`` skips the camera images (``images`` is None).

    With the canonical hand-over the demonstration and the rest of the cycle are recorded as two
    segments, as the paper recorded its phases: the passing starts from the toy's designed start,
    and the neck settles on the toy at the start of each segment. The cycle is stepped by
    :class:`CycleRun`, the robot's arms its recording's (:meth:`CycleRun.recording_arms`).
    """
    run = CycleRun(object, action, position, recording=recording, seed=seed, config=config, render_images=render_images)
    arms, grip = run.recording_arms(), run.recording_grip()
    for k in range(run.total):
        run.step(arms[k + 1], bool(grip[k]))
    return run.cycle()
