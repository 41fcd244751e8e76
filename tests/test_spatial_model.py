"""The 3-D dumbbell (pendctl.model.spatial) against the planar model, Kane's equations and
the conservation laws of its conservative limits.

With a cold numba cache the kernel takes about half a minute to compile (once per run,
shared by these tests through the ``kernel`` fixture), so the tests that run it are
marked slow.
"""

from __future__ import annotations

import numpy as np
import pytest

from pendctl.model import planar as PL
from pendctl.model import spatial as SP
from pendctl.models import pack_params
from pendctl.params import G_FTPS2, preset


@pytest.fixture(scope="module")
def cdt311():
    return preset("cdt311")


@pytest.fixture(scope="module")
def kernel():
    """Compile the batch entry point and the right-hand side once for the module."""
    p = pack_params(preset("cdt311"))
    s = np.zeros(10)
    s[5] = 80.0
    SP.run_spatial(s[None], p[None], np.empty((1, 0, 0)), SP.spatial_aux(), 0.1, 2, 1)
    SP.spatial_deriv(0.0, s, p, np.empty((0, 0)), SP.spatial_aux(), np.empty(10))
    return SP


def _deriv(s, p, u, aux, t=0.0):
    out = np.empty(10)
    SP.spatial_deriv(t, np.asarray(s, dtype=float), p, u, aux, out)
    return out


def _random_planar_state(rng):
    x, z, u, w = (
        rng.uniform(-300, 300),
        rng.uniform(-300, 300),
        rng.normal(0, 6),
        80 + rng.normal(0, 8),
    )
    theta, theta_dot = rng.uniform(-0.6, 0.6), rng.normal(0, 0.15)
    return np.array([x, z, u, w, theta, theta_dot])


def _embed(planar):
    x, z, u, w, th, thd = planar
    return np.array([x, 0.0, z, u, 0.0, w, th, 0.0, thd, 0.0])


PLANAR_IDX = [0, 2, 3, 5, 6, 8]
OUT_IDX = [1, 4, 7, 9]


def _tables_and_density():
    """Database-like aerodynamic tables and a density profile, the same for both models."""
    alpha = np.linspace(-1.0, 1.0, 41)
    tables = (alpha, 0.3 * np.sin(3 * alpha) - 0.1 * alpha, 0.8 + 0.1 * alpha**2,
              1.2 + 0.3 * alpha**2)  # fmt: skip
    altitude = np.linspace(0.0, 20000.0, 21)
    return tables, (altitude, 0.0023769 * np.exp(-altitude / 30000.0))


@pytest.mark.slow
@pytest.mark.parametrize("tabulated", [False, True])
def test_planar_states_give_the_planar_full_rhs(kernel, cdt311, tabulated):
    rng = np.random.default_rng(17)
    p = pack_params(cdt311, altitude0_ft=8000.0)
    tables, density = _tables_and_density() if tabulated else (None, None)
    aux_p = PL.planar_aux(density=density, aero_tables=tables)
    aux_s = SP.spatial_aux(density=density, aero_tables=tables)
    for _ in range(20):
        s = _random_planar_state(rng)
        wx, wz = rng.normal(0, 8, size=2)
        out_p = np.empty(6)
        PL.full_deriv(0.0, s, p, np.array([[wx], [wz]]), aux_p, out_p)
        out_s = _deriv(_embed(s), p, np.array([[wx], [0.0], [wz]]), aux_s)
        np.testing.assert_allclose(out_s[PLANAR_IDX], out_p, rtol=1e-12, atol=1e-12)
        assert np.all(out_s[OUT_IDX] == 0.0)


