"""Tests of the honest Lyapunov verifier (pendctl.analysis.lyapunov).

Expected values come from hand derivations (stated next to each test), independent numeric
formulations or simulations, never from the code under test.
"""

import json
import math

import matplotlib
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import pendctl
from pendctl.analysis import lyapunov as ly
from pendctl.models import rotational_coefficients, rotational_rhs

matplotlib.use("Agg")

x, y, z = sp.symbols("x y z", real=True)


def exact_value(expr, point, states=(x, y)):
    return sp.nsimplify(expr).xreplace(dict(zip(states, point, strict=True)))


# ------------------------------------------------------------------------------ textbook
def test_damped_oscillator_energy_is_certified():
    # x'' + 2 zeta x' + x = 0, V = (x^2 + x'^2)/2  =>  V_dot = -2 zeta x'^2 (by hand)
    zeta = sp.Rational(1, 4)
    vdot = ly.lie_derivative((x**2 + y**2) / 2, [y, -x - 2 * zeta * y], [x, y])
    assert sp.expand(vdot - (-2 * zeta * y**2)) == 0
    verdict = ly.check_negative_semidefinite(vdot, [x, y])
    assert verdict.holds is True
    assert verdict.counterexample is None


def test_negative_damping_is_refused_with_an_exact_counterexample():
    zeta = sp.Rational(1, 4)
    vdot = ly.lie_derivative((x**2 + y**2) / 2, [y, -x + 2 * zeta * y], [x, y])
    verdict = ly.check_negative_semidefinite(vdot, [x, y])
    assert verdict.holds is False
    pt = verdict.counterexample
    assert all(isinstance(v, sp.Rational) for v in pt)
    by_hand = 2 * zeta * pt[1] ** 2  # V_dot = +2 zeta x'^2
    assert by_hand > 0
    assert verdict.counterexample_value == by_hand


def test_false_claim_on_nonlinear_system_and_local_truth():
    # x' = -x + y^2, y' = -y, V = x^2 + y^2: V_dot = -2x^2 - 2y^2 (1 - x) (by hand), > 0 for
    # suitable x > 1; but <= 0 wherever x <= 1, e.g. on the box [-1/2, 1/2]^2.
    f = [-x + y**2, -y]
    vdot = ly.lie_derivative(x**2 + y**2, f, [x, y])
    by_hand = -2 * x**2 - 2 * y**2 * (1 - x)
    assert sp.expand(vdot - by_hand) == 0
    verdict = ly.check_negative_semidefinite(vdot, [x, y])
    assert verdict.holds is False
    value = exact_value(by_hand, verdict.counterexample)
    assert value > 0 and verdict.counterexample[0] > 1
    local = ly.check_negative_semidefinite(vdot, [x, y], box=[(-0.5, 0.5), (-0.5, 0.5)])
    assert local.holds is True
    far = ly.check_negative_semidefinite(vdot, [x, y], box=[(0, 3), (0, 3)])
    assert far.holds is False
    assert exact_value(by_hand, far.counterexample) > 0
    assert all(0 <= v <= 3 for v in far.counterexample)


def test_true_claim_beyond_trivial_factorisation():
    # x' = -x^3 + y, y' = -x - y^3, V = x^2 + y^2: V_dot = -2 x^4 - 2 y^4, negative definite
    vdot = ly.lie_derivative(x**2 + y**2, [-(x**3) + y, -x - y**3], [x, y])
    assert sp.expand(vdot + 2 * x**4 + 2 * y**4) == 0
    assert ly.check_negative_definite(vdot, [x, y]).holds is True
    # a binary quartic that no monomial rule decides: positive on the unit circle (sampled
    # independently below), certified by dehomogenisation + Sturm
    form = x**4 - x**3 * y + y**4
    ang = np.linspace(0, 2 * np.pi, 20001)
    assert np.min(np.cos(ang) ** 4 - np.cos(ang) ** 3 * np.sin(ang) + np.sin(ang) ** 4) > 0
    assert ly.check_sign(form, [x, y], ">=").holds is True
    bad = ly.check_sign(x**4 - 3 * x**2 * y**2 + y**4, [x, y], ">=")
    assert bad.holds is False and bad.counterexample_value < 0


