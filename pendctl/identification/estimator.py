"""The output-error estimator: validated settings, model evaluations, the fit.

:class:`OutputErrorEstimator` validates its settings once, evaluates the model, forms
the cost, the information matrix and the gradient, hands the iteration to the schedule
(:mod:`~pendctl.identification.schedules`) and turns the final iterate into an
:class:`~pendctl.identification.result.OutputErrorResult` with Cramer-Rao and
colored-residual uncertainties. The method is described in
:mod:`pendctl.identification.output_error`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from .prior import GaussianPrior
from .result import OutputErrorResult
from .schedules import SCHEDULES, run_default, run_sidpac
from .sensitivities import central_difference_sensitivities
from .status import identifiability
from .uncertainty import (
    automatic_max_lag,
    colored_residual_covariance,
    correlation_matrix,
    pseudo_inverse,
    stderr_from_covariance,
)

__all__ = ["OutputErrorEstimator"]

_RUN_SCHEDULE = {"default": run_default, "sidpac": run_sidpac}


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
        self._set_model(model, model_batch)
        self._set_parameters(p0, names)
        self._set_schedule_and_bounds(schedule, bounds)
        self.initial_state_mask = _index_mask(initial_state, self.names, "initial_state")
        self.output_names = tuple(output_names) if output_names is not None else ()
        self.output_units = tuple(output_units) if output_units is not None else ()
        self.noise_covariance = noise_covariance
        self._set_iteration_settings(
            max_iterations=max_iterations,
            cost_rtol=cost_rtol,
            step_tol=step_tol,
            R_rtol=R_rtol,
            rel_step=rel_step,
            abs_step=abs_step,
            svd_rcond=svd_rcond,
            max_step_rejections=max_step_rejections,
        )
        self._set_colored_settings(colored_autocorrelation, colored_max_lag, colored_lag_window)
        self._set_prior(prior)
        self.result_: OutputErrorResult | None = None
        self._n_evals = 0

    # ---- validation of the settings (once, at construction) --------------------------

    def _set_model(self, model, model_batch) -> None:
        if model is None and model_batch is None:
            raise ValueError("model: give a model callable or model_batch")
        if model is not None and not callable(model):
            raise ValueError("model: expected a callable p -> y")
        if model_batch is not None and not callable(model_batch):
            raise ValueError("model_batch: expected a callable P -> Y")
        self.model = model
        self.model_batch = model_batch

    def _set_parameters(self, p0, names) -> None:
        self.p0 = np.asarray(p0, dtype=float).ravel()
        if self.p0.size == 0 or not np.all(np.isfinite(self.p0)):
            raise ValueError("p0: expected a non-empty vector of finite start values")
        n_params = self.p0.size
        self.names = (
            tuple(f"p_{j}" for j in range(n_params)) if names is None else tuple(map(str, names))
        )
        if len(self.names) != n_params or len(set(self.names)) != n_params:
            raise ValueError(f"names: expected {n_params} distinct names, got {len(self.names)}")

    def _set_schedule_and_bounds(self, schedule: str, bounds) -> None:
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

    def _set_iteration_settings(
        self,
        *,
        max_iterations,
        cost_rtol,
        step_tol,
        R_rtol,
        rel_step,
        abs_step,
        svd_rcond,
        max_step_rejections,
    ) -> None:
        self.max_iterations = (
            (500 if self.schedule == "sidpac" else 100)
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

    def _set_colored_settings(self, autocorrelation, max_lag, lag_window) -> None:
        if autocorrelation not in ("biased", "unbiased"):
            raise ValueError(
                f"colored_autocorrelation: expected 'biased' or 'unbiased', got {autocorrelation!r}"
            )
        if isinstance(max_lag, str) and max_lag != "auto":
            raise ValueError(f"colored_max_lag: expected an int, None or 'auto', got {max_lag!r}")
        self.colored_autocorrelation = autocorrelation
        self.colored_max_lag = max_lag
        self.colored_lag_window = lag_window

    def _set_prior(self, prior) -> None:
        if prior and self.schedule != "default":
            raise ValueError("prior: only the 'default' schedule takes a prior")
        self._prior = GaussianPrior.from_mapping(prior, self.names)

    # ---- prior -----------------------------------------------------------------------

    @property
    def prior_mean(self) -> np.ndarray:
        """Means of the Gaussian prior (0 where a parameter has none)."""
        return self._prior.mean

    @property
    def prior_weight(self) -> np.ndarray:
        """``1 / sd^2`` of the Gaussian prior (0 where a parameter has none)."""
        return self._prior.weight

    def prior_chi2(self, p) -> float:
        """``sum ((p - mean) / sd)^2`` of the prior at ``p`` (0 without a prior)."""
        return self._prior.chi2(p)

    def _add_prior(self, M, g, p):
        """Posterior information and gradient: ``M + diag(w)``, ``g - w (p - mean)``."""
        return self._prior.add_to(M, g, p)

    # ---- model evaluation ------------------------------------------------------------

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

    # ---- fitting ---------------------------------------------------------------------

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
            Also stored as ``self.result_``. ``converged`` (alias ``success``) is False,
            with the reason in ``message``, if the criteria were not met; the estimate is
            then the last accepted iterate.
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
        state = _RUN_SCHEDULE[self.schedule](self, z, p, y)
        self.result_ = self._finalize(z, time_s, **state)
        return self.result_

    # ---- noise covariance, cost and information (used by the schedules) --------------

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
        undetermined = identifiability(M, p, self.names, rcond=self._rcond)
        if rank < n_params and not undetermined:
            # Rank lost in the unscaled M only: name the members of its null directions.
            _, _, vt = np.linalg.svd(M)
            for vector in vt[rank:]:
                for j in np.flatnonzero(np.abs(vector) > 0.2):
                    undetermined[self.names[j]] = f"information rank {rank} of {n_params}"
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
            not_identifiable=undetermined,
        )
