"""Describing-function block: Eqs. 15-18, closed forms, python-control agreement, limit cycles."""

import math

import control as ct
import matplotlib
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, fsolve
from scipy.special import j1

import pendctl
from pendctl.analysis.describing import (
    NonlinearElement,
    as_element,
    cubic_describing_function,
    describing_function,
    describing_function_response,
    fourier_coefficients,
    parachute_describing_function,
    parachute_linear_part,
    parachute_nonlinearity,
)
from pendctl.models import rotational_coefficients

matplotlib.use("Agg")

A_GRID = np.linspace(0.05, 1.2, 13)
W_GRID = np.linspace(0.05, 2.5, 11)


@pytest.fixture(scope="module")
def co():
    return rotational_coefficients(pendctl.preset("cdt311"))


@pytest.fixture(scope="module")
def cdt311_df(cdt311_describing_function):
    return cdt311_describing_function


def rel_err(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b)))


# ------------------------------------------------------------------ conventions (Eqs. 15-18)
def test_eqs_15_to_18_against_adaptive_quadrature():
    # an element with odd and even parts, rate dependence and a transcendental term
    def f(x, x_dot):
        return x**2 * x_dot + np.sin(x) + 0.3 * x * x_dot + 0.1 * x_dot**3

    element = NonlinearElement(f, uses_rate=True)
    for A, w in [(0.4, 0.7), (1.3, 2.0), (2.5, 0.2)]:

        def q(phi, A=A, w=w):
            return f(A * math.sin(phi), A * w * math.cos(phi))

        a1 = quad(lambda p, q=q: q(p) * math.cos(p), -math.pi, math.pi, epsabs=1e-14)[0] / math.pi
        b1 = quad(lambda p, q=q: q(p) * math.sin(p), -math.pi, math.pi, epsabs=1e-14)[0] / math.pi
        N = describing_function(element, A, w)
        assert abs(N - (b1 + 1j * a1) / A) < 1e-12
        assert abs(abs(N) - math.hypot(a1, b1) / A) < 1e-12  # Eq. 17
        assert abs(np.angle(N) - math.atan2(a1, b1)) < 1e-11  # Eq. 18


def test_phasor_convention_gain_differentiator_and_lag():
    gain = NonlinearElement(lambda x: 2.5 * x)
    rate = NonlinearElement(lambda x, x_dot: x_dot, uses_rate=True)
    assert abs(describing_function(gain, 0.7) - 2.5) < 1e-14
    w = np.array([0.3, 1.0, 4.0])
    # a differentiator has N = j omega, as G(j omega) of s: phase +90 deg
    assert np.max(np.abs(describing_function(rate, 0.7, w) - 1j * w)) < 1e-13
    # a linear element with dynamics has N = H(j omega): phase lag for 1/(T s + 1)
    T = 2.0
    N = describing_function(ct.tf([1.0], [T, 1.0]), 1.5, w)
    assert rel_err(N, 1.0 / (1.0 + 1j * w * T)) < 1e-8
    assert np.all(np.angle(N) < 0)


def test_dynamic_nonlinear_element_cubic_then_lag():
    # q = lag(x^3): the fundamental of x^3 is 3/4 A^3 sin, then 1/(s + 1) acts on it
    sys = ct.nlsys(
        lambda t, x, u, p: np.array([-x[0] + u[0] ** 3]),
        lambda t, x, u, p: x,
        inputs=1,
        outputs=1,
        states=1,
    )
    w = np.array([0.5, 2.0])
    N = describing_function(sys, 1.2, w)
    assert rel_err(N, 0.75 * 1.2**2 / (1.0 + 1j * w)) < 1e-8


def test_unsettled_element_warns():
    slow_lag = ct.tf([1.0], [50.0, 1.0])  # transient decays by e^-0.13 per period
    with pytest.warns(RuntimeWarning, match="not periodic"):
        describing_function(slow_lag, 1.0, 1.0, num_points=64, max_periods=4)


# ------------------------------------------------------------------ closed forms
def test_cube_and_rate_cube_closed_forms_on_grid():
    A, w = A_GRID[:, None], W_GRID[None, :]
    cube = NonlinearElement(lambda x: x**3)
    assert rel_err(describing_function(cube, A, w), 0.75 * A**2 + 0 * w) < 1e-12
    for c in (0.3, 3.7):
        rate_cube = NonlinearElement(lambda x, xd, c=c: (x + c * xd) ** 3, uses_rate=True)
        exact = 0.75 * A**2 * (1 + c**2 * w**2) * (1 + 1j * c * w)
        assert rel_err(describing_function(rate_cube, A, w), exact) < 1e-12


