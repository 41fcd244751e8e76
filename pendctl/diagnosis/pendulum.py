"""The laboratory-pendulum instance of the gap diagnosis: a rigid pendulum in free decay.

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
:mod:`pendctl.model.pendulum`; every extra parameter is shared by all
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
the :func:`decay_envelope` of all records (consecutive pieces joined), compared with the
re-identified baseline: loss per cycle and log-decrement by amplitude band, the exponent
``p`` of ``loss = a A^p`` with its standard error per piece and per amplitude regime, and
the decay law it indicates, judged against the exponents that pure viscous, Coulomb and
quadratic damping show over the same amplitudes on the nonlinear pendulum.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.special import ellipk

from ..flightdata import FlightData, oscillation_periods
from ..model import pendulum as PK
from .engine import Candidate, FitProblem, ModelFamily

__all__ = [
    "PendulumFamily",
    "PENDULUM_CANDIDATES",
    "AMPLITUDE_BANDS_RAD",
    "classify_decay",
    "DecayEnvelope",
    "decay_envelope",
    "join_consecutive",
    "loss_per_cycle_from_rest",
    "period_law",
    "simulate_pendulum",
    "turning_points",
]

RATE = "theta_dot_rad_s"

#: Amplitude bands (rad) of the band breakdowns; amplitudes outside them fall into an
#: open band below the first edge or above the last.
AMPLITUDE_BANDS_RAD = (
    (1.40, 1.70),
    (1.20, 1.40),
    (1.00, 1.20),
    (0.80, 1.00),
    (0.60, 0.80),
    (0.45, 0.60),
    (0.35, 0.45),
    (0.24, 0.35),
)

#: Amplitude regimes by the lengthening of the period over the small-swing T0: small up
#: to 2 % (A < 0.56 rad), large beyond 7 % (A > 1.03 rad).
REGIME_PERIOD_RATIOS = (1.02, 1.07)

PENDULUM_CANDIDATES = {
    c.name: c
    for c in (
        Candidate("coulomb_friction", "dry friction mu tanh(theta_dot / eps)",
                  shared=("mu_rad_s2",)),
        Candidate("quadratic_drag", "quadratic drag q theta_dot |theta_dot|",
                  shared=("q_per_rad",)),
        Candidate("sensor_bias", "constant theta offset (shared by all records)",
                  shared=("theta_bias_rad",)),
        Candidate("sensor_delay", "theta channel delayed relative to theta_dot",
                  shared=("theta_delay_s",), requires=(RATE,)),
        Candidate("cubic_stiffness", "k3 theta^3 added to the restoring term",
                  shared=("k3_per_rad2_s2",)),
    )
}  # fmt: skip

_SHARED_BASE = ("omega0_rad_s", "c_per_s")


# --------------------------------------------------------------------------- records
def _dt(record) -> float:
    t = np.asarray(record.time_s, dtype=float)
    return float((t[-1] - t[0]) / (t.size - 1))


def _name(record) -> str:
    return getattr(record, "name", None) or "record"


def _rate_column(record):
    extras = getattr(record, "extras", None) or {}
    return extras.get(RATE)


def join_consecutive(records: Sequence[FlightData], rtol: float = 0.01) -> list:
    """Join records whose time grids continue each other into single records.

    Records are sorted by start time; record ``b`` is appended to ``a`` when both have
    the same sampling interval and ``b`` starts one interval (within ``rtol``) after
    ``a`` ends. Columns present in every joined piece are kept.

    Use it when the pieces are cuts of one continuous swing and the model should carry
    the state across the cuts: one initial state instead of one per piece, and the
    damping law must hold over the whole span (a stricter test, but phase error then
    builds up over a longer free run). The decay-envelope analysis always joins pieces,
    so that cycles spanning a cut are counted.

    Parameters
    ----------
    records : sequence of FlightData
    rtol : float
        Tolerance on the gap between pieces, as a fraction of the sampling interval.

    Returns
    -------
    list of FlightData
        Joined records named ``a+b+...``; records that continue nothing are returned
        unchanged.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 2.0, 0.01)
    >>> a = FlightData(time_s=t[:100], theta_rad=np.sin(t[:100]), name="a")
    >>> b = FlightData(time_s=t[100:], theta_rad=np.sin(t[100:]), name="b")
    >>> [(r.name, r.n_samples) for r in join_consecutive([b, a])]
    [('a+b', 200)]
    """
    recs = sorted(records, key=lambda r: float(r.time_s[0]))
    groups = []
    for r in recs:
        if groups:
            last = groups[-1][-1]
            dt_a, dt_b = _dt(last), _dt(r)
            gap_s = float(r.time_s[0] - last.time_s[-1])
            if abs(dt_a - dt_b) <= 1e-6 * dt_a and abs(gap_s - dt_a) <= rtol * dt_a:
                groups[-1].append(r)
                continue
        groups.append([r])
    out = []
    for g in groups:
        if len(g) == 1:
            out.append(g[0])
            continue
        common = set(g[0].extras)
        for r in g[1:]:
            common &= set(r.extras)
        out.append(
            FlightData(
                time_s=np.concatenate([r.time_s for r in g]),
                theta_rad=np.concatenate([r.theta_rad for r in g]),
                extras={c: np.concatenate([r.extras[c] for r in g]) for c in sorted(common)},
                name="+".join(_name(r) for r in g),
            )
        )
    return out


def turning_points(time_s, theta_rad, *, band_fraction: float = 0.05):
    """Turning points of a swing: time and angle of every extremum between zero passes.

    The signal is split into half swings at the passes through a dead band
    ``+/- band_fraction * max|theta - median|`` around the median; the sample extremum of
    each half swing is refined by a quadratic fitted through the 7 samples around it
    (fewer when 7 samples span more than a tenth of a period). Extrema at the record's
    ends that are not interior maxima are dropped (the record starts or ends mid-swing).

    Returns
    -------
    time_s, theta_rad : ndarray
        One entry per turning point, alternating sides.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> tp_t, tp_x = turning_points(t, np.cos(2 * np.pi * t))
    >>> np.round(tp_t[:3], 3).tolist(), np.round(tp_x[:3], 4).tolist()
    ([0.5, 1.0, 1.5], [-1.0, 1.0, -1.0])
    """
    t = np.asarray(time_s, dtype=float)
    x = np.asarray(theta_rad, dtype=float)
    n = x.size
    xc = x - np.median(x)
    scale = float(np.max(np.abs(xc))) if n else 0.0
    if n < 7 or scale == 0.0:
        return np.empty(0), np.empty(0)
    band = band_fraction * scale
    state = np.zeros(n, dtype=np.int8)
    state[xc > band] = 1
    state[xc < -band] = -1
    outside = np.flatnonzero(state)
    if outside.size == 0:
        return np.empty(0), np.empty(0)
    side = state[outside]
    flips = np.flatnonzero(np.diff(side) != 0)
    # Half swing j runs between the arrivals on alternate sides of the dead band.
    starts = np.concatenate([[0], outside[flips + 1]])
    ends = np.concatenate([outside[flips + 1], [n]])
    signs = np.concatenate([[side[0]], side[flips + 1]])
    dt = float(np.median(np.diff(t)))
    est = oscillation_periods(t, x)
    period = est.period_s if math.isfinite(est.period_s) else (t[-1] - t[0])
    half = int(min(3, max(1, math.floor(0.05 * period / dt))))
    tt, xx = [], []
    for a, b, s in zip(starts, ends, signs, strict=True):
        i = a + int(np.argmax(s * xc[a:b]))
        if i - half < 0 or i + half >= n:
            continue  # at the record's edge: not a turning point inside the record
        seg = s * xc[i - half : i + half + 1]
        if seg[half] < seg[0] or seg[half] < seg[-1]:
            continue
        u = t[i - half : i + half + 1] - t[i]
        c2, c1, c0 = np.polyfit(u, x[i - half : i + half + 1], 2)
        if c2 == 0.0:
            tt.append(t[i])
            xx.append(x[i])
            continue
        u0 = -c1 / (2.0 * c2)
        if abs(u0) > half * dt:  # vertex outside the window: keep the sample extremum
            tt.append(t[i])
            xx.append(x[i])
            continue
        tt.append(t[i] + u0)
        xx.append(c0 - c1 * c1 / (4.0 * c2))
    return np.array(tt), np.array(xx)


def _equilibrium(tp_x_list) -> float:
    """Centre of the swing from successive turning points (opposite sides).

    Each estimate ``(x_k + (x_(k-1) + x_(k+1)) / 2) / 2`` is the midpoint of a turning
    point and the mean of its two neighbours, which cancels a linear decay of the
    amplitude (the plain midpoint of two turning points is off by a quarter of the loss
    per cycle, alternately up and down); the median of the estimates is robust to a slow
    drift of the centre.
    """
    mids = []
    for x in tp_x_list:
        if x.size >= 3:
            mids.append(0.5 * (x[1:-1] + 0.5 * (x[:-2] + x[2:])))
        elif x.size == 2:
            mids.append(np.array([0.5 * (x[0] + x[1])]))
    if not mids:
        return 0.0
    return float(np.median(np.concatenate(mids)))


def _local_amplitude(record, equilibrium=None):
    """Swing amplitude at every sample, linear between turning points (constant outside)."""
    t = np.asarray(record.time_s, dtype=float)
    tp_t, tp_x = turning_points(t, record.theta_rad)
    if tp_t.size == 0:
        return np.full(t.size, float(np.max(np.abs(record.theta_rad - np.mean(record.theta_rad)))))
    eq = _equilibrium([tp_x]) if equilibrium is None else equilibrium
    return np.interp(t, tp_t, np.abs(tp_x - eq))


# --------------------------------------------------------------------------- simulation
def _steps_per_sample(dt_s, omega0, eps, amplitude_max):
    """Integration steps per sample interval (module notes); ``eps`` None: no friction."""
    h_max = 0.08 / omega0
    if eps is not None and amplitude_max > 0:
        h_max = min(h_max, 3.0 * eps / (omega0**2 * amplitude_max))
    return max(1, int(math.ceil(dt_s / h_max - 1e-9)))


def _param_row(omega0, c=0.0, mu=0.0, q=0.0, k3=0.0, eps=1.0):
    row = np.zeros(PK.N_Q)
    row[PK.Q_OMEGA0] = omega0
    row[PK.Q_C] = c
    row[PK.Q_MU] = mu
    row[PK.Q_Q] = q
    row[PK.Q_K3] = k3
    row[PK.Q_EPS] = eps
    return row


def simulate_pendulum(
    time_s,
    theta0_rad: float,
    theta_dot0_rad_s: float,
    omega0_rad_s: float,
    c_per_s: float = 0.0,
    *,
    mu_rad_s2: float = 0.0,
    q_per_rad: float = 0.0,
    k3_per_rad2_s2: float = 0.0,
    coulomb_eps_rad_s: float | None = None,
    steps_per_sample: int | None = None,
):
    """Free run of the pendulum with the baseline and candidate terms (module notes).

    Parameters
    ----------
    time_s : array_like
        Uniform output grid; the initial state holds at ``time_s[0]``.
    theta0_rad, theta_dot0_rad_s : float
        Initial state.
    omega0_rad_s, c_per_s, mu_rad_s2, q_per_rad, k3_per_rad2_s2 : float
        Small-swing frequency, viscous, Coulomb, quadratic and cubic coefficients.
    coulomb_eps_rad_s : float, optional
        Smoothing rate of the Coulomb term (default 5 % of ``omega0 |theta0|``, at least
        1e-3 rad/s).
    steps_per_sample : int, optional
        Integration steps per sample interval (default by the module-notes rule).

    Returns
    -------
    theta_rad, theta_dot_rad_s : ndarray

    Examples
    --------
    Small undamped swing: theta = 0.01 cos(omega0 t) to within the sin nonlinearity.

    >>> import numpy as np
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> theta, _ = simulate_pendulum(t, 0.01, 0.0, 8.0)
    >>> bool(np.max(np.abs(theta - 0.01 * np.cos(8.0 * t))) < 1e-5)
    True
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("time_s: expected at least 2 samples")
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ValueError("time_s: expected a uniform grid")
    if not omega0_rad_s > 0:
        raise ValueError(f"omega0_rad_s: must be > 0, got {omega0_rad_s}")
    amp = max(abs(theta0_rad), abs(theta_dot0_rad_s) / omega0_rad_s, 1e-6)
    eps = coulomb_eps_rad_s or max(0.05 * omega0_rad_s * amp, 1e-3)
    n_sub = steps_per_sample or _steps_per_sample(dt, omega0_rad_s, eps if mu_rad_s2 else None, amp)
    row = _param_row(omega0_rad_s, c_per_s, mu_rad_s2, q_per_rad, k3_per_rad2_s2, eps)
    Y = PK.simulate_batch(
        np.array([[theta0_rad, theta_dot0_rad_s]]), row[None, :], dt / n_sub, n_sub, t.size, 0
    )
    return Y[0, :, 0].copy(), Y[0, :, 1].copy()


