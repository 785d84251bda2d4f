"""The one override path: a nested mapping merged into a configuration dataclass, from a single
run's --config file and --set assignments, a sweep spec and an ablation alike."""

from __future__ import annotations

import dataclasses
import json

import pytest
from devdraw import ConfigError
from devdraw.cli import build_parser
from devdraw.drawing.ablation import ABLATIONS, apply_overrides
from devdraw.drawing.config import DrawingConfig
from devdraw.overrides import from_assignments, merge, nested, read_file


def test_merge_nests_converts_and_names_the_valid_settings() -> None:
    base = DrawingConfig()
    cfg = merge(base, {"recognition": {"hold_start": 5, "optimizer": {"lr": 0.02}}, "motor": {"noise_sd": 0.0}})
    assert cfg.recognition.hold_start == 5 and cfg.recognition.optimizer.lr == 0.02
    assert cfg.recognition.n_iterations == base.recognition.n_iterations  # the rest of the table kept
    assert cfg.motor["noise_sd"] == 0.0 and set(cfg.motor) == set(base.motor) | {"noise_sd"}
    with pytest.raises(ConfigError, match=r"unknown setting recognition\.hold; recognition has .*hold_start"):
        merge(base, {"recognition": {"hold": 1}})
    with pytest.raises(ConfigError, match="hold_start"):  # checked where the configuration checks itself
        merge(base, {"recognition": {"hold_start": -3}}).validate()


def test_none_is_expressible_and_lists_become_tuples() -> None:
    pytest.importorskip("pymunk", reason="needs the viewpoint extra")
    from devdraw.viewpoint.learning.config import ViewpointConfig

    cfg = merge(ViewpointConfig.quick(), {"mtrnn": {"optimizer": {"clip": "none"}}, "heldout_positions": [135, 165]})
    assert cfg.mtrnn.optimizer.clip is None and cfg.heldout_positions == (135.0, 165.0)


def test_assignments_and_files_parse_to_the_same_nested_table(tmp_path) -> None:
    got = from_assignments(
        ["recognition.hold_start=5", "recognition.initial_guess=mean", "rounds=2", "mtrnn.optimizer.clip=none"]
    )
    assert got == {
        "recognition": {"hold_start": 5, "initial_guess": "mean"},
        "rounds": 2,
        "mtrnn": {"optimizer": {"clip": "none"}},
    }
    toml = tmp_path / "c.toml"
    toml.write_text('rounds = 2\n"recognition.initial_guess" = "mean"\n[recognition]\nhold_start = 5\n')
    assert read_file(toml) == {"rounds": 2, "recognition": {"hold_start": 5, "initial_guess": "mean"}}
    js = tmp_path / "c.json"
    js.write_text(json.dumps({"rounds": 2}))
    assert read_file(js) == {"rounds": 2}
    assert nested({"a.b": 1, "a.c": 2}) == {"a": {"b": 1, "c": 2}}
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        from_assignments(["rounds"])
    with pytest.raises(ConfigError, match="not valid TOML"):
        (tmp_path / "bad.toml").write_text("rounds = = 2")
        read_file(tmp_path / "bad.toml")
    with pytest.raises(ConfigError, match="cannot read"):
        read_file(tmp_path / "missing.toml")


def test_a_drawing_run_takes_any_setting_from_the_command_line(tmp_path) -> None:
    from devdraw.drawing.commands import _config

    (tmp_path / "c.toml").write_text("[recognition]\nhold_start = 4\ncommand_lead = 0\n")
    args = build_parser().parse_args(
        ["drawing", "--quick", "--config", str(tmp_path / "c.toml"), "--set", "recognition.hold_start=6"]
    )
    cfg = _config(args)
    assert cfg.recognition.hold_start == 6 and cfg.recognition.command_lead == 0  # --set after the file
    with pytest.raises(ConfigError, match="unknown setting"):
        _config(build_parser().parse_args(["drawing", "--quick", "--set", "recognitio.hold_start=6"]))


def test_ablations_go_through_the_same_merge() -> None:
    base = DrawingConfig()
    for name, ov in ABLATIONS.items():
        assert apply_overrides(base, ov) == merge(base, ov), name


def test_a_new_setting_reaches_every_override_path(tmp_path) -> None:
    """``babbling.turning_bias`` was added to :class:`BabblingConfig` and nowhere else: it is
    settable by ``--set``, by a ``--config`` file, by a sweep spec's base, grid and variants, and
    by an ablation, and each path gives the same configuration."""
    from devdraw.drawing.commands import _config
    from devdraw.sweep import parse_spec
    from devdraw.sweep.experiments import experiment

    want = DrawingConfig.quick(babbling=dataclasses.replace(DrawingConfig.quick().babbling, turning_bias=0.5))
    by_set = _config(build_parser().parse_args(["drawing", "--quick", "--set", "babbling.turning_bias=0.5"]))
    (tmp_path / "c.toml").write_text("[babbling]\nturning_bias = 0.5\n")
    by_file = _config(build_parser().parse_args(["drawing", "--quick", "--config", str(tmp_path / "c.toml")]))
    by_ablation = apply_overrides(DrawingConfig.quick(), {"babbling": {"turning_bias": 0.5}})
    assert by_set == by_file == by_ablation == want

    def configs(**tables: object) -> list[DrawingConfig]:
        spec = parse_spec({"experiment": "drawing", "profile": "quick", "seeds": 1, **tables})
        return [experiment("drawing").config(spec, r) for r in spec.runs()]

    for by_base in configs(base={"babbling": {"turning_bias": 0.5}}):  # one run per arm
        assert dataclasses.replace(by_base, seed=want.seed, arm=want.arm) == want
    swept = configs(
        grid={"babbling.turning_bias": [0.0, 0.5]},
        variants=[{"name": "paper"}, {"name": "mirror", "overrides": {"babbling": {"turning_bias": -1.0}}}],
    )
    assert sorted({c.babbling.turning_bias for c in swept}) == [-1.0, 0.0, 0.5]
    with pytest.raises(ConfigError, match=r"turning_bias must lie in \[-1, 1\], got 2"):
        _config(build_parser().parse_args(["drawing", "--quick", "--set", "babbling.turning_bias=2"]))
