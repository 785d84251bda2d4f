"""Paper 2's claims, each judged on one or more runs by a rule fixed in advance.

:data:`CLAIMS` lists what paper 2 says in §4 and §5 that a run of devdraw measures, each with the
rule that decides it; :func:`judge` applies the rules to the :class:`~.report.Summary` of the runs
of one cell (several seeds of the same settings) and returns a :class:`ClaimVerdict` per claim:

- ``reproduced``: the rule holds;
- ``not reproduced``: the rule fails (the reason says which part);
- ``not testable here``: the runs cannot decide it (a smoke-test profile, a measure the runs do
  not have, no controls to rule out the shortcuts).

The rules, written before the runs they were first applied to and never tuned to them:

- **Imitation** (the robot imitates a condition's cycles): the action and the object decided from
  the generated joints (nearest designed trajectory), pooled over the runs (round(accuracy · n)
  right of n per run, summed), each with the lower end of its Wilson 95 % interval strictly above
  chance (½) *and* above the pooled point estimate of every control the runs have
  (:data:`~.evaluation.CONTROLS`; only those present in every run). Without controls the
  condition is not testable here: the shortcuts (the head's tracking, the trained pairing) are
  not ruled out. The interval is the cluster bootstrap over the runs' distinct demonstrations
  (:func:`~devdraw.stats.cluster_bootstrap_interval`, their count the effective n) where every
  run's summary lists them, else Wilson's on the recordings. Runs whose main mode is ``fair``
  are judged in it alone, the other modes reported beside it as sensitivity analyses; runs
  tested in the two earlier modes (through the passing, and through the demonstration only)
  and not in the fair one are judged in each, and the claim is reproduced only if it is
  reproduced in both (:data:`~devdraw.viewpoint.learning.OBSERVE_LABELS`; the rules' order
  and reasons: ``docs/viewpoint.md``).
- **Separation** (a label separates an internal state: "separated", "clustered", "distinct"):
  the silhouette of the states by that label in the full space, averaged over the runs, at least
  0.25 (the least of Kaufman and Rousseeuw's levels of cluster structure, "weak") and, for the
  network's states, at least 0.10 above the untrained network's fed the same inputs (a random
  network separates what its inputs already separate). "Not shown" (Fig. 10's relation) is the
  same rule's failure. Fig. 8's two claims are judged in the plane the paper shows them in: the
  actions in that of principal components 1–2 of the slow states, the objects in that of 3–4
  (the silhouette there, ``Separation.silhouette_pc12`` / ``silhouette_pc34``); the others in the
  full space. Not the linear probe: in 180 or 20 dimensions it reaches 95–100 % for the
  trained and the untrained network alike (both medium runs of seed 0, the first this module
  judged), so it cannot tell what training organised; it is reported beside the silhouette.
- **Reconstruction** (§4.1): in every run the CAE's worst cycle of its untrained recording within
  1.25 × the worst trained cycle (the paper's ratio is 1.06) and both at most a quarter of the
  mean-image predictor's error.
- **Prediction** (§4.2): in every run the worst test sequence with untrained combinations within
  1.5 × the worst with trained ones (the paper: 0.00164 / 0.00140 = 1.17), each measured on
  sequences of recordings the network never trained on, and below its hold-last baseline.
- **Fig. 7's held-out relations**: the fraction of held-out-relation fast states nearest a
  neighbouring trained relation, averaged over the runs, at least ½ and 0.10 above the untrained
  network's.
- **Fig. 11**: the slow states' spread at the cycle's end at most half their spread at the robot's
  start, averaged over the runs. The untrained network's ratio is reported beside it but not
  required to be beaten: a network that never trained forgets its inputs and converges anyway
  (0.05 in both medium runs of seed 0), so convergence alone says nothing of learning.

The thresholds are margins, not significance tests; a different threshold would be a different
rule and has to be stated before it is applied.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Any, Protocol

from devdraw.errors import ConfigError
from devdraw.stats import wilson_interval
from devdraw.viewpoint.learning import OBSERVE_LABELS
from devdraw.viewpoint.learning.results import demonstration_interval

if TYPE_CHECKING:
    from devdraw.viewpoint.learning.results import CAEMetrics, ConditionSummary, Evaluation, Imitation, StateMeasures


class Summary(Protocol):
    """What the rules read of a run (:class:`~devdraw.viewpoint.learning.report.Summary` has it):
    its profile, its CAE's reconstruction and its evaluation. A protocol, so the rules need
    nothing from the report that prints them."""

    @property
    def profile(self) -> str: ...
    @property
    def cae(self) -> CAEMetrics: ...
    @property
    def evaluation(self) -> Evaluation: ...
    def to_dict(self) -> dict[str, Any]: ...


__all__ = [
    "VERDICTS",
    "Claim",
    "ClaimVerdict",
    "CLAIMS",
    "judge",
    "claims_markdown",
    "summary_file",
    "verdict_matrix",
    "TESTABLE_PROFILES",
]

VERDICTS: tuple[str, ...] = ("reproduced", "not reproduced", "not testable here")
"""The three verdicts a claim can get."""

TESTABLE_PROFILES: tuple[str, ...] = ("medium", "full")
"""The profiles whose runs keep the paper's cycles and data, so that a claim can be judged on them
(the quick profile is a smoke test; a custom run is whatever it is)."""

SILHOUETTE_LEVEL = 0.25
"""The least silhouette that counts as cluster structure (Kaufman and Rousseeuw's "weak")."""
SEPARATION_MARGIN = 0.10
"""How far above the untrained network's measure (silhouette; Fig. 7's fraction) the network's must lie."""
CAE_RATIO, CAE_BASELINE_FRACTION = 1.25, 0.25
PREDICTION_RATIO = 1.5
NEIGHBOURS_LEVEL = 0.5
FIG11_RATIO = 0.5


@dataclass(frozen=True)
class Claim:
    """One of paper 2's claims: ``key``, where the paper makes it (``source``), what it says
    (``paper``), the ``rule`` that judges it (see the module docstring) and ``test``, the rule
    applied to one cell's runs: (verdict, measured, reason)."""

    key: str
    source: str
    paper: str
    rule: str
    test: Callable[[Sequence[Summary]], tuple[str, str, str]] = field(compare=False, repr=False)


@dataclass(frozen=True)
class ClaimVerdict:
    """A claim's ``verdict`` (:data:`VERDICTS`) on ``n_runs`` runs, with the numbers it rests on
    (``measured``) and why (``reason``)."""

    claim: Claim
    verdict: str
    measured: str
    reason: str
    n_runs: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "key": self.claim.key,
            "source": self.claim.source,
            "paper": self.claim.paper,
            "rule": self.claim.rule,
            "verdict": self.verdict,
            "measured": self.measured,
            "reason": self.reason,
            "n_runs": self.n_runs,
        }


