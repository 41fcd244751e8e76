"""Tests of the generic verified-computation layer (pendctl.certify).

Expected values are independent of the code under test: dense sampling, closed-form
minima and roots, hand-derived eigenvalues and equilibria, simulations with scipy and
high-precision mpmath evaluations.
"""

import math

import mpmath
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from pendctl.certify import (
    BoxTest,
    Enclosure,
    certify_annulus,
    certify_global_asymptotic_stability,
    check_positive_definite,
    check_sign,
    exact_sign_class,
    lie_derivative,
    only_common_zero_is_origin,
    point_sign,
    tail_radius,
)
from pendctl.certify import branch_and_bound as bnb

x, y = sp.symbols("x y", real=True)
R2 = x**2 + y**2


def _grid_range(fn, lo, hi, k=201):
    """Min and max of fn over a k x k grid of the box (a lower bound of the true range)."""
    X, Y = np.meshgrid(np.linspace(lo[0], hi[0], k), np.linspace(lo[1], hi[1], k))
    v = np.broadcast_to(fn(X, Y), X.shape)
    return float(v.min()), float(v.max())


# ------------------------------------------------------------------------------ intervals
@pytest.mark.parametrize(
    "expr",
    [
        x**3 - 2 * x * y + y**2 - sp.Rational(1, 2),
        x**4 * y - 3 * x**2 * y**3 + 7 * y - 1,
        sp.sin(3 * x) * sp.cos(y) + sp.exp(x / 2) - x * y,
    ],
)
def test_enclosure_contains_the_sampled_range(expr):
    """Both evaluators must contain the range; the slack over it shrinks like width^2."""
    enc = Enclosure(expr, (x, y))
    fn = sp.lambdify((x, y), expr, "numpy")
    rng = np.random.default_rng(7)
    for width in (2.0, 0.1, 0.005):
        lo = rng.uniform(-2, 2, size=(25, 2))
        hi = lo + width * rng.uniform(0.2, 1.0, size=(25, 2))
        e_lo, e_hi = enc.enclose_np(lo, hi)
        for i in range(lo.shape[0]):
            g_lo, g_hi = _grid_range(fn, lo[i], hi[i])
            # containment: rounding of the samples themselves is far below 1e-12 relative
            tol = 1e-12 * (1 + abs(g_lo) + abs(g_hi))
            assert e_lo[i] <= g_lo + tol and e_hi[i] >= g_hi - tol
            m_lo, m_hi = enc.enclose_iv(lo[i], hi[i])
            assert m_lo <= g_lo + tol and m_hi >= g_hi - tol
            # tightness of the mean-value form on small boxes: overestimation O(width^2)
            if width <= 0.1:
                assert (e_hi[i] - e_lo[i]) - (g_hi - g_lo) <= 200 * width**2


def test_periodic_functions_reach_their_extrema_inside_the_interval():
    enc = Enclosure(sp.sin(x), (x,))
    lo, hi = enc.enclose_np(np.array([[1.5], [4.6]]), np.array([[1.7], [4.8]]))
    assert hi[0] == 1.0 and lo[1] == -1.0  # pi/2 in [1.5, 1.7], 3 pi/2 in [4.6, 4.8]
    assert lo[0] <= math.sin(1.5) and hi[1] >= math.sin(4.8)


@pytest.mark.parametrize(
    ("value", "sign"),
    [
        (sp.sqrt(2) - sp.Rational(99, 70), -1),  # 99/70 = 1.414285... > sqrt 2 = 1.414213...
        (sp.pi - sp.Rational(355, 113), -1),  # 355/113 = 3.14159292 > pi = 3.14159265
        (sp.E - sp.Rational(2718, 1000), 1),  # e = 2.718281...
        (sp.Rational(-3, 7), -1),
        (sp.Integer(0), 0),
    ],
)
def test_point_sign_of_closed_form_numbers(value, sign):
    assert point_sign(value) == sign


# ------------------------------------------------------------------------ branch and bound
def test_branch_and_bound_proves_a_known_positive_polynomial():
    # (x^2 - y)^2 + y^2 + 1/10: minimum 1/10 at the origin, positive everywhere
    p = sp.expand((x**2 - y) ** 2 + y**2 + sp.Rational(1, 10))
    out = bnb(BoxTest(goal=(Enclosure(p, (x, y)), ">")), [-3.0, -3.0], [3.0, 3.0])
    assert out.proved and out.cover > 0
    assert "mpmath re-check skipped" not in out.note  # every cover box re-checked rigorously


