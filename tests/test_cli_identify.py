"""``pendctl identify`` and ``pendctl predict``: JSON contract (docs/cli.md) and bad input.

Flights are the synthetic stand-ins written with :func:`pendctl.write_flight`; the CLI
runs in-process through :func:`pendctl.cli.main`.
"""

import json
import math

import pytest

from pendctl.cli import main
from pendctl.flightdata import FlightData, write_flight
from pendctl.params import AERO_NAMES, preset
from pendctl.synthetic import synthetic_flight

FIT_KEYS = {
    "theta_rad": {"rms", "amplitude_error_pct", "frequency_error_pct"},
    "v_down_air_fps": {"rms"},
    "v_lat_air_fps": {"rms"},
}


def _is_number(x):
    return isinstance(x, float | int) and not isinstance(x, bool) and math.isfinite(x)


def _check_fit_block(fit):
    assert set(FIT_KEYS) <= set(fit)
    for channel, keys in FIT_KEYS.items():
        assert keys <= set(fit[channel])
        assert all(_is_number(fit[channel][k]) for k in keys)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("flights")
    train = synthetic_flight("cdt311", duration_s=150.0)
    holdout = synthetic_flight("cdt312", duration_s=150.0)
    paths = {"train": d / "cdt311.csv", "holdout": d / "cdt312.csv", "dir": d}
    write_flight(train, paths["train"])
    write_flight(holdout, paths["holdout"])
    return paths


@pytest.fixture(scope="module")
def identified(files):
    out = files["dir"] / "est.json"
    assert main(["identify", str(files["train"]), "--json", str(out)]) == 0
    return json.loads(out.read_text())


def test_identify_json_contract(identified):
    assert set(identified["parameters"]) == set(AERO_NAMES)
    for block in identified["parameters"].values():
        assert {"estimate", "stderr", "stderr_colored"} <= set(block)
        assert all(_is_number(block[k]) for k in ("estimate", "stderr", "stderr_colored"))
        assert 0 < block["stderr"] < block["stderr_colored"]
    assert identified["converged"] is True
    assert isinstance(identified["iterations"], int) and identified["iterations"] >= 1
    assert _is_number(identified["cost"])
    _check_fit_block(identified["fit"])
    # The stand-in's truth is the preset: every estimate within 4 colored s.e.
    truth = preset("cdt311")
    for k, block in identified["parameters"].items():
        assert abs(block["estimate"] - getattr(truth, k)) < 4 * block["stderr_colored"], k


def test_identify_prints_report(files, tmp_path, capsys):
    out = tmp_path / "est.json"
    assert main(["identify", str(files["train"]), "--json", str(out)]) == 0
    err = capsys.readouterr().err
    assert "[[Parameters]]" in err and "CN_alphadot" in err and "amplitude error" in err