@pytest.mark.parametrize(
    "offset, expected", [(sp.Rational(1, 100), True), (-sp.Rational(1, 100), False)]
)
def test_strict_positivity_needing_branch_and_bound(offset, expected):
    # min of x^4 + y^4 - x y over R^2 is -1/8 (AM-GM: x^4 + y^4 >= 2u^2 with u = xy, and
    # 2u^2 - u >= -1/8 at u = 1/4), so x^4 + y^4 - xy + c > 0 everywhere iff c > 1/8.
    c = sp.Rational(1, 8) + offset
    verdict = ly.check_sign(x**4 + y**4 - x * y + c, [x, y], ">")
    assert verdict.holds is expected
    if not expected:
        assert verdict.counterexample_value <= 0


def test_violation_only_far_out_is_found_along_leading_direction():
    # x^4/10^8 - x^2 - y^2 > 0 needs x^2 > 10^8 (by hand); on [-10, 10]^2 it is <= 0
    expr = x**4 / 10**8 - x**2 - y**2
    verdict = ly.check_negative_semidefinite(expr, [x, y])
    assert verdict.holds is False
    assert abs(verdict.counterexample[0]) > 10**4
    assert exact_value(expr, verdict.counterexample) > 0
    assert ly.check_negative_semidefinite(expr, [x, y], box=[(-10, 10)] * 2).holds is True


def test_van_der_pol_energy_is_refused():
    # x'' - mu (1 - x^2) x' + x = 0, V = (x^2 + x'^2)/2: V_dot = mu (1 - x^2) x'^2 (by hand)
    mu = sp.Rational(1, 2)
    vdot = ly.lie_derivative((x**2 + y**2) / 2, [y, mu * (1 - x**2) * y - x], [x, y])
    assert sp.expand(vdot - mu * (1 - x**2) * y**2) == 0
    verdict = ly.check_negative_semidefinite(vdot, [x, y])
    assert verdict.holds is False
    cx, cy = verdict.counterexample
    assert abs(cx) < 1 and cy != 0
    assert mu * (1 - cx**2) * cy**2 == verdict.counterexample_value > 0
    # where |x| >= sqrt(2) the energy does decrease: mu (1 - x^2) <= -mu < 0
    region = ly.check_negative_semidefinite(vdot, [x, y], region=[x**2 >= 2], box=[(-5, 5)] * 2)
    assert region.holds is True


def test_three_dimensional_systems():
    V = x**2 + y**2 + z**2
    # skew coupling cancels: V_dot = -2(x^2 + y^2 + z^2)
    vdot = ly.lie_derivative(V, [-x + y * z, -y - x * z, -z], [x, y, z])
    assert sp.expand(vdot + 2 * V) == 0
    assert ly.check_negative_definite(vdot, [x, y, z]).holds is True
    vdot2 = ly.lie_derivative(V, [-x + y**2, -y + z, -z + x * y], [x, y, z])
    verdict = ly.check_negative_semidefinite(vdot2, [x, y, z])
    assert verdict.holds is False
    hand = 2 * x * (-x + y**2) + 2 * y * (-y + z) + 2 * z * (-z + x * y)
    assert exact_value(hand, verdict.counterexample, (x, y, z)) > 0


def test_positive_definiteness_and_honest_undecided():
    th, w = sp.symbols("theta w", real=True)
    pend = w**2 / 2 + 1 - sp.cos(th)
    assert ly.check_positive_definite(pend, [th, w], box=[(-3, 3), (-3, 3)]).holds is True
    # on [-7, 7] V vanishes at theta = 2 pi, an irrational point: no rational counterexample
    # exists, and no proof either -- the verdict must be undecided, not True
    assert ly.check_positive_definite(pend, [th, w], box=[(-7, 7), (-7, 7)]).holds is None
    assert ly.check_positive_definite(x**2 + y**4, [x, y]).holds is True
    degenerate = ly.check_positive_definite((x - y) ** 2, [x, y])
    assert degenerate.holds is False
    cx, cy = degenerate.counterexample
    assert cx == cy != 0
    assert ly.check_positive_definite(x**2 - y**2, [x, y]).holds is False
    assert ly.check_positive_definite(1 + x**2, [x]).holds is False  # V(0) != 0
    assert ly.check_radially_unbounded(w**2 / 2 + th**4 - sp.cos(th), [th, w]).holds is True
    assert ly.check_radially_unbounded(x**2 / (1 + x**2) + y**2, [x, y]).holds is None