def loss_per_cycle_from_rest(amplitude_rad, parameters: dict, *, coulomb_eps_rad_s=None):
    """Amplitude lost over one full cycle started from rest, and that cycle's period.

    The model of ``parameters`` (keys ``omega0_rad_s``, ``c_per_s`` and optionally
    ``mu_rad_s2``, ``q_per_rad``, ``k3_per_rad2_s2``) is released from rest at each
    amplitude and simulated until it next comes to rest on the same side.

    Returns
    -------
    loss_rad, log_decrement, period_s : ndarray
        ``A - A_next``, ``ln(A / A_next)`` and the time to ``A_next``.

    Examples
    --------
    Small viscous swing: the loss is ``(1 - exp(-c T / 2)) A``.

    >>> import numpy as np
    >>> loss, logdec, period = loss_per_cycle_from_rest(
    ...     [0.01], {"omega0_rad_s": 8.0, "c_per_s": 0.1})
    >>> T = 2 * np.pi / np.sqrt(64.0 - 0.0025)
    >>> bool(abs(logdec[0] - 0.05 * T) < 1e-5), bool(abs(period[0] - T) < 1e-5)
    (True, True)
    """
    A = np.atleast_1d(np.asarray(amplitude_rad, dtype=float))
    w0 = float(parameters["omega0_rad_s"])
    k3 = float(parameters.get("k3_per_rad2_s2", 0.0))
    n_per = 2000
    # Long enough for the slowest of the amplitudes (period of the rigid pendulum, plus
    # a margin for the cubic term and damping).
    T_max = float(np.max(4.0 * ellipk(np.sin(np.minimum(A, 3.0) / 2.0) ** 2))) / w0
    T_max *= 1.3 * (1.0 + max(0.0, -k3) / w0**2)
    dt_f = 2.0 * math.pi / w0 / n_per
    n_out = int(math.ceil(T_max / dt_f)) + 3
    eps = (
        np.full(A.size, coulomb_eps_rad_s) if coulomb_eps_rad_s else np.maximum(0.01 * w0 * A, 1e-6)
    )
    Q = np.array(
        [
            _param_row(
                w0, parameters.get("c_per_s", 0.0), parameters.get("mu_rad_s2", 0.0),
                parameters.get("q_per_rad", 0.0), k3, e,
            )
            for e in eps
        ]
    )  # fmt: skip
    n_sub = max(1, int(math.ceil(dt_f / np.min(eps / (w0**2 * A)) / 2.0)))
    n_sub = min(n_sub, 20)
    S0 = np.column_stack([A, np.zeros_like(A)])
    Y = PK.simulate_batch(S0, Q, dt_f / n_sub, n_sub, n_out, 0)
    loss = np.full(A.size, np.nan)
    period = np.full(A.size, np.nan)
    for b in range(A.size):
        th, w = Y[b, :, 0], Y[b, :, 1]
        # First rest on the far side (w - -> +), then back on the start side (w + -> -).
        up = np.flatnonzero((w[1:-1] < 0) & (w[2:] >= 0)) + 1
        if up.size == 0:
            continue
        down = np.flatnonzero((w[up[0] : -1] > 0) & (w[up[0] + 1 :] <= 0)) + up[0]
        if down.size == 0:
            continue
        i = int(down[0])
        i = min(max(i, 2), th.size - 3)
        u = np.arange(-2, 3) * dt_f
        c2, c1, c0 = np.polyfit(u, th[i - 2 : i + 3], 2)
        u0 = -c1 / (2.0 * c2)
        loss[b] = A[b] - (c0 - c1 * c1 / (4.0 * c2))
        period[b] = i * dt_f + u0
    with np.errstate(invalid="ignore", divide="ignore"):
        logdec = np.log(A / (A - loss))
    return loss, logdec, period


