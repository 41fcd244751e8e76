"""Describing-function analysis of the pendulum mode (paper Sec. IV.B, Eqs. 8-18).

The loop of Fig. 13: a linear part G(s) with the nonlinear element n in its feedback
path, theta = G(s) (-q), q = n(theta, theta_dot). With the Eq. 14 split of the rotational
model,

    theta_ddot + b theta_dot + k1 theta + n(theta, theta_dot) = 0,
    G(s) = 1 / (s^2 + b s + k1),
    n(theta, theta_dot) = k (sin theta - theta) + K3 (theta + tau theta_dot)^3,

a limit cycle theta = A sin(omega t) (Eq. 8) solves 1 + G(j omega) N(A, omega) = 0 (Eq. 9).
The nonlinearity depends on theta_dot, so N depends on omega and only the intersection of
G(j omega) with -1/N(A, omega) *at the same omega* is a prediction (Eq. 10).

Complex convention (the paper's Eqs. 15-18 and python-control's): for the input
x(t) = A sin(omega t) the fundamental of the output is q1(t) = b1 sin(omega t) + a1 cos(omega t),
and

    N(A, omega) = (b1 + j a1) / A,   |N| = sqrt(a1^2 + b1^2) / A,   arg N = atan2(a1, b1),

so that q1(t) = Im(A N e^{j omega t}): the same phasor convention as G(j omega) for a linear
element (a pure differentiator q = x_dot has N = j omega; a lag has arg N < 0).

Elements (see :func:`as_element`):

* memoryless q = f(x) or q = f(x, x_dot), evaluated on whole (A, omega, phase) grids at once;
  one period of a uniform M-point phase grid with the rectangle rule, exact for trigonometric
  polynomials of degree < M and spectrally accurate for smooth periodic integrands (a kink in
  f costs O(M^-2), a jump O(M^-1));
* python-control nonlinearities with memory (backlash, relay with hysteresis; any callable
  whose ``_isstatic()`` is False), advanced sample by sample;
* input/output systems with internal dynamics (:class:`control.NonlinearIOSystem`,
  :class:`control.StateSpace`, :class:`control.TransferFunction`), integrated with the exact
  sinusoid as input.

Elements with memory are run period after period until the output is periodic, and the last
two periods give the Fourier integrals, as the paper does.
"""

from __future__ import annotations

import copy
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.validation import require_positive_array
from ..models import RotationalCoefficients, rotational_coefficients
from ..params import Parameters

__all__ = [
    "NonlinearElement",
    "DynamicElement",
    "as_element",
    "fourier_coefficients",
    "describing_function",
    "cubic_describing_function",
    "parachute_nonlinearity",
    "parachute_linear_part",
    "analytic_limit_cycle",
    "loeb_determinant",
    "LimitCyclePrediction",
    "DescribingFunctionResponse",
    "describing_function_response",
    "parachute_describing_function",
]

# Elements per chunk of the (points, phase) arrays of the memoryless path: 8 MB per float array.
_CHUNK_ELEMENTS = 2**20
_DEFAULT_POINTS = {"memoryless": 256, "sequential": 1024, "dynamic": 256}
_HARMONIC_ORDERS = (2, 3, 4, 5)


# --------------------------------------------------------------------------------------------
# Elements
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class NonlinearElement:
    """A nonlinear element q = f(x) or q = f(x, x_dot) for describing-function analysis.

    Parameters
    ----------
    func : callable
        ``func(x)`` or, with ``uses_rate``, ``func(x, x_dot)``.
    uses_rate : bool
        True if the output depends on x_dot; N then depends on omega.
    memoryless : bool
        False for an element with internal state (hysteresis, backlash): ``func`` is then
        called on scalars in time order and each evaluation starts from a deep copy of it.
    vectorized : bool
        True if a memoryless ``func`` accepts numpy arrays element-wise.
    num_points : int, optional
        Phase samples per period this element needs (None: the module default).
    name : str
        Label for plots and reprs.

    Examples
    --------
    >>> cubic = NonlinearElement(lambda x: x**3, name="x^3")
    >>> round(float(describing_function(cubic, 2.0).real), 12)   # 3/4 A^2
    3.0
    """

    func: Callable
    uses_rate: bool = False
    memoryless: bool = True
    vectorized: bool = True
    num_points: int | None = None
    name: str = "n"

    def __call__(self, x, x_dot=None):
        return self.func(x, x_dot) if self.uses_rate else self.func(x)


@dataclass(frozen=True)
class DynamicElement:
    """An element with internal dynamics: a SISO python-control input/output system.

    The state is integrated (``scipy.integrate.solve_ivp``, DOP853) with the exact input
    x(t) = A sin(omega t) from ``initial_state`` (zero by default) until the output is periodic.

    Parameters
    ----------
    sys : control.NonlinearIOSystem or control.StateSpace
        One input (x), one output (q).
    initial_state : array_like, optional
        State at t = 0; zeros if None.
    rtol, atol : float
        Integration tolerances.
    name : str
        Label.
    """

    sys: Any
    initial_state: np.ndarray | None = None
    rtol: float = 1e-11
    atol: float = 1e-13
    name: str = "dynamic element"

    uses_rate = True  # the response of a dynamic element depends on omega
    memoryless = False
    num_points = None


def _probe_vectorized(func) -> bool:
    probe = np.linspace(-0.5, 0.5, 6).reshape(2, 3)
    try:
        out = np.asarray(func(probe), dtype=float)
    except Exception:  # any failure on an array means "call it on scalars"
        return False
    return out.shape == probe.shape


