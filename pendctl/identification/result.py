"""The result of an output-error fit and its report (lmfit / SIDPAC style).

:class:`OutputErrorResult` is what
:meth:`~pendctl.identification.output_error.OutputErrorEstimator.fit` returns: the
estimate, its Cramer-Rao and colored-residual uncertainty, the noise covariance, the
convergence record (``converged``, alias ``success``, and ``message``, as
:class:`scipy.optimize.OptimizeResult`), a text report, a JSON summary and a plot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.plotting import control_plot, panel_axes
from .status import fit_status

__all__ = ["OutputErrorResult"]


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
        True only if the schedule's convergence criteria were met (also as
        :attr:`success`). Whether the estimate can be trusted is :attr:`status`.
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
    not_identifiable : dict
        ``name -> reason`` of the parameters the information matrix does not determine
        (:func:`~pendctl.identification.status.identifiability`); their Cramer-Rao
        errors are meaningless (the pseudo-inverse gives 0 along a null direction).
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
    not_identifiable: dict = field(default_factory=dict)

    # ---- derived views -------------------------------------------------------------

    @property
    def success(self) -> bool:
        """Same as ``converged`` (the name :func:`scipy.optimize.least_squares` uses)."""
        return self.converged

    @property
    def bound_names(self) -> list[str]:
        """Names of the estimates that sit on a bound."""
        return [n for n, b in zip(self.names, self.at_bound, strict=True) if b]

    @property
    def status(self) -> str:
        """``"converged"`` only if the optimiser's criteria held, the information matrix
        has full rank and no estimate sits on a bound; otherwise ``"not_identifiable"``,
        ``"at_bound"`` or ``"not_converged"``
        (:func:`~pendctl.identification.status.fit_status`)."""
        return fit_status(
            optimizer_converged=self.converged,
            not_identifiable=self.not_identifiable,
            at_bound=self.bound_names,
        )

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
        lines = self._report_summary()
        lines += ["[[Parameters]]", *self._report_rows(~self.initial_state_mask)]
        if self.initial_state_mask.any():
            lines += ["[[Initial state]]", *self._report_rows(self.initial_state_mask)]
        lines += self._report_noise()
        lines += self._report_correlations(correlation_threshold)
        return "\n".join(lines)

    def _report_summary(self) -> list[str]:
        """The ``[[Output-error fit]]`` block: schedule, convergence, sizes, cost."""
        n_samples, n_outputs = self.residuals.shape
        return [
            f"[[Output-error fit]]  schedule={self.schedule!r}",
            f"    converged          = {self.converged}",
            f"    status             = {self.status}",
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

    def _report_rows(self, mask) -> list[str]:
        """Header and one row per parameter selected by ``mask``."""
        out = [
            f"    {'name':<16s}{'estimate':>16s}{'CR s.e.':>12s}{'colored s.e.':>14s}"
            f"{'CR %':>9s}{'colored %':>11s}"
        ]
        for j in np.flatnonzero(mask):
            flag = "  (at bound)" if self.at_bound[j] else ""
            if self.names[j] in self.not_identifiable:
                flag += "  (not identifiable)"
            out.append(
                f"    {self.names[j]:<16s}{self.parameters[j]:>16.8e}{self.stderr[j]:>12.4e}"
                f"{self.stderr_colored[j]:>14.4e}{self.percent_error[j]:>9.2f}"
                f"{self.percent_error_colored[j]:>11.2f}{flag}"
            )
        return out

    def _report_noise(self) -> list[str]:
        """The ``[[Output noise]]`` block: ``R_kk`` and rms residual per output."""
        lines = ["[[Output noise]]", f"    {'output':<16s}{'R_kk':>14s}{'rms residual':>14s}"]
        for k in range(self.residuals.shape[1]):
            name = self.output_names[k] if self.output_names else f"y{k}"
            lines.append(f"    {name:<16s}{self.R[k, k]:>14.6e}{self.rms[k]:>14.6e}")
        return lines

    def _report_correlations(self, threshold: float) -> list[str]:
        """The ``[[Correlations]]`` block: pairs with ``|r| >= threshold``, strongest first."""
        pairs = [
            (abs(self.correlation[a, b]), a, b)
            for a in range(len(self.names))
            for b in range(a + 1, len(self.names))
            if abs(self.correlation[a, b]) >= threshold
        ]
        lines = [f"[[Correlations]]  (|r| >= {threshold:g})"]
        if not pairs:
            lines.append("    none")
        for _, a, b in sorted(pairs, reverse=True):
            name = f"C({self.names[a]}, {self.names[b]})"
            lines.append(f"    {name:<36s} = {self.correlation[a, b]:+.4f}")
        return lines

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
            "status": self.status,
            "not_identifiable": dict(self.not_identifiable),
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

    def to_pandas(self):
        """The parameter table: estimate, Cramer-Rao and colored-residual standard errors."""
        import pandas as pd

        return pd.DataFrame(
            {
                "estimate": self.parameters,
                "stderr": self.stderr,
                "stderr_colored": self.stderr_colored,
                "at_bound": np.asarray(self.at_bound, bool),
            },
            index=pd.Index(list(self.names), name="parameter"),
        )

    def plot(self, ax=None, *, time_s=None, fig=None):
        """Measured and model outputs (left) and residuals (right), one row per output.

        Parameters
        ----------
        time_s : array_like, optional
            Sample times; default the ``time_s`` given to ``fit``, else sample index.
        ax : array_like of matplotlib Axes, optional
            The (n_outputs, 2) panels to draw on.
        fig : matplotlib.figure.Figure, optional
            Figure to draw into (with ``ax`` None).

        Returns
        -------
        control.ControlPlot
            ``axes`` of shape (n_outputs, 2).
        """
        n_samples, n_outputs = self.residuals.shape
        t = self.time_s if time_s is None else np.asarray(time_s, dtype=float)
        xlabel = "time (s)"
        if t is None:
            t, xlabel = np.arange(n_samples), "sample"
        axes = panel_axes(
            ax, (n_outputs, 2), fig=fig, figsize=(10.0, 1.9 * n_outputs + 0.8), sharex=True
        )
        fig = axes[0, 0].figure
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
        for panel in axes[-1]:
            panel.set_xlabel(xlabel)
        fig.tight_layout()
        return control_plot(axes)