_IMITATION_RULE = (
    "action and object: the Wilson 95 % lower bound, pooled over runs, above chance and above every "
    "control's pooled accuracy; in both observation modes where the runs have both"
)
_SEPARATION_RULE = f"silhouette ≥ {SILHOUETTE_LEVEL}, and {SEPARATION_MARGIN:.2f} above the untrained network's"


def _finite(*vs: float | None) -> bool:
    return all(v is not None and math.isfinite(v) for v in vs)


def _mean(vs: Sequence[float]) -> float:
    return float(sum(vs) / len(vs)) if vs else math.nan


def _pooled(pairs: Sequence[tuple[float, int]]) -> tuple[int, int]:
    """(successes, n) of accuracies ``(accuracy, n)`` pooled over runs."""
    k = sum(int(round(a * n)) for a, n in pairs if n > 0 and math.isfinite(a))
    return k, sum(n for a, n in pairs if n > 0 and math.isfinite(a))


def _imitation(runs: Sequence[Summary], *, condition: str) -> tuple[str, str, str]:
    """The imitation rule in every observation mode the runs were tested in: in the fair mode
    alone where it is the runs' main mode, else the two-mode rule over them (``docs/viewpoint.md``):
    reproduced only if reproduced in each mode. The runs' main mode (``Evaluation.observe``, one per
    cell: it is a setting) is judged on every run, each other mode on the runs that have it
    (``Evaluation.other_modes``; runs evaluated before the rule have one mode, and are judged in it
    alone, as they were)."""
    mains = {s.evaluation.observe for s in runs if s.evaluation.observe is not None}
    if len(mains) > 1:
        raise ConfigError(f"the runs of one cell must share their observation mode, got {sorted(mains)}")
    main = mains.pop() if mains else None
    tests = [(main, [(s.evaluation.imitation, s.evaluation.controls) for s in runs])]
    for mode in dict.fromkeys(m for s in runs for m in s.evaluation.other_modes):
        tests.append(
            (
                mode,
                [
                    (s.evaluation.other_modes[mode].imitation, s.evaluation.other_modes[mode].controls)
                    for s in runs
                    if mode in s.evaluation.other_modes
                ],
            )
        )
    judged = [(mode, len(per), _imitation_in(per, condition=condition)) for mode, per in tests]
    if len(judged) == 1:
        return judged[0][2]
    if main == "fair":  # the fair mode decides; the other modes are sensitivity analyses, reported beside it
        verdict, measured, reason = judged[0][2]
        others = "; ".join(f"{_mode_label(mode, n, len(runs))}: {v}, {m}" for mode, n, (v, m, _) in judged[1:])
        return (
            verdict,
            f"{_mode_label(main, len(runs), len(runs))}: {measured}",
            f"{reason} (sensitivity, not judged: {others})",
        )
    verdicts = [v for _, _, (v, _, _) in judged]
    verdict = (
        "reproduced"
        if all(v == "reproduced" for v in verdicts)
        else "not reproduced"
        if "not reproduced" in verdicts
        else "not testable here"
    )

    measured = "; ".join(f"{_mode_label(mode, n, len(runs))}: {m}" for mode, n, (_, m, _) in judged)
    reason = "; ".join(f"{_mode_label(mode, n, len(runs))}: {v}, {r}" for mode, n, (v, _, r) in judged)
    return verdict, measured, ("in both observation modes: " if verdict == "reproduced" else "") + reason


