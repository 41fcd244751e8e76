"""Where a free swing begins, and whether a record holds enough of it.

A laboratory free-decay record often starts before the swing is free: the pendulum is
held at its release angle, or the hand that lets go still brakes or pushes it during the
first half swing. From its first turning point on, a free swing is fixed by the turning
point itself (the angle there, at zero rate) and the pendulum's parameters, which the
later turning points give (the period law of the rigid pendulum and the log-decrement).
:func:`free_swing_start` runs that free pendulum backwards in time from the first turning
point over the samples before it; where the record leaves the free run by more than a
tolerance, the part before the turning point is not a free swing and the fit starts at
the turning point. Nothing here assumes a rig: every number comes from the record.

A record is diagnosable when its free part holds at least :data:`MIN_TURNING_POINTS`
turning points (one full cycle ``A_k -> A_(k+2)`` between the outer two, about 1.5
periods of swing): the period and the decay of the amplitude are then measured within
the record.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares

from .decay import _cycles
from .dynamics import period_law, simulate_pendulum
from .records import _equilibrium, turning_points

__all__ = ["MIN_TURNING_POINTS", "FreeStart", "free_swing_start", "swing_period_s"]

#: Turning points of free swing a record must hold (about 1.5 periods).
MIN_TURNING_POINTS = 3


class FreeStart(NamedTuple):
    """Where the free swing of a record begins.

    Attributes
    ----------
    index : int
        First sample of the free swing (0: the record is free from its first sample).
    turning_point_s : float
        Time of the turning point the free swing starts at (the record's first one
        when it is free from its start; NaN without one).
    deviation_rad : float
        Largest distance of the samples before the record's first turning point from
        the free run backwards from it (NaN when it could not be checked).
    tolerance_rad : float
        The distance allowed: ``max(6 sigma, tolerance_fraction A)`` with ``sigma`` the
        record's noise and ``A`` the amplitude at the turning point (the largest of a
        few dozen noise samples reaches 3 sigma; the fitted run's own error adds to it
        on a small swing).
    """

    index: int
    turning_point_s: float
    deviation_rad: float
    tolerance_rad: float


def _noise_rad(theta) -> float:
    """Noise of a smooth signal: robust scale of its third differences (variance 20 s^2)."""
    d3 = np.diff(np.asarray(theta, dtype=float), n=3)
    if d3.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(d3 - np.median(d3))) / math.sqrt(20.0))


def _free_parameters(tp_t, tp_x, equilibrium):
    """omega0 (period law) and viscous c (median log-decrement) from turning points."""
    cyc = _cycles(tp_t, tp_x, equilibrium)
    if cyc["T"].size:
        A, T, d = cyc["amplitude_rad"], cyc["T"], cyc["log_dec"]
    else:  # two turning points: one half swing
        A = np.array([0.5 * np.sum(np.abs(tp_x[:2] - equilibrium))])
        T, d = np.array([2.0 * (tp_t[1] - tp_t[0])]), np.array([math.nan])
    omega0, _ = period_law(A, T)
    ok = np.isfinite(d)
    c = 2.0 * float(np.median(d[ok])) / float(np.median(T)) if np.any(ok) else 0.0
    return omega0, max(c, 0.0)


def _run_from_turning_point(tau_s, theta_tp, omega0, c, dt):
    """Free run from rest at ``theta_tp`` (about the centre), sampled ``tau_s`` (>= 0)
    after the turning point (forwards for c > 0, backwards in time for c < 0: going back,
    damping feeds energy in)."""
    s = np.arange(0.0, float(np.max(tau_s)) + 2.0 * dt, dt / 4.0)
    theta, _ = simulate_pendulum(s, theta_tp, 0.0, omega0, c)
    return np.interp(tau_s, s, theta)


def _refine(t, theta, tp_t, tp_x, equilibrium, omega0, c):
    """omega0, c, the turning point's angle and its time fitted to the free swing after
    the first turning point (up to two cycles). The period law over a cycle whose
    amplitude falls is biased where the period depends steeply on the amplitude (large
    swings), and a turning point's time from a parabola through a few noisy samples is
    off by milliseconds; at a peak rate of 2 omega0 sin(A/2) either is a few hundredths
    of a radian."""
    period = 2.0 * math.pi / omega0
    shift = 0.1 * period
    end = tp_t[min(4, tp_t.size - 1)]
    m = (t >= tp_t[0] + shift) & (t <= end)
    x0 = np.array([omega0, c, float(tp_x[0]) - equilibrium, 0.0])
    if np.sum(m) < 8:
        return x0
    data, dt = theta[m] - equilibrium, float(t[1] - t[0])

    def residual(p):
        return _run_from_turning_point(t[m] - tp_t[0] - p[3], p[2], p[0], p[1], dt) - data

    lo = [0.5 * omega0, 0.0, x0[2] - 0.1 * abs(x0[2]) - 1e-3, -shift]
    hi = [2.0 * omega0, max(2.0 * omega0, 1.0), x0[2] + 0.1 * abs(x0[2]) + 1e-3, shift]
    fit = least_squares(
        residual, np.clip(x0, lo, hi), bounds=(lo, hi), x_scale="jac", ftol=1e-6, xtol=1e-6
    )
    return fit.x


def swing_period_s(record) -> float:
    """The record's own swing period at its start, s: the first full cycle between
    turning points (twice the first half swing with only two, twice the median spacing
    of the passes through the centre with fewer).

    Examples
    --------
    >>> import numpy as np
    >>> from pendctl.flightdata import FlightData
    >>> t = np.arange(0.0, 1.0, 0.01)
    >>> round(swing_period_s(FlightData(time_s=t, theta_rad=np.cos(2 * np.pi * t / 0.8))), 3)
    0.8
    """
    t = np.asarray(record.time_s, dtype=float)
    x = np.asarray(record.theta_rad, dtype=float)
    tp_t, _ = turning_points(t, x)
    if tp_t.size >= 3:
        return float(tp_t[2] - tp_t[0])
    if tp_t.size == 2:
        return float(2.0 * (tp_t[1] - tp_t[0]))
    xc = x - 0.5 * (np.max(x) + np.min(x))
    i = np.flatnonzero(np.signbit(xc[:-1]) != np.signbit(xc[1:]))
    if i.size >= 2:
        passes = t[i] - xc[i] * (t[i + 1] - t[i]) / (xc[i + 1] - xc[i])
        return float(2.0 * np.median(np.diff(passes)))
    return math.nan


def free_swing_start(record, *, tolerance_fraction: float = 0.03, max_checks: int = 4) -> FreeStart:
    """First sample of a record's free swing (module notes).

    Parameters
    ----------
    record : FlightData
        Uniformly sampled ``time_s`` and ``theta_rad`` (from hanging down).
    tolerance_fraction : float
        Distance from the backward free run, as a fraction of the amplitude at the first
        turning point, beyond which the samples before it count as not free (3 %: the
        backward run's own error from omega0 and c estimated on a few cycles is a few
        tenths of a per cent of the amplitude over half a swing).
    max_checks : int
        A "turning point" inside a hold at the release angle is no release: the check
        is repeated from each turning point found, at most this many times.

    Returns
    -------
    FreeStart

    Examples
    --------
    A swing held at 1.2 rad for 0.3 s and then released is not free before its first
    turning point, half a period T(1.2 rad) = 4 K(sin^2 0.6) / omega0 = 0.987 s after
    the release; the same swing released at the first sample is free.

    >>> import numpy as np
    >>> from pendctl.flightdata import FlightData
    >>> t = np.arange(0.0, 4.0, 0.01)
    >>> theta, _ = simulate_pendulum(t, 1.2, 0.0, 7.0, 0.05)
    >>> held = np.concatenate([np.full(30, 1.2), theta[:-30]])
    >>> free_swing_start(FlightData(time_s=t, theta_rad=theta)).index
    0
    >>> fs = free_swing_start(FlightData(time_s=t, theta_rad=held))
    >>> fs.index, round(float(fs.turning_point_s), 2)
    (80, 0.79)
    """
    t = np.asarray(record.time_s, dtype=float)
    theta = np.asarray(record.theta_rad, dtype=float)
    first = _check_free(t, theta, tolerance_fraction)
    index, turn = first.index, first.turning_point_s
    # A turning point found inside a hold is no release: check again from there on.
    for _ in range(max_checks - 1):
        if index == 0:
            break
        again = _check_free(t[index:], theta[index:], tolerance_fraction)
        if again.index == 0:
            break
        index, turn = index + again.index, again.turning_point_s
    return first._replace(index=index, turning_point_s=turn)


def _check_free(t, theta, tolerance_fraction) -> FreeStart:
    """One check: are the samples before the first turning point a free swing?"""
    tp_t, tp_x = turning_points(t, theta)
    if tp_t.size < 2:
        first = float(tp_t[0]) if tp_t.size else math.nan
        return FreeStart(0, first, math.nan, math.nan)
    eq = _equilibrium([tp_x])
    omega0, c = _free_parameters(tp_t, tp_x, eq)
    amplitude = abs(float(tp_x[0]) - eq)
    tol = max(6.0 * _noise_rad(theta), tolerance_fraction * amplitude)
    if not (math.isfinite(omega0) and omega0 > 0) or not np.any(t < tp_t[0]):
        return FreeStart(0, float(tp_t[0]), math.nan, tol)
    omega0, c, theta_tp, shift = _refine(t, theta, tp_t, tp_x, eq, omega0, c)
    t_tp = float(tp_t[0] + shift)
    before = np.flatnonzero(t < t_tp)
    if before.size == 0:
        return FreeStart(0, t_tp, math.nan, tol)
    dt = float((t[-1] - t[0]) / (t.size - 1))
    model = eq + _run_from_turning_point(t_tp - t[before], theta_tp, omega0, -c, dt)
    deviation = float(np.max(np.abs(theta[before] - model)))
    index = 0 if deviation <= tol else int(np.searchsorted(t, t_tp))
    return FreeStart(index, t_tp, deviation, tol)
