"""Identification with the out-of-plane channels: the spatial model of a flight."""

from __future__ import annotations

import numpy as np
import pytest

from pendctl.cli import main
from pendctl.flightdata import write_flight
from pendctl.identification.flight_model import FlightModel
from pendctl.identification.parachute import flight_model_class, identify
from pendctl.identification.spatial_flight_model import SpatialFlightModel
from pendctl.params import AERO_NAMES, preset
from pendctl.synthetic import synthetic_flight

#: A precessing swing: released 15 deg in the plane and 5 deg across it, in the built-in
#: winds (gusts and crosswind); the swing plane turns as the motion develops into coning.
PRECESSING = dict(duration_s=100.0, model="spatial", phi0_deg=5.0)


def test_model_choice_follows_the_channels():
    planar = synthetic_flight("cdt311", duration_s=60.0)
    tilted = planar._with_columns({**planar.columns, "phi_rad": 0.0 * planar.time_s})
    assert flight_model_class(planar) is FlightModel
    assert flight_model_class(tilted) is SpatialFlightModel
    assert flight_model_class(tilted, "planar") is FlightModel
    with pytest.raises(ValueError, match="needs the out-of-plane channel phi_rad"):
        flight_model_class(planar, "spatial")
    with pytest.raises(ValueError, match="model: expected one of planar, spatial or None"):
        flight_model_class(planar, "3d")


def test_cli_spatial_model_needs_the_channel(tmp_path, capsys):
    """``--model spatial`` on a planar record: exit 2, one line, no JSON written."""
    path = write_flight(synthetic_flight("cdt311", duration_s=60.0), tmp_path / "p.csv")
    out = tmp_path / "est.json"
    assert main(["identify", str(path), "--model", "spatial", "--json", str(out)]) == 2
    assert "needs the out-of-plane channel phi_rad" in capsys.readouterr().err
    assert not out.exists()


def test_spatial_model_at_the_truth_is_the_flight():
    """At the true parameters and initial state the model's channels are the record's
    noise-free channels: the crosswind comes from the record's north/east winds and the
    plane azimuth, the out-of-plane start from (phi0, phi_dot0, v_air0)."""
    quiet = {"theta_rad": 0.0, "v_down_air_fps": 0.0, "v_lat_air_fps": 0.0}
    flight = synthetic_flight(
        "cdt311", duration_s=40.0, model="spatial", phi0_deg=5.0, phi_dot0_deg_s=-3.0,
        noise_std=quiet, colored_std=quiet,
    )  # fmt: skip
    model = SpatialFlightModel(flight, preset("cdt311"), free=())
    assert model.output_names[3:] == ("phi_rad", "v_out_air_fps")
    wy0 = model._wind_y[0]
    v_ss = preset("cdt311").V_ss_fps
    # the flight starts in steady descent drifting with the wind (synthetic recipe, step 3)
    start = [np.radians(15.0), 0.0, 0.0, v_ss, np.radians(5.0), np.radians(-3.0), 0.0]
    model = SpatialFlightModel(flight, preset("cdt311"), free=(), initial_state=start)
    assert abs(wy0) > 1.0  # a real crosswind
    y = model.simulate(np.empty(0))
    np.testing.assert_allclose(y, model.z, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_out_of_plane_channels_identify_a_precessing_flight():
    """The five parameters within their stated standard errors of the truth, on the planar
    and out-of-plane channels (the planar-only fit of this flight: docs/spatial.md).

    The bound is 4 colored standard errors: on 100-s records the colored errors of the
    automatic lag window are optimistic (12 seeds of this flight: the largest error 3.6
    of them, coverage of the 95 % intervals 0.58-0.92; scripts/spatial_identification.py).
    """
    est = identify(synthetic_flight("cdt311", **PRECESSING))
    assert est.status == "converged"
    truth = preset("cdt311")
    for name in AERO_NAMES:
        estimate, _, stderr_colored = est.estimates[name]
        assert abs(estimate - getattr(truth, name)) <= 4.0 * stderr_colored, name
    # and to within 10 % (planar-only fits of 12 such flights: median errors 15-99 %)
    for name in AERO_NAMES:
        assert est.estimates[name][0] == pytest.approx(getattr(truth, name), rel=0.10), name
    # the true out-of-plane start: 5 deg, and the swing released from rest
    phi0, phi_dot0 = est.initial_state[4:6]
    assert abs(phi0 - np.radians(5.0)) < 0.003 and abs(phi_dot0) < 0.003
    data = est.to_dict()
    assert data["model"] == "spatial"
    assert data["channels"] == [
        "theta_rad", "v_down_air_fps", "v_lat_air_fps", "phi_rad", "v_out_air_fps",
    ]  # fmt: skip
    assert {"phi0_rad", "phi_dot0_rad_s", "v_air0_fps"} <= set(data["initial_state"])
    # every channel's residual is the noise (0.005 rad, 0.32 ft/s rms in the recipe)
    assert data["fit"]["phi_rad"]["rms"] < 0.006 and data["fit"]["v_out_air_fps"]["rms"] < 0.4
