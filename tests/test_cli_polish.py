"""Command-line polish: every subcommand describes itself, counts are validated, and a
parameter set changed by --param says so."""

import json

import pytest

from pendctl.cli import main

COMMANDS = ("simulate", "diagnose", "diagnose-many", "gapbench", "analyze", "montecarlo",
            "identify", "predict", "report")  # fmt: skip


@pytest.mark.parametrize("command", COMMANDS)
def test_every_subcommand_help_opens_with_a_description(command, capsys):
    assert main([command, "-h"]) == 0
    out = capsys.readouterr().out
    usage, description = out.split("\n\n")[:2]
    # Sentences of their own, before the options.
    assert "usage" in usage and "options" not in description
    assert description[:1].isupper() and description.rstrip().endswith(".")


def test_cases_must_be_a_positive_count(capsys):
    assert main(["gapbench", "--cases", "0"]) == 2
    assert "--cases: must be >= 1" in capsys.readouterr().err


def test_a_preset_changed_by_param_is_labelled_as_changed(tmp_path):
    out, js = tmp_path / "run.csv", tmp_path / "run.json"
    argv = ["simulate", "--duration", "5", "--param", "CN_alpha=0.35", "--out", str(out),
            "--json", str(js)]  # fmt: skip
    assert main(argv) == 0
    assert json.loads(js.read_text())["preset"] == "cdt311 with CN_alpha=0.35"


def test_diagnose_help_lists_the_effects_of_every_model(capsys):
    from pendctl.diagnosis import PARACHUTE_CANDIDATES, PENDULUM_CANDIDATES

    assert main(["diagnose", "-h"]) == 0
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps the lines
    for model, library in (("parachute", PARACHUTE_CANDIDATES), ("pendulum", PENDULUM_CANDIDATES)):
        assert f"--model {model}: " + ", ".join(library) in text


@pytest.mark.parametrize(
    "model, effects, bad",
    [
        ("parachute", "capsule_drag,no_such_effect", "no_such_effect"),
        ("pendulum", "capsule_drag", "capsule_drag"),  # a parachute effect
        ("parachute", "capsule_drag+coulomb_friction", "coulomb_friction"),  # a pair's member
    ],
)
def test_unknown_effect_names_the_choices_of_the_model(tmp_path, capsys, model, effects, bad):
    from pendctl.diagnosis.api import effect_choices

    out = tmp_path / "gap.json"
    # The flights do not exist: the effects are checked first, before anything is read.
    argv = ["diagnose", str(tmp_path / "a.csv"), "--holdout", str(tmp_path / "b.csv"),
            "--model", model, "--effects", effects, "--json", str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"unknown effect {bad!r} for --model {model}" in err
    assert err.rstrip().endswith("choose from " + ", ".join(effect_choices(model)))
    assert not out.exists()


@pytest.mark.parametrize("command", ("identify", "diagnose", "gapbench", "analyze", "montecarlo"))
def test_long_commands_take_quiet(command, capsys):
    assert main([command, "-h"]) == 0
    assert "--quiet" in capsys.readouterr().out
