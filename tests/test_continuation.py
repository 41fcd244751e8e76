"""Hopf points against b = 0 in closed form, the Lyapunov coefficient against averaging and
textbook formulas, and the continued branch against the Hopf normal form."""

import math

import numpy as np
import pytest

import pendctl
from pendctl.analysis.continuation import (
    continue_limit_cycle,
    first_lyapunov_coefficient,
    hopf_point,
)
from pendctl.analysis.linearization import linearize
from pendctl.params import G_FTPS2

P = pendctl.preset("cdt311")


def _c_tau_K3_k1(p):
    """c = n q S / (m_C L), tau = R_C / V_ss, K3 = c CN_alpha / (2 alpha_o^2), k1 (Eq. 14)."""
    W = p.W_C_lbf + p.W_L_lbf
    q = W / (p.n_chutes * p.S_ref_ft2 * (p.CA0 - 0.5 * p.CA_alpha * p.alpha_o))
    V = math.sqrt(2 * q / p.rho_slug_ft3)
    c = p.n_chutes * q * p.S_ref_ft2 / (p.m_C_slug * p.L_ft)
    k = (p.m_C_slug * G_FTPS2 - p.W_C_lbf) / (p.m_C_slug * p.L_ft)
    return c, (p.L_ft - p.R_L_ft) / V, c * p.CN_alpha / (2 * p.alpha_o**2), k - c * p.CN_alpha / 2


@pytest.fixture(scope="module")
def branch():
    return continue_limit_cycle(P, "CN_alphadot", n_points=10)


@pytest.mark.parametrize("eq11_sign", [False, True])
def test_hopf_in_CN_alphadot_is_b_equal_zero(eq11_sign):
    s = -1.0 if eq11_sign else 1.0
    _, tau, _, _ = _c_tau_K3_k1(P)
    expected = -P.CN_alpha * tau / (2 * s)
    h = hopf_point(P, "CN_alphadot", eq11_sign=eq11_sign)
    assert h.value == pytest.approx(expected, rel=1e-12)
    # The crossing of the linearisation's complex pair, found independently.
    assert h.value_numeric == pytest.approx(expected, rel=1e-6)
    eq = linearize(P.replace(CN_alphadot=h.value_numeric), "origin", "rotational", eq11_sign)
    assert np.max(np.abs(eq.eigenvalues.real)) < 1e-8
    _, _, _, k1 = _c_tau_K3_k1(P)
    assert h.omega_rad_s == pytest.approx(math.sqrt(k1), rel=1e-9)
    assert h.criticality == "supercritical"
    # The cycle lives where the origin is unstable: above p_H (pinned), below (printed).
    assert h.cycle_side == ("below" if eq11_sign else "above")


def test_hopf_in_CN_alpha_and_alpha_o():
    _, tau, _, _ = _c_tau_K3_k1(P)
    h = hopf_point(P, "CN_alpha")
    assert h.value == pytest.approx(-2 * P.CN_alphadot / tau, rel=1e-12)
    # K3 < 0 there: the cubic is destabilising, the bifurcation subcritical.
    assert h.criticality == "subcritical"
    # b = -c (C_Nadot + CN_alpha tau / 2) < 0 for every alpha_o > 0: no Hopf point.
    assert hopf_point(P, "alpha_o") is None


def test_amplitude_coefficient_matches_averaging():
    """dA/dt = mu A + a A^3 with a = -(3/8) K3 tau (1 + tau^2 omega0^2) (averaging the cubic)."""
    for name in ("cdt311", "stable", "three_chute"):
        p = pendctl.preset(name)
        h = hopf_point(p, "CN_alphadot")
        _, tau, K3, _ = _c_tau_K3_k1(p)
        a = -0.375 * K3 * tau * (1 + tau**2 * h.omega_rad_s**2)
        assert h.amplitude_coefficient == pytest.approx(a, rel=1e-8)
        assert h.amplitude_coefficient_analytic == pytest.approx(a, rel=1e-12)
        # A^2 ~ -mu'(p_H) (p - p_H) / a, with mu = -b/2 and db/dC_Nadot = -c.
        c = _c_tau_K3_k1(p)[0]
        assert h.dmu_dp == pytest.approx(c / 2, rel=1e-6)
        assert h.amplitude_slope == pytest.approx(-(c / 2) / a, rel=1e-6)


