"""Output-error identification of the parachute model from flight data (paper Sec. III).

:class:`FlightModel` turns one flight into the "parameters -> simulated outputs" map the
generic :class:`~pendctl.identify.OutputErrorEstimator` needs: the full planar model
driven by the flight's in-plane wind (and vertical wind when the file has it), sampled
on the flight's own time grid, with outputs theta, V_n3,air and V_lat,air. The
parameter vector holds the free aerodynamic parameters of Eq. 7 and, by default, the
initial state (effects.md: a self-excited oscillation fitted from a guessed phase is
dominated by phase error):

``theta0_rad, theta_dot0_rad_s``
    swing angle and rate at the first sample;
``u_air0_fps, w_air0_fps``
    horizontal (signed, along n1) and vertical CM velocity relative to the air.

Density is held at the flight's (or preset's) constant value, as in the baseline model.

Examples
--------
>>> import pendctl
>>> from pendctl.synthetic import synthetic_flight
>>> est = identify(synthetic_flight("cdt311"))
>>> est.converged
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..flightdata import FlightData
from ..params import AERO_NAMES, Parameters, preset
from ..simulate import Simulator, Wind
from .metrics import fit_metrics
from .output_error import OutputErrorEstimator, OutputErrorResult

__all__ = [
    "OUTPUTS",
    "INITIAL_STATE_NAMES",
    "DEFAULT_BOUNDS",
    "FlightModel",
    "IdentificationResult",
    "PredictionResult",
    "identify",
    "predict",
    "transient_end_s",
]

OUTPUTS = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")
OUTPUT_UNITS = ("rad", "ft/s", "ft/s")
INITIAL_STATE_NAMES = ("theta0_rad", "theta_dot0_rad_s", "u_air0_fps", "w_air0_fps")

#: Physical bounds of the free parameters (the estimator projects steps onto them).
DEFAULT_BOUNDS = {
    "CA0": (0.05, 3.0),
    "CA_alpha": (-3.0, 3.0),
    "alpha_o": (0.02, 1.2),
    "CN_alpha": (0.005, 5.0),
    "CN_alphadot": (-10.0, 10.0),
    "theta0_rad": (-1.5, 1.5),
    "theta_dot0_rad_s": (-1.5, 1.5),
    "u_air0_fps": (-150.0, 150.0),
    "w_air0_fps": (0.5, 300.0),
}


def transient_end_s(time_s) -> float:
    """Start of the amplitude/frequency comparison: 30 s in, or a quarter of a short record.

    The paper's model and flight differ in the first 15 s or so (Fig. 4); the amplitude of
    cli.md is taken "after the transient".
    """
    t = np.asarray(time_s)
    return float(t[0] + min(30.0, 0.25 * (t[-1] - t[0])))


def _initial_rate(time_s, theta, span_s=2.0):
    """theta_dot at the first sample from a local quadratic fit (robust to noise)."""
    m = time_s <= time_s[0] + span_s
    if m.sum() < 5:
        m = slice(0, min(5, time_s.size))
    c = np.polyfit(time_s[m] - time_s[0], theta[m], 2)
    return float(c[1]), float(c[2])


class FlightModel:
    """The baseline parachute model on one flight, as "parameters -> outputs".

    Parameters
    ----------
    flight : FlightData
    params : Parameters, optional
        Table 1 values and start values of the aerodynamic parameters; default the flight's
        sidecar parameters over ``cdt311``.
    free : sequence of str, optional
        Names of the estimated entries: any of :data:`~pendctl.params.AERO_NAMES` and
        :data:`INITIAL_STATE_NAMES`. Default all five aerodynamic parameters plus the
        initial state.
    initial_state : array_like (4,), optional
        Fixed values of (theta0, theta_dot0, u_air0, w_air0) for entries not in ``free``;
        default the values read off the first samples (:meth:`initial_state_guess`).
    max_step_s : float
        Longest integration step (see :mod:`pendctl.simulate`).
    """

    def __init__(
        self,
        flight: FlightData,
        params: Parameters | None = None,
        free=None,
        initial_state=None,
        max_step_s: float = 0.05,
    ):
        if flight.v_down_air_fps is None or flight.wind_plane_fps is None:
            raise ValueError(
                f"{flight.name or 'flight'}: the parachute model needs v_down_air_fps, "
                "v_lat_air_fps and a wind column"
            )
        self.flight = flight
        self.params = params if params is not None else flight.parameters()
        all_names = AERO_NAMES + INITIAL_STATE_NAMES
        self.free = tuple(all_names if free is None else free)
        unknown = [n for n in self.free if n not in all_names]
        if unknown:
            raise ValueError(f"free: unknown parameter {unknown[0]!r}")
        t = flight.time_s - flight.time_s[0]
        wind_down = flight.wind_down_fps if flight.wind_down_fps is not None else np.zeros_like(t)
        self.wind = Wind(t, flight.wind_plane_fps, wind_down)
        self.sim = Simulator(
            self.params, "full", duration=float(t[-1]), dt=flight.dt_s, wind=self.wind,
            max_step_s=max_step_s,
        )  # fmt: skip
        if self.sim.n_out != flight.n_samples:
            raise ValueError(
                f"{flight.name or 'flight'}: time_s is not a uniform grid "
                f"({flight.n_samples} samples, {self.sim.n_out} expected)"
            )
        self.time_s = flight.time_s
        self.z = np.column_stack([getattr(flight, k) for k in OUTPUTS])
        self.fixed_initial_state = (
            self.initial_state_guess()
            if initial_state is None
            else np.asarray(initial_state, dtype=float)
        )
        full = np.concatenate([self.params.aero_vector(), self.fixed_initial_state])
        self._template = full
        self._index = np.array([all_names.index(n) for n in self.free])

    # ------------------------------------------------------------------ vectors
    def initial_state_guess(self) -> np.ndarray:
        """(theta0, theta_dot0, u_air0, w_air0) read off the first samples.

        The sign of u_air0 is not in V_lat,air = |u - W_x|; the swing picks it: the CM
        moves opposite to the canopy, so u_air0 takes the sign of theta_dot0.
        """
        f = self.flight
        theta_dot0, theta0 = _initial_rate(f.time_s, f.theta_rad)
        sign = 1.0 if theta_dot0 >= 0 else -1.0
        return np.array([theta0, theta_dot0, sign * f.v_lat_air_fps[0], f.v_down_air_fps[0]])

    @property
    def p0(self) -> np.ndarray:
        return self._template[self._index].copy()

    def full_vectors(self, P) -> np.ndarray:
        """Rows of (5 aero + 4 initial-state) values for free-parameter rows ``P``."""
        P = np.atleast_2d(np.asarray(P, dtype=float))
        F = np.tile(self._template, (P.shape[0], 1))
        F[:, self._index] = P
        return F

    def states0(self, F) -> np.ndarray:
        wx0, wz0 = self.wind.at(0.0)
        S0 = np.zeros((F.shape[0], 6))
        S0[:, 2] = wx0 + F[:, 7]
        S0[:, 3] = wz0 + F[:, 8]
        S0[:, 4] = F[:, 5]
        S0[:, 5] = F[:, 6]
        return S0

    # ------------------------------------------------------------------ model maps
    def simulate_states(self, P) -> np.ndarray:
        F = self.full_vectors(P)
        return self.sim.run(self.sim.pack(F[:, :5]), self.states0(F))

    def simulate_batch(self, P) -> np.ndarray:
        """Outputs (B, N, 3) for free-parameter rows ``P`` (B, n_free); NaN where invalid."""
        F = self.full_vectors(P)
        ca_zero = F[:, 0] - 0.5 * F[:, 1] * F[:, 2]
        out = np.full((F.shape[0], self.sim.n_out, 3), np.nan)
        ok = (ca_zero > 0) & (F[:, 2] > 0) & np.all(np.isfinite(F), axis=1)
        if np.any(ok):
            states = self.sim.run(self.sim.pack(F[ok, :5]), self.states0(F[ok]))
            ys = self.sim.outputs(states)
            out[ok] = np.stack([ys[k] for k in OUTPUTS], axis=-1)
        return out

    def simulate(self, p) -> np.ndarray:
        return self.simulate_batch(np.asarray(p)[None, :])[0]

    def bounds(self):
        lo = np.array([DEFAULT_BOUNDS[n][0] for n in self.free])
        hi = np.array([DEFAULT_BOUNDS[n][1] for n in self.free])
        return lo, hi

    def estimator(self, p0=None, **settings) -> OutputErrorEstimator:
        """The generic output-error estimator set up for this flight.

        The default difference step is 1e-4 relative (SIDPAC uses 1e-2): V_lat,air = |u - W_x|
        has a kink wherever the lateral air speed changes sign, twice per swing, and a
        1 % step moves those kinks far enough to corrupt the sensitivities along the
        strongly correlated (alpha_o, C_N_alpha, C_Nadot) valley. Measured on the cdt311
        stand-in (12 noise seeds): 1e-2 stalls the fit (most runs hit the iteration
        limit) and the colored 95 % intervals cover 50-60 %; 1e-4 converges in about
        5 iterations and covers 92-100 %. The fixed-step integrator makes the outputs
        smooth in the parameters, so the small step costs no accuracy.
        """
        p0 = self.p0 if p0 is None else np.asarray(p0, dtype=float)
        lo, hi = self.bounds()
        settings = {
            "rel_step": 1e-4,
            "abs_step": 1e-6,
            "step_tol": 0.05,
            "cost_rtol": 1e-6,
            **settings,
        }
        return OutputErrorEstimator(
            None,
            np.clip(p0, lo, hi),
            names=self.free,
            bounds=(lo, hi),
            model_batch=self.simulate_batch,
            initial_state=[n for n in self.free if n in INITIAL_STATE_NAMES],
            output_names=OUTPUTS,
            output_units=OUTPUT_UNITS,
            **settings,
        )

    def best_start(self, p0=None) -> np.ndarray:
        """The start vector with the better sign of u_air0 (V_lat,air is unsigned)."""
        p0 = self.p0 if p0 is None else np.asarray(p0, dtype=float)
        if "u_air0_fps" not in self.free:
            return p0
        i = self.free.index("u_air0_fps")
        flipped = p0.copy()
        flipped[i] = -flipped[i]
        Y = self.simulate_batch(np.vstack([p0, flipped]))
        sse = [np.nansum(((y - self.z) / self.z.std(axis=0)) ** 2) for y in Y]
        return p0 if sse[0] <= sse[1] else flipped


def _outputs_dict(y):
    return {k: y[:, i] for i, k in enumerate(OUTPUTS)}


def _fit_block(model: FlightModel, y):
    return fit_metrics(
        model.time_s,
        _outputs_dict(model.z),
        _outputs_dict(y),
        t_start=transient_end_s(model.time_s),
    )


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
        Per-channel rms, theta amplitude and frequency errors (the cli.md ``fit`` block).
    simulated : dict
        Model outputs on the flight's time grid at the estimate.
    flight : FlightData
    model : FlightModel
    """

    parameters: Parameters
    estimates: dict
    result: OutputErrorResult
    fit: dict
    simulated: dict
    flight: FlightData
    model: FlightModel = field(repr=False)

    @property
    def converged(self) -> bool:
        return bool(self.result.converged)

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
        lines.append(self.result.report())
        lines.append("")
        lines.append("Fit (after the transient):")
        th = self.fit["theta_rad"]
        lines.append(
            f"  theta rms {th['rms']:.4g} rad, amplitude error {th['amplitude_error_pct']:+.2f} %,"
            f" frequency error {th['frequency_error_pct']:+.2f} %"
        )
        for k in OUTPUTS[1:]:
            lines.append(f"  {k} rms {self.fit[k]['rms']:.4g}")
        return "\n".join(lines)

    def __repr__(self):
        body = ", ".join(f"{k}={v[0]:.4g}±{v[2]:.2g}" for k, v in self.estimates.items())
        return f"IdentificationResult({self.flight.name}: {body}; converged={self.converged})"

    def to_dict(self) -> dict:
        """The cli.md ``identify`` JSON: parameters, converged, iterations, cost, fit."""

        def num(x):
            return float(x) if math.isfinite(float(x)) else None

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
            "initial_state": dict(
                zip(INITIAL_STATE_NAMES, map(num, self.initial_state), strict=True)
            ),
            "table1": self.parameters.to_dict(),
        }

    def plot(self, fig=None, title=None):
        """Identified model vs flight data: theta, V_n3,air, V_lat,air (Figs. 4 and 9)."""
        return plot_overlay(self.flight, self.simulated, fig=fig, title=title)

    def plot_curves(self, database=None, fig=None):
        """Identified C_N, C_Nadot and C_A against alpha beside a database curve (Figs. 5-7)."""
        import matplotlib.pyplot as plt

        from ..aero import CubicAero, example_database

        database = example_database() if database is None else database
        ident = CubicAero.from_params(self.parameters)
        alpha = np.linspace(-0.8, 0.8, 401)
        fig = fig or plt.figure(figsize=(11, 3.4))
        axes = fig.subplots(1, 3)
        deg = np.degrees(alpha)
        for ax, key, label in zip(
            axes, ("CN", "CNadot", "CA"), ("C_N", "C_Nadot [1/(rad/s)]", "C_A"), strict=True
        ):
            ax.plot(deg, getattr(ident, key)(alpha), label="identified model")
            ax.plot(deg, getattr(database, key)(alpha), "--", label="database (illustrative)")
            ax.set_xlabel("alpha [deg]")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[0].legend()
        fig.tight_layout()
        return fig


