"""Equilibria and linearisations against closed forms derived from Table 1 and Eqs. 1-6."""

import math

import control as ct
import numpy as np
import pytest

import pendctl
from pendctl.analysis.linearization import (
    central_jacobian,
    classify_eigenvalues,
    equilibria,
    equilibrium_state,
    glide_velocity,
    linearize,
)
from pendctl.models import full_iosys, full_rhs
from pendctl.params import G_FTPS2

P = pendctl.preset("cdt311")


def _rotational_b_k1(p, sign=1.0):
    """b and k1 of theta'' + b theta' + k1 theta = 0 from the parameters (Eqs. 2, 6, 11, 13)."""
    W = p.W_C_lbf + p.W_L_lbf
    ca_zero = p.CA0 - 0.5 * p.CA_alpha * p.alpha_o
    q = W / (p.n_chutes * p.S_ref_ft2 * ca_zero)
    V = math.sqrt(2 * q / p.rho_slug_ft3)
    mL = p.m_C_slug * p.L_ft
    c = p.n_chutes * q * p.S_ref_ft2 / mL
    tau = (p.L_ft - p.R_L_ft) / V
    # C_N slope at 0 is -CN_alpha/2; C_N,total = C_N - sign C_Nadot theta_dot.
    b = -c * (sign * p.CN_alphadot + p.CN_alpha * tau / 2)
    k1 = (p.m_C_slug * G_FTPS2 - p.W_C_lbf) / mL - c * p.CN_alpha / 2
    return b, k1, V


@pytest.mark.parametrize("eq11_sign", [False, True])
@pytest.mark.parametrize("name", ["cdt311", "stable", "three_chute"])
def test_rotational_origin_is_the_analytic_second_order_system(name, eq11_sign):
    p = pendctl.preset(name)
    b, k1, _ = _rotational_b_k1(p, -1.0 if eq11_sign else 1.0)
    eq = linearize(p, "origin", "rotational", eq11_sign)
    np.testing.assert_allclose(eq.A, [[0, 1], [-k1, -b]], atol=1e-8)
    roots = np.sort_complex(np.roots([1.0, b, k1]))
    np.testing.assert_allclose(np.sort_complex(eq.eigenvalues), roots, atol=1e-8)
    assert eq.stable == (b > 0)
    # theta / moment = 1 / (s^2 + b s + k1): DC gain 1/k1.
    assert ct.dcgain(eq.sys) == pytest.approx(1.0 / k1, rel=1e-6)
    np.testing.assert_allclose(eq.natural_frequency_rad_s, math.sqrt(k1), rtol=1e-7)
    np.testing.assert_allclose(eq.damping_ratio, b / (2 * math.sqrt(k1)), atol=1e-7)


def test_cdt311_rotational_origin_is_an_unstable_focus():
    eq = linearize(P, "origin", "rotational")
    assert eq.kind == "unstable focus" and not eq.stable


def test_full_origin_is_the_steady_descent():
    eq = linearize(P, "origin", "full")
    _, _, V = _rotational_b_k1(P)
    np.testing.assert_allclose(eq.state, [0, 0, 0, V, 0, 0], atol=1e-9)
    assert eq.airspeed_fps == pytest.approx(V, rel=1e-12)
    assert eq.neutral_states == ("x_ft", "z_ft")
    assert eq.sys.nstates == 4 and eq.sys.ninputs == 2 and eq.sys.noutputs == 3
    # At alpha = 0 the vertical velocity decouples: w' = (W - n q S C_A(0)) / m, so its
    # eigenvalue is -2 W / (m V_ss) with m = m_C + m_L.
    m = P.m_C_slug + P.W_L_lbf / G_FTPS2
    w_mode = -2 * (P.W_C_lbf + P.W_L_lbf) / (m * V)
    assert np.min(np.abs(eq.eigenvalues - w_mode)) < 1e-7


def test_full_origin_oscillatory_pair_versus_the_rotational_model():
    """Pinned sign: an unstable oscillatory pair, plus a real static divergence (C_N slope
    -CN_alpha/2 < 0 at alpha = 0). The pair sits at 0.0216 +/- 0.269j against the rotational
    0.2106 +/- 0.2244j: the translational coupling removes most of the negative damping and
    stiffens the mode by ~20%."""
    full = linearize(P, "origin", "full")
    rot = linearize(P, "origin", "rotational")
    pair = full.eigenvalues[np.abs(full.eigenvalues.imag) > 1e-9]
    real = full.eigenvalues[np.abs(full.eigenvalues.imag) <= 1e-9].real
    assert pair.size == 2 and np.all(pair.real > 0)
    assert np.sum(real > 0) == 1 and not full.stable
    wr = abs(rot.eigenvalues[0].imag)
    assert 1.0 < abs(pair[0].imag) / wr < 1.3
    assert pair[0].real < rot.eigenvalues[0].real