def as_element(F, *, uses_rate=None, memoryless=None, num_points=None, name=None):
    """Wrap ``F`` as an element for :func:`describing_function`.

    Parameters
    ----------
    F : NonlinearElement, DynamicElement, control.InputOutputSystem or callable
        A callable of x only is taken python-control style: memoryless unless it has an
        ``_isstatic()`` method returning False (python-control's backlash and relay with
        hysteresis). Unlike :func:`control.describing_function`, a plain function without
        ``_isstatic`` is assumed memoryless; pass ``memoryless=False`` otherwise.
        A SISO input/output system with states becomes a :class:`DynamicElement`; one
        without states a memoryless element.
    uses_rate, memoryless, num_points, name : optional
        Override what is inferred from ``F``.

    Returns
    -------
    NonlinearElement or DynamicElement
    """
    if isinstance(F, NonlinearElement | DynamicElement):
        return F
    import control as ct

    if isinstance(F, ct.InputOutputSystem):
        if F.ninputs != 1 or F.noutputs != 1:
            raise ValueError(
                f"F: element must be SISO, got {F.ninputs} inputs, {F.noutputs} outputs"
            )
        sys = ct.ss(F) if isinstance(F, ct.TransferFunction) else F
        if sys.nstates == 0:

            def static_output(x, _sys=sys):
                return float(np.squeeze(_sys.output(0.0, np.zeros(0), np.atleast_1d(x))))

            return NonlinearElement(
                static_output, vectorized=False, num_points=num_points, name=name or sys.name
            )
        return DynamicElement(sys, name=name or sys.name)
    if not callable(F):
        raise ValueError(
            f"F: expected a callable or an input/output system, got {type(F).__name__}"
        )
    if memoryless is None:
        memoryless = bool(F._isstatic()) if hasattr(F, "_isstatic") else True
    uses_rate = bool(uses_rate)
    vectorized = memoryless and not uses_rate and _probe_vectorized(F)
    return NonlinearElement(
        F,
        uses_rate=uses_rate,
        memoryless=memoryless,
        vectorized=vectorized,
        num_points=num_points,
        name=name or getattr(F, "__name__", type(F).__name__),
    )


def _kind(element) -> str:
    if isinstance(element, DynamicElement):
        return "dynamic"
    return "memoryless" if element.memoryless else "sequential"


# --------------------------------------------------------------------------------------------
# Fourier coefficients of the element output
# --------------------------------------------------------------------------------------------
def _phase_grid(num_points):
    phase = 2.0 * np.pi * np.arange(num_points) / num_points
    return np.sin(phase), np.cos(phase)


def _coefficients_from_samples(q, periods, orders):
    """b_k + j a_k from samples of ``periods`` whole periods (last axis), rectangle rule."""
    n = q.shape[-1]
    spectrum = np.fft.rfft(q, axis=-1)
    # rfft bin c = (n/2)(a_k - j b_k) for the harmonic k (bin k * periods), so b + j a = 2j c/n.
    return 2j * spectrum[..., periods * np.asarray(orders)] / n


