"""Model-generic output-error parameter estimation (maximum likelihood, unknown noise).

The model is any map from a parameter vector to simulated outputs,
``p (n_p,) -> y (N, n_y)``; optionally a batched map ``P (B, n_p) -> Y (B, N, n_y)``
evaluates all finite-difference perturbations of one iteration in a single call
(simulators with a parallel batch mode gain most from it). The estimator minimises

.. math::  J(p) = \\tfrac12 \\sum_i v_i^T R^{-1} v_i, \\qquad v_i = z_i - y_i(p),

with ``R`` the diagonal output-noise covariance, re-estimated from the residuals
(``R_kk = mean(v_k^2)``) between Gauss-Newton (modified Newton-Raphson) steps.
Output sensitivities come from central differences, the information matrix is
``M = sum_i S_i' R^-1 S_i`` and the step ``dp = M^+ g`` uses an SVD pseudo-inverse.

Two schedules are available:

``schedule="default"``
    ``R`` re-estimated after every accepted step and a damped Newton step on the
    concentrated likelihood ``(N/2) sum_k log(mean v_k^2)`` (its Hessian is
    ``M - (2/N) sum_k h_k h_k'``, with ``h_k`` the share of output ``k`` in the
    gradient; plain ``M`` where that is not positive definite). Dropping the second
    term, as a Gauss-Newton loop with ``R`` relaxed between steps does, converges
    only linearly (27 instead of 7 iterations on the Twin Otter case). Step control:
    a trial step that raises the objective, or makes the model return non-finite
    outputs, is rejected; the step is halved, then the Levenberg-Marquardt damping
    raised. Bounds are enforced by projection (parameters on a bound whose step
    points outward are frozen) and by one-sided differences at a bound. Convergence
    needs the relative cost change, the *undamped* step in standard errors and the
    change of ``R`` all below their tolerances, so a step shortened by damping is
    never mistaken for convergence. The fit ends at the maximum-likelihood estimate
    with unknown diagonal ``R`` (the joint fixed point of ``p`` and ``R``). With a
    fixed ``noise_covariance`` the same loop minimises ``J`` with Gauss-Newton.
``schedule="sidpac"``
    The recipe of SIDPAC's ``oe.m`` (Morelli): every step accepted, convergence
    tests at decision points (after the first step, then every 2 steps, or 5 steps
    after an ``R`` update), ``|dp_j| < 1e-4``, ``|g_j| < 0.05`` and
    ``|dJ|/J < 1e-3``; ``R`` is re-estimated when those hold and the loop stops
    once the previous update changed every ``R_kk`` by 5 % or less. It reproduces
    SIDPAC's published estimates; the result is not a stationary point of the
    likelihood, because the ``R`` relaxation stops at 5 %.

A Gaussian prior on some parameters (``prior={name: (mean, sd)}``, default schedule only)
turns the fit into a maximum a posteriori estimate: ``(1/2) sum ((p - mean) / sd)^2`` is
added to the objective, ``1 / sd^2`` to the diagonal of ``M`` (so the reported covariance
is the posterior's), and the result carries the prior's chi-square at the estimate. Where
the data leave a direction undetermined (two effects that trade against each other on
the cycle), the prior decides it; elsewhere the data dominate.

Initial states are estimated like any other parameter: let the model take them as
entries of ``p`` and name those entries in ``initial_state``; the fit report lists
them separately.

The estimator validates its settings once and hands the iteration to its schedule,
as :func:`scipy.optimize.least_squares` does with its methods; the pieces live in

* :mod:`~pendctl.identification.estimator`: :class:`OutputErrorEstimator` (settings,
  model evaluations, cost and information matrix, the final covariances);
* :mod:`~pendctl.identification.schedules`: the ``"default"`` and ``"sidpac"`` iterations;
* :mod:`~pendctl.identification.sensitivities`: :func:`central_difference_sensitivities`;
* :mod:`~pendctl.identification.prior`: the Gaussian prior of a MAP fit;
* :mod:`~pendctl.identification.result`: :class:`OutputErrorResult` (``converged``,
  alias ``success``, and ``message``), its report, JSON summary and plot.

References
----------
V. Klein and E. A. Morelli, *Aircraft System Identification: Theory and Practice*,
AIAA, 2006, Ch. 6.

Examples
--------
A first-order lag ``y' = -a y + b u`` driven by a square wave:

>>> import numpy as np
>>> from scipy.signal import lfilter
>>> t = np.arange(0.0, 20.0, 0.01)
>>> u = np.sign(np.sin(0.5 * t))
>>> def lag(p):
...     a, b = p
...     phi = np.exp(-a * 0.01)
...     return lfilter([b * (1.0 - phi) / a], [1.0, -phi], u)[:, None]
>>> z = lag([2.0, 3.0]) + np.random.default_rng(1).normal(0.0, 0.05, (t.size, 1))
>>> est = OutputErrorEstimator(lag, [1.0, 1.0], names=["a", "b"])
>>> fit = est.fit(z, time_s=t)
>>> fit.converged
True
>>> bool(np.all(np.abs(fit.parameters - [2.0, 3.0]) < 4 * fit.stderr))
True
"""

from __future__ import annotations

from .estimator import OutputErrorEstimator
from .result import OutputErrorResult
from .schedules import SCHEDULES
from .sensitivities import central_difference_sensitivities

__all__ = [
    "OutputErrorEstimator",
    "OutputErrorResult",
    "central_difference_sensitivities",
    "fit_output_error",
    "SCHEDULES",
]


def fit_output_error(model, z, p0, **settings) -> OutputErrorResult:
    """Functional form: ``OutputErrorEstimator(model, p0, **settings).fit(z)``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> z = (3.0 * t + 0.5)[:, None] + np.random.default_rng(2).normal(0, 0.01, (101, 1))
    >>> fit = fit_output_error(lambda p: (p[0] * t + p[1])[:, None], z, [1.0, 0.0])
    >>> np.round(fit.parameters, 1).tolist()
    [3.0, 0.5]
    """
    time_s = settings.pop("time_s", None)
    return OutputErrorEstimator(model, p0, **settings).fit(z, time_s=time_s)
