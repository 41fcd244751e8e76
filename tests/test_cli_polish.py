"""Command-line polish: every subcommand describes itself, counts are validated, and a
parameter set changed by --param says so."""

import json

import pytest

from pendctl.cli import main

COMMANDS = ("simulate", "diagnose", "gapbench", "analyze", "montecarlo", "identify", "predict",
            "report")  # fmt: skip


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
