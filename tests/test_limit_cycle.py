"""Shooting for periodic orbits: analytic Floquet multipliers, and the pendulum cycles against
long simulations, the compiled simulator and an independent formulation of the model."""

import math

import numpy as np
import pytest

import pendctl
from pendctl.analysis.limit_cycle import (
    LimitCycle,
    NoLimitCycleError,
    complex_step_jacobian,
    find_limit_cycle,
    integrate_variational,
    shoot_periodic_orbit,
    vector_field,
)
from pendctl.models import full_rhs, rotational_rhs
from pendctl.simulation import simulate

from . import reference_model as ref

P = pendctl.preset("cdt311")


@pytest.fixture(scope="module")
def cycles(cdt311_limit_cycles):
    return cdt311_limit_cycles


@pytest.fixture(scope="module")
def long_runs():
    """900 s from theta0 = 0.05 rad (full model from steady descent), still air."""
    return {
        m: simulate(P, model=m, duration_s=900.0, theta0_rad=0.05, dt_s=0.02)
        for m in ("rotational", "full")
    }


def _measured_amplitude_period(t, theta, t_start_s):
    """docs/cli.md: half peak-to-peak over whole periods, period from upward zero crossings."""
    m = t >= t_start_s
    tt, y = t[m], theta[m]
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    tc = tt[i] - y[i] * (tt[i + 1] - tt[i]) / (y[i + 1] - y[i])
    whole = (tt >= tc[0]) & (tt <= tc[-1])
    return 0.5 * np.ptp(y[whole]), float(np.mean(np.diff(tc)))


# ---------------------------------------------------------------- generic shooting, analytic cases
def _radial_field(eps):
    """r' = eps r (1 - r^2), phi' = 1 in Cartesian form: r = 1, T = 2 pi, mu = e^(-4 pi eps)."""

    def f(x):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.stack([eps * x[0] * (1 - r2) - x[1], x[0] + eps * x[1] * (1 - r2)])

    return f


@pytest.mark.parametrize("eps", [1.0, 0.1])
def test_floquet_multipliers_of_the_radial_cycle(eps):
    orb = shoot_periodic_orbit(_radial_field(eps), [0.0, 1.4], 5.5, section_index=0)
    assert orb.converged
    assert orb.period_s == pytest.approx(2 * math.pi, rel=1e-10)
    assert orb.initial_state[1] == pytest.approx(1.0, abs=1e-10)
    trivial, other = orb.floquet_multipliers
    assert abs(trivial - 1.0) < 1e-6
    # exp(-4 pi) = 3.5e-6: absolute check; exp(-0.4 pi) = 0.285: relative check.
    assert other.real == pytest.approx(math.exp(-4 * math.pi * eps), rel=1e-7, abs=1e-10)
    assert abs(other.imag) < 1e-12
    assert orb.stable


def test_van_der_pol_period_and_liouville():
    """van der Pol (mu = 1): T = 6.663286859323130 (published); det M = exp(int div f dt)."""

    def f(x):
        return np.stack([x[1], (1 - x[0] ** 2) * x[1] - x[0]])

    orb = shoot_periodic_orbit(f, [2.0, 0.0], 6.5, section_index=1)
    assert orb.period_s == pytest.approx(6.663286859323130, rel=1e-10)
    t = np.linspace(0.0, orb.period_s, 20001)
    x = orb.solution.sol(t)[0]
    divergence_integral = np.trapezoid(1 - x**2, t)
    assert abs(orb.floquet_multipliers[0] - 1.0) < 1e-6
    assert orb.floquet_multipliers[1].real == pytest.approx(math.exp(divergence_integral), rel=1e-6)


def test_shooting_rejects_bad_input():
    f = _radial_field(1.0)
    with pytest.raises(ValueError, match="period_guess_s"):
        shoot_periodic_orbit(f, [0.0, 1.0], -1.0)
    with pytest.raises(ValueError, match="section_index"):
        shoot_periodic_orbit(f, [0.0, 1.0], 6.0, section_index=2)
    with pytest.raises(ValueError, match="x0"):
        shoot_periodic_orbit(f, [1.0], 6.0)


