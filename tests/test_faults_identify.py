"""Identification never claims more than it knows: status, warnings and exit status.

Each case is a fault a user meets: a parameter the data carry no information about, a
pair the data cannot separate, swapped column names, an atmosphere or a mass far
outside any parachute (docs/cli.md, ``identify``).
"""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from pendctl.cli import main
from pendctl.flightdata import read_flight, write_flight
from pendctl.identification.output_error import OutputErrorEstimator
from pendctl.identification.status import fit_status, identifiability, residual_checks
from pendctl.synthetic import synthetic_flight

T = np.linspace(0.0, 20.0, 401)


def _data(seed=3, sd=0.02):
    rng = np.random.default_rng(seed)
    return (1.3 * np.exp(-0.4 * T) * np.cos(2.0 * T) + sd * rng.standard_normal(T.size))[:, None]


def test_parameter_without_information_is_not_identifiable():
    # y depends on a and k only; "c" is carried along and has no effect on the outputs.
    def model(p):
        a, k, _c = p
        return (a * np.exp(-k * T) * np.cos(2.0 * T))[:, None]

    fit = OutputErrorEstimator(model, [1.0, 0.3, 5.0], names=["a", "k", "c"]).fit(_data())
    assert fit.converged  # the optimiser's own criteria hold ...
    assert fit.status == "not_identifiable"  # ... but the estimate of c means nothing
    assert set(fit.not_identifiable) == {"c"}
    assert "do not depend on it" in fit.not_identifiable["c"]
    assert fit.parameters[2] == 5.0 and fit.stderr[2] == 0.0  # start value, "zero" error
    assert fit.to_dict()["status"] == "not_identifiable"
    # a and k are still determined: within 4 s.e. of the truth (1.3, 0.4).
    assert abs(fit.parameters[0] - 1.3) < 4 * fit.stderr[0]
    assert abs(fit.parameters[1] - 0.4) < 4 * fit.stderr[1]


def test_inseparable_pair_is_named():
    # Only the product a * b is seen by the data.
    def model(p):
        a, b, k = p
        return (a * b * np.exp(-k * T) * np.cos(2.0 * T))[:, None]

    fit = OutputErrorEstimator(model, [1.0, 1.0, 0.3], names=["a", "b", "k"]).fit(_data())
    assert fit.status == "not_identifiable"
    assert set(fit.not_identifiable) == {"a", "b"}
    assert "not separable from b" in fit.not_identifiable["a"]


def test_identifiability_is_unit_free():
    # The same well-posed information in other units (p1 in 1e-6 of its unit): full rank.
    M = np.array([[4.0, 1.0], [1.0, 2.0]])
    scale = np.diag([1.0, 1e6])
    assert identifiability(scale @ M @ scale, [1.0, 1e-6], ("p0", "p1"), rcond=1e-12) == {}
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    assert set(identifiability(singular, [1.0, 1.0], ("p0", "p1"), rcond=1e-12)) == {"p0", "p1"}


def test_status_order():
    assert fit_status(optimizer_converged=False, not_identifiable={"c": "x"}, at_bound=["a"]) == (
        "not_identifiable"
    )
    assert fit_status(optimizer_converged=False, not_identifiable={}, at_bound=["a"]) == "at_bound"
    assert fit_status(optimizer_converged=False, not_identifiable={}, at_bound=[]) == (
        "not_converged"
    )


