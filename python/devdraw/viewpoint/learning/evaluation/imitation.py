"""The imitation test (section 4.2): a cycle the network never saw is observed up to a step, then
the network runs closed loop through the robot's imitation, and each cycle is scored.

- :func:`observation_mask`, :func:`imitate`: the cycle observed (by default through the passing:
  the whole demonstration and the hand-over; or the fair mode), then every channel, joints and
  vision, is the network's own prediction.
- :func:`imitation_rows`: each cycle's decisions (:mod:`~.evaluation.decisions`,
  :mod:`~.evaluation.visual`) and world check (:mod:`~.evaluation.execution`)
  (:class:`~.results.ImitationRow`).
- :func:`condition_summaries`, :func:`evaluate_imitation`: the rows per condition
  (:class:`~.results.Imitation`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from devdraw.errors import ConfigError, ShapeError
from devdraw.mtrnn import MTRNNOutput
from devdraw.viewpoint.learning.evaluation.cycles import ARM_COLUMNS, EvaluationCycles, phase_bounds
from devdraw.viewpoint.learning.evaluation.decisions import (
    CHANCE,
    classify_robot_action,
    combine_decisions,
    decide_with_margin,
    designed_separation,
    designed_trajectories,
)
from devdraw.viewpoint.learning.evaluation.execution import (
    WORLD_GRIP,
    Execution,
    _execute_generated,
    reference_executions,
)
from devdraw.viewpoint.learning.evaluation.prediction import mean_initial_state
from devdraw.viewpoint.learning.evaluation.visual import VisualDecider
from devdraw.viewpoint.learning.models import SequenceNetwork
from devdraw.viewpoint.learning.results import (
    CONDITIONS,
    ConditionSummary,
    DecisionInfo,
    Imitation,
    ImitationRow,
)
from devdraw.viewpoint.world import tasks
from devdraw.viewpoint.world.physics import CycleConfig

__all__ = ["observation_mask", "imitate", "imitation_rows", "condition_summaries", "evaluate_imitation"]


def observation_mask(
    n_cycles: int, phase_steps: Sequence[int], width: int, *, observe_steps: int, sensor_steps: int | None = None
) -> np.ndarray:
    """(n_cycles, T, width) float32: 1 for the first ``observe_steps`` steps of a cycle, 0 after;
    with ``sensor_steps`` the head joints and the visual features (every channel but the arm
    joints, :data:`ARM_COLUMNS`) are observed for their first ``sensor_steps`` steps instead."""
    t = sum(int(p) for p in phase_steps)
    for name, v in (("observe_steps", observe_steps), ("sensor_steps", sensor_steps)):
        if v is not None and not 1 <= int(v) <= t:
            raise ConfigError(f"{name} must lie in [1, {t}], got {v}")
    m = np.zeros((int(n_cycles), t, int(width)), dtype=np.float32)
    m[:, : int(observe_steps)] = 1.0
    if sensor_steps is not None:
        arms = np.zeros(int(width), dtype=bool)
        arms[ARM_COLUMNS] = True
        m[:, :, ~arms] = 0.0
        m[:, : int(sensor_steps), ~arms] = 1.0
    return m


def imitate(
    net: SequenceNetwork,
    frames: np.ndarray,
    phase_steps: Sequence[int],
    *,
    observe_steps: int | None = None,
    sensor_steps: int | None = None,
    closed_loop: float | np.ndarray = 1.0,
    warmup: np.ndarray | None = None,
) -> MTRNNOutput:
    """Imitation of cycles ``frames`` (M, T, n): from the mean initial state, every channel is
    observed (ratio ``closed_loop``) for the first ``observe_steps`` steps (default: the
    demonstration and the passing), and generated closed loop after that; with ``sensor_steps``
    the head joints and vision are observed for that many steps instead (the fair mode: the arms
    through the demonstration, the head and vision through the passing; :func:`observation_mask`).
    ``warmup`` (W, n): frames observed in full before every cycle (a trained cycle and a hold, as
    in three of a training sequence's four slots), so the test cycle starts from wherever they
    leave the network instead of the mean initial state. Returns the forward pass over the cycles
    (the warm-up's steps cut off): ``outputs`` (M, T, n) the generated frames, ``fast`` / ``slow``
    the contexts."""
    x = np.asarray(frames)
    if x.ndim != 3:
        raise ShapeError(f"frames must be (cycles, steps, width), got shape {x.shape}")
    nd, npass, ni, nb = phase_bounds(phase_steps)
    if x.shape[1] != nd + npass + ni + nb:
        raise ShapeError(f"cycles of {x.shape[1]} steps do not match phases {tuple(phase_steps)}")
    obs = nd + npass if observe_steps is None else int(observe_steps)
    mask = observation_mask(len(x), phase_steps, x.shape[2], observe_steps=obs, sensor_steps=sensor_steps)
    f0, s0 = mean_initial_state(net, len(x))
    if warmup is None:
        return net.forward(x, mask=mask, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)
    w = np.asarray(warmup, dtype=x.dtype)
    if w.ndim != 2 or w.shape[1] != x.shape[2] or len(w) < 1:
        raise ShapeError(f"warmup must be (steps, {x.shape[2]}), got shape {w.shape}")
    xw = np.concatenate([np.broadcast_to(w, (len(x), *w.shape)), x], axis=1)
    mw = np.concatenate([np.ones((len(x), len(w), x.shape[2]), dtype=mask.dtype), mask], axis=1)
    out = net.forward(xw, mask=mw, closed_loop=closed_loop, u0_fast=f0, u0_slow=s0)
    k = len(w)
    return MTRNNOutput(outputs=out.outputs[:, k:], fast=out.fast[:, k:], slow=out.slow[:, k:], loss=out.loss)


def imitation_rows(
    generated: np.ndarray,
    cycles: EvaluationCycles,
    config: CycleConfig,
    *,
    vision: VisualDecider | None = None,
    reference: Sequence[Execution] | None = None,
) -> list[ImitationRow]:
    """Each cycle's imitation: the decisions on the ``generated`` frames (M, T, n) — the nearest
    designed trajectory (``decided_*``), and with a margin (:data:`DECISION_RATIO`) from the arm
    joints (:func:`joint_decision`), from the visual features decoded through the CAE (``vision``,
    a :class:`VisualDecider`; without one the visual and combined decisions are not made) and
    both combined (:func:`combine_decisions`) — the decision on the recorded joints, and both
    joints executed in the world of ``config``. Both executions grip with the schedule of the
    *true* plan (:data:`WORLD_GRIP`: the demonstrated object and action's designed trajectory),
    never that of the decided one, so the world check does not depend on the decision: the toy
    moves as shown only if the generated arm joints carry it there (a contact simulation of
    generated joints that diverges counts as a failure, motion ``"diverged"``). ``reference``: the
    recorded joints' executions (:func:`reference_executions`), computed here when not given."""
    ps = config.phase_steps
    nd, npass, ni, _ = phase_bounds(ps)
    s0 = nd + npass
    frames = cycles.frames
    if generated.shape != frames.shape:
        raise ShapeError(f"generated frames {generated.shape} do not match the cycles' {frames.shape}")
    decision = classify_robot_action(generated, ps, handover=config.handover)
    recorded = classify_robot_action(frames, ps, handover=config.handover)
    joints = decide_with_margin(decision.distances, decision.keys)
    visual = None if vision is None else vision.decide(generated, cycles)
    if visual is not None and visual.keys != joints.keys:
        raise ShapeError(f"the visual templates' keys {visual.keys} are not the designed trajectories' {joints.keys}")
    refs = reference_executions(cycles, config) if reference is None else list(reference)
    if len(refs) != len(cycles):
        raise ShapeError(f"{len(refs)} reference executions for {len(cycles)} cycles")
    rows = []
    for i, lab in enumerate(cycles.labels):
        closed_true = tasks.robot_plan(lab["object"], lab["action"], phase_bounds(ps), config.handover).closed
        ex = _execute_generated(
            generated[i, s0 : s0 + ni + 1, ARM_COLUMNS],
            object=lab["object"],
            start=cycles.object_starts[i],
            closed=closed_true,
            config=config,
        )
        ref = refs[i]
        seen: dict[str, Any] = {}
        if visual is not None:
            seen = dict(
                visual_action=visual.actions[i],
                visual_object=visual.objects[i],
                visual_ratio=float(visual.ratio[i]),
                combined_action=combine_decisions([joints.actions[i]], [visual.actions[i]])[0],
                combined_object=combine_decisions([joints.objects[i]], [visual.objects[i]])[0],
                visual_distances=visual.distances[i].tolist(),
            )
        rows.append(
            ImitationRow(
                index=i,
                dataset=lab["dataset"],
                condition=cycles.conditions[i],
                object=lab["object"],
                action=lab["action"],
                position=lab["position"],
                recording=lab["recording"],
                decided_object=decision.objects[i],
                decided_action=decision.actions[i],
                action_correct=decision.actions[i] == lab["action"],
                object_correct=decision.objects[i] == lab["object"],
                recorded_action_correct=recorded.actions[i] == lab["action"],
                recorded_object_correct=recorded.objects[i] == lab["object"],
                imitation_mse=float(np.mean((generated[i, s0 : s0 + ni] - frames[i, s0 : s0 + ni]) ** 2)),
                world_motion=ex.motion,
                world_lift_m=ex.lift,
                world_slide_m=ex.slide,
                world_grasped=ex.grasped,
                world_correct=ex.motion == lab["action"],
                reference_motion=ref.motion,
                reference_correct=ref.motion == lab["action"],
                distances=decision.distances[i].tolist(),
                joint_action=joints.actions[i],
                joint_object=joints.objects[i],
                joint_ratio=float(joints.ratio[i]),
                **seen,
            )
        )
    return rows


def condition_summaries(
    rows: Sequence[ImitationRow], *, heldout_positions: Sequence[float], replicas: bool
) -> dict[str, ConditionSummary]:
    """A :class:`~.results.ConditionSummary` per condition of :data:`~.results.CONDITIONS` that
    ``rows`` hold (the held-out one also per relation of ``heldout_positions``); ``replicas``:
    the recordings of a combination replay one demonstration (the fixed world: its
    ``CycleConfig.demonstrator`` is None)."""
    conditions = {}
    for name in CONDITIONS:
        sel = [r for r in rows if r.condition == name]
        if sel:
            conditions[name] = ConditionSummary.of(
                sel, relations=heldout_positions if name == "heldout_relation" else None, replicas=replicas
            )
    return conditions


def evaluate_imitation(
    rows: Sequence[ImitationRow],
    *,
    phase_steps: Sequence[int],
    handover: str,
    observe_steps: int,
    heldout_positions: Sequence[float],
    decision: DecisionInfo | None = None,
    recordings: str = "all",
    sensor_steps: int | None = None,
    replicas: bool,
) -> Imitation:
    """The imitation test's summary: per condition of ``rows`` (the held-out one also per relation
    of ``heldout_positions``), beside the chance levels and the designed trajectories' separation
    (with the world's ``handover``); ``decision``: how the decisions with a margin were made
    (:meth:`VisualDecider.info`); ``recordings``: the MTRNN's recording policy; ``observe_steps``
    and ``sensor_steps`` how the cycles were observed (:class:`~.results.Imitation`)."""
    conditions = condition_summaries(rows, heldout_positions=heldout_positions, replicas=replicas)
    return Imitation(
        keys=list(designed_trajectories(phase_steps, handover)),
        observe_steps=int(observe_steps),
        chance=dict(CHANCE),
        designed_separation=designed_separation(phase_steps, handover),
        conditions=conditions,
        world_grip=WORLD_GRIP,
        decision=decision,
        recordings=recordings,
        sensor_steps=sensor_steps,
    )