# ---------------------------------------------------------------- the vector fields
@pytest.mark.parametrize("eq11_sign", [False, True])
def test_vector_fields_match_the_models_and_the_reference(eq11_sign):
    rng = np.random.default_rng(3)
    sign = -1.0 if eq11_sign else 1.0
    frot = vector_field(P, "rotational", eq11_sign)
    ffull = vector_field(P, "full", eq11_sign)
    for _ in range(20):
        th, thd = rng.uniform(-0.8, 0.8), rng.uniform(-0.4, 0.4)
        u, w = rng.uniform(-15, 15), rng.uniform(20, 45)
        got = frot(np.array([[th], [thd]]))[:, 0]
        np.testing.assert_allclose(
            got, rotational_rhs(0, [th, thd], P, eq11_sign), rtol=1e-12, atol=1e-14
        )
        np.testing.assert_allclose(
            got, ref.rotational_derivative(0, [th, thd], P, sign), rtol=1e-12, atol=1e-14
        )
        s = [0.0, 0.0, u, w, th, thd]
        got = ffull(np.array(s[2:])[:, None])[:, 0]
        np.testing.assert_allclose(
            got, full_rhs(0, s, P, eq11_sign=eq11_sign)[2:], rtol=1e-12, atol=1e-13
        )
        np.testing.assert_allclose(
            got, ref.full_derivative(0, s, P, sign=sign)[2:], rtol=1e-12, atol=1e-13
        )


def test_complex_step_jacobian_matches_the_analytic_rotational_jacobian():
    # theta'' = -k sin(theta) - c C_N(alpha) + c C_Nadot theta', alpha = theta + tau theta'.
    k = (P.m_C_slug * pendctl.params.G_FTPS2 - P.W_C_lbf) / (P.m_C_slug * P.L_ft)
    V, q = ref.steady_speed(P)
    c = P.n_chutes * q * P.S_ref_ft2 / (P.m_C_slug * P.L_ft)
    tau = P.R_C_ft / V
    th, thd = 0.27, -0.11
    alpha = th + tau * thd
    dCN = P.CN_alpha / (2 * P.alpha_o**2) * (3 * alpha**2 - P.alpha_o**2)
    expected = [[0.0, 1.0], [-k * math.cos(th) - c * dCN, -c * tau * dCN + c * P.CN_alphadot]]
    J = complex_step_jacobian(vector_field(P, "rotational"), [th, thd])
    np.testing.assert_allclose(J, expected, rtol=1e-13, atol=1e-15)


# ---------------------------------------------------------------- the pendulum cycles
@pytest.mark.slow
@pytest.mark.parametrize("model", ["rotational", "full"])
def test_cycle_matches_a_long_simulation(cycles, long_runs, model):
    lc, run = cycles[model], long_runs[model]
    amp, period = _measured_amplitude_period(run.time_s, run.theta_rad, t_start_s=600.0)
    assert lc.converged and lc.residual < 1e-8
    assert lc.amplitude_rad == pytest.approx(amp, rel=1e-4)
    assert lc.period_s == pytest.approx(period, rel=1e-5)
    assert lc.omega_rad_s == pytest.approx(2 * math.pi / period, rel=1e-5)


def test_cdt311_cycle_values(cycles):
    """The values quoted for cdt311 with the pinned sign (simulation, 900 s)."""
    assert cycles["rotational"].amplitude_rad == pytest.approx(0.2999, abs=2e-4)
    assert cycles["rotational"].period_s == pytest.approx(14.79, abs=0.01)
    assert cycles["full"].amplitude_rad == pytest.approx(0.4531, abs=2e-4)
    assert cycles["full"].period_s == pytest.approx(13.84, abs=0.01)


@pytest.mark.parametrize("model", ["rotational", "full"])
def test_cycle_is_periodic_in_the_compiled_simulator(cycles, model):
    """One period of the RK4 kernels from the section point returns to it."""
    lc = cycles[model]
    x0 = lc.initial_state
    s0 = x0 if model == "rotational" else np.concatenate([[0.0, 0.0], x0])
    n = 4000
    run = simulate(P, model=model, duration_s=lc.period_s, dt_s=lc.period_s / n, initial_state=s0)
    end = run.states[-1] if model == "rotational" else run.states[-1, 2:]
    np.testing.assert_allclose(end, x0, atol=2e-7 * (1 + np.abs(x0).max()))