def test_global_asymptotic_stability_of_a_damped_pendulum():
    th, w = sp.symbols("theta w", real=True)
    # theta'' + theta' + theta + theta^3 = 0 with V = w^2/2 + theta^2/2 + theta^4/4
    cert = ly.certify_global_asymptotic_stability(
        [w, -w - th - th**3], w**2 / 2 + th**2 / 2 + th**4 / 4, [th, w]
    )
    assert cert.holds is True and cert.periodic_orbit_excluded


def rayleigh_field(mu):
    return [y, -x + mu * (1 - x**2 - y**2) * y]


@pytest.mark.slow
def test_rayleigh_type_limit_cycle_annulus():
    # x'' - mu (1 - x^2 - x'^2) x' + x = 0: V = r^2/2 has V_dot = mu (1 - r^2) y^2, so the
    # smallest trapping level is c* = 1/2 and the unit circle is the cycle.
    mu = sp.Rational(1, 2)
    cert = ly.certify_annulus(rayleigh_field(mu), (x**2 + y**2) / 2, [x, y])
    assert cert.periodic_orbit_certified
    assert cert.globally_attracting is True
    assert cert.c_out_optimal == pytest.approx(0.5, rel=1e-6)
    assert cert.c_in_optimal == pytest.approx(0.5, rel=1e-6)
    assert cert.c_in <= 0.5 <= cert.c_out
    assert cert.x1_max_bounds[0] < 1.0 < cert.x1_max_bounds[1]
    assert cert.x1_min_bounds[0] < -1.0 < cert.x1_min_bounds[1]
    # simulate: the cycle has max x = 1, inside the certified bracket
    sol = solve_ivp(
        lambda t, s: [s[1], -s[0] + 0.5 * (1 - s[0] ** 2 - s[1] ** 2) * s[1]],
        (0, 60),
        [0.1, 0.0],
        rtol=1e-9,
        atol=1e-12,
        dense_output=True,
    )
    xs = sol.sol(np.linspace(45, 60, 3001))[0]
    assert np.max(xs) == pytest.approx(1.0, abs=1e-3)
    assert cert.x1_max_bounds[0] < np.max(xs) < cert.x1_max_bounds[1]
    assert "Poincare-Bendixson" in cert.certificate


@pytest.mark.slow
def test_no_annulus_when_the_function_cannot_trap():
    # stable focus: V_dot = -y^2/2 <= 0 everywhere, no repelling origin, no inner level
    cert = ly.certify_annulus([y, -x - y / 2], (x**2 + y**2) / 2, [x, y], box=[(-2, 2)] * 2)
    assert cert.periodic_orbit_certified is False
    # van der Pol has a cycle, but V_dot = (1 - x^2) y^2 / 2 > 0 on the whole strip |x| < 1,
    # so no level set of the energy traps it: refused without a box, not certified with one
    vdp = [y, (1 - x**2) * y / 2 - x]
    assert ly.certify_annulus(vdp, (x**2 + y**2) / 2, [x, y]).periodic_orbit_certified is False
    boxed = ly.certify_annulus(vdp, (x**2 + y**2) / 2, [x, y], box=[(-3, 3)] * 2)
    assert boxed.periodic_orbit_certified is False


# ------------------------------------------------------------------------------ parachute
@pytest.fixture(scope="module")
def cdt311(cdt311_params, cdt311_lyapunov):
    return cdt311_params, rotational_coefficients(cdt311_params), cdt311_lyapunov


@pytest.fixture(scope="module")
def cdt311_eq11():
    params = pendctl.preset("cdt311")
    return params, ly.lyapunov_analysis(params, eq11_sign=True)