@pytest.mark.slow
def test_a_planar_flight_in_a_planar_gust_is_the_planar_flight(kernel, cdt311):
    """60 s from a swing in a time-varying in-plane wind: the two kernels agree to 1e-9."""
    p = pack_params(cdt311)
    t_wind = np.arange(0.0, 61.0, 1.0)
    wx, wz = 6.0 * np.sin(0.2 * t_wind), 1.5 * np.cos(0.13 * t_wind)
    s0 = np.array([0.0, 0.0, 2.0, cdt311.V_ss_fps, 0.25, 0.0])
    Yp = PL.run_full(s0[None], p[None], np.array([[wx, wz]]), PL.planar_aux(0.0, 1.0),
                     0.05, 1200, 20)[0]  # fmt: skip
    U3 = np.array([[wx, np.zeros_like(wx), wz]])
    Ys = SP.run_spatial(_embed(s0)[None], p[None], U3, SP.spatial_aux(0.0, 1.0), 0.05, 1200,
                        20)[0]  # fmt: skip
    scale = np.max(np.abs(Yp), axis=0) + 1.0
    assert np.max(np.abs(Ys[:, PLANAR_IDX] - Yp) / scale) < 1e-9
    assert np.all(Ys[:, OUT_IDX] == 0.0)


def _wind_profile():
    """Shear and veer: 10 -> 40 ft/s over 6000 ft while the direction turns 90 deg."""
    alt = np.linspace(0.0, 6000.0, 61)
    speed = 10.0 + 30.0 * alt / 6000.0
    direction = np.deg2rad(90.0) * alt / 6000.0
    return alt, speed * np.cos(direction), speed * np.sin(direction), 2.0 * np.sin(alt / 900.0)


@pytest.mark.slow
def test_kane_equations_equal_the_compiled_rhs(kernel, cdt311):
    from pendctl.derivation.spatial import spatial_rhs_function

    rng = np.random.default_rng(3)
    profile = _wind_profile()
    aux = SP.spatial_aux(0.0, 2.0, wind_profile=profile)
    U = rng.normal(0, 3, size=(3, 11))  # a time-varying gust on top of the profile
    for eq11_sign in (False, True):
        p = pack_params(cdt311, eq11_sign=eq11_sign, altitude0_ft=3000.0)
        f = spatial_rhs_function(cdt311, eq11_sign=eq11_sign)
        for _ in range(15):
            t = rng.uniform(0.0, 20.0)
            s = np.array([
                *rng.uniform(-500, 500, 3), *rng.normal(0, 8, 2), 80 + rng.normal(0, 8),
                *rng.uniform(-0.6, 0.6, 2), *rng.normal(0, 0.15, 2),
            ])  # fmt: skip
            # Wind at the canopy: R_C above the CM along -b1 (z down, altitude = h0 - z).
            b1z = np.cos(s[6]) * np.cos(s[7])
            h = 3000.0 - (s[2] - cdt311.R_C_ft * b1z)
            tk = np.interp(t, np.arange(11) * 2.0, np.arange(11))
            i = int(tk)
            gust = U[:, i] + (tk - i) * (U[:, i + 1] - U[:, i])
            wind = [np.interp(h, profile[0], c) for c in profile[1:]] + gust
            expected = f(t, s, wind)
            got = _deriv(s, p, U, aux, t)
            np.testing.assert_allclose(
                got, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max()
            )


def _energy_and_spin(Y, params):
    """Mechanical energy (lbf ft) and the link's angular momentum per unit inertia about n3."""
    m = params.mass_slug
    rbar_c = params.m_L_slug * params.L_ft / m  # the mass-centre arm of the inertia
    inertia = params.m_C_slug * rbar_c * params.L_ft
    th, ph, thd, phd = Y[:, 6], Y[:, 7], Y[:, 8], Y[:, 9]
    b1 = np.stack([np.sin(th), -np.cos(th) * np.sin(ph), np.cos(th) * np.cos(ph)])
    b1_dot = np.stack([
        thd * np.cos(th),
        thd * np.sin(th) * np.sin(ph) - phd * np.cos(th) * np.cos(ph),
        -thd * np.sin(th) * np.cos(ph) - phd * np.cos(th) * np.sin(ph),
    ])  # fmt: skip
    kinetic = 0.5 * m * np.sum(Y[:, 3:6] ** 2, axis=1) + 0.5 * inertia * np.sum(b1_dot**2, axis=0)
    potential = (
        -params.weight_lbf * Y[:, 2] - rbar_c * (params.m_C_slug * G_FTPS2 - params.W_C_lbf) * b1[2]
    )
    spin = b1[0] * b1_dot[1] - b1[1] * b1_dot[0]
    return kinetic + potential, spin, kinetic


