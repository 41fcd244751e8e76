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
  spectrally accurate for smooth periodic integrands;
* sequential (python-control nonlinearities with memory): advanced sample by sample;
* dynamic (input/output systems with states): integrated with the exact sinusoid as input.

Elements with memory are run period after period until the output is periodic, and the last
two periods give the Fourier integrals, as the paper does.

A kink in the output (saturation, backlash) costs the rectangle rule O(M^-2) and a jump
(a relay) O(M^-1). By default (``num_points=None`` and no hint on the element) the
memoryless and sequential paths therefore check the uniform grid's upper harmonics and hand
the rows that are not resolved to the adaptive quadrature of :mod:`.quadrature`, which
splits the integration at the switching points to the relative accuracy ``rtol`` (1e-9).
An element with memory is then run along the quadrature's phases in time order from its
settled state, with the turning points x = +-A among them: exact for python-control's
hysteresis elements, whose output depends on the path of the input and not on its sampling
(the assumption behind an N(A) of an element with memory). A nonlinearity's own describing
function is used where it has one (``try_method``, as in :func:`control.describing_function`).
"""

from __future__ import annotations

import copy
import math
import warnings

import numpy as np

from ...core.validation import require_positive_array
from .elements import _kind, as_element
from .quadrature import adaptive_coefficients, is_smooth

__all__ = ["fourier_coefficients", "describing_function"]

# Elements per chunk of the (points, phase) arrays of the memoryless path: 8 MB per float array.
_CHUNK_ELEMENTS = 2**20
_DEFAULT_POINTS = {"memoryless": 256, "sequential": 1024, "dynamic": 256}
# Uniform grid of the smoothness check before the adaptive quadrature (a multiple of 4: the
# turning points are samples).
_CHECK_POINTS = 256
_TURNING_PHASES = np.array([0.5 * np.pi, 1.5 * np.pi])


def _coefficients_from_samples(q, periods, orders):
    """b_k + j a_k from samples of ``periods`` whole periods (last axis), rectangle rule."""
    n = q.shape[-1]
    spectrum = np.fft.rfft(q, axis=-1)
    # rfft bin c = (n/2)(a_k - j b_k) for the harmonic k (bin k * periods), so b + j a = 2j c/n.
    return 2j * spectrum[..., periods * np.asarray(orders)] / n


def _memoryless_output(element):
    """q(A, omega, phase) of a memoryless element on broadcast arrays."""
    func = element.func if element.vectorized else np.vectorize(element.func, otypes=[float])

    def output(a, w, phase):
        x = a * np.sin(phase)
        q = func(x, (a * w) * np.cos(phase)) if element.uses_rate else func(x)
        return np.broadcast_to(np.asarray(q, dtype=float), x.shape)

    return output


def _memoryless_coefficients(element, A, omega, orders, num_points, rtol=None):
    """Rectangle rule on ``num_points`` phases; with ``rtol``, unresolved rows adaptively."""
    output = _memoryless_output(element)
    phase = 2.0 * np.pi * np.arange(num_points) / num_points
    out = np.empty((A.size, len(orders)), dtype=complex)
    smooth = np.ones(A.size, dtype=bool)
    rows = max(1, _CHUNK_ELEMENTS // num_points)
    for start in range(0, A.size, rows):
        block = slice(start, start + rows)
        q = output(A[block, None], omega[block, None], phase)
        out[block] = _coefficients_from_samples(q, 1, orders)
        if rtol is not None:
            smooth[block] = is_smooth(np.fft.rfft(q, axis=-1), out[block], rtol)
    rough = np.flatnonzero(~smooth)
    if rough.size:
        A_r, w_r = A[rough], omega[rough]
        out[rough] = adaptive_coefficients(
            lambda r, ph: output(A_r[r, None], w_r[r, None], ph), rough.size, orders, rtol,
            where=element.name,
        )  # fmt: skip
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


def _run_along(func, element, a, w, phase):
    """Outputs of the element with memory ``func`` along the increasing phases ``phase``."""
    x, x_dot = (a * np.sin(phase)).tolist(), (a * w * np.cos(phase)).tolist()
    if element.uses_rate:
        return np.array([_scalar(func(xi, vi)) for xi, vi in zip(x, x_dot, strict=True)])
    return np.array([_scalar(func(xi)) for xi in x])


def _scalar(value) -> float:
    # python-control's elements return numbers, static I/O systems one-element arrays
    return float(value) if isinstance(value, float | int) else float(np.squeeze(value))


def _sequential_coefficients(element, a, w, orders, num_points, settle, rtol=None):
    """Settle on a uniform grid; with ``rtol``, an unresolved output adaptively from there."""
    func = copy.deepcopy(element.func)  # every evaluation starts from the same element state
    phase = 2.0 * np.pi * np.arange(num_points) / num_points
    where = f"A={a:g}, omega={w:g}"
    q = _periodic_output(
        lambda: _run_along(func, element, a, w, phase), num_points, *settle, where=where
    )
    coef = _coefficients_from_samples(q, 2, orders)
    if rtol is None or is_smooth(np.fft.rfft(q[num_points:]), coef, rtol):
        return coef
    settled = copy.deepcopy(func)  # the state at phase 0 of the periodic output

    def sample(_rows, ph):
        # one period from the settled state, in time order, through the turning points
        path = np.concatenate([ph.ravel(), _TURNING_PHASES])
        order = np.argsort(path, kind="stable")
        out = np.empty(path.size)
        out[order] = _run_along(copy.deepcopy(settled), element, a, w, path[order])
        return out[: ph.size].reshape(ph.shape)

    return adaptive_coefficients(sample, 1, orders, rtol, where=f"{element.name} at {where}")[0]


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
    rtol=1e-9,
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
        Phase samples per period of a uniform grid (rectangle rule). Default: the element's
        hint if it has one; else, for memoryless elements and elements with memory, a
        256-point grid whose unresolved rows go to the adaptive quadrature, and 256 points
        for dynamic elements. Must exceed 2 max(orders).
    rtol : float
        Relative accuracy of the adaptive quadrature (default settings only): error of
        each row relative to its largest requested coefficient.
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
    adaptive = None
    if num_points is None:
        num_points = element.num_points
    if num_points is None and kind != "dynamic":
        num_points, adaptive = _CHECK_POINTS, float(rtol)
        if not adaptive > 0.0:
            raise ValueError(f"rtol: need a positive tolerance, got {adaptive:g}")
    elif num_points is None:
        num_points = _DEFAULT_POINTS[kind]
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

    settle = (int(settle_periods), int(max_periods), float(settle_rtol))
    if kind == "memoryless":
        coef = _memoryless_coefficients(element, A_eval, w_eval, orders, num_points, adaptive)
    elif kind == "sequential":
        coef = np.array(
            [
                _sequential_coefficients(element, a, w, orders, num_points, settle, adaptive)
                for a, w in zip(A_eval, w_eval, strict=True)
            ]
        ).reshape(A_eval.size, len(orders))
    else:
        coef = np.array(
            [
                _dynamic_coefficients(element, a, w, orders, num_points, settle)
                for a, w in zip(A_eval, w_eval, strict=True)
            ]
        ).reshape(A_eval.size, len(orders))
    if inverse is not None:
        coef = coef[inverse.ravel()]
    return coef.reshape(shape + (len(orders),))


def _own_describing_function(element, A, omega):
    """N from the element's own method where it gives a finite value, else None entries NaN."""
    A_b, w_b = np.broadcast_arrays(A, 1.0 if omega is None else np.asarray(omega, dtype=float))
    method = element.df_method
    try:
        if element.uses_rate:
            pairs, inverse = np.unique(np.stack([A_b.ravel(), w_b.ravel()]), axis=1,
                                       return_inverse=True)  # fmt: skip
            values = [complex(np.squeeze(method(a, w))) for a, w in pairs.T]
        else:
            pairs, inverse = np.unique(A_b.ravel(), return_inverse=True)
            values = [complex(np.squeeze(method(a))) for a in pairs]
    except NotImplementedError:
        return None
    N = np.asarray(values, dtype=complex)[np.ravel(inverse)].reshape(A_b.shape)
    return np.where(np.isfinite(N), N, np.nan)


