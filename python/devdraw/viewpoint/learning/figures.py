"""Figures of paper 2's learning (Figs. 4–11), drawn from a run folder's files.

Each figure carries its number (a silhouette score or a probe accuracy from ``evaluation.json``)
in its title, so a picture is never shown without the measure beside it. :func:`write_all` writes
every figure of a run; the other functions draw one figure from arrays and return a matplotlib
``Figure`` (Agg canvas, no display needed). :func:`figure_arrays` is what the evaluation stores
for them (``states.npz``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from devdraw.analysis import PCA
from devdraw.io import PathLike, atomic_write, read_json
from devdraw.mtrnn import MTRNNOutput
from devdraw.viewpoint.learning.analysis import context_snapshots, trajectory_marks
from devdraw.viewpoint.learning.evaluation import EvaluationCycles, mean_initial_state
from devdraw.viewpoint.learning.models import SequenceNetwork, load_network
from devdraw.viewpoint.learning.results import (
    CONDITIONS,
    CAEMetrics,
    Dispersion,
    Evaluation,
    Imitation,
    Separation,
    StateMeasures,
)
from devdraw.viewpoint.world.robot import JOINT_NAMES
from devdraw.viewpoint.world.tasks import HELD_OUT_POSITIONS, TRAINED_POSITIONS

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "figure_arrays",
    "save",
    "reconstruction_figure",
    "feature_figure",
    "prediction_figure",
    "fast_positions_figure",
    "slow_demo_end_figure",
    "combination_figure",
    "trajectory_figure",
    "learning_curves_figure",
    "imitation_figure",
    "write_all",
]

_POSITION_COLOURS = {
    120.0: "#d62728",
    150.0: "#ff7f0e",
    180.0: "#2ca02c",
    210.0: "#1f77b4",
    240.0: "#9467bd",
    135.0: "#e377c2",
    165.0: "#bcbd22",
    195.0: "#17becf",
    225.0: "#8c564b",
}
_COMBO_COLOURS = {
    "move-side/chick": "#d62728",
    "move-side/watering-can": "#ff7f0e",
    "move-up/chick": "#1f77b4",
    "move-up/watering-can": "#2ca02c",
}


def figure_arrays(
    net: SequenceNetwork,
    out: MTRNNOutput,
    cycles: EvaluationCycles,
    phase_steps: Sequence[int],
    *,
    closed_loop: float,
    fig11_position: float,
    fig11_indices: list[int],
    per_sequence: Mapping[str, np.ndarray],
) -> dict[str, np.ndarray]:
    """What the figures draw (``states.npz``), from the imitation forward pass ``out`` of ``net``
    over ``cycles``: the context snapshots, the cycles' labels, Fig. 6's cycle (the untrained
    [move-side, chick] at 150°, first recording: recorded, generated, and predicted one step at a
    time from the mean initial state), Fig. 11's slow trajectories, every generated and recorded
    frame, and the per-sequence prediction errors of each split (``pred_<split>``)."""
    frames, labels = cycles.frames, cycles.labels
    generated = np.asarray(out.outputs, dtype=np.float64)
    fig6 = [
        i
        for i, lab in enumerate(labels)
        if lab["dataset"] == "main"
        and lab["object"] == "chick"
        and lab["action"] == "move-side"
        and lab["position"] == 150.0
    ]
    i6 = fig6[0] if fig6 else 0
    one_step = net.forward(
        frames[i6 : i6 + 1],
        closed_loop=closed_loop,
        u0_fast=mean_initial_state(net, 1)[0],
        u0_slow=mean_initial_state(net, 1)[1],
    )
    marks = trajectory_marks(phase_steps)
    slow = np.asarray(out.slow, dtype=np.float64)
    return {
        **context_snapshots(out, phase_steps),
        "position": cycles.position,
        "action": cycles.action.astype(str),
        "object": cycles.object.astype(str),
        "on_trained_relations": cycles.on_trained,
        "trained_combination": np.array([c == "trained_combination" for c in cycles.conditions]),
        "fig11_indices": np.array(fig11_indices, dtype=np.int64),
        "fig11_position": np.array(fig11_position),
        "fig11_slow": slow[fig11_indices],
        "fig11_marks": np.array([marks[k] for k in ("demonstration_start", "robot_start", "pass_back_start")]),
        "fig6_index": np.array(i6),
        "fig6_truth": frames[i6],
        "fig6_generated": generated[i6],
        "fig6_one_step": np.asarray(one_step.outputs[0], dtype=np.float64),
        "generated": generated.astype(np.float32),
        "frames": frames.astype(np.float32),
        **{f"pred_{name}": e for name, e in per_sequence.items()},
    }


def _figure(w: float, h: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: PathLike) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically; returns the path."""
    return atomic_write(path, lambda f: fig.savefig(f, format="png"), binary=True)


