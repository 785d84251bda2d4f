"""The ``devdraw`` command's one error handler and its parse-time argument types."""

from __future__ import annotations

import argparse
import re
import sys
import types

import pytest
from devdraw import ConfigError, ShapeError, cli


def _fake_commands(monkeypatch: pytest.MonkeyPatch, error: BaseException | None) -> None:
    """Registers one extra subcommand, ``boom``, that raises ``error`` (or returns 0)."""
    mod = types.ModuleType("devdraw_test_boom")

    def run(args: argparse.Namespace) -> int:
        if error is not None:
            raise error
        return 0

    def register(sub: argparse._SubParsersAction) -> None:
        p = sub.add_parser("boom")
        p.add_argument("--n", type=cli.positive_int, default=1)
        p.set_defaults(func=run)

    mod.register = register
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    monkeypatch.setattr(cli, "COMMAND_MODULES", (*cli.COMMAND_MODULES, mod.__name__))


@pytest.mark.parametrize(
    "error",
    [ConfigError("seeds must be ≥ 1"), ShapeError("x must be (S, T, n)"), FileExistsError(17, "File exists", "runs/x")],
)
def test_a_devdraw_or_file_error_is_one_line_and_exit_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], error: BaseException
) -> None:
    _fake_commands(monkeypatch, error)
    assert cli.main(["boom"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("devdraw boom: error: ")
    assert "Traceback" not in err


def test_debug_shows_the_traceback(monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_commands(monkeypatch, ConfigError("bad"))
    with pytest.raises(ConfigError, match="bad"):
        cli.main(["--debug", "boom"])


def test_other_errors_are_not_swallowed(monkeypatch: pytest.MonkeyPatch) -> None:
    # A bug is not bad input: it must surface with its traceback.
    _fake_commands(monkeypatch, ZeroDivisionError("bug"))
    with pytest.raises(ZeroDivisionError, match="^bug$"):
        cli.main(["boom"])


def test_interrupt_exits_130(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    _fake_commands(monkeypatch, KeyboardInterrupt())
    assert cli.main(["boom"]) == 130
    assert "interrupted" in capsys.readouterr().err


def test_success_returns_0(monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_commands(monkeypatch, None)
    assert cli.main(["boom", "--n", "3"]) == 0


@pytest.mark.parametrize("value", ["0", "-2", "1.5", "x"])
def test_bad_numbers_are_refused_at_parse_time(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], value: str
) -> None:
    _fake_commands(monkeypatch, None)
    with pytest.raises(SystemExit, match="^2$") as e:
        cli.main(["boom", "--n", value])
    assert e.value.code == 2
    assert "expected an integer ≥ 1" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("parse", "good", "bad", "expected"),
    [
        (cli.non_negative_int, ["0", "7"], ["-1", "2.0"], "expected an integer ≥ 0"),
        (cli.positive_float, ["0.5", "3"], ["0", "-1", "nan", "inf"], "expected a number > 0"),
        (cli.fraction, ["0", "0.5", "1"], ["-0.1", "1.01", "nan"], r"expected a number in \[0, 1\]"),
    ],
)
def test_argument_types(parse, good: list[str], bad: list[str], expected: str) -> None:
    for g in good:
        parse(g)
    for b in bad:
        with pytest.raises(argparse.ArgumentTypeError, match=rf"^{expected}, got '{re.escape(b)}'$"):
            parse(b)


def test_every_command_is_registered() -> None:
    sub = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert {"drawing", "world", "dataset", "viewpoint"} <= set(sub.choices)