@pytest.mark.parametrize("model", ["rotational", "full"])
def test_floquet_multipliers_and_liouville(cycles, model):
    """Trivial multiplier 1; product of multipliers = exp(int trace J dt) (Liouville), with the
    trace from central differences of the compiled right-hand side."""
    lc = cycles[model]
    mu = lc.floquet_multipliers
    assert abs(mu[0] - 1.0) < 1e-6
    assert np.all(np.abs(mu[1:]) < 1.0) and lc.stable
    t = lc.orbit.time_s
    trace = np.empty(t.size)
    for i, x in enumerate(lc.orbit.states):
        tr = 0.0
        for j in range(x.size):
            h = 1e-6 * (1 + abs(x[j]))
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            if model == "rotational":
                fp, fm = rotational_rhs(0, xp, P), rotational_rhs(0, xm, P)
            else:
                fp = full_rhs(0, np.r_[0.0, 0.0, xp], P)[2:]
                fm = full_rhs(0, np.r_[0.0, 0.0, xm], P)[2:]
            tr += (fp[j] - fm[j]) / (2 * h)
        trace[i] = tr
    expected = math.exp(np.trapezoid(trace, t))
    assert np.prod(mu).real == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("model", ["rotational", "full"])
def test_cycle_has_the_odd_symmetry(cycles, model):
    """Mirror symmetry: theta(t + T/2) = -theta(t), so even harmonics and mean drift vanish."""
    lc = cycles[model]
    half = lc.period_s / 2
    sol_t = np.linspace(0, half, 50)
    dense = integrate_variational(
        vector_field(P, model), lc.initial_state, lc.period_s, dense_output=True
    )[2].sol
    i = 0 if model == "rotational" else 2
    np.testing.assert_allclose(dense(sol_t + half)[i], -dense(sol_t)[i], atol=1e-8)
    fa = lc.fourier_amplitudes(4)
    assert fa[1] < 1e-10 and fa[3] < 1e-10 and fa[2] > 1e-3
    if model == "full":
        assert abs(lc.mean_velocity_fps[0]) < 1e-7


def test_amplitude_is_half_the_extreme_range(cycles):
    lc = cycles["full"]
    dense = np.interp(np.linspace(0, lc.period_s, 200001), lc.orbit.time_s, lc.theta_rad)
    assert lc.amplitude_rad >= 0.5 * np.ptp(dense) - 1e-12
    assert lc.amplitude_rad == pytest.approx(0.5 * np.ptp(dense), rel=1e-5)


def test_guess_and_continuation_seed(cycles):
    lc = cycles["rotational"]
    again = find_limit_cycle(P, "rotational", guess=(lc.initial_state * 1.1, lc.period_s * 0.97))
    assert again.amplitude_rad == pytest.approx(lc.amplitude_rad, rel=1e-9)
    full = cycles["full"]
    six = np.r_[0.0, 0.0, full.initial_state]
    again = find_limit_cycle(P, "full", guess=(six, full.period_s))
    assert again.period_s == pytest.approx(full.period_s, rel=1e-9)


def test_printed_sign_has_no_rotational_cycle():
    """b > 0 with the printed sign: a stable focus. The seed run decays, and Newton from a
    chosen guess falls onto the equilibrium, which is reported rather than returned."""
    with pytest.raises(NoLimitCycleError, match="no sustained oscillation"):
        find_limit_cycle(P, "rotational", eq11_sign=True)
    with pytest.raises(NoLimitCycleError, match="equilibrium"):
        find_limit_cycle(P, "rotational", eq11_sign=True, guess=([0.0, 0.05], 20.0))


def test_bad_arguments():
    with pytest.raises(ValueError, match="model"):
        find_limit_cycle(P, "pitch")
    with pytest.raises(ValueError, match="guess"):
        find_limit_cycle(P, "rotational", guess=([0.0, 0.1, 0.2], 14.0))
    with pytest.raises(ValueError, match="guess"):
        find_limit_cycle(P, "rotational", guess="seed")


def test_to_dict_and_plot(cycles):
    lc = cycles["full"]
    assert isinstance(lc, LimitCycle)
    d = lc.to_dict()
    assert {"amplitude_rad", "period_s", "floquet_multipliers"} <= set(d)
    assert len(d["floquet_multipliers"]) == 4 and all(len(m) == 2 for m in d["floquet_multipliers"])
    assert "amplitude_rad=0.453" in repr(lc)
    import matplotlib

    matplotlib.use("Agg")
    ax = lc.plot().axes[0, 0]
    assert ax.get_xlabel() == "theta [rad]" and ax.get_ylabel() == "theta_dot [rad/s]"
