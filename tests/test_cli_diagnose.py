"""``pendctl diagnose`` and ``pendctl gapbench``: JSON contract (docs/cli.md), the prior
options, and bad input (exit 2, one line, nothing written)."""

import pytest

from pendctl.cli import main
from pendctl.flightdata import write_flight
from pendctl.gapbench.bench import BenchCase, population_prior, run_gapbench
from pendctl.gapbench.cases import VEHICLE_SPREAD, make_case
from pendctl.params import preset

from .strictjson import strict_load


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("diagnose")
    case = make_case("capsule_drag", 0.8, seed=11, duration_s=120.0, holdout_duration_s=120.0)
    paths = {"train": d / "train.csv", "holdout": d / "holdout.csv", "dir": d}
    write_flight(case.train, paths["train"])
    write_flight(case.holdout, paths["holdout"])
    write_flight(case.holdout.resample(0.2), d / "slow.csv")
    return paths


def _run(files, *extra):
    return main(["diagnose", str(files["train"]), "--holdout", str(files["holdout"]), *extra])


@pytest.mark.slow
def test_diagnose_json_contract_with_a_prior(files):
    out = files["dir"] / "gap.json"
    code = _run(files, "--effects", "capsule_drag,sensor_bias", "--prior", "cdt311",
                "--prior-sd-pct", "10", "--json", str(out))  # fmt: skip
    assert code == 0
    d = strict_load(out)
    assert {"baseline", "localisation", "ranking", "verdict"} <= set(d)
    assert d["verdict"]["effect"] == "capsule_drag"
    # The baseline's aerodynamic parameters against the prior, in prior sd.
    z = d["baseline"]["prior_z"]
    cn = d["baseline"]["parameters"]["CN_alpha"]
    mean = preset("cdt311").CN_alpha
    assert z["CN_alpha"] == pytest.approx((cn - mean) / (0.1 * mean), rel=1e-9)
    for r in d["ranking"]:
        assert {"effect", "delta_bic", "delta_chi2_prior", "shrink_holdout_pct"} <= set(r)


@pytest.mark.slow
def test_diagnose_prior_from_a_database_file(files):
    # A database TOML (cdt311 with C_N_alpha 20 % higher): the prior is centred on it.
    db = files["dir"] / "database.toml"
    db.write_text(
        'preset = "cdt311"\n[params]\nCN_alpha = %r\n' % (1.2 * preset("cdt311").CN_alpha)
    )
    out = files["dir"] / "gap_db.json"
    assert _run(files, "--effects", "capsule_drag", "--prior", str(db), "--json", str(out)) == 0
    d = strict_load(out)
    cn = d["baseline"]["parameters"]["CN_alpha"]
    mean = 1.2 * preset("cdt311").CN_alpha
    assert d["baseline"]["prior_z"]["CN_alpha"] == pytest.approx((cn - mean) / (0.1 * mean))


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--prior-sd-pct", "10"], "--prior-sd-pct needs --prior"),
        (["--prior", "no_such_preset"], "no_such_preset"),
        (["--prior", "missing.toml"], "missing.toml"),
        (["--prior", "cdt311", "--prior-sd-pct", "-3"], "--prior-sd-pct"),
        (["--prior", "cdt311", "--model", "pendulum"], "parachute model only"),
        (["--effects", "no_such_effect"], "no_such_effect"),
        (["--sensor-noise", "theta_rad"], "--sensor-noise: expected CHANNEL=STD"),
        (["--sensor-noise", "theta_rad=-0.1"], "with a positive STD, got 'theta_rad=-0.1'"),
        (["--sensor-noise", "no_such=0.1", "--effects", "capsule_drag"], "no fitted channel"),
    ],
)
def test_diagnose_bad_options_exit_2_and_write_nothing(files, capsys, extra, message):
    out = files["dir"] / "bad.json"
    assert _run(files, *extra, "--json", str(out)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert message in err[-1]
    assert not out.exists()


def test_diagnose_different_sampling_exits_2(files, capsys):
    out = files["dir"] / "bad.json"
    code = main(["diagnose", str(files["train"]), "--holdout", str(files["dir"] / "slow.csv"),
                 "--json", str(out)])  # fmt: skip
    assert code == 2
    assert "different sampling" in capsys.readouterr().err.strip().splitlines()[-1]
    assert not out.exists()


def test_population_prior_is_the_vehicle_spread():
    # make_case draws each factor uniformly in 1 +/- VEHICLE_SPREAD: sd = spread / sqrt(3).
    prior = population_prior()
    for name, (mean, sd) in prior.items():
        assert mean == getattr(preset("cdt311"), name)
        assert sd / abs(mean) == pytest.approx(VEHICLE_SPREAD / 3**0.5, rel=1e-12)


@pytest.mark.slow
def test_gapbench_scores_and_reports_the_prior(tmp_path, monkeypatch):
    cases = [BenchCase("capsule_drag", 0.8, 11), BenchCase(None, 0.0, 12)]
    res = run_gapbench(cases=cases, duration_s=120.0, effects=["capsule_drag", "sensor_bias"])
    s = res.scores()
    assert s["n_cases"] == 2
    assert s["top1_in_library"] == 1.0 and s["false_alarm_rate"] == 0.0
    text = res.markdown()
    assert "prior: aerodynamic database CA0" in text
    assert "| capsule_drag | 0.80 | capsule_drag |" in text
    alone = run_gapbench(cases=cases[:1], duration_s=120.0, prior=None, effects=["capsule_drag"],
                         sensor_noise=True)  # fmt: skip
    assert "prior: none (the flights alone)" in alone.markdown()
    assert "sensor noise figures: each case's, told to the diagnosis" in alone.markdown()
    assert alone.rows[0]["verdict"] == "capsule_drag" and alone.noise_figures
    # The gapbench CLI's JSON of this result, parsed strictly (no NaN/Infinity tokens).
    import pendctl.gapbench.bench as bench

    monkeypatch.setattr(bench, "run_gapbench", lambda **_: res)
    out = tmp_path / "bench.json"
    assert main(["gapbench", "--cases", "2", "--json", str(out)]) == 0
    data = strict_load(out)
    assert data["scores"]["n_cases"] == 2 and len(data["cases"]) == 2
    assert data["noise_figures"] is False