@pytest.mark.slow
def test_without_aerodynamics_energy_and_vertical_spin_are_conserved(kernel, cdt311):
    """A spherical pendulum falling freely: energy and (b1 x db1/dt) . n3 are constants."""
    p = pack_params(cdt311)
    p[PL.P_S] = 0.0
    s0 = np.array([0.0, 0.0, 0.0, 3.0, -2.0, 20.0, 0.4, -0.3, 0.05, 0.12])
    Y = SP.run_spatial(s0[None], p[None], np.empty((1, 0, 0)), SP.spatial_aux(), 0.05, 1200, 10)
    Y = Y[0]
    energy, spin, kinetic = _energy_and_spin(Y, cdt311)
    assert np.ptp(energy) < 1e-9 * kinetic.max()
    assert np.ptp(spin) < 1e-9 * np.abs(spin).max()
    assert np.ptp(Y[:, 7]) > 0.3  # the motion is genuinely three-dimensional


@pytest.mark.slow
def test_axial_force_only_keeps_the_vertical_spin_in_a_veering_wind(kernel, cdt311):
    """The axial force acts along the link, through the mass centre, and gravity's moment
    about it is horizontal: the link's spin about n3 is conserved whatever the wind."""
    p = pack_params(cdt311, altitude0_ft=4000.0)
    p[PL.P_CNA] = 0.0
    p[PL.P_CNAD] = 0.0
    aux = SP.spatial_aux(wind_profile=_wind_profile())
    s0 = np.array([0.0, 0.0, 0.0, 3.0, -2.0, cdt311.V_ss_fps, 0.3, -0.2, 0.05, 0.1])
    Y = SP.run_spatial(s0[None], p[None], np.empty((1, 0, 0)), aux, 0.05, 1200, 10)[0]
    _, spin, _ = _energy_and_spin(Y, cdt311)
    assert np.ptp(spin) < 1e-9 * np.abs(spin).max()
    assert np.ptp(Y[:, 4]) > 5.0  # the veering wind does push the cluster sideways


def test_shear_veer_profile_turns_and_grows():
    alt, wx, wy, wz = SP.shear_veer_profile(
        np.linspace(1000.0, 3000.0, 5), 20.0, np.pi / 4, shear_fps_per_ft=-0.005,
        veer_rad_per_ft=np.pi / 4000, reference_altitude_ft=1000.0, vertical_fps=-1.0,
    )  # fmt: skip
    np.testing.assert_allclose(np.hypot(wx, wy), 20.0 - 0.005 * (alt - 1000.0), rtol=1e-14)
    np.testing.assert_allclose(np.arctan2(wy, wx), np.pi / 4 + (alt - 1000.0) * np.pi / 4000)
    assert np.all(wz == -1.0)
    with pytest.raises(ValueError, match="veer_rad_per_ft: must be finite"):
        SP.shear_veer_profile([0.0, 1.0], 1.0, 0.0, veer_rad_per_ft=float("nan"))


def test_spatial_aux_checks_the_profile():
    with pytest.raises(ValueError, match="wind_profile: altitude_ft must increase"):
        SP.spatial_aux(wind_profile=([0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0]))
    with pytest.raises(ValueError, match="wind_profile: values must be finite"):
        SP.spatial_aux(wind_profile=([0.0, 1.0], [1.0, np.nan], [0.0, 0.0], [0.0, 0.0]))
    with pytest.raises(ValueError, match="wind_profile: expected four"):
        SP.spatial_aux(wind_profile=([0.0, 1.0], [1.0], [0.0, 0.0], [0.0, 0.0]))