def test_first_lyapunov_coefficient_textbook_planar_formula():
    """x' = -y + f, y' = x + g with quadratic and cubic terms: Guckenheimer & Holmes (3.4.11)
    16 a = f_xxx + f_xyy + g_xxy + g_yyy + f_xy (f_xx + f_yy) - g_xy (g_xx + g_yy)
           - f_xx g_xx + f_yy g_yy  (omega = 1), and a = omega l1 / (4 |q_x|^2)."""

    def field(x):
        X, Y = x[0], x[1]
        return np.stack([-Y + X**2 + X * Y + X**3, X + Y**2 - X * Y + X**2 * Y])

    # f_xx = 2, f_xy = 1, f_yy = 0, f_xxx = 6; g_xx = 0, g_xy = -1, g_yy = 2, g_xxy = 2.
    a = (6 + 0 + 2 + 0 + 1 * (2 + 0) - (-1) * (0 + 2) - 2 * 0 + 0 * 2) / 16
    l1, omega0, q = first_lyapunov_coefficient(field, [0.0, 0.0])
    assert omega0 == pytest.approx(1.0, rel=1e-12)
    assert omega0 * l1 / (4 * abs(q[0]) ** 2) == pytest.approx(a, rel=1e-9)

    # Pure normal form x' = -y + a x r^2, y' = x + a y r^2: r' = a r^3.
    def normal(x):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.stack([-x[1] - 0.3 * x[0] * r2, x[0] - 0.3 * x[1] * r2])

    l1, omega0, q = first_lyapunov_coefficient(normal, [0.0, 0.0])
    assert omega0 * l1 / (4 * abs(q[0]) ** 2) == pytest.approx(-0.3, rel=1e-9)


@pytest.mark.slow
def test_branch_reaches_the_hopf_point(branch):
    h = branch.hopf
    assert branch.terminated == "completed" and branch.values.size == 10
    assert np.all(branch.stable)
    assert np.all(np.diff(branch.amplitudes_rad) < 0)  # shrinking towards p_H
    assert branch.hopf_fit == pytest.approx(h.value, rel=1e-3)
    assert branch.amplitude_slope_fit == pytest.approx(h.amplitude_slope, rel=0.03)
    assert branch.amplitude_exponent == pytest.approx(0.5, abs=0.03)
    # Nearest point: the normal-form amplitude sqrt(slope (p - p_H)).
    i = np.argmin(branch.values - h.value)
    predicted = math.sqrt(h.amplitude_slope * (branch.values[i] - h.value))
    assert branch.amplitudes_rad[i] == pytest.approx(predicted, rel=0.02)
    # The period tends to 2 pi / omega0 at the Hopf point.
    assert branch.periods_s[i] == pytest.approx(2 * math.pi / h.omega_rad_s, rel=0.01)
    # The first point is the cdt311 cycle.
    assert branch.values[0] == P.CN_alphadot
    assert branch.amplitudes_rad[0] == pytest.approx(0.2999, abs=2e-4)


@pytest.mark.slow
def test_full_model_hopf_and_fold():
    """Full model: the origin's pair crosses at a subcritical Hopf point with the static
    divergence still unstable; the stable cycle instead ends at a fold (multiplier -> 1)."""
    h = hopf_point(P, "CN_alphadot", model="full")
    assert h.value_numeric == pytest.approx(h.value, rel=1e-6)  # two differentiation paths
    eq = linearize(P.replace(CN_alphadot=h.value), "origin", "full")
    pair = eq.eigenvalues[np.abs(eq.eigenvalues.imag) > 1e-9]
    assert np.max(np.abs(pair.real)) < 1e-7
    assert h.other_unstable_eigenvalues == 1
    res = continue_limit_cycle(P, "CN_alphadot", model="full", stop=0.0, n_points=4, max_halvings=3)
    assert res.terminated == "corrector failed"
    assert 0.0 < res.values[-1] < 0.3
    assert abs(res.multipliers[-1][1]) > 0.6 > abs(res.multipliers[0][1])


@pytest.mark.slow
def test_bad_input_and_plot(branch):
    with pytest.raises(ValueError, match="parameter"):
        hopf_point(P, "CA0")
    with pytest.raises(ValueError, match="stop"):
        continue_limit_cycle(P, "alpha_o")
    with pytest.raises(ValueError, match="n_points"):
        continue_limit_cycle(P, n_points=1)
    d = branch.to_dict()
    assert d["hopf"]["criticality"] == "supercritical" and len(d["values"]) == 10
    import matplotlib

    matplotlib.use("Agg")
    ax = branch.plot().axes[0, 0]
    assert "CN_alphadot" in ax.get_xlabel() and "amplitude" in ax.get_ylabel()


def test_hopf_point_without_an_oscillating_origin_says_why(cdt311_params):
    # A 1e7-lbf cluster: k1 < 0, the origin is a saddle, there is no complex pair to cross.
    heavy = cdt311_params.replace(W_L_lbf=1e7)
    with pytest.raises(ValueError, match="no complex eigenvalue pair at the origin"):
        hopf_point(heavy)