def test_symbolic_model_matches_the_numerical_model(cdt311):
    params, co, an = cdt311
    model = an.model
    rhs = sp.lambdify(model.states, model.f_full[1], "numpy")
    rng = np.random.default_rng(3)
    for th, thd in rng.uniform(-0.8, 0.8, size=(20, 2)):
        ref = rotational_rhs(0.0, [th, thd], params)[1]
        assert rhs(th, thd) == pytest.approx(ref, rel=1e-11, abs=1e-14)
    for key in ("k2", "a1", "a2", "a3"):  # Eq. 19 coefficients by coefficient matching
        assert float(model.eq19_coefficients[key]) == pytest.approx(getattr(co, key), rel=1e-12)
    # potential of the conservative part (derived by hand):
    # P = k (1 - cos th) - (c CN_alpha / 4) th^2 + K3 th^4 / 4
    P = sp.lambdify(model.states[0], model.potential, "numpy")
    for th in (-0.7, 0.1, 0.3, 1.2):
        hand = (
            co.k_s2 * (1 - math.cos(th)) - co.c_s2 * params.CN_alpha / 4 * th**2 + co.K3 * th**4 / 4
        )
        assert P(th) == pytest.approx(hand, rel=1e-10)


def test_paper_algebra_dropped_terms(cdt311):
    _, co, an = cdt311
    b, k2, k3, a1, a2, a3 = sp.symbols("b k2 k3 a1 a2 a3", real=True)
    th, thd = ly.THETA, ly.THETA_DOT
    # Eq. 25 lacks -k2 a2 theta theta_dot^3 (hand: d/dt of Eq. 22 with k3 = 0 along Eq. 19)
    eq25 = -b * thd**2 - k2 * a1 * th**2 * thd**2 - k2 * a3 * thd**4
    assert sp.expand(an.vdot_eq25 - eq25) == 0
    assert sp.expand(an.dropped_terms - (-k2 * a2 * th * thd**3)) == 0
    assert sp.expand(an.dropped_terms_k3 - (k3 * th * thd - k2 * a2 * th * thd**3)) == 0
    # k3 = k2 a2 thd^2 inside V: Eq. 23 omits d/dt(k3) th^2 / 2 = k2 a2 th^2 thd thdd
    k1 = sp.Symbol("k1", real=True)
    thdd = -b * thd - k1 * th - k2 * th**3 - k2 * a1 * th**2 * thd - k2 * a2 * thd**2 * th
    thdd -= k2 * a3 * thd**3
    assert sp.expand(an.dropped_terms_k3_state - k2 * a2 * th**2 * thd * thdd) == 0
    # full-sin energy (by hand): V_dot = thd^2 (-b - K3 tau (alpha^2 + alpha th + th^2)),
    # alpha = th + tau thd, i.e. thd^2 (-b - K3 tau (3 th^2 + 3 tau th thd + tau^2 thd^2))
    R = sp.Rational
    tau, K3, bb = R(co.tau_s), R(co.K3), R(co.b)
    hand = thd**2 * (-bb - K3 * tau * (3 * th**2 + 3 * tau * th * thd + tau**2 * thd**2))
    assert sp.expand(an.energy_vdot - hand) == 0


def test_paper_claim_refused_for_cdt311(cdt311):
    _, co, an = cdt311
    assert co.b < 0
    assert an.paper_claim_holds is False
    assert an.vdot_negative_semidefinite is False
    th, thd = an.counterexample
    # V_dot of Eq. 22 (k3 = 0) along Eq. 19, coded by hand from the Eq. 14 numbers
    K3, tau = co.K3, co.tau_s
    vdot = (
        -co.b * thd**2
        - 3 * tau * K3 * th**2 * thd**2
        - 3 * tau**2 * K3 * th * thd**3
        - tau**3 * K3 * thd**4
    )
    assert vdot > 1e-4
    assert an.eq25_verdict.holds is False  # Eq. 25 as printed is not <= 0 either
    assert an.k3_state_verdict.holds is False
    assert an.paper_V_verdict.holds is True  # Eq. 22 itself is positive definite


def independent_levels(co, params, n=200001):
    """Max and min of the energy on the ellipse Q = -b (where V_dot changes sign)."""
    K3, tau, b = co.K3, co.tau_s, co.b
    M = K3 * tau * np.array([[3.0, 1.5 * tau], [1.5 * tau, tau**2]])
    L = np.linalg.cholesky(M)
    ang = np.linspace(0, 2 * np.pi, n)
    u = np.sqrt(-b) * np.stack([np.cos(ang), np.sin(ang)])
    th, thd = np.linalg.solve(L.T, u)  # x' M x = |u|^2 = -b
    P = co.k_s2 * (1 - np.cos(th)) - co.c_s2 * params.CN_alpha / 4 * th**2 + K3 * th**4 / 4
    V = 0.5 * thd**2 + P
    return V.max(), V.min()


