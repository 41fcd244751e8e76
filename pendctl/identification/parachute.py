"""Output-error identification of the parachute model from flight data (paper Sec. III).

:class:`FlightModel` turns one flight into the "parameters -> simulated outputs" map the
generic :class:`~pendctl.identification.OutputErrorEstimator` needs: the full planar model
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

Two properties of this problem shape the fit. The cost is multimodal along the
parameters that set the swing's amplitude and frequency (a simulated swing that drifts
a period against the data fits as badly as one far off), so :func:`identify` fits a
growing horizon, two periods first and doubling up to the whole record
(:func:`horizon_ends_s`). And V_lat,air = |u - W_x| is not differentiable where the
lateral air speed changes sign, so its sensitivities are taken on the signed velocity
(:meth:`FlightModel.estimator`).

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

from ..core.jsonsafe import to_json
from ..core.oscillation import oscillation_periods
from ..flightdata import FlightData
from ..params import AERO_NAMES, DEFAULT_BOUNDS, Parameters, preset
from ..simulation import Simulator, Wind
from .metrics import fit_metrics
from .output_error import (
    OutputErrorEstimator,
    OutputErrorResult,
    central_difference_sensitivities,
)

__all__ = [
    "OUTPUTS",
    "INITIAL_STATE_NAMES",
    "DEFAULT_BOUNDS",
    "FlightModel",
    "IdentificationResult",
    "PredictionResult",
    "identify",
    "predict",
    "prediction_parameters",
    "horizon_ends_s",
    "transient_end_s",
]

OUTPUTS = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")
OUTPUT_UNITS = ("rad", "ft/s", "ft/s")
INITIAL_STATE_NAMES = ("theta0_rad", "theta_dot0_rad_s", "u_air0_fps", "w_air0_fps")
# DEFAULT_BOUNDS lives in pendctl.params beside the parameters; it stays importable here.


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
        Longest integration step (see :mod:`pendctl.simulation`).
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
            self.params, "full", duration_s=float(t[-1]), dt_s=flight.dt_s, wind=self.wind,
            max_step_s=max_step_s,
        )  # fmt: skip
        if self.sim.n_out != flight.n_samples:
            raise ValueError(
                f"{flight.name or 'flight'}: time_s is not a uniform grid "
                f"({flight.n_samples} samples, {self.sim.n_out} expected)"
            )
        self.time_s = flight.time_s
        self._wind_x_fps = self.wind.at(self.sim.time_s)[0]
        self.z = np.column_stack([getattr(flight, k) for k in OUTPUTS])
        self.fixed_initial_state = (
            self.initial_state_guess()
            if initial_state is None
            else np.asarray(initial_state, dtype=float)
        )
        full = np.concatenate([self.params.aero_vector(), self.fixed_initial_state])
        self._template = full
        self._index = np.array([all_names.index(n) for n in self.free], dtype=int)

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

    def simulate_batch(self, P, signed_lateral: bool = False) -> np.ndarray:
        """Outputs (B, N, 3) for free-parameter rows ``P`` (B, n_free); NaN where invalid.

        Parameters
        ----------
        P : array_like (B, n_free)
        signed_lateral : bool
            Return the signed in-plane air-relative velocity u - W_x in the third
            channel instead of its magnitude V_lat,air (smooth in the parameters; used
            for the sensitivities, see :meth:`estimator`).
        """
        F = self.full_vectors(P)
        ca_zero = F[:, 0] - 0.5 * F[:, 1] * F[:, 2]
        out = np.full((F.shape[0], self.sim.n_out, 3), np.nan)
        ok = (ca_zero > 0) & (F[:, 2] > 0) & np.all(np.isfinite(F), axis=1)
        if np.any(ok):
            # A diverging trial trajectory gives non-finite outputs, which the estimator
            # rejects; no warning for it.
            with np.errstate(invalid="ignore", over="ignore"):
                states = self.sim.run(self.sim.pack(F[ok, :5]), self.states0(F[ok]))
                ys = self.sim.outputs(states)
            if signed_lateral:
                ys["v_lat_air_fps"] = states[..., 2] - self._wind_x_fps
            out[ok] = np.stack([ys[k] for k in OUTPUTS], axis=-1)
        return out

    def simulate(self, p) -> np.ndarray:
        return self.simulate_batch(np.asarray(p)[None, :])[0]

    def bounds(self):
        lo = np.array([DEFAULT_BOUNDS[n][0] for n in self.free])
        hi = np.array([DEFAULT_BOUNDS[n][1] for n in self.free])
        return lo, hi

    def estimator(self, p0=None, **settings) -> OutputErrorEstimator:
        """The output-error estimator set up for this flight.

        V_lat,air = |u - W_x| has a kink wherever the lateral air speed changes sign,
        twice per swing, and two measures keep it out of the sensitivities:

        * the difference step is 1e-4 relative (SIDPAC uses 1e-2): a 1 % step moves the
          kinks far enough to corrupt the sensitivities along the strongly correlated
          (alpha_o, C_N_alpha, C_Nadot) valley; measured on the cdt311 stand-in (12 noise
          seeds), 1e-2 stalls most fits at the iteration limit with colored 95 %
          intervals covering 50-60 %. The fixed-step integrator makes the outputs smooth
          in the parameters, so the small step costs no accuracy;
        * even a 1e-4 step moves u - W_x by up to 0.016 ft/s (C_A0) or 0.01 ft/s
          (C_Nadot) and so straddles its zero at a sample or two per flight; the
          central difference of |.| there is near zero instead of +/- the slope, and
          the error in the gradient (a few tenths of a standard error in the Newton
          step) left 2 of 12 fits stalled near the optimum ("step control failed",
          iteration limit). The lateral channel is therefore differentiated on its
          signed form, d|x|/dp = sign(x) dx/dp with the sign of the nominal run
          (:class:`_KinkedLateralEstimator`); those fits then converge in 4-6
          iterations.

        The remaining non-smoothness is in the cost itself: where the optimum falls on a
        zero of u - W_x at a sample whose measurement is negative (noise on a near-zero
        magnitude), the cost has a V-shaped kink there and the undamped Newton step
        alternates between its two sides without shrinking, at about 0.1 standard
        errors. The stand-ins start drifting with the wind (V_lat,air = 0 at the first
        sample), which makes this happen for u_air0 in about one flight in 50. The step
        tolerance is therefore 0.2 standard errors; the cost test (1e-6 relative, about
        a 0.1 standard-error step for this cost) stays as strict as before.
        """
        p0 = self.p0 if p0 is None else np.asarray(p0, dtype=float)
        lo, hi = self.bounds()
        settings = {
            "rel_step": 1e-4,
            "abs_step": 1e-6,
            "step_tol": 0.2,
            "cost_rtol": 1e-6,
            **settings,
        }
        return _KinkedLateralEstimator(
            self,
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


class _KinkedLateralEstimator(OutputErrorEstimator):
    """Output-error estimator whose V_lat,air sensitivities skip the kink of |u - W_x|.

    The central differences run on the signed lateral air velocity x = u - W_x (smooth
    in the parameters) and the lateral sensitivities take the sign of x on the
    nominal run: d|x|/dp = sign(x) dx/dp, the derivative of the branch the nominal
    trajectory is on. The cost and the trial steps use the true outputs |x|.
    """

    def __init__(self, model: FlightModel, p0, **settings):
        super().__init__(None, p0, **settings)
        self._flight_model = model

    def _signed_batch(self, P):
        self._n_evals += np.atleast_2d(P).shape[0]
        return self._flight_model.simulate_batch(P, signed_lateral=True)

    def _sensitivities(self, p, y):
        signed_nominal = self._signed_batch(p[None, :])[0]
        S = central_difference_sensitivities(
            self._signed_batch,
            p,
            rel_step=self.rel_step,
            abs_step=self.abs_step,
            lower=self.lower,
            upper=self.upper,
            y_nominal=signed_nominal,
        )
        lateral = OUTPUTS.index("v_lat_air_fps")
        S[:, lateral, :] *= np.where(signed_nominal[:, lateral] < 0.0, -1.0, 1.0)[:, None]
        return S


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
        The model of the whole record at the estimate's settings.
    stages : list of dict
        The growing-horizon stages (``t_end_s``, ``iterations``, ``model_evaluations``,
        ``converged``, ``message``), the last one on the whole record.
    """

    parameters: Parameters
    estimates: dict
    result: OutputErrorResult
    fit: dict
    simulated: dict
    flight: FlightData
    model: FlightModel = field(repr=False)
    stages: list = field(default_factory=list)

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
                zip(INITIAL_STATE_NAMES, map(num, self.initial_state), strict=True)
            ),
            "stages": self.stages,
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
    """The ``fit`` block of the JSON: every metric a float, undefined ones None."""
    return to_json(
        {ch: {k: float(v) for k, v in block.items()} for ch, block in fit.items()},
        nonfinite="null",
    )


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