def test_parachute_cubic_element_matches_closed_form(co):
    A, w = A_GRID[:, None], W_GRID[None, :]
    numeric = describing_function(parachute_nonlinearity(co, full_sin=False), A, w)
    closed = cubic_describing_function(A, w, k_s2=co.k_s2, K3=co.K3, tau_s=co.tau_s)
    assert numeric.shape == (A_GRID.size, W_GRID.size)
    assert rel_err(numeric, closed) < 1e-9
    # with only the gravity term the closed form is -k/6 * 3/4 A^2 = -k A^2/8
    assert rel_err(
        cubic_describing_function(A_GRID, 1.0, k_s2=co.k_s2, K3=0.0), -co.k_s2 * A_GRID**2 / 8
    ) < (1e-15)


def test_parachute_full_sin_element_matches_bessel_form(co):
    # sin(A sin phi) = 2 sum J_{2m+1}(A) sin((2m+1) phi): the fundamental of sin is 2 J1(A)
    A, w = A_GRID[:, None], W_GRID[None, :]
    tw = co.tau_s * w
    bessel = co.k_s2 * (2 * j1(A) / A - 1) + 0.75 * co.K3 * A**2 * (1 + tw**2) * (1 + 1j * tw)
    assert rel_err(describing_function(parachute_nonlinearity(co), A, w), bessel) < 1e-12


def test_grid_equals_pointwise(co):
    element = parachute_nonlinearity(co)
    grid = describing_function(element, A_GRID[:, None], W_GRID[None, :])
    pointwise = np.array([[describing_function(element, a, w) for w in W_GRID] for a in A_GRID])
    assert np.max(np.abs(grid - pointwise)) < 1e-14
    # an element with memory: each evaluation starts from the same state
    backlash = ct.friction_backlash_nonlinearity(0.8)
    A = np.array([0.3, 0.9, 1.7])
    grid = describing_function(backlash, A[:, None], np.array([0.5, 2.0])[None, :], num_points=256)
    single = [describing_function(backlash, a, num_points=256) for a in A[::-1]][::-1]
    assert np.max(np.abs(grid - np.array(single)[:, None])) < 1e-15


# ------------------------------------------------------------------ python-control agreement
def saturation_df(A, ub=1.0):
    # Gelb and Vander Velde: N = (2/pi) (asin(1/a) + sqrt(1 - 1/a^2)/a), a = A/ub > 1
    a = np.maximum(np.asarray(A, dtype=float) / ub, 1.0)
    return (2 / np.pi) * (np.arcsin(1 / a) + np.sqrt(1 - 1 / a**2) / a)


def test_saturation_agrees_with_python_control_and_closed_form():
    F = ct.saturation_nonlinearity(1.0)
    A = np.array([0.6, 1.05, 1.3, 2.0, 3.7, 10.0])
    ours = describing_function(F, A, num_points=2**14)
    assert rel_err(ours, ct.describing_function(F, A)) < 1e-8  # python-control's closed form
    assert rel_err(ours, saturation_df(A)) < 1e-8
    assert np.max(np.abs(ours.imag)) < 1e-15
    # same phase samples as python-control's time-series quadrature: identical numbers
    ours_100 = describing_function(F, A, num_points=100, try_method=False)
    assert np.max(np.abs(ours_100 - ct.describing_function(F, A, try_method=False))) < 1e-13


def test_backlash_agrees_with_python_control():
    A = np.array([0.55, 0.8, 1.3, 2.0, 5.0])
    ours = describing_function(
        ct.friction_backlash_nonlinearity(1.0), A, num_points=4096, try_method=False
    )
    assert rel_err(ours, ct.describing_function(ct.friction_backlash_nonlinearity(1.0), A)) < 5e-7
    # python-control's numeric path, one amplitude at a time (it carries the state across
    # amplitudes otherwise): the same samples of the settled cycle give the same numbers
    for a, N in zip(A, ours, strict=True):
        theirs = ct.describing_function(
            ct.friction_backlash_nonlinearity(1.0), [a], try_method=False, num_points=4096
        )[0]
        assert abs(N - theirs) < 1e-13


def test_relay_with_hysteresis_agrees_with_python_control():
    F = ct.relay_hysteresis_nonlinearity(1.0, 0.5)
    A = np.array([0.6, 1.0, 2.0])
    ours = describing_function(F, A, num_points=4096, try_method=False)
    # a jump in q: the rectangle rule converges as 1/M only
    assert rel_err(ours, ct.describing_function(F, A)) < 1e-3