def _img(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    return a if a.dtype == np.uint8 else np.clip((a + 1.0) / 2.0, 0.0, 1.0)


def _finite(v: float | None) -> bool:
    return v is not None and math.isfinite(v)


def _sep_text(s: Separation | None, what: str) -> str:
    if s is None or not _finite(s.silhouette):
        return f"{what}: –"
    probe = f"{100 * s.probe_accuracy:.0f}%" if _finite(s.probe_accuracy) else "–"
    chance = f"{100 * s.chance:.0f}%" if _finite(s.chance) else "–"
    return f"{what}: silhouette {s.silhouette:.2f}, probe {probe} (chance {chance})"


def reconstruction_figure(examples: Mapping[str, np.ndarray], metrics: CAEMetrics) -> Figure:
    """Fig. 4: originals above reconstructions, for a trained and an untrained recording."""
    groups = [g for g in ("trained", "untrained") if f"{g}_original" in examples]
    n = max(len(examples[f"{g}_original"]) for g in groups)
    fig = _figure(1.6 * n, 1.45 * 2 * len(groups) + 0.5)
    for gi, g in enumerate(groups):
        orig, rec, steps = examples[f"{g}_original"], examples[f"{g}_reconstruction"], examples[f"{g}_steps"]
        for j in range(len(orig)):
            for r, (im, kind) in enumerate(((orig[j], "input"), (rec[j], "reconstruction"))):
                ax = fig.add_subplot(2 * len(groups), n, (2 * gi + r) * n + j + 1)
                ax.imshow(_img(im))
                ax.set_title(f"{g} {kind}, step {steps[j]}" if j == 0 else f"step {steps[j]}", fontsize=6)
                ax.axis("off")
    nan = float("nan")
    tr = metrics.groups.get("trained")
    un = metrics.groups.get("untrained_recording") or metrics.groups.get("heldout_relation")
    tr_mean, tr_worst = (tr.mean, tr.worst_cycle) if tr else (nan, nan)
    un_mean, un_worst = (un.mean, un.worst_cycle) if un else (nan, nan)
    fig.suptitle(
        f"Fig. 4 — CAE reconstructions. MSE trained {tr_mean:.4f} (worst cycle {tr_worst:.4f}), "
        f"untrained {un_mean:.4f} (worst {un_worst:.4f}); paper 0.0141 / 0.0150",
        fontsize=7,
    )
    fig.tight_layout()
    return fig


def feature_figure(
    frames: np.ndarray,
    position: np.ndarray,
    objects: Sequence[str],
    on_trained: np.ndarray,
    robot_start: int,
    phase_steps: Sequence[int],
    states: StateMeasures,
) -> Figure:
    """Fig. 5: PCA of the visual features (A) at the start of the demonstrations, coloured by
    relation, (B) at the start of the robot's actions, coloured by object; (C) one cycle's features."""
    fig = _figure(12, 3.6)
    f0 = frames[on_trained, 0, 10:]
    ax = fig.add_subplot(1, 3, 1)
    pca = PCA(2).fit(f0)
    z = pca.transform(f0)
    for p in TRAINED_POSITIONS:
        sel = position[on_trained] == p
        ax.scatter(z[sel, 0], z[sel, 1], s=14, c=_POSITION_COLOURS[p], label=f"{p:g}°")
    ax.set_xlabel(f"PC1 ({100 * pca.explained_variance_ratio_[0]:.0f}%)")
    ax.set_ylabel(f"PC2 ({100 * pca.explained_variance_ratio_[1]:.0f}%)")
    ax.legend(fontsize=6)
    ax.set_title("(A) " + _sep_text(states.fig5_features_demo_start_position, "relation"), fontsize=7)
    ax = fig.add_subplot(1, 3, 2)
    f1 = frames[:, robot_start, 10:]
    pca = PCA(2).fit(f1)
    z = pca.transform(f1)
    obj = np.asarray(objects)
    for o, col in (("chick", "#e6b800"), ("watering-can", "#3366cc")):
        sel = obj == o
        ax.scatter(z[sel, 0], z[sel, 1], s=14, c=col, label=o)
    ax.set_xlabel(f"PC1 ({100 * pca.explained_variance_ratio_[0]:.0f}%)")
    ax.set_ylabel(f"PC2 ({100 * pca.explained_variance_ratio_[1]:.0f}%)")
    ax.legend(fontsize=6)
    ax.set_title("(B) " + _sep_text(states.fig5_features_robot_start_object, "object"), fontsize=7)
    ax = fig.add_subplot(1, 3, 3)
    ax.plot(frames[0, :, 10:], lw=0.8)
    _phase_lines(ax, phase_steps)
    ax.set_xlabel("step")
    ax.set_ylabel("feature")
    ax.set_title("(C) the 10 visual features through one cycle", fontsize=7)
    fig.suptitle("Fig. 5 — visual features extracted by the CAE", fontsize=8)
    fig.tight_layout()
    return fig


def _phase_lines(ax: Axes, phase_steps: Sequence[int]) -> None:
    t = 0
    for p in list(phase_steps)[:-1]:
        t += int(p)
        ax.axvline(t, color="k", lw=0.5, ls=":")


def prediction_figure(
    truth: np.ndarray,
    generated: np.ndarray,
    one_step: np.ndarray,
    phase_steps: Sequence[int],
    observe_steps: int,
    title: str,
) -> Figure:
    """Fig. 6: the recorded frames of one cycle against the network's closed-loop generation (after
    ``observe_steps``) and its one-step predictions: arm joints and visual features."""
    fig = _figure(12, 6.5)
    panels = [
        (range(0, 2), "head joints"),
        (range(2, 6), "left arm joints"),
        (range(6, 10), "right arm joints"),
        (range(10, truth.shape[1]), "visual features"),
    ]
    for k, (cols, name) in enumerate(panels):
        ax = fig.add_subplot(2, 2, k + 1)
        for j, c in enumerate(cols):
            col = f"C{j % 10}"
            ax.plot(truth[:, c], color=col, lw=1.6, alpha=0.35)
            ax.plot(np.arange(observe_steps, len(truth)), generated[observe_steps:, c], color=col, lw=0.9)
            ax.plot(one_step[:, c], color=col, lw=0.6, ls="--")
        ax.axvspan(observe_steps, len(truth), color="0.92", zorder=0)
        _phase_lines(ax, phase_steps)
        ax.set_title(name + (f" ({', '.join(JOINT_NAMES[c] for c in cols)})" if c < 10 else ""), fontsize=6)
        ax.set_ylim(-1.05, 1.05)
        ax.set_xlabel("step")
    fig.suptitle(
        title
        + (
            "\nthick pale: recorded; thin: generated closed loop (shaded); "
            "dashed: predicted from the recorded inputs (mixed as in training)"
        ),
        fontsize=8,
    )
    fig.tight_layout()
    return fig


def fast_positions_figure(fast: np.ndarray, position: np.ndarray, trained: np.ndarray, states: StateMeasures) -> Figure:
    """Fig. 7: PCA (3-D) of the fast context when the demonstrations end, coloured by relation;
    filled: trained combinations, hollow: untrained, crosses: held-out relations."""
    fig = _figure(6.5, 5.5)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    pca = PCA(3).fit(fast)
    z = pca.transform(fast)
    for p in sorted(set(position.tolist())):
        col = _POSITION_COLOURS.get(p, "k")
        sel = position == p
        if p in HELD_OUT_POSITIONS:
            ax.scatter(z[sel, 0], z[sel, 1], z[sel, 2], marker="x", c=col, s=22, label=f"{p:g}° (held out)")
            continue
        a, b = sel & trained, sel & ~trained
        ax.scatter(z[a, 0], z[a, 1], z[a, 2], c=col, s=18, label=f"{p:g}°")
        ax.scatter(z[b, 0], z[b, 1], z[b, 2], facecolors="none", edgecolors=col, s=18)
    r = pca.explained_variance_ratio_
    ax.set_xlabel(f"PC1 ({100 * r[0]:.0f}%)", fontsize=7)
    ax.set_ylabel(f"PC2 ({100 * r[1]:.0f}%)", fontsize=7)
    ax.set_zlabel(f"PC3 ({100 * r[2]:.0f}%)", fontsize=7)
    ax.legend(fontsize=5, loc="upper left")
    hn = states.fig7_heldout_between_neighbours
    extra = f"; held-out nearest a neighbouring relation {100 * hn:.0f}%" if _finite(hn) else ""
    ax.set_title(
        "Fig. 7 — fast context at the end of the demonstration\n"
        + _sep_text(states.fig7_fast_demo_end_position, "relation")
        + extra,
        fontsize=7,
    )
    return fig


def slow_demo_end_figure(
    slow: np.ndarray, actions: Sequence[str], objects: Sequence[str], trained: np.ndarray, states: StateMeasures
) -> Figure:
    """Fig. 8: slow context when the demonstrations end — PC1/PC2 by action, PC3/PC4 by object."""
    fig = _figure(6, 8)
    k = min(4, slow.shape[1], slow.shape[0])
    pca = PCA(k).fit(slow)
    z = pca.transform(slow)
    r = pca.explained_variance_ratio_
    act, obj = np.asarray(actions), np.asarray(objects)
    for row, (labels, names, a, b, key) in enumerate(
        (
            (act, ("move-side", "move-up"), 0, 1, "fig8_slow_demo_end_action"),
            (obj, ("chick", "watering-can"), min(2, k - 1), min(3, k - 1), "fig8_slow_demo_end_object"),
        )
    ):
        ax = fig.add_subplot(2, 1, row + 1)
        for n, col in zip(names, ("#d62728", "#1f77b4"), strict=True):
            sel = labels == n
            ax.scatter(z[sel & trained, a], z[sel & trained, b], c=col, s=14, label=n)
            ax.scatter(z[sel & ~trained, a], z[sel & ~trained, b], facecolors="none", edgecolors=col, s=14)
        ax.set_xlabel(f"PC{a + 1} ({100 * r[a]:.0f}%)")
        ax.set_ylabel(f"PC{b + 1} ({100 * r[b]:.0f}%)")
        ax.legend(fontsize=6)
        ax.set_title(_sep_text(states.separation(key), "action" if row == 0 else "object"), fontsize=7)
    fig.suptitle("Fig. 8 — slow context at the end of the demonstration (filled: trained combinations)", fontsize=8)
    fig.tight_layout()
    return fig


def combination_figure(
    states_x: np.ndarray,
    actions: Sequence[str],
    objects: Sequence[str],
    trained: np.ndarray,
    title: str,
    note: str,
    position: np.ndarray | None = None,
    note_position: str = "",
) -> Figure:
    """Figs. 9 and 10: PCA of context states coloured by (action, object); with ``position`` a
    second panel colours the same points by relation."""
    panels = 2 if position is not None else 1
    fig = _figure(5.8 * panels, 4.8)
    pca = PCA(2).fit(states_x)
    z = pca.transform(states_x)
    r = pca.explained_variance_ratio_
    combo = np.array([f"{a}/{o}" for a, o in zip(actions, objects, strict=True)])
    ax = fig.add_subplot(1, panels, 1)
    for cname, col in _COMBO_COLOURS.items():
        sel = combo == cname
        ax.scatter(z[sel & trained, 0], z[sel & trained, 1], c=col, s=14, label=cname)
        ax.scatter(z[sel & ~trained, 0], z[sel & ~trained, 1], facecolors="none", edgecolors=col, s=14)
    ax.set_xlabel(f"PC1 ({100 * r[0]:.0f}%)")
    ax.set_ylabel(f"PC2 ({100 * r[1]:.0f}%)")
    ax.legend(fontsize=6)
    ax.set_title(note, fontsize=7)
    if position is not None:
        ax = fig.add_subplot(1, panels, 2)
        for p in sorted(set(position.tolist())):
            sel = position == p
            ax.scatter(
                z[sel, 0],
                z[sel, 1],
                c=_POSITION_COLOURS.get(p, "k"),
                s=12,
                marker="x" if p in HELD_OUT_POSITIONS else "o",
                label=f"{p:g}°",
            )
        ax.set_xlabel(f"PC1 ({100 * r[0]:.0f}%)")
        ax.set_ylabel(f"PC2 ({100 * r[1]:.0f}%)")
        ax.legend(fontsize=5)
        ax.set_title(note_position, fontsize=7)
    fig.suptitle(title + " (filled: trained combinations, hollow: untrained)", fontsize=8)
    fig.tight_layout()
    return fig


def trajectory_figure(
    slow: np.ndarray, names: Sequence[str], marks: Sequence[int], dispersion: Dispersion, position: float = 120.0
) -> Figure:
    """Fig. 11: slow-context trajectories through one cycle (PCA fitted on them), ○ start of the
    demonstration, △ start of the robot's action, □ start of the passing back."""
    fig = _figure(6.5, 5.5)
    ax = fig.add_subplot(1, 1, 1)
    m, t, n = slow.shape
    pca = PCA(2).fit(slow.reshape(-1, n))
    for i in range(m):
        z = pca.transform(slow[i])
        col = _COMBO_COLOURS.get(names[i], f"C{i}")
        ax.plot(z[:, 0], z[:, 1], color=col, lw=1.0, label=names[i])
        for k, mk in zip(marks, ("o", "^", "s"), strict=True):
            ax.scatter(z[k, 0], z[k, 1], marker=mk, s=50, facecolors="none", edgecolors=col, linewidths=1.4)
    r = pca.explained_variance_ratio_
    ax.set_xlabel(f"PC1 ({100 * r[0]:.0f}%)")
    ax.set_ylabel(f"PC2 ({100 * r[1]:.0f}%)")
    ax.legend(fontsize=6)
    rat = dispersion.end_over_robot_start
    ax.set_title(
        f"Fig. 11 — slow context through a cycle at {position:g}° (○ demo start, △ robot start, □ pass back)\n"
        f"spread across combinations: robot start {dispersion.robot_start:.3f}, "
        f"pass back {dispersion.pass_back_start:.3f}, end {dispersion.cycle_end:.3f}"
        + (f" (end / robot start {rat:.2f})" if _finite(rat) else ""),
        fontsize=7,
    )
    return fig


def learning_curves_figure(cae_mse: np.ndarray, cae_penalty: np.ndarray, mtrnn_loss: np.ndarray) -> Figure:
    """CAE reconstruction loss and slow penalty per update; MTRNN loss per update (log scale)."""
    fig = _figure(11, 3.8)
    ax = fig.add_subplot(1, 2, 1)
    ax.semilogy(cae_mse, lw=0.7, label="reconstruction MSE (eq. 1-2)")
    if len(cae_penalty) and np.any(cae_penalty > 0):
        ax.semilogy(cae_penalty, lw=0.7, label="slow penalty (eq. 3)")
    ax.set_xlabel("update")
    ax.legend(fontsize=7)
    ax.set_title("CAE training", fontsize=8)
    ax = fig.add_subplot(1, 2, 2)
    ax.semilogy(mtrnn_loss, lw=0.7)
    ax.set_xlabel("update")
    ax.set_ylabel("loss (eq. 5-6)")
    ax.set_title("MTRNN training", fontsize=8)
    fig.tight_layout()
    return fig


def imitation_figure(imitation: Imitation) -> Figure:
    """Accuracy of the generated imitations per condition: action, object, both (nearest designed
    trajectory) and whether the toy moved as demonstrated when the joints were executed."""
    fig = _figure(8, 4)
    ax = fig.add_subplot(1, 1, 1)
    conds = [c for c in CONDITIONS if c in imitation.conditions]
    kinds = [
        ("action_accuracy", "action"),
        ("object_accuracy", "object"),
        ("both_accuracy", "both"),
        ("world_success", "toy moved as shown"),
    ]
    w = 0.8 / len(kinds)
    for j, (key, name) in enumerate(kinds):
        vals = [getattr(imitation.conditions[c], key) for c in conds]
        ax.bar(np.arange(len(conds)) + (j - 1.5) * w, vals, w, label=name)
    ax.axhline(0.5, color="k", lw=0.6, ls="--")
    ax.axhline(0.25, color="k", lw=0.6, ls=":")
    ax.set_xticks(np.arange(len(conds)))
    ax.set_xticklabels([f"{c.replace('_', ' ')}\n(n={imitation.conditions[c].n})" for c in conds], fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("fraction correct")
    ax.legend(fontsize=6, ncol=4, loc="upper center")
    ax.set_title("Imitation of demonstrations (chance: 50% action or object, dashed; 25% both, dotted)", fontsize=8)
    fig.tight_layout()
    return fig


def write_all(run: PathLike, folder: PathLike, *, phase_steps: Sequence[int], model: str = "mtrnn") -> list[Path]:
    """Every figure of the run folder ``run`` (whose network is a ``model``,
    :data:`~.models.MODELS`) into ``folder``; returns the paths. A model without internal states
    (the nearest-neighbour recaller) has no Figs. 7–11."""
    from devdraw.viewpoint.learning.cae import CAE  # the checkpoint is a torch file: read its histories through the CAE

    run, folder = Path(run), Path(folder)
    cae_metrics = CAEMetrics.from_dict(read_json(run / "cae.json"))
    ev = Evaluation.from_dict(read_json(run / "evaluation.json"))
    st = ev.states
    with np.load(run / "cae_examples.npz") as f:
        examples = {k: f[k] for k in f.files}
    with np.load(run / "states.npz") as f:
        s = {k: f[k] for k in f.files}
    cae = CAE.load(run / "cae.pt")
    net = load_network(model, run / "mtrnn.npz")
    ps = [int(p) for p in phase_steps]
    robot_start = ps[0] + ps[1]
    trained = s["trained_combination"]
    on = s["on_trained_relations"]
    paths = [
        save(reconstruction_figure(examples, cae_metrics), folder / "fig4_cae_reconstructions.png"),
        save(
            feature_figure(s["frames"], s["position"], s["object"], on, robot_start, ps, st),
            folder / "fig5_visual_features.png",
        ),
        save(
            prediction_figure(
                s["fig6_truth"],
                s["fig6_generated"],
                s["fig6_one_step"],
                ps,
                ev.imitation.observe_steps,
                "Fig. 6 — untrained [move-side, chick] observed from 150°",
            ),
            folder / "fig6_prediction.png",
        ),
    ]
    if s["fast_demo_end"].shape[1] > 0:
        paths += _state_figures(s, st, ps, trained, folder)
    paths += [
        save(
            learning_curves_figure(cae.mse_history_, cae.penalty_history_, net.history_), folder / "learning_curves.png"
        ),
        save(imitation_figure(ev.imitation), folder / "imitation_accuracy.png"),
    ]
    return paths


def _state_figures(
    s: Mapping[str, Any], st: StateMeasures, ps: Sequence[int], trained: np.ndarray, folder: Path
) -> list[Path]:
    """Figs. 7–11 of ``write_all``: the network's states (``states.npz``'s arrays ``s``)."""
    fig11_names = [f"{s['action'][i]}/{s['object'][i]}" for i in s["fig11_indices"]]
    return [
        save(fast_positions_figure(s["fast_demo_end"], s["position"], trained, st), folder / "fig7_fast_demo_end.png"),
        save(
            slow_demo_end_figure(s["slow_demo_end"], s["action"], s["object"], trained, st),
            folder / "fig8_slow_demo_end.png",
        ),
        save(
            combination_figure(
                s["slow_robot_start"],
                s["action"],
                s["object"],
                trained,
                "Fig. 9 — slow context when the robot starts its action",
                _sep_text(st.fig9_slow_robot_start_combination, "action × object"),
            ),
            folder / "fig9_slow_robot_start.png",
        ),
        save(
            combination_figure(
                s["fast_robot_step"],
                s["action"],
                s["object"],
                trained,
                f"Fig. 10 — fast context at robot step {ps[2] // 2} of {ps[2]}",
                _sep_text(st.fig10_fast_robot_step_combination, "action × object"),
                position=s["position"],
                note_position=_sep_text(st.fig10_fast_robot_step_position, "relation (trained ones)"),
            ),
            folder / "fig10_fast_robot_step.png",
        ),
        save(
            trajectory_figure(
                s["fig11_slow"],
                fig11_names,
                [int(m) for m in s["fig11_marks"]],
                st.fig11_dispersion,
                float(s["fig11_position"]),
            ),
            folder / "fig11_slow_trajectories.png",
        ),
    ]
