"""Free-decay records: joining consecutive pieces, turning points, the swing's centre and
its local amplitude."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ...flightdata import FlightData, oscillation_periods
from .candidates import RATE

__all__ = ["join_consecutive", "turning_points"]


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