def test_branch_and_bound_refuses_a_sign_changing_polynomial():
    q = R2 - 1  # negative on the open unit disc
    out = bnb(BoxTest(goal=(Enclosure(q, (x, y)), ">")), [-2.0, -2.0], [2.0, 2.0], max_boxes=20_000)
    assert not out.proved
    assert out.note in ("box budget exhausted", "boxes too thin to decide")
    c = out.candidates
    assert c.shape[1] == 2 and np.min(c[:, 0] ** 2 + c[:, 1] ** 2 - 1) < 0  # truly in q < 0


def test_region_constraint_discharges_boxes_outside_it():
    # 1 - x y >= 1/2 on the unit disc (x y <= (x^2 + y^2)/2), but not on the square
    disc = [(Enclosure(R2 - 1, (x, y)), "<=")]
    goal = (Enclosure(1 - x * y, (x, y)), ">")
    assert bnb(BoxTest(region=disc, goal=goal), [-2.0, -2.0], [2.0, 2.0]).proved
    assert not bnb(BoxTest(goal=goal), [-2.0, -2.0], [2.0, 2.0], max_boxes=20_000).proved


# ------------------------------------------------------------------------- sign decisions
def test_exact_sign_classes_of_quadratic_forms():
    pd, _ = exact_sign_class(x**2 - x * y + y**2, (x, y))  # eigenvalues 1/2, 3/2
    assert (pd.sign, pd.strict) == (1, "origin")
    psd, _ = exact_sign_class(sp.expand((x - y) ** 2), (x, y))  # zero on the line x = y
    assert (psd.sign, psd.strict) == (1, "weak")
    indefinite, why = exact_sign_class(x**2 - 3 * x * y + y**2, (x, y))  # det 1 - 9/4 < 0
    assert indefinite is None and "sign change" in " ".join(why)


def test_check_sign_transcendental_by_branch_and_bound():
    # 2 + sin x cos y - x^2/10 >= 2 - 1 - 9/10 = 1/10 on [-3, 3]^2
    f = 2 + sp.sin(x) * sp.cos(y) - x**2 / 10
    v = check_sign(f, [x, y], ">", box=[(-3, 3), (-3, 3)])
    assert v.holds is True and v.method == "interval branch and bound"


def test_check_sign_refutation_is_exact():
    # 1 + sin x - x^2/10 < 0 for large |x| (e.g. x = 5: 1 - 0.9589 - 2.5 < 0)
    f = 1 + sp.sin(x) - x**2 / 10
    v = check_sign(f, [x, y], ">=", box=[(-6, 6), (-1, 1)])
    assert v.holds is False
    px, py = (mpmath.mpf(int(c.p)) / int(c.q) for c in v.counterexample)
    with mpmath.workdps(50):
        assert 1 + mpmath.sin(px) - px**2 / 10 < 0
    assert -6 <= px <= 6 and -1 <= py <= 1


def test_check_sign_leaves_a_tangency_undecided():
    # 1/2 - x y > 0 fails only at the irrational points +-(1, 1)/sqrt 2 of the unit disc
    v = check_sign(sp.Rational(1, 2) - x * y, [x, y], ">", region=[R2 <= 1], box=[(-2, 2), (-2, 2)])
    assert v.holds is not True


def test_positive_definiteness_near_a_second_zero_is_not_claimed():
    V = 1 - sp.cos(x) + y**2 / 2  # zero at (2 pi k, 0)
    assert check_positive_definite(V, [x, y], box=[(-3, 3), (-3, 3)]).holds is True
    assert check_positive_definite(V, [x, y], box=[(-7, 7), (-1, 1)]).holds is not True


# ------------------------------------------------------------------------------ tails and zeros
def test_tail_radius_bounds_the_zero_set():
    h = x**4 + y**4 - 3 * x * y - 5
    R = tail_radius(h, (x, y))
    # on the diagonal h(t, t) = 2 t^4 - 3 t^2 - 5 = 0 at t^2 = 5/2: the zero set reaches 1.58
    assert R >= math.sqrt(2.5)
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, size=(20000, 2))
    pts /= np.max(np.abs(pts), axis=1, keepdims=True)  # surface of the unit cube
    pts *= R * np.exp(rng.uniform(0, math.log(100), size=(20000, 1)))
    vals = pts[:, 0] ** 4 + pts[:, 1] ** 4 - 3 * pts[:, 0] * pts[:, 1] - 5
    assert np.all(vals > 0)