def test_residual_checks_accept_coloured_noise_and_flag_a_wrong_channel():
    rng = np.random.default_rng(7)
    n = 3000
    # AR(1) noise with lag-1 correlation 0.95: coloured like a real sensor, not an error.
    e = np.zeros(n)
    for i in range(1, n):
        e[i] = 0.95 * e[i - 1] + rng.standard_normal()
    e *= 0.3 / e.std()
    signal = np.sin(np.linspace(0.0, 60.0, n))
    good = residual_checks((signal + e)[:, None], e[:, None], ["x"])[0]
    assert good["passed"] and good["lag1_autocorrelation"] > 0.9 and good["rms_ratio"] < 1.0
    # The model predicts a 30 ft/s descent in a channel that holds a 1 ft/s swing:
    # rms(residual) / rms(data) = sqrt(30^2 + 1/2) / sqrt(1/2) for a whole-period sine.
    wrong = residual_checks(signal[:, None], (signal - 30.0)[:, None], ["x"])[0]
    assert not wrong["passed"]
    assert wrong["rms_ratio"] == pytest.approx(np.sqrt(900.5 / 0.5), rel=0.01)


@pytest.fixture(scope="module")
def flight_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("faults_identify")
    write_flight(synthetic_flight("cdt311", duration_s=60.0), d / "good.csv")
    return d


def _swap_header(src, dst, a, b):
    lines = src.read_text().splitlines()
    header = lines[0].split(",")
    i, j = header.index(a), header.index(b)
    header[i], header[j] = header[j], header[i]
    dst.write_text("\n".join([",".join(header), *lines[1:]]) + "\n")


def test_swapped_velocity_columns_are_refused_by_the_reader(flight_dir, tmp_path, capsys):
    # The first defence: the mean of the "descent" column is the lateral swing's speed.
    bad = tmp_path / "swapped.csv"
    _swap_header(flight_dir / "good.csv", bad, "v_down_air_fps", "v_lat_air_fps")
    out = tmp_path / "est.json"
    assert main(["identify", str(bad), "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "swapped?" in err and "v_down_air_fps" in err
    assert not out.exists()


@pytest.mark.slow
def test_a_fit_the_reader_cannot_refuse_is_not_reported_as_success(flight_dir, tmp_path, capsys):
    # The second defence: m/s under v_lat_air_fps alone reads as a plausible smaller swing
    # (docs/flight-data.md), but no parameter set fits it; the fit's residual check says so.
    good = read_flight(flight_dir / "good.csv")
    bad = tmp_path / "vlat_mps.csv"
    write_flight(dataclasses.replace(good, v_lat_air_fps=good.v_lat_air_fps * 0.3048), bad)
    out = tmp_path / "est.json"
    # Few iterations keep the test short; the residual check does not need convergence.
    assert main(["identify", str(bad), "--max-iterations", "6", "--json", str(out)]) == 3
    data = json.loads(out.read_text())
    assert data["converged"] is False and data["status"] != "converged"
    assert data["warnings"] and data["plausibility"]["passed"] is False
    failed = {c["check"] for c in data["plausibility"]["checks"] if not c["passed"]}
    assert "residual_v_lat_air_fps" in failed
    err = capsys.readouterr().err
    warning = [line for line in err.splitlines() if line.startswith("pendctl identify: warning")]
    assert len(warning) == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["--param", "rho_slug_ft3=1e-308"], r"parameter rho_slug_ft3: 1e-308 slug/ft\^3 is "),
        (["--param", "CA0=1e308"], "parameter CA0: 1e[+]308 is outside"),
    ],
)
def test_identify_refuses_extreme_parameters_before_fitting(flight_dir, tmp_path, capsys, argv,
                                                             expected):  # fmt: skip
    out = tmp_path / "est.json"
    assert main(["identify", str(flight_dir / "good.csv"), *argv, "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert re.search(expected, err)
    assert "accepted range" in err and not out.exists()


def test_identify_refuses_a_sidecar_mass_of_1e300(flight_dir, tmp_path, capsys):
    csv = tmp_path / "heavy.csv"
    csv.write_text((flight_dir / "good.csv").read_text())
    (tmp_path / "heavy.toml").write_text("[params]\nm_C_slug = 1e300\n")
    out = tmp_path / "est.json"
    assert main(["identify", str(csv), "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "heavy" in err and "m_C_slug" in err and "accepted range" in err
    assert len(err.splitlines()) == 1 and not out.exists()