#: Iteration cap of the growing-horizon stages before the last (they only need to bring
#: the estimate close enough that the next, longer horizon stays in phase).
STAGE_MAX_ITERATIONS = 20


def horizon_ends_s(flight: FlightData, horizon_periods: float | None) -> list[float]:
    """End times of the growing-horizon stages: ``horizon_periods`` swing periods, doubled.

    The last entry is the end of the record. Without a detectable period, or with
    ``horizon_periods`` None, it is the only entry.

    Examples
    --------
    >>> from pendctl.synthetic import synthetic_flight
    >>> [round(t) for t in horizon_ends_s(synthetic_flight("cdt311"), 2.0)]
    [28, 55, 111, 221, 300]
    """
    t_first, t_last = float(flight.time_s[0]), float(flight.time_s[-1])
    if horizon_periods is None:
        return [t_last]
    if not (math.isfinite(horizon_periods) and horizon_periods > 0):
        raise ValueError(f"horizon_periods: expected a positive number, got {horizon_periods!r}")
    period_s = oscillation_periods(flight.time_s, flight.theta_rad).period_s
    if not math.isfinite(period_s):
        return [t_last]
    ends, span = [], horizon_periods * period_s
    while t_first + span < t_last:
        ends.append(t_first + span)
        span *= 2.0
    return [*ends, t_last]