def _mode_label(mode: str | None, n: int, of: int) -> str:
    name = "observed " + OBSERVE_LABELS[mode] if mode in OBSERVE_LABELS else "in the runs' mode"
    return name + ("" if n == of else f" ({n} of {of} runs)")


def _interval(per: Sequence[ConditionSummary], measure: str, k: int, n: int) -> tuple[float, float, str]:
    """The 95 % interval of a pooled accuracy and how it counts: the cluster bootstrap over the
    distinct demonstrations of every run (:func:`~devdraw.stats.cluster_bootstrap_interval`,
    the effective n their count) where every run's summary lists them, else Wilson's on the
    recordings, which counts replicas as independent."""
    clustered = demonstration_interval(per, measure)
    if clustered is not None:
        lo, hi, n_demonstrations = clustered
        return lo, hi, f"of {n} recordings, {n_demonstrations} demonstrations (cluster bootstrap)"
    lo, hi = wilson_interval(k, n)
    return lo, hi, f"of {n}"


def _imitation_in(
    per_run: Sequence[tuple[Imitation, Mapping[str, Mapping[str, ConditionSummary]]]], *, condition: str
) -> tuple[str, str, str]:
    """The imitation rule on one observation mode: each run's imitation test and its controls."""
    per = [im.conditions.get(condition) for im, _ in per_run]
    if any(c is None or c.n <= 0 for c in per):
        return "not testable here", "–", f"no {condition.replace('_', ' ')} cycles in every run"
    first = per_run[0][1]
    names = [n for n in first if all(n in ctl and condition in ctl[n] for _, ctl in per_run)]
    parts, fails = [], []
    for measure in ("action", "object"):
        k, n = _pooled([(getattr(c, f"{measure}_accuracy"), c.n) for c in per if c is not None])
        if n == 0:
            return "not testable here", "–", f"the {measure} was not measured"
        lo, hi, counted = _interval([c for c in per if c is not None], measure, k, n)
        ctl = {
            name: _pooled(
                [(getattr(c[name][condition], f"{measure}_accuracy"), c[name][condition].n) for _, c in per_run]
            )
            for name in names
        }
        rates = {name: (kc / nc if nc else math.nan) for name, (kc, nc) in ctl.items()}
        parts.append(
            f"{measure} {100 * k / n:.0f} % [{100 * lo:.0f}–{100 * hi:.0f}] {counted}"
            + (
                ""
                if not rates
                else " (controls: "
                + ", ".join(f"{c.replace('_', ' ')} {100 * r:.0f} %" for c, r in rates.items())
                + ")"
            )
        )
        chance = per_run[0][0].chance[measure]
        if hi < chance and measure == "action" and condition == "untrained_combination":
            # two actions: at an untrained combination, the other action is the one Table 2 trains with this object here
            fails.append(
                "the action is below chance: the network performs the action Table 2 pairs with the shown object "
                "at that relation"
            )
        elif not lo > chance:
            fails.append(f"the {measure} is not above chance")
        else:
            beaten = [c.replace("_", " ") for c, r in rates.items() if not lo > r]
            if beaten:
                fails.append(f"the {measure} does not beat " + ", ".join(beaten))
    measured = "; ".join(parts)
    if not fails and not names:
        return "not testable here", measured, "above chance, but the runs have no controls to rule out the shortcuts"
    if fails:
        return "not reproduced", measured, "; ".join(fails)
    return "reproduced", measured, "above chance and every control"