def test_cdt311_trapping_annulus_and_limit_cycle(cdt311):
    params, co, an = cdt311
    assert an.periodic_orbit_certified is True
    assert an.globally_attracting is True
    c_max, c_min = independent_levels(co, params)
    cert = an.annulus
    assert cert.c_out_optimal == pytest.approx(c_max, rel=1e-6)
    assert cert.c_in_optimal == pytest.approx(c_min, rel=1e-6)
    assert an.trapping_level >= c_max and an.inner_level <= c_min
    assert an.inner_level > 0
    # simulate the rotational model; the cycle's max |theta| lies in the certified bracket
    sol = solve_ivp(
        lambda t, s: rotational_rhs(t, s, params),
        (0.0, 400.0),
        [0.05, 0.0],
        rtol=1e-9,
        atol=1e-11,
        dense_output=True,
    )
    theta, theta_dot = sol.sol(np.linspace(300.0, 400.0, 20001))
    amplitude = 0.5 * (theta.max() - theta.min())
    assert amplitude == pytest.approx(0.30, abs=0.01)
    lo, hi = an.annulus_theta_bounds_rad
    assert lo < np.max(np.abs(theta)) < hi
    # the settled trajectory stays in the annulus {c_in <= V <= c*}
    P = co.k_s2 * (1 - np.cos(theta)) - co.c_s2 * params.CN_alpha / 4 * theta**2
    V = 0.5 * theta_dot**2 + P + co.K3 * theta**4 / 4
    assert an.inner_level <= V.min() and V.max() <= an.trapping_level


def test_cdt311_json_and_plot(cdt311):
    _, _, an = cdt311
    d = json.loads(json.dumps(an.to_dict()))
    for key in (
        "paper_claim_holds",
        "vdot_negative_semidefinite",
        "counterexample",
        "trapping_level",
        "periodic_orbit_certified",
    ):
        assert key in d
    assert d["paper_claim_holds"] is False and d["periodic_orbit_certified"] is True
    assert d["trapping_level"] == pytest.approx(an.trapping_level)
    assert len(d["counterexample"]) == 2
    ax = an.plot(trajectory=np.array([[0.3, 0.0], [0.0, 0.1], [-0.3, 0.0]])).axes[0, 0]
    assert ax.get_xlabel() == "theta [rad]" and ax.get_ylabel() == "theta_dot [rad/s]"
    assert len(ax.get_legend().get_texts()) >= 3


def test_eq11_sign_origin_globally_stable(cdt311_eq11):
    params, an = cdt311_eq11
    assert rotational_coefficients(params, eq11_sign=True).b > 0
    # V_dot <= 0 now holds, yet the conclusion (a stable limit cycle) fails: V proves the
    # origin globally asymptotically stable and rules out every periodic orbit
    assert an.vdot_negative_semidefinite is True
    assert an.paper_claim_holds is False
    assert an.origin_globally_asymptotically_stable is True
    assert an.stability.periodic_orbit_excluded
    assert an.periodic_orbit_certified is False and an.trapping_level == 0.0
    sol = solve_ivp(
        lambda t, s: rotational_rhs(t, s, params, eq11_sign=True),
        (0.0, 200.0),
        [0.6, 0.0],
        rtol=1e-9,
        atol=1e-12,
    )
    assert np.max(np.abs(sol.y[0][-50:])) < 1e-3


# ------------------------------------------------------------------------------ bad input
def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="sense"):
        ly.check_sign(x, [x], "<>")
    with pytest.raises(ValueError, match="free symbols"):
        ly.check_negative_semidefinite(x + z, [x, y])
    with pytest.raises(ValueError, match="states"):
        ly.certify_annulus([y, -x, z], x**2, [x, y, z])
    with pytest.raises(ValueError, match="box"):
        ly.check_sign(x, [x, y], "<=", box=[(0, 1)])
    with pytest.raises(ValueError, match="f:"):
        ly.lie_derivative(x**2, [y], [x, y])
    with pytest.raises(ValueError, match="params"):
        ly.lyapunov_analysis({"CN_alpha": 0.4})
