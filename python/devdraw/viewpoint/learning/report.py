"""Paper 2's numbers beside devdraw's: :data:`PAPER`, the run's :class:`Summary` and
:func:`format_table`, the text ``devdraw viewpoint`` prints.

The summary is read from the run folder's files (``cae.json``, ``evaluation.json``,
``timings.json``, ``mtrnn.done``), so a finished run reports without recomputing anything;
``summary.json`` is :meth:`Summary.to_dict` with the claims judged on the run
(:func:`devdraw.viewpoint.learning.claims.summary_file`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from devdraw.codec import OMIT_EMPTY, Codec
from devdraw.io import PathLike, read_json
from devdraw.stats import wilson_interval
from devdraw.viewpoint.learning import OBSERVE_LABELS, STAGES
from devdraw.viewpoint.learning.models import MODEL_LABELS
from devdraw.viewpoint.learning.results import (
    CAEMetrics,
    ConditionSummary,
    Evaluation,
    Imitation,
    ImitationMode,
    MTRNNTraining,
    ReconstructionStats,
    demonstration_interval,
    verdict_value,
)

__all__ = ["PAPER", "Summary", "beside_paper", "format_table"]

PAPER: dict[str, float] = {
    "cae_mse_trained": 0.0141,
    "cae_mse_untrained": 0.0150,
    "mtrnn_mse_trained": 0.00140,
    "mtrnn_mse_untrained": 0.00164,
}
"""Paper 2's reported numbers (section 4): CAE reconstruction MSE, trained images at most /
untrained images at worst; MTRNN prediction MSE, trained sequences / sequences with untrained
combinations, at worst."""

# what the paper says of each internal-state picture (section 4.3)
_STATE_CLAIMS: tuple[tuple[str, str], ...] = (
    ("fig5_features_demo_start_position", "separated"),
    ("fig5_features_robot_start_object", "separated"),
    ("fig7_fast_demo_end_position", "separated"),
    ("fig8_slow_demo_end_action", "clustered"),
    ("fig8_slow_demo_end_object", "separated"),
    ("fig9_slow_robot_start_combination", "clustered"),
    ("fig10_fast_robot_step_combination", "distinct"),
    ("fig10_fast_robot_step_position", "not shown"),
)


@dataclass(frozen=True)
class Summary(Codec):
    """A run's results beside the paper's: ``profile``, ``paper`` (:data:`PAPER`), the CAE's
    reconstruction (``cae``), the ``evaluation``, the ``timings`` (seconds per stage, summed over
    invocations) and the MTRNN's training (``mtrnn``; None before it finished); ``reused``: the
    stages taken from another run, and its folder (``reused.json``; their times are that run's);
    ``model``: the network trained in the MTRNN's place (:data:`~.models.MODELS`; ``"mtrnn"``: the
    paper's)."""

    profile: str
    paper: dict[str, float]
    cae: CAEMetrics
    evaluation: Evaluation
    timings: dict[str, float]
    mtrnn: MTRNNTraining | None
    reused: dict[str, str] = field(default_factory=dict, metadata=OMIT_EMPTY)  # not written while empty
    model: str = "mtrnn"

    @classmethod
    def _upgrade(cls, d: dict[str, Any]) -> dict[str, Any]:
        # summary.json's ``control_verdicts`` and ``claims`` are recomputed from the evaluation, not
        # read; ``mtrnn`` is written {} before the MTRNN finished; every summary.json so far
        d = {k: v for k, v in d.items() if k not in ("control_verdicts", "claims")}
        return {"paper": dict(PAPER), "timings": {}, "model": "mtrnn", **d, "mtrnn": d.get("mtrnn") or None}

    def _layout(self, d: dict[str, Any]) -> dict[str, Any]:
        # plain data: the judged claims are added by claims.summary_file, which writes summary.json
        return {**d, "mtrnn": d["mtrnn"] or {}}

    @classmethod
    def read(cls, run: PathLike, *, profile: str, model: str = "mtrnn") -> Summary:
        """The summary of the run folder ``run`` (its CAE and evaluation stages done), whose
        network is a ``model`` (:data:`~.models.MODELS`)."""
        run = Path(run)
        timings = read_json(run / "timings.json") if (run / "timings.json").exists() else {}
        mt = MTRNNTraining.from_dict(read_json(run / "mtrnn.done")) if (run / "mtrnn.done").exists() else None
        reused = read_json(run / "reused.json") if (run / "reused.json").exists() else {}
        return cls(
            profile,
            dict(PAPER),
            CAEMetrics.from_dict(read_json(run / "cae.json")),
            Evaluation.from_dict(read_json(run / "evaluation.json")),
            timings,
            mt,
            reused,
            model,
        )


def _f(v: float | None, fmt: str = ".4f") -> str:
    return "–" if v is None or not math.isfinite(v) else format(v, fmt)


def _pct(v: float | None) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{100 * v:.0f}%"


def _pct_ci(v: float | None, n: int) -> str:
    """A proportion of ``n`` trials as ``80% [58–92]``: the percentage and its Wilson 95 % interval."""
    if v is None or not math.isfinite(v) or n <= 0:
        return "–"
    lo, hi = wilson_interval(int(round(v * n)), n)
    return f"{100 * v:.0f}% [{100 * lo:.0f}–{100 * hi:.0f}]"


_NOT_THE_PAPER: dict[str, str] = {
    "quick": "smoke test",
    "medium": "medium run (the paper's cycles and recordings, far fewer CAE and MTRNN updates)",
}
"""What the report calls a run of a profile other than ``full`` (any other: custom settings)."""


def beside_paper(summary: Summary) -> bool:
    """Whether the paper's numbers are printed beside this run's: only for the paper's own
    profile (``full``); a ``quick`` (smoke test), ``medium`` (fewer updates) or ``custom`` run is
    another experiment."""
    return summary.profile == "full"


def _ref(summary: Summary, value: str) -> str:
    """The paper column: ``value`` for the full profile, "–" otherwise."""
    return value if beside_paper(summary) else "–"


def _cae_lines(summary: Summary) -> list[str]:
    paper, groups = summary.paper, summary.cae.groups

    def stat(g: ReconstructionStats | None, name: str) -> str:
        return _f(None if g is None else getattr(g, name))

    tr, un, ho = (groups.get(k) for k in ("trained", "untrained_recording", "heldout_relation"))
    return [
        f"{'CAE reconstruction MSE, trained images (worst cycle)':58s} "
        f"{_ref(summary, format(paper['cae_mse_trained'], '.4f')):>10s}  "
        f"{stat(tr, 'worst_cycle')} (mean {stat(tr, 'mean')}; mean image {stat(tr, 'mean_image_baseline')})",
        f"{'CAE reconstruction MSE, untrained recording (worst cycle)':58s} "
        f"{_ref(summary, format(paper['cae_mse_untrained'], '.4f')):>10s}  "
        f"{stat(un, 'worst_cycle')} (mean {stat(un, 'mean')}; mean image {stat(un, 'mean_image_baseline')})",
        f"{'CAE reconstruction MSE, held-out relations (worst cycle)':58s} {'–':>10s}  "
        f"{stat(ho, 'worst_cycle')} (mean {stat(ho, 'mean')})",
    ]


def _prediction_lines(summary: Summary) -> list[str]:
    ev, paper = summary.evaluation, summary.paper
    lines = [
        f"MTRNN prediction MSE (eq. 5-6 per sequence; input r·x + (1-r)·y as in training, r = {ev.closed_loop:g}; "
        "hold-last: x̂_t = x_(t-1))"
    ]
    for key, name, ref in (
        ("train", "trained sequences (worst)", _ref(summary, f"{paper['mtrnn_mse_trained']:.5f}")),
        ("test_untrained", "with untrained combinations (worst)", _ref(summary, f"{paper['mtrnn_mse_untrained']:.5f}")),
        ("test_trained", "new joins of trained combinations (worst)", "–"),
        ("test_heldout", "held-out relations (worst)", "–"),
    ):
        q = ev.prediction[key]
        lines.append(
            f"  {name:56s} {ref:>10s}  {_f(q.errors.worst, '.5f')} (mean {_f(q.errors.mean, '.5f')}; "
            f"hold-last worst {_f(q.hold_last_baseline.worst, '.5f')}, mean {_f(q.hold_last_baseline.mean, '.5f')})"
        )
    if ev.closed_loop != 1.0:
        lines.append(
            "  (fed the recorded frames unmixed, r = 1, this network's worst error is "
            f"{_f(ev.prediction['train'].one_step.worst, '.5f')}: "
            "it learned to run on half its own predictions)"
        )
    return lines


CONDITION_LABELS: dict[str, str] = {
    "trained_combination": "trained combination (new recordings)",
    "untrained_combination": "untrained combination",
    "heldout_relation": "heldout relation",
    "validation": "validation recordings (for settings; not a claim)",
    "seen_recording": "recordings the MTRNN trained on (not a claim)",
}
"""How the table names each imitation condition."""


def _imitation_lines(summary: Summary) -> list[str]:
    im = summary.evaluation.imitation
    mode = OBSERVE_LABELS.get(summary.evaluation.observe or "", "")
    lines = [
        f"Imitation ({_observed(im)}{', ' + mode if mode else ''}, then closed loop; chance: action 50%, object 50%; "
        "[95 % interval: action and object by the cluster bootstrap over demonstrations where the run lists them, "
        "else and otherwise Wilson's])"
    ]
    for name, paper_says in (
        ("trained_combination", "imitated"),
        ("untrained_combination", "imitated"),
        ("heldout_relation", "all proper"),
        ("validation", ""),
        ("seen_recording", ""),
    ):
        r = im.conditions.get(name)
        if r is None:
            continue
        label = CONDITION_LABELS.get(name, name.replace("_", " "))
        if name == "trained_combination" and im.recordings != "split":
            label = "trained combination (recordings it trained on)"
        lines.append(
            f"  {label:56s} {_ref(summary, paper_says) if paper_says else '':>10s}  "
            + _condition_text(r, recorded=True)
        )
    grip = (
        "the true plan's schedule (independent of the decision)"
        if im.world_grip == "true_plan"
        else "the decided trajectory's schedule (a run from before the grip followed the true plan)"
    )
    lines.append(f"  toy moved as shown: the generated arm joints executed in the world, gripping on {grip}")
    if im.designed_separation:
        lines.append(
            "  designed trajectories differ by (MSE): "
            + ", ".join(f"{k} {v:.4f}" for k, v in im.designed_separation.items())
        )
    return lines + _decision_lines(summary)


def _observed(im: Imitation) -> str:
    if im.sensor_steps is None:
        return f"observed to step {im.observe_steps}"
    return f"arms observed to step {im.observe_steps}, head and vision to step {im.sensor_steps}"


def _cluster_ci(r: ConditionSummary, measure: str) -> str:
    """The ``measure`` accuracy with the cluster bootstrap interval over the condition's
    demonstrations (:func:`~.results.demonstration_interval`; Wilson's on its recordings where the
    summary does not list them)."""
    accuracy = getattr(r, f"{measure}_accuracy")
    clustered = demonstration_interval([r], measure)
    if clustered is None:
        return _pct_ci(accuracy, r.n)
    lo, hi, _ = clustered
    return f"{_pct(accuracy)} [{100 * lo:.0f}–{100 * hi:.0f}]"


def _condition_text(r: ConditionSummary, *, recorded: bool = False) -> str:
    """One condition's accuracies with their intervals (:func:`_cluster_ci` for the action and
    the object, Wilson's for the rest), the world check (``recorded``: with the recorded joints'
    beside it), n and the effective n (the demonstrations)."""
    ref = f" (recorded joints: {_pct(r.reference_world_success)})" if recorded else ""
    n_eff = "" if r.n_demonstrations is None else f" recordings of {r.n_demonstrations} demonstrations"
    return (
        f"action {_cluster_ci(r, 'action')}, object {_cluster_ci(r, 'object')}, "
        f"both {_pct_ci(r.both_accuracy, r.n)}; toy moved as shown {_pct_ci(r.world_success, r.n)}{ref}; n={r.n}{n_eff}"
    )


def _decision_lines(summary: Summary) -> list[str]:
    """The decisions with a margin, per condition: action and object accuracy (Wilson 95 %) read
    from the joints, from the decoded vision and combined, and the fractions undecided. Empty for
    a run from before them."""
    im = summary.evaluation.imitation
    if not any(c.decisions for c in im.conditions.values()):
        return []
    d = im.decision
    rule = (
        "undecided unless the nearest is at least twice as near (MSE) as the nearest with another answer"
        if d is None or d.ratio == 0.5
        else f"undecided unless the nearest is nearer than {d.ratio:g} × the nearest rival"
    )
    lines = [
        f"  Decisions with a margin ({rule}); joints: designed trajectories; vision: generated features decoded by",
        "  the CAE vs the mean training images of each object/action; combined: the common answer, else undecided",
    ]
    if d is not None:
        lines.append(
            f"  (vision: 1 imitation step in {d.visual_stride}, {d.visual_steps} images a cycle; "
            f"{d.decoded_images} images decoded in {d.decode_seconds:.1f} s, network and controls)"
        )
    lines.append(f"    {'condition':24s} {'reads':9s} {'action':16s} {'object':16s} undecided action / object")
    for name, c in im.conditions.items():
        for i, (m, s) in enumerate(c.decisions.items()):
            lines.append(
                f"    {(name.replace('_', ' ') if i == 0 else ''):24s} {m:9s} {_pct_ci(s.action_accuracy, c.n):16s} "
                f"{_pct_ci(s.object_accuracy, c.n):16s} {_pct(s.action_undecided)} / {_pct(s.object_undecided)}"
            )
    return lines


_CONTROL_MEASURES: tuple[tuple[str, str], ...] = (
    ("action", "action"),
    ("object", "object"),
    ("toy moved", "world_success"),
    ("action, combined", "combined_action"),
    ("object, combined", "combined_object"),
)
"""The control block's rows: (label, a measure of :data:`~.results.VERDICT_MEASURES` or ``world_success``)."""


def _control_value(c: ConditionSummary | None, key: str) -> float | None:
    if c is None:
        return None
    return float(c.world_success) if key == "world_success" else verdict_value(c, key)


def _control_lines(summary: Summary) -> list[str]:
    """The controls' block: per condition and measure, the network's accuracy with its Wilson
    interval beside each control's, and whether it beats them all (action and object, by the
    nearest trajectory and by the combined decision with a margin, where the run has it)."""
    ev = summary.evaluation
    if not ev.controls:
        return []
    return [
        "Controls: the same cycles, decisions and world check (vision removed / head removed: those channels replaced",
        "by their training mean while observed; untrained network; demonstration shuffled: a network trained on the",
        "same sequences with their demonstrations shuffled between cycles, where the run has it). The network beats",
        "the controls where its Wilson 95 % interval lies entirely above every control's accuracy.",
    ] + _control_table(ev.main_mode())


def _other_mode_lines(summary: Summary) -> list[str]:
    """The imitation test in each other observation mode (``Evaluation.other_modes``): the network
    per condition, then its controls' block, as above. Empty for a run from before them."""
    lines: list[str] = []
    for mode in summary.evaluation.other_modes.values():
        im = mode.imitation
        rule = (
            "a sensitivity analysis: the fair mode alone decides the claims"
            if summary.evaluation.observe == "fair"
            else "the two-mode rule: an imitation claim holds only if it holds in both modes"
        )
        lines += [f"The same imitation test {_observed(im)}, {OBSERVE_LABELS.get(mode.observe, mode.observe)} ({rule})"]
        for name, r in im.conditions.items():
            lines.append(f"  {CONDITION_LABELS.get(name, name.replace('_', ' ')):56s} {_condition_text(r)}")
        lines += _control_table(mode) + [""]
    return lines


def _control_table(mode: ImitationMode) -> list[str]:
    """Per condition and measure of one observation mode: the network's accuracy with its Wilson
    interval beside each control's, and whether it beats them all."""
    if not mode.controls:
        return []
    names = list(mode.controls)
    verdicts = mode.control_verdicts()
    heads = [n.replace("_", " ") for n in names]
    lines = [f"  {'condition':24s} {'measure':16s} {'network':15s} " + "  ".join(heads) + "  beats all"]
    for cond in mode.imitation.conditions:
        real = mode.imitation.conditions[cond]
        first = True
        for label, key in _CONTROL_MEASURES:
            mine = _control_value(real, key)
            if mine is None:
                continue
            ctl = [_control_value(mode.controls[n].get(cond), key) for n in names]
            cells = "  ".join(f"{_pct(c):>{len(h)}s}" for c, h in zip(ctl, heads, strict=True))
            v = verdicts.get(cond, {}).get(key)
            verdict = "–" if v is None else ("yes" if v else "no")
            lines.append(
                f"  {(cond.replace('_', ' ') if first else ''):24s} {label:16s} {_pct_ci(mine, real.n):15s} "
                f"{cells}  {verdict:>9s}"
            )
            first = False
    return lines


def _state_lines(summary: Summary) -> list[str]:
    st, un = summary.evaluation.states, summary.evaluation.states_untrained_network
    lines = [
        "Internal states (silhouette in the full space and in the planes of principal components 1-2 and 3-4; "
        "5-fold logistic probe, chance; the same for an untrained network fed the same inputs)"
    ]
    for key, paper_says in _STATE_CLAIMS:
        s, u = st.separation(key), un.separation(key)
        lines.append(
            f"  {key:56s} {_ref(summary, paper_says):>10s}  silhouette {_f(s.silhouette, '.2f')} "
            f"(PC1-2 {_f(s.silhouette_pc12, '.2f')}, PC3-4 {_f(s.silhouette_pc34, '.2f')}), "
            f"probe {_pct(s.probe_accuracy)} "
            f"(chance {_pct(s.chance)})"
            + (
                ""
                if key.startswith("fig5")
                else f"; untrained net {_f(u.silhouette, '.2f')} "
                f"({_f(u.silhouette_pc12, '.2f')}, {_f(u.silhouette_pc34, '.2f')}), "
                f"{_pct(u.probe_accuracy)}"
            )
        )
    lines.append(
        f"  {'fig7 held-out relations nearest a neighbouring relation':56s} {_ref(summary, 'between'):>10s}  "
        f"{_pct(st.fig7_heldout_between_neighbours)}; untrained net {_pct(un.fig7_heldout_between_neighbours)}"
    )
    lines.append(
        f"  {'fig11 slow-state spread, end of cycle / robot start':56s} {_ref(summary, 'same point'):>10s}  "
        f"{_f(st.fig11_dispersion.end_over_robot_start, '.2f')}"
        f"; untrained net {_f(un.fig11_dispersion.end_over_robot_start, '.2f')}"
    )
    return lines


def format_table(summary: Summary) -> str:
    """The paper's numbers beside devdraw's, as text: the CAE, the MTRNN's prediction, the
    imitation test and its controls (when the run has them), the internal states, and the time
    the stages took."""
    network = "" if summary.model == "mtrnn" else f", the {MODEL_LABELS[summary.model]} in the MTRNN's place"
    head = [f"Paper 2 — {summary.profile} profile{network}", ""]
    if not beside_paper(summary):
        head += [
            f"A {_NOT_THE_PAPER.get(summary.profile, 'run with custom settings')}, not the paper's experiment: "
            "the paper's numbers are not shown beside it (run --full for them).",
            "",
        ]
    head += [f"{'measure':58s} {'paper':>10s}  devdraw", "-" * 100]
    t = summary.timings
    time_line = (
        "Time: "
        + ", ".join(f"{k} {v:.0f} s" for k, v in t.items() if k in STAGES)
        + f"; CAE {summary.cae.train_images_per_s:.1f} images/s"
        + (
            f"; {MODEL_LABELS[summary.model]} {summary.mtrnn.seconds_per_update:.3f} s/update"
            if summary.mtrnn is not None and summary.mtrnn.n_updates > 0
            else ""
        )
    )
    lines = head + _cae_lines(summary) + _prediction_lines(summary) + [""] + _imitation_lines(summary) + [""]
    controls = _control_lines(summary)
    if controls:
        lines += controls + [""]
    lines += _other_mode_lines(summary)
    return "\n".join(lines + _state_lines(summary) + ["", time_line])


def summary_markdown(summary: Summary, *, seed: int, machine: str, version: str, claims: str) -> str:
    """``summary.md``: :func:`format_table` with the run's profile, seed, software and the
    machine of the invocation that finished it, then ``claims``, paper 2's claims judged on this
    run alone as Markdown (:func:`~.claims.judge` and :func:`~.claims.claims_markdown`; one seed:
    a cell of several seeds is judged by ``devdraw sweep``) (stage times are summed over
    invocations: a run resumed on another machine says so in ``timings.json``, not here)."""
    t = summary.timings
    stages = ", ".join(f"{k} {_clock(v)}" for k, v in t.items() if k in STAGES)
    total = sum(v for k, v in t.items() if k in STAGES)
    return "\n".join(
        [
            f"# devdraw viewpoint: {summary.profile} profile, seed {seed}"
            + ("" if summary.model == "mtrnn" else f", {MODEL_LABELS[summary.model]}"),
            "",
            f"Finished on {machine}; devdraw {version}.",
            "",
            f"Stage times (summed over the invocations that ran them): {stages}; in all {_clock(total)}.",
            "",
            *(
                [
                    "Reused from another run with the same settings before the MTRNN (its times, not counted here): "
                    + ", ".join(f"{k} from {v}" for k, v in summary.reused.items())
                    + ".",
                    "",
                ]
                if summary.reused
                else []
            ),
            "```text",
            format_table(summary),
            "```",
            "",
            claims,
        ]
    )


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