_PLANE_NAME = {
    "silhouette": "silhouette",
    "silhouette_pc12": "silhouette in PC1–2",
    "silhouette_pc34": "silhouette in PC3–4",
}


def _separation(
    runs: Sequence[Summary],
    *,
    name: str,
    plane: str = "silhouette",
    against_untrained: bool = True,
    absent: bool = False,
) -> tuple[str, str, str]:
    """The separation rule on the state measure ``name``, read in ``plane`` (a silhouette field
    of :class:`~.results.Separation`); ``absent``: the claim is that the label does not separate."""
    mine = [s.evaluation.states.separation(name) for s in runs]
    theirs = [s.evaluation.states_untrained_network.separation(name) for s in runs]
    if not all(_finite(getattr(m, plane)) for m in mine):
        return "not testable here", "–", f"the {_PLANE_NAME[plane]} was not measured in every run"
    sil = _mean([getattr(m, plane) for m in mine])
    u = _mean([getattr(t, plane) for t in theirs]) if all(_finite(getattr(t, plane)) for t in theirs) else math.nan
    probe = _mean([m.probe_accuracy for m in mine])
    chance = _mean([m.chance for m in mine])
    measured = (
        f"{_PLANE_NAME[plane]} {sil:.2f}"
        + (f" (untrained network {u:.2f})" if against_untrained else "")
        + f"; probe {100 * probe:.0f} % (chance {100 * chance:.0f} %)"
    )
    separated = sil >= SILHOUETTE_LEVEL
    learned = not against_untrained or (math.isfinite(u) and sil >= u + SEPARATION_MARGIN)
    if absent:
        return (
            ("reproduced", measured, "no cluster structure by relation")
            if not separated
            else ("not reproduced", measured, "the states cluster by relation")
        )
    if separated and learned:
        return "reproduced", measured, "clustered, beyond the untrained network" if against_untrained else "clustered"
    if not separated:
        return "not reproduced", measured, f"silhouette below {SILHOUETTE_LEVEL}: no cluster structure by this label"
    return "not reproduced", measured, "clustered, but about as well in an untrained network fed the same inputs"