def test_saturation_loop_python_control_example():
    # python-control's own example: H = 8/(s^3 + 2 s^2 + 2 s + 1) crosses the negative real
    # axis at omega = sqrt(2), H = -8/3, so N(A) = 3/8; a stable cycle (-1/N leaves the
    # encircled region as A grows).
    H = ct.tf([8], [1, 2, 2, 1])
    resp = describing_function_response(
        H,
        ct.saturation_nonlinearity(1),
        np.linspace(1, 4, 10),
        np.linspace(0.5, 3, 40),
        num_points=2**14,
    )
    A_exact = brentq(lambda a: saturation_df(a) - 3 / 8, 1.5, 10, xtol=1e-14)
    assert len(resp) == 1
    (A0, w0) = resp[0]
    assert abs(A0 - A_exact) < 1e-6 * A_exact
    assert abs(w0 - math.sqrt(2)) < 1e-9
    assert resp.stable is True


# ------------------------------------------------------------------ harmonic balance cases
def van_der_pol(mu, sign=+1):
    """x'' - sign mu (1 - x^2) x' + x = 0 as G = 1/(s^2 - sign mu s + 1), q = sign mu x^2 x'."""
    G = ct.tf([1.0], [1.0, -sign * mu, 1.0])
    element = NonlinearElement(lambda x, xd: sign * mu * x**2 * xd, uses_rate=True)
    return G, element


@pytest.mark.parametrize("mu", [0.2, 1.0, 3.0])
def test_van_der_pol_cycle_is_A2_omega1_stable(mu):
    G, element = van_der_pol(mu)
    resp = describing_function_response(
        G, element, [1.0, 3.0], np.linspace(0.2, 5, 20), A_range=(0.1, 10), omega_range=(0.1, 10)
    )
    assert len(resp) == 1
    sol = resp.solutions[0]
    assert abs(sol.amplitude_rad - 2.0) < 1e-9 and abs(sol.omega_rad_s - 1.0) < 1e-9
    assert abs(sol.period_s - 2 * math.pi) < 1e-8
    assert sol.stable and sol.loeb_determinant > 0
    # q = mu A^3 (cos phi - cos 3 phi)/4: |q3/q1| = 1, no even harmonics;
    # |G(3j)|/|G(j)| = mu / sqrt(64 + 9 mu^2)
    assert abs(sol.harmonic_ratio[1] - 1.0) < 1e-12
    assert np.all(sol.harmonic_ratio[[0, 2, 3]] < 1e-13)
    assert abs(sol.filter_attenuation[1] - mu / math.sqrt(64 + 9 * mu**2)) < 1e-12


def test_reversed_van_der_pol_cycle_is_unstable():
    G, element = van_der_pol(1.0, sign=-1)
    resp = describing_function_response(
        G, element, [1.0, 3.0], np.linspace(0.2, 5, 20), A_range=(0.1, 10), omega_range=(0.1, 10)
    )
    assert len(resp) == 1 and resp[0] == pytest.approx((2.0, 1.0), rel=1e-9)
    assert resp.stable is False and resp.solutions[0].loeb_determinant < 0


def test_cubic_spring_with_third_order_lag_is_unstable():
    # G = K/(s + 1)^3 crosses the real axis at omega = sqrt(3), G = -K/8; N = 3/4 A^2 gives
    # A0 = sqrt(32/(3K)); -1/N moves into the encircled region as A grows: unstable.
    K = 4.0
    G = ct.tf([K], [1, 3, 3, 1])
    resp = describing_function_response(
        G, NonlinearElement(lambda x: x**3), [0.5, 3.0], np.linspace(0.3, 5, 20)
    )
    assert len(resp) == 1
    assert resp[0] == pytest.approx((math.sqrt(32 / (3 * K)), math.sqrt(3)), rel=1e-9)
    assert resp.stable is False


# ------------------------------------------------------------------ the parachute (Fig. 14)
def cubic_matched_solution(co):
    """Independent route: eliminate A via the imaginary part, root the real part in omega."""

    def A2(w):
        return -4 * co.b / (3 * co.K3 * co.tau_s * (1 + co.tau_s**2 * w**2))

    def real_part(w):
        return co.k1 - w**2 - co.k_s2 * A2(w) / 8 + 0.75 * co.K3 * A2(w) * (1 + co.tau_s**2 * w**2)

    w_grid = np.linspace(0.05, 2.0, 400)
    f = real_part(w_grid)
    roots = [brentq(real_part, w_grid[i], w_grid[i + 1], xtol=1e-15) for i in np.flatnonzero(
        np.sign(f[:-1]) != np.sign(f[1:]))]  # fmt: skip
    assert len(roots) == 1
    return math.sqrt(A2(roots[0])), roots[0]


