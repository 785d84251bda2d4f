"""The start-of-run estimate of paper 2's remaining stages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw.viewpoint.learning import STAGES
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.estimate import StageEstimate, estimate_remaining, format_estimate
from devdraw.viewpoint.learning.settings import MTRNNSettings
from devdraw.viewpoint.learning.training import new_mtrnn


def test_finished_stages_are_not_estimated(tmp_path: Path) -> None:
    assert estimate_remaining(ViewpointConfig.quick(), tmp_path, dict.fromkeys(STAGES, True)) == []
    assert "done" in format_estimate([])


def test_the_mtrnn_estimate_scales_with_the_updates_left(tmp_path: Path) -> None:
    c = ViewpointConfig.quick(n_sequences=4, mtrnn=MTRNNSettings(n_updates=400))
    done = dict.fromkeys(STAGES, True) | {"mtrnn": False}
    (e,) = estimate_remaining(c, tmp_path, done)
    assert e.stage == "mtrnn" and e.seconds > 0 and "× 400 updates" in e.basis
    # A checkpoint that has taken 300 of the 400 updates leaves a quarter of the work.
    net = new_mtrnn(4, c.mtrnn, seed=0, n_threads=c.n_threads)
    net.fit(np.zeros((4, 30, 20)), n_updates=300, progress=False)
    net.save(tmp_path / "mtrnn.npz")
    (rest,) = estimate_remaining(c, tmp_path, done)
    # Step times are noisy on a shared machine; the work left is what must be exact.
    assert "× 100 updates" in rest.basis
    # The shuffled-demonstration control trains as long, from its own checkpoint.
    real, shuffled = estimate_remaining(c, tmp_path, done | {"mtrnn_shuffled": False})
    assert (real.stage, shuffled.stage) == ("mtrnn", "mtrnn_shuffled")
    assert "× 100 updates" in real.basis and "× 400 updates" in shuffled.basis


def test_format_adds_up_the_stages() -> None:
    text = format_estimate([StageEstimate("cae", 3000.0, "a"), StageEstimate("mtrnn", 4200.0, "b")])
    first, *rows = text.splitlines()
    assert "2:00:00" in first
    assert rows[0].split()[:2] == ["cae", "50:00"] and rows[1].split()[:2] == ["mtrnn", "1:10:00"]


@pytest.mark.slow
@pytest.mark.parametrize("stage", ["dataset", "cae"])
def test_each_expensive_stage_has_an_estimate(tmp_path: Path, stage: str) -> None:
    pytest.importorskip("pymunk" if stage == "dataset" else "torch")
    c = ViewpointConfig.quick()
    done = dict.fromkeys(STAGES, True) | {stage: False}
    (e,) = estimate_remaining(c, tmp_path, done)
    assert e.stage == stage and e.seconds > 0