def _memoryless_coefficients(element, A, omega, orders, num_points):
    sin_p, cos_p = _phase_grid(num_points)
    out = np.empty((A.size, len(orders)), dtype=complex)
    rows = max(1, _CHUNK_ELEMENTS // num_points)
    func = element.func if element.vectorized else np.vectorize(element.func, otypes=[float])
    for start in range(0, A.size, rows):
        a = A[start : start + rows, None]
        x = a * sin_p
        if element.uses_rate:
            q = func(x, (a * omega[start : start + rows, None]) * cos_p)
        else:
            q = func(x)
        q = np.broadcast_to(np.asarray(q, dtype=float), x.shape)
        out[start : start + rows] = _coefficients_from_samples(q, 1, orders)
    return out


def _periodic_output(next_period, num_points, settle_periods, max_periods, settle_rtol, where):
    """Run ``next_period()`` until the output repeats; return the last two periods."""
    periods = [next_period()]
    for count in range(2, max_periods + 1):
        periods.append(next_period())
        if count < settle_periods + 2:
            continue
        last, previous = (_coefficients_from_samples(p, 1, (1,))[0] for p in periods[-2:])
        if abs(last - previous) <= settle_rtol * max(abs(last), 1e-300):
            break
    else:
        warnings.warn(
            f"describing_function: output not periodic after {max_periods} periods at {where}",
            RuntimeWarning,
            stacklevel=4,
        )
    return np.concatenate(periods[-2:])


def _sequential_coefficients(element, a, w, orders, num_points, settle):
    func = copy.deepcopy(element.func)  # every evaluation starts from the same element state
    sin_p, cos_p = _phase_grid(num_points)
    x, x_dot = a * sin_p, a * w * cos_p

    def next_period():
        if element.uses_rate:
            return np.array(
                [float(np.squeeze(func(xi, vi))) for xi, vi in zip(x, x_dot, strict=True)]
            )
        return np.array([float(np.squeeze(func(xi))) for xi in x])

    q = _periodic_output(next_period, num_points, *settle, where=f"A={a:g}, omega={w:g}")
    return _coefficients_from_samples(q, 2, orders)


def _dynamic_coefficients(element, a, w, orders, num_points, settle):
    from scipy.integrate import solve_ivp

    sys = element.sys
    period = 2.0 * np.pi / w
    state = (
        np.zeros(sys.nstates)
        if element.initial_state is None
        else np.asarray(element.initial_state, dtype=float).reshape(sys.nstates)
    )
    clock = {"t0": 0.0, "state": state}

    def rhs(t, s):
        return np.asarray(sys.dynamics(t, s, np.array([a * math.sin(w * t)])), dtype=float)

    def next_period():
        t0 = clock["t0"]
        t_eval = t0 + period * np.arange(num_points) / num_points
        sol = solve_ivp(
            rhs,
            (t0, t0 + period),
            clock["state"],
            method="DOP853",
            t_eval=t_eval,
            dense_output=True,
            rtol=element.rtol,
            atol=element.atol,
        )
        if not sol.success:
            raise RuntimeError(f"describing_function: integration failed ({sol.message})")
        clock["t0"], clock["state"] = t0 + period, sol.sol(t0 + period)
        return np.array(
            [
                float(np.squeeze(sys.output(t, sol.y[:, i], np.array([a * math.sin(w * t)]))))
                for i, t in enumerate(t_eval)
            ]
        )

    q = _periodic_output(next_period, num_points, *settle, where=f"A={a:g}, omega={w:g}")
    return _coefficients_from_samples(q, 2, orders)


def fourier_coefficients(
    F,
    A,
    omega=None,
    orders=(1,),
    *,
    num_points=None,
    settle_periods=2,
    max_periods=60,
    settle_rtol=1e-10,
):
    """Complex Fourier coefficients b_k + j a_k of the element output for x = A sin(omega t).

    ``q(t) = a0/2 + sum_k Im((b_k + j a_k) e^{j k omega t})``, i.e.
    a_k = (1/pi) int q cos(k phi) dphi and b_k = (1/pi) int q sin(k phi) dphi over a period
    (Eqs. 15-16 for k = 1).

    Parameters
    ----------
    F : element or callable
        Anything :func:`as_element` accepts.
    A : array_like
        Input amplitude(s), > 0.
    omega : array_like, optional
        Input frequency(ies), rad/s, > 0; broadcast against ``A``. Needed only if the element
        depends on the input rate or has dynamics.
    orders : sequence of int
        Harmonic orders k >= 1.
    num_points : int, optional
        Phase samples per period (default: the element's hint, else 256 for memoryless
        and dynamic elements and 1024 for sequential ones). Must exceed 2 max(orders).
    settle_periods : int
        Periods run before the two that are used (elements with memory).
    max_periods : int
        Give up (with a RuntimeWarning) if the output is not periodic by then.
    settle_rtol : float
        Relative change of the fundamental between consecutive periods taken as periodic.

    Returns
    -------
    ndarray of complex
        Shape ``broadcast(A, omega).shape + (len(orders),)``.
    """
    element = as_element(F)
    orders = tuple(int(k) for k in np.atleast_1d(orders))
    if not orders or min(orders) < 1:
        raise ValueError("orders: harmonic orders must be integers >= 1")
    kind = _kind(element)
    if num_points is None:
        num_points = element.num_points or _DEFAULT_POINTS[kind]
    num_points = int(num_points)
    if num_points <= 2 * max(orders):
        raise ValueError(f"num_points must exceed 2*max(orders) = {2 * max(orders)}")
    A = require_positive_array("A", A, what="amplitudes")
    if omega is None:
        if element.uses_rate:
            raise ValueError("omega is required: the element depends on the input rate")
        omega = np.ones(())
    omega = require_positive_array("omega", omega, what="frequencies")
    A_b, w_b = np.broadcast_arrays(A, omega)
    shape = A_b.shape
    A_flat, w_flat = A_b.ravel(), w_b.ravel()

    if not element.uses_rate:
        # Rate-independent: the output over a phase period does not depend on omega.
        A_unique, inverse = np.unique(A_flat, return_inverse=True)
        A_eval, w_eval = A_unique, np.ones_like(A_unique)
    else:
        A_eval, w_eval, inverse = A_flat, w_flat, None

    if kind == "memoryless":
        coef = _memoryless_coefficients(element, A_eval, w_eval, orders, num_points)
    else:
        evaluate = _sequential_coefficients if kind == "sequential" else _dynamic_coefficients
        settle = (int(settle_periods), int(max_periods), float(settle_rtol))
        coef = np.array(
            [
                evaluate(element, a, w, orders, num_points, settle)
                for a, w in zip(A_eval, w_eval, strict=True)
            ]
        ).reshape(A_eval.size, len(orders))
    if inverse is not None:
        coef = coef[inverse.ravel()]
    return coef.reshape(shape + (len(orders),))


def describing_function(F, A, omega=None, *, num_points=None, **settle):
    """Numeric describing function N(A, omega) = (b1 + j a1)/A of Eqs. 15-18.

    Parameters
    ----------
    F : element or callable
        Anything :func:`as_element` accepts (e.g. :func:`parachute_nonlinearity`,
        ``control.saturation_nonlinearity(1)``, ``control.friction_backlash_nonlinearity(1)``).
    A : array_like
        Amplitude(s) of the input x = A sin(omega t), > 0.
    omega : array_like, optional
        Frequency(ies), rad/s, broadcast against ``A`` (e.g. ``A[:, None]`` and
        ``omega[None, :]`` for a grid). Not needed for elements that ignore the input rate.
    num_points : int, optional
        Phase samples per period (see :func:`fourier_coefficients`).
    **settle
        ``settle_periods``, ``max_periods``, ``settle_rtol`` for elements with memory.

    Returns
    -------
    complex or ndarray of complex
        N with the shape of ``broadcast(A, omega)``; ``abs(N)`` is Eq. 17 and ``np.angle(N)``
        = atan2(a1, b1) is Eq. 18.

    Examples
    --------
    >>> import control as ct
    >>> N = describing_function(ct.saturation_nonlinearity(1), [0.5, 2.0], num_points=4096)
    >>> np.round(N.real, 6)
    array([1.      , 0.608998])
    >>> rate = NonlinearElement(lambda x, x_dot: x_dot, uses_rate=True)
    >>> complex(np.round(describing_function(rate, 1.0, 3.0), 12))   # a differentiator: j omega
    3j
    """
    A_arr = np.asarray(A, dtype=float)
    coef = fourier_coefficients(F, A_arr, omega, (1,), num_points=num_points, **settle)[..., 0]
    N = coef / A_arr
    return N[()] if N.ndim == 0 else N


# --------------------------------------------------------------------------------------------
# The parachute element, its closed form and the linear part
# --------------------------------------------------------------------------------------------
def _rotational(params_or_coefficients, eq11_sign=False) -> RotationalCoefficients:
    if isinstance(params_or_coefficients, RotationalCoefficients):
        return params_or_coefficients
    if not isinstance(params_or_coefficients, Parameters):
        raise ValueError("params: expected a Parameters or RotationalCoefficients object")
    return rotational_coefficients(params_or_coefficients, eq11_sign)


def cubic_describing_function(A, omega, *, k_s2=0.0, K3=1.0, tau_s=0.0):
    """Closed-form N(A, omega) of n = -k theta^3/6 + K3 (theta + tau theta_dot)^3.

    With theta = A sin(phi), alpha = theta + tau theta_dot = A (sin phi + tau omega cos phi)
    = R sin(phi + psi), R = A sqrt(1 + tau^2 omega^2), tan psi = tau omega. The fundamental of
    sin^3 is 3/4 sin, so alpha^3 -> 3/4 R^3 sin(phi + psi) and

        N = -k/6 * 3/4 A^2 + K3 * 3/4 A^2 (1 + tau^2 omega^2)(1 + j tau omega)
          = -k A^2/8 + 3/4 K3 A^2 (1 + tau^2 omega^2)(1 + j tau omega),

    using R e^{j psi} / A = 1 + j tau omega. This is the parachute element with sin theta
    truncated at cubic order (Eq. 14 as printed); the defaults give theta^3 -> 3/4 A^2.

    Parameters
    ----------
    A, omega : array_like
        Amplitude (rad) and frequency (rad/s), broadcast together.
    k_s2, K3, tau_s : float
        Gravity stiffness k (1/s^2), coefficient of alpha^3 (1/s^2) and R_C/V_ss (s).

    Returns
    -------
    complex or ndarray of complex

    Examples
    --------
    >>> complex(cubic_describing_function(2.0, 1.0, K3=1.0, tau_s=1.0))
    (6+6j)
    """
    A = np.asarray(A, dtype=float)
    omega = np.asarray(omega, dtype=float)
    tw = tau_s * omega
    N = -k_s2 * A**2 / 8.0 + 0.75 * K3 * A**2 * (1.0 + tw**2) * (1.0 + 1j * tw)
    return N[()] if N.ndim == 0 else N


def parachute_nonlinearity(params, full_sin=True, eq11_sign=False) -> NonlinearElement:
    """The nonlinear part n(theta, theta_dot) of Eq. 14 as a describing-function element.

    Parameters
    ----------
    params : Parameters or RotationalCoefficients
        Parameter set (or its Eq. 14 coefficients).
    full_sin : bool
        True: k (sin theta - theta) + K3 alpha^3 (the model as simulated); False: sin
        truncated at cubic order, -k theta^3/6 + K3 alpha^3 (the paper's Eq. 14).
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term (changes b only, not n).
    """
    co = _rotational(params, eq11_sign)
    if full_sin:
        func, name = co.nonlinear, "k (sin θ − θ) + K3 (θ + τ θ̇)³"
    else:
        func, name = co.nonlinear_cubic, "−k θ³/6 + K3 (θ + τ θ̇)³"
    # Entire in (theta, theta_dot): with 64 phase samples the aliased harmonics (|J_63(A)| for the
    # sin part; none for the cubic) are below 1e-40 for A < 10 rad.
    return NonlinearElement(func, uses_rate=True, num_points=64, name=name)


def parachute_linear_part(params, eq11_sign=False):
    """G(s) = 1/(s^2 + b s + k1) of Eq. 14 as a :class:`control.TransferFunction`.

    The loop is closed as theta = G(s) (-q), so the characteristic equation is 1 + G N = 0.
    """
    import control as ct

    co = _rotational(params, eq11_sign)
    return ct.tf([1.0], [1.0, co.b, co.k1], inputs="minus_q", outputs="theta_rad", name="G")


def analytic_limit_cycle(params, eq11_sign=False):
    """Matched-frequency DF solution of the cubic-truncated parachute element in closed form.

    1/G + N = k1 - w^2 + j b w - k A^2/8 + 3/4 K3 A^2 (1 + tau^2 w^2)(1 + j tau w) = 0.
    The imaginary part fixes the angle-of-attack amplitude R^2 = A^2 (1 + tau^2 w^2)
    = -4 b / (3 K3 tau); the real part then reads w^2 + k R^2 / (8 (1 + tau^2 w^2))
    = k1 - b/tau =: c, a quadratic in u = w^2:

        tau^2 u^2 + (1 - tau^2 c) u + k R^2/8 - c = 0.

    Returns
    -------
    list of (amplitude_rad, omega_rad_s)
        Positive roots, by increasing amplitude; empty if there is none (e.g. b >= 0).
    """
    co = _rotational(params, eq11_sign)
    k, b, k1, K3, tau = co.k_s2, co.b, co.k1, co.K3, co.tau_s
    if K3 == 0.0 or tau <= 0.0:
        return []
    R2 = -4.0 * b / (3.0 * K3 * tau)
    if not R2 > 0.0:
        return []
    c = k1 - b / tau
    roots = np.roots([tau**2, 1.0 - tau**2 * c, k * R2 / 8.0 - c])
    out = []
    for u in roots:
        if abs(u.imag) <= 1e-12 * max(1.0, abs(u)) and u.real > 0.0:
            w = math.sqrt(u.real)
            out.append((math.sqrt(R2 / (1.0 + tau**2 * u.real)), w))
    return sorted(out)


# --------------------------------------------------------------------------------------------
# Limit-cycle search and stability
# --------------------------------------------------------------------------------------------
def _frequency_response(H, omega):
    omega = np.asarray(omega, dtype=float)
    values = H(1j * omega.ravel()) if omega.ndim else H(1j * omega[None])
    return np.asarray(values, dtype=complex).reshape(omega.shape)


def _check_siso(H):
    if getattr(H, "ninputs", 1) != 1 or getattr(H, "noutputs", 1) != 1:
        raise ValueError("H: the linear part must be SISO")


def _loop_residual(H, element, num_points, settle):
    """1 + G(j w) N(A, w) at broadcast arrays (A, w); non-finite values become NaN."""

    def residual(A, w):
        A, w = np.broadcast_arrays(np.asarray(A, dtype=float), np.asarray(w, dtype=float))
        r = np.full(A.shape, np.nan, dtype=complex)
        ok = np.isfinite(A) & np.isfinite(w) & (A > 0) & (w > 0)
        if np.any(ok):
            with np.errstate(all="ignore"):
                N = describing_function(element, A[ok], w[ok], num_points=num_points, **settle)
                r[ok] = 1.0 + _frequency_response(H, w[ok]) * N
        return np.where(np.isfinite(r), r, np.nan)

    return residual


def loeb_determinant(residual, A, omega, rel_step=1e-4):
    """Loeb's limit-cycle stability determinant dU/dA dV/dw - dU/dw dV/dA.

    ``residual(A, omega)`` is U + jV = 1 + G(j omega) N(A, omega) (any nonzero analytic
    multiple, such as 1/G + N, has the same sign at a root). Perturb the cycle to
    s = sigma + j omega: dsigma/dA = -(U_A V_w - U_w V_A)/|dH/ds|^2 by the Cauchy-Riemann
    relations, so the cycle is stable (an amplitude excess decays) iff the determinant is
    positive. Central differences with relative steps ``rel_step``.

    Returns
    -------
    float
        The determinant in units of residual^2 / (amplitude rad/s).
    """
    hA, hw = rel_step * A, rel_step * omega
    pts_A = np.array([A + hA, A - hA, A, A])
    pts_w = np.array([omega, omega, omega + hw, omega - hw])
    r = residual(pts_A, pts_w)
    dA = (r[0] - r[1]) / (2.0 * hA)
    dw = (r[2] - r[3]) / (2.0 * hw)
    return float(dA.real * dw.imag - dw.real * dA.imag)


@dataclass(frozen=True)
class LimitCyclePrediction:
    """One matched-frequency solution of 1 + G(j omega) N(A, omega) = 0.

    Attributes
    ----------
    amplitude_rad, omega_rad_s, period_s : float
        A, omega and 2 pi / omega of the predicted cycle x = A sin(omega t).
    stable : bool
        Loeb's criterion (:func:`loeb_determinant` > 0).
    loeb_determinant : float
        The determinant itself.
    residual : float
        |1 + G N| at the solution.
    N : complex
        Describing function at the solution; G(j omega) = -1/N there.
    harmonic_orders : tuple of int
        Orders k of the neglected harmonics (2, 3, 4, 5).
    harmonic_ratio : ndarray
        |q_k| / |q_1| of the element output at the solution.
    filter_attenuation : ndarray
        |G(j k omega)| / |G(j omega)|: how much more the linear part attenuates harmonic k.
    """

    amplitude_rad: float
    omega_rad_s: float
    period_s: float
    stable: bool
    loeb_determinant: float
    residual: float
    N: complex
    harmonic_orders: tuple = _HARMONIC_ORDERS
    harmonic_ratio: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    filter_attenuation: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))

    @property
    def output_harmonic_ratio(self) -> np.ndarray:
        """Estimated |x_k| / |x_1| in the loop: harmonic_ratio * filter_attenuation."""
        return self.harmonic_ratio * self.filter_attenuation

    def to_dict(self) -> dict:
        return {
            "amplitude_rad": self.amplitude_rad,
            "omega_rad_s": self.omega_rad_s,
            "period_s": self.period_s,
            "stable": self.stable,
            "loeb_determinant": self.loeb_determinant,
            "residual": self.residual,
            "harmonics": {
                str(k): {"q_ratio": float(h), "filter_attenuation": float(f)}
                for k, h, f in zip(
                    self.harmonic_orders, self.harmonic_ratio, self.filter_attenuation, strict=True
                )
            },
        }

    def __repr__(self) -> str:
        tag = "stable" if self.stable else "unstable"
        return (
            f"LimitCyclePrediction(A={self.amplitude_rad:.6g} rad, omega={self.omega_rad_s:.6g}"
            f" rad/s, T={self.period_s:.6g} s, {tag}, |q3/q1|={self.harmonic_ratio[1]:.3g},"
            f" |G3/G1|={self.filter_attenuation[1]:.3g})"
        )


