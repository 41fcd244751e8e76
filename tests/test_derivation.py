"""Tests of pendctl.derivation: Kane's method against the paper and the hand-written models.

Reference expressions here are typed from the paper (Eqs. 1, 2, 11, 14, 19, 25) or from
the pinned conventions, independently of the module; numeric references are the
hand-written fast path in pendctl.models and direct quadrature.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import dynamicsymbols

from pendctl import derivation as d
from pendctl import models
from pendctl.params import G_FTPS2, preset

S = d.SYM
ERRATA_MD = Path(__file__).resolve().parents[1] / "docs" / "errata.md"

TABLE_NAMES = (
    "S_ref_ft2",
    "L_ft",
    "W_L_lbf",
    "W_C_lbf",
    "m_C_slug",
    "R_L_ft",
    "rho_slug_ft3",
    "CA0",
    "CA_alpha",
    "alpha_o",
    "CN_alpha",
    "CN_alphadot",
)


def _perturbed(rng, base):
    """A parameter set with every Table 1/2 value scaled by U(0.8, 1.2)."""
    changes = {key: getattr(base, key) * rng.uniform(0.8, 1.2) for key in TABLE_NAMES}
    return base.replace(**changes)


def _random_full_state(rng):
    return np.array(
        [
            rng.uniform(-100, 100),
            rng.uniform(-100, 100),
            rng.uniform(-20, 20),
            rng.uniform(5, 60),
            rng.uniform(-0.8, 0.8),
            rng.uniform(-0.5, 0.5),
        ]
    )


def _typed_eq1_eq2():
    """Eq. 1 and Eq. 2 as printed, solved for (u_dot, w_dot, theta_ddot), m_L = W_L/g."""
    m = S.m_C + S.W_L / S.g
    sin, cos = sp.sin(S.theta), sp.cos(S.theta)
    u_dot = -(S.A_x * sin + S.A_z * cos) / m
    w_dot = (S.W_C + S.W_L - S.A_x * cos + S.A_z * sin) / m
    theta_ddot = -((S.m_C * S.g - S.W_C) * sin - S.A_z) / (S.m_C * S.L)
    return u_dot, w_dot, theta_ddot


# ------------------------------------------------------------------------ kinematics
def test_body_frame_follows_fig2():
    km = d.kane_model()
    N, B = km.frame_N, km.frame_B
    theta_t, theta_dot_t = dynamicsymbols("theta thetadot")
    b1 = [sp.simplify(B.x.dot(e)).subs(theta_t, S.theta) for e in (N.x, N.y, N.z)]
    b3 = [sp.simplify(B.z.dot(e)).subs(theta_t, S.theta) for e in (N.x, N.y, N.z)]
    assert b1 == [sp.sin(S.theta), 0, sp.cos(S.theta)]
    assert b3 == [-sp.cos(S.theta), 0, sp.sin(S.theta)]
    assert sp.simplify(B.y.dot(N.y)) == 1
    omega = B.ang_vel_in(N)
    assert [sp.simplify(omega.dot(e)) for e in (N.x, N.y, N.z)] == [0, theta_dot_t, 0]


def test_canopy_velocity_is_cm_velocity_plus_RC_thetadot_b3():
    vx, vz = d.kane_model().canopy_velocity
    th, thd = S.theta, S.theta_dot
    assert sp.simplify(vx - (S.u - S.Rbar_C * thd * sp.cos(th))) == 0
    assert sp.simplify(vz - (S.w + S.Rbar_C * thd * sp.sin(th))) == 0
    # The aerodynamics use Table 1's R_C = L - R_L, not the mass-consistent arm.
    rhs = d.full_model_rhs()
    assert S.Rbar_C not in rhs.free_symbols and S.Rbar_L not in rhs.free_symbols
    assert S.R_L in rhs[2].free_symbols


# ---------------------------------------------------------------- Kane vs Eqs. 1-2
def test_kane_equations_reproduce_eq1_and_eq2_exactly():
    acc = d.kane_model().accelerations
    for derived, printed in zip(acc, _typed_eq1_eq2(), strict=True):
        assert sp.simplify(derived - printed) == 0


def test_mass_matrix_couples_unless_lever_arms_meet_the_mass_centre():
    km = d.kane_model()
    M = km.mass_matrix
    th = S.theta
    first_moment = S.m_L * S.Rbar_L - S.m_C * S.Rbar_C
    # Hand derivation: v_PC = v + Rbar_C thd b3, v_PL = v - Rbar_L thd b3.
    assert sp.simplify(M[0, 0] - (S.m_C + S.m_L)) == 0
    assert sp.simplify(M[0, 2] - first_moment * sp.cos(th)) == 0
    assert sp.simplify(M[1, 2] + first_moment * sp.sin(th)) == 0
    assert sp.simplify(M[2, 2] - (S.m_C * S.Rbar_C**2 + S.m_L * S.Rbar_L**2)) == 0
    M_cm = km.mass_matrix_cm
    m_L = S.W_L / S.g
    assert M_cm[0, 2] == 0 and M_cm[1, 2] == 0
    assert sp.simplify(M_cm[2, 2] - S.m_C * m_L * S.L**2 / (S.m_C + m_L)) == 0
    # Table 1's arms (R_L = 114 ft, R_C = 121 ft) leave a first moment of about 3.3e3 slug ft.
    p = preset("cdt311")
    offset = p.m_L_slug * p.R_L_ft - p.m_C_slug * p.R_C_ft
    assert offset == pytest.approx(3324.0, abs=1.0)


def test_steady_descent_balances_weight_and_axial_force():
    q_ss, V_ss = d.steady_descent()
    CA_at_0 = S.CA0 - S.CA_alpha * S.alpha_o / 2
    assert sp.simplify(q_ss - (S.W_C + S.W_L) / (S.n * S.S_ref * CA_at_0)) == 0
    for name in ("cdt311", "stable", "three_chute"):
        p = preset(name)
        co = d.eq19_coefficients_numeric(p)
        assert co["q_ss"] == pytest.approx(p.q_ss_psf, rel=1e-14)
        assert co["V_ss"] == pytest.approx(p.V_ss_fps, rel=1e-14)


# -------------------------------------------------------- derived vs hand-written RHS
def _assert_close_components(derived, reference, scales, rtol=1e-12):
    for i, (a, b, scale) in enumerate(zip(derived, reference, scales, strict=True)):
        assert abs(a - b) <= rtol * (abs(b) + scale), (i, a, b)


def test_full_rhs_matches_models_at_random_states():
    rng = np.random.default_rng(20240611)
    base = preset("cdt311")
    for trial in range(50):
        p = _perturbed(rng, base)
        eq11_sign = bool(trial % 2)
        state = _random_full_state(rng)
        wind_x, wind_z = rng.uniform(-15, 15), rng.uniform(-5, 5)
        derived = d.full_rhs_function(p, eq11_sign)(0.0, state, wind_x, wind_z)
        reference = models.full_rhs(0.0, state, p, wind_x, wind_z, eq11_sign)
        k = (p.m_C_slug * G_FTPS2 - p.W_C_lbf) / (p.m_C_slug * p.L_ft)
        _assert_close_components(derived, reference, [0, 0, G_FTPS2, G_FTPS2, 0, k])


def test_rotational_rhs_matches_models_at_random_states():
    rng = np.random.default_rng(7)
    base = preset("cdt311")
    for trial in range(50):
        p = _perturbed(rng, base)
        eq11_sign = bool(trial % 2)
        state = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-0.5, 0.5)])
        derived = d.rotational_rhs_function(p, eq11_sign)(0.0, state)
        reference = models.rotational_rhs(0.0, state, p, eq11_sign)
        k = (p.m_C_slug * G_FTPS2 - p.W_C_lbf) / (p.m_C_slug * p.L_ft)
        _assert_close_components(derived, reference, [0, k])


@pytest.mark.parametrize("eq11_sign", [False, True])
def test_eq19_numbers_match_rotational_coefficients(eq11_sign):
    rng = np.random.default_rng(3)
    sets = [preset(n) for n in ("cdt311", "stable", "three_chute")]
    sets += [_perturbed(rng, preset("cdt311")) for _ in range(10)]
    keys = {"b": "b", "k1": "k1", "k2": "k2", "a1": "a1", "a2": "a2", "a3": "a3"}
    keys.update({"k": "k_s2", "c": "c_s2", "K3": "K3", "tau": "tau_s", "V_ss": "V_ss_fps"})
    for p in sets:
        derived = d.eq19_coefficients_numeric(p, eq11_sign)
        reference = models.rotational_coefficients(p, eq11_sign)
        for ours, theirs in keys.items():
            assert derived[ours] == pytest.approx(getattr(reference, theirs), rel=1e-12), ours


def test_eq14_linear_part_is_the_jacobian_at_the_origin():
    # Independent of the split: finite-difference Jacobian of the hand-written rotational RHS.
    p = preset("cdt311")
    for eq11_sign in (False, True):
        co = d.eq19_coefficients_numeric(p, eq11_sign)
        h = 1e-6
        J = np.empty((2, 2))
        for j in range(2):
            dx = np.zeros(2)
            dx[j] = h
            J[:, j] = (
                models.rotational_rhs(0, dx, p, eq11_sign)
                - models.rotational_rhs(0, -dx, p, eq11_sign)
            ) / (2 * h)
        np.testing.assert_allclose(J, [[0, 1], [-co["k1"], -co["b"]]], rtol=1e-7, atol=1e-9)


# --------------------------------------------------------------- Eq. 11 and Eq. 14
def _typed_eq11(w_C=S.W_C):
    mL = S.m_C * S.L
    CN = sp.Function("C_N")(S.alpha)
    return (
        S.theta_ddot
        + 2 * S.q * S.S_ref * S.CN_alphadot / mL * S.theta_dot
        + (S.m_C * S.g - w_C) / mL * sp.sin(S.theta)
        + 2 * S.q * S.S_ref / mL * CN
    )


def test_printed_eq11_is_the_derived_eq11_with_the_printed_sign():
    printed = _typed_eq11()
    assert sp.simplify(d.eq11(eq11_sign=True).subs(S.n, 2) - printed) == 0
    pinned_gap = sp.simplify(printed - d.eq11(eq11_sign=False).subs(S.n, 2))
    assert sp.simplify(pinned_gap - 4 * S.q * S.S_ref * S.CN_alphadot * S.theta_dot
                       / (S.m_C * S.L)) == 0  # fmt: skip
    # The symbolic sign s interpolates: s = -1 is the print.
    assert sp.simplify(d.eq11(None).subs({S.s: -1, S.n: 2}) - printed) == 0


def test_printed_sign_switch_changes_stability_of_table2():
    p = preset("cdt311")
    pinned = d.eq19_coefficients_numeric(p, eq11_sign=False)
    printed = d.eq19_coefficients_numeric(p, eq11_sign=True)
    # b = -c (s C_Nadot + C_N_alpha tau / 2) evaluated by hand for both signs.
    c, tau = pinned["c"], pinned["tau"]
    assert pinned["b"] == pytest.approx(-c * (1.5 + 0.4 * tau / 2), rel=1e-12)
    assert printed["b"] == pytest.approx(-c * (-1.5 + 0.4 * tau / 2), rel=1e-12)
    assert pinned["b"] < 0 < printed["b"]
    assert pinned["k1"] == printed["k1"]


def test_eq14_split_against_the_printed_eq14():
    mL = S.m_C * S.L
    induced = S.CN_alpha * S.R_C / (2 * S.V)
    printed_damping = 2 * S.q * S.S_ref / mL * (S.CN_alphadot - induced)
    printed_stiffness = (S.m_C * S.g - S.W_C) / mL + S.q * S.S_ref / mL * S.CN_alpha
    alpha13 = S.theta + S.R_C * S.theta_dot / S.V
    printed_nonlinear = (
        -(S.m_C * S.g - S.W_C) / (6 * mL) * S.theta**3
        + S.q * S.S_ref * (S.CN_alpha) / (mL * S.alpha_o**2) * alpha13**3
    )

    pinned, printed_sign = d.eq14(False), d.eq14(True)
    two = {S.n: 2}
    # Stiffness: opposite aerodynamic sign, whatever the unsteady sign.
    for e in (pinned, printed_sign):
        gap = sp.simplify(printed_stiffness - e.stiffness.subs(two))
        assert sp.simplify(gap - 2 * S.q * S.S_ref * S.CN_alpha / mL) == 0
    # Damping: printed = derived with s = -1; pinned is -(nqS/mL)(C_Nadot + C_Na R_C/(2V)).
    assert sp.simplify(printed_sign.damping.subs(two) - printed_damping) == 0
    expected_pinned = -S.n * S.q * S.S_ref / mL * (S.CN_alphadot + induced)
    assert sp.simplify(pinned.damping - expected_pinned) == 0
    # Nonlinear part: the print, once sin is truncated at cubic order.
    assert sp.simplify(pinned.nonlinear_cubic.subs(two) - sp.expand(printed_nonlinear)) == 0
    # The full nonlinear part keeps sin: k (sin - theta) + K3 alpha^3.
    k = (S.m_C * S.g - S.W_C) / mL
    K3 = S.n * S.q * S.S_ref * S.CN_alpha / (2 * mL * S.alpha_o**2)
    full = k * (sp.sin(S.theta) - S.theta) + K3 * alpha13**3
    assert sp.simplify(pinned.nonlinear - full) == 0
    # linear + nonlinear is the whole equation.
    assert sp.simplify(pinned.linear + pinned.nonlinear - pinned.lhs) == 0


def test_eq19_cubic_terms_match_the_rotational_nonlinearity_numerically():
    rng = np.random.default_rng(11)
    p = preset("cdt311")
    co = d.eq19_coefficients_numeric(p)
    ref = models.rotational_coefficients(p)
    th, thd = rng.uniform(-0.5, 0.5, 20), rng.uniform(-0.3, 0.3, 20)
    eq19 = co["k2"] * (th**3 + co["a1"] * th**2 * thd + co["a2"] * th * thd**2 + co["a3"] * thd**3)
    np.testing.assert_allclose(eq19, ref.nonlinear_cubic(th, thd), rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------- three canopies
def test_three_chute_symbolic_model_matches_the_preset():
    rng = np.random.default_rng(5)
    p3 = preset("three_chute")
    assert p3.n_chutes == 3
    for _ in range(10):
        state = _random_full_state(rng)
        wind_x, wind_z = rng.uniform(-15, 15), rng.uniform(-5, 5)
        derived = d.full_rhs_function(p3)(0.0, state, wind_x, wind_z)
        reference = models.full_rhs(0.0, state, p3, wind_x, wind_z)
        _assert_close_components(derived, reference, [0, 0, G_FTPS2, G_FTPS2, 0, 0.2])
        rot = np.array([rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)])
        _assert_close_components(
            d.rotational_rhs_function(p3)(0.0, rot), models.rotational_rhs(0.0, rot, p3), [0, 0.2]
        )


def test_three_canopies_scale_the_aerodynamic_forces_by_three_halves():
    f = d.kane_model().forcing_cm
    # Aerodynamic part of the generalised active forces (linear in A_x, A_z).
    aero = [sp.diff(fr, S.A_x) * S.A_x + sp.diff(fr, S.A_z) * S.A_z for fr in f]
    two, three = d.aerodynamic_loads(n=2), d.aerodynamic_loads(n=3)
    for fr in aero:
        f2 = fr.subs({S.A_x: two["A_x"], S.A_z: two["A_z"]})
        f3 = fr.subs({S.A_x: three["A_x"], S.A_z: three["A_z"]})
        assert sp.simplify(f3 - sp.Rational(3, 2) * f2) == 0
    # Rotational model: c = n q S/(m_C L) and k unchanged when n, W_C, m_C scale by 3/2.
    co = d.eq19_coefficients(None)
    scale = {S.n: 3 * S.n / 2, S.m_C: 3 * S.m_C / 2, S.W_C: 3 * S.W_C / 2}
    for key in ("c", "k"):
        assert sp.simplify(co[key].subs(scale, simultaneous=True) - co[key]) == 0
    # ... so at steady descent c changes exactly as q_ss.
    n2, n3 = (d.eq19_coefficients_numeric(preset(n)) for n in ("cdt311", "three_chute"))
    assert n3["c"] / n2["c"] == pytest.approx(n3["q_ss"] / n2["q_ss"], rel=1e-13)
    assert n3["k"] == pytest.approx(n2["k"], rel=1e-13)


# --------------------------------------------------- describing function and Eq. 18
def _fourier_N(nonlinear, A, omega, n_grid=512):
    phi = 2 * np.pi * np.arange(n_grid) / n_grid
    out = nonlinear(A * np.sin(phi), A * omega * np.cos(phi))
    b1 = 2 * np.mean(out * np.sin(phi))
    a1 = 2 * np.mean(out * np.cos(phi))
    return (b1 + 1j * a1) / A


@pytest.mark.parametrize("truncate_sin", [False, True])
def test_describing_function_matches_fourier_quadrature(truncate_sin):
    co = models.rotational_coefficients(preset("cdt311"))
    N = sp.lambdify(
        (S.A, S.omega),
        d.describing_function(truncate_sin).subs({S.k: co.k_s2, S.K3: co.K3, S.tau: co.tau_s}),
        "scipy",
    )
    nonlinear = co.nonlinear_cubic if truncate_sin else co.nonlinear
    for A, omega in [(0.2, 0.2), (0.24, 0.3), (0.36, 0.5), (1.0, 1.0)]:
        assert complex(N(A, omega)) == pytest.approx(_fourier_N(nonlinear, A, omega), rel=1e-12)


@pytest.mark.slow
def test_eq18_phase_needs_atan2():
    a1, b1 = 0.3, -0.8
    phase = np.arctan2(a1, b1)
    t = np.linspace(0, 2 * np.pi, 7)
    np.testing.assert_allclose(
        a1 * np.cos(t) + b1 * np.sin(t), np.hypot(a1, b1) * np.sin(t + phase), atol=1e-15
    )
    assert abs(np.arctan(a1 / b1) - phase) == pytest.approx(np.pi)
    (row,) = [r for r in d.errata_table() if r.location == "Eq. 18"]
    assert row.verified and row.difference_expr == -sp.pi


# ---------------------------------------------------------------- Lyapunov (IV.C)
def test_eq25_is_the_derivative_only_with_k3_frozen():
    th, thd = S.theta, S.theta_dot
    eq25 = -S.b * thd**2 - S.k2 * S.a1 * th**2 * thd**2 - S.k2 * S.a3 * thd**4
    assert sp.expand(d.lyapunov_rate("frozen") - eq25) == 0
    assert sp.expand(d.lyapunov_rate("no_k3") - (eq25 - S.k2 * S.a2 * th * thd**3)) == 0
    assert sp.expand(d.lyapunov_rate("state") - eq25) != 0


def test_lyapunov_rate_of_the_state_V_matches_finite_differences():
    co = d.eq19_coefficients_numeric(preset("cdt311"), eq11_sign=True)
    vals = {S.b: co["b"], S.k1: co["k1"], S.k2: co["k2"], S.a1: co["a1"], S.a2: co["a2"]}
    vals[S.a3] = co["a3"]
    b, k1, k2, a1, a2, a3 = (co[k] for k in ("b", "k1", "k2", "a1", "a2", "a3"))

    def V(th, thd):  # Eq. 22 with k3 = k2 a2 thd^2
        return 0.5 * thd**2 + 0.5 * (k1 + k2 * a2 * thd**2) * th**2 + 0.25 * k2 * th**4

    def f(th, thd):  # Eq. 19
        acc = -(b * thd + k1 * th + k2 * th**3 + k2 * a1 * th**2 * thd)
        return thd, acc - k2 * a2 * thd**2 * th - k2 * a3 * thd**3

    rate = sp.lambdify((S.theta, S.theta_dot), d.lyapunov_rate("state").subs(vals))
    rng = np.random.default_rng(2)
    h = 1e-5
    for th, thd in rng.uniform(-0.4, 0.4, size=(10, 2)):
        dth, dthd = f(th, thd)
        fd = (V(th + h * dth, thd + h * dthd) - V(th - h * dth, thd - h * dthd)) / (2 * h)
        assert rate(th, thd) == pytest.approx(fd, rel=1e-6, abs=1e-12)
    # Near the origin the rate takes a positive value even with b > 0 (printed sign).
    assert b > 0
    th0 = 0.05
    thd0 = -0.5 * k1 * k2 * a2 * th0**3 / b
    assert rate(th0, thd0) > 0 > rate(th0, -thd0)


# -------------------------------------------------------------------------- errata
def test_errata_rows_are_verified_and_cover_the_required_points():
    rows = d.errata_table()
    ids = [r.id for r in rows]
    assert ids == [f"E{i}" for i in range(1, len(rows) + 1)]
    assert all(r.verified for r in rows), [r.id for r in rows if not r.verified]
    by_location = {r.location: r for r in rows}
    assert rows[0].location.startswith("Table 1") and rows[0].status == "inconsistent"
    assert "111.43" in rows[0].derived
    for location, status in [
        ("Eq. 14, linear stiffness", "erratum"),
        ("Eq. 14, linear damping", "erratum"),
        ("Eq. 14, nonlinear part", "agrees"),
        ("Eq. 18", "erratum"),
        ("Eq. 19", "definition"),
        ("Eqs. 20-25", "erratum"),
        ("Eqs. 9-10", "notation"),
        ("Eqs. 11 and 14", "notation"),
        ("Eq. 1", "agrees"),
        ("Eq. 2", "agrees"),
    ]:
        assert by_location[location].status == status
    assert any(r.location.startswith("Eq. 11 vs Table 2") for r in rows)
    assert any("entrapped air" in r.note for r in rows if r.status == "note")


def test_errata_markdown_is_current():
    rendered = d.render_errata_markdown()
    assert ERRATA_MD.read_text() == rendered, "run: python -m pendctl.derivation > docs/errata.md"
    table = [line for line in rendered.splitlines() if line.startswith("| E")]
    assert len(table) == len(d.errata_table())
    assert all(line.count(" | ") == 7 for line in table)  # no stray pipes in the cells


# --------------------------------------------------------------------------- LaTeX
def test_latex_helpers_show_the_derived_signs():
    unsteady = r"\frac{n q_{\infty} S_{\mathrm{ref}} C_{N_{\dot{\alpha}}}}{m_{C} L} \dot{\theta}"
    assert "- " + unsteady in d.eq11_latex(eq11_sign=False)
    assert "+ " + unsteady in d.eq11_latex(eq11_sign=True)
    assert d.eq11_latex().endswith("= 0")
    parts = d.eq14_latex(eq11_sign=False)
    assert set(parts) == {"linear", "nonlinear", "nonlinear_cubic", "equation"}
    assert r"- \frac{n q_{\infty} S_{\mathrm{ref}} C_{N_{\alpha}}}{2 m_{C} L}" in parts["linear"]
    assert r"\sin{\left(\theta \right)} - \theta" in parts["nonlinear"]
    coeffs = d.eq19_coefficients_latex()
    assert set(coeffs) == {"b", "k1", "k2", "a1", "a2", "a3", "k", "K3"}
    assert coeffs["a3"].startswith("a_{3} = ")


# ------------------------------------------------------------------------ bad input
def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="params"):
        d.full_rhs_function(5)  # a preset name is a parameter set; a number is not
    with pytest.raises(ValueError, match="state"):
        d.rotational_rhs_function(preset("cdt311"))(0.0, [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="form"):
        d.lyapunov_rate("exact")
