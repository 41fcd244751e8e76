"""What identifying or predicting a parachute flight returns: results, report, JSON, fit.

:class:`IdentificationResult` is the identified model of one flight (its Table 2: the
estimates, their standard errors, the fit and the growing-horizon stages), with its text
report, the docs/cli.md ``identify`` JSON and its figures; :class:`PredictionResult` is a
flight predicted with given parameters (the ``predict`` JSON). Both carry the ``fit``
block of :func:`fit_block`: per-channel rms and the theta amplitude and frequency errors,
taken after :func:`transient_end_s`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.jsonsafe import to_json
from ..flightdata import FlightData
from ..params import AERO_NAMES, Parameters
from .flight_model import INITIAL_STATE_NAMES, OUTPUTS, FlightModel
from .metrics import fit_metrics
from .output_error import OutputErrorResult
from .parachute_plots import plot_aero_curves, plot_overlay
from .status import residual_checks

__all__ = [
    "IdentificationResult",
    "PredictionResult",
    "fit_block",
    "outputs_dict",
    "transient_end_s",
    "plausibility_checks",
]

#: Largest theta amplitude error (after the transient) of a plausible fit, %.
MAX_AMPLITUDE_ERROR_PCT = 50.0


def transient_end_s(time_s) -> float:
    """Start of the amplitude/frequency comparison: 30 s in, or a quarter of a short record.

    The paper's model and flight differ in the first 15 s or so (Fig. 4); the amplitude of
    docs/cli.md is taken "after the transient".
    """
    t = np.asarray(time_s)
    return float(t[0] + min(30.0, 0.25 * (t[-1] - t[0])))


def outputs_dict(y, names=OUTPUTS) -> dict:
    """The columns of an output array ``y`` (N, n_y) by channel name (default :data:`OUTPUTS`)."""
    return {k: y[:, i] for i, k in enumerate(names)}


def fit_block(model: FlightModel, y) -> dict:
    """The ``fit`` block (docs/cli.md) of ``y`` against ``model``'s flight, after the transient."""
    return fit_metrics(
        model.time_s,
        outputs_dict(model.z, model.output_names),
        outputs_dict(y, model.output_names),
        t_start_s=transient_end_s(model.time_s),
    )


def plausibility_checks(model: FlightModel, result: OutputErrorResult, fit: dict) -> list[dict]:
    """Post-fit checks that flag a fit which cannot be right, whatever the optimiser says.

    The residual of every channel against the measured channel and its whiteness
    (:func:`~pendctl.identification.status.residual_checks`), and the theta amplitude
    error after the transient (at most :data:`MAX_AMPLITUDE_ERROR_PCT`; an undefined
    amplitude of the model fails). That the estimates lie inside their physical ranges
    is the ``at_bound`` part of the status.

    Returns
    -------
    list of dict
        ``check``, ``passed`` and the measured values of each check.
    """
    checks = residual_checks(model.z, result.residuals, model.output_names)
    error_pct = float(fit["theta_rad"]["amplitude_error_pct"])
    checks.append(
        {
            "check": "theta_amplitude",
            "amplitude_error_pct": error_pct,
            "limit_pct": MAX_AMPLITUDE_ERROR_PCT,
            "passed": bool(np.isfinite(error_pct) and abs(error_pct) <= MAX_AMPLITUDE_ERROR_PCT),
        }
    )
    return checks


