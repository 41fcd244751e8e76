"""Strict JSON from every subcommand with ``--json``: no NaN or Infinity token anywhere.

simulate, identify, predict and montecarlo are run here on small inputs; analyze,
diagnose and gapbench, whose smallest runs take seconds, are parsed strictly where
their CLI tests already run them (listed in ``ELSEWHERE`` and checked below).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from pendctl.cli import _build_parser, main
from pendctl.flightdata import write_flight
from pendctl.synthetic import synthetic_flight

from .strictjson import strict_load, strict_loads

HERE = Path(__file__).resolve().parent
#: Subcommands whose JSON is parsed strictly in another test module.
ELSEWHERE = {
    "analyze": "test_cli_analyze.py",
    "diagnose": "test_cli_diagnose.py",
    "diagnose-many": "test_diagnosis_many.py",
    "gapbench": "test_cli_diagnose.py",
}


def _json_subcommands() -> set[str]:
    parser = _build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {
        name
        for name, p in sub.choices.items()
        if any("--json" in a.option_strings for a in p._actions)
    }


def test_strict_parser_refuses_the_non_standard_tokens():
    for token in ("NaN", "Infinity", "-Infinity"):
        with pytest.raises(ValueError, match="non-standard JSON token"):
            strict_loads(f'{{"a": [1.0, {token}]}}')
    assert strict_loads('{"a": null, "b": 1e308}') == {"a": None, "b": 1e308}


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """The --json file of each subcommand run here (small, fast inputs)."""
    d = tmp_path_factory.mktemp("strict_json")
    flight = d / "f.csv"
    write_flight(synthetic_flight("cdt311", duration_s=60.0), flight)
    runs = {
        # 5 s: fewer than two swing periods, so amplitude and period are undefined.
        "simulate": ["simulate", "--duration", "5", "--dt", "0.5", "--out", str(d / "s.csv")],
        "identify": ["identify", str(flight), "--max-iterations", "2", "--allow-partial"],
        "predict": ["predict", str(flight), "--estimates", str(d / "identify.json"),
                    "--no-initial-state"],
        "montecarlo": ["montecarlo", "--runs", "3", "--engine", "sequential", "--chunk-size",
                       "3", "--out-dir", str(d / "mc")],
    }  # fmt: skip
    for name, argv in runs.items():
        assert main([*argv, "--json", str(d / f"{name}.json")]) == 0, name
    return {name: d / f"{name}.json" for name in runs}


@pytest.mark.slow
@pytest.mark.parametrize("command", ["simulate", "identify", "predict", "montecarlo"])
def test_json_output_is_strict(outputs, command):
    data = strict_load(outputs[command])
    assert isinstance(data, dict) and data


@pytest.mark.slow
def test_undefined_numbers_are_null(outputs):
    data = strict_load(outputs["simulate"])
    assert data["amplitude_rad"] is None and data["period_s"] is None


def test_every_json_subcommand_is_covered():
    covered = {"simulate", "identify", "predict", "montecarlo"} | set(ELSEWHERE)
    assert _json_subcommands() == covered
    for command, module in ELSEWHERE.items():
        text = (HERE / module).read_text()
        assert "strict_load" in text and f'"{command}"' in text, (command, module)


@pytest.mark.slow
def test_allow_partial_exits_0_and_the_json_keeps_the_status(outputs):
    # identify ran with --max-iterations 2 --allow-partial and exited 0 (fixture).
    data = strict_load(outputs["identify"])
    assert data["status"] == "not_converged" and data["converged"] is False
    assert data["optimizer_converged"] is False and data["warnings"]