def _prediction(H, residual, harmonics, A, w, rel_step=1e-4) -> LimitCyclePrediction:
    det = loeb_determinant(residual, A, w, rel_step)
    r = residual(np.array([A]), np.array([w]))[0]
    N = (-1.0 / _frequency_response(H, np.array([w]))[0]) * (1.0 - r)  # N from 1 + G N = r
    coef = harmonics(A, w)
    G = _frequency_response(H, np.array(_HARMONIC_ORDERS, dtype=float) * w)
    G1 = abs(_frequency_response(H, np.array([w]))[0])
    with np.errstate(all="ignore"):
        return LimitCyclePrediction(
            amplitude_rad=float(A),
            omega_rad_s=float(w),
            period_s=2.0 * math.pi / w,
            stable=bool(det > 0.0),
            loeb_determinant=det,
            residual=float(abs(r)),
            N=complex(N),
            harmonic_ratio=np.abs(coef[1:]) / abs(coef[0]),
            filter_attenuation=np.abs(G) / G1,
        )


def _grade(H, element, points, num_points, settle, loeb_step=1e-4):
    """LimitCyclePrediction (Loeb, harmonics) at each (A, omega) of ``points``."""
    residual = _loop_residual(H, element, num_points, settle)
    orders = (1,) + _HARMONIC_ORDERS
    m = max(num_points or element.num_points or 0, 4 * max(orders) + 1)

    def harmonics(a, w):
        return fourier_coefficients(element, a, w, orders, num_points=m, **settle)

    return [_prediction(H, residual, harmonics, a, w, loeb_step) for a, w in points]


