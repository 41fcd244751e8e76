"""The parachute family of the gap diagnosis: baseline model and the docs/effects.md library.

The baseline is the full planar model of :mod:`pendctl.models` (Table 1 fixed; the five
aerodynamic parameters shared by all records; each record's initial state estimated).
Each candidate of docs/effects.md adds a few parameters to it, all simulated by the one
augmented model of :mod:`pendctl.model.augmented` (library in
:mod:`.candidates`, prior knowledge in :mod:`.prior`):

========================  =====================================================  ===========
effect                    candidate form                                         parameters
========================  =====================================================  ===========
``vertical_wind``         cubic-spline W_z(t), knots every 7.5 s                  per record
``density_altitude``      rho = rho_ref exp(-h KH) along the recorded altitude    shared
``riser_elasticity``      linear riser-stretch mode driven by the axial force    shared
``capsule_drag``          linear damping of the capsule's air-relative velocity  shared
``sensor_bias``           constant offset of the measured theta                  per record
``sensor_delay``          theta channel delayed by tau (linear interpolation)    shared
``cn_shape``              quintic and septic terms added to the cubic of Eq. 6   shared
``damping_alpha``         C_Nadot (1 + c2 alpha^2)                               shared
``initial_conditions``    drag area S (1 - r exp(-t / tau)) at the record start   shared
``aero_lag``              first-order lag of a fraction of the static C_N        shared
``apparent_mass``         normal added mass of the canopy (fraction of m_C)      shared
``out_of_plane``          the dumbbell free in 3-D, projected onto the record    per record
========================  =====================================================  ===========

Every candidate but ``out_of_plane`` is simulated by the one augmented planar model of
:mod:`pendctl.model.augmented`; ``out_of_plane`` (``Candidate.model == "spatial"``) by
the 3-D model of :mod:`pendctl.model.spatial` through the same integrator, its
prediction the projection of the 3-D motion onto the recorded plane
(:func:`pendctl.model.outputs.projected_outputs`, docs/spatial.md).

An unmeasured vertical wind drives the dynamics but not the record: V_n3,air in a flight
file is the CM velocity less the *best-estimated* wind (none in the Down direction, the
paper's complaint), so the candidate's W_z enters the physics only, and its signature is
the slow structure it leaves in V_n3,air (docs/effects.md).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ...core.oscillation import oscillation_periods
from ...flightdata import FlightData
from ...flightdata.decimation import decimation_factor
from ...flightdata.timebase import common_clock
from ...identification.parachute import (
    DEFAULT_BOUNDS,
    INITIAL_STATE_NAMES,
    OUTPUTS,
    FlightModel,
)
from ...model import augmented as A
from ...model import planar as K
from ...model.formulas import (
    airspeed_from_pressure,
    axial_coefficient_at_zero,
    steady_descent_pressure,
)
from ...model.integrator import integrate_batch
from ...model.outputs import measured_outputs, projected_outputs
from ...model.spatial import run_spatial, spatial_aux, spatial_deriv
from ...models import pack_params
from ...params import AERO_NAMES, Parameters, parameter_set_argument
from ..family import FitProblem, ModelFamily
from ..sparse import suggest_terms
from .candidates import (
    EXTRA_PARAMETERS,
    KNOT_SPACING_S,
    OUT_OF_PLANE_GRID,
    OUT_OF_PLANE_STATE,
    PARACHUTE_CANDIDATES,
)

__all__ = ["ParachuteFamily"]


class _RecordSetup:
    """Everything fixed about one record: grid, winds, measured outputs, start state."""

    def __init__(self, flight: FlightData, params: Parameters, max_step_s: float):
        fm = FlightModel(flight, params, free=INITIAL_STATE_NAMES, max_step_s=max_step_s)
        self.flight = flight
        self.sim = fm.sim.with_model(A.AUGMENTED)
        self.z = fm.z
        self.ic0 = fm.best_start()
        self.time_s = flight.time_s - flight.time_s[0]
        _, _, self.wx, self.wz = fm.wind._kernel_tables()
        self.wind_time = fm.wind.time_s
        self.altitude0_ft = float(flight.altitude_ft[0]) if flight.altitude_ft is not None else 0.0
        duration = self.time_s[-1]
        self.knot_t = np.linspace(0.0, duration, max(2, int(round(duration / KNOT_SPACING_S)) + 1))


class ParachuteFamily(ModelFamily):
    """Baseline full planar model and the docs/effects.md candidates (see the module notes).

    Parameters
    ----------
    params : Parameters, optional
        Table 1 values and aerodynamic start values; default each flight's sidecar over
        ``cdt311`` (taken from the first training flight).
    max_step_s : float
        Integration step bound.
    """

    name = "parachute"
    output_names = OUTPUTS
    candidates = PARACHUTE_CANDIDATES
    #: Pairs ``"a+b"`` are fitted jointly (engine notes, "Pairs").
    combinations = True
    #: As :meth:`pendctl.identification.parachute.FlightModel.estimator` (small difference step:
    #: V_lat,air has kinks).
    #: Candidate screening needs the optimum to a tenth of a standard error, not better.
    estimator_settings = {
        "rel_step": 1e-4,
        "abs_step": 1e-6,
        "step_tol": 0.1,
        "cost_rtol": 1e-5,
        "max_iterations": 40,
    }

    @parameter_set_argument(optional=True)
    def __init__(self, params: Parameters | None = None, max_step_s: float = 0.05):
        self.params = params
        self.max_step_s = float(max_step_s)
        # Memo of the per-record setups (a pure function of the record).
        self._setups = {}

    # ------------------------------------------------------------------ records
    def prepare_records(self, train, holdout):
        """The records on one uniform step (a jittered clock resampled onto its median
        step, steps within 10 % onto the smallest:
        :func:`~pendctl.flightdata.timebase.common_clock`), then at the rate the model
        needs, as ``identify`` fits them (docs/flight-data.md, "High-rate records"):
        every record decimated by one common factor."""
        train, holdout = list(train), list(holdout)
        if not all(isinstance(f, FlightData) for f in train + holdout):
            return train, holdout, []  # check_records names what is wrong
        train, holdout, notes = common_clock(train, holdout)
        records = train + holdout
        if len({round(f.dt_s, 9) for f in records}) > 1:
            return train, holdout, notes
        factor = min(decimation_factor(f) for f in records)
        if factor == 1:
            return train, holdout, notes
        notes.append(
            f"records sampled every {records[0].dt_s:g} s decimated by {factor} onto "
            f"{records[0].dt_s * factor:g} s, the rate the model needs (anti-aliasing "
            "low-pass first)"
        )
        return [f.decimate(factor) for f in train], [f.decimate(factor) for f in holdout], notes

    def check_records(self, train, holdout):
        flights = list(train) + list(holdout)
        for f in flights:
            if (
                not isinstance(f, FlightData)
                or f.v_down_air_fps is None
                or f.wind_plane_fps is None
            ):
                raise ValueError(
                    f"{getattr(f, 'name', 'record')}: the parachute diagnosis needs flight "
                    "records with v_down_air_fps, v_lat_air_fps and a wind column"
                )
        dts = {round(f.dt_s, 9) for f in flights}
        if len(dts) > 1:
            names = ", ".join(f"{f.name} ({f.dt_s:g} s)" for f in flights)
            raise ValueError(f"flights have different sampling intervals: {names}; resample first")
        for f in holdout:
            est = oscillation_periods(f.time_s, f.theta_rad)
            if not est.n_periods >= 3.0:
                raise ValueError(
                    f"{f.name}: holdout holds {est.n_periods:.1f} oscillation periods; "
                    "at least 3 are needed to score it"
                )

    def require_columns(self, effects, records, explicit: bool):
        """Effects whose required columns are missing: error if asked for, else dropped."""
        dropped = []
        for e in effects:
            missing = [
                (f.name, col)
                for col in self.candidates[e].requires
                for f in records
                if getattr(f, col, None) is None
            ]
            if missing:
                if explicit:
                    name, col = missing[0]
                    raise ValueError(f"{name}: effect {e} needs column {col}, which is missing")
                dropped.append((e, missing[0][1]))
        return dropped

    def _setup(self, flight):
        key = id(flight)
        if key not in self._setups:
            params = self.params if self.params is not None else flight.parameters()
            self._setups[key] = (flight, _RecordSetup(flight, params, self.max_step_s))
        return self._setups[key][1]

    def oscillation(self, record):
        t = record.time_s - record.time_s[0]
        theta = record.theta_rad
        # A light smoothing before differencing keeps measurement noise out of the rate.
        k = max(1, int(round(0.5 / record.dt_s)))
        kernel = np.ones(2 * k + 1) / (2 * k + 1)
        smooth = np.convolve(np.pad(theta, k, mode="edge"), kernel, mode="valid")
        return t, theta, np.gradient(smooth, t)

    def combinable(self, a, b) -> bool:
        """Pairs of candidates of the augmented planar model only: the 3-D model of
        ``out_of_plane`` carries none of the planar candidates' terms."""
        return all(self.candidates[m].model == "" for m in (a, b))

    # ------------------------------------------------------------------ problems
    def problem(self, records, effect=None, fixed=None, *, context=None) -> FitProblem:
        """See :meth:`ModelFamily.problem`; every record is set up on its own, so
        ``context`` changes nothing here."""
        setups = [self._setup(f) for f in records]
        base = self.params if self.params is not None else records[0].parameters()
        # A pair "a+b" carries the extras of both members; the augmented kernel holds
        # every candidate term, each off at its "off" value, so the terms simply add.
        members = [self.candidates[m] for m in effect.split("+")] if effect else []
        shared_extra = [n for c in members for n in c.shared]
        per_extra = [n for c in members for n in c.per_record]
        names, p0, lo, hi, per_names, layout = _parameter_layout(
            setups, base, shared_extra, per_extra, fixed
        )
        n_shared = 0 if fixed is not None else len(AERO_NAMES) + len(shared_extra)

        def shared_values(p):
            if fixed is not None:
                return {k: fixed[k] for k in AERO_NAMES + tuple(shared_extra)}
            return dict(zip(names[:n_shared], p[:n_shared], strict=True))

        z = np.vstack([su.z for su in setups])
        slices, row = [], 0
        for su in setups:
            slices.append(slice(row, row + su.z.shape[0]))
            row += su.z.shape[0]
        spatial = any(c.model == "spatial" for c in members)
        batch = _SpatialBatchModel if spatial else _BatchModel
        model = batch(setups, layout, slices, z.shape[0], base, shared_extra, shared_values)

        def decode(p):
            return {k: float(v) for k, v in shared_values(np.asarray(p)).items()}

        return FitProblem(
            names=names,
            p0=p0,
            lower=lo,
            upper=hi,
            model_batch=model,
            z=z,
            slices=slices,
            per_record=per_names,
            decode=decode,
            output_names=OUTPUTS,
        )

    # ------------------------------------------------------------------ residual
    def candidate_start(self, effect, records, problem, result):
        """Start the bounce frequency at the V_n3,air residual's spectral peak, the
        vertical-wind knots at the smoothed V_n3,air residual (its signature) and each
        record's out-of-plane start at the best point of a grid."""
        if effect == "out_of_plane":
            return self._out_of_plane_start(records, problem, result)
        start = {}
        for i, sl in enumerate(problem.slices):
            v = result.residuals[sl, 1]
            su = self._setup(records[i])
            dt = records[i].dt_s
            if effect == "riser_elasticity" and i == 0:
                spec = np.abs(np.fft.rfft((v - v.mean()) * np.hanning(v.size)))
                f = np.fft.rfftfreq(v.size, dt)
                band = (f > 0.15) & (f < min(2.5, 0.45 / dt))
                if np.any(band):
                    f_peak = f[band][np.argmax(spec[band])]
                    start["bounce_omega_rad_s"] = float(2 * np.pi * f_peak)
            if effect == "vertical_wind":
                k = max(1, int(round(5.0 / dt)))
                smooth = np.convolve(
                    np.pad(v, k, mode="edge"), np.ones(2 * k + 1) / (2 * k + 1), "valid"
                )
                knots = np.interp(su.knot_t, su.time_s, smooth)
                for j, value in enumerate(knots):
                    start[f"wz_{j}_fps@{i}"] = float(value)
        return start

    def _out_of_plane_start(self, records, problem, result):
        """Per record the (phi0, phi_dot0) of :data:`OUT_OF_PLANE_GRID` whose 3-D flight,
        from the baseline's planar start and parameters, has the least normalised squared
        output error over the first four swing periods. The plane itself is the
        candidate's other start (``start_grid``): the engine grows both and keeps the
        better, so a planar record stays planar."""
        warm = dict(zip(problem.names, result.parameters, strict=True))
        shorts = []
        for f in records:
            period = oscillation_periods(f.time_s, f.theta_rad).period_s
            span = 4.0 * period if np.isfinite(period) else f.duration_s
            shorts.append(f.window(f.time_s[0], f.time_s[0] + min(span, f.duration_s),
                                   min_periods=1.0) if span < f.duration_s else f)  # fmt: skip
        cand = self.problem(shorts, "out_of_plane", fixed=problem.decode(result.parameters))
        P = np.tile([warm.get(n, p) for n, p in zip(cand.names, cand.p0, strict=True)],
                    (len(OUT_OF_PLANE_GRID), 1))  # fmt: skip
        index = {n: k for k, n in enumerate(cand.names)}
        for i in range(len(records)):
            P[:, index[f"phi0_rad@{i}"]] = [g[0] for g in OUT_OF_PLANE_GRID]
            P[:, index[f"phi_dot0_rad_s@{i}"]] = [g[1] for g in OUT_OF_PLANE_GRID]
        Y = cand.model_batch(P)
        start = {}
        for i, sl in enumerate(cand.slices):
            z = cand.z[sl]
            cost = np.nansum(((Y[:, sl] - z) / z.std(axis=0)) ** 2, axis=(1, 2))
            cost[~np.all(np.isfinite(Y[:, sl]), axis=(1, 2))] = np.inf
            phi, rate = OUT_OF_PLANE_GRID[int(np.argmin(cost))]
            start[f"phi0_rad@{i}"] = phi
            start[f"phi_dot0_rad_s@{i}"] = rate
        return start

    def extra_bands(self, record):
        """Amplitude bands of the swing (the first, middle and last thirds of the record)."""
        n = record.n_samples
        idx = np.arange(n)
        return {
            "first_third": idx < n // 3,
            "middle_third": (idx >= n // 3) & (idx < 2 * n // 3),
            "last_third": idx >= 2 * n // 3,
        }

    def localisation_extras(self, sides):
        """None: the generic localisation covers the parachute."""
        return {}

    def suggest_terms(self, records, result, localisation):
        """Sparse regression of the theta residual on candidate terms (STLSQ)."""
        f = records[0]
        t, theta, rate = self.oscillation(f)
        n = f.n_samples
        resid = result.residuals[:n, 0]
        return suggest_terms(t, resid, theta, rate)


def _parameter_layout(setups, base, shared_extra, per_extra, fixed):
    """Names, start values and bounds of a problem's free parameters, and per record the
    columns of its initial state and of its per-record extras."""
    names, p0, lo, hi, per_names = [], [], [], [], []
    if fixed is None:
        for n in AERO_NAMES:
            names.append(n)
            p0.append(getattr(base, n))
            lo.append(DEFAULT_BOUNDS[n][0])
            hi.append(DEFAULT_BOUNDS[n][1])
        for n in shared_extra:
            s0, a, b, _, _ = EXTRA_PARAMETERS[n]
            names.append(n)
            p0.append(s0)
            lo.append(a)
            hi.append(b)

    layout = []  # per record: (ic slice, extra dict name -> slice)
    for i, su in enumerate(setups):
        start = len(names)
        for n, v in zip(INITIAL_STATE_NAMES, su.ic0, strict=True):
            names.append(f"{n}@{i}")
            p0.append(v)
            lo.append(DEFAULT_BOUNDS[n][0])
            hi.append(DEFAULT_BOUNDS[n][1])
        ic = slice(start, len(names))
        extras = {}
        for n in per_extra:
            a = len(names)
            if n == "wz_knots":
                for j in range(su.knot_t.size):
                    names.append(f"wz_{j}_fps@{i}")
                    p0.append(0.0)
                    lo.append(-30.0)
                    hi.append(30.0)
            elif n == "theta_bias_rad":
                names.append(f"theta_bias_rad@{i}")
                p0.append(0.0)
                lo.append(-0.2)
                hi.append(0.2)
            elif n == "out_of_plane_state":
                for key, (a_lo, a_hi) in OUT_OF_PLANE_STATE.items():
                    names.append(f"{key}@{i}")
                    p0.append(0.0)
                    lo.append(a_lo)
                    hi.append(a_hi)
            extras[n] = slice(a, len(names))
        layout.append((ic, extras))
        per_names.extend(names[start:])
    return (
        tuple(names),
        np.array(p0, dtype=float),
        np.array(lo, dtype=float),
        np.array(hi, dtype=float),
        per_names,
        layout,
    )


class _BatchModel:
    """``P (B, n_p) -> Y (B, N_total, 3)`` of a parachute problem: every record simulated
    by the augmented kernel, rows of inadmissible aerodynamics left NaN."""

    def __init__(self, setups, layout, slices, n_rows, base, shared_extra, shared_values):
        self.setups = setups
        self.layout = layout
        self.slices = slices
        self.n_rows = n_rows
        self.base = base
        self.shared_extra = shared_extra
        self.shared_values = shared_values

    def __call__(self, P):
        P = np.atleast_2d(P)
        B = P.shape[0]
        Y = np.full((B, self.n_rows, 3), np.nan)
        rows = [self.shared_values(P[b]) for b in range(B)]
        for i, su in enumerate(self.setups):
            ic_sl, extras = self.layout[i]
            Q, ok = self._kernel_parameters(su, rows, B)
            if np.any(ok):
                # A diverging trial trajectory gives non-finite outputs, which the
                # estimator rejects; no warning for it.
                with np.errstate(invalid="ignore", over="ignore"):
                    Y[ok, self.slices[i]] = self._record_outputs(su, P, rows, ic_sl, extras, Q, ok)
        return Y

    def _record_outputs(self, su, P, rows, ic_sl, extras, Q, ok):
        """One record's channels for the admissible rows ``ok`` of the batch."""
        S0, Wx, Wz = self._initial_states_and_winds(su, P, ic_sl, extras, P.shape[0])
        return self._outputs(su, P, rows, extras, Q, ok, S0, Wx, Wz)

    def _kernel_parameters(self, su, rows, B):
        """Kernel parameter rows of the batch and which rows are admissible."""
        base = self.base
        Q = np.tile(_base_vector(base, su.altitude0_ft), (B, 1))
        ok = np.ones(B, dtype=bool)
        for b, sv in enumerate(rows):
            aero = np.array([sv[n] for n in AERO_NAMES])
            ca_zero = axial_coefficient_at_zero(*aero[:3])
            if not (ca_zero > 0 and aero[2] > 0 and np.all(np.isfinite(aero))):
                ok[b] = False
                continue
            Q[b, K.P_CA0 : K.P_CNAD + 1] = aero
            q_ss = steady_descent_pressure(base.weight_lbf, base.n_chutes, base.S_ref_ft2, ca_zero)
            Q[b, K.P_VSS] = airspeed_from_pressure(q_ss, base.rho_slug_ft3)
            for n in self.shared_extra:
                slot, scale = EXTRA_PARAMETERS[n][3], EXTRA_PARAMETERS[n][4]
                if slot is not None:
                    Q[b, slot] = sv[n] * scale
        return Q, ok

    @staticmethod
    def _initial_states_and_winds(su, P, ic_sl, extras, B):
        """Augmented initial states and the wind tables, with a vertical wind's spline."""
        ic = P[:, ic_sl]
        S0 = np.zeros((B, A.N_AUG))
        wx0 = su.wx[0]
        wz_file0 = su.wz[0]
        S0[:, 2] = wx0 + ic[:, 2]
        S0[:, 3] = wz_file0 + ic[:, 3]
        S0[:, 4] = ic[:, 0]
        S0[:, 5] = ic[:, 1]
        Wx = np.tile(su.wx, (B, 1))
        Wz = np.tile(su.wz, (B, 1))
        if "wz_knots" in extras:
            knots = P[:, extras["wz_knots"]]
            # A cubic spline through the knots: a piecewise-linear wind with knots
            # every 7.5 s misses a 20-s gust by a third of its amplitude.
            at = np.clip(su.wind_time, su.knot_t[0], su.knot_t[-1])
            Wz = Wz + CubicSpline(su.knot_t, knots.T, axis=0)(at).T
            S0[:, 3] += knots[:, 0]
        return S0, Wx, Wz

    def _outputs(self, su, P, rows, extras, Q, ok, S0, Wx, Wz):
        """theta, V_n3,air and V_lat,air of the admissible rows (the record's samples)."""
        states = su.sim.run(Q[ok], S0[ok], wind_x=Wx[ok], wind_z=Wz[ok])
        t = su.sim.time_s
        wx_t, wz_t = su.sim.wind.at(t)
        theta = states[:, :, 4]
        if "theta_delay_s" in self.shared_extra:
            delays = np.array([rows[b]["theta_delay_s"] for b in np.nonzero(ok)[0]])
            theta = np.array([np.interp(t - d, t, th) for d, th in zip(delays, theta, strict=True)])
        if "theta_bias_rad" in extras:
            theta = theta + P[ok][:, extras["theta_bias_rad"]]
        return np.stack(measured_outputs(states[:, :, 2], states[:, :, 3], theta, wx_t, wz_t), -1)


class _SpatialBatchModel(_BatchModel):
    """``P (B, n_p) -> Y (B, N_total, 3)`` of the out-of-plane candidate: every record
    flown by the 3-D model (:mod:`pendctl.model.spatial`) on the record's grid and winds
    (its in-plane wind along n1, no wind across the plane: the record does not hold it;
    in a uniform cross wind the air-relative motion is the same) from the planar initial
    state and the record's out-of-plane start, and projected onto the recorded plane."""

    def _record_outputs(self, su, P, rows, ic_sl, extras, Q, ok):
        ic, oop = P[ok][:, ic_sl], P[ok][:, extras["out_of_plane_state"]]
        n = ic.shape[0]
        S0 = np.zeros((n, 10))
        S0[:, 3] = su.wx[0] + ic[:, 2]
        S0[:, 4] = oop[:, 2]
        S0[:, 5] = su.wz[0] + ic[:, 3]
        S0[:, 6], S0[:, 8] = ic[:, 0], ic[:, 1]
        S0[:, 7], S0[:, 9] = oop[:, 0], oop[:, 1]
        U = np.zeros((n, 3, su.wx.size))
        U[:, 0], U[:, 2] = su.wx, su.wz
        sim = su.sim
        # The planar aux (wind grid, density and aerodynamic tables), no wind profile.
        aux = (*sim.aux, *spatial_aux()[len(sim.aux) :])
        states = integrate_batch(
            spatial_deriv, S0, Q[ok][:, : K.N_P], U, aux, sim.h, sim.nsteps, sim.every,
            runner=run_spatial,
        )  # fmt: skip
        wx_t, wz_t = sim.wind.at(sim.time_s)
        return np.stack(
            projected_outputs(
                states[..., 3], states[..., 4], states[..., 5], states[..., 6],
                states[..., 7], wx_t, 0.0, wz_t,
            ),
            -1,
        )  # fmt: skip


def _base_vector(params: Parameters, altitude0_ft: float) -> np.ndarray:
    Q = np.zeros(A.N_Q)
    Q[: K.N_P] = pack_params(params, altitude0_ft=altitude0_ft)
    return Q
