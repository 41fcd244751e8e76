"""The built-in synthetic flights: reproducible, physically what the recipe says."""

import numpy as np
import pytest

from pendctl.flightdata import read_flight, resolve_wind_to_plane, write_flight
from pendctl.synthetic import RECIPES, synthetic_flight


@pytest.fixture(scope="module")
def flights():
    return {name: synthetic_flight(name) for name in RECIPES}


def test_reproducible_and_seeded(flights):
    again = synthetic_flight("cdt311")
    np.testing.assert_array_equal(again.theta_rad, flights["cdt311"].theta_rad)
    other = synthetic_flight("cdt311", seed=1)
    assert np.max(np.abs(other.wind_plane_fps - again.wind_plane_fps)) > 0.5


@pytest.mark.parametrize("name", list(RECIPES))
def test_swing_grows_to_the_limit_cycle(flights, name):
    f = flights[name]
    t, th = f.time_s, f.extras["theta_true_rad"]
    recipe = RECIPES[name]
    assert abs(th[0]) == pytest.approx(np.radians(recipe.theta0_deg), rel=1e-12)
    late = np.degrees(0.5 * np.ptp(th[t > t[-1] - 60]))
    assert 22.0 < late < 30.0  # "increased up to 24 deg" on the cdt311 limit cycle


@pytest.mark.parametrize("name", list(RECIPES))
def test_noise_levels_and_color(flights, name):
    f = flights[name]
    r = RECIPES[name]
    resid = f.theta_rad - f.extras["theta_true_rad"]
    std = np.hypot(r.noise_std["theta_rad"], r.colored_std["theta_rad"])
    assert np.std(resid) == pytest.approx(std, rel=0.25)
    # Colored: the lag-1 s autocorrelation is that of the AR(1) part alone.
    lag = int(1.0 / r.dt_s)
    rho = np.corrcoef(resid[:-lag], resid[lag:])[0, 1]
    expected = r.colored_std["theta_rad"] ** 2 / std**2 * np.exp(-1.0 / r.noise_time_s)
    assert rho == pytest.approx(expected, abs=0.12)


def test_winds_resolve_into_the_plane_and_drift_northeast(flights):
    f = flights["cdt311"]
    plane, _ = resolve_wind_to_plane(
        f.extras["wind_north_fps"], f.extras["wind_east_fps"], f.plane_azimuth_deg
    )
    np.testing.assert_allclose(plane, f.wind_plane_fps, atol=1e-12)
    assert np.mean(f.extras["wind_north_fps"]) > 5 and np.mean(f.extras["wind_east_fps"]) > 5
    # Descent at about the steady speed: altitude falls ~ V_ss * duration.
    assert f.altitude_ft[0] - f.altitude_ft[-1] == pytest.approx(32.9 * 300, rel=0.05)


def test_written_flight_passes_the_strict_reader(flights, tmp_path):
    path = write_flight(flights["cdt312"], tmp_path / "cdt312.csv")
    back = read_flight(path)
    np.testing.assert_array_equal(back.theta_rad, flights["cdt312"].theta_rad)
    assert back.plane_azimuth_deg == RECIPES["cdt312"].plane_azimuth_deg


# ------------------------------------------------------------------- in 3-D
def test_spatial_flight_started_planar_is_the_planar_flight():
    """No crosswind, phi0 = phi_dot0 = 0: the 3-D model stays in the plane (docs/spatial.md)."""
    planar = synthetic_flight("cdt311", duration_s=60.0)
    spatial = synthetic_flight("cdt311", duration_s=60.0, model="spatial", crosswind=False)
    assert planar.phi_rad is None and spatial.out_of_plane
    for column in ("theta_rad", "v_down_air_fps", "v_lat_air_fps", "altitude_ft"):
        np.testing.assert_allclose(
            getattr(spatial, column), getattr(planar, column), rtol=0, atol=1e-9
        )
    assert np.array_equal(spatial.wind_plane_fps, planar.wind_plane_fps)
    np.testing.assert_array_equal(spatial.extras["phi_true_rad"], 0.0)


def test_spatial_noise_is_the_planar_noise_model():
    """phi takes theta's noise model and V_n2,air that of V_lat,air (a planar flight: both
    true channels are zero, so the record is the noise)."""
    f = synthetic_flight("cdt311", model="spatial", crosswind=False)
    r = RECIPES["cdt311"]
    lag = int(1.0 / r.dt_s)
    for channel, like in (("phi_rad", "theta_rad"), ("v_out_air_fps", "v_lat_air_fps")):
        noise = getattr(f, channel)
        white, colored = r.noise_std[like], r.colored_std[like]
        assert np.std(noise) == pytest.approx(np.hypot(white, colored), rel=0.25)
        # the lag-1 s autocovariance is that of the AR(1) part alone
        cov = np.mean((noise[lag:] - noise.mean()) * (noise[:-lag] - noise.mean()))
        expected = colored**2 * np.exp(-1.0 / r.noise_time_s)
        assert cov == pytest.approx(expected, rel=0.5)
    # independent of the planar channels' noise
    resid = f.theta_rad - f.extras["theta_true_rad"]
    assert abs(np.corrcoef(resid, f.phi_rad)[0, 1]) < 0.15


def test_spatial_flight_depends_on_the_air_relative_motion_only():
    """A steady wind of any direction (crosswind included) leaves every air-relative
    channel unchanged: the model sees only the motion relative to the air (Galilean
    invariance at constant density), and the flight starts drifting with the wind."""
    calm = dict(duration_s=80.0, model="spatial", phi0_deg=4.0, phi_dot0_deg_s=2.0,
                gust_std_fps=0.0, turn_deg=0.0)  # fmt: skip
    still = synthetic_flight("cdt311", mean_speed_fps=(0.0, 0.0), **calm)
    windy = synthetic_flight("cdt311", mean_speed_fps=(20.0, 20.0), wind_toward_deg=160.0, **calm)
    _, perp = resolve_wind_to_plane(windy.extras["wind_north_fps"], windy.extras["wind_east_fps"],
                                    windy.plane_azimuth_deg)  # fmt: skip
    assert abs(perp[0]) > 15.0  # a strong crosswind
    assert np.abs(still.extras["phi_true_rad"]).max() > 0.05
    for column in ("theta_rad", "phi_rad", "v_down_air_fps", "v_lat_air_fps", "v_out_air_fps"):
        np.testing.assert_allclose(getattr(windy, column), getattr(still, column), atol=1e-9)
