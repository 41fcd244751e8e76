"""The parachute pendulum mode as a describing-function loop (paper Sec. IV.B, Eqs. 11-18).

With the Eq. 14 split of the rotational model,

    theta_ddot + b theta_dot + k1 theta + n(theta, theta_dot) = 0,
    G(s) = 1 / (s^2 + b s + k1),
    n(theta, theta_dot) = k (sin theta - theta) + K3 (theta + tau theta_dot)^3,

the loop of Fig. 13 closes as theta = G(s) (-q), q = n(theta, theta_dot), and the limit
cycle theta = A sin(omega t) is a root of 1 + G(j omega) N(A, omega) = 0. This module
builds G and n from a parameter set (:func:`pendctl.models.rotational_coefficients`), gives
the closed forms of the cubic-truncated element and runs the analysis of Fig. 14
(:func:`parachute_describing_function`).

For python-control, :func:`describing_function_loop` gives the pair ``(G, n)``, also as
``pendctl.transfer_function`` (G alone) and ``pendctl.describing_function_loop``; n depends
on theta_dot, so python-control takes it at a fixed frequency, ``n.at_frequency(omega)``::

    G, n = pendctl.describing_function_loop("cdt311")
    ct.describing_function_response(G, n.at_frequency(0.4557), A, omega)
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from ...models import RotationalCoefficients, rotational_coefficients
from ...params import as_parameters
from .elements import NonlinearElement
from .harmonic_balance import _check_range, _grade
from .response import describing_function_response

__all__ = [
    "cubic_describing_function",
    "parachute_nonlinearity",
    "transfer_function",
    "parachute_linear_part",
    "DescribingFunctionLoop",
    "describing_function_loop",
    "analytic_limit_cycle",
    "parachute_describing_function",
]


def _rotational(params_or_coefficients, eq11_sign=False) -> RotationalCoefficients:
    """The Eq. 14 coefficients of a parameter set (object, preset name or TOML path)."""
    if isinstance(params_or_coefficients, RotationalCoefficients):
        return params_or_coefficients
    return rotational_coefficients(as_parameters(params_or_coefficients), eq11_sign)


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


def transfer_function(params, eq11_sign=False):
    """G(s) = theta(s) / M(s) = 1/(s^2 + b s + k1): the linear part of Eq. 14.

    The rotational model linearised about the vertical, from an angular-acceleration input
    M (``moment_rad_s2``, rad/s^2, the input of :func:`pendctl.models.rotational_iosys`) to
    ``theta_rad``; the nonlinear part n has no linear term, so G is also the linear part of
    the describing-function loop, closed as theta = G(s) (-q), with 1 + G N = 0.

    Parameters
    ----------
    params : Parameters, str or path
        Parameter set, preset name or TOML file (or the Eq. 14 coefficients).
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> import pendctl
    >>> G = pendctl.transfer_function("cdt311")
    >>> G.input_labels, G.output_labels
    (['moment_rad_s2'], ['theta_rad'])
    """
    import control as ct

    co = _rotational(params, eq11_sign)
    return ct.tf([1.0], [1.0, co.b, co.k1], inputs="moment_rad_s2", outputs="theta_rad", name="G")


# The name under which G was first published.
parachute_linear_part = transfer_function


class DescribingFunctionLoop(NamedTuple):
    """The loop of Fig. 13 in python-control's terms: ``H, F = loop``.

    Attributes
    ----------
    G : control.TransferFunction
        The linear part, :func:`transfer_function`.
    n : NonlinearElement
        The nonlinear part in the negative feedback path, :func:`parachute_nonlinearity`;
        ``n.at_frequency(omega)`` for python-control.
    """

    G: Any
    n: NonlinearElement


def describing_function_loop(params, full_sin=True, eq11_sign=False) -> DescribingFunctionLoop:
    """G(s) and n(theta, theta_dot) of Eq. 14, ready for a describing-function analysis.

    Parameters are those of :func:`parachute_nonlinearity`.

    Examples
    --------
    >>> import control as ct, numpy as np, pendctl
    >>> G, n = pendctl.describing_function_loop("cdt311")
    >>> resp = ct.describing_function_response(
    ...     G, n.at_frequency(0.45567), np.linspace(0.2, 0.36, 9), np.linspace(0.2, 1, 200))
    >>> [(round(float(a), 4), round(float(w), 4)) for a, w in resp]
    [(0.3095, 0.4557)]
    """
    co = _rotational(params, eq11_sign)
    return DescribingFunctionLoop(transfer_function(co), parachute_nonlinearity(co, full_sin))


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
    G = transfer_function(co)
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
