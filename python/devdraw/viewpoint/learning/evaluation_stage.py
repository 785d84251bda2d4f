"""The evaluation stage of a paper-2 run, computed: given the run's cycles, sequences, networks and
CAE, every measure of :mod:`~.evaluation` and :mod:`~.analysis` — prediction errors, the imitation
test and its controls in every observation mode (:data:`~.config.OBSERVE`), the internal states
beside an untrained network's — and the arrays the figures read (:func:`evaluate_run`).
:meth:`~.experiment.ViewpointExperiment.evaluation` loads its inputs and writes the files.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from devdraw.mtrnn import MTRNNOutput
from devdraw.seeds import derive_seed
from devdraw.viewpoint.learning import analysis as A
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.config import OBSERVE, ViewpointConfig
from devdraw.viewpoint.learning.figures import figure_arrays
from devdraw.viewpoint.learning.models import TRAINED, SequenceNetwork, new_network
from devdraw.viewpoint.learning.results import Evaluation, ImitationMode, ImitationRow
from devdraw.viewpoint.learning.sequences import SequenceSet
from devdraw.viewpoint.learning.training import cae_split
from devdraw.viewpoint.world.dataset import ViewpointDataset

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.cae import CAE

__all__ = ["EvaluationOutputs", "evaluate_run"]


class _ModeTest(NamedTuple):
    """What the evaluation computed in one observation mode: its observed ``steps``, the
    network's and the untrained control network's outputs (None for a model with no untrained
    form), the network's rows and each control's."""

    steps: int
    sensors: int | None
    out: MTRNNOutput
    out0: MTRNNOutput | None
    rows: list[ImitationRow]
    control_rows: dict[str, list[ImitationRow]]


class EvaluationOutputs(NamedTuple):
    """What the evaluation stage computed: the typed ``result`` (``evaluation.json``), the
    ``arrays`` of ``states.npz``, the per-sequence prediction errors (``per_sequence``, for
    ``prediction.csv``) and each observation mode's test (``tests``: its rows and the controls',
    for ``imitation*.csv``), the main mode first."""

    result: Evaluation
    arrays: dict[str, np.ndarray]
    per_sequence: dict[str, np.ndarray]
    tests: dict[str, _ModeTest]


def evaluate_run(
    config: ViewpointConfig,
    cycles: E.EvaluationCycles,
    main: ViewpointDataset,
    seqs: Mapping[str, SequenceSet],
    net: SequenceNetwork,
    shuffled: SequenceNetwork | None,
    cae: CAE,
    *,
    log: Callable[[str], object],
) -> EvaluationOutputs:
    """The evaluation of a run of ``config`` (see :meth:`~.experiment.ViewpointExperiment.evaluation`):
    ``cycles`` the evaluated cycles of both datasets, ``main`` the trained relations' dataset (its
    CAE training recordings make the visual templates), ``seqs`` the sequence sets, ``net`` the
    trained network, ``shuffled`` the shuffled-demonstration control (None where the config has
    none), ``cae`` the trained CAE; ``log`` takes the visual decision's timing line. For the
    ``nearest`` model (:mod:`~.nearest`: no prediction, no internal state, no untrained form) the
    prediction errors and the state measures other than Fig. 5's features are NaN and the
    untrained-network control is left out."""
    c = config
    r, ps = float(c.mtrnn.closed_loop), c.cycle.phase_steps
    trained_model = c.model in TRAINED
    prediction, per_sequence = E.evaluate_prediction(net if trained_model else None, seqs, closed_loop=r)
    templates = E.VisualTemplates.of(main.images, main.labels, cae_split(main)[0], ps, stride=c.visual_stride)
    vision = E.VisualDecider(cae, templates)
    reference = E.reference_executions(cycles, c.cycle)  # the recorded joints: once for the network and every control
    control = (
        new_network(
            c.model,
            1,
            c.mtrnn,
            seed=derive_seed(c.seed, "mtrnn", "untrained control"),
            n_threads=c.n_threads,
            device=c.device,
        )
        if trained_model
        else None
    )
    train_mean = E.training_mean(seqs["train"])
    tests: dict[str, _ModeTest] = {}
    for mode in (c.observe, *(m for m in OBSERVE if m != c.observe)):  # the main mode first
        steps, sensors = c.observation_for(mode)
        out = E.imitate(net, cycles.frames, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=r)
        rows = E.imitation_rows(
            np.asarray(out.outputs, dtype=np.float64), cycles, c.cycle, vision=vision, reference=reference
        )
        out0 = (
            None
            if control is None
            else E.imitate(control, cycles.frames, ps, observe_steps=steps, sensor_steps=sensors, closed_loop=r)
        )
        control_rows = E.control_imitation_rows(
            net,
            control,
            cycles,
            train_mean=train_mean,
            config=c.cycle,
            observe_steps=steps,
            sensor_steps=sensors,
            closed_loop=r,
            untrained_output=out0,
            vision=vision,
            reference=reference,
            shuffled=shuffled,
        )
        tests[mode] = _ModeTest(steps, sensors, out, out0, rows, control_rows)
    replicas = c.cycle.demonstrator is None  # the fixed world: a combination's recordings replay one demonstration
    info = vision.info()  # every mode's decoding: the decision record each mode's summary carries
    log(
        f"visual decision: {info.decoded_images} images decoded in {info.decode_seconds:.1f} s "
        f"({info.decoded_images / max(info.decode_seconds, 1e-9):.0f} images/s), "
        f"compared in {info.compare_seconds:.1f} s"
    )
    modes = {
        mode: ImitationMode(
            mode,
            E.evaluate_imitation(
                t.rows,
                phase_steps=ps,
                handover=c.cycle.handover,
                observe_steps=t.steps,
                sensor_steps=t.sensors,
                heldout_positions=c.heldout_positions,
                decision=info,
                recordings=c.mtrnn_recordings,
                replicas=replicas,
            ),
            {
                name: E.condition_summaries(rs, heldout_positions=c.heldout_positions, replicas=replicas)
                for name, rs in t.control_rows.items()
            },
        )
        for mode, t in tests.items()
    }
    out, out0, rows = tests[c.observe].out, tests[c.observe].out0, tests[c.observe].rows
    fig11_position, trajectories = A.fig11_cycles(cycles, c.positions)
    probe_seed = derive_seed(c.seed, "probes")
    states = A.state_measures(out, cycles, ps, trajectories=trajectories, seed=probe_seed)
    # no untrained form: its "untrained" states are the model's own, of no dimension (NaN measures)
    states0 = A.state_measures(out if out0 is None else out0, cycles, ps, trajectories=trajectories, seed=probe_seed)
    first = modes.pop(c.observe)
    result = Evaluation(
        prediction,
        first.imitation,
        states,
        states0,
        closed_loop=r,
        fig11_position=fig11_position,
        controls=first.controls,
        observe=c.observe,
        other_modes=modes,
    )
    arrays = figure_arrays(
        net,
        out,
        cycles,
        ps,
        closed_loop=r,
        fig11_position=fig11_position,
        fig11_indices=trajectories,
        per_sequence=per_sequence,
    )
    arrays.update(
        {
            "decision_joint_distances": np.array([row.distances for row in rows]),
            "decision_visual_distances": np.array([row.visual_distances for row in rows]),
            "decision_keys": np.array([f"{o}/{a}" for o, a in first.imitation.keys]),
        }
    )
    return EvaluationOutputs(result, arrays, per_sequence, tests)
