"""devdraw.optim.OptimizerSettings: the one optimiser-settings type, checked when built."""

from __future__ import annotations

import json
import math

import pytest
from devdraw.errors import ConfigError
from devdraw.optim import METHODS, OptimizerSettings


def test_defaults_are_paper_2s_adam() -> None:
    s = OptimizerSettings()
    assert (s.method, s.lr, s.lr_u0, s.betas, s.eps, s.clip) == ("adam", 0.01, None, (0.9, 0.99), 1e-8, None)
    assert METHODS == ("adam", "sgd")


def test_initial_state_rate_defaults_to_the_weight_rate() -> None:
    assert OptimizerSettings("sgd", lr=0.3).initial_state_lr == 0.3
    assert OptimizerSettings("sgd", lr=0.3, lr_u0=2.0).initial_state_lr == 2.0
    assert OptimizerSettings(lr=0.3, lr_u0=0.0).initial_state_lr == 0.0


def test_values_are_normalised_to_floats_and_tuples() -> None:
    s = OptimizerSettings(lr=1, lr_u0=2, betas=[0, 0.5], eps=1, clip=3)  # type: ignore[arg-type]
    assert s.betas == (0.0, 0.5) and isinstance(s.betas, tuple)
    assert all(type(v) is float for v in (s.lr, s.lr_u0, s.eps, s.clip))


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"method": "rmsprop"}, "optimizer must be one of adam, sgd, got 'rmsprop'"),
        ({"method": "Adam"}, "optimizer must be one of adam, sgd, got 'Adam'"),
        ({"lr": -0.1}, "lr must be a finite number ≥ 0, got -0.1"),
        ({"lr": math.nan}, "lr must be a finite number ≥ 0, got nan"),
        ({"lr": math.inf}, "lr must be a finite number ≥ 0, got inf"),
        ({"lr_u0": -1.0}, "lr_u0 must be a finite number ≥ 0, got -1.0"),
        ({"betas": (1.0, 0.9)}, r"betas must lie in \[0, 1\), got \(1.0, 0.9\)"),
        ({"betas": (0.9, -0.01)}, r"betas must lie in \[0, 1\), got \(0.9, -0.01\)"),
        ({"betas": (0.9,)}, r"betas must be two numbers, got \(0.9,\)"),
        ({"betas": (0.9, 0.99, 0.999)}, r"betas must be two numbers, got \(0.9, 0.99, 0.999\)"),
        ({"betas": "ab"}, "betas must be two numbers, got 'ab'"),
        ({"eps": 0.0}, "eps must be a finite number > 0, got 0.0"),
        ({"eps": -1e-8}, "eps must be a finite number > 0, got -1e-08"),
        ({"clip": 0.0}, "clip must be a finite number > 0, got 0.0"),
        ({"clip": -1.0}, "clip must be a finite number > 0, got -1.0"),
        ({"clip": math.inf}, "clip must be a finite number > 0, got inf"),
    ],
)
def test_bad_values_are_config_errors(changes: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        OptimizerSettings(**changes)
    with pytest.raises(ConfigError, match=message):
        OptimizerSettings().with_(**changes)


def test_zero_rates_are_allowed_and_settings_are_frozen() -> None:
    s = OptimizerSettings("sgd", lr=0.0, lr_u0=0.0)
    with pytest.raises(AttributeError, match="cannot assign to field 'lr'"):
        s.lr = 1.0  # type: ignore[misc]
    assert s.with_(lr=0.5) == OptimizerSettings("sgd", lr=0.5, lr_u0=0.0) and s.lr == 0.0


def test_dict_round_trip_through_json_and_unknown_keys() -> None:
    s = OptimizerSettings("sgd", lr=0.2, lr_u0=0.4, betas=(0.8, 0.9), eps=1e-6, clip=5.0)
    d = json.loads(json.dumps(s.to_dict()))
    assert OptimizerSettings.from_dict(d) == s
    assert OptimizerSettings.from_dict({}) == OptimizerSettings()
    with pytest.raises(ConfigError, match=r"unknown optimizer settings: \['learning_rate'\]"):
        OptimizerSettings.from_dict({"learning_rate": 0.1})
