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

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .uncertainty import (
    automatic_max_lag,
    colored_residual_covariance,
    correlation_matrix,
    pseudo_inverse,
    stderr_from_covariance,
)

__all__ = [
    "OutputErrorEstimator",
    "OutputErrorResult",
    "central_difference_sensitivities",
    "fit_output_error",
    "SCHEDULES",
]

SCHEDULES = ("default", "sidpac")

# SIDPAC oe.m decision-point tests and schedule.
_SIDPAC_DP_TOL = 1e-4
_SIDPAC_GRAD_TOL = 0.05
_SIDPAC_COST_RTOL = 1e-3
_SIDPAC_R_PCT = 5.0
_SIDPAC_DIVERGE = 1.01
_SIDPAC_STEPS_AFTER_R = 5
_SIDPAC_STEPS_NOT_CONVERGED = 2

# A step is accepted if it does not raise the cost by more than the round-off of a
# sum of N * n_y terms.
_ACCEPT_RTOL = 1e-12


# --------------------------------------------------------------------------------------
# Result
# --------------------------------------------------------------------------------------


def _json_float(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(repr=False)
class OutputErrorResult:
    """Output-error estimate, its uncertainty and the fit diagnostics.

    Attributes
    ----------
    parameters : numpy.ndarray, shape (n_p,)
        Estimates (initial-state entries included).
    names : tuple of str
        Parameter names.
    stderr : numpy.ndarray
        Cramer-Rao standard errors ``sqrt(diag(M^+))``.
    stderr_colored : numpy.ndarray
        Standard errors corrected for colored residuals (Morelli and Klein).
    covariance, covariance_colored : numpy.ndarray, shape (n_p, n_p)
        Cramer-Rao bound ``M^+`` and colored-residual covariance.
    correlation : numpy.ndarray, shape (n_p, n_p)
        Parameter correlation matrix of the Cramer-Rao bound.
    R : numpy.ndarray, shape (n_y, n_y)
        Diagonal output-noise covariance used for the final ``M`` (mean squared
        residuals at the estimate unless it was given fixed).
    cost : float
        ``J = 1/2 sum v' R^-1 v`` at the estimate with the final ``R``.
    iterations : int
        Gauss-Newton steps taken (accepted steps for the default schedule).
    n_R_updates : int
        Re-estimates of ``R`` inside the loop (not counting the first one, from the
        start values, nor the final one).
    converged : bool
        True only if the schedule's convergence criteria were met.
    message : str
        Why the loop ended.
    residuals, y_fit : numpy.ndarray, shape (N, n_y)
        ``z - y`` and ``y`` at the estimate.
    information_matrix : numpy.ndarray, shape (n_p, n_p)
        ``M`` at the estimate with the final ``R``.
    gradient : numpy.ndarray, shape (n_p,)
        ``g = sum S' R^-1 v`` at the estimate (zero at a stationary point).
    initial_state_mask, at_bound : numpy.ndarray of bool, shape (n_p,)
        Which entries are initial states; which estimates sit on a bound.
    colored_max_lag : int or None
        Bartlett lag-window length behind ``stderr_colored`` (None: every lag).
    prior_chi2 : float
        ``sum ((p - mean) / sd)^2`` of the Gaussian prior at the estimate (0 without one).
    """

    parameters: np.ndarray
    names: tuple[str, ...]
    stderr: np.ndarray
    stderr_colored: np.ndarray
    covariance: np.ndarray
    covariance_colored: np.ndarray
    correlation: np.ndarray
    R: np.ndarray
    cost: float
    iterations: int
    n_R_updates: int
    converged: bool
    message: str
    residuals: np.ndarray
    y_fit: np.ndarray
    information_matrix: np.ndarray
    gradient: np.ndarray
    initial_state_mask: np.ndarray
    at_bound: np.ndarray
    p0: np.ndarray
    schedule: str = "default"
    output_names: tuple[str, ...] = ()
    output_units: tuple[str, ...] = ()
    time_s: np.ndarray | None = None
    n_model_evaluations: int = 0
    rank: int = 0
    colored_max_lag: int | None = None
    history: list[dict] = field(default_factory=list)
    prior_chi2: float = 0.0

    # ---- derived views -------------------------------------------------------------

    @property
    def measured(self) -> np.ndarray:
        """The fitted data ``z`` (= ``y_fit + residuals``)."""
        return self.y_fit + self.residuals

    @property
    def percent_error(self) -> np.ndarray:
        """``100 * stderr / |p|`` (Cramer-Rao)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * self.stderr / np.abs(self.parameters)

    @property
    def percent_error_colored(self) -> np.ndarray:
        """``100 * stderr_colored / |p|``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * self.stderr_colored / np.abs(self.parameters)

    @property
    def estimates(self) -> dict[str, float]:
        """All estimates by name."""
        return {n: float(p) for n, p in zip(self.names, self.parameters, strict=True)}

    @property
    def model_parameters(self) -> dict[str, float]:
        """Estimates that are not initial states, by name."""
        return {
            n: float(p)
            for n, p, ic in zip(self.names, self.parameters, self.initial_state_mask, strict=True)
            if not ic
        }

    @property
    def initial_state(self) -> dict[str, float]:
        """Estimated initial-state entries, by name."""
        return {
            n: float(p)
            for n, p, ic in zip(self.names, self.parameters, self.initial_state_mask, strict=True)
            if ic
        }

    @property
    def rms(self) -> np.ndarray:
        """Per-output rms residual ``sqrt(mean(v^2))``."""
        return np.sqrt(np.mean(self.residuals**2, axis=0))

    # ---- presentation --------------------------------------------------------------

    def __repr__(self) -> str:
        status = "converged" if self.converged else "NOT converged"
        shown = ", ".join(
            f"{n}={p:.6g}+/-{s:.2g}"
            for n, p, s in zip(self.names[:6], self.parameters[:6], self.stderr[:6], strict=True)
        )
        more = f", ... ({len(self.names)} parameters)" if len(self.names) > 6 else ""
        return (
            f"<OutputErrorResult {status} ({self.schedule}), {self.iterations} iterations, "
            f"{self.n_R_updates} R updates, cost={self.cost:.6g}: {shown}{more}>"
        )

    def report(self, correlation_threshold: float = 0.9) -> str:
        """Fit report: estimates, standard errors, noise, strong correlations, convergence.

        Parameters
        ----------
        correlation_threshold : float, default 0.9
            List parameter pairs with ``|correlation| >= correlation_threshold``.

        Returns
        -------
        str
        """
        n_samples, n_outputs = self.residuals.shape
        lines = [
            f"[[Output-error fit]]  schedule={self.schedule!r}",
            f"    converged          = {self.converged}",
            f"    message            = {self.message}",
            f"    iterations         = {self.iterations}",
            f"    R updates          = {self.n_R_updates}",
            f"    model evaluations  = {self.n_model_evaluations}",
            f"    data points        = {n_samples} samples x {n_outputs} outputs",
            f"    parameters         = {len(self.names)} "
            f"({int(self.initial_state_mask.sum())} initial-state)",
            f"    cost J             = {self.cost:.10g}",
            *([f"    prior chi-square   = {self.prior_chi2:.6g}"] if self.prior_chi2 else []),
            f"    information rank   = {self.rank} of {len(self.names)}",
            "    colored s.e.       = "
            + (
                "all residual lags"
                if self.colored_max_lag is None
                else f"lag window, max lag {self.colored_max_lag}"
            ),
        ]
        header = (
            f"    {'name':<16s}{'estimate':>16s}{'CR s.e.':>12s}{'colored s.e.':>14s}"
            f"{'CR %':>9s}{'colored %':>11s}"
        )

        def rows(mask):
            out = [header]
            for j in np.flatnonzero(mask):
                flag = "  (at bound)" if self.at_bound[j] else ""
                out.append(
                    f"    {self.names[j]:<16s}{self.parameters[j]:>16.8e}{self.stderr[j]:>12.4e}"
                    f"{self.stderr_colored[j]:>14.4e}{self.percent_error[j]:>9.2f}"
                    f"{self.percent_error_colored[j]:>11.2f}{flag}"
                )
            return out

        lines += ["[[Parameters]]", *rows(~self.initial_state_mask)]
        if self.initial_state_mask.any():
            lines += ["[[Initial state]]", *rows(self.initial_state_mask)]
        lines += ["[[Output noise]]", f"    {'output':<16s}{'R_kk':>14s}{'rms residual':>14s}"]
        for k in range(n_outputs):
            name = self.output_names[k] if self.output_names else f"y{k}"
            lines.append(f"    {name:<16s}{self.R[k, k]:>14.6e}{self.rms[k]:>14.6e}")
        pairs = [
            (abs(self.correlation[a, b]), a, b)
            for a in range(len(self.names))
            for b in range(a + 1, len(self.names))
            if abs(self.correlation[a, b]) >= correlation_threshold
        ]
        lines.append(f"[[Correlations]]  (|r| >= {correlation_threshold:g})")
        if not pairs:
            lines.append("    none")
        for _, a, b in sorted(pairs, reverse=True):
            name = f"C({self.names[a]}, {self.names[b]})"
            lines.append(f"    {name:<36s} = {self.correlation[a, b]:+.4f}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """JSON-ready summary (non-finite numbers become ``None``)."""
        return {
            "parameters": {
                n: {
                    "estimate": _json_float(p),
                    "stderr": _json_float(s),
                    "stderr_colored": _json_float(sc),
                    "initial_state": bool(ic),
                    "at_bound": bool(ab),
                }
                for n, p, s, sc, ic, ab in zip(
                    self.names,
                    self.parameters,
                    self.stderr,
                    self.stderr_colored,
                    self.initial_state_mask,
                    self.at_bound,
                    strict=True,
                )
            },
            "converged": bool(self.converged),
            "message": self.message,
            "iterations": int(self.iterations),
            "n_R_updates": int(self.n_R_updates),
            "n_model_evaluations": int(self.n_model_evaluations),
            "cost": _json_float(self.cost),
            "prior_chi2": _json_float(self.prior_chi2),
            "schedule": self.schedule,
            "noise_covariance_diag": [_json_float(r) for r in np.diag(self.R)],
            "rms": [_json_float(r) for r in self.rms],
            "output_names": list(self.output_names),
            "correlation": [[_json_float(c) for c in row] for row in self.correlation],
        }

    def plot(self, *, time_s=None, fig=None):
        """Measured and model outputs (left) and residuals (right), one row per output.

        Parameters
        ----------
        time_s : array_like, optional
            Sample times; default the ``time_s`` given to ``fit``, else sample index.
        fig : matplotlib.figure.Figure, optional
            Figure to draw into.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        n_samples, n_outputs = self.residuals.shape
        t = self.time_s if time_s is None else np.asarray(time_s, dtype=float)
        xlabel = "time (s)"
        if t is None:
            t, xlabel = np.arange(n_samples), "sample"
        if fig is None:
            fig = plt.figure(figsize=(10.0, 1.9 * n_outputs + 0.8))
        axes = fig.subplots(n_outputs, 2, sharex=True, squeeze=False)
        for k in range(n_outputs):
            name = self.output_names[k] if self.output_names else f"y{k}"
            unit = self.output_units[k] if self.output_units else ""
            label = f"{name} ({unit})" if unit else name
            ax, ax_res = axes[k]
            ax.plot(t, self.measured[:, k], color="0.55", lw=1.0, label="measured")
            ax.plot(t, self.y_fit[:, k], color="C0", lw=1.2, label="model")
            ax.set_ylabel(label)
            ax_res.plot(t, self.residuals[:, k], color="C3", lw=0.9)
            ax_res.axhline(0.0, color="0.3", lw=0.6)
            ax_res.set_ylabel(f"residual {label}")
            ax_res.text(
                0.99, 0.95, f"rms {self.rms[k]:.3g}", transform=ax_res.transAxes,
                ha="right", va="top", fontsize="small",
            )  # fmt: skip
        axes[0, 0].legend(loc="best", fontsize="small")
        axes[0, 0].set_title("measured vs model")
        axes[0, 1].set_title("residuals (measured - model)")
        for ax in axes[-1]:
            ax.set_xlabel(xlabel)
        fig.tight_layout()
        return fig


# --------------------------------------------------------------------------------------
# Sensitivities
# --------------------------------------------------------------------------------------


def _perturbation_sizes(p: np.ndarray, rel_step: float, abs_step: float) -> np.ndarray:
    # SIDPAC: 1 % of |p_j|, or an absolute 1e-4 for parameters at or near zero.
    return np.where(np.abs(p) <= abs_step, abs_step, rel_step * np.abs(p))


def central_difference_sensitivities(
    simulate_batch: Callable[[np.ndarray], np.ndarray],
    p,
    *,
    rel_step: float = 0.01,
    abs_step: float = 1e-4,
    lower=None,
    upper=None,
    y_nominal=None,
) -> np.ndarray:
    """Output sensitivities ``dy/dp`` by central differences with half steps.

    Parameter ``j`` is moved to ``p_j +/- delta_j / 2`` with ``delta_j = rel_step |p_j|``
    (``abs_step`` if ``|p_j| <= abs_step``) and the output difference is divided by
    ``delta_j`` (SIDPAC's half-step scheme). A perturbation that would cross a bound is
    clipped to it; a side whose outputs are non-finite is replaced by the nominal
    point (one-sided difference), which needs ``y_nominal``.

    Parameters
    ----------
    simulate_batch : callable
        ``P (B, n_p) -> Y (B, N, n_y)``.
    p : array_like, shape (n_p,)
    rel_step, abs_step : float
    lower, upper : array_like, optional
        Bounds the perturbed points must respect.
    y_nominal : array_like, shape (N, n_y), optional
        Outputs at ``p``, used only for one-sided fall-backs.

    Returns
    -------
    numpy.ndarray, shape (N, n_y, n_p)
        Non-finite entries mean both sides failed for that parameter.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> batch = lambda P: (P[:, None, 0] * t + P[:, None, 1] * t**2)[:, :, None]
    >>> S = central_difference_sensitivities(batch, [2.0, 3.0])
    >>> bool(np.allclose(S[:, 0, :], np.stack([t, t**2], axis=1)))
    True
    """
    p = np.asarray(p, dtype=float)
    n_params = p.size
    delta = _perturbation_sizes(p, rel_step, abs_step)
    lower = np.full(n_params, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    upper = np.full(n_params, np.inf) if upper is None else np.asarray(upper, dtype=float)
    hi = np.minimum(p + 0.5 * delta, upper)
    lo = np.maximum(p - 0.5 * delta, lower)
    clipped = (hi != p + 0.5 * delta) | (lo != p - 0.5 * delta)
    P = np.tile(p, (2 * n_params, 1))
    idx = np.arange(n_params)
    P[idx, idx] = hi
    P[n_params + idx, idx] = lo
    Y = np.asarray(simulate_batch(P), dtype=float)
    Y_hi, Y_lo = Y[:n_params], Y[n_params:]
    step = np.where(clipped, hi - lo, delta)
    bad_hi = ~np.all(np.isfinite(Y_hi), axis=(1, 2))
    bad_lo = ~np.all(np.isfinite(Y_lo), axis=(1, 2))
    if (bad_hi | bad_lo).any() and y_nominal is not None:
        y0 = np.asarray(y_nominal, dtype=float)
        for j in np.flatnonzero(bad_hi & ~bad_lo):
            Y_hi[j], step[j] = y0, p[j] - lo[j]
        for j in np.flatnonzero(bad_lo & ~bad_hi):
            Y_lo[j], step[j] = y0, hi[j] - p[j]
    with np.errstate(invalid="ignore", divide="ignore"):
        S = (Y_hi - Y_lo) / step[:, None, None]
    return np.ascontiguousarray(S.transpose(1, 2, 0))


# --------------------------------------------------------------------------------------
# Estimator
# --------------------------------------------------------------------------------------


def _index_mask(spec, names: tuple[str, ...], what: str) -> np.ndarray:
    """Boolean mask from None, a bool mask, indices or names."""
    n = len(names)
    mask = np.zeros(n, dtype=bool)
    if spec is None:
        return mask
    spec = list(spec) if not isinstance(spec, str) else [spec]
    if len(spec) == n and all(isinstance(s, bool | np.bool_) for s in spec):
        return np.asarray(spec, dtype=bool)
    for s in spec:
        if isinstance(s, str):
            if s not in names:
                raise ValueError(f"{what}: unknown parameter name {s!r}")
            mask[names.index(s)] = True
        elif isinstance(s, int | np.integer) and -n <= int(s) < n:
            mask[int(s)] = True
        else:
            raise ValueError(f"{what}: expected parameter names, indices or a bool mask, got {s!r}")
    return mask


class OutputErrorEstimator:
    """Output-error estimator for a model given as ``parameters -> simulated outputs``.

    Parameters
    ----------
    model : callable or None
        ``p (n_p,) -> y (N, n_y)`` (``(N,)`` for a single output). May be None if
        ``model_batch`` is given. A model that cannot simulate at some ``p`` should
        return non-finite outputs (the step is then rejected); exceptions propagate.
    p0 : array_like, shape (n_p,)
        Start values.
    names : sequence of str, optional
        Parameter names (default ``p_0, p_1, ...``).
    bounds : (lower, upper) or mapping, optional
        ``(lower, upper)`` scalars or arrays as in :func:`scipy.optimize.least_squares`,
        or ``{name: (lower, upper)}`` with ``None`` for no bound. Not allowed with
        ``schedule="sidpac"``.
    model_batch : callable, optional
        ``P (B, n_p) -> Y (B, N, n_y)``; used for the ``2 n_p`` sensitivity runs of each
        iteration in one call.
    initial_state : sequence of str or int, or bool mask, optional
        Entries of ``p`` that are initial states (reported separately).
    output_names, output_units : sequence of str, optional
        Labels for the report and the plot.
    schedule : {"default", "sidpac"}
        See the module docstring.
    noise_covariance : array_like, optional
        Fixed output-noise covariance (diagonal entries or a diagonal matrix); if given,
        ``R`` is not estimated.
    max_iterations : int, optional
        Gauss-Newton step limit; default 100 (``"default"``) or 500 (``"sidpac"``, as
        ``oe.m``).
    cost_rtol : float, default 1e-8
        Default schedule: relative cost change of the last step.
    step_tol : float, default 1e-3
        Default schedule: largest parameter change of the last step, in standard errors.
    R_rtol : float, default 1e-4
        Default schedule: largest relative change of ``R_kk`` at the last update.
    rel_step, abs_step : float
        Finite-difference perturbations, see :func:`central_difference_sensitivities`.
    svd_rcond : float, optional
        Singular-value cut-off of the pseudo-inverse, default ``N * eps`` (as SIDPAC).
    max_step_rejections : int, default 24
        Default schedule: rejected trial steps (each rejection halves the step, down to
        1/16, then raises the damping tenfold) before the step is declared impossible.
    colored_autocorrelation : {"biased", "unbiased"}, default "biased"
    colored_max_lag : int, "auto" or None, default "auto"
    colored_lag_window : {"bartlett", "rectangular"}, default "bartlett"
        Passed to :func:`~pendctl.identification.uncertainty.colored_residual_covariance`.
        ``None`` keeps every lag (the literal ``m_colores`` double sum); it is biased
        low when the sensitivities are narrow-band, e.g. by a factor 0.54 for a fitted
        sinusoid in white noise, which the automatic Bartlett window avoids.
    prior : mapping, optional
        ``{name: (mean, sd)}``: independent Gaussian priors on named parameters (prior
        knowledge such as a wind-tunnel database); the fit is then the maximum a
        posteriori estimate. Default schedule only.

    Attributes
    ----------
    result_ : OutputErrorResult
        Set by :meth:`fit`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 5.0, 501)
    >>> model = lambda p: (p[0] * np.exp(-p[1] * t))[:, None]
    >>> z = model([2.0, 0.7]) + np.random.default_rng(0).normal(0.0, 0.01, (t.size, 1))
    >>> est = OutputErrorEstimator(model, [1.0, 1.0], names=["gain", "rate_1_s"])
    >>> fit = est.fit(z)
    >>> np.round(fit.parameters, 2).tolist()
    [2.0, 0.7]
    >>> est.score(z) > 0.99
    True
    """

    def __init__(
        self,
        model: Callable[[np.ndarray], np.ndarray] | None,
        p0,
        *,
        names: Sequence[str] | None = None,
        bounds=None,
        model_batch: Callable[[np.ndarray], np.ndarray] | None = None,
        initial_state=None,
        output_names: Sequence[str] | None = None,
        output_units: Sequence[str] | None = None,
        schedule: str = "default",
        noise_covariance=None,
        max_iterations: int | None = None,
        cost_rtol: float = 1e-8,
        step_tol: float = 1e-3,
        R_rtol: float = 1e-4,
        rel_step: float = 0.01,
        abs_step: float = 1e-4,
        svd_rcond: float | None = None,
        max_step_rejections: int = 24,
        colored_autocorrelation: str = "biased",
        colored_max_lag: int | str | None = "auto",
        colored_lag_window: str = "bartlett",
        prior: Mapping | None = None,
    ):
        if model is None and model_batch is None:
            raise ValueError("model: give a model callable or model_batch")
        if model is not None and not callable(model):
            raise ValueError("model: expected a callable p -> y")
        if model_batch is not None and not callable(model_batch):
            raise ValueError("model_batch: expected a callable P -> Y")
        self.model = model
        self.model_batch = model_batch
        self.p0 = np.asarray(p0, dtype=float).ravel()
        if self.p0.size == 0 or not np.all(np.isfinite(self.p0)):
            raise ValueError("p0: expected a non-empty vector of finite start values")
        n_params = self.p0.size
        self.names = (
            tuple(f"p_{j}" for j in range(n_params)) if names is None else tuple(map(str, names))
        )
        if len(self.names) != n_params or len(set(self.names)) != n_params:
            raise ValueError(f"names: expected {n_params} distinct names, got {len(self.names)}")
        if schedule not in SCHEDULES:
            raise ValueError(f"schedule: expected one of {SCHEDULES}, got {schedule!r}")
        self.schedule = schedule
        self.lower, self.upper = self._parse_bounds(bounds)
        if schedule == "sidpac" and (
            np.isfinite(self.lower).any() or np.isfinite(self.upper).any()
        ):
            raise ValueError("bounds: the 'sidpac' schedule has no bounds; use schedule='default'")
        if np.any(self.p0 < self.lower) or np.any(self.p0 > self.upper):
            bad = [
                n
                for n, p, lo, hi in zip(self.names, self.p0, self.lower, self.upper, strict=True)
                if not lo <= p <= hi
            ]
            raise ValueError(f"p0: start values outside the bounds for {', '.join(bad)}")
        self.initial_state_mask = _index_mask(initial_state, self.names, "initial_state")
        self.output_names = tuple(output_names) if output_names is not None else ()
        self.output_units = tuple(output_units) if output_units is not None else ()
        self.noise_covariance = noise_covariance
        self.max_iterations = (
            (500 if schedule == "sidpac" else 100)
            if max_iterations is None
            else int(max_iterations)
        )
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations: must be >= 1, got {max_iterations}")
        for label, value in (
            ("cost_rtol", cost_rtol),
            ("step_tol", step_tol),
            ("R_rtol", R_rtol),
            ("rel_step", rel_step),
            ("abs_step", abs_step),
        ):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{label}: must be a positive number, got {value}")
        self.cost_rtol = float(cost_rtol)
        self.step_tol = float(step_tol)
        self.R_rtol = float(R_rtol)
        self.rel_step = float(rel_step)
        self.abs_step = float(abs_step)
        self.svd_rcond = svd_rcond
        self.max_step_rejections = int(max_step_rejections)
        if colored_autocorrelation not in ("biased", "unbiased"):
            raise ValueError(
                f"colored_autocorrelation: expected 'biased' or 'unbiased', "
                f"got {colored_autocorrelation!r}"
            )
        if isinstance(colored_max_lag, str) and colored_max_lag != "auto":
            raise ValueError(
                f"colored_max_lag: expected an int, None or 'auto', got {colored_max_lag!r}"
            )
        self.colored_autocorrelation = colored_autocorrelation
        self.colored_max_lag = colored_max_lag
        self.colored_lag_window = colored_lag_window
        self._parse_prior(prior)
        self.result_: OutputErrorResult | None = None
        self._n_evals = 0

    # ---- set-up helpers ------------------------------------------------------------

    def _parse_bounds(self, bounds) -> tuple[np.ndarray, np.ndarray]:
        n = self.p0.size
        lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
        if bounds is None:
            return lower, upper
        if isinstance(bounds, Mapping):
            for name, pair in bounds.items():
                if name not in self.names:
                    raise ValueError(f"bounds: unknown parameter name {name!r}")
                lo, hi = pair
                j = self.names.index(name)
                lower[j] = -np.inf if lo is None else float(lo)
                upper[j] = np.inf if hi is None else float(hi)
        else:
            if len(bounds) != 2:
                raise ValueError("bounds: expected (lower, upper) or {name: (lower, upper)}")
            lower = np.broadcast_to(np.asarray(bounds[0], dtype=float), (n,)).copy()
            upper = np.broadcast_to(np.asarray(bounds[1], dtype=float), (n,)).copy()
        if np.any(lower >= upper) or np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
            raise ValueError("bounds: every lower bound must be below its upper bound")
        return lower, upper

    def _parse_prior(self, prior) -> None:
        n = self.p0.size
        self.prior_mean, self.prior_weight = np.zeros(n), np.zeros(n)
        if not prior:
            return
        if self.schedule != "default":
            raise ValueError("prior: only the 'default' schedule takes a prior")
        for name, pair in prior.items():
            if name not in self.names:
                raise ValueError(f"prior: unknown parameter name {name!r}")
            try:
                mean, sd = (float(x) for x in pair)
            except (TypeError, ValueError):
                raise ValueError(f"prior[{name!r}]: expected (mean, sd), got {pair!r}") from None
            if not (math.isfinite(mean) and math.isfinite(sd) and sd > 0.0):
                raise ValueError(f"prior[{name!r}]: needs a finite mean and a positive sd")
            j = self.names.index(name)
            self.prior_mean[j], self.prior_weight[j] = mean, sd**-2

    def prior_chi2(self, p) -> float:
        """``sum ((p - mean) / sd)^2`` of the prior at ``p`` (0 without a prior)."""
        d = np.asarray(p, dtype=float) - self.prior_mean
        return float(np.sum(self.prior_weight * d * d))

    def _add_prior(self, M, g, p):
        """Posterior information and gradient: ``M + diag(w)``, ``g - w (p - mean)``."""
        if not self.prior_weight.any():
            return M, g
        return M + np.diag(self.prior_weight), g - self.prior_weight * (p - self.prior_mean)

    # ---- model evaluation ----------------------------------------------------------

    def _simulate_batch(self, P: np.ndarray) -> np.ndarray:
        P = np.atleast_2d(np.asarray(P, dtype=float))
        if self.model_batch is not None:
            Y = np.asarray(self.model_batch(P), dtype=float)
            if Y.ndim == 2:
                Y = Y[:, :, None]
        else:
            Y = np.stack([self._as_2d(self.model(p)) for p in P])
        self._n_evals += P.shape[0]
        if Y.ndim != 3 or Y.shape[0] != P.shape[0]:
            raise ValueError(f"model_batch: expected outputs of shape (B, N, n_y), got {Y.shape}")
        return Y

    @staticmethod
    def _as_2d(y) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        return y[:, None] if y.ndim == 1 else y

    def _simulate(self, p: np.ndarray) -> np.ndarray:
        if self.model is not None:
            self._n_evals += 1
            return self._as_2d(self.model(np.asarray(p, dtype=float)))
        return self._simulate_batch(p[None, :])[0]

    def _sensitivities(self, p: np.ndarray, y: np.ndarray) -> np.ndarray:
        return central_difference_sensitivities(
            self._simulate_batch,
            p,
            rel_step=self.rel_step,
            abs_step=self.abs_step,
            lower=self.lower,
            upper=self.upper,
            y_nominal=y,
        )

    def sensitivities(self, p=None) -> np.ndarray:
        """Central-difference output sensitivities at ``p`` (default the estimate).

        Returns
        -------
        numpy.ndarray, shape (N, n_y, n_p)
        """
        p = self._resolve_p(p)
        return self._sensitivities(p, self._simulate(p))

    # ---- scikit-learn style interface ------------------------------------------------

    def _resolve_p(self, p) -> np.ndarray:
        if p is None:
            if self.result_ is None:
                raise ValueError("p: no fitted parameters yet; call fit() or pass p")
            return self.result_.parameters
        p = np.asarray(p, dtype=float).ravel()
        if p.size != self.p0.size:
            raise ValueError(f"p: expected {self.p0.size} parameters, got {p.size}")
        return p

    def predict(self, p=None) -> np.ndarray:
        """Simulated outputs ``y (N, n_y)`` at ``p`` (default: the fitted parameters)."""
        return self._simulate(self._resolve_p(p))

    def score(self, z, p=None) -> float:
        """Coefficient of determination of the simulated outputs, averaged over outputs.

        ``mean_k [1 - sum_i v_ik^2 / sum_i (z_ik - mean(z_k))^2]``; 1 is a perfect fit
        (higher is better, as scikit-learn's ``score``).
        """
        z = self._check_data(z)
        v = z - self.predict(p)
        ss = np.sum((z - z.mean(axis=0)) ** 2, axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            return float(np.mean(1.0 - np.sum(v**2, axis=0) / ss))

    def cost(self, z, p=None, noise_covariance=None) -> float:
        """``J = 1/2 sum v' R^-1 v`` at ``p``; ``R`` defaults to the mean squared residuals."""
        z = self._check_data(z)
        v = z - self.predict(p)
        if noise_covariance is None:
            R = np.mean(v**2, axis=0)
        else:
            R = self._diag(noise_covariance, z.shape[1])
        return float(0.5 * np.sum(v**2 / R))

    def _check_data(self, z) -> np.ndarray:
        z = self._as_2d(z)
        if z.ndim != 2 or z.shape[0] < 2:
            raise ValueError(f"z: expected measured outputs of shape (N, n_y), got {z.shape}")
        if not np.all(np.isfinite(z)):
            raise ValueError("z: measured outputs must be finite")
        return z

    @staticmethod
    def _diag(R, n_outputs: int) -> np.ndarray:
        R = np.asarray(R, dtype=float)
        if R.ndim == 2:
            if R.shape != (n_outputs, n_outputs) or np.any(R - np.diag(np.diag(R))):
                raise ValueError(
                    f"noise_covariance: expected a diagonal ({n_outputs}, {n_outputs})"
                )
            R = np.diag(R)
        if R.shape != (n_outputs,) or np.any(~np.isfinite(R)) or np.any(R <= 0.0):
            raise ValueError(f"noise_covariance: expected {n_outputs} positive diagonal entries")
        return R.copy()

    def _fixed_R(self, n_outputs: int) -> np.ndarray | None:
        if self.noise_covariance is None:
            return None
        return self._diag(self.noise_covariance, n_outputs)

    # ---- fitting -------------------------------------------------------------------

    def fit(self, z, *, time_s=None) -> OutputErrorResult:
        """Estimate the parameters from measured outputs ``z``.

        Parameters
        ----------
        z : array_like, shape (N, n_y) or (N,)
            Measured outputs on the model's sample grid.
        time_s : array_like, shape (N,), optional
            Sample times, kept for :meth:`OutputErrorResult.plot`.

        Returns
        -------
        OutputErrorResult
            Also stored as ``self.result_``. ``converged`` is False (with the reason in
            ``message``) if the criteria were not met; the estimate is then the last
            accepted iterate.
        """
        z = self._check_data(z)
        if time_s is not None:
            time_s = np.asarray(time_s, dtype=float)
            if time_s.shape != (z.shape[0],):
                raise ValueError(f"time_s: expected {z.shape[0]} samples, got {time_s.shape}")
        self._n_evals = 0
        p = self.p0.copy()
        y = self._simulate(p)
        if y.shape != z.shape:
            raise ValueError(f"model: returned outputs of shape {y.shape}, data z has {z.shape}")
        if not np.all(np.isfinite(y)):
            raise ValueError("model: non-finite outputs at the start values p0")
        # Floor for R_kk so that an exactly fitted output cannot make R singular.
        self._R_floor = (100.0 * np.finfo(float).eps) ** 2 * np.maximum(
            np.mean(z**2, axis=0), np.finfo(float).tiny
        )
        self._rcond = z.shape[0] * np.finfo(float).eps if self.svd_rcond is None else self.svd_rcond
        if self.schedule == "sidpac":
            state = self._run_sidpac(z, p, y)
        else:
            state = self._run_default(z, p, y)
        self.result_ = self._finalize(z, time_s, **state)
        return self.result_

    def _estimate_R(self, z: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.maximum(np.mean((z - y) ** 2, axis=0), self._R_floor)

    @staticmethod
    def _cost(z: np.ndarray, y: np.ndarray, R: np.ndarray) -> float:
        if not np.all(np.isfinite(y)):
            return math.inf
        return float(0.5 * np.sum((z - y) ** 2 / R))

    @staticmethod
    def _info_and_gradient(S: np.ndarray, v: np.ndarray, R: np.ndarray):
        weighted = S / R[None, :, None]
        n_params = S.shape[2]
        M = S.reshape(-1, n_params).T @ weighted.reshape(-1, n_params)
        g = weighted.reshape(-1, n_params).T @ v.reshape(-1)
        return 0.5 * (M + M.T), g

    def _run_sidpac(self, z, p, y) -> dict:
        """SIDPAC oe.m schedule: every step accepted, decision points, R relaxation."""
        R = self._fixed_R(z.shape[1])
        estimate_R = R is None
        if estimate_R:
            R = self._estimate_R(z, y)
        pct_R = np.full(z.shape[1], 100.0)  # "not settled" before the first update
        steps_to_decision, n_steps, n_R = 1, 0, 0
        converged, message, history = False, "", []
        while steps_to_decision > 0 and n_steps < self.max_iterations:
            steps_to_decision -= 1
            S = self._sensitivities(p, y)
            if not np.all(np.isfinite(S)):
                message = f"non-finite sensitivities at step {n_steps + 1}"
                break
            v = z - y
            M, g = self._info_and_gradient(S, v, R)
            J = self._cost(z, y, R)
            M_inv, _ = pseudo_inverse(M, self._rcond)
            dp = M_inv @ g
            p_new = p + dp
            y_new = self._simulate(p_new)
            J_new = self._cost(z, y_new, R)
            history.append({"iteration": n_steps + 1, "cost": J, "cost_new": J_new})
            if not math.isfinite(J_new) or abs(J_new) > _SIDPAC_DIVERGE * abs(J):
                message = (
                    f"modified Newton-Raphson step {n_steps + 1} raised the cost from {J:.6g} to "
                    f"{J_new:.6g} (SIDPAC would switch to a simplex search, not done here)"
                )
                break
            if steps_to_decision <= 0:
                R_settled = bool(np.all(np.abs(pct_R) <= _SIDPAC_R_PCT))
                step_ok = (
                    np.all(np.abs(dp) < _SIDPAC_DP_TOL)
                    and np.all(np.abs(g) < _SIDPAC_GRAD_TOL)
                    and abs((J_new - J) / J) < _SIDPAC_COST_RTOL
                )
                if step_ok and (R_settled or not estimate_R):
                    converged = True
                    steps_to_decision = 0
                elif step_ok:
                    R_new = self._estimate_R(z, y_new)
                    pct_R = 100.0 * (R_new - R) / R
                    R = R_new
                    n_R += 1
                    history[-1]["R_change_pct"] = float(np.max(np.abs(pct_R)))
                    steps_to_decision = _SIDPAC_STEPS_AFTER_R
                else:
                    steps_to_decision = _SIDPAC_STEPS_NOT_CONVERGED
            p, y = p_new, y_new
            n_steps += 1
        if converged:
            message = (
                f"SIDPAC decision-point criteria met after {n_steps} steps "
                f"(|dp| < {_SIDPAC_DP_TOL:g}, |g| < {_SIDPAC_GRAD_TOL:g}, "
                f"|dJ|/J < {_SIDPAC_COST_RTOL:g}, last R update <= {_SIDPAC_R_PCT:g} %)"
            )
        elif not message:
            message = f"iteration limit ({self.max_iterations}) reached before convergence"
        if estimate_R:
            R = self._estimate_R(z, y)
        return dict(
            p=p,
            y=y,
            R=R,
            iterations=n_steps,
            n_R=n_R,
            converged=converged,
            message=message,
            history=history,
        )

    def _damped_step(self, M, g, lam, p):
        """Levenberg-Marquardt step, projected on the bounds (active-set freeze)."""
        n_params = p.size
        at_lower = p <= self.lower
        at_upper = p >= self.upper
        fixed = (at_lower & (g < 0.0)) | (at_upper & (g > 0.0))
        dp = np.zeros(n_params)
        for _ in range(n_params + 1):
            free = ~fixed
            dp[:] = 0.0
            if free.any():
                Mf = M[np.ix_(free, free)]
                if lam > 0.0:
                    Mf = Mf + lam * np.diag(np.diag(Mf))
                Mf_inv, _ = pseudo_inverse(Mf, self._rcond)
                dp[free] = Mf_inv @ g[free]
            outward = free & ((at_lower & (dp < 0.0)) | (at_upper & (dp > 0.0)))
            if not outward.any():
                break
            fixed |= outward
        return np.clip(p + dp, self.lower, self.upper)

    def _objective(self, z, y, R, estimate_R: bool, p) -> float:
        """Cost at fixed R, or the concentrated negative log-likelihood if R is estimated,
        plus half the prior's chi-square.

        With ``R = diag(mean v^2)`` the likelihood maximised over R is, up to a constant,
        ``(N/2) sum_k log(mean v_k^2)``; a decrease of it is the acceptance test.
        """
        if not np.all(np.isfinite(y)):
            return math.inf
        prior = 0.5 * self.prior_chi2(p)
        if not estimate_R:
            return self._cost(z, y, R) + prior
        return float(0.5 * z.shape[0] * np.sum(np.log(self._estimate_R(z, y)))) + prior

    def _run_default(self, z, p, y) -> dict:
        """Damped Newton on the concentrated likelihood (or J for a fixed R)."""
        n_samples, n_outputs = z.shape
        R = self._fixed_R(n_outputs)
        estimate_R = R is None
        if estimate_R:
            R = self._estimate_R(z, y)
        lam, n_steps, n_R = 0.0, 0, 0
        converged, message, history = False, "", []
        R_change = math.inf if estimate_R else 0.0
        objective = self._objective(z, y, R, estimate_R, p)
        for _ in range(self.max_iterations):
            S = self._sensitivities(p, y)
            if not np.all(np.isfinite(S)):
                bad = [self.names[j] for j in np.flatnonzero(~np.all(np.isfinite(S), axis=(0, 1)))]
                message = (
                    f"non-finite model outputs on both sides of the sensitivity runs for "
                    f"{', '.join(bad)} at iteration {n_steps + 1}"
                )
                break
            v = z - y
            M, g = self._info_and_gradient(S, v, R)
            M, g = self._add_prior(M, g, p)
            J = self._cost(z, y, R) + 0.5 * self.prior_chi2(p)
            cost_scale = J if J > 0.0 else 1.0
            M_inv, _ = pseudo_inverse(M, self._rcond)
            se = np.sqrt(np.maximum(np.diag(M_inv), 0.0))
            scale = np.where(se > 0.0, se, np.maximum(np.abs(p), self.abs_step))
            curvature, curvature_kind = M, "gauss-newton"
            if estimate_R:
                # Hessian of the concentrated likelihood: M - (2/N) sum_k h_k h_k', with
                # h_k the share of output k in g. Dropping the second term (plain
                # Gauss-Newton with R relaxed between steps) converges only linearly.
                h = np.einsum("kia,ki->ia", S, v) / R[:, None]
                H = M - (2.0 / n_samples) * (h.T @ h)
                eig = np.linalg.eigvalsh(H)
                if eig[0] > self._rcond * eig[-1]:
                    curvature, curvature_kind = H, "likelihood"
            # The undamped step measures convergence: a step shortened by damping or
            # halving is small without the iterate being close to the optimum.
            dp_full = self._damped_step(curvature, g, 0.0, p) - p
            full_step_se = float(np.max(np.abs(dp_full) / scale))
            predicted = 0.5 * float(g @ dp_full) / cost_scale
            accepted, fraction = False, 1.0
            for _attempt in range(self.max_step_rejections + 1):
                target = p + dp_full if lam == 0.0 else self._damped_step(curvature, g, lam, p)
                p_try = p + fraction * (target - p)
                y_try = self._simulate(p_try)
                objective_try = self._objective(z, y_try, R, estimate_R, p_try)
                if objective_try <= objective + _ACCEPT_RTOL * cost_scale:
                    accepted = True
                    break
                # Halve along the same direction first (it keeps a good Gauss-Newton
                # direction that merely overshoots), then increase the damping.
                if fraction > 0.125:
                    fraction *= 0.5
                else:
                    fraction = 1.0
                    lam = 1e-3 if lam == 0.0 else 10.0 * lam
            if not accepted:
                # No decrease along any trial step: stationary to round-off if the
                # undamped step is itself negligible.
                if (
                    predicted <= self.cost_rtol
                    and full_step_se < self.step_tol
                    and R_change < self.R_rtol
                ):
                    converged = True
                    message = (
                        f"converged after {n_steps} iterations (no further decrease at "
                        f"round-off level; R change {R_change:.2g})"
                    )
                else:
                    message = (
                        f"step control failed at iteration {n_steps + 1}: no trial step "
                        f"reduced the cost {J:.6g} ({self.max_step_rejections} step halvings "
                        f"and damping increases)"
                    )
                break
            n_steps += 1
            cost_change = abs(objective - objective_try) / cost_scale
            p, y, objective = p_try, y_try, objective_try
            lam = 0.0 if lam < 1e-6 else 0.1 * lam
            if estimate_R:
                R_new = self._estimate_R(z, y)
                R_change = float(np.max(np.abs(R_new / R - 1.0)))
                R = R_new
                n_R += 1
            history.append(
                {
                    "iteration": n_steps,
                    "cost": J,
                    "relative_cost_change": cost_change,
                    "max_step_se": full_step_se,
                    "step_fraction": fraction,
                    "R_change": R_change,
                    "damping": lam,
                    "curvature": curvature_kind,
                }
            )
            if (
                cost_change < self.cost_rtol
                and full_step_se < self.step_tol
                and R_change < self.R_rtol
            ):
                converged = True
                message = (
                    f"converged after {n_steps} iterations: relative cost change "
                    f"{cost_change:.2g} < {self.cost_rtol:g}, max step {full_step_se:.2g} SE < "
                    f"{self.step_tol:g}, max R change {R_change:.2g} < {self.R_rtol:g}"
                )
                break
        else:
            last = history[-1] if history else {}
            message = (
                f"iteration limit ({self.max_iterations}) reached before convergence "
                f"(last step {last.get('max_step_se', math.nan):.2g} SE, "
                f"R change {last.get('R_change', math.nan):.2g})"
            )
        return dict(
            p=p,
            y=y,
            R=R,
            iterations=n_steps,
            n_R=n_R,
            converged=converged,
            message=message,
            history=history,
        )

    def _finalize(self, z, time_s, *, p, y, R, iterations, n_R, converged, message, history):
        """Information matrix, Cramer-Rao and colored covariances at the final p and R."""
        v = z - y
        S = self._sensitivities(p, y)
        n_params = p.size
        max_lag = self.colored_max_lag
        if isinstance(max_lag, str) and max_lag == "auto":
            max_lag = automatic_max_lag(v)
        if np.all(np.isfinite(S)):
            M, g = self._add_prior(*self._info_and_gradient(S, v, R), p)
            cov, rank = pseudo_inverse(M, self._rcond)
            cov_col = colored_residual_covariance(
                S,
                v,
                R,
                information_inverse=cov,
                autocorrelation=self.colored_autocorrelation,
                max_lag=max_lag,
                lag_window=self.colored_lag_window,
            )
        else:
            M = np.full((n_params, n_params), np.nan)
            g = np.full(n_params, np.nan)
            cov = cov_col = np.full((n_params, n_params), np.nan)
            rank = 0
            converged = False
            message += "; non-finite sensitivities at the estimate (no standard errors)"
        at_bound = (p <= self.lower) | (p >= self.upper)
        return OutputErrorResult(
            parameters=p.copy(),
            names=self.names,
            stderr=stderr_from_covariance(cov),
            stderr_colored=stderr_from_covariance(cov_col),
            covariance=cov,
            covariance_colored=cov_col,
            correlation=correlation_matrix(cov),
            R=np.diag(R),
            cost=self._cost(z, y, R),
            iterations=iterations,
            n_R_updates=n_R,
            converged=bool(converged),
            message=message,
            residuals=v,
            y_fit=y,
            information_matrix=M,
            gradient=g,
            initial_state_mask=self.initial_state_mask.copy(),
            at_bound=at_bound,
            p0=self.p0.copy(),
            schedule=self.schedule,
            output_names=self.output_names,
            output_units=self.output_units,
            time_s=time_s,
            n_model_evaluations=self._n_evals,
            rank=rank,
            colored_max_lag=max_lag,
            history=history,
            prior_chi2=self.prior_chi2(p),
        )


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
