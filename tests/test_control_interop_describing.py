"""python-control interop of the describing function, both ways.

python-control's own describing-function test cases (control/tests/descfcn_test.py:
saturation, friction backlash, relay with hysteresis and its two Nyquist-intersection
cases) run through pendctl's default settings against the analytic describing functions
of Gelb and Vander Velde (1968) and FBS2e Example 10.12, written out here; and pendctl's
rate-dependent parachute element evaluated by python-control through its frozen-frequency
view.
"""

import math

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq, fsolve
from scipy.special import j1

import pendctl
from pendctl.analysis.describing import (
    FrozenFrequencyElement,
    NonlinearElement,
    describing_function,
    describing_function_response,
)
from pendctl.models import rotational_coefficients, rotational_iosys

RTOL = 1e-6  # what the defaults must meet on discontinuous elements


# ------------------------------------------------------------------ analytic references
def _f(x):
    """(2/pi) (asin x + x sqrt(1 - x^2)), clipped to +-1 outside [-1, 1]."""
    x = np.clip(x, -1.0, 1.0)
    return (2 / np.pi) * (np.arcsin(x) + x * np.sqrt(1 - x**2))


def saturation_N(A, ub):
    return np.where(A <= ub, 1.0, _f(ub / np.maximum(A, ub))) + 0j


def backlash_N(A, b):
    real = (1 + _f(1 - b / A)) / 2
    imag = -(2 * b / A - (b / A) ** 2) / np.pi
    return np.where(A <= b / 2, 0.0, real + 1j * imag)


def relay_hysteresis_N(A, b, c):
    return 4 * b / (np.pi * A) * (np.sqrt(1 - (c / A) ** 2) - 1j * c / A)


def assert_rel(actual, expected, rtol):
    actual, expected = np.asarray(actual), np.asarray(expected)
    scale = np.where(np.abs(expected) > 0, np.abs(expected), 1.0)
    err = np.abs(actual - expected) / scale
    assert np.max(err) <= rtol, f"max relative error {np.max(err):.3g} > {rtol:g}"


# python-control's test_describing_function cases (fcn, amin, amax). pendctl takes A > 0,
# so the saturation range starts at its first positive grid point; the elements with memory
# use 12 points of python-control's range instead of 100 to save time.
CASES = [
    ("saturation", lambda: ct.saturation_nonlinearity(1), 0, 10, 100,
     lambda A: saturation_N(A, 1)),
    ("backlash", lambda: ct.friction_backlash_nonlinearity(2), 1, 10, 12,
     lambda A: backlash_N(A, 2)),
    ("relay", lambda: ct.relay_hysteresis_nonlinearity(1, 1), 3, 10, 12,
     lambda A: relay_hysteresis_N(A, 1, 1)),
]  # fmt: skip


@pytest.mark.parametrize("name, make, amin, amax, n, exact", CASES, ids=[c[0] for c in CASES])
def test_python_control_cases_at_default_settings(name, make, amin, amax, n, exact):
    A = np.linspace(amin, amax, n)
    A = A[A > 0]
    # the element's own describing_function method is used by default ...
    assert_rel(describing_function(make(), A), exact(A), 1e-12)
    # ... and the quadrature alone meets RTOL at its defaults (kinks and jumps)
    assert_rel(describing_function(make(), A, try_method=False), exact(A), RTOL)


def test_memoryless_jumps_at_any_phase():
    # a relay switching at x = d: N = 4 sqrt(1 - (d/A)^2) / (pi A), real (b1 only)
    d = 0.37
    element = NonlinearElement(lambda x: np.where(x > d, 1.0, -1.0))
    A = np.linspace(0.4, 6.0, 30)
    N = describing_function(element, A)
    assert_rel(N, 4 * np.sqrt(1 - (d / A) ** 2) / (np.pi * A), RTOL)


def test_own_method_used_and_fallbacks():
    class Labelled:
        """A nonlinearity whose describing function method is deliberately not its own."""

        def __call__(self, x):
            return np.clip(x, -1, 1)

        def _isstatic(self):
            return True

        def describing_function(self, A):
            return 7.0 - 1j * A

    A = np.array([0.5, 2.0, 3.0])
    assert np.array_equal(describing_function(Labelled(), A), 7.0 - 1j * A)
    assert_rel(describing_function(Labelled(), A, try_method=False), saturation_N(A, 1), RTOL)

    class NoMethod(ct.DescribingFunctionNonlinearity):  # python-control's base, no method
        def __call__(self, x):
            return np.clip(x, -1, 1)

    assert_rel(describing_function(NoMethod(), A), saturation_N(A, 1), RTOL)
    # where a method gives NaN (python-control's relay below its threshold) the output
    # never switches: constant, so N = 0, not NaN
    N = describing_function(ct.relay_hysteresis_nonlinearity(1, 1), np.array([0.5, 2.0]))
    assert N[0] == 0 and abs(N[1] - relay_hysteresis_N(2.0, 1, 1)) < 1e-15


# ------------------------------------------------------------------ Nyquist intersections
H_SIMPLE = ct.tf([1], [1, 2, 2, 1])