def _cae(runs: Sequence[Summary]) -> tuple[str, str, str]:
    vals = []
    for s in runs:
        g = s.cae.groups
        if "trained" not in g or "untrained_recording" not in g:
            return "not testable here", "–", "a run has no untrained recording for the CAE"
        vals.append((g["trained"].worst_cycle, g["untrained_recording"].worst_cycle, g["trained"].mean_image_baseline))
    t, u, b = (_mean([v[i] for v in vals]) for i in range(3))
    measured = f"worst cycle trained {t:.4f} / untrained {u:.4f}, mean image {b:.3f} (mean of {len(runs)} run(s))"
    ok = all(uu <= CAE_RATIO * tt and max(tt, uu) <= CAE_BASELINE_FRACTION * bb for tt, uu, bb in vals)
    return (
        ("reproduced", measured, "alike, and far below the mean image")
        if ok
        else ("not reproduced", measured, "untrained much worse than trained, or not far below the mean image")
    )


def _prediction(runs: Sequence[Summary]) -> tuple[str, str, str]:
    vals = []
    for s in runs:
        p = s.evaluation.prediction
        if "test_trained" not in p or "test_untrained" not in p:
            return "not testable here", "–", "a run lacks test sequences of trained or of untrained combinations"
        tr, un = p["test_trained"], p["test_untrained"]
        vals.append((tr.errors.worst, un.errors.worst, tr.hold_last_baseline.worst, un.hold_last_baseline.worst))
    t, u, bt, bu = (_mean([v[i] for v in vals]) for i in range(4))
    measured = f"worst trained {t:.5f} / untrained {u:.5f} (hold-last {bt:.5f} / {bu:.5f}; mean of {len(runs)} run(s))"
    if not all(_finite(*v) for v in vals):
        return "not testable here", measured, "a prediction error is missing"
    close = all(v[1] <= PREDICTION_RATIO * v[0] for v in vals)
    below = all(v[0] < v[2] and v[1] < v[3] for v in vals)
    if close and below:
        return "reproduced", measured, "close, and below hold-last"
    return (
        "not reproduced",
        measured,
        "; ".join(
            r
            for r, bad in (("untrained much worse than trained", not close), ("not below hold-last", not below))
            if bad
        ),
    )


def _neighbours(runs: Sequence[Summary]) -> tuple[str, str, str]:
    def of(get: Callable[[Summary], StateMeasures]) -> float:
        vs = [get(s).fig7_heldout_between_neighbours for s in runs]
        return _mean(vs) if all(_finite(v) for v in vs) else math.nan

    a, u = of(lambda s: s.evaluation.states), of(lambda s: s.evaluation.states_untrained_network)
    if not math.isfinite(a):
        return "not testable here", "–", "no held-out relations"
    measured = f"{100 * a:.0f} % nearest a neighbour; untrained network {100 * u:.0f} %"
    if a < NEIGHBOURS_LEVEL:
        return "not reproduced", measured, "the held-out relations do not fall mostly between their neighbours"
    if math.isfinite(u) and a >= u + SEPARATION_MARGIN:
        return "reproduced", measured, "mostly between the neighbours, beyond the untrained network"
    return (
        "not reproduced",
        measured,
        "mostly between the neighbours, but so in an untrained network: it comes from the inputs",
    )