def test_only_equilibrium_of_the_polar_oscillator_is_the_origin():
    # x' = y + x(1 - r^2), y' = -x + y(1 - r^2): x x' + y y' = r^2 (1 - r^2), y x' - x y' = r^2
    f = [y + x * (1 - R2), -x + y * (1 - R2)]
    ok, _ = only_common_zero_is_origin(f, (x, y), -2 * np.ones(2), 2 * np.ones(2))
    assert ok
    # x' = y, y' = x - x^3 has equilibria at (+-1, 0) as well
    ok2, _ = only_common_zero_is_origin([y, x - x**3], (x, y), -2 * np.ones(2), 2 * np.ones(2))
    assert not ok2


def test_polar_oscillator_energy_derivative_and_signs():
    f = [y + x * (1 - R2), -x + y * (1 - R2)]
    vdot = lie_derivative(R2 / 2, f, [x, y])
    assert sp.expand(vdot - R2 * (1 - R2)) == 0
    # away from the cycle r = 1 (on it V_dot = 0 is tangent to the region's boundary)
    sq = [(-3, 3), (-3, 3)]
    outside = check_sign(vdot, [x, y], "<", region=[R2 >= sp.Rational(11, 10)], box=sq)
    inside = check_sign(vdot, [x, y], ">=", region=[R2 <= sp.Rational(9, 10)], box=sq)
    assert outside.holds is True and inside.holds is True


# ------------------------------------------------------------------------------ certificates
def _rayleigh_circle(a):
    """x' = y, y' = -x + (a^2 - r^2) y: V = r^2/2 has V_dot = y^2 (a^2 - r^2); cycle r = a."""
    return [y, -x + (a**2 - R2) * y]


@pytest.mark.parametrize("a", [1, 2])
def test_annulus_certificate_brackets_the_known_limit_cycle(a):
    f = _rayleigh_circle(a)
    cert = certify_annulus(f, R2 / 2, [x, y])
    assert cert.periodic_orbit_certified and cert.globally_attracting
    c = a**2 / 2  # the level of the cycle r = a
    assert cert.c_in_optimal == pytest.approx(c, rel=1e-6)
    assert cert.c_out_optimal == pytest.approx(c, rel=1e-6)
    assert cert.c_in <= c <= cert.c_out and cert.c_out / cert.c_in < 1.05
    assert cert.x1_max_bounds[0] <= a <= cert.x1_max_bounds[1]
    assert cert.x1_min_bounds[0] <= -a <= cert.x1_min_bounds[1]
    # linearisation [[0, 1], [-1, a^2]]: eigenvalues (a^2 +- sqrt(a^4 - 4)) / 2
    disc = complex(a**4 - 4) ** 0.5
    expected = sorted([(a**2 + disc) / 2, (a**2 - disc) / 2], key=lambda z: (z.real, z.imag))
    got = sorted(cert.origin_eigenvalues, key=lambda z: (z.real, z.imag))
    assert np.allclose(got, expected, atol=1e-12)
    # simulation: trajectories from inside and outside end in the certified annulus
    rhs = sp.lambdify((x, y), f, "numpy")
    for start in ([0.1 * a, 0.0], [2.0 * a, 0.0]):
        sol = solve_ivp(lambda t, s: rhs(*s), (0, 60), start, rtol=1e-10, atol=1e-12, max_step=0.05)
        r_end = np.hypot(*sol.y[:, -1])
        assert r_end == pytest.approx(a, abs=1e-3)
        assert cert.c_in <= r_end**2 / 2 <= cert.c_out


def test_annulus_certificate_refuses_rather_than_guesses():
    # van der Pol with its energy: V_dot = (1 - x^2) y^2 > 0 on the unbounded strip |x| < 1,
    # so no level set of V traps the cycle (which exists): not certified, no levels
    vdp = certify_annulus([y, -x + (1 - x**2) * y], R2 / 2, [x, y])
    assert not vdp.periodic_orbit_certified and math.isnan(vdp.c_out)
    # polar oscillator: V_dot = r^2 (1 - r^2) vanishes at the origin, so no inner level
    # with V_dot > 0 exists either
    polar = certify_annulus([y + x * (1 - R2), -x + y * (1 - R2)], R2 / 2, [x, y])
    assert not polar.periodic_orbit_certified
    assert polar.steps[-1][0] == "levels" and polar.steps[-1][1] is False


def test_global_asymptotic_stability_certificate():
    # x' = y, y' = -x - y^3: V_dot = -y^4, and y = 0 is crossed except at the origin
    gas = certify_global_asymptotic_stability([y, -x - y**3], R2 / 2, [x, y])
    assert gas.holds is True and gas.periodic_orbit_excluded
    # anti-damped: V_dot = y^2 >= 0, the origin is a repeller
    bad = certify_global_asymptotic_stability([y, -x + y], R2 / 2, [x, y])
    assert bad.holds is False