def _find_roots(residual, A_range, omega_range, seed_grid, residual_tol, dedup_rtol):
    """All roots of residual(A, w) = 0 in the box, from seeds at local minima of |residual|."""
    from scipy.optimize import root

    lo = np.log([A_range[0], omega_range[0]])
    hi = np.log([A_range[1], omega_range[1]])
    nA, nw = seed_grid
    # cell centres in log space, so no seed sits on the box edge
    uA = lo[0] + (hi[0] - lo[0]) * (np.arange(nA) + 0.5) / nA
    uw = lo[1] + (hi[1] - lo[1]) * (np.arange(nw) + 0.5) / nw
    mag = np.abs(residual(np.exp(uA)[:, None], np.exp(uw)[None, :]))
    mag = np.where(np.isfinite(mag), mag, np.inf)
    padded = np.pad(mag, 1, constant_values=np.inf)
    neighbours = np.stack(
        [
            padded[1 + di : 1 + di + nA, 1 + dj : 1 + dj + nw]
            for di in (-1, 0, 1)
            for dj in (-1, 0, 1)
        ]
    )
    is_min = np.isfinite(mag) & (mag <= neighbours.min(axis=0))
    order = np.argsort(mag[is_min])
    seeds = np.argwhere(is_min)[order]

    # Iterates wandering far outside the box (a factor e^4) get a large residual, not an
    # overflow, so the solver backs off or fails there.
    far_lo, far_hi = lo - 4.0, hi + 4.0

    def wandered(z):
        return not (np.all(np.isfinite(z)) and np.all(far_lo <= z) and np.all(z <= far_hi))

    def equations(z):
        if wandered(z):
            return np.array([1e6, 1e6])
        r = residual(np.exp(z[:1]), np.exp(z[1:]))[0]
        return np.array([r.real, r.imag]) if np.isfinite(r) else np.array([1e6, 1e6])

    def jacobian(z, h=1e-6):
        if wandered(z):
            return np.eye(2)
        # central differences in log space, the four stencil points in one vectorised call
        zA = z[0] + np.array([h, -h, 0.0, 0.0])
        zw = z[1] + np.array([0.0, 0.0, h, -h])
        r = residual(np.exp(zA), np.exp(zw))
        if not np.all(np.isfinite(r)):
            return np.eye(2)
        dA, dw = (r[0] - r[1]) / (2 * h), (r[2] - r[3]) / (2 * h)
        return np.array([[dA.real, dw.real], [dA.imag, dw.imag]])

    found: list[tuple[float, float]] = []
    for i, j in seeds:
        sol = root(equations, [uA[i], uw[j]], jac=jacobian, method="hybr", options={"xtol": 1e-14})
        if not np.all(np.isfinite(sol.x)):
            continue
        A, w = np.exp(sol.x)
        r = residual(np.array([A]), np.array([w]))[0]
        if not (np.isfinite(r) and abs(r) <= residual_tol):
            continue
        slack = 1e-9
        if not (
            A_range[0] * (1 - slack) <= A <= A_range[1] * (1 + slack)
            and omega_range[0] * (1 - slack) <= w <= omega_range[1] * (1 + slack)
        ):
            continue
        if any(abs(A - a) <= dedup_rtol * a and abs(w - v) <= dedup_rtol * v for a, v in found):
            continue
        found.append((float(A), float(w)))
    return sorted(found)


