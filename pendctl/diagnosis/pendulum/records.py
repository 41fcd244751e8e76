"""Free-decay records: joining consecutive pieces, turning points, the swing's centre and
its local amplitude."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...core.oscillation import turning_points
from ...flightdata import FlightData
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
