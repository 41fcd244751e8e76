"""`pendctl analyze` in-process: the JSON file, the stderr summary, and bad input (exit 2)."""

import pytest

from pendctl.cli import main

from .strictjson import strict_load

CLI_KEYS = {
    "describing_function": {"amplitude_rad", "omega_rad_s", "period_s", "stable", "analytic"},
    "limit_cycle": {"rotational", "full"},
    "lyapunov": {
        "paper_claim_holds",
        "vdot_negative_semidefinite",
        "counterexample",
        "trapping_level",
        "periodic_orbit_certified",
    },  # fmt: skip
    "harmonics": {"fundamental_hz", "second_hz", "third_hz"},
    "coefficients": {"b", "k1", "k2", "a1", "a2", "a3"},
}


@pytest.mark.slow
def test_analyze_writes_the_cli_json_and_a_summary(tmp_path, capsys):
    out = tmp_path / "an.json"
    assert (
        main(["analyze", "--preset", "cdt311", "--param", "CN_alpha=0.3", "--json", str(out)]) == 0
    )
    d = strict_load(out)
    for block, keys in CLI_KEYS.items():
        assert keys <= set(d[block]), block
    assert set(d["describing_function"]["analytic"]) >= {"amplitude_rad", "omega_rad_s"}
    for model in ("rotational", "full"):
        assert {"amplitude_rad", "period_s", "floquet_multipliers"} <= set(d["limit_cycle"][model])
    assert {e["name"] for e in d["equilibria"]} == {"origin", "glide+", "glide-"}
    for e in d["equilibria"]:
        assert {"name", "model", "theta_rad", "alpha_rad", "eigenvalues", "stable"} <= set(e)
    assert d["parameters"]["CN_alpha"] == 0.3 and d["eq11_sign"] is False
    err = capsys.readouterr().err
    assert "describing function..." in err  # progress
    a_full = d["limit_cycle"]["full"]["amplitude_rad"]
    assert f"limit cycle (full): A = {a_full:.4f} rad" in err  # summary
    assert "Lyapunov: paper's claim holds: False" in err


@pytest.mark.slow
def test_eq11_sign_flag_reaches_the_analysis(tmp_path, capsys):
    out = tmp_path / "printed.json"
    assert main(["analyze", "--eq11-sign", "--json", str(out)]) == 0
    d = strict_load(out)
    assert d["eq11_sign"] is True
    assert d["limit_cycle"]["rotational"]["amplitude_rad"] is None
    assert d["limit_cycle"]["rotational"]["floquet_multipliers"] == []
    assert d["coefficients"]["b"] > 0
    assert "no sustained oscillation" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--preset", "nope"], "unknown preset 'nope'"),
        (["--param", "alpha_o"], "expected KEY=VALUE"),
        (["--param", "CN_alpha=abc"], "CN_alpha: expected a number"),
        (["--param", "wingspan=3"], "unknown parameter 'wingspan'"),
        (["--param", "alpha_o=-1"], "alpha_o"),
        (["--params-file", "missing.toml"], "missing.toml"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, capsys, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "bad.json"
    assert main(["analyze", *argv, "--json", str(out)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pendctl")
    assert fragment in lines[0]
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left either


def test_help_lists_the_options(capsys):
    assert main(["analyze", "--help"]) == 0
    text = capsys.readouterr().out
    for option in ("--preset", "--param", "--params-file", "--eq11-sign", "--json"):
        assert option in text