def _check_range(name, rng):
    try:
        lo, hi = (float(v) for v in rng)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a (low, high) pair") from None
    if not (0.0 < lo < hi < math.inf):
        raise ValueError(f"{name}: need 0 < low < high, got ({lo:g}, {hi:g})")
    return lo, hi


@dataclass(eq=False)
class DescribingFunctionResponse:
    """Result of a describing-function analysis (python-control's ``*_response`` pattern).

    Iterating gives the intersections as ``(amplitude, omega)`` pairs, as in
    :class:`control.DescribingFunctionResponse`: ``A0, w0 = response[0]``.

    Attributes
    ----------
    G : control.LTI
        The linear part.
    element : NonlinearElement or DynamicElement
        The nonlinear element.
    A : ndarray
        Amplitudes of the plotted -1/N loci.
    omega : ndarray
        Frequencies (rad/s) of the G(j omega) curve and of the loci.
    N : ndarray of complex, shape (len(A), len(omega))
        Describing function on that grid.
    G_vals : ndarray of complex
        G(j omega).
    solutions : list of LimitCyclePrediction
        Matched-frequency roots of 1 + G N = 0 in the search box, by increasing amplitude.
    A_range, omega_range : tuple of float
        The search box.
    analytic : list of LimitCyclePrediction
        Closed-form predictions, if a closed form exists (the cubic-truncated parachute).
    amplitude_rad, omega_rad_s, period_s, stable : float, float, float, bool
        The primary solution: the smallest-amplitude stable one, else the smallest; NaN and
        None if there is no solution.
    """

    G: Any
    element: Any
    A: np.ndarray
    omega: np.ndarray
    N: np.ndarray
    G_vals: np.ndarray
    solutions: list
    A_range: tuple
    omega_range: tuple
    analytic: list = field(default_factory=list)

    @property
    def intersections(self) -> list:
        return [(s.amplitude_rad, s.omega_rad_s) for s in self.solutions]

    @property
    def positions(self) -> list:
        """G(j omega0) at each intersection."""
        return [complex(_frequency_response(self.G, s.omega_rad_s)) for s in self.solutions]

    @property
    def primary(self) -> LimitCyclePrediction | None:
        stable = [s for s in self.solutions if s.stable]
        return (stable or self.solutions or [None])[0]

    @property
    def amplitude_rad(self) -> float:
        return self.primary.amplitude_rad if self.primary else math.nan

    @property
    def omega_rad_s(self) -> float:
        return self.primary.omega_rad_s if self.primary else math.nan

    @property
    def period_s(self) -> float:
        return self.primary.period_s if self.primary else math.nan

    @property
    def stable(self) -> bool | None:
        return self.primary.stable if self.primary else None

    @property
    def minus_inverse_N(self) -> np.ndarray:
        with np.errstate(all="ignore"):
            return -1.0 / self.N

    def __iter__(self):
        return iter(self.intersections)

    def __getitem__(self, index):
        return self.intersections[index]

    def __len__(self):
        return len(self.solutions)

    def to_dict(self) -> dict:
        """The ``describing_function`` block of the ``pendctl analyze`` JSON (cli.md)."""
        out = {
            "amplitude_rad": self.amplitude_rad,
            "omega_rad_s": self.omega_rad_s,
            "period_s": self.period_s,
            "stable": self.stable,
            "solutions": [s.to_dict() for s in self.solutions],
        }
        if self.analytic:
            a = self.analytic[0]
            out["analytic"] = {
                "amplitude_rad": a.amplitude_rad,
                "omega_rad_s": a.omega_rad_s,
                "period_s": a.period_s,
                "stable": a.stable,
            }
        return out

    def __repr__(self) -> str:
        (a0, a1), (w0, w1) = self.A_range, self.omega_range
        head = f"DescribingFunctionResponse({len(self.solutions)} solution(s)"
        head += f" in A [{a0:.4g}, {a1:.4g}], omega [{w0:.4g}, {w1:.4g}] rad/s"
        body = "".join(f"\n  {s!r}" for s in self.solutions)
        if self.analytic:
            body += "".join(f"\n  analytic: {s!r}" for s in self.analytic)
        return head + body + ")"

    def plot(self, ax=None, fixed_omega=None, n_frequency_marks=6, title=None):
        """Nyquist picture of Fig. 14: G(j omega) and the -1/N(A, omega) loci.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (a new figure if None).
        fixed_omega : array_like, optional
            Frequencies of the fixed-omega loci -1/N(A, omega_i) over A (default: five
            frequencies around the solution). Each is drawn with a marker at G(j omega_i) in
            the same colour: the matched-frequency intersection is where a fixed-omega locus
            passes through its own G point.
        n_frequency_marks : int
            Labelled frequency marks along G(j omega).
        title : str, optional

        Returns
        -------
        control.ControlPlot
        """
        import control as ct
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(figsize=(7.5, 6.5))
        fig = ax.figure
        lines = []
        G = self.G_vals
        lines += ax.plot(G.real, G.imag, "k-", lw=2.2, label="G(jω)")
        # frequency marks equally spaced in arc length, where the eye reads them
        finite = np.isfinite(G)
        arc = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(np.where(finite, G, 0.0))))])
        targets = np.linspace(0.0, arc[-1], n_frequency_marks)
        marks = np.unique(np.searchsorted(arc, targets).clip(0, len(G) - 1))
        ax.plot(G[marks].real, G[marks].imag, "ko", ms=4)
        for i in marks:
            ax.annotate(
                f"ω={self.omega[i]:.3g}",
                (G[i].real, G[i].imag),
                textcoords="offset points",
                xytext=(5, 4),
                fontsize=8,
            )
        cmap = plt.get_cmap("viridis")
        mN = self.minus_inverse_N
        nA = len(self.A)
        A_lo, A_hi = float(self.A.min()), float(self.A.max())
        for i, a in enumerate(self.A):
            label = "−1/N(A, ω) over ω, fixed A" if i == 0 else None
            shade = (a - A_lo) / (A_hi - A_lo) if A_hi > A_lo else 0.5
            lines += ax.plot(mN[i].real, mN[i].imag, color=cmap(shade), lw=1.0, label=label)
        if nA > 1:
            scalar = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(A_lo, A_hi))
            fig.colorbar(scalar, ax=ax, shrink=0.8, pad=0.02, label="amplitude A [rad]")
        # fixed-omega loci over the plotted amplitudes
        if fixed_omega is None:
            centre = self.omega_rad_s if self.solutions else float(np.median(self.omega))
            fixed_omega = centre * np.array([0.8, 0.9, 1.0, 1.1, 1.25])
        # fixed-omega loci: where one meets its own G(j omega_i) marker, the frequencies match
        fixed_omega = np.atleast_1d(np.asarray(fixed_omega, dtype=float))
        A_dense = np.linspace(self.A.min(), self.A.max(), 25)
        N_fixed = describing_function(self.element, A_dense[:, None], fixed_omega[None, :])
        colours = plt.get_cmap("autumn")(np.linspace(0.0, 0.8, len(fixed_omega)))
        for j, w in enumerate(fixed_omega):
            locus = -1.0 / N_fixed[:, j]
            lines += ax.plot(
                locus.real, locus.imag, "--", color=colours[j], lw=1.6, marker=".", ms=4,
                label=f"−1/N(A, ω={w:.3g}) over A",
            )  # fmt: skip
            g = complex(_frequency_response(self.G, w))
            ax.plot(g.real, g.imag, "s", color=colours[j], ms=6, mec="k")
        points = [G]
        for s in self.solutions:
            g = complex(_frequency_response(self.G, s.omega_rad_s))
            points.append(np.array([g]))
            tag = "stable" if s.stable else "unstable"
            lines += ax.plot(
                g.real, g.imag, "*", ms=16, color="red" if s.stable else "none", mec="red",
                label=f"A = {s.amplitude_rad:.3g}, ω = {s.omega_rad_s:.3g} rad/s ({tag})",
            )  # fmt: skip
        allpts = np.concatenate(points)
        allpts = allpts[np.isfinite(allpts)]
        span_re = np.ptp(allpts.real) or 1.0
        span_im = np.ptp(allpts.imag) or 1.0
        ax.set_xlim(allpts.real.min() - 0.4 * span_re, allpts.real.max() + 0.4 * span_re)
        ax.set_ylim(allpts.imag.min() - 0.4 * span_im, allpts.imag.max() + 0.4 * span_im)
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.axvline(0.0, color="0.7", lw=0.6)
        # G maps the feedback (rad/s^2 for the pendulum) to theta (rad)
        ax.set_xlabel("Re G(jω), Re(−1/N)  [s²]")
        ax.set_ylabel("Im G(jω), Im(−1/N)  [s²]")
        ax.set_title(title or f"Describing function: {self.element.name}")
        ax.grid(True, lw=0.3)
        legend = ax.legend(fontsize=7, loc="best")
        return ct.ControlPlot(np.array([lines], dtype=object), np.array([[ax]]), fig, legend)


