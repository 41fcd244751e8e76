"""Regimes and triggers of the 3-D dumbbell (pendctl.analysis.spatial_regimes,
pendctl.analysis.spatial_trigger).

The classification criterion is checked on constructed trajectories whose modes are known
analytically; a small regime map of cdt311 against the relative equilibrium of
pendctl.analysis.spatial; a small trigger study against the eigenvalue of the steady
descent, computed here by central differences of the compiled right-hand side.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pendctl.analysis import spatial_regimes as R
from pendctl.analysis import spatial_trigger as T
from pendctl.model import spatial as SP
from pendctl.models import pack_params

DT = 0.25
TIME = np.arange(0.0, 300.0, DT)


def _angles(h):
    """Link angles (theta, phi) whose horizontal projection is h (docs/spatial.md)."""
    theta = np.arcsin(h.real)
    return theta, np.arcsin(-h.imag / np.cos(theta))


def _classify(h, **kw):
    return R.classify_motion(TIME, *_angles(h), **kw)


def test_planar_swing():
    """a cos(w t) in a fixed plane at azimuth 0.7: two equal modes at +/- w, no rate."""
    h = 0.4 * np.cos(0.454 * TIME + 0.3) * np.exp(0.7j)
    regime, m = _classify(h)
    assert regime == "planar"
    assert abs(m.mode_ratio - 1.0) < 0.01
    assert abs(m.frequency_a_rad_s - 0.454) < 1e-3 and abs(m.frequency_b_rad_s - 0.454) < 1e-3
    assert abs(m.precession_rate_rad_s) < 1e-4
    assert abs(m.amplitude_a - 0.2) < 0.01 and abs(m.amplitude_b - 0.2) < 0.01
    assert abs(m.swing_trend - 1.0) < 0.01
    # Decaying at 0.005 /s: the second half of the 200-s window is exp(-0.5) of the first
    # (to the ripple of a non-integer number of half periods).
    regime, m = _classify(h * np.exp(-0.005 * TIME))
    assert abs(m.swing_trend / math.exp(-0.5) - 1.0) < 0.02


@pytest.mark.parametrize("omega", [0.5, -0.3])
def test_pure_cone(omega):
    """sin(beta) exp(i Omega t): one mode at Omega, tilt beta constant."""
    beta = 0.33
    regime, m = _classify(math.sin(beta) * np.exp(1j * omega * TIME))
    assert regime == "coning"
    assert m.mode_ratio < 1e-3
    assert abs(m.tilt_mean_rad - beta) < 1e-12 and m.tilt_std_rad < 1e-12
    w = m.frequency_a_rad_s if omega > 0 else -m.frequency_b_rad_s
    assert abs(w - omega) < 1e-3


@pytest.mark.parametrize("rate", [0.02, -0.05])
def test_precessing_plane(rate):
    """a cos(w t) exp(i Omega_p t): the plane turns at Omega_p; equal modes at w +/- Omega_p."""
    regime, m = _classify(0.3 * np.cos(0.45 * TIME) * np.exp(1j * rate * TIME))
    assert regime == "precessing"
    assert abs(m.precession_rate_rad_s - rate) < 1e-3
    assert abs(m.mode_ratio - 1.0) < 0.01


def test_steady_tumble_and_ellipse():
    glide = 0.3 * np.exp(0.2j) + 1e-3 * np.cos(0.45 * TIME)
    regime, m = _classify(glide)
    assert regime == "steady" and abs(abs(m.mean_projection) - 0.3) < 1e-4
    # A fixed ellipse of axis ratio 0.5: modes (a + b)/2, (a - b)/2, ratio 1/3.
    regime, m = _classify(0.4 * np.cos(0.45 * TIME) + 0.2j * np.sin(0.45 * TIME))
    assert regime == "precessing" and abs(m.mode_ratio - 1 / 3) < 0.01
    th = np.full(TIME.size, 0.1)
    th[-10] = 1.3  # beyond the default tilt limit of 1.2 rad
    assert R.classify_motion(TIME, th, 0 * th)[0] == "tumble"
    th[-10] = np.nan
    assert R.classify_motion(TIME, th, 0 * th)[0] == "tumble"
    with pytest.raises(ValueError, match="window_s"):
        R.classify_motion(TIME, th, 0 * th, window_s=0.0)


@pytest.mark.slow
def test_regime_map_finds_the_coning_attractor(cdt311_params):
    """Four flights of 600 s from a spread of swings and cones all settle into the steady
    coning that the relative-equilibrium solve finds (cone angle to 1 %)."""
    from pendctl.analysis.spatial import coning_solution

    m = R.regime_map(cdt311_params, {"CN_alphadot": [cdt311_params.CN_alphadot]}, n_initial=4)
    assert m.n_simulations == 4
    assert m.counts[0, R.REGIMES.index("coning")] == 4
    co = coning_solution(cdt311_params, guess=[0.3, 0.45, 0.0, 3.0, 31.0])
    assert abs(m.cone_angle_rad[0] / co.cone_angle_rad - 1.0) < 0.01


def _compiled_jacobian_eigenvalues(params):
    """Leading eigenvalue of the vertical descent by central differences of spatial_deriv."""
    p, aux, u = pack_params(params), SP.spatial_aux(), np.empty((0, 0))
    s0 = np.zeros(10)
    s0[5] = params.V_ss_fps

    def f(s):
        out = np.empty(10)
        SP.spatial_deriv(0.0, s, p, u, aux, out)
        return out[3:]

    J = np.empty((7, 7))
    for k in range(7):
        d = np.zeros(10)
        d[3 + k] = 1e-6
        J[:, k] = (f(s0 + d) - f(s0 - d)) / 2e-6
    return np.linalg.eigvals(J)


@pytest.mark.slow
def test_trigger_onset_follows_the_descent_eigenvalue(cdt311_params):
    """Through a shear ten times stronger the tilt reaches 0.1 rad ln(10) / lambda earlier,
    in the plane of the shear, in a gust as in a gradient."""
    lam = _compiled_jacobian_eigenvalues(cdt311_params)
    lead = lam[np.argmax(lam.real)]
    assert abs(lead.imag) < 1e-9 and lead.real > 0  # the vertical descent diverges
    np.testing.assert_allclose(
        T.steady_descent_eigenvalues(cdt311_params)[0].real, lead.real, rtol=1e-6
    )
    on = {}
    for g in (1e-6, 1e-5):
        r = T.trigger_flight(cdt311_params, T.WindCase(10.0, 0.3, g, 0.0), duration_s=60.0)
        assert r.plane_offset_rad < 1e-6
        on[g] = r.onset_time_s
    assert abs((on[1e-6] - on[1e-5]) / (math.log(10.0) / lead.real) - 1.0) < 2e-3
    gust = T.WindCase(gust_fps=1e-4, gust_direction_rad=1.0, gust_start_s=5.0)
    r4 = T.trigger_flight(cdt311_params, gust, duration_s=60.0)
    gust.gust_fps = 1e-3
    r3 = T.trigger_flight(cdt311_params, gust, duration_s=60.0)
    assert abs((r4.onset_time_s - r3.onset_time_s) / (math.log(10.0) / lead.real) - 1.0) < 2e-3
    assert r3.plane_offset_rad < 1e-6
    # Without any gradient or gust the exact descent stays exact.
    assert T.trigger_flight(cdt311_params, T.WindCase(10.0), duration_s=60.0).onset_time_s is None


def test_onset_time_interpolates_exponential_growth():
    t = np.arange(0.0, 20.0, 0.5)
    assert abs(T.onset_time(t, 1e-6 * np.exp(0.7 * t), 0.1) - math.log(1e5) / 0.7) < 1e-12
    assert T.onset_time(t, 0 * t, 0.1) is None


def test_bad_input(cdt311_params):
    with pytest.raises(ValueError, match="duration_s: must be > 0"):
        R.simulate_spatial(np.zeros((1, 10)), pack_params(cdt311_params), 0.0)
    with pytest.raises(ValueError, match="S0: expected finite rows"):
        R.simulate_spatial(np.zeros((1, 7)), pack_params(cdt311_params), 10.0)
    with pytest.raises(ValueError, match="n_initial"):
        R.regime_map(cdt311_params, {"alpha_o": [0.3]}, n_initial=0)
    with pytest.raises(ValueError, match="case: expected a WindCase"):
        T.trigger_flight(cdt311_params, {"shear_fps_per_ft": 1e-3})
