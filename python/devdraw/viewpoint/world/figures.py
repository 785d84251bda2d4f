"""Figures of paper 2's world: a contact sheet of what the robot sees.

Rows: the first frame of the demonstration from every positional relation, one row per toy;
then frames spread through one whole cycle, each titled with its step and phase.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from devdraw.io import PathLike, atomic_write
from devdraw.viewpoint.world.physics import CycleConfig, simulate_cycle
from devdraw.viewpoint.world.scene import OBJECTS
from devdraw.viewpoint.world.tasks import (
    HELD_OUT_POSITIONS,
    PHASES,
    TRAINED_POSITIONS,
    parse_action,
    parse_object,
    parse_position,
)

__all__ = ["first_frames", "contact_sheet"]


def first_frames(
    object: str,
    action: str,
    positions: Sequence[float],
    *,
    seed: int = 0,
    config: CycleConfig | None = None,
) -> np.ndarray:
    """The first camera frame of the demonstration at each positional relation, (P, 120, 160, 3) uint8."""
    out = []
    for p in positions:
        cycle = simulate_cycle(object, action, p, seed=seed, config=config, render_images=False)
        out.append(cycle.render(0))
    return np.stack(out)


def contact_sheet(
    path: PathLike,
    *,
    object: str = "chick",
    action: str = "move-up",
    position: float = 150.0,
    positions: Sequence[float] | None = None,
    frames: int = 18,
    seed: int = 0,
    config: CycleConfig | None = None,
) -> Path:
    """Write a contact sheet PNG to ``path`` and return the path.

    Row per toy: the first demonstration frame at each of ``positions`` (default: the trained
    and held-out relations, 120 to 240 degrees, held-out ones marked); then ``frames`` frames
    spread through the cycle of ``object``/``action`` at ``position``.
    """
    object = parse_object(object)
    action = parse_action(action)
    position = parse_position(position)
    rels = (
        sorted(TRAINED_POSITIONS + HELD_OUT_POSITIONS) if positions is None else [parse_position(p) for p in positions]
    )
    cols = max(len(rels), 1)
    cycle = simulate_cycle(object, action, position, seed=seed, config=config, render_images=False)
    steps = np.linspace(0, len(cycle) - 1, int(frames)).round().astype(int)
    cycle_rows = int(np.ceil(len(steps) / cols))
    rows = len(OBJECTS) + cycle_rows
    fig = Figure(figsize=(1.9 * cols, 1.75 * rows), dpi=110)
    FigureCanvasAgg(fig)
    for r, obj in enumerate(OBJECTS):
        imgs = first_frames(obj, action, rels, seed=seed, config=config)
        for c, (img, rel) in enumerate(zip(imgs, rels, strict=True)):
            ax = fig.add_subplot(rows, cols, r * cols + c + 1)
            ax.imshow(img)
            held = "" if rel in TRAINED_POSITIONS else " (held out)"
            ax.set_title(f"{obj} {rel:g}°{held}", fontsize=7)
            ax.axis("off")
    for i, k in enumerate(steps):
        ax = fig.add_subplot(rows, cols, len(OBJECTS) * cols + i + 1)
        ax.imshow(cycle.render(int(k)))
        ax.set_title(f"{position:g}° step {k}: {PHASES[cycle.phases[k]]}", fontsize=6)
        ax.axis("off")
    fig.suptitle(
        f"What the robot sees: first demonstration frames by relation; one {object} {action} cycle at {position:g}°",
        fontsize=9,
    )
    fig.tight_layout()
    return atomic_write(path, lambda f: fig.savefig(f, format="png"), binary=True)