@dataclass(repr=False)
class IdentificationResult:
    """The identified parachute model for one flight (the Table 2 of that flight).

    Attributes
    ----------
    parameters : Parameters
        The input parameter set with the estimated aerodynamic parameters.
    estimates : dict
        ``name -> (estimate, stderr, stderr_colored)`` of the free parameters.
    result : OutputErrorResult
        The generic estimator's result (covariances, correlations, history...).
    fit : dict
        Per-channel rms, theta amplitude and frequency errors (the docs/cli.md ``fit`` block).
    simulated : dict
        Model outputs on the flight's time grid at the estimate.
    flight : FlightData
    model : FlightModel
        The model of the whole record at the estimate's settings.
    stages : list of dict
        The growing-horizon stages (``t_end_s``, ``iterations``, ``model_evaluations``,
        ``converged``, ``message``), the last one on the whole record.
    checks : list of dict
        The plausibility checks of :func:`plausibility_checks`.
    """

    parameters: Parameters
    estimates: dict
    result: OutputErrorResult
    fit: dict
    simulated: dict
    flight: FlightData
    model: FlightModel = field(repr=False)
    stages: list = field(default_factory=list)
    checks: list = field(default_factory=list)

    @property
    def converged(self) -> bool:
        """True only if the optimiser's criteria held, the information matrix has full
        rank, no estimate sits on a bound and every plausibility check passed (``status``
        ``"converged"``)."""
        return self.status == "converged"

    @property
    def optimizer_converged(self) -> bool:
        """Whether the optimiser's own stopping criteria held."""
        return bool(self.result.converged)

    @property
    def plausible(self) -> bool:
        """Whether every plausibility check passed."""
        return all(c["passed"] for c in self.checks)

    @property
    def status(self) -> str:
        """One of :data:`~pendctl.identification.status.STATUSES` (docs/cli.md)."""
        status = self.result.status
        return "implausible" if status == "converged" and not self.plausible else status

    @property
    def warnings(self) -> list[str]:
        """One line per reason the estimate is not to be trusted (empty when it is)."""
        out = []
        for name, reason in self.result.not_identifiable.items():
            out.append(f"{name} is not identifiable from this flight: {reason}")
        if self.result.bound_names:
            out.append("estimates at a bound: " + ", ".join(self.result.bound_names))
        if not self.result.converged:
            out.append(f"the fit did not converge ({self.result.message})")
        for c in self.checks:
            if c["passed"]:
                continue
            if c["check"] == "theta_amplitude":
                out.append(
                    f"implausible fit: theta amplitude error {c['amplitude_error_pct']:+.1f} % "
                    f"(limit {c['limit_pct']:g} %)"
                )
            else:
                out.append(
                    f"implausible fit: {c['output']} residual is {c['rms_ratio']:.2f} times the "
                    f"measured rms and correlated (lag-1 {c['lag1_autocorrelation']:.2f}); "
                    "check the column names and units"
                )
        return out

    @property
    def iterations(self) -> int:
        return int(self.result.iterations)

    @property
    def cost(self) -> float:
        return float(self.result.cost)

    @property
    def initial_state(self) -> np.ndarray:
        return self.model.full_vectors(self.result.parameters)[0, 5:]

    def report(self) -> str:
        """The fit report: estimates, standard errors, percent errors, correlations."""
        lines = [f"Output-error identification, flight {self.flight.name}", ""]
        if len(self.stages) > 1:
            lines.append(
                "Growing horizon (end time: iterations): "
                + ", ".join(
                    f"{s['t_end_s']:.0f} s: {s['iterations']}"
                    + ("" if s["converged"] else " (not converged)")
                    for s in self.stages
                )
            )
        lines.append(self.result.report())
        lines.append(f"Status: {self.status}")
        lines += [f"  warning: {w}" for w in self.warnings]
        lines.append("")
        lines.append("Fit (after the transient):")
        th = self.fit["theta_rad"]
        lines.append(
            f"  theta rms {th['rms']:.4g} rad, amplitude error {th['amplitude_error_pct']:+.2f} %,"
            f" frequency error {th['frequency_error_pct']:+.2f} %"
        )
        for k in self.model.output_names[1:]:
            lines.append(f"  {k} rms {self.fit[k]['rms']:.4g}")
        return "\n".join(lines)

    def __repr__(self):
        body = ", ".join(f"{k}={v[0]:.4g}±{v[2]:.2g}" for k, v in self.estimates.items())
        return f"IdentificationResult({self.flight.name}: {body}; converged={self.converged})"

    def to_dict(self) -> dict:
        """The docs/cli.md ``identify`` JSON: parameters, converged, iterations, cost, fit."""

        def num(x):
            return to_json(float(x), nonfinite="null")

        return {
            "parameters": {
                k: {"estimate": num(e), "stderr": num(s), "stderr_colored": num(sc)}
                for k, (e, s, sc) in self.estimates.items()
            },
            "converged": self.converged,
            "iterations": self.iterations,
            "cost": num(self.cost),
            "message": self.result.message,
            "fit": _json_fit(self.fit),
            "flight": self.flight.name,
            "window_s": [float(self.flight.time_s[0]), float(self.flight.time_s[-1])],
            "n_samples": self.flight.n_samples,
            "initial_state": dict(
                zip(self.model.initial_state_names, map(num, self.initial_state), strict=True)
            ),
            "stages": self.stages,
            "table1": self.parameters.to_dict(),
            "status": self.status,
            "optimizer_converged": self.optimizer_converged,
            "information_rank": int(self.result.rank),
            "not_identifiable": dict(self.result.not_identifiable),
            "at_bound": self.result.bound_names,
            "plausibility": {
                "passed": self.plausible,
                "checks": to_json(self.checks, nonfinite="null"),
            },
            "warnings": self.warnings,
            "model": self.model.model_name,
            "channels": list(self.model.output_names),
        }

    def to_pandas(self):
        """The estimates table (Table 2 of the flight): estimate and standard errors."""
        import pandas as pd

        rows = {
            name: dict(zip(("estimate", "stderr", "stderr_colored"), map(float, v), strict=True))
            for name, v in self.estimates.items()
        }
        return pd.DataFrame.from_dict(rows, orient="index").rename_axis("parameter")

    def plot(self, ax=None, fig=None, title=None):
        """Identified model vs flight data: theta, V_n3,air, V_lat,air (Figs. 4 and 9).

        ``ax``: the three panels. Returns a :class:`control.ControlPlot`.
        """
        return plot_overlay(self.flight, self.simulated, fig=fig, title=title, ax=ax)

    def plot_curves(self, database=None, fig=None, ax=None):
        """Identified C_N, C_Nadot and C_A against alpha beside a database curve (Figs. 5-7)."""
        return plot_aero_curves(self.parameters, database=database, fig=fig, ax=ax)