def period_law(amplitude_rad, period_s):
    """Least-squares omega0 of the rigid-pendulum law T(A) = 4 K(sin^2(A/2)) / omega0.

    Returns
    -------
    omega0_rad_s, rms_residual_s : float

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.special import ellipk
    >>> A = np.array([0.3, 0.8, 1.5])
    >>> w0, rms = period_law(A, 4 * ellipk(np.sin(A / 2) ** 2) / 8.0)
    >>> round(w0, 9), rms < 1e-12
    (8.0, True)
    """
    A = np.asarray(amplitude_rad, dtype=float)
    T = np.asarray(period_s, dtype=float)
    ok = np.isfinite(A) & np.isfinite(T)
    if not np.any(ok):
        return math.nan, math.nan
    k = 4.0 * ellipk(np.sin(A[ok] / 2.0) ** 2)
    inv_w0 = float(np.sum(k * T[ok]) / np.sum(k * k))
    rms = float(np.sqrt(np.mean((T[ok] - k * inv_w0) ** 2)))
    return 1.0 / inv_w0, rms


# --------------------------------------------------------------------------- decay envelope
def _json(x):
    if isinstance(x, dict):
        return {k: _json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json(v) for v in x]
    if isinstance(x, np.ndarray):
        return [_json(v) for v in x.tolist()]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def _cycles(tp_t, tp_x, equilibrium):
    """Cycle table from turning points: A_k -> A_(k+2) on the same side."""
    A = np.abs(tp_x - equilibrium)
    if A.size < 3:
        return {k: np.empty(0) for k in ("time_s", "amplitude_rad", "loss_rad", "log_dec", "T")}
    a0, a2 = A[:-2], A[2:]
    with np.errstate(invalid="ignore", divide="ignore"):
        logdec = np.log(a0 / a2)
    return {
        "time_s": tp_t[:-2],
        "amplitude_rad": 0.5 * (a0 + a2),
        "loss_rad": a0 - a2,
        "log_dec": logdec,
        "T": tp_t[2:] - tp_t[:-2],
    }


