"""Fourier coefficients of an element output and the describing function N(A, omega).

Complex convention (the paper's Eqs. 15-18 and python-control's): for the input
x(t) = A sin(omega t) the fundamental of the output is q1(t) = b1 sin(omega t) + a1 cos(omega t),
and

    N(A, omega) = (b1 + j a1) / A,   |N| = sqrt(a1^2 + b1^2) / A,   arg N = atan2(a1, b1),

so that q1(t) = Im(A N e^{j omega t}): the same phasor convention as G(j omega) for a linear
element (a pure differentiator q = x_dot has N = j omega; a lag has arg N < 0).

One coefficient path per kind of element (:mod:`.elements`):

* memoryless: one period of a uniform M-point phase grid with the rectangle rule, on whole
  (A, omega, phase) grids at once; exact for trigonometric polynomials of degree < M and
  spectrally accurate for smooth periodic integrands (a kink in f costs O(M^-2), a jump
  O(M^-1));
* sequential (python-control nonlinearities with memory): advanced sample by sample;
* dynamic (input/output systems with states): integrated with the exact sinusoid as input.

Elements with memory are run period after period until the output is periodic, and the last
two periods give the Fourier integrals, as the paper does.
"""

from __future__ import annotations

import copy
import math
import warnings

import numpy as np

from ...core.validation import require_positive_array
from .elements import _kind, as_element

__all__ = ["fourier_coefficients", "describing_function"]

# Elements per chunk of the (points, phase) arrays of the memoryless path: 8 MB per float array.
_CHUNK_ELEMENTS = 2**20
_DEFAULT_POINTS = {"memoryless": 256, "sequential": 1024, "dynamic": 256}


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
        Anything :func:`as_element` accepts (e.g. :func:`.parachute_nonlinearity`,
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
    >>> from pendctl.analysis.describing import NonlinearElement
    >>> rate = NonlinearElement(lambda x, x_dot: x_dot, uses_rate=True)
    >>> complex(np.round(describing_function(rate, 1.0, 3.0), 12))   # a differentiator: j omega
    3j
    """
    A_arr = np.asarray(A, dtype=float)
    coef = fourier_coefficients(F, A_arr, omega, (1,), num_points=num_points, **settle)[..., 0]
    N = coef / A_arr
    return N[()] if N.ndim == 0 else N