@pytest.mark.parametrize("name", ["origin", "glide+"])
def test_jacobian_agrees_with_independent_differentiations(name):
    """Complex step of the numpy vector field (exact to rounding) and python-control's own
    (forward-difference) linearisation of full_iosys."""
    from pendctl.analysis.limit_cycle import complex_step_jacobian, vector_field

    state = equilibrium_state(P, name)
    ours = linearize(P, name, "full")
    exact = complex_step_jacobian(vector_field(P, "full"), state[2:])
    np.testing.assert_allclose(ours.A, exact, rtol=1e-7, atol=1e-9)
    lin = ct.linearize(full_iosys(P), state, [0.0, 0.0])
    # Forward differences leave O(eps |f''|) entries where the exact ones vanish.
    np.testing.assert_allclose(np.asarray(lin.A)[2:, 2:], ours.A, rtol=1e-3, atol=1e-3)
    np.testing.assert_allclose(np.asarray(lin.A)[:, :2], 0.0, atol=1e-8)
    np.testing.assert_allclose(np.asarray(lin.B)[2:], np.asarray(ours.sys.B), rtol=1e-3, atol=1e-6)


@pytest.mark.parametrize("name, sign", [("glide+", +1), ("glide-", -1)])
def test_glide_equilibria_balance_the_forces(name, sign):
    """C_N(+/- alpha_o) = 0 and C_A(alpha_o) = CA0: V_g = sqrt(2 W / (rho n S CA0)),
    u = -/+ V_g sin(alpha_o), w = V_g cos(alpha_o)."""
    W = P.W_C_lbf + P.W_L_lbf
    Vg = math.sqrt(2 * W / (P.rho_slug_ft3 * P.n_chutes * P.S_ref_ft2 * P.CA0))
    state = equilibrium_state(P, name)
    np.testing.assert_allclose(
        state[2:4], [-sign * Vg * math.sin(P.alpha_o), Vg * math.cos(P.alpha_o)], rtol=1e-10
    )
    np.testing.assert_allclose(glide_velocity(P, sign), state[2:4], rtol=1e-10)
    np.testing.assert_allclose(full_rhs(0.0, state, P)[2:], 0.0, atol=1e-10)
    eq = linearize(P, name, "full")
    assert eq.alpha_rad == pytest.approx(sign * P.alpha_o, abs=1e-12)
    assert eq.theta_rad == 0.0


def test_glides_are_stable_with_the_printed_sign_only():
    """Sec. IV.A: small disturbances settle onto +/- alpha_o. True with the printed Eq. 11
    sign; with the pinned sign the glides have an unstable oscillatory pair."""
    for name in ("glide+", "glide-"):
        printed = linearize(P, name, "full", eq11_sign=True)
        assert printed.stable and np.max(printed.eigenvalues.real) < -0.05
        pinned = linearize(P, name, "full")
        assert not pinned.stable
        assert np.sum(pinned.eigenvalues.real > 0) == 2  # one complex pair
    # Mirror symmetry: both glides share the spectrum.
    a = linearize(P, "glide+", "full").eigenvalues
    b = linearize(P, "glide-", "full").eigenvalues
    np.testing.assert_allclose(np.sort_complex(a), np.sort_complex(b), atol=1e-8)


def test_equilibria_list_and_json():
    eqs = equilibria(P)
    assert [(e.name, e.model) for e in eqs] == [
        ("origin", "rotational"), ("origin", "full"), ("glide+", "full"), ("glide-", "full")
    ]  # fmt: skip
    d = eqs[2].to_dict()
    assert {"name", "model", "theta_rad", "alpha_rad", "eigenvalues", "stable"} <= set(d)
    assert all(len(v) == 2 for v in d["eigenvalues"]) and len(d["eigenvalues"]) == 4
    assert d["alpha_rad"] == pytest.approx(0.3)


def test_central_jacobian_and_classification():
    J = central_jacobian(lambda x: np.array([math.sin(x[0]) * x[1], x[0] ** 3]), [0.4, 2.0])
    np.testing.assert_allclose(J, [[math.cos(0.4) * 2, math.sin(0.4)], [3 * 0.16, 0]], rtol=1e-9)
    assert classify_eigenvalues([-1, -2]) == "stable node"
    assert classify_eigenvalues([1, -2]) == "saddle"
    assert classify_eigenvalues([0.1 + 1j, 0.1 - 1j]) == "unstable focus"
    assert classify_eigenvalues([1j, -1j]) == "center"
    assert classify_eigenvalues([0.5, 0.1 + 1j, 0.1 - 1j, -1]) == "saddle-focus"


def test_bad_names():
    with pytest.raises(ValueError, match="name"):
        linearize(P, "apex")
    with pytest.raises(ValueError, match="glide"):
        linearize(P, "glide+", "rotational")
    with pytest.raises(ValueError, match="model"):
        equilibrium_state(P, "origin", "pitch")
