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