def describing_function_response(
    H,
    F,
    A,
    omega=None,
    *,
    A_range=None,
    omega_range=None,
    seed_grid=(24, 24),
    num_points=None,
    residual_tol=1e-9,
    dedup_rtol=1e-6,
    loeb_step=1e-4,
    analytic=None,
    **settle,
):
    """Describing-function analysis of H with the element F in its negative feedback path.

    Solves 1 + H(j omega) N(A, omega) = 0 as two real equations in (log A, log omega) with
    ``scipy.optimize.root`` (hybr, central-difference Jacobian) from every local minimum of
    |1 + H N| on a ``seed_grid`` over the search box; keeps converged roots with
    |1 + H N| <= ``residual_tol`` inside the box, merges duplicates (relative
    ``dedup_rtol``) and grades each with Loeb's criterion and its harmonic content.

    Parameters
    ----------
    H : control.LTI
        SISO linear part (callable at s = j omega).
    F : element or callable
        Anything :func:`as_element` accepts.
    A : array_like
        Amplitudes of the -1/N loci kept for plotting.
    omega : array_like, optional
        Frequencies (rad/s) for the plot; default python-control's range for H.
    A_range, omega_range : (float, float), optional
        Search box; default the extent of ``A`` and ``omega``.
    seed_grid : (int, int)
        Seed grid size in A and omega (log-spaced).
    num_points : int, optional
        Phase samples per period of the DF.
    residual_tol, dedup_rtol, loeb_step : float
        Acceptance of a root, duplicate merging, relative step of the Loeb differences.
    analytic : list of (A, omega), optional
        Closed-form solutions to grade and keep alongside (used by the parachute analysis).
    **settle
        ``settle_periods``, ``max_periods``, ``settle_rtol`` for elements with memory.

    Returns
    -------
    DescribingFunctionResponse

    Examples
    --------
    >>> import control as ct
    >>> H = ct.tf([8], [1, 2, 2, 1])
    >>> resp = describing_function_response(
    ...     H, ct.saturation_nonlinearity(1), np.linspace(1, 4, 10), np.linspace(0.5, 3, 50),
    ...     num_points=4096)
    >>> [(round(a, 4), round(w, 6)) for a, w in resp]   # N(A) = 3/8 at omega = sqrt(2)
    [(3.344, 1.414214)]
    >>> resp.stable
    True
    """
    import control as ct

    _check_siso(H)
    element = as_element(F)
    A = np.atleast_1d(np.asarray(A, dtype=float))
    if A.ndim != 1 or A.size < 1 or np.any(~np.isfinite(A)) or np.any(A <= 0):
        raise ValueError("A: need a 1-D array of positive amplitudes")
    if omega is None:
        omega = ct.frequency_response(H).omega
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega: need a 1-D array of positive frequencies")
    A_range = _check_range("A_range", A_range if A_range is not None else (A.min(), A.max()))
    omega_range = _check_range(
        "omega_range", omega_range if omega_range is not None else (omega.min(), omega.max())
    )
    seed_grid = tuple(int(n) for n in seed_grid)
    if len(seed_grid) != 2 or min(seed_grid) < 2:
        raise ValueError("seed_grid: need two sizes >= 2")

    roots = _find_roots(
        _loop_residual(H, element, num_points, settle),
        A_range,
        omega_range,
        seed_grid,
        residual_tol,
        dedup_rtol,
    )
    solutions = _grade(H, element, roots, num_points, settle, loeb_step)
    graded = _grade(H, element, analytic or [], num_points, settle, loeb_step)
    N_grid = describing_function(
        element, A[:, None], omega[None, :], num_points=num_points, **settle
    )
    return DescribingFunctionResponse(
        G=H,
        element=element,
        A=A,
        omega=omega,
        N=np.asarray(N_grid).reshape(A.size, omega.size),
        G_vals=_frequency_response(H, omega),
        solutions=solutions,
        A_range=A_range,
        omega_range=omega_range,
        analytic=graded,
    )


