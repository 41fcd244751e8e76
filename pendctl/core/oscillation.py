"""Oscillation metrics of a sampled signal: zero crossings, periods, amplitude, turning points.

One estimator per concept; where two functions estimate a period they measure different
things and both are used:

* :func:`oscillation_period` -- the **mean period** of a record, ``(t_last - t_first) /
  (n - 1)`` over the interpolated upward zero crossings (no dead band). This is the period
  of docs/cli.md; :func:`fundamental_frequency` is its inverse and
  :func:`oscillation_amplitude` works over the same whole periods.
* :func:`oscillation_periods` -- the **median of the per-cycle periods** (spacings of
  same-direction crossings with a hysteresis band) and the number of periods in the
  record. It is robust to noise around zero and to a single bad cycle, and is what the
  flight-data checks (at least N periods in a record) and the identification horizon
  use.
* :func:`dominant_frequency_fft` -- the frequency of the largest spectral peak; for noisy
  or multi-harmonic signals where zero crossings are unreliable.
* :func:`turning_points` -- time and angle of every extremum (one per half swing), from
  which per-cycle periods and amplitude decay are measured.

Definitions (docs/cli.md):

* **amplitude** of an oscillation: half the peak-to-peak of theta over whole periods
  after the transient, i.e. between the first and the last upward zero crossing at or
  after ``t_start_s``;
* **period**: mean spacing of the upward zero crossings, each located by linear
  interpolation between samples; the fundamental frequency is ``1 / period``.

Crossings are taken of theta minus its mean over the analysed whole periods, so a
small offset (sensor bias, asymmetric rigging) does not bias the period. With fewer
than two upward crossings there is no whole period: the functions return NaN and do
not raise.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0.0, 60.0, 0.01)
>>> theta = 0.02 + 0.3 * np.sin(2 * np.pi * t / 7.5)
>>> round(oscillation_amplitude(t, theta), 6), round(oscillation_period(t, theta), 6)
(0.3, 7.5)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .arguments import renamed_arguments

__all__ = [
    "upward_zero_crossings",
    "oscillation_amplitude",
    "oscillation_period",
    "fundamental_frequency",
    "dominant_frequency_fft",
    "PeriodEstimate",
    "oscillation_periods",
    "turning_points",
]


def _window(t, theta, t_start_s):
    t = np.asarray(t, dtype=float)
    theta = np.asarray(theta, dtype=float)
    if t.ndim != 1 or theta.shape != t.shape:
        raise ValueError(f"theta: expected the shape of t {t.shape}, got {theta.shape}")
    if t.size > 1 and np.any(np.diff(t) <= 0.0):
        raise ValueError("t: sample times must be strictly increasing")
    if t_start_s is not None:
        keep = t >= float(t_start_s)
        t, theta = t[keep], theta[keep]
    return t, theta


def _crossings(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Interpolated times where ``x`` goes from negative to non-negative."""
    idx = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
    frac = x[idx] / (x[idx] - x[idx + 1])
    return t[idx] + frac * (t[idx + 1] - t[idx])


@renamed_arguments(t_start="t_start_s")
def upward_zero_crossings(t, theta, t_start_s=None) -> tuple[np.ndarray, float]:
    """Upward zero crossings of ``theta - mean`` and that mean.

    The mean is taken over the samples between the first and last crossing (whole
    periods); it starts from the mean of the whole window and is refined once.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), strictly increasing.
    theta : array_like, shape (N,)
        Signal (e.g. swing angle, rad).
    t_start_s : float, optional
        Ignore samples before this time (s), e.g. the transient.

    Returns
    -------
    crossings_s : numpy.ndarray
        Crossing times (s); may be empty.
    mean : float
        The level that was removed (NaN for an empty window).
    """
    t, theta = _window(t, theta, t_start_s)
    if theta.size < 2:
        return np.empty(0), math.nan
    mean = float(np.mean(theta))
    crossings = _crossings(t, theta - mean)
    if crossings.size >= 2:
        # Re-centre on whole periods: a partial period biases the window mean.
        inside = (t >= crossings[0]) & (t <= crossings[-1])
        mean = float(np.mean(theta[inside]))
        crossings = _crossings(t, theta - mean)
    return crossings, mean