def _fig11(runs: Sequence[Summary]) -> tuple[str, str, str]:
    mine = [s.evaluation.states.fig11_dispersion.end_over_robot_start for s in runs]
    theirs = [s.evaluation.states_untrained_network.fig11_dispersion.end_over_robot_start for s in runs]
    if not all(_finite(v) for v in mine + theirs):
        return "not testable here", "–", "the spread was not measured in every run"
    a, u = _mean(mine), _mean(theirs)
    measured = f"end / robot start {a:.2f}; untrained network {u:.2f}"
    if a <= FIG11_RATIO:
        return "reproduced", measured, "the slow states converge at the cycle's end (as an untrained network's do)"
    return "not reproduced", measured, "the slow states do not converge to one point"


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "cae_untrained_images",
        "§4.1",
        "the CAE reconstructs untrained images about as well as trained ones (0.0141 / 0.0150)",
        (
            f"untrained worst cycle ≤ {CAE_RATIO} × trained, "
            f"both ≤ {CAE_BASELINE_FRACTION} × the mean image's error, every run"
        ),
        _cae,
    ),
    Claim(
        "fig5a_features_position",
        "§4.1, Fig. 5A",
        "the visual features at the demonstration's start separate the positional relations",
        f"silhouette ≥ {SILHOUETTE_LEVEL}",
        partial(_separation, name="fig5_features_demo_start_position", against_untrained=False),
    ),
    Claim(
        "fig5b_features_object",
        "§4.1, Fig. 5B",
        "the visual features at the robot's start separate the objects",
        f"silhouette ≥ {SILHOUETTE_LEVEL}",
        partial(_separation, name="fig5_features_robot_start_object", against_untrained=False),
    ),
    Claim(
        "prediction_untrained_combinations",
        "§4.2",
        "the MTRNN predicts sequences with untrained combinations almost as well as trained ones (0.00164 / 0.00140)",
        (
            f"worst with untrained ≤ {PREDICTION_RATIO} × worst with trained (new recordings both), "
            "below hold-last, every run"
        ),
        _prediction,
    ),
    Claim(
        "imitation_trained_new_recordings",
        "§4.2",
        "the robot imitates the trained combinations (here: recordings it never trained on)",
        _IMITATION_RULE,
        partial(_imitation, condition="trained_combination"),
    ),
    Claim(
        "imitation_untrained_combinations",
        "§4.2, Fig. 6, Fig. 9",
        "the robot imitates combinations of action and object it never trained on",
        _IMITATION_RULE,
        partial(_imitation, condition="untrained_combination"),
    ),
    Claim(
        "imitation_heldout_relations",
        "§5",
        "demonstrations from untrained relations (135°–225°) become the proper robot actions",
        _IMITATION_RULE,
        partial(_imitation, condition="heldout_relation"),
    ),
    Claim(
        "fig7_fast_position",
        "§4.3, Fig. 7",
        "the fast context at the demonstration's end separates the positional relations",
        _SEPARATION_RULE,
        partial(_separation, name="fig7_fast_demo_end_position"),
    ),
    Claim(
        "fig7_heldout_between",
        "§5, Fig. 7",
        "held-out relations fall between the neighbouring trained relations (sometimes not)",
        f"fraction nearest a neighbouring relation ≥ {NEIGHBOURS_LEVEL} and 0.10 above the untrained network's",
        _neighbours,
    ),
    Claim(
        "fig8_slow_action",
        "§4.3, Fig. 8",
        "the slow context at the demonstration's end clusters the actions in PC1–2",
        _SEPARATION_RULE.replace("silhouette", "silhouette in PC1–2", 1),
        partial(_separation, name="fig8_slow_demo_end_action", plane="silhouette_pc12"),
    ),
    Claim(
        "fig8_slow_object",
        "§4.3, Fig. 8",
        "the slow context at the demonstration's end separates the objects in PC3–4 (§5 says it does not)",
        _SEPARATION_RULE.replace("silhouette", "silhouette in PC3–4", 1),
        partial(_separation, name="fig8_slow_demo_end_object", plane="silhouette_pc34"),
    ),
    Claim(
        "fig9_slow_combination",
        "§4.3, Fig. 9",
        "the slow context at the robot's start clusters the (action, object) combinations",
        _SEPARATION_RULE,
        partial(_separation, name="fig9_slow_robot_start_combination"),
    ),
    Claim(
        "fig10_fast_combination",
        "§4.3, Fig. 10",
        "the fast context in the middle of the robot's action distinguishes the combinations",
        _SEPARATION_RULE,
        partial(_separation, name="fig10_fast_robot_step_combination"),
    ),
    Claim(
        "fig10_fast_no_position",
        "§4.3, Fig. 10",
        "the fast context in the middle of the robot's action does not show the relation",
        f"silhouette < {SILHOUETTE_LEVEL} (the separation rule fails)",
        partial(_separation, name="fig10_fast_robot_step_position", against_untrained=False, absent=True),
    ),
    Claim(
        "fig11_same_point",
        "§4.3, Fig. 11",
        "the slow states of every pattern reach the same point at the cycle's end",
        f"spread at the end ≤ {FIG11_RATIO} × spread at the robot's start",
        _fig11,
    ),
)
"""Paper 2's claims that a run measures, in the paper's order."""