def _fit_growing_horizon(
    flight, params, free, horizon_periods, max_step_s, settings, progress=None
):
    """Output-error fits on growing leading windows of ``flight``; the last on all of it.

    Free-run output error of a self-excited oscillation is multimodal in the
    parameters that set the swing amplitude and frequency: over a 300-s record (22
    periods) a start some percent off drifts the simulated swing against the data
    by a good part of a period, and Gauss-Newton settles in a phase-slipped optimum.
    Measured on the cdt311 stand-in from a start 10-20 % off the truth (CA0 +10 %,
    CA_alpha -20 %, alpha_o -10 %, CN_alpha +15 %, CN_alphadot -15 %), fitting the
    whole record at once: 14 of 50 noise seeds do not converge and most of the rest
    converge far from the truth (8-24 % coverage of the colored 95 % intervals).
    Over the first two periods the drift is too small to slip; each doubling of the
    horizon then starts within a fraction of a period. With the growing horizon all
    50 fits reach the estimate of a start at the truth, and so do all fits from
    four starts up to 30 % off (16 seeds each) and from alpha_o 67 % low (8 seeds).
    The initial-state entries refer to the first sample in every stage.

    Returns the model and the :class:`OutputErrorResult` of the last stage, and the
    list of stages.
    """
    ends = horizon_ends_s(flight, horizon_periods)
    p, stages = None, []
    for k, t_end in enumerate(ends):
        last = k == len(ends) - 1
        piece = flight if last else flight.window(None, t_end, min_periods=0)
        model = FlightModel(piece, params, free=free, max_step_s=max_step_s)
        stage_settings = dict(settings)
        if not last:
            stage_settings["max_iterations"] = min(
                STAGE_MAX_ITERATIONS, settings.get("max_iterations", STAGE_MAX_ITERATIONS)
            )
        if p is None:
            start = model.best_start()
            if not np.all(np.isfinite(model.simulate(start))):
                raise ValueError(
                    f"params: the model diverges on {flight.name or 'the flight'} from the "
                    "start values "
                    + ", ".join(f"{n}={getattr(params, n):.4g}" for n in AERO_NAMES)
                    + "; choose start values closer to the flight"
                )
        else:
            start = p
        result = model.estimator(start, **stage_settings).fit(model.z, time_s=model.time_s)
        p = result.parameters
        params = params.with_aero_vector(model.full_vectors(p)[0, :5])
        stages.append(
            {
                "t_end_s": float(model.time_s[-1]),
                "iterations": int(result.iterations),
                "model_evaluations": int(result.n_model_evaluations),
                "converged": bool(result.converged),
                "message": result.message,
            }
        )
        if progress is not None:
            progress(
                f"stage {k + 1}/{len(ends)}: {model.time_s[0]:g}-{model.time_s[-1]:g} s, "
                f"{result.iterations} iterations" + ("" if result.converged else " (not converged)")
            )
    return model, result, stages