def test_identify_window_and_fixed_initial_state(files, tmp_path):
    out = tmp_path / "est.json"
    argv = ["identify", str(files["train"]), "--t-start", "20", "--t-end", "140"]
    assert main([*argv, "--no-initial-state", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["window_s"] == [20.0, 140.0]
    assert data["n_samples"] == 1201
    assert data["converged"] is True
    assert set(data["parameters"]) == set(AERO_NAMES)


def test_identify_not_converged_exits_3(files, tmp_path, capsys):
    out = tmp_path / "est.json"
    argv = ["identify", str(files["train"]), "--max-iterations", "1", "--json", str(out)]
    assert main(argv) == 3
    data = json.loads(out.read_text())
    assert data["converged"] is False and data["status"] == "not_converged"
    assert "iteration limit" in data["message"]
    assert "warning: status not_converged: the fit did not converge" in capsys.readouterr().err
    # --allow-partial (exit 0 on the same status): tests/test_strict_json.py


@pytest.mark.slow
def test_identify_north_east_winds_need_and_use_the_azimuth(files, identified, tmp_path, capsys):
    f = synthetic_flight("cdt311", duration_s=150.0)
    ne = FlightData(
        time_s=f.time_s,
        theta_rad=f.theta_rad,
        v_down_air_fps=f.v_down_air_fps,
        v_lat_air_fps=f.v_lat_air_fps,
        extras={
            "wind_north_fps": f.extras["wind_north_fps"],
            "wind_east_fps": f.extras["wind_east_fps"],
        },
        params=f.params,
    )
    path = tmp_path / "ne.csv"
    write_flight(ne, path)
    out = tmp_path / "est.json"
    assert main(["identify", str(path), "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "plane azimuth" in err and "\n" not in err
    assert not out.exists()
    assert main(["identify", str(path), "--plane-azimuth", "100", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    for k in AERO_NAMES:
        # Resolving the interpolated N/E winds equals interpolating the resolved wind.
        expected = identified["parameters"][k]["estimate"]
        assert data["parameters"][k]["estimate"] == pytest.approx(expected, rel=1e-6)


@pytest.mark.slow
def test_predict_fit_block(files, identified, tmp_path, capsys):
    out = tmp_path / "pred.json"
    argv = ["predict", str(files["holdout"]), "--estimates", str(files["dir"] / "est.json")]
    assert main([*argv, "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    _check_fit_block(data["fit"])
    # Same truth behind both stand-ins: the prediction is as good as the training fit.
    assert abs(data["fit"]["theta_rad"]["amplitude_error_pct"]) < 3.0
    assert abs(data["fit"]["theta_rad"]["frequency_error_pct"]) < 0.2
    assert data["parameters"]["CN_alpha"] == identified["parameters"]["CN_alpha"]["estimate"]
    assert "frequency error" in capsys.readouterr().err


# ------------------------------------------------------------------------ bad input
def _good_lines(files):
    return files["train"].read_text().splitlines()


def _write(path, lines):
    path.write_text("\n".join(lines) + "\n")
    return path


def _drop_column(lines, name):
    j = lines[0].split(",").index(name)
    return [",".join(c for i, c in enumerate(line.split(",")) if i != j) for line in lines]


def _set_cell(lines, row, name, value):
    j = lines[0].split(",").index(name)
    cells = lines[row].split(",")
    cells[j] = value
    return [*lines[:row], ",".join(cells), *lines[row + 1 :]]


def _swap_times(lines, row):
    a, b = lines[row].split(","), lines[row + 1].split(",")
    a[0], b[0] = b[0], a[0]
    return [*lines[:row], ",".join(a), ",".join(b), *lines[row + 2 :]]


BAD_FLIGHTS = {
    "missing_column": (lambda ls: _drop_column(ls, "v_lat_air_fps"), "v_lat_air_fps"),
    "nan_cell": (lambda ls: _set_cell(ls, 40, "theta_rad", "nan"), "line 41"),
    "time_not_increasing": (lambda ls: _swap_times(ls, 100), "time not increasing"),
    "too_short": (lambda ls: ls[:301], "oscillation periods"),  # 30 s: 2.2 periods
}


@pytest.mark.parametrize("case", sorted(BAD_FLIGHTS))
@pytest.mark.parametrize("command", ["identify", "predict"])
def test_bad_flight_exits_2_with_one_line(files, identified, tmp_path, capsys, case, command):
    edit, expected = BAD_FLIGHTS[case]
    path = _write(tmp_path / f"{case}.csv", edit(_good_lines(files)))
    out = tmp_path / "out.json"
    argv = [command, str(path), "--json", str(out)]
    if command == "predict":
        argv += ["--estimates", str(files["dir"] / "est.json")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err, err
    assert err.startswith("pendctl: error:") and str(path) in err and expected in err
    assert not out.exists()


def test_missing_estimates_file(files, tmp_path, capsys):
    out = tmp_path / "pred.json"
    missing = tmp_path / "nowhere.json"
    argv = ["predict", str(files["holdout"]), "--estimates", str(missing), "--json", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and str(missing) in err and "not found" in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda d: d["parameters"].pop("CN_alphadot"), "key 'parameters.CN_alphadot'"),
        (lambda d: d["parameters"]["alpha_o"].pop("estimate"), "'parameters.alpha_o.estimate'"),
        (lambda d: d["parameters"]["CA0"].update(estimate=None), "parameter CA0"),
    ],
)
def test_bad_estimates_json(files, identified, tmp_path, capsys, edit, expected):
    data = json.loads(json.dumps(identified))
    edit(data)
    est = tmp_path / "est.json"
    est.write_text(json.dumps(data))
    out = tmp_path / "pred.json"
    argv = ["predict", str(files["holdout"]), "--estimates", str(est), "--json", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and str(est) in err and expected in err, err
    assert not out.exists()


def test_estimates_not_json(files, tmp_path, capsys):
    est = tmp_path / "est.json"
    est.write_text("{not json")
    out = tmp_path / "pred.json"
    argv = ["predict", str(files["holdout"]), "--estimates", str(est), "--json", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and str(est) in err and "not valid JSON" in err
    assert not out.exists()
