"""Harmonic balance of the 3-D dumbbell (pendctl.analysis.spatial_averaging) against
shooting, the angle formulation of the field and compiled flights.

The shooting values are those of docs/spatial.md (``embedded_planar_cycle`` and
``coning_solution``, Newton shooting of the exact equations at rtol 1e-11), written out
there to the digits used here.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pendctl.analysis import spatial_averaging as H
from pendctl.analysis.linearization import glide_velocity
from pendctl.analysis.spatial import spatial_vector_field
from pendctl.analysis.spatial_regimes import (
    classify_motion,
    initial_state_spread,
    simulate_spatial,
)
from pendctl.core.jsonsafe import dumps
from pendctl.model.spatial import link_direction, link_rate
from pendctl.models import pack_params
from pendctl.params import preset

#: Shooting (docs/spatial.md): planar amplitude max theta (rad), period (s), in-plane and
#: transverse multipliers; cone angle (rad), rotation rate (rad/s), leading multiplier.
SHOOTING = {
    "cdt311": (0.453081, 13.84279, 0.209088, 6.88620, 0.334574, 0.499856, 0.599637),
    "stable": (0.149480, 13.67399, 0.195505, 7.97280, 0.111062, 0.488713, 0.533388),
    "three_chute": (0.418294, 15.00843, 0.286748, 4.59555, 0.312315, 0.451500, 0.641173),
}


def _tilt_state(x):
    """(u, v, w, theta, phi, theta_dot, phi_dot) -> (u, v, w, q1, q2, q1_dot, q2_dot)."""
    u, v, w, th, ph, thd, phd = x
    b1, e_th, e_ph = link_direction(math.cos(th), math.sin(th), math.cos(ph), math.sin(ph))
    bd = link_rate(e_th, e_ph, math.cos(th), thd, phd)
    beta = math.acos(b1[2])
    k = beta / math.sin(beta)
    beta_dot = -bd[2] / math.sin(beta)
    k_dot = beta_dot * (math.sin(beta) - beta * math.cos(beta)) / math.sin(beta) ** 2
    q = (k * b1[0], k * b1[1])
    q_dot = (k * bd[0] + k_dot * b1[0], k * bd[1] + k_dot * b1[1])
    return np.array([u, v, w, *q, *q_dot])


def _link_from_tilt(x):
    q = np.array(x[3:5])
    beta = np.linalg.norm(q)
    return np.array([*(math.sin(beta) * q / beta), math.cos(beta)])


def test_tilt_field_is_the_angle_field():
    """Flights of 10 s from random 3-D states in both coordinates end at the same link
    direction and CM velocity (the tilt-vector kinematics against the (theta, phi) ones)."""
    p = preset("cdt311")
    f_tilt, f_angle = H.tilt_vector_field(p), spatial_vector_field(p)
    rng = np.random.default_rng(3)
    for _ in range(1):
        x = np.array([*rng.uniform(-4, 4, 2), p.V_ss_fps, *rng.uniform(-0.5, 0.5, 2),
                      *rng.uniform(-0.2, 0.2, 2)])  # fmt: skip
        opts = dict(method="DOP853", rtol=1e-11, atol=1e-12)
        a = solve_ivp(lambda t, y: f_angle(y), (0, 10), x, **opts).y[:, -1]
        b = solve_ivp(lambda t, y: f_tilt(y), (0, 10), _tilt_state(x), **opts).y[:, -1]
        th, ph = a[3], a[4]
        b1 = link_direction(math.cos(th), math.sin(th), math.cos(ph), math.sin(ph))[0]
        np.testing.assert_allclose(_link_from_tilt(b), b1, atol=1e-8)
        np.testing.assert_allclose(b[:3], a[:3], atol=1e-7)
        np.testing.assert_allclose(_tilt_state(a), b, atol=1e-7)


def test_bad_input():
    with pytest.raises(ValueError, match="kind: must be one of"):
        H.balance_motion("cdt311", "tumbling")
    with pytest.raises(ValueError, match="link_harmonics: expected an odd integer"):
        H.balance_motion("cdt311", "planar", link_harmonics=2)
    with pytest.raises(ValueError, match="n_points: expected an integer"):
        H.balance_motion("cdt311", "planar", n_points=16)
    with pytest.raises(ValueError, match="guess: a precessing swing needs a start"):
        H.balance_motion("cdt311", "precessing")
    with pytest.raises(ValueError, match="guess: expected a dict with amplitude_rad"):
        H.balance_motion("cdt311", "coning", {"amplitude_rad": 0.3})
    with pytest.raises(ValueError, match="guess\\['amplitude_rad'\\]"):
        H.balance_motion("cdt311", "planar", {"amplitude_rad": np.nan, "frequency_rad_s": 0.4})


@pytest.fixture(scope="module")
def balances():
    return {name: H.spatial_harmonic_balance(name) for name in SHOOTING}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SHOOTING))
def test_prediction_against_shooting(balances, name):
    """Planar amplitude and period to 0.5 %, the multipliers to 1.5 %; the cone exact."""
    amp, period, mu_in, mu_tr, cone, rate, mu_cone = SHOOTING[name]
    hb = balances[name]
    planar, coning = hb.planar, hb.coning
    assert abs(planar.amplitude_rad / amp - 1.0) < 5e-3
    assert abs(planar.period_s / period - 1.0) < 5e-3
    assert abs(abs(planar.in_plane_multiplier) / mu_in - 1.0) < 1.5e-2
    assert abs(abs(planar.transverse_multiplier) / mu_tr - 1.0) < 1.5e-2
    # One circular mode is an exact solution: the relative equilibrium of shooting.
    assert abs(coning.amplitude_rad - cone) < 2e-6
    assert abs(coning.frequency_rad_s - rate) < 2e-6
    assert abs(coning.leading_multiplier - mu_cone) < 1e-4
    assert not planar.stable and coning.stable and hb.attractor == "coning"
    # The table and the strict JSON of the result.
    table = hb.to_pandas()
    assert list(table.index) == ["planar", "coning"]
    assert table.loc["coning", "amplitude_rad"] == coning.amplitude_rad
    assert json.loads(dumps(hb.to_dict()))["attractor"] == "coning"


@pytest.mark.slow
def test_cone_is_a_rigid_rotation_of_the_angle_field(balances):
    """The balanced cone in the (theta, phi) field: dV/dt = Omega n3 x V,
    theta_ddot = -Omega^2 tan(beta), phi_ddot = 0 (the relative-equilibrium conditions)."""
    p = preset("cdt311")
    co = balances["cdt311"].coning
    beta, omega = co.amplitude_rad, co.frequency_rad_s
    d1 = co.coefficients["d"][co.coefficients["cm_orders"] == 1][0]
    x = np.array([d1.real, d1.imag, co.coefficients["e0"], beta, 0.0, 0.0,
                  -omega * math.tan(beta)])  # fmt: skip
    d = spatial_vector_field(p)(x)
    expected = [-omega * d1.imag, omega * d1.real, 0.0, -(omega**2) * math.tan(beta), 0.0]
    np.testing.assert_allclose(d[[0, 1, 2, 5, 6]], expected, atol=1e-9)


@pytest.mark.slow
def test_one_harmonic_falls_short(balances):
    """The two circular modes alone miss cdt311's cycle by 4-6 % in amplitude and 2-3 % in
    period (the CM's response resolved all the same); their harmonics close the gap."""
    amp, period = SHOOTING["cdt311"][:2]
    two_mode = H.balance_motion("cdt311", "planar", link_harmonics=1)
    assert -0.06 < two_mode.amplitude_rad / amp - 1.0 < -0.04
    assert -0.03 < two_mode.period_s / period - 1.0 < -0.02
    assert abs(balances["cdt311"].planar.amplitude_rad / amp - 1.0) < 5e-3


@pytest.mark.slow
def test_exchange_of_stability_over_alpha_o():
    """Past the exchange of docs/spatial.md's continuation (cone multiplier 1.022 and 1.090,
    planar transverse 1.11 and 0.918 at alpha_o = 0.675 and 0.7): neither stable, so a
    precessing plane; then the planar cycle."""
    between = H.spatial_harmonic_balance(preset("cdt311").replace(alpha_o=0.675))
    assert between.attractor == "precessing" and between.attractors == ()
    assert abs(between.coning.leading_multiplier - 1.022) < 2e-3
    assert 1.0 < abs(between.planar.transverse_multiplier) < 1.11 * 1.05
    beyond = H.spatial_harmonic_balance(preset("cdt311").replace(alpha_o=0.7))
    assert beyond.attractor == "planar"
    assert abs(beyond.coning.leading_multiplier - 1.090) < 2e-3
    assert abs(abs(beyond.planar.transverse_multiplier) - 0.918) < 0.03


@pytest.mark.slow
def test_the_maps_precessing_point_is_a_slow_cone():
    """At CN_alpha 0.2, alpha_o 0.5, C_Nadot 1.5 the 600-s map counts precessing planes; the
    balance says the cone (0.805 rad) is the attractor with a leading multiplier close to 1.
    Longer flights cone at that angle, their counter-rotating mode decaying at its rate."""
    p = preset("cdt311").replace(CN_alpha=0.2, alpha_o=0.5, CN_alphadot=1.5)
    hb = H.spatial_harmonic_balance(p)
    assert hb.attractor == "coning" and hb.attractors == ("coning",)
    cone = hb.coning
    rate = math.log(cone.leading_multiplier) / cone.period_s
    assert -2e-3 < rate < 0.0
    # The map's first two starts, flown for 2,400 s: read as the map reads them at 600 s.
    Y, dt = simulate_spatial(initial_state_spread(p, 2), pack_params(p), 2400.0)
    t = np.arange(Y.shape[1]) * dt
    for y in Y:
        k600 = int(round(600.0 / dt)) + 1
        assert classify_motion(t[:k600], y[:k600, 6], y[:k600, 7])[0] == "precessing"
        ratios = []
        for end in (1200.0, 2400.0):
            k = int(round(end / dt)) + 1
            regime, modes = classify_motion(t[:k], y[:k, 6], y[:k, 7])
            ratios.append(modes.mode_ratio)
        assert regime == "coning" and abs(modes.tilt_mean_rad / cone.amplitude_rad - 1) < 0.01
        measured = math.log(ratios[1] / ratios[0]) / 1200.0
        assert abs(measured / rate - 1.0) < 0.05


@pytest.mark.slow
def test_the_general_balance_holds_both_modes(balances):
    """The precessing (two-mode) balance vanishes at the planar cycle (a+ = a-) and at the
    cone (a- = 0) written in its unknowns: they are its special cases."""
    p = preset("cdt311")
    f = H.tilt_vector_field(p)
    ex = H._Expansion(5, 7, 128)
    for motion in (balances["cdt311"].planar, balances["cdt311"].coning):
        co = {k: v for k, v in motion.coefficients.items() if not k.endswith("orders")}
        z = H._pack("precessing", co, ex)
        assert np.max(np.abs(ex.residual(f, H._unpack("precessing", z, ex)))) < 1e-12


@pytest.mark.slow
def test_printed_sign_glides():
    """With Eq. 11's printed sign the unsteady term damps: no cycle, no cone, and the steady
    glide at the trim is stable; compiled flights settle into it (CM velocity
    V_glide (sin alpha_o, cos alpha_o), link vertical)."""
    p = preset("cdt311")
    hb = H.spatial_harmonic_balance(p, eq11_sign=True)
    assert hb.attractor == "glide" and hb.planar is None and hb.coning is None
    assert abs(hb.glide_exponents[0]) < 1e-9  # the glide's direction
    Y, _ = simulate_spatial(initial_state_spread(p, 2), pack_params(p, eq11_sign=True), 300.0)
    v_glide = math.hypot(*glide_velocity(p))
    for y in Y:
        np.testing.assert_allclose(np.hypot(y[-1, 3], y[-1, 4]), v_glide * math.sin(p.alpha_o),
                                   rtol=1e-6)  # fmt: skip
        np.testing.assert_allclose(y[-1, 5], v_glide * math.cos(p.alpha_o), rtol=1e-6)
        assert np.max(np.abs(y[-1, 6:])) < 1e-6