def _peak(t: np.ndarray, x: np.ndarray, k: int) -> float:
    """Parabolic refinement of the extreme sample ``k`` (exact for a quadratic)."""
    if k == 0 or k == x.size - 1:
        return float(x[k])
    a, b, c = x[k - 1], x[k], x[k + 1]
    denom = a - 2.0 * b + c
    if denom == 0.0:
        return float(b)
    return float(b - 0.125 * (a - c) ** 2 / denom)


@renamed_arguments(t_start="t_start_s")
def oscillation_amplitude(t, theta, t_start_s=None) -> float:
    """Half the peak-to-peak of ``theta`` over whole periods after ``t_start_s``.

    The window runs from the first to the last upward zero crossing (of theta minus
    its mean); extremes are refined by a parabola through the three samples around
    them (uniform sampling assumed there).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s).
    theta : array_like, shape (N,)
        Signal, e.g. swing angle in rad; the result has its unit.
    t_start_s : float, optional
        Start of the analysis (s), after the transient.

    Returns
    -------
    float
        Amplitude, or NaN if there are fewer than two upward crossings.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 100)
    >>> oscillation_amplitude(t, t)  # no oscillation
    nan
    """
    crossings, _ = upward_zero_crossings(t, theta, t_start_s)
    if crossings.size < 2:
        return math.nan
    t, theta = _window(t, theta, t_start_s)
    inside = np.flatnonzero((t >= crossings[0]) & (t <= crossings[-1]))
    seg_t, seg = t[inside[0] : inside[-1] + 1], theta[inside[0] : inside[-1] + 1]
    k_max, k_min = int(np.argmax(seg)), int(np.argmin(seg))
    return 0.5 * (_peak(seg_t, seg, k_max) - _peak(seg_t, seg, k_min))


@renamed_arguments(t_start="t_start_s")
def oscillation_period(t, theta, t_start_s=None) -> float:
    """Mean period (s) from interpolated upward zero crossings after ``t_start_s``.

    ``(t_last - t_first) / (n_crossings - 1)``; NaN with fewer than two crossings. This
    is the period of docs/cli.md (the mean over whole periods, every crossing counted);
    :func:`oscillation_periods` gives the median per-cycle period with a noise dead band
    instead, which differs for a noisy record or one whose period drifts.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 0.001)
    >>> round(oscillation_period(t, np.sin(2 * np.pi * t / 4.0)), 9)
    4.0
    """
    crossings, _ = upward_zero_crossings(t, theta, t_start_s)
    if crossings.size < 2:
        return math.nan
    return float((crossings[-1] - crossings[0]) / (crossings.size - 1))


@renamed_arguments(t_start="t_start_s")
def fundamental_frequency(t, theta, t_start_s=None) -> float:
    """Fundamental frequency (Hz) ``1 / oscillation_period``; NaN if undefined."""
    return 1.0 / oscillation_period(t, theta, t_start_s)


@renamed_arguments(t_start="t_start_s")
def dominant_frequency_fft(t, theta, t_start_s=None, zero_pad: int = 4) -> float:
    """Frequency (Hz) of the largest spectral peak, Hann window, parabolic interpolation.

    An alternative to the zero-crossing estimate for noisy or multi-harmonic signals.
    The interpolation runs on the log magnitude of the zero-padded spectrum, with a
    bias far below one bin for a clean tone. Uniform sampling is assumed.

    Returns
    -------
    float
        Peak frequency (Hz), NaN for fewer than 4 samples or a constant signal.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 100.0, 0.05)
    >>> round(dominant_frequency_fft(t, np.sin(2 * np.pi * 0.137 * t)), 4)
    0.137
    """
    t, theta = _window(t, theta, t_start_s)
    if theta.size < 4:
        return math.nan
    dt = (t[-1] - t[0]) / (t.size - 1)
    x = (theta - theta.mean()) * np.hanning(theta.size)
    n_fft = int(2 ** math.ceil(math.log2(theta.size * max(int(zero_pad), 1))))
    mag = np.abs(np.fft.rfft(x, n=n_fft))
    k = int(np.argmax(mag[1:])) + 1
    if mag[k] == 0.0:
        return math.nan
    offset = 0.0
    if k < mag.size - 1:
        a, b, c = np.log(np.maximum(mag[k - 1 : k + 2], np.finfo(float).tiny))
        denom = a - 2.0 * b + c
        offset = 0.5 * (a - c) / denom if denom != 0.0 else 0.0
    return float((k + offset) / (n_fft * dt))