def _json_fit(fit):
    return {
        ch: {k: (float(v) if math.isfinite(float(v)) else None) for k, v in block.items()}
        for ch, block in fit.items()
    }


def plot_overlay(flight: FlightData, simulated: dict, fig=None, title=None, label="model"):
    """theta, V_n3,air and V_lat,air of a flight with a model's outputs overlaid."""
    import matplotlib.pyplot as plt

    fig = fig or plt.figure(figsize=(9, 7))
    axes = fig.subplots(3, 1, sharex=True)
    t = flight.time_s
    labels = ("theta [deg]", "V_n3,air [ft/s]", "V_lat,air [ft/s]")
    for ax, key, ylabel in zip(axes, OUTPUTS, labels, strict=True):
        data, model = getattr(flight, key), simulated[key]
        if key == "theta_rad":
            data, model = np.degrees(data), np.degrees(model)
        ax.plot(t, data, color="0.45", lw=0.8, label="flight data")
        ax.plot(t, model, color="C3", lw=1.2, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    return fig


def _resolve_params(flight, params):
    if params is None:
        return flight.parameters()
    if isinstance(params, str):
        return flight.parameters(base=preset(params))
    return params


def identify(
    flight: FlightData,
    params: Parameters | str | None = None,
    *,
    estimate_initial_state: bool = True,
    free_aero=AERO_NAMES,
    max_step_s: float = 0.05,
    **settings,
) -> IdentificationResult:
    """Identify Theta = [CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot] from one flight.

    Parameters
    ----------
    flight : FlightData
        The pendulum portion of a flight (use ``flight.window`` to select it).
    params : Parameters or preset name, optional
        Table 1 values and start values; default the flight's sidecar over ``cdt311``.
    estimate_initial_state : bool
        Estimate (theta0, theta_dot0, u_air0, w_air0) with the parameters (default), or
        take them from the first samples.
    free_aero : sequence of str
        The aerodynamic parameters to estimate (default all five).
    **settings
        Passed to :class:`~pendctl.identify.OutputErrorEstimator`.

    Returns
    -------
    IdentificationResult
    """
    params = _resolve_params(flight, params)
    free = tuple(free_aero) + (INITIAL_STATE_NAMES if estimate_initial_state else ())
    model = FlightModel(flight, params, free=free, max_step_s=max_step_s)
    est = model.estimator(model.best_start(), **settings)
    result = est.fit(model.z, time_s=model.time_s)
    full = model.full_vectors(result.parameters)[0]
    identified = params.with_aero_vector(full[:5])
    estimates = {
        n: (float(p), float(s), float(sc))
        for n, p, s, sc in zip(
            result.names, result.parameters, result.stderr, result.stderr_colored, strict=True
        )
        if n in AERO_NAMES
    }
    y = result.y_fit
    return IdentificationResult(
        parameters=identified,
        estimates=estimates,
        result=result,
        fit=_fit_block(model, y),
        simulated=_outputs_dict(y),
        flight=flight,
        model=model,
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

    def to_dict(self) -> dict:
        return {"fit": _json_fit(self.fit), "flight": self.flight.name}

    def plot(self, fig=None, title=None):
        return plot_overlay(self.flight, self.simulated, fig=fig, title=title, label="prediction")

    def __repr__(self):
        th = self.fit["theta_rad"]
        return (
            f"PredictionResult({self.flight.name}: amplitude error "
            f"{th['amplitude_error_pct']:+.1f} %, "
            f"frequency error {th['frequency_error_pct']:+.1f} %)"
        )


def predict(
    flight: FlightData,
    estimates,
    *,
    estimate_initial_state: bool = True,
    max_step_s: float = 0.05,
) -> PredictionResult:
    """Predict ``flight`` with identified parameters (cross-flight check, Figs. 8-9).

    Parameters
    ----------
    flight : FlightData
    estimates : IdentificationResult, Parameters, or dict
        The parameters to predict with; a dict may be the ``identify`` JSON or
        ``{name: value}``.
    estimate_initial_state : bool
        Fit only the flight's own initial state (default, as effects.md scores holdouts),
        or take it from the first samples.
    """
    params = _parameters_from_estimates(flight, estimates)
    if estimate_initial_state:
        model = FlightModel(flight, params, free=INITIAL_STATE_NAMES, max_step_s=max_step_s)
        result = model.estimator(model.best_start()).fit(model.z, time_s=model.time_s)
        y, p_ic = result.y_fit, result.parameters
    else:
        model = FlightModel(flight, params, free=(), max_step_s=max_step_s)
        result, y, p_ic = None, model.simulate(np.empty(0)), model.fixed_initial_state
    return PredictionResult(
        parameters=params,
        fit=_fit_block(model, y),
        simulated=_outputs_dict(y),
        flight=flight,
        initial_state=np.asarray(p_ic, dtype=float),
        result=result,
    )


def _parameters_from_estimates(flight, estimates) -> Parameters:
    if isinstance(estimates, IdentificationResult):
        return estimates.parameters
    if isinstance(estimates, Parameters):
        return estimates
    if isinstance(estimates, dict):
        values = estimates.get("parameters", estimates)
        aero = {}
        for k in AERO_NAMES:
            if k not in values:
                raise ValueError(f"estimates: missing parameter {k}")
            v = values[k]
            aero[k] = float(v["estimate"] if isinstance(v, dict) else v)
        base = flight.parameters()
        if "table1" in estimates:
            base = Parameters.from_dict(estimates["table1"], name=base.name, base=base)
        return base.replace(**aero)
    raise TypeError("estimates: expected an IdentificationResult, Parameters or dict")