def _overlay_frame(flight, simulated):
    """Time, then each measured channel of ``flight`` beside the model's (``<channel>_model``)."""
    import pandas as pd

    data = {"time_s": flight.time_s}
    for key in OUTPUTS:
        data[key] = getattr(flight, key)
        data[f"{key}_model"] = simulated[key]
    return pd.DataFrame(data)


def _json_fit(fit):
    """The ``fit`` block of the JSON: every metric a float, undefined ones None."""
    return to_json(
        {ch: {k: float(v) for k, v in block.items()} for ch, block in fit.items()},
        nonfinite="null",
    )


@dataclass(repr=False)
class PredictionResult:
    """A flight predicted with given aerodynamic parameters (its own initial state fitted)."""

    parameters: Parameters
    fit: dict
    simulated: dict
    flight: FlightData
    initial_state: np.ndarray
    result: OutputErrorResult | None
    initial_state_names: tuple = INITIAL_STATE_NAMES
    model_name: str = "planar"

    def to_dict(self) -> dict:
        """The docs/cli.md ``predict`` JSON: the ``fit`` block, plus the fitted initial state."""
        out = {
            "fit": _json_fit(self.fit),
            "flight": self.flight.name,
            "initial_state": to_json(
                dict(zip(self.initial_state_names, map(float, self.initial_state), strict=True)),
                nonfinite="null",
            ),
            "parameters": {k: float(getattr(self.parameters, k)) for k in AERO_NAMES},
            "model": self.model_name,
        }
        if self.result is not None:
            out["initial_state_converged"] = bool(self.result.converged)
            out["message"] = self.result.message
        return out

    def to_pandas(self):
        """Time, then each measured channel beside the prediction (``<channel>_model``)."""
        return _overlay_frame(self.flight, self.simulated)

    def plot(self, ax=None, fig=None, title=None):
        """Prediction vs flight data, as :meth:`IdentificationResult.plot`."""
        return plot_overlay(
            self.flight, self.simulated, fig=fig, title=title, label="prediction", ax=ax
        )

    def __repr__(self):
        th = self.fit["theta_rad"]
        return (
            f"PredictionResult({self.flight.name}: amplitude error "
            f"{th['amplitude_error_pct']:+.1f} %, "
            f"frequency error {th['frequency_error_pct']:+.1f} %)"
        )