class PeriodEstimate(NamedTuple):
    """Oscillation period found in a swing-angle record.

    Attributes
    ----------
    period_s : float
        Median spacing of same-direction zero crossings (NaN with fewer than two
        crossings of one direction).
    n_periods : float
        Record duration over ``period_s``; without a period, half the number of
        crossings (each period crosses zero twice).
    n_crossings : int
        Zero crossings (both directions) of the de-meaned signal, with hysteresis.
    """

    period_s: float
    n_periods: float
    n_crossings: int


def oscillation_periods(time_s, theta_rad, hysteresis: float = 0.25) -> PeriodEstimate:
    """Count the oscillation periods in a swing-angle record; median per-cycle period.

    Unlike :func:`oscillation_period` (mean spacing of all upward crossings, no dead
    band), this takes the median of the per-cycle periods of both crossing directions
    and ignores crossings inside a dead band, so noise around zero or one disturbed
    cycle does not change it; it answers "how many periods does this record hold".

    The mean is removed; a crossing counts only when the signal passes from below
    ``-h`` to above ``+h`` (or back), ``h = hysteresis * std(theta)``, so noise around
    zero does not add crossings; its time is the linearly interpolated zero crossing
    just before the signal clears the band.

    Parameters
    ----------
    time_s, theta_rad : array_like
        Sample times (increasing) and swing angle.
    hysteresis : float
        Half-width of the dead band in units of the signal's standard deviation.

    Returns
    -------
    PeriodEstimate

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 100.0, 2001)
    >>> est = oscillation_periods(t, 0.3 + 0.1 * np.sin(2 * np.pi * t / 20.0))
    >>> round(est.period_s, 6), round(est.n_periods, 6), est.n_crossings
    (20.0, 5.0, 9)
    """
    t = np.asarray(time_s, dtype=float)
    x = np.asarray(theta_rad, dtype=float)
    x = x - x.mean()
    band = hysteresis * float(np.std(x))
    if x.size < 3 or band == 0.0:
        return PeriodEstimate(math.nan, 0.0, 0)
    state = np.zeros(x.size, dtype=np.int8)
    state[x > band] = 1
    state[x < -band] = -1
    outside = np.flatnonzero(state)
    side = state[outside]
    flips = np.flatnonzero(np.diff(side) != 0)
    arrival = outside[flips + 1]  # first sample past the band after a flip
    rising = side[flips + 1] > 0

    def crossing_times(sign_change: np.ndarray, arrivals: np.ndarray) -> np.ndarray:
        # the last sign change before the signal clears the band
        i = sign_change[np.searchsorted(sign_change, arrivals, side="left") - 1]
        return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])

    up_changes = np.flatnonzero((x[:-1] <= 0.0) & (x[1:] > 0.0))
    down_changes = np.flatnonzero((x[:-1] >= 0.0) & (x[1:] < 0.0))
    up = crossing_times(up_changes, arrival[rising])
    down = crossing_times(down_changes, arrival[~rising])
    n_crossings = int(up.size + down.size)
    spacings = np.concatenate([np.diff(up), np.diff(down)])
    if spacings.size == 0:
        return PeriodEstimate(math.nan, 0.5 * n_crossings, n_crossings)
    period_s = float(np.median(spacings))
    return PeriodEstimate(period_s, float((t[-1] - t[0]) / period_s), n_crossings)


def turning_points(time_s, theta_rad, *, band_fraction: float = 0.05):
    """Turning points of a swing: time and angle of every extremum between zero passes.

    The signal is split into half swings at the passes through a dead band
    ``+/- band_fraction * max|theta - median|`` around the median; the sample extremum of
    each half swing is refined by a quadratic fitted through the 7 samples around it
    (fewer when 7 samples span more than a tenth of a period). Extrema at the record's
    ends that are not interior maxima are dropped (the record starts or ends mid-swing).
    The fit window's half-width comes from the median period of
    :func:`oscillation_periods`.

    Parameters
    ----------
    time_s, theta_rad : array_like, shape (N,)
        Sample times (s, increasing, about uniform) and swing angle (rad).
    band_fraction : float, default 0.05
        Half-width of the dead band that separates half swings, as a fraction of the
        largest deviation from the median.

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