def bessel_residual(co, A, w):
    tw = co.tau_s * w
    N = co.k_s2 * (2 * j1(A) / A - 1) + 0.75 * co.K3 * A**2 * (1 + tw**2) * (1 + 1j * tw)
    return 1 + N / (co.k1 - w**2 + 1j * co.b * w)


def test_parachute_linear_part(co):
    G = parachute_linear_part(pendctl.preset("cdt311"))
    assert isinstance(G, ct.TransferFunction)
    w = np.array([0.1, 0.3, 1.0])
    assert rel_err(G(1j * w), 1 / (co.k1 - w**2 + 1j * co.b * w)) < 1e-14


def test_cdt311_analytic_prediction(co, cdt311_df):
    A_ref, w_ref = cubic_matched_solution(co)
    (analytic,) = cdt311_df.analytic
    assert abs(analytic.amplitude_rad - A_ref) < 1e-9 * A_ref
    assert abs(analytic.omega_rad_s - w_ref) < 1e-9 * w_ref
    # the numeric DF on the cubic-truncated element lands on the same point
    cubic = parachute_describing_function(pendctl.preset("cdt311"), full_sin=False)
    assert len(cubic) == 1 and cubic[0] == pytest.approx((A_ref, w_ref), rel=1e-9)


def test_cdt311_full_sin_prediction(co, cdt311_df):
    assert cdt311_df.A_range == (0.05, 1.0)
    assert len(cdt311_df) == 1 and cdt311_df.stable is True
    A0, w0 = cdt311_df[0]
    assert cdt311_df.amplitude_rad == A0 and cdt311_df.period_s == pytest.approx(2 * math.pi / w0)
    # an independent root of the Bessel closed form
    A_ref, w_ref = fsolve(
        lambda z: [bessel_residual(co, *z).real, bessel_residual(co, *z).imag],
        cubic_matched_solution(co),
        xtol=1e-14,
    )
    assert abs(A0 - A_ref) < 1e-8 * A_ref and abs(w0 - w_ref) < 1e-8 * w_ref
    assert abs(bessel_residual(co, A0, w0)) < 1e-9
    # the sin truncation moves the prediction a little, and the full-sin one is reported
    analytic = cdt311_df.analytic[0]
    assert abs(A0 / analytic.amplitude_rad - 1) < 0.03
    assert abs(w0 / analytic.omega_rad_s - 1) < 0.03
    assert abs(A0 - analytic.amplitude_rad) > 1e-6 * A0
    block = cdt311_df.to_dict()
    assert block["amplitude_rad"] == A0 and block["stable"] is True
    assert block["analytic"]["amplitude_rad"] == analytic.amplitude_rad


def test_printed_eq11_sign_has_no_limit_cycle():
    df = parachute_describing_function(pendctl.preset("cdt311"), eq11_sign=True)
    assert len(df) == 0 and df.analytic == []
    assert math.isnan(df.amplitude_rad) and df.stable is None


def test_plot_fig14(cdt311_df):
    import matplotlib.pyplot as plt

    cplt = cdt311_df.plot()
    ax = cplt.axes[0, 0]
    assert "Re" in ax.get_xlabel() and "Im" in ax.get_ylabel()
    labels = [t.get_text() for t in cplt.legend.get_texts()]
    assert "G(jω)" in labels
    assert any(lab.startswith("A = 0.309") for lab in labels)
    assert any("over A" in lab for lab in labels)
    plt.close(cplt.figure)


# ------------------------------------------------------------------ interface
def test_response_unpacks_like_python_control(cdt311_df):
    (A0, w0), *rest = cdt311_df
    assert rest == [] and (A0, w0) == cdt311_df.intersections[0]
    assert cdt311_df.positions[0] == pytest.approx(-1 / cdt311_df.solutions[0].N, rel=1e-9)
    assert "stable" in repr(cdt311_df)


def test_bad_input_raises_value_error(co):
    element = parachute_nonlinearity(co)
    with pytest.raises(ValueError, match="A"):
        describing_function(element, [0.1, -0.2], 0.5)
    with pytest.raises(ValueError, match="omega"):
        describing_function(element, 0.1)
    with pytest.raises(ValueError, match="omega_range"):
        parachute_describing_function(pendctl.preset("cdt311"), omega_range=(1.0, 0.5))
    with pytest.raises(ValueError, match="num_points"):
        fourier_coefficients(element, 0.1, 0.5, orders=(1, 3), num_points=6)
    with pytest.raises(ValueError, match="F"):
        as_element(ct.tf([[[1]], [[1]]], [[[1, 1]], [[1, 2]]]))