def parachute_describing_function(
    params,
    A_range=(0.05, 1.0),
    omega_range=None,
    full_sin=True,
    *,
    A=None,
    omega=None,
    eq11_sign=False,
    seed_grid=(24, 24),
):
    """Describing-function prediction of the pendulum limit cycle (Sec. IV.B, Fig. 14).

    Parameters
    ----------
    params : Parameters or RotationalCoefficients
        Parameter set.
    A_range : (float, float)
        Amplitude search box, rad.
    omega_range : (float, float), optional
        Frequency search box, rad/s; default (0.25, 4) sqrt(k1), which brackets the linear
        natural frequency and the stiffening by the aerodynamic cubic.
    full_sin : bool
        Element with the full sin(theta) (True, reported by ``pendctl analyze``) or with sin
        truncated at cubic order.
    A : array_like, optional
        Amplitudes of the plotted loci; default the paper's 0.20 to 0.36 rad.
    omega : array_like, optional
        Frequencies of the plotted curves; default 300 points across ``omega_range``.
    eq11_sign : bool
        Use the printed Eq. 11 unsteady-term sign (no limit cycle with Table 2 values).
    seed_grid : (int, int)
        Seed grid of the root search.

    Returns
    -------
    DescribingFunctionResponse
        ``amplitude_rad``, ``omega_rad_s``, ``period_s``, ``stable`` of the numeric DF on the
        chosen element; ``analytic`` holds the closed-form cubic-truncated prediction
        (:func:`analytic_limit_cycle`), graded on the cubic element; ``G`` the linear part.

    Examples
    --------
    >>> import pendctl
    >>> df = parachute_describing_function(pendctl.preset("cdt311"))
    >>> round(df.amplitude_rad, 3), round(df.period_s, 2), df.stable
    (0.309, 13.79, True)
    """
    co = _rotational(params, eq11_sign)
    if omega_range is None:
        if not co.k1 > 0.0:
            raise ValueError(f"omega_range: no default, the linear stiffness k1 = {co.k1:g} <= 0")
        omega_range = (0.25 * math.sqrt(co.k1), 4.0 * math.sqrt(co.k1))
    omega_range = _check_range("omega_range", omega_range)
    A_range = _check_range("A_range", A_range)
    G = parachute_linear_part(co)
    element = parachute_nonlinearity(co, full_sin=full_sin)
    A = np.linspace(0.20, 0.36, 9) if A is None else A
    omega = np.linspace(omega_range[0], omega_range[1], 300) if omega is None else omega
    response = describing_function_response(
        G, element, A, omega, A_range=A_range, omega_range=omega_range, seed_grid=seed_grid
    )
    # the closed form, graded (Loeb, harmonics) on the element it is exact for
    cubic = parachute_nonlinearity(co, full_sin=False)
    response.analytic = _grade(G, cubic, analytic_limit_cycle(co), None, {})
    return response
