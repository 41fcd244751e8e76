"""The parachute model of one flight, as the output-error estimator sees it (paper Sec. III).

:class:`FlightModel` turns one flight into the "parameters -> simulated outputs" map the
generic :class:`~pendctl.identification.OutputErrorEstimator` needs: the full planar model
driven by the flight's in-plane wind (and vertical wind when the file has it), sampled
on the flight's own time grid, with outputs theta, V_n3,air and V_lat,air
(:data:`OUTPUTS`, computed by :meth:`pendctl.simulation.Simulator.outputs`). The
parameter vector holds the free aerodynamic parameters of Eq. 7 and, by default, the
initial state (docs/effects.md: a self-excited oscillation fitted from a guessed phase is
dominated by phase error), :data:`INITIAL_STATE_NAMES`:

``theta0_rad, theta_dot0_rad_s``
    swing angle and rate at the first sample;
``u_air0_fps, w_air0_fps``
    horizontal (signed, along n1) and vertical CM velocity relative to the air.

Density is held at the flight's (or preset's) constant value, as in the baseline model.

V_lat,air = |u - W_x| is not differentiable where the lateral air speed changes sign, so
its sensitivities are taken on the signed velocity (:meth:`FlightModel.estimator`).
"""

from __future__ import annotations

import numpy as np

from ..flightdata import FlightData
from ..model.formulas import axial_coefficient_at_zero
from ..params import AERO_NAMES, DEFAULT_BOUNDS, Parameters, parameter_set_argument
from ..simulation import Simulator, Wind
from .output_error import OutputErrorEstimator, central_difference_sensitivities

__all__ = ["OUTPUTS", "OUTPUT_UNITS", "INITIAL_STATE_NAMES", "FlightModel"]

#: The measured output channels, in the column order of the estimator's outputs.
OUTPUTS = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")
OUTPUT_UNITS = ("rad", "ft/s", "ft/s")
#: The initial-state entries of the parameter vector (after the aerodynamic parameters).
INITIAL_STATE_NAMES = ("theta0_rad", "theta_dot0_rad_s", "u_air0_fps", "w_air0_fps")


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

    Attributes
    ----------
    model_name : str
        ``"planar"`` (``"spatial"`` for the 3-D model of
        :mod:`~pendctl.identification.spatial_flight_model`).
    output_names : tuple of str
        The fitted channels, the columns of :attr:`z` and of the simulated outputs.
    initial_state_names : tuple of str
        The initial-state entries of the parameter vector.
    """

    model_name = "planar"
    output_names = OUTPUTS
    output_units = OUTPUT_UNITS
    initial_state_names = INITIAL_STATE_NAMES
    #: Bounds of entries beyond :data:`~pendctl.params.DEFAULT_BOUNDS` (none here).
    extra_bounds: dict = {}

    @parameter_set_argument(optional=True)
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
        all_names = AERO_NAMES + self.initial_state_names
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
        self.z = np.column_stack([getattr(flight, k) for k in self.output_names])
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
        """Start values of the free entries (parameters' values, initial-state guess)."""
        return self._template[self._index].copy()

    def full_vectors(self, P) -> np.ndarray:
        """Rows of (5 aero + 4 initial-state) values for free-parameter rows ``P``."""
        P = np.atleast_2d(np.asarray(P, dtype=float))
        F = np.tile(self._template, (P.shape[0], 1))
        F[:, self._index] = P
        return F

    def states0(self, F) -> np.ndarray:
        """Simulator start states (B, 6) of full rows ``F``: air-relative values plus wind."""
        wx0, wz0 = self.wind.at(0.0)
        S0 = np.zeros((F.shape[0], 6))
        S0[:, 2] = wx0 + F[:, 7]
        S0[:, 3] = wz0 + F[:, 8]
        S0[:, 4] = F[:, 5]
        S0[:, 5] = F[:, 6]
        return S0

    # ------------------------------------------------------------------ model maps
    def simulate_states(self, P) -> np.ndarray:
        """Simulated states (B, N, 6) for free-parameter rows ``P``."""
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
        ca_zero = axial_coefficient_at_zero(F[:, 0], F[:, 1], F[:, 2])
        out = np.full((F.shape[0], self.sim.n_out, len(self.output_names)), np.nan)
        ok = (ca_zero > 0) & (F[:, 2] > 0) & np.all(np.isfinite(F), axis=1)
        if np.any(ok):
            # A diverging trial trajectory gives non-finite outputs, which the estimator
            # rejects; no warning for it.
            with np.errstate(invalid="ignore", over="ignore"):
                ys = self._channels(F[ok], signed_lateral)
            out[ok] = np.stack([ys[k] for k in self.output_names], axis=-1)
        return out

    def _channels(self, F, signed_lateral: bool) -> dict:
        """The simulated channels by name for valid full rows ``F``."""
        states = self.sim.run(self.sim.pack(F[:, :5]), self.states0(F))
        ys = self.sim.outputs(states)
        if signed_lateral:
            ys["v_lat_air_fps"] = states[..., 2] - self._wind_x_fps
        return ys

    def simulate(self, p) -> np.ndarray:
        """Outputs (N, 3) for one free-parameter vector ``p``."""
        return self.simulate_batch(np.asarray(p)[None, :])[0]

    def bounds(self):
        """(lower, upper) of the free entries, from :data:`~pendctl.params.DEFAULT_BOUNDS`."""
        table = {**DEFAULT_BOUNDS, **self.extra_bounds}
        lo = np.array([table[n][0] for n in self.free])
        hi = np.array([table[n][1] for n in self.free])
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
            initial_state=[n for n in self.free if n in self.initial_state_names],
            output_names=self.output_names,
            output_units=self.output_units,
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
        # A start whose trajectory diverges (non-finite outputs) is never the better one.
        sse = [np.sum(((y - self.z) / self.z.std(axis=0)) ** 2) for y in Y]
        sse = [s if np.isfinite(s) else np.inf for s in sse]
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
        lateral = self._flight_model.output_names.index("v_lat_air_fps")
        S[:, lateral, :] *= np.where(signed_nominal[:, lateral] < 0.0, -1.0, 1.0)[:, None]
        return S