def describing_function(F, A, omega=None, *, num_points=None, try_method=True, **options):
    """Describing function N(A, omega) = (b1 + j a1)/A of Eqs. 15-18.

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
        Phase samples per period (see :func:`fourier_coefficients`); by default the
        quadrature adapts to the element to the relative accuracy ``rtol``.
    try_method : bool
        Use the nonlinearity's own ``describing_function`` method if it has one (as
        :func:`control.describing_function` does); where it raises NotImplementedError or
        gives a non-finite value, N is computed.
    **options
        ``rtol`` (1e-9) of the adaptive quadrature; ``settle_periods``, ``max_periods``,
        ``settle_rtol`` for elements with memory.

    Returns
    -------
    complex or ndarray of complex
        N with the shape of ``broadcast(A, omega)``; ``abs(N)`` is Eq. 17 and ``np.angle(N)``
        = atan2(a1, b1) is Eq. 18.

    Examples
    --------
    >>> import control as ct
    >>> N = describing_function(ct.saturation_nonlinearity(1), [0.5, 2.0], try_method=False)
    >>> np.round(N.real, 9)       # (2/pi) (asin(1/2) + sqrt(3)/4) = 0.608997781 at A = 2
    array([1.        , 0.60899778])
    >>> from pendctl.analysis.describing import NonlinearElement
    >>> rate = NonlinearElement(lambda x, x_dot: x_dot, uses_rate=True)
    >>> complex(np.round(describing_function(rate, 1.0, 3.0), 12))   # a differentiator: j omega
    3j
    """
    element = as_element(F)
    A_arr = np.asarray(A, dtype=float)
    N = None
    if try_method and element.df_method is not None:
        require_positive_array("A", A_arr, what="amplitudes")
        N = _own_describing_function(element, A_arr, omega)
    if N is None or np.any(np.isnan(N)):
        coef = fourier_coefficients(element, A_arr, omega, (1,), num_points=num_points, **options)
        numeric = coef[..., 0] / A_arr
        N = numeric if N is None else np.where(np.isnan(N), numeric, N)
    return N[()] if N.ndim == 0 else N