def judge(runs: Sequence[Summary]) -> list[ClaimVerdict]:
    """Every claim of :data:`CLAIMS` judged on ``runs``, the summaries of one cell's runs (its
    seeds: the same profile and settings). A profile outside :data:`TESTABLE_PROFILES` makes
    every claim "not testable here"."""
    runs = list(runs)
    if not runs:
        raise ConfigError("judging paper 2's claims needs at least one run")
    profiles = {s.profile for s in runs}
    if len(profiles) > 1:
        raise ConfigError(f"the runs of one cell must share a profile, got {sorted(profiles)}")
    profile = runs[0].profile
    if profile not in TESTABLE_PROFILES:
        return [
            ClaimVerdict(
                c, "not testable here", "–", f"a {profile} run does not keep the paper's cycles and data", len(runs)
            )
            for c in CLAIMS
        ]
    return [ClaimVerdict(c, *c.test(runs), len(runs)) for c in CLAIMS]


def claims_markdown(verdicts: Sequence[ClaimVerdict], *, title: str = "Paper 2's claims") -> str:
    """The verdicts as a Markdown table (claim, where, verdict, measured, why)."""
    n = {v.n_runs for v in verdicts}
    lines = [
        f"### {title}" + (f" ({n.pop()} run(s))" if len(n) == 1 else ""),
        "",
        "| claim | paper | verdict | measured | why |",
        "|---|---|---|---|---|",
    ]
    for v in verdicts:
        mark = {"reproduced": "**reproduced**", "not reproduced": "**not reproduced**"}.get(v.verdict, v.verdict)
        lines.append(f"| {v.claim.paper} | {v.claim.source} | {mark} | {v.measured} | {v.reason} |")
    lines += [
        "",
        "Rules (fixed in advance, `devdraw.viewpoint.learning.claims`): "
        + "; ".join(f"*{c.key}*: {c.rule}" for c in dict.fromkeys(v.claim for v in verdicts))
        + ".",
    ]
    return "\n".join(lines) + "\n"


def verdict_matrix(columns: Mapping[str, Sequence[ClaimVerdict]]) -> str:
    """Several groups' verdicts side by side as a Markdown table: a row per claim (in
    :data:`CLAIMS` order), a column per group (its label and number of runs), each cell the
    verdict alone (the numbers are in each group's :func:`claims_markdown`)."""
    if not columns:
        raise ConfigError("a verdict matrix needs at least one group of runs")
    by_key = {label: {v.claim.key: v for v in verdicts} for label, verdicts in columns.items()}
    heads = []
    for label, verdicts in columns.items():
        n = sorted({v.n_runs for v in verdicts})
        heads.append(f"{label} ({'/'.join(map(str, n))} run{'s' if n != [1] else ''})")
    lines = ["| claim | paper | " + " | ".join(heads) + " |", "|---|---|" + "---|" * len(heads)]
    mark = {"reproduced": "**reproduced**", "not reproduced": "not reproduced", "not testable here": "not testable"}
    for c in CLAIMS:
        cells = [
            mark.get(by_key[label][c.key].verdict, by_key[label][c.key].verdict) if c.key in by_key[label] else "–"
            for label in columns
        ]
        lines.append(f"| {c.paper} | {c.source} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def summary_file(summary: Summary) -> dict[str, Any]:
    """``summary.json``: the run's :class:`~.report.Summary` (plain data) with, after its
    evaluation, ``control_verdicts`` (per condition and measure whether the network beats every
    control, :meth:`~.results.Evaluation.control_verdicts`; empty without controls) and
    ``claims``, paper 2's claims judged on this run alone (:func:`judge`). Reading the file back
    (:meth:`Summary.from_dict`) drops both: they are recomputed from the evaluation."""
    d = summary.to_dict()
    head = {k: d.pop(k) for k in ("profile", "paper", "cae", "evaluation")}
    judged = {
        "control_verdicts": summary.evaluation.control_verdicts(),
        "claims": [v.to_dict() for v in judge([summary])],
    }
    return {**head, **judged, **d}