def _concat_cycles(parts):
    keys = ("time_s", "amplitude_rad", "loss_rad", "log_dec", "T")
    return {k: np.concatenate([p[k] for p in parts]) if parts else np.empty(0) for k in keys}


def _power_fit(A, loss):
    """Slope p and its OLS standard error of ln(loss) on ln(A) (positive losses only)."""
    ok = np.isfinite(A) & np.isfinite(loss) & (loss > 0) & (A > 0)
    n = int(np.sum(ok))
    if n < 4 or np.max(A[ok]) / np.min(A[ok]) < 1.1:
        return math.nan, math.nan, n
    x, y = np.log(A[ok]), np.log(loss[ok])
    X = np.column_stack([np.ones(n), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ coef
    s2 = float(r @ r) / (n - 2)
    cov = s2 * np.linalg.inv(X.T @ X)
    return float(coef[1]), float(math.sqrt(cov[1, 1])), n


def _reference_exponents(A, omega0):
    """Exponents p that pure viscous, Coulomb and quadratic damping show at amplitudes A."""
    A = np.asarray(A, dtype=float)
    A = A[np.isfinite(A) & (A > 0)]
    if A.size < 4 or np.max(A) / np.min(A) < 1.1:
        return {"viscous": math.nan, "coulomb": math.nan, "quadratic": math.nan}
    grid = np.geomspace(np.min(A), np.max(A), 9)
    # Small coefficients: a loss of about 0.5 % of the amplitude per cycle keeps the
    # loss linear in the coefficient, so the exponent is that of the law alone.
    laws = {
        "viscous": {"c_per_s": 0.001 * omega0},
        "coulomb": {"mu_rad_s2": 0.0012 * omega0**2 * grid[0]},
        "quadratic": {"q_per_rad": 0.002 / grid[-1]},
    }
    out = {}
    for name, extra in laws.items():
        loss, _, _ = loss_per_cycle_from_rest(grid, {"omega0_rad_s": omega0, **extra})
        out[name] = _power_fit(grid, loss)[0]
    return out


def classify_decay(p: float, reference: dict) -> str | None:
    """Name the decay law an exponent indicates, against the pure-law exponents.

    The reference exponents order the laws (Coulomb < viscous < quadratic). ``p`` within
    a quarter of the spacing of a reference is that law; beyond the Coulomb or quadratic
    reference it is ``coulomb-like`` or ``quadratic-like``; in between it is a mix of the
    two neighbours.

    Examples
    --------
    >>> classify_decay(0.05, {"coulomb": 0.1, "viscous": 1.05, "quadratic": 2.05})
    'coulomb-like'
    >>> classify_decay(0.6, {"coulomb": 0.14, "viscous": 1.10, "quadratic": 2.06})
    'mixed viscous+coulomb'
    """
    pc, pv, pq = (reference.get(k, math.nan) for k in ("coulomb", "viscous", "quadratic"))
    if not all(math.isfinite(x) for x in (p, pc, pv, pq)):
        return None
    low, high = 0.25 * (pv - pc), 0.25 * (pq - pv)
    if p <= pc + low:
        return "coulomb-like"
    if p >= pq - high:
        return "quadratic-like"
    if abs(p - pv) <= (low if p < pv else high):
        return "viscous"
    return "mixed viscous+coulomb" if p < pv else "mixed viscous+quadratic"


def _regime_edges(omega0):
    """Amplitudes where the period exceeds T0 by the REGIME_PERIOD_RATIOS."""
    A = np.linspace(0.01, 3.0, 3000)
    ratio = 2.0 * ellipk(np.sin(A / 2.0) ** 2) / math.pi
    return tuple(float(np.interp(r, ratio, A)) for r in REGIME_PERIOD_RATIOS)


@dataclass(repr=False)
class DecayEnvelope:
    """Decay of the swing amplitude, measured from turning points, against a model.

    Attributes
    ----------
    equilibrium_rad : float
        Centre of the swing: median of the decay-corrected midpoints of successive
        turning points (amplitudes are measured from it).
    omega0_rad_s, period_law_rms_s : float
        omega0 of the rigid-pendulum period law fitted to the cycle periods, and the rms
        period residual.
    cycles : dict of ndarray
        Per cycle (turning point k to k + 2): ``time_s``, ``amplitude_rad`` (mean of the
        two), ``loss_rad``, ``log_decrement``, ``period_s``, ``record``.
    bands : list of dict
        Per amplitude band: cycles, mean amplitude, period, loss per cycle (mean, sd),
        log-decrement, and the model's loss and log-decrement for one cycle from rest at
        the band's mean amplitude.
    pieces : list of dict
        Per record: amplitude first -> last, exponent p (+- se) of loss = a A^p, the
        pure-law reference exponents and the indicated law; the model's p from its own
        turning points when given.
    regimes : dict
        ``small``, ``middle``, ``large`` (by period lengthening, REGIME_PERIOD_RATIOS):
        amplitude range, p, se, references and law.
    overall : dict
        The same over all cycles.
    model_parameters : dict
        The model compared with (empty when none).
    """

    equilibrium_rad: float
    omega0_rad_s: float
    period_law_rms_s: float
    cycles: dict
    bands: list
    pieces: list
    regimes: dict
    overall: dict
    model_parameters: dict = field(default_factory=dict)
    model_cycles: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready content (NaN as None)."""
        return _json(
            {
                "equilibrium_rad": self.equilibrium_rad,
                "omega0_rad_s": self.omega0_rad_s,
                "period_law_rms_s": self.period_law_rms_s,
                "n_cycles": int(self.cycles["amplitude_rad"].size),
                "bands": self.bands,
                "pieces": self.pieces,
                "regimes": self.regimes,
                "overall": self.overall,
                "model_parameters": self.model_parameters,
            }
        )

    def __repr__(self):
        laws = ", ".join(f"{k}: {v.get('law')}" for k, v in self.regimes.items())
        return (
            f"DecayEnvelope({self.cycles['amplitude_rad'].size} cycles, "
            f"omega0 {self.omega0_rad_s:.5f} rad/s, overall p {self.overall.get('p', math.nan):.2f}"
            f" ({self.overall.get('law')}); {laws})"
        )

    def plot(self, axes=None):
        """Loss per cycle and log-decrement against amplitude, data and model."""
        import matplotlib.pyplot as plt

        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(10, 4))
        c = self.cycles
        mc = self.model_cycles
        ax = axes[0]
        ax.loglog(c["amplitude_rad"], c["loss_rad"], ".", color="0.4", label="data cycles")
        if mc:
            ax.loglog(mc["amplitude_rad"], mc["loss_rad"], ".", color="C0", ms=3,
                      label="model cycles")  # fmt: skip
        bands = [b for b in self.bands if b["cycles"]]
        if bands and self.model_parameters:
            ax.loglog([b["mean_amplitude_rad"] for b in bands],
                      [b["model_loss_per_cycle_rad"] for b in bands], "s-", color="C3",
                      mfc="none", label="model, one cycle from rest")  # fmt: skip
        ax.set_xlabel("amplitude A [rad]")
        ax.set_ylabel("loss per cycle [rad]")
        ax.legend(fontsize=8)
        ax = axes[1]
        ax.semilogx(c["amplitude_rad"], c["log_decrement"], ".", color="0.4", label="data")
        if bands and self.model_parameters:
            ax.semilogx([b["mean_amplitude_rad"] for b in bands],
                        [b["model_log_decrement"] for b in bands], "s-", color="C3",
                        mfc="none", label="model")  # fmt: skip
        ax.set_xlabel("amplitude A [rad]")
        ax.set_ylabel("log-decrement per cycle [-]")
        ax.legend(fontsize=8)
        from matplotlib.ticker import NullFormatter, ScalarFormatter

        for ax in axes:  # plain numbers on the log axes
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(NullFormatter())
        axes[0].yaxis.set_major_formatter(ScalarFormatter())
        axes[0].yaxis.set_minor_formatter(NullFormatter())
        return axes


def _law_summary(A, loss, omega0, lo=None, hi=None):
    p, se, n = _power_fit(A, loss)
    ref = _reference_exponents(A, omega0) if math.isfinite(p) else {}
    out = {"cycles": n, "p": p, "p_stderr": se, "p_reference": ref}
    out["law"] = classify_decay(p, ref) if ref else None
    if lo is not None:
        out["amplitude_range_rad"] = [lo, hi]
    return out


def decay_envelope(
    records: Sequence[FlightData],
    model: dict | None = None,
    *,
    model_theta: Sequence | None = None,
    amplitude_bands_rad=AMPLITUDE_BANDS_RAD,
    coulomb_eps_rad_s: float | None = None,
) -> DecayEnvelope:
    """Loss per cycle, log-decrement and decay law of free-decay records.

    Parameters
    ----------
    records : sequence of FlightData
        Free-decay records; consecutive pieces are joined (:func:`join_consecutive`) so
        cycles spanning a cut count.
    model : dict, optional
        Model parameters (``omega0_rad_s``, ``c_per_s``, ...) to compare with: its loss
        and log-decrement for one cycle from rest at each band's mean amplitude.
    model_theta : sequence of ndarray, optional
        The model's simulated theta on each record's grid (same order as ``records``),
        for the model's own exponents per piece.
    amplitude_bands_rad : sequence of (lo, hi)
        Bands of the band table (a cycle belongs to the band of its mean amplitude).
    coulomb_eps_rad_s : float, optional
        Coulomb smoothing of ``model`` (see :class:`PendulumFamily`).

    Returns
    -------
    DecayEnvelope
    """
    records = list(records)
    joined = join_consecutive(records)
    tps = [turning_points(r.time_s, r.theta_rad) for r in joined]
    eq = _equilibrium([x for _, x in tps])
    parts = [_cycles(t, x, eq) for t, x in tps]
    cyc = _concat_cycles(parts)
    A, loss, T = cyc["amplitude_rad"], cyc["loss_rad"], cyc["T"]
    omega0, rms = period_law(A, T)
    if not math.isfinite(omega0) and model:
        omega0 = float(model["omega0_rad_s"])
    # Which input record each cycle starts in.
    rec_of = np.full(A.size, -1)
    for i, r in enumerate(records):
        inside = (cyc["time_s"] >= r.time_s[0]) & (cyc["time_s"] <= r.time_s[-1])
        rec_of[inside] = i
    names = [_name(r) for r in records]

    bands = []
    for lo, hi in amplitude_bands_rad:
        m = (A >= lo) & (A < hi)
        entry = {"band_rad": [lo, hi], "cycles": int(np.sum(m))}
        if np.any(m):
            entry.update(
                mean_amplitude_rad=float(np.mean(A[m])),
                period_s=float(np.mean(T[m])),
                loss_per_cycle_rad=float(np.mean(loss[m])),
                loss_sd_rad=float(np.std(loss[m], ddof=1)) if np.sum(m) > 1 else math.nan,
                log_decrement=float(np.mean(cyc["log_dec"][m])),
            )
            if model:
                ml, md, _ = loss_per_cycle_from_rest(
                    [entry["mean_amplitude_rad"]], model, coulomb_eps_rad_s=coulomb_eps_rad_s
                )
                entry["model_loss_per_cycle_rad"] = float(ml[0])
                entry["model_log_decrement"] = float(md[0])
        bands.append(entry)

    model_parts = []
    pieces = []
    for i, r in enumerate(records):
        m = rec_of == i
        tp_t, tp_x = turning_points(r.time_s, r.theta_rad)
        entry = {"record": names[i]}
        if tp_x.size:
            amps = np.abs(tp_x - eq)
            entry.update(amplitude_first_rad=float(amps[0]), amplitude_last_rad=float(amps[-1]))
        entry.update(_law_summary(A[m], loss[m], omega0))
        if np.any(m):
            entry["loss_per_cycle_rad"] = float(np.mean(loss[m]))
            entry["log_decrement"] = float(np.mean(cyc["log_dec"][m]))
        if model_theta is not None:
            mt, mx = turning_points(r.time_s, model_theta[i])
            mc = _cycles(mt, mx, _equilibrium([mx]))
            model_parts.append(mc)
            mp, mse, _ = _power_fit(mc["amplitude_rad"], mc["loss_rad"])
            entry["model_p"] = mp
            entry["model_p_stderr"] = mse
            entry["model_law"] = classify_decay(mp, entry.get("p_reference", {}))
            entry["model_loss_per_cycle_rad"] = (
                float(np.mean(mc["loss_rad"])) if mc["loss_rad"].size else math.nan
            )
        pieces.append(entry)

    regimes = {}
    if math.isfinite(omega0):
        small, large = _regime_edges(omega0)
        for key, lo, hi in (("small", 0.0, small), ("middle", small, large), ("large", large, 4.0)):
            m = (A >= lo) & (A < hi)
            if np.sum(m) >= 4:
                regimes[key] = _law_summary(A[m], loss[m], omega0, lo, hi)
    overall = _law_summary(A, loss, omega0) if math.isfinite(omega0) else {}
    cycles = {
        "time_s": cyc["time_s"],
        "amplitude_rad": A,
        "loss_rad": loss,
        "log_decrement": cyc["log_dec"],
        "period_s": T,
        "record": rec_of,
    }
    model_cycles = {}
    if model_parts:
        mc = _concat_cycles(model_parts)
        model_cycles = {"amplitude_rad": mc["amplitude_rad"], "loss_rad": mc["loss_rad"]}
    return DecayEnvelope(
        equilibrium_rad=eq,
        omega0_rad_s=omega0,
        period_law_rms_s=rms,
        cycles=cycles,
        bands=bands,
        pieces=pieces,
        regimes=regimes,
        overall=overall,
        model_parameters=dict(model or {}),
        model_cycles=model_cycles,
    )


# --------------------------------------------------------------------------- family
# start value, lower, upper (omega-relative bounds are set per problem)
_EXTRA = {
    "mu_rad_s2": (0.0, 0.0, None),
    "q_per_rad": (0.0, 0.0, 5.0),
    "theta_bias_rad": (0.0, -0.2, 0.2),
    "theta_delay_s": (0.0, None, None),
    "k3_per_rad2_s2": (0.0, None, None),
}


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
        self._eps_given = coulomb_eps_rad_s
        self._n_sub_given = steps_per_sample
        self.coulomb_eps_rad_s = coulomb_eps_rad_s
        self.steps_per_sample = steps_per_sample
        self.steps_per_sample_coulomb = steps_per_sample
        self.with_rate = outputs == "theta+rate"
        self.output_names = ("theta_rad", RATE) if self.with_rate else ("theta_rad",)
        self.dt_s = None
        self.max_delay_s = None
        self._last_envelope = None

    # ------------------------------------------------------------------ records
    def configure(self, records: Sequence[FlightData]) -> None:
        """Fix the numerical settings (outputs, Coulomb smoothing, step) for these records.

        Called by :meth:`check_records` with the training and holdout records together,
        so both sides are simulated by the same model.
        """
        records = list(records)
        self._check_record_types(records)
        dts = [_dt(r) for r in records]
        if max(dts) - min(dts) > 1e-6 * min(dts):
            listing = ", ".join(f"{_name(r)} ({d:g} s)" for r, d in zip(records, dts, strict=True))
            raise ValueError(f"records have different sampling intervals: {listing}; resample")
        self.dt_s = float(np.mean(dts))
        has_rate = all(_rate_column(r) is not None for r in records)
        if self.outputs == "theta+rate" and not has_rate:
            bad = next(r for r in records if _rate_column(r) is None)
            raise ValueError(f"{_name(bad)}: outputs='theta+rate' needs column {RATE}")
        self.with_rate = has_rate if self.outputs == "auto" else self.outputs == "theta+rate"
        self.output_names = ("theta_rad", RATE) if self.with_rate else ("theta_rad",)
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
        self.coulomb_eps_rad_s = self._eps_given or 0.05 * omega0 * a_min
        self.steps_per_sample = self._n_sub_given or _steps_per_sample(
            self.dt_s, omega0, None, a_max
        )
        self.steps_per_sample_coulomb = self._n_sub_given or _steps_per_sample(
            self.dt_s, omega0, self.coulomb_eps_rad_s, a_max
        )
        self.max_delay_s = max(0.05, 5.0 * self.dt_s)

    @staticmethod
    def _check_record_types(records):
        for r in records:
            if not (hasattr(r, "time_s") and hasattr(r, "theta_rad")):
                raise ValueError(f"{_name(r)}: a pendulum record needs time_s and theta_rad")
            t = np.asarray(r.time_s, dtype=float)
            if t.size < 8:
                raise ValueError(f"{_name(r)}: {t.size} samples; too short to fit")
            steps = np.diff(t)
            if np.max(np.abs(steps - np.median(steps))) > 1e-4 * np.median(steps):
                raise ValueError(f"{_name(r)}: non-uniform time step; resample first")

    def check_records(self, train, holdout):
        records = list(train) + list(holdout)
        self._check_record_types(records)
        for r in holdout:
            est = oscillation_periods(r.time_s, r.theta_rad)
            if not est.n_periods >= 3.0:
                raise ValueError(
                    f"{_name(r)}: holdout holds {est.n_periods:.1f} oscillation periods; "
                    "at least 3 are needed to score it"
                )
        for r in train:
            est = oscillation_periods(r.time_s, r.theta_rad)
            if not est.n_periods >= 1.0:
                raise ValueError(
                    f"{_name(r)}: training record holds {est.n_periods:.1f} oscillation "
                    "periods; at least 1 is needed"
                )
        self.configure(records)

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
            from ..identification.metrics import dominant_frequency_fft

            omega0 = (
                2.0
                * math.pi
                * dominant_frequency_fft(records[0].time_s, records[0].theta_rad, zero_pad=8)
            )
        return float(omega0), float(max(c, 0.0))

    def oscillation(self, record):
        """(time from the first sample, theta, theta_dot): the rate column or a smoothed
        derivative of theta (Savitzky-Golay over a twentieth of a period)."""
        from scipy.signal import savgol_filter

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
    def problem(self, records, effect=None, fixed=None) -> FitProblem:
        records = list(records)
        if self.dt_s is None:
            self.configure(records)
        members = effect.split("+") if effect else []
        for m in members:
            if m not in self.candidates:
                raise ValueError(f"effect: unknown effect {m!r} for the pendulum family")
            if RATE in self.candidates[m].requires and not self.with_rate:
                raise ValueError(
                    f"effect {m} needs column {RATE} fitted as an output (every record "
                    "must have it)"
                )
        extra = [n for m in members for n in self.candidates[m].shared]
        shared_names = list(_SHARED_BASE) + extra
        setups = [_Setup(r, self.with_rate) for r in records]
        omega_start, c_start = self._start_values(records)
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
                    a, b = -self.max_delay_s, self.max_delay_s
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
        per_record = list(names[n_shared:])
        names = tuple(names)
        p0 = np.array(p0, dtype=float)
        lo = np.array(lo, dtype=float)
        hi = np.array(hi, dtype=float)

        z = np.vstack([su.z for su in setups])
        slices, row = [], 0
        for su in setups:
            slices.append(slice(row, row + su.n))
            row += su.n
        n_y = z.shape[1]
        delayed = "theta_delay_s" in extra
        margin = int(math.ceil(self.max_delay_s / self.dt_s)) + 2 if delayed else 0
        eps = float(self.coulomb_eps_rad_s)
        n_sub = int(
            self.steps_per_sample_coulomb if "mu_rad_s2" in extra else self.steps_per_sample
        )
        dt = float(self.dt_s)

        def shared_matrix(P):
            """(B, n_shared_all) values of the shared parameters, in shared_names order."""
            if fixed is None:
                return P[:, :n_shared]
            vals = np.array([float(fixed[n]) for n in shared_names])
            return np.tile(vals, (P.shape[0], 1))

        col = {n: j for j, n in enumerate(shared_names)}

        def q_rows(S):
            Q = np.zeros((S.shape[0], PK.N_Q))
            Q[:, PK.Q_OMEGA0] = S[:, col["omega0_rad_s"]]
            Q[:, PK.Q_C] = S[:, col["c_per_s"]]
            if "mu_rad_s2" in col:
                Q[:, PK.Q_MU] = S[:, col["mu_rad_s2"]]
            if "q_per_rad" in col:
                Q[:, PK.Q_Q] = S[:, col["q_per_rad"]]
            if "k3_per_rad2_s2" in col:
                Q[:, PK.Q_K3] = S[:, col["k3_per_rad2_s2"]]
            Q[:, PK.Q_EPS] = eps
            return Q

        n_long = max(su.n for su in setups)

        def model_batch(P):
            P = np.atleast_2d(np.asarray(P, dtype=float))
            B = P.shape[0]
            S = shared_matrix(P)
            n_s = S.shape[1]
            # Only the shared columns and a record's own ones change its outputs: simulate
            # each distinct combination once (most finite-difference rows perturb another
            # record's initial state), all records in one batch.
            keys, inverses, offsets = [], [], [0]
            for i in range(len(setups)):
                uniq, inverse = np.unique(
                    np.column_stack([S, P[:, ic_cols[i]]]), axis=0, return_inverse=True
                )
                keys.append(uniq)
                inverses.append(np.ravel(inverse))
                offsets.append(offsets[-1] + uniq.shape[0])
            rows = np.vstack(keys)
            traj_all = PK.simulate_batch(
                rows[:, n_s:], q_rows(rows[:, :n_s]), dt / n_sub, n_sub, n_long + margin, margin
            )
            Y = np.empty((B, z.shape[0], n_y))
            for i, su in enumerate(setups):
                uniq = keys[i]
                traj = traj_all[offsets[i] : offsets[i + 1], : su.n + 2 * margin]
                if delayed:
                    theta = _hermite_delay(traj, uniq[:, col["theta_delay_s"]], dt, margin, su.n)
                else:
                    theta = traj[:, margin : margin + su.n, 0]
                if "theta_bias_rad" in col:
                    theta = theta + uniq[:, col["theta_bias_rad"]][:, None]
                out = np.empty((uniq.shape[0], su.n, n_y))
                out[:, :, 0] = theta
                if n_y > 1:
                    out[:, :, 1] = traj[:, margin : margin + su.n, 1]
                Y[:, slices[i], :] = out[inverses[i]]
            return Y

        def decode(p):
            S = shared_matrix(np.atleast_2d(np.asarray(p, dtype=float)))[0]
            return {n: float(v) for n, v in zip(shared_names, S, strict=True)}

        return FitProblem(
            names=names,
            p0=p0,
            lower=lo,
            upper=hi,
            model_batch=model_batch,
            z=z,
            slices=slices,
            per_record=per_record,
            decode=decode,
            output_names=self.output_names,
        )

    def score_fixed(self, records, parameters: dict, effect: str | None = None):
        """Gap of a model with fixed shared parameters, each record's initial state estimated.

        The engine's holdout scoring, for any parameter set (e.g. published values).

        Parameters
        ----------
        records : sequence of FlightData
        parameters : dict
            ``omega0_rad_s``, ``c_per_s`` and the extras of ``effect``.
        effect : str, optional
            Candidate (or pair ``"a+b"``) the parameters belong to.

        Returns
        -------
        gap : float
        problem : FitProblem
        fit : OutputErrorResult
        """
        from .engine import gap

        records = list(records)
        if self.dt_s is None:
            self.configure(records)
        prob = self.problem(records, effect=effect, fixed=dict(parameters))
        fit = prob.fit(**self.estimator_settings)
        return gap(prob.z, fit.y_fit, prob.slices), prob, fit

    # ------------------------------------------------------------------ residual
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
            coulomb_eps_rad_s=self.coulomb_eps_rad_s,
        )
        self._last_envelope = env
        out = env.to_dict()
        # Where the baseline's theta residual lies, by band and piece, on each side.
        resid = {}
        for side, recs, prob, res in (
            ("train", train, bprob, bres),
            ("holdout", holdout, hprob, hres),
        ):
            per_band = {}
            per_piece = []
            for r, sl in zip(recs, prob.slices, strict=True):
                v = res.residuals[sl, 0]
                per_piece.append(
                    {"record": _name(r), "theta_rms_rad": float(np.sqrt(np.mean(v**2)))}
                )
                amp = _local_amplitude(r, env.equilibrium_rad)
                for lo_b, hi_b in self.amplitude_bands_rad:
                    m = (amp >= lo_b) & (amp < hi_b)
                    if np.any(m):
                        acc = per_band.setdefault((lo_b, hi_b), [0.0, 0])
                        acc[0] += float(np.sum(v[m] ** 2))
                        acc[1] += int(np.sum(m))
            resid[side] = {"pieces": per_piece, "bands": per_band}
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

    def suggest_terms(self, records, result):
        """What the residual looks like: the decay law by amplitude regime (from the last
        decay envelope) and a sparse regression of the worst-fitted record's theta
        residual (STLSQ)."""
        from .sparse import suggest_terms

        notes = []
        env = getattr(self, "_last_envelope", None)
        if env is not None:
            for key, reg in env.regimes.items():
                if reg.get("law"):
                    lo, hi = reg["amplitude_range_rad"]
                    notes.append(
                        f"decay law, {key} amplitudes ({lo:.2f}-{min(hi, 3.14):.2f} rad): "
                        f"{reg['law']} (p = {reg['p']:.2f} +- {reg['p_stderr']:.2f}; pure "
                        f"laws: Coulomb {reg['p_reference']['coulomb']:.2f}, viscous "
                        f"{reg['p_reference']['viscous']:.2f}, quadratic "
                        f"{reg['p_reference']['quadratic']:.2f})"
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


def _hermite_delay(traj, delays, dt, margin, n):
    """theta(t_k - tau) by cubic Hermite interpolation of the simulated (theta, rate)."""
    k = np.arange(n)
    out = np.empty((traj.shape[0], n))
    for b in range(traj.shape[0]):
        s = k + margin - delays[b] / dt
        j = np.clip(np.floor(s).astype(int), 0, traj.shape[1] - 2)
        u = s - j
        th0, th1 = traj[b, j, 0], traj[b, j + 1, 0]
        w0, w1 = traj[b, j, 1] * dt, traj[b, j + 1, 1] * dt
        u2, u3 = u * u, u * u * u
        out[b] = (
            (2 * u3 - 3 * u2 + 1) * th0
            + (u3 - 2 * u2 + u) * w0
            + (-2 * u3 + 3 * u2) * th1
            + (u3 - u2) * w1
        )
    return out
