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

* :mod:`.elements` -- the nonlinear elements (memoryless, with memory, with dynamics) and
  their python-control view at a fixed frequency;
* :mod:`.quadrature` -- the adaptive phase quadrature, split at the switching points;
* :mod:`.fourier` -- Fourier coefficients of the element output and N(A, omega);
* :mod:`.harmonic_balance` -- the loop residual 1 + G N, its roots, Loeb's criterion and
  :class:`LimitCyclePrediction`;
* :mod:`.response` -- :func:`describing_function_response` and the plotted
  :class:`DescribingFunctionResponse`;
* :mod:`.parachute` -- the Eq. 14 element and linear part G(s) (:func:`transfer_function`,
  also ``pendctl.transfer_function``), their closed forms and
  :func:`parachute_describing_function`.

python-control interop runs both ways: pendctl takes python-control's nonlinearities (and
uses their own ``describing_function`` method), and python-control takes pendctl's
elements, a rate-dependent one through ``element.at_frequency(omega)``.

Examples
--------
>>> import pendctl
>>> from pendctl.analysis.describing import parachute_describing_function
>>> df = parachute_describing_function(pendctl.preset("cdt311"))
>>> round(df.amplitude_rad, 3), df.stable
(0.309, True)
"""

from __future__ import annotations

from .elements import DynamicElement, FrozenFrequencyElement, NonlinearElement, as_element
from .fourier import describing_function, fourier_coefficients
from .harmonic_balance import LimitCyclePrediction, loeb_determinant
from .parachute import (
    DescribingFunctionLoop,
    analytic_limit_cycle,
    cubic_describing_function,
    describing_function_loop,
    parachute_describing_function,
    parachute_linear_part,
    parachute_nonlinearity,
    transfer_function,
)
from .response import DescribingFunctionResponse, describing_function_response

__all__ = [
    "NonlinearElement",
    "DynamicElement",
    "FrozenFrequencyElement",
    "as_element",
    "fourier_coefficients",
    "describing_function",
    "cubic_describing_function",
    "parachute_nonlinearity",
    "transfer_function",
    "parachute_linear_part",
    "DescribingFunctionLoop",
    "describing_function_loop",
    "analytic_limit_cycle",
    "loeb_determinant",
    "LimitCyclePrediction",
    "DescribingFunctionResponse",
    "describing_function_response",
    "parachute_describing_function",
]
