"""The sampling policy of flight files: uniform, jittered, gapped and offset clocks.

A record's clock is judged by its steps against their median (docs/flight-data.md,
"Time base"):

- **uniform**: every step within the tolerance of the median, the tolerance being the
  larger of ``UNIFORM_RTOL`` of the median step, the printed precision of the stamps
  (two stamps rounded to ``q`` differ from their true step by up to ``q``) and a few
  float64 spacings of the largest stamp, and every stamp on the uniform grid through
  the first and last stamp (within its rounding, or ``GRID_RTOL`` of a step). Stamps
  that deviate within that tolerance are replaced by the grid.
- **jittered**: every step within ``JITTER_MAX`` (relative) of the median but some
  beyond the tolerance (or the stamps drifting off the grid), as a free-running logger
  clock (50-52 ms steps): the record is resampled onto its median step with a one-line
  warning stating the jitter.
- otherwise a **gap** (a step above ``1 + JITTER_MAX`` times the median), a misplaced
  stamp (below ``1 - JITTER_MAX``), a duplicated or a reversed stamp is an error naming
  the line, unless the caller asks for resampling onto a step of their choice.

A clock that starts more than ``OFFSET_STEPS`` steps after zero (UNIX-epoch or GPS
time stamps) is made relative to its first sample; the offset is recorded.

Examples
--------
>>> import numpy as np
>>> t = 1.7e9 + np.round(np.arange(3001) / 30.0, 6)  # UNIX time, 30 Hz, 6 decimals
>>> base = judge_clock(t, np.arange(2, 3003), "f.csv", quanta_s=1e-6)
>>> base.kind, round(base.offset_s), round(base.dt_s, 8), float(base.time_s[0])
('uniform', 1700000000, 0.03333333, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import FlightDataError
from .units import TIME

__all__ = [
    "UNIFORM_RTOL",
    "JITTER_MAX",
    "OFFSET_STEPS",
    "GRID_RTOL",
    "ClockJudgement",
    "judge_clock",
    "printed_quantum",
    "stamp_quanta",
    "sort_and_merge",
    "relative_clock",
    "common_clock",
]

#: Allowed relative deviation of a time step from the median step (beyond the printed
#: precision of the stamps).
UNIFORM_RTOL = 1e-4
#: A stamp within this fraction of a step of the uniform grid is on it.
GRID_RTOL = 0.01
#: Largest relative deviation of a step from the median that counts as clock jitter.
JITTER_MAX = 0.25
#: Records of one analysis whose steps differ by less than this (relative) are put on one.
COMMON_STEP_RTOL = 0.1
#: A clock starting this many median steps after zero is made relative.
OFFSET_STEPS = 1e6


@dataclass(frozen=True)
class ClockJudgement:
    """The verdict on a record's clock.

    Attributes
    ----------
    kind : {"uniform", "jittered"}
        Uniform (possibly regularised within the tolerance) or jittered (to be resampled
        onto ``dt_s``).
    time_s : ndarray
        The stamps, relative when an offset was removed, regularised when uniform.
    dt_s : float
        The uniform step (uniform) or the median step (jittered), s.
    offset_s : float
        The offset removed from the stamps (0 when none).
    jitter : float
        Largest relative deviation of a step from the median.
    notes : tuple of str
        What was done to the clock, one line each.
    """

    kind: str
    time_s: np.ndarray
    dt_s: float
    offset_s: float
    jitter: float
    notes: tuple


def printed_quantum(cells) -> tuple[str, float]:
    """How the stamps were printed, from a sample of their cells: (form, size).

    ``("fixed", q)``: every cell has the same number of decimals (``%.6f``), rounding
    quantum q s; ``("significant", S)``: at most S <= 12 significant digits (``%g``), the
    quantum grows with the stamp; ``("exact", 0.0)``: printed to full precision.

    Examples
    --------
    >>> printed_quantum(["0.033333", "12.500000"]), printed_quantum(["0.0333333", "100.033"])
    (('fixed', 1e-06), ('significant', 6))
    """
    decimals, digits = set(), 0
    for cell in cells:
        mantissa, _, exponent = cell.strip().lower().partition("e")
        if exponent:
            decimals.add(None)
        decimals.add(len(mantissa.partition(".")[2]))
        digits = max(digits, len(mantissa.lstrip("+-").replace(".", "").lstrip("0")))
    if len(decimals) == 1 and None not in decimals:
        return "fixed", 10.0 ** -decimals.pop()
    if 0 < digits <= 12:
        return "significant", digits
    return "exact", 0.0


def stamp_quanta(time_s, printed) -> np.ndarray:
    """Rounding quantum of each stamp, s, for the printing form of :func:`printed_quantum`."""
    form, size = printed
    t = np.abs(np.asarray(time_s, dtype=float))
    if form == "fixed":
        return np.full(t.shape, float(size))
    if form == "significant":
        with np.errstate(divide="ignore"):
            power = np.floor(np.log10(np.where(t > 0.0, t, 1.0)))
        return np.where(t > 0.0, 10.0 ** (power - size + 1), 0.0)
    return np.zeros(t.shape)


def judge_clock(time_s, lines, label: str, *, quanta_s=0.0) -> ClockJudgement:
    """Judge the clock of a record (module docstring); raise on a gap or a bad stamp.

    Parameters
    ----------
    time_s : ndarray
        Stamps as read, s (at least two).
    lines : sequence of int
        File line of each stamp, for the messages.
    label : str
        The file, for the messages.
    quanta_s : float or ndarray
        Rounding quantum of each stamp (:func:`stamp_quanta`), s.

    Raises
    ------
    FlightDataError
        Naming the line of the first duplicated or reversed stamp, or the lines of the
        steps beyond the jitter band.
    """
    t = np.asarray(time_s, dtype=float)
    steps = np.diff(t)
    _check_increasing(t, steps, lines, label)
    median = float(np.median(steps))
    deviation = np.abs(steps - median)
    jitter = float(deviation.max() / median)
    quanta = np.broadcast_to(np.asarray(quanta_s, dtype=float), t.shape)
    tolerance = np.maximum(
        max(UNIFORM_RTOL * median, 8.0 * float(np.spacing(np.abs(t).max()))),
        0.505 * (quanta[1:] + quanta[:-1]),
    )
    offset, notes = relative_clock(t, median)
    if offset:
        t = t - offset
    if np.all(deviation <= tolerance):
        grid = _uniform_grid(t, quanta, median)
        if grid is not None:
            if np.ptp(steps) > 1e-9 * median:
                notes += (
                    f"time stamps regularised onto a uniform grid (steps off the median by "
                    f"up to {deviation.max():.3g} s, within the printed precision)",
                )
                t = grid
            dt = float((t[-1] - t[0]) / (t.size - 1))
            return ClockJudgement("uniform", t, dt, offset, jitter, notes)
    off = np.flatnonzero(deviation > JITTER_MAX * median)
    if off.size == 0:
        notes += (
            f"clock jitter: steps {steps.min():.6g}-{steps.max():.6g} s "
            f"(+-{100 * jitter:.3g} % of the median {median:.6g} s); resampled onto the "
            "median step",
        )
        return ClockJudgement("jittered", t, median, offset, jitter, notes)
    named = ", ".join(str(lines[k + 1]) for k in off[:5])
    more = f" (+{off.size - 5} more)" if off.size > 5 else ""
    worst = int(off[np.argmax(deviation[off])])
    what = "a gap" if steps[worst] > median else "a misplaced stamp"
    raise FlightDataError(
        f"{label}: lines {named}{more}, column '{TIME}': non-uniform time step, {what} "
        f"(median {median:.6g} s, {steps[worst]:.6g} s before line {lines[worst + 1]}); "
        "ask for resampling (--resample DT, resample_dt_s) or fix the file"
    )


def _uniform_grid(t, quanta, median: float):
    """The uniform grid through the first and last stamp, if every stamp is on it.

    A stamp is on the grid when it is within its own rounding plus that of the end
    stamps (printed precision), or within ``GRID_RTOL`` of a step: steps that each pass
    the tolerance can still add up to a drift (a jittered clock printed in whole
    milliseconds), and then the stamps, not the grid, say when the samples were taken.
    """
    count = t.size
    grid = t[0] + (t[-1] - t[0]) / (count - 1) * np.arange(count)
    grid[-1] = t[-1]
    allowed = np.maximum(
        0.505 * (quanta + max(quanta[0], quanta[-1])), GRID_RTOL * median
    ) + 8.0 * float(np.spacing(np.abs(t).max()))
    return grid if np.all(np.abs(t - grid) <= allowed) else None


def _check_increasing(t, steps, lines, label: str) -> None:
    backwards = np.flatnonzero(~(steps > 0.0))
    if backwards.size:
        k = int(backwards[0]) + 1
        what = "duplicated stamp" if steps[k - 1] == 0.0 else "reversed stamp"
        raise FlightDataError(
            f"{label}: line {lines[k]}, column '{TIME}': time not increasing, {what} "
            f"({t[k]!r} after {t[k - 1]!r} on line {lines[k - 1]}); ask for resampling "
            "(--resample DT, resample_dt_s) to sort and merge, or fix the file"
        )


def relative_clock(t, median: float | None = None) -> tuple[float, tuple]:
    """The offset of an epoch-like clock (0 for a clock near zero) and its note."""
    median = float(np.median(np.diff(t))) if median is None else median
    if not abs(t[0]) > OFFSET_STEPS * median:
        return 0.0, ()
    offset = float(t[0])
    return offset, (f"time made relative to the first stamp {offset!r} s (offset clock)",)


def sort_and_merge(time_s, columns: dict, where: str = "time_s") -> tuple[np.ndarray, dict, tuple]:
    """Stamps sorted, duplicated stamps merged (their rows averaged), for resampling.

    Examples
    --------
    >>> t, cols, notes = sort_and_merge(np.array([0.0, 2.0, 1.0, 1.0]),
    ...                                 {"x": np.array([0.0, 2.0, 1.0, 3.0])})
    >>> t.tolist(), cols["x"].tolist(), len(notes)
    ([0.0, 1.0, 2.0], [0.0, 2.0, 2.0], 2)
    """
    t = np.asarray(time_s, dtype=float)
    notes = ()
    if np.all(np.diff(t) > 0.0):
        return t, columns, notes
    order = np.argsort(t, kind="stable")
    if np.any(np.diff(order) < 0):
        notes += (f"{int(np.sum(np.diff(t) < 0))} reversed stamp(s) sorted before resampling",)
    unique, inverse, counts = np.unique(t[order], return_inverse=True, return_counts=True)
    merged = {}
    for name, values in columns.items():
        v = np.asarray(values, dtype=float)[order]
        merged[name] = np.bincount(inverse, weights=v) / counts
    if unique.size < t.size:
        notes += (f"{t.size - unique.size} duplicated stamp(s) merged (rows averaged)",)
    if unique.size < 2:
        raise FlightDataError(f"{where}: fewer than two distinct stamps")
    return unique, merged, notes


def describe_rate(dt_s: float) -> str:
    """``'0.1 s (10 Hz)'``: a step and its rate for messages."""
    rate = 1.0 / dt_s if dt_s > 0 and math.isfinite(dt_s) else float("nan")
    return f"{dt_s:.6g} s ({rate:.4g} Hz)"


def common_clock(train, holdout, *, rtol: float = COMMON_STEP_RTOL) -> tuple:
    """The records of one analysis on one uniform step: ``(train, holdout, notes)``.

    The file reader judges a clock as it reads it (:func:`judge_clock`); a record made in
    memory keeps the stamps it was given. Here each record's steps are judged the same
    way: within ``UNIFORM_RTOL`` of their median the record is kept; a jittered clock
    (every step within ``JITTER_MAX`` of the median) is resampled linearly onto its
    median step; a larger step (a gap) or a smaller one (a misplaced stamp) is refused,
    naming the record and the sample. Records whose steps then differ by less than
    ``rtol`` are resampled onto the smallest, so one simulation grid serves them all;
    steps further apart are left for the caller to refuse. ``notes``: one line per
    record changed.

    Examples
    --------
    >>> import numpy as np
    >>> from pendctl.flightdata import FlightData
    >>> rng = np.random.default_rng(0)
    >>> t = np.arange(200) * 0.05 + rng.uniform(-0.002, 0.002, 200)  # a free-running logger
    >>> logged = FlightData(time_s=t, theta_rad=np.sin(t), name="logger")
    >>> kept = FlightData(time_s=np.arange(200) * 0.05, theta_rad=np.sin(np.arange(200) * 0.05))
    >>> train, holdout, notes = common_clock([logged], [kept])
    >>> round(float(np.ptp(np.diff(train[0].time_s))), 12), train[0].dt_s == holdout[0].dt_s
    (0.0, True)
    >>> [note[:28] for note in notes]  # the jittered clock, then the other onto its step
    ['logger: clock jitter (steps ', 'record: resampled (linearly)']
    """
    notes = []

    def regular(record):
        t = np.asarray(record.time_s, dtype=float)
        steps = np.diff(t)
        median = float(np.median(steps))
        deviation = np.abs(steps - median)
        if deviation.max() <= UNIFORM_RTOL * median:
            return record
        name = getattr(record, "name", None) or "record"
        worst = int(np.argmax(deviation))
        if deviation[worst] > JITTER_MAX * median:
            what = "a gap" if steps[worst] > median else "a misplaced stamp"
            raise ValueError(
                f"{name}: non-uniform time step at sample {worst + 1} ({steps[worst]:.6g} s "
                f"against the median {median:.6g} s), {what}; resample the record "
                "(FlightData.resample) or split it there"
            )
        notes.append(
            f"{name}: clock jitter (steps {steps.min():.6g}-{steps.max():.6g} s, +-"
            f"{100 * deviation.max() / median:.3g} % of the median); resampled (linearly) "
            f"onto the median step {median:.6g} s"
        )
        return record.resample(median)

    train, holdout = [regular(r) for r in train], [regular(r) for r in holdout]
    dts = [r.dt_s for r in train + holdout]
    lo, hi = min(dts), max(dts)
    if hi - lo <= 1e-6 * lo or hi > (1.0 + rtol) * lo:
        return train, holdout, notes  # one step already, or a real difference

    def common(r):
        if r.dt_s - lo <= 1e-6 * lo:
            return r
        notes.append(
            f"{getattr(r, 'name', None) or 'record'}: resampled (linearly) from its step "
            f"{r.dt_s:.6g} s onto the common step {lo:.6g} s of the records"
        )
        return r.resample(lo)

    return [common(r) for r in train], [common(r) for r in holdout], notes