def identify(
    flight: FlightData,
    params: Parameters | str | None = None,
    *,
    estimate_initial_state: bool = True,
    free_aero=AERO_NAMES,
    horizon_periods: float | None = 2.0,
    max_step_s: float = 0.05,
    progress=None,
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
    horizon_periods : float or None
        Fit a growing horizon: first the leading ``horizon_periods`` swing periods,
        then twice that, and so on up to the whole record, each stage starting from
        the previous estimate (:func:`_fit_growing_horizon`). None fits the whole
        record at once, which needs start values close enough to keep the simulated
        swing in phase with the data over the entire record.
    max_step_s : float
        Longest integration step, s.
    progress : callable, optional
        Called with a one-line message after each stage.
    **settings
        Passed to :class:`~pendctl.identification.OutputErrorEstimator` (for the last
        stage; earlier stages are capped at :data:`STAGE_MAX_ITERATIONS` iterations).

    Returns
    -------
    IdentificationResult
        ``converged``, ``iterations`` and the uncertainties are those of the fit to the
        whole record; ``stages`` lists every stage.

    Examples
    --------
    >>> from pendctl.params import preset
    >>> from pendctl.synthetic import synthetic_flight
    >>> flight = synthetic_flight("cdt311", duration_s=150.0)
    >>> start = preset("cdt311").replace(CN_alpha=0.46, alpha_o=0.27)  # truth 0.40, 0.30
    >>> est = identify(flight, start)
    >>> est.converged, [round(s["t_end_s"]) for s in est.stages]
    (True, [28, 55, 111, 150])
    >>> abs(est.estimates["CN_alpha"][0] - 0.40) < 3 * est.estimates["CN_alpha"][2]
    True
    """
    params = _resolve_params(flight, params)
    free = tuple(free_aero) + (INITIAL_STATE_NAMES if estimate_initial_state else ())
    model, result, stages = _fit_growing_horizon(
        flight, params, free, horizon_periods, max_step_s, settings, progress
    )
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
        stages=stages,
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
        """The cli.md ``predict`` JSON: the ``fit`` block, plus the fitted initial state."""
        out = {
            "fit": _json_fit(self.fit),
            "flight": self.flight.name,
            "initial_state": to_json(
                dict(zip(INITIAL_STATE_NAMES, map(float, self.initial_state), strict=True)),
                nonfinite="null",
            ),
            "parameters": {k: float(getattr(self.parameters, k)) for k in AERO_NAMES},
        }
        if self.result is not None:
            out["initial_state_converged"] = bool(self.result.converged)
            out["message"] = self.result.message
        return out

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
    horizon_periods: float | None = 2.0,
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
    horizon_periods : float or None
        Growing-horizon fit of the initial state, as in :func:`identify`.
    max_step_s : float
        Longest integration step, s.

    Returns
    -------
    PredictionResult
        Its ``fit`` is the cli.md ``fit`` block for this flight.
    """
    params = prediction_parameters(flight, estimates)
    if estimate_initial_state:
        model, result, _ = _fit_growing_horizon(
            flight, params, INITIAL_STATE_NAMES, horizon_periods, max_step_s, {}
        )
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


def prediction_parameters(flight: FlightData, estimates) -> Parameters:
    """The parameter set :func:`predict` uses for ``flight``.

    The aerodynamic parameters come from ``estimates``; Table 1 from the flight's
    sidecar over the training flight's Table 1 (``table1`` of the JSON), so a holdout
    with its own weights or density keeps them. A :class:`Parameters` is used as given.

    Parameters
    ----------
    flight : FlightData
    estimates : IdentificationResult, Parameters or dict
        A dict is the ``identify`` JSON (``{"parameters": {name: {"estimate": ...}}}``)
        or a plain ``{name: value}``.

    Raises
    ------
    ValueError
        One line naming the missing or invalid key.

    Examples
    --------
    >>> from pendctl.synthetic import synthetic_flight
    >>> est = {"parameters": {"CA0": {"estimate": 0.8}, "CA_alpha": {"estimate": -0.2}}}
    >>> prediction_parameters(synthetic_flight("cdt312"), est)
    Traceback (most recent call last):
    ...
    ValueError: estimates: missing parameter alpha_o (key 'parameters.alpha_o')
    """
    if isinstance(estimates, Parameters):
        return estimates
    if isinstance(estimates, IdentificationResult):
        base = estimates.parameters
        aero = {k: float(getattr(base, k)) for k in AERO_NAMES}
    elif isinstance(estimates, dict):
        values = estimates.get("parameters", estimates)
        prefix = "parameters." if "parameters" in estimates else ""
        if not isinstance(values, dict):
            raise ValueError("estimates: key 'parameters' must map names to estimates")
        aero = {}
        for k in AERO_NAMES:
            if k not in values:
                raise ValueError(f"estimates: missing parameter {k} (key '{prefix}{k}')")
            v = values[k]
            if isinstance(v, dict):
                if "estimate" not in v:
                    raise ValueError(f"estimates: missing key '{prefix}{k}.estimate'")
                v = v["estimate"]
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(
                    f"estimates: parameter {k} (key '{prefix}{k}'): expected a finite number, "
                    f"got {v!r}"
                )
            aero[k] = float(v)
        table1 = estimates.get("table1")
        if table1 is not None and not isinstance(table1, dict):
            raise ValueError("estimates: key 'table1' must map names to values")
        base = preset("cdt311")
        if table1:
            base = Parameters.from_dict(
                {k: v for k, v in table1.items() if k not in AERO_NAMES}, name=base.name
            )
    else:
        raise TypeError("estimates: expected an IdentificationResult, Parameters or dict")
    return flight.parameters(base=base).replace(**aero)
