"""The laboratory-pendulum family of the gap diagnosis: a rigid pendulum in free decay.

Baseline
--------
The rigid pendulum with linear viscous damping,

    theta_ddot = -omega0^2 sin(theta) - c theta_dot,

``theta`` measured from hanging down. Shared by all records: ``omega0_rad_s`` and
``c_per_s``. Each record is an independent free swing with its own initial state
``(theta0_rad@i, theta_dot0_rad_s@i)`` at its first sample, estimated with the shared
parameters (free-run output error is otherwise dominated by phase error). Outputs:
``theta_rad``, and ``theta_dot_rad_s`` as well when every record (training and holdout)
has that column; otherwise ``theta_rad`` alone (``outputs=`` forces either).

Candidates
----------
Each adds terms to the baseline, simulated by the one compiled kernel of
:mod:`pendctl.model.pendulum` (:mod:`.dynamics`; library in
:mod:`.candidates`); every extra parameter is shared by all
records and carried to the holdout:

====================  =====================================================  ==============
effect                candidate form                                         parameter
====================  =====================================================  ==============
``coulomb_friction``  ``- mu tanh(theta_dot / eps)`` (dry friction)           ``mu_rad_s2``
``quadratic_drag``    ``- q theta_dot |theta_dot|`` (air drag)               ``q_per_rad``
``sensor_bias``       measured theta = theta + b (equilibrium offset)         ``theta_bias_rad``
``sensor_delay``      measured theta(t) = theta(t - tau), rate undelayed      ``theta_delay_s``
``cubic_stiffness``   restoring term omega0^2 sin(theta) + k3 theta^3         ``k3_per_rad2_s2``
====================  =====================================================  ==============

``mu`` and ``q`` are bounded below by zero (a friction or drag that feeds energy in is
not physical), and so is ``c``; ``k3``, ``b`` and ``tau`` take either sign. The family
accepts pairs ``"a+b"`` (``combinations = True``): when no single effect is supported the
engine tries them (a constant plus a quadratic loss, each alone absorbed by a compromise
viscous ``c``, is the MultiArm case).

Choices that matter:

- **Coulomb smoothing.** ``sign(theta_dot)`` is replaced by ``tanh(theta_dot / eps)``
  with ``eps`` 5 % of the smallest swing-rate amplitude in the records
  (``0.05 omega0 A_min``). Near a reversal the smoothed torque does less work; per
  swing that removes a fraction ``(pi^2 / 24) (eps / (omega0 A))^2 <= 0.1 %`` of the
  Coulomb loss. The integration step resolves the smoothed reversal (below).
- **Sensor bias is shared**, one offset for all records: a calibration offset belongs
  to the sensor, so it must transfer to the holdout, which then tests it (a per-record
  offset would let every holdout piece absorb its own mean residual). A slow drift of the
  centre is then left in the residual: on the MultiArm record it is 1.2e-3 rad over
  55 s, a tenth of the damping-law residual there.
- **Sensor delay needs the rate channel.** The system is autonomous, so a delayed theta
  from one initial state is the undelayed theta from a shifted initial state: with theta
  as the only output a delay is exactly absorbed by the free initial state. It is
  identifiable only against the undelayed ``theta_dot_rad_s`` channel, which the
  candidate requires. The delayed theta is cubic-Hermite interpolated between simulated
  samples (using the simulated rate), error ``dt^4 omega0^4 A / 384`` (2e-7 rad at
  100 Hz); the simulation runs a few samples before and after the record to cover it.

Integration: fixed-step Dormand-Prince (5th order) with a whole number of steps per
sample interval, chosen so that ``omega0 h <= 0.08`` and, for models with Coulomb
friction, ``h`` is at most three times the duration of the smoothed reversal at the
largest amplitude, ``eps / (omega0^2 A_max)``. Measured against DOP853 at rtol 1e-12
over 9 s at 100 Hz and omega0 = 8 rad/s, that keeps theta within 4e-7 rad (viscous,
amplitude 1.6 rad, one step per sample) and 7e-7 rad (mu = 0.15 rad/s^2, four steps per
sample), against a measurement noise of 3e-5 rad. The step count is fixed per model, so
the outputs stay smooth in the parameters.

Localisation extras
-------------------
``extra_bands`` bins each record by the local swing amplitude (interpolated between
turning points) into :data:`AMPLITUDE_BANDS_RAD`. ``localisation["decay_envelope"]`` is
the :func:`~.decay.decay_envelope` of all records (consecutive pieces joined), compared with the
re-identified baseline: loss per cycle and log-decrement by amplitude band, the exponent
``p`` of ``loss = a A^p`` with its standard error per piece and per amplitude regime, and
the decay law it indicates, judged against the exponents that pure viscous, Coulomb and
quadratic damping show over the same amplitudes on the nonlinear pendulum.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from ...core.oscillation import dominant_frequency_fft, oscillation_periods
from ...flightdata import FlightData
from ...flightdata.timebase import common_clock
from ...model import pendulum as PK
from ..evidence import gap
from ..family import FitProblem, ModelFamily
from ..sparse import suggest_terms
from .candidates import _EXTRA, _SHARED_BASE, AMPLITUDE_BANDS_RAD, PENDULUM_CANDIDATES, RATE
from .decay import _cycles, decay_envelope
from .dynamics import _hermite_delay, _steps_per_sample, period_law
from .records import _dt, _equilibrium, _local_amplitude, _name, _rate_column, turning_points
from .release import MIN_TURNING_POINTS, free_swing_start, swing_period_s

__all__ = ["PendulumFamily", "PendulumNumerics"]


@dataclass(frozen=True)
class PendulumNumerics:
    """Numerical settings shared by every problem of one diagnosis (module notes).

    Attributes
    ----------
    dt_s : float
        Sampling interval of the records.
    with_rate : bool
        Whether ``theta_dot_rad_s`` is fitted as an output.
    output_names : tuple of str
    coulomb_eps_rad_s : float
        Smoothing rate of the Coulomb term.
    steps_per_sample, steps_per_sample_coulomb : int
        Integration steps per sample interval, without and with Coulomb friction.
    max_delay_s : float
        Bound of the sensor delay (and the simulation's margin before and after).
    """

    dt_s: float
    with_rate: bool
    output_names: tuple
    coulomb_eps_rad_s: float
    steps_per_sample: int
    steps_per_sample_coulomb: int
    max_delay_s: float


class _Setup:
    """What is fixed about one record: grid, measured outputs and a start state."""

    def __init__(self, record, with_rate: bool):
        t = np.asarray(record.time_s, dtype=float)
        self.n = t.size
        self.dt = _dt(record)
        theta = np.asarray(record.theta_rad, dtype=float)
        rate = _rate_column(record)
        cols = [theta]
        if with_rate:
            cols.append(np.asarray(rate, dtype=float))
        self.z = np.column_stack(cols)
        self.theta0 = float(theta[0])
        if rate is not None:
            self.theta_dot0 = float(rate[0])
        else:
            # Slope at the first sample of a quadratic through the first 7 samples.
            k = min(7, self.n)
            u = t[:k] - t[0]
            self.theta_dot0 = float(np.polyfit(u, theta[:k], 2)[1])


class PendulumFamily(ModelFamily):
    """Rigid pendulum in free decay and its five candidate effects (see the module notes).

    Parameters
    ----------
    outputs : {"auto", "theta", "theta+rate"}
        Fitted channels: ``auto`` takes ``theta_dot_rad_s`` too when every record has it.
    coulomb_eps_rad_s : float, optional
        Smoothing rate of the Coulomb term (default 5 % of the smallest swing-rate
        amplitude of the records).
    steps_per_sample : int, optional
        Integration steps per sample interval for every model (default by the
        module-notes rule, more steps for the models with Coulomb friction).
    amplitude_bands_rad : sequence of (lo, hi)
        Bands of the localisation.

    Examples
    --------
    >>> fam = PendulumFamily()
    >>> sorted(fam.candidates)  # doctest: +NORMALIZE_WHITESPACE
    ['coulomb_friction', 'cubic_stiffness', 'quadratic_drag', 'sensor_bias',
     'sensor_delay']
    """

    name = "pendulum"
    candidates = PENDULUM_CANDIDATES
    #: Pairs "a+b" are accepted (the engine tries them when no single effect is supported).
    combinations = True
    #: Outputs are smooth in the parameters (fixed steps, smoothed friction), so small
    #: central differences are accurate; candidate screening needs the optimum to a tenth
    #: of a standard error, not better.
    estimator_settings = {
        "rel_step": 1e-5,
        "abs_step": 1e-7,
        "step_tol": 0.1,
        "cost_rtol": 1e-7,
        "max_iterations": 40,
    }

    def __init__(
        self,
        outputs: str = "auto",
        *,
        coulomb_eps_rad_s: float | None = None,
        steps_per_sample: int | None = None,
        amplitude_bands_rad=AMPLITUDE_BANDS_RAD,
    ):
        if outputs not in ("auto", "theta", "theta+rate"):
            raise ValueError(f"outputs: expected 'auto', 'theta' or 'theta+rate', got {outputs!r}")
        if coulomb_eps_rad_s is not None and not coulomb_eps_rad_s > 0:
            raise ValueError(f"coulomb_eps_rad_s: must be > 0, got {coulomb_eps_rad_s}")
        if steps_per_sample is not None and int(steps_per_sample) < 1:
            raise ValueError(f"steps_per_sample: must be >= 1, got {steps_per_sample}")
        self.outputs = outputs
        self.amplitude_bands_rad = tuple(tuple(b) for b in amplitude_bands_rad)
        #: As given (None: by the module-notes rule, per set of records).
        self.coulomb_eps_rad_s = coulomb_eps_rad_s
        self.steps_per_sample = steps_per_sample

    # ------------------------------------------------------------------ records
    def _memo(self, kind, records, compute):
        """``compute(records)`` once per set of record objects (every fit problem of a
        diagnosis asks again; the records are held so that their ids stay unique)."""
        cache = self.__dict__.setdefault("_cache", {})
        key = (kind, *map(id, records))
        if key not in cache:
            if len(cache) > 256:
                cache.clear()
            cache[key] = (list(records), compute(records))
        return cache[key][1]

    def numerics(self, records: Sequence[FlightData]) -> PendulumNumerics:
        """The numerical settings (outputs, Coulomb smoothing, step) for these records.

        The engine passes the training and holdout records together (``context`` of
        :meth:`problem`), so both sides are simulated by the same model.
        """
        return self._memo("numerics", list(records), self._numerics)

    def _numerics(self, records) -> PendulumNumerics:
        self._check_record_types(records)
        dts = [_dt(r) for r in records]
        if max(dts) - min(dts) > 1e-6 * min(dts):
            listing = ", ".join(f"{_name(r)} ({d:g} s)" for r, d in zip(records, dts, strict=True))
            raise ValueError(f"records have different sampling intervals: {listing}; resample")
        dt_s = float(np.mean(dts))
        has_rate = all(_rate_column(r) is not None for r in records)
        if self.outputs == "theta+rate" and not has_rate:
            bad = next(r for r in records if _rate_column(r) is None)
            raise ValueError(f"{_name(bad)}: outputs='theta+rate' needs column {RATE}")
        with_rate = has_rate if self.outputs == "auto" else self.outputs == "theta+rate"
        omega0, _ = self._start_values(records)
        amps = []
        for r in records:
            _, x = turning_points(r.time_s, r.theta_rad)
            if x.size >= 2:
                amps.append(np.abs(x - _equilibrium([x])))
        if amps:
            a = np.concatenate(amps)
            a_max, a_min = float(np.max(a)), float(np.min(a))
        else:
            a_max = max(float(np.max(np.abs(r.theta_rad - np.mean(r.theta_rad)))) for r in records)
            a_min = a_max
        a_min = max(a_min, 0.05 * a_max)
        eps = self.coulomb_eps_rad_s or 0.05 * omega0 * a_min
        given = self.steps_per_sample
        return PendulumNumerics(
            dt_s=dt_s,
            with_rate=with_rate,
            output_names=("theta_rad", RATE) if with_rate else ("theta_rad",),
            coulomb_eps_rad_s=eps,
            steps_per_sample=given or _steps_per_sample(dt_s, omega0, None, a_max),
            steps_per_sample_coulomb=given or _steps_per_sample(dt_s, omega0, eps, a_max),
            max_delay_s=max(0.05, 5.0 * dt_s),
        )

    @staticmethod
    def _check_record_types(records):
        for r in records:
            if getattr(r, "time_s", None) is None or getattr(r, "theta_rad", None) is None:
                raise ValueError(f"{_name(r)}: a pendulum record needs time_s and theta_rad")
            t = np.asarray(r.time_s, dtype=float)
            if t.size < 8:
                raise ValueError(f"{_name(r)}: {t.size} samples; too short to fit")
            steps = np.diff(t)
            if np.max(np.abs(steps - np.median(steps))) > 1e-4 * np.median(steps):
                raise ValueError(f"{_name(r)}: non-uniform time step; resample first")

    def prepare_records(self, train, holdout):
        """Each record from where its swing is free (:func:`~.release.free_swing_start`):
        a record held at its release angle, or braked or pushed by the hand during its
        first half swing, is fitted from its first turning point, with a note. Records
        whose steps differ by less than 10 % are resampled onto the smallest step, a jittered
        clock first onto its median step (:func:`~pendctl.flightdata.timebase.common_clock`)."""
        notes, sides = [], []
        if all(isinstance(r, FlightData) for r in list(train) + list(holdout)):
            train, holdout, notes = common_clock(train, holdout)  # check_records names others
        for side in (train, holdout):
            kept = []
            for r in side:
                fs = free_swing_start(r)
                if fs.index > 0:
                    t0 = float(r.time_s[fs.index])
                    notes.append(
                        f"{_name(r)}: the record before its turning point at "
                        f"{fs.turning_point_s - float(r.time_s[0]):.3g} s is no free swing (up "
                        f"to {fs.deviation_rad:.3g} rad from the free run back from there, "
                        f"tolerance {fs.tolerance_rad:.3g} rad; held or guided at the "
                        f"release): fitted from {t0:g} s"
                    )
                    r = r.window(t0, None, min_periods=0)
                kept.append(r)
            sides.append(kept)
        return sides[0], sides[1], notes

    def swing_period_s(self, record):
        """The swing's own period at its start, from its turning points."""
        return swing_period_s(record)

    def check_records(self, train, holdout):
        """Each record must hold :data:`~.release.MIN_TURNING_POINTS` turning points of
        free swing (about 1.5 periods); the refusal says what the record would need."""
        records = list(train) + list(holdout)
        self._check_record_types(records)
        for r in records:
            tp_t, _ = turning_points(r.time_s, r.theta_rad)
            if tp_t.size >= MIN_TURNING_POINTS:
                continue
            period = swing_period_s(r)
            need = (
                f"; at its period of about {period:.3g} s, a swing released from rest "
                f"reaches them after {0.5 * (MIN_TURNING_POINTS + 1) * period:.3g} s"
                if math.isfinite(period)
                else ""
            )
            raise ValueError(
                f"{_name(r)}: needs at least {MIN_TURNING_POINTS} turning points of free "
                f"swing (one full cycle between the outer ones) to be diagnosed; this one "
                f"has {tp_t.size} in {r.duration_s:.3g} s{need}"
            )
        self.numerics(records)  # one sampling interval, the outputs available

    def require_columns(self, effects, records, explicit: bool):
        """Effects whose required columns are missing: error if asked for, else dropped."""
        dropped = []
        for e in effects:
            for col in self.candidates[e].requires:
                missing = [r for r in records if col == RATE and _rate_column(r) is None]
                forced_off = col == RATE and self.outputs == "theta"
                if missing or forced_off:
                    if explicit:
                        who = _name(missing[0]) if missing else "outputs='theta'"
                        raise ValueError(
                            f"{who}: effect {e} needs column {col} (a delay of theta alone "
                            "is absorbed by the initial state)"
                        )
                    dropped.append((e, col))
                    break
        return dropped

    @staticmethod
    def _start_values(records):
        """omega0 from the period law and c from the mean log-decrement of the records."""
        As, Ts, logdecs = [], [], []
        for r in records:
            t, x = turning_points(r.time_s, r.theta_rad)
            if x.size >= 3:
                cyc = _cycles(t, x, _equilibrium([x]))
                As.append(cyc["amplitude_rad"])
                Ts.append(cyc["T"])
                logdecs.append(cyc["log_dec"])
        if As:
            A, T, d = np.concatenate(As), np.concatenate(Ts), np.concatenate(logdecs)
            omega0, _ = period_law(A, T)
            ok = np.isfinite(d)
            c = 2.0 * float(np.median(d[ok])) / float(np.median(T)) if np.any(ok) else 0.0
        else:
            omega0, c = math.nan, 0.0
        if not (math.isfinite(omega0) and omega0 > 0):
            omega0 = (
                2.0
                * math.pi
                * dominant_frequency_fft(records[0].time_s, records[0].theta_rad, zero_pad=8)
            )
        return float(omega0), float(max(c, 0.0))

    def oscillation(self, record):
        """(time from the first sample, theta, theta_dot): the rate column or a smoothed
        derivative of theta (Savitzky-Golay over a twentieth of a period)."""
        t = np.asarray(record.time_s, dtype=float)
        t = t - t[0]
        theta = np.asarray(record.theta_rad, dtype=float)
        rate = _rate_column(record)
        if rate is not None:
            return t, theta, np.asarray(rate, dtype=float)
        dt = _dt(record)
        est = oscillation_periods(t, theta)
        period = est.period_s if math.isfinite(est.period_s) else t[-1]
        window = max(5, 2 * int(0.025 * period / dt) + 1)
        window = min(window, theta.size - (1 - theta.size % 2))
        return t, theta, savgol_filter(theta, window, 2, deriv=1, delta=dt)

    # ------------------------------------------------------------------ problems
    def problem(self, records, effect=None, fixed=None, *, context=None) -> FitProblem:
        """See :meth:`ModelFamily.problem`: the numerical settings follow from ``context``
        (:meth:`numerics`), the start values of omega0 and c from ``records``."""
        records = list(records)
        num = self.numerics(records if context is None else context)
        members = effect.split("+") if effect else []
        for m in members:
            if m not in self.candidates:
                raise ValueError(f"effect: unknown effect {m!r} for the pendulum family")
            if RATE in self.candidates[m].requires and not num.with_rate:
                raise ValueError(
                    f"effect {m} needs column {RATE} fitted as an output (every record "
                    "must have it)"
                )
        extra = [n for m in members for n in self.candidates[m].shared]
        shared_names = list(_SHARED_BASE) + extra
        setups = [_Setup(r, num.with_rate) for r in records]
        names, p0, lo, hi, n_shared, ic_cols = self._parameter_layout(
            records, setups, extra, fixed, num
        )
        z = np.vstack([su.z for su in setups])
        slices, row = [], 0
        for su in setups:
            slices.append(slice(row, row + su.n))
            row += su.n

        def shared_matrix(P):
            """(B, n_shared_all) values of the shared parameters, in shared_names order."""
            if fixed is None:
                return P[:, :n_shared]
            vals = np.array([float(fixed[n]) for n in shared_names])
            return np.tile(vals, (P.shape[0], 1))

        model = _BatchModel(setups, ic_cols, slices, z.shape, shared_names, shared_matrix, num)

        def decode(p):
            S = shared_matrix(np.atleast_2d(np.asarray(p, dtype=float)))[0]
            return {n: float(v) for n, v in zip(shared_names, S, strict=True)}

        return FitProblem(
            names=names,
            p0=p0,
            lower=lo,
            upper=hi,
            model_batch=model,
            z=z,
            slices=slices,
            per_record=list(names[n_shared:]),
            decode=decode,
            output_names=num.output_names,
        )

    def _parameter_layout(self, records, setups, extra, fixed, num):
        """Names, start values and bounds of the free parameters (shared first, then each
        record's initial state), the number of shared ones and each record's columns."""
        omega_start, c_start = self._memo("start", records, self._start_values)
        if fixed is not None:
            omega_ref = float(fixed["omega0_rad_s"])
        else:
            omega_ref = omega_start
        rate_max = max(max(float(np.max(np.abs(np.diff(s.z[:, 0])))) / s.dt for s in setups), 1.0)
        names, p0, lo, hi = [], [], [], []
        if fixed is None:
            names += list(_SHARED_BASE)
            p0 += [omega_start, c_start]
            lo += [0.2 * omega_start, 0.0]
            hi += [5.0 * omega_start, 2.0 * omega_start]
            for n in extra:
                s0, a, b = _EXTRA[n]
                if n == "mu_rad_s2":
                    b = omega_ref**2
                elif n == "theta_delay_s":
                    a, b = -num.max_delay_s, num.max_delay_s
                elif n == "k3_per_rad2_s2":
                    a, b = -(omega_ref**2), omega_ref**2
                names.append(n)
                p0.append(s0)
                lo.append(a)
                hi.append(b)
        n_shared = len(names)
        ic_cols = []
        for i, su in enumerate(setups):
            ic_cols.append([len(names), len(names) + 1])
            names += [f"theta0_rad@{i}", f"theta_dot0_rad_s@{i}"]
            p0 += [su.theta0, su.theta_dot0]
            lo += [-2.0 * math.pi, -10.0 * rate_max]
            hi += [2.0 * math.pi, 10.0 * rate_max]
        return (
            tuple(names),
            np.array(p0, dtype=float),
            np.array(lo, dtype=float),
            np.array(hi, dtype=float),
            n_shared,
            ic_cols,
        )

    def score_fixed(self, records, parameters: dict, effect: str | None = None, *, context=None):
        """Gap of a model with fixed shared parameters, each record's initial state estimated.

        The engine's holdout scoring, for any parameter set (e.g. published values).

        Parameters
        ----------
        records : sequence of FlightData
        parameters : dict
            ``omega0_rad_s``, ``c_per_s`` and the extras of ``effect``.
        effect : str, optional
            Candidate (or pair ``"a+b"``) the parameters belong to.
        context : sequence of FlightData, optional
            Records that set the numerical settings (:meth:`problem`); default ``records``.

        Returns
        -------
        gap : float
        problem : FitProblem
        fit : OutputErrorResult
        """
        records = list(records)
        prob = self.problem(records, effect=effect, fixed=dict(parameters), context=context)
        fit = prob.fit(**self.estimator_settings)
        return gap(prob.z, fit.y_fit, prob.slices), prob, fit

    # ------------------------------------------------------------------ residual
    def candidate_start(self, effect, records, problem, result):
        """None: every extra starts at its "off" value."""
        return {}

    def extra_bands(self, record):
        """Samples binned by the local swing amplitude into the amplitude bands."""
        amp = _local_amplitude(record)
        edges = sorted({e for band in self.amplitude_bands_rad for e in band})
        out = {}
        lo_all, hi_all = edges[0], edges[-1]
        below = amp < lo_all
        if np.any(below):
            out[f"A < {lo_all:.2f} rad"] = below
        for lo, hi in sorted(self.amplitude_bands_rad):
            m = (amp >= lo) & (amp < hi)
            if np.any(m):
                out[f"A {lo:.2f}-{hi:.2f} rad"] = m
        above = amp >= hi_all
        if np.any(above):
            out[f"A >= {hi_all:.2f} rad"] = above
        return out

    def localisation_extras(self, sides):
        """``decay_envelope`` of all records against the re-identified baseline, with the
        baseline's theta residual by amplitude band and by record on each side."""
        train, bprob, bres = sides["train"]
        holdout, hprob, hres = sides["holdout"]
        base = bprob.decode(bres.parameters)
        records = list(train) + list(holdout)
        model_theta = [bres.y_fit[sl, 0] for sl in bprob.slices] + [
            hres.y_fit[sl, 0] for sl in hprob.slices
        ]
        env = decay_envelope(
            records,
            base,
            model_theta=model_theta,
            amplitude_bands_rad=self.amplitude_bands_rad,
            coulomb_eps_rad_s=self.numerics(records).coulomb_eps_rad_s,
        )
        out = env.to_dict()
        resid = {
            side: self._residual_by_band(recs, prob, res, env.equilibrium_rad)
            for side, recs, prob, res in (
                ("train", train, bprob, bres),
                ("holdout", holdout, hprob, hres),
            )
        }
        for entry in out["bands"]:
            key = tuple(entry["band_rad"])
            for side in ("train", "holdout"):
                acc = resid[side]["bands"].get(key)
                entry[f"theta_residual_rms_rad_{side}"] = (
                    math.sqrt(acc[0] / acc[1]) if acc else None
                )
        for entry in out["pieces"]:
            for side in ("train", "holdout"):
                for pp in resid[side]["pieces"]:
                    if pp["record"] == entry["record"]:
                        entry["side"] = side
                        entry["theta_residual_rms_rad"] = pp["theta_rms_rad"]
        return {"decay_envelope": out}

    def _residual_by_band(self, records, prob, res, equilibrium):
        """Where the baseline's theta residual lies on one side: rms per piece, and sum of
        squares and count per amplitude band."""
        per_band = {}
        per_piece = []
        for r, sl in zip(records, prob.slices, strict=True):
            v = res.residuals[sl, 0]
            per_piece.append({"record": _name(r), "theta_rms_rad": float(np.sqrt(np.mean(v**2)))})
            amp = _local_amplitude(r, equilibrium)
            for lo_b, hi_b in self.amplitude_bands_rad:
                m = (amp >= lo_b) & (amp < hi_b)
                if np.any(m):
                    acc = per_band.setdefault((lo_b, hi_b), [0.0, 0])
                    acc[0] += float(np.sum(v[m] ** 2))
                    acc[1] += int(np.sum(m))
        return {"pieces": per_piece, "bands": per_band}

    def suggest_terms(self, records, result, localisation):
        """What the residual looks like: the decay law by amplitude regime (from the
        localisation's decay envelope) and a sparse regression of the worst-fitted
        record's theta residual (STLSQ)."""
        notes = []
        env = localisation.get("decay_envelope")
        if env is not None:
            for key, reg in env["regimes"].items():
                if reg.get("law"):
                    lo, hi = reg["amplitude_range_rad"]
                    ref = {k: _nan(v) for k, v in reg["p_reference"].items()}
                    notes.append(
                        f"decay law, {key} amplitudes ({lo:.2f}-{min(hi, 3.14):.2f} rad): "
                        f"{reg['law']} (p = {_nan(reg['p']):.2f} +- {_nan(reg['p_stderr']):.2f};"
                        f" pure laws: Coulomb {ref['coulomb']:.2f}, viscous "
                        f"{ref['viscous']:.2f}, quadratic {ref['quadratic']:.2f})"
                    )
        sizes = [len(r.time_s) for r in records]
        starts = np.concatenate([[0], np.cumsum(sizes)])
        energy = [
            np.sum(result.residuals[a:b, 0] ** 2)
            for a, b in zip(starts[:-1], starts[1:], strict=True)
        ]
        i = int(np.argmax(energy))
        t, theta, rate = self.oscillation(records[i])
        return notes + suggest_terms(t, result.residuals[starts[i] : starts[i + 1], 0], theta, rate)


def _nan(x):
    """A JSON number back to a float (None was NaN)."""
    return math.nan if x is None else x


class _BatchModel:
    """``P (B, n_p) -> Y (B, N_total, n_y)`` of a pendulum problem: each distinct
    combination of shared parameters and a record's initial state simulated once."""

    def __init__(self, setups, ic_cols, slices, z_shape, shared_names, shared_matrix, num):
        self.setups = setups
        self.ic_cols = ic_cols
        self.slices = slices
        self.n_rows, self.n_y = z_shape
        self.shared_matrix = shared_matrix
        self.col = {n: j for j, n in enumerate(shared_names)}
        extra = shared_names[len(_SHARED_BASE) :]
        self.delayed = "theta_delay_s" in extra
        self.margin = int(math.ceil(num.max_delay_s / num.dt_s)) + 2 if self.delayed else 0
        self.eps = float(num.coulomb_eps_rad_s)
        self.n_sub = int(
            num.steps_per_sample_coulomb if "mu_rad_s2" in extra else num.steps_per_sample
        )
        self.dt = float(num.dt_s)
        self.n_long = max(su.n for su in setups)

    def _q_rows(self, S):
        col = self.col
        Q = np.zeros((S.shape[0], PK.N_Q))
        Q[:, PK.Q_OMEGA0] = S[:, col["omega0_rad_s"]]
        Q[:, PK.Q_C] = S[:, col["c_per_s"]]
        if "mu_rad_s2" in col:
            Q[:, PK.Q_MU] = S[:, col["mu_rad_s2"]]
        if "q_per_rad" in col:
            Q[:, PK.Q_Q] = S[:, col["q_per_rad"]]
        if "k3_per_rad2_s2" in col:
            Q[:, PK.Q_K3] = S[:, col["k3_per_rad2_s2"]]
        Q[:, PK.Q_EPS] = self.eps
        return Q

    def __call__(self, P):
        P = np.atleast_2d(np.asarray(P, dtype=float))
        B = P.shape[0]
        S = self.shared_matrix(P)
        n_s = S.shape[1]
        col, margin, dt = self.col, self.margin, self.dt
        # Only the shared columns and a record's own ones change its outputs: simulate
        # each distinct combination once (most finite-difference rows perturb another
        # record's initial state), all records in one batch.
        keys, inverses, offsets = [], [], [0]
        for i in range(len(self.setups)):
            uniq, inverse = np.unique(
                np.column_stack([S, P[:, self.ic_cols[i]]]), axis=0, return_inverse=True
            )
            keys.append(uniq)
            inverses.append(np.ravel(inverse))
            offsets.append(offsets[-1] + uniq.shape[0])
        rows = np.vstack(keys)
        traj_all = PK.simulate_batch(
            rows[:, n_s:], self._q_rows(rows[:, :n_s]), dt / self.n_sub, self.n_sub,
            self.n_long + margin, margin,
        )  # fmt: skip
        Y = np.empty((B, self.n_rows, self.n_y))
        for i, su in enumerate(self.setups):
            uniq = keys[i]
            traj = traj_all[offsets[i] : offsets[i + 1], : su.n + 2 * margin]
            if self.delayed:
                theta = _hermite_delay(traj, uniq[:, col["theta_delay_s"]], dt, margin, su.n)
            else:
                theta = traj[:, margin : margin + su.n, 0]
            if "theta_bias_rad" in col:
                theta = theta + uniq[:, col["theta_bias_rad"]][:, None]
            out = np.empty((uniq.shape[0], su.n, self.n_y))
            out[:, :, 0] = theta
            if self.n_y > 1:
                out[:, :, 1] = traj[:, margin : margin + su.n, 1]
            Y[:, self.slices[i], :] = out[inverses[i]]
        return Y