@pytest.mark.parametrize(
    "try_method", [True, pytest.param(False, marks=pytest.mark.slow)], ids=["method", "numeric"]
)
def test_saturation_intersection(try_method):
    # python-control's case: 8 H crosses the negative real axis at omega = sqrt(2), 8 H = -8/3,
    # so N(A) = 3/8; H alone (-1/3 there) never meets -1/N (<= -1)
    omega, amp = np.logspace(-1, 2, 100), np.linspace(1, 4, 10)
    F = ct.saturation_nonlinearity(1)
    none = describing_function_response(H_SIMPLE, F, amp, omega, try_method=try_method)
    assert len(none) == 0
    resp = describing_function_response(8 * H_SIMPLE, F, amp, omega, try_method=try_method)
    A_exact = brentq(lambda a: saturation_N(a, 1).real - 3 / 8, 1.5, 10, xtol=1e-15)
    ((A0, w0),) = list(resp)
    assert abs(A0 - A_exact) <= RTOL * A_exact and abs(w0 - math.sqrt(2)) <= RTOL * math.sqrt(2)
    # python-control's own check, H(j w) = -1/N(A) to 5 decimals
    assert abs(8 * H_SIMPLE(1j * w0) + 1 / saturation_N(A0, 1)) < 1.5e-5


def backlash_roots(H, seeds):
    """Independent roots of 1 + H(j w) N_backlash(A) = 0 from the given (A, w) seeds."""

    def equations(z):
        r = 1 + H(1j * z[1]) * backlash_N(z[0], 1.0)
        return [r.real, r.imag]

    return sorted(tuple(fsolve(equations, seed, xtol=1e-13)) for seed in seeds)


@pytest.mark.parametrize(
    "try_method", [True, pytest.param(False, marks=pytest.mark.slow)], ids=["method", "numeric"]
)
def test_backlash_multiple_intersections(try_method):
    H = 4 * H_SIMPLE * ct.tf(*ct.pade(5, 4))
    omega, amp = np.logspace(-1, 3, 50), np.linspace(0.6, 5, 50)
    F = ct.friction_backlash_nonlinearity(1)
    theirs = ct.describing_function_response(H, F, amp, omega)
    expected = backlash_roots(H, list(theirs))
    assert len(expected) == 2
    ours = list(describing_function_response(H, F, amp, omega, try_method=try_method))
    assert len(ours) == len(expected)
    for (A0, w0), (A_ref, w_ref) in zip(ours, expected, strict=True):
        assert abs(A0 - A_ref) <= RTOL * A_ref and abs(w0 - w_ref) <= RTOL * w_ref
        assert abs(H(1j * w0) + 1 / backlash_N(A0, 1.0)) < 1.5e-5


# ------------------------------------------------------------------ pendctl for python-control
@pytest.fixture(scope="module")
def loop():
    return pendctl.describing_function_loop("cdt311")


def bessel_N(co, A, w):
    tw = co.tau_s * w
    return co.k_s2 * (2 * j1(A) / A - 1) + 0.75 * co.K3 * A**2 * (1 + tw**2) * (1 + 1j * tw)


def test_frozen_frequency_view_in_python_control(loop, cdt311_describing_function):
    G, n = loop
    co = rotational_coefficients(pendctl.preset("cdt311"))
    A0, w0 = cdt311_describing_function[0]
    view = n.at_frequency(w0)
    assert isinstance(view, FrozenFrequencyElement) and view.omega_rad_s == w0
    A = np.linspace(0.2, 0.36, 9)
    theirs = ct.describing_function(view, A)
    assert np.max(np.abs(theirs - describing_function(n, A, w0)) / np.abs(theirs)) < 1e-9
    assert_rel(theirs, bessel_N(co, A, w0), 1e-9)
    # python-control's harmonic balance with the frozen frequency: the one intersection of
    # G(j w) with -1/N(A, w0) is pendctl's matched-frequency solution (python-control refines
    # with scipy.optimize.minimize, to about 1e-6)
    resp = ct.describing_function_response(G, view, A, np.linspace(0.2, 1.0, 200))
    ((A1, w1),) = list(resp)
    assert abs(A1 - A0) < 1e-5 * A0 and abs(w1 - w0) < 1e-5 * w0
    assert abs(G(1j * w1) + 1 / bessel_N(co, A1, w0)) < 1e-5 * abs(G(1j * w1))


def test_protocol_of_pendctl_elements(loop):
    _, n = loop
    cube = NonlinearElement(lambda x: x**3, name="x^3")
    A = np.array([0.5, 2.0])
    assert_rel(ct.describing_function(cube, A), 0.75 * A**2, 1e-13)  # rate-independent
    with pytest.raises(ValueError, match="at_frequency"):
        ct.describing_function(n, A)  # N depends on omega: no silent NaN
    with pytest.raises(TypeError, match="input rate"):
        ct.describing_function(n.at_frequency(0.5), A, try_method=False)
    with pytest.raises(ValueError, match="cannot evaluate"):
        ct.describing_function(n.at_frequency(0.5), -1)
    with pytest.raises(ValueError, match="omega_rad_s"):
        n.at_frequency(0.0)


def test_transfer_function_is_the_linearised_rotational_model(loop):
    G, n = loop
    params = pendctl.preset("cdt311")
    assert isinstance(G, ct.TransferFunction)
    assert np.array_equal(pendctl.transfer_function("cdt311").den[0][0], G.den[0][0])
    # an independent route: python-control's linearisation of the rotational model about
    # the vertical, whose nonlinear part has no linear term
    lin = ct.linearize(rotational_iosys(params), [0.0, 0.0], [0.0], copy_names=True)
    w = np.array([0.05, 0.3, 0.45, 2.0])
    assert_rel(G(1j * w), np.squeeze(lin(1j * w)), 1e-9)
    assert G.input_labels == lin.input_labels and G.output_labels == lin.output_labels
    assert n.uses_rate and "K3" in n.name
