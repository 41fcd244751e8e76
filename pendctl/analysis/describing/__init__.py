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
and N(A, omega) = (b1 + j a1) / A, so that q1(t) = Im(A N e^{j omega t}).

Modules, generic first; only :mod:`.parachute` knows the parachute parameters:

* :mod:`.elements` -- the nonlinear elements (memoryless, with memory, with dynamics);
* :mod:`.fourier` -- Fourier coefficients of the element output and N(A, omega);
* :mod:`.harmonic_balance` -- the loop residual 1 + G N, its roots, Loeb's criterion and
  :class:`LimitCyclePrediction`;
* :mod:`.response` -- :func:`describing_function_response` and the plotted
  :class:`DescribingFunctionResponse`;
* :mod:`.parachute` -- the Eq. 14 element and linear part, their closed forms and
  :func:`parachute_describing_function`.

Examples
--------
>>> import pendctl
>>> from pendctl.analysis.describing import parachute_describing_function
>>> df = parachute_describing_function(pendctl.preset("cdt311"))
>>> round(df.amplitude_rad, 3), df.stable
(0.309, True)
"""

from __future__ import annotations

from .elements import DynamicElement, NonlinearElement, as_element
from .fourier import describing_function, fourier_coefficients
from .harmonic_balance import LimitCyclePrediction, loeb_determinant
from .parachute import (
    analytic_limit_cycle,
    cubic_describing_function,
    parachute_describing_function,
    parachute_linear_part,
    parachute_nonlinearity,
)
from .response import DescribingFunctionResponse, describing_function_response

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
