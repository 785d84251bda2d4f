"""The recordings of Table 2's combinations by their role for the MTRNN: training, validation (for
choosing settings), test (the imitation test's new recordings); the sequences and the imitation
conditions that follow from them."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("pymunk", reason="needs the viewpoint extra: pip install 'devdraw[viewpoint]'")
from devdraw.errors import ConfigError
from devdraw.viewpoint.learning import evaluation as E
from devdraw.viewpoint.learning.config import ViewpointConfig
from devdraw.viewpoint.learning.report import CONDITION_LABELS
from devdraw.viewpoint.learning.results import CONDITIONS, Imitation
from devdraw.viewpoint.learning.sequences import build_sequences, is_trained
from devdraw.viewpoint.learning.training import mtrnn_split

# One trained and one untrained combination at 120 degrees (Table 2 trains one object per action and relation).
TRAINED = next((o, a) for o in ("chick", "watering-can") for a in ("move-up", "move-side") if is_trained(o, a, 120.0))
UNTRAINED = next(
    (o, a) for o in ("chick", "watering-can") for a in ("move-up", "move-side") if not is_trained(o, a, 120.0)
)


def _labels(n_recordings: int) -> list[dict]:
    return [
        {"object": o, "action": a, "position": 120.0, "recording": r}
        for (o, a) in (TRAINED, UNTRAINED)
        for r in range(n_recordings)
    ]


def _roles(n_recordings: int, policy: str = "split") -> dict[str, list[int]]:
    return mtrnn_split(SimpleNamespace(labels=_labels(n_recordings)), policy=policy)  # type: ignore[arg-type]


def test_five_recordings_train_on_three_validate_on_one_and_test_on_the_last():
    roles = _roles(5)  # indices 0-4: the trained combination's recordings 0-4; 5-9: the untrained one's
    assert roles == {"train": [0, 1, 2], "validation": [3], "test": [4], "untrained": [5, 6, 7, 8, 9]}


@pytest.mark.parametrize(
    ("n", "policy", "want"),
    [
        (2, "split", {"train": [0], "validation": [], "test": [1], "untrained": [2, 3]}),
        (1, "split", {"train": [0], "validation": [], "test": [0], "untrained": [1]}),  # nothing can be kept back
        (5, "all", {"train": [0, 1, 2, 3, 4], "validation": [], "test": [0, 1, 2, 3, 4], "untrained": [5, 6, 7, 8, 9]}),
    ],
)
def test_fewer_recordings_and_the_old_policy(n, policy, want):
    assert _roles(n, policy) == want


def test_an_unknown_policy_is_refused():
    with pytest.raises(ConfigError, match="mtrnn_recordings"):
        _roles(5, "some")
    with pytest.raises(ConfigError, match="mtrnn_recordings"):
        ViewpointConfig.quick(mtrnn_recordings="most")


def test_sequences_draw_only_the_given_instances():
    labels = _labels(5)
    frames = np.arange(len(labels), dtype=np.float32)[:, None, None] * np.ones(
        (1, 6, 3), np.float32
    )  # cycle i holds value i
    roles = _roles(5)
    for name, split, allowed in (
        ("train", "trained", roles["train"]),
        ("test", "trained", roles["test"]),
        ("mixed", "mixed", roles["test"] + roles["untrained"]),
    ):
        s = build_sequences(
            frames, labels, n_sequences=40, tasks_per_sequence=3, hold=(0, 0), split=split, seed=1, instances=allowed
        )
        assert set(np.unique(s.cycles)) <= set(allowed), name
        assert set(np.unique(s.x[:, :, 0])) <= {float(i) for i in allowed}, name  # the frames are those cycles'
    everything = build_sequences(
        frames, labels, n_sequences=40, tasks_per_sequence=3, hold=(0, 0), split="trained", seed=1
    )
    assert set(np.unique(everything.cycles)) == set(range(5))  # without instances: every trained recording
    for bad in ([], [99], [-1]):
        with pytest.raises(ConfigError, match="instances"):
            build_sequences(frames, labels, n_sequences=2, split="trained", instances=bad)


def test_conditions_name_what_the_mtrnn_made_of_each_recording():
    labels = [dict(lab, dataset="main") for lab in _labels(5)] + [
        {**_labels(1)[0], "position": 165.0, "dataset": "heldout"}
    ]
    got = E.conditions_of(labels, _roles(5))
    assert got == ["seen_recording"] * 3 + ["validation", "trained_combination"] + ["untrained_combination"] * 5 + [
        "heldout_relation"
    ]
    assert E.conditions_of(labels) == ["trained_combination"] * 5 + ["untrained_combination"] * 5 + [
        "heldout_relation"
    ]  # before the split
    assert set(got) <= set(CONDITIONS) and set(CONDITIONS) <= set(CONDITION_LABELS)


def test_old_files_say_every_recording_trained():
    assert ViewpointConfig.quick().mtrnn_recordings == "split"
    old = ViewpointConfig.quick().to_dict()
    del old["mtrnn_recordings"]
    assert ViewpointConfig.from_dict(old).mtrnn_recordings == "all"
    im = Imitation(
        keys=[TRAINED],
        observe_steps=5,
        chance={"action": 0.5},
        designed_separation={},
        conditions={},
        world_grip="true_plan",
        recordings="split",
    )
    assert Imitation.from_dict(im.to_dict()) == im
    d = im.to_dict()
    del d["recordings"]
    assert Imitation.from_dict(d).recordings == "all"
    with pytest.raises(ConfigError, match="recordings"):
        Imitation(
            keys=[],
            observe_steps=1,
            chance={},
            designed_separation={},
            conditions={},
            world_grip="true_plan",
            recordings="x",
        )


@pytest.mark.slow
def test_a_run_with_three_recordings_keeps_the_validation_and_test_recordings_out_of_training(tmp_path):
    pytest.importorskip("torch")
    import csv

    from devdraw.mtrnn import MTRNNConfig
    from devdraw.viewpoint.learning.experiment import ViewpointExperiment
    from devdraw.viewpoint.learning.report import format_table
    from devdraw.viewpoint.learning.settings import CAESettings, MTRNNSettings
    from devdraw.viewpoint.world.physics import CycleConfig

    cfg = ViewpointConfig(
        profile="custom",
        seed=5,
        cycle=CycleConfig(phase_steps=(8, 4, 8, 4), demonstrator=None, pixel_noise=0.0),
        recordings=3,
        positions=(120.0, 150.0),
        heldout_recordings=1,
        heldout_positions=(165.0,),
        cae=CAESettings(n_updates=4, batch_size=8, window=4, checkpoint_every=2),
        mtrnn=MTRNNSettings(network=MTRNNConfig.seq2seq(20, 20, 4, tau_slow=16.0), n_updates=60, checkpoint_every=30),
        n_sequences=6,
        n_test_sequences=3,
        hold=(2, 4),
        feature_stride=3,
        visual_stride=1,
        workers=1,
    )
    exp = ViewpointExperiment(cfg, tmp_path / "run", progress=False, log=None)
    summary = exp.run()
    main, _ = exp.dataset()
    roles = mtrnn_split(main)
    assert roles["validation"] and roles["test"] and not set(roles["train"]) & set(roles["validation"] + roles["test"])
    seqs = exp.sequences()
    assert set(np.unique(seqs["train"].cycles)) <= set(roles["train"])
    assert set(np.unique(seqs["validation"].cycles)) <= set(roles["validation"])
    assert set(np.unique(seqs["test_trained"].cycles)) <= set(roles["test"])
    assert set(np.unique(seqs["test_untrained"].cycles)) <= set(roles["test"] + roles["untrained"])
    with open(tmp_path / "run" / "imitation.csv") as f:
        rows = list(csv.DictReader(f))
    by = {}
    for row in rows:
        if row["dataset"] == "main":
            by.setdefault(row["condition"], set()).add(int(row["recording"]))
    assert by["trained_combination"] == {2} and by["validation"] == {1} and by["seen_recording"] == {0}
    im = summary.evaluation.imitation
    assert im.recordings == "split" and {"validation", "seen_recording", "trained_combination"} <= set(im.conditions)
    table = format_table(summary)
    assert (
        "trained combination (new recordings)" in table and "validation recordings (for settings; not a claim)" in table
    )
    assert "validation" in summary.evaluation.prediction  # the validation sequences' prediction error


def test_the_quick_profile_scales_the_slow_time_constant_with_its_cycle():
    quick, full = ViewpointConfig.quick(), ViewpointConfig.full()
    ratio = sum(quick.cycle.phase_steps) / sum(full.cycle.phase_steps)
    assert quick.mtrnn.network.tau_slow == pytest.approx(full.mtrnn.network.tau_slow * ratio) == 16.0
    # the slow context relaxes as far in the quick pass-back as in the paper's
    back_q, back_f = quick.cycle.phase_steps[3], full.cycle.phase_steps[3]
    assert 1 - (1 - 1 / quick.mtrnn.network.tau_slow) ** back_q == pytest.approx(
        1 - (1 - 1 / full.mtrnn.network.tau_slow) ** back_f, abs=0.02
    )
    assert quick.mtrnn.network.tau_fast == full.mtrnn.network.tau_fast
