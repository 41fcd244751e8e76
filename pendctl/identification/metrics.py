"""Fit metrics: per-channel rms, oscillation amplitude and period, model-vs-data errors.

Definitions (cli.md):

* **amplitude** of an oscillation: half the peak-to-peak of theta over whole periods
  after the transient, i.e. between the first and the last upward zero crossing at or
  after ``t_start``;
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
from collections.abc import Mapping, Sequence

import numpy as np

__all__ = [
    "rms",
    "upward_zero_crossings",
    "oscillation_amplitude",
    "oscillation_period",
    "fundamental_frequency",
    "dominant_frequency_fft",
    "fit_metrics",
]


def rms(x, axis: int = 0) -> np.ndarray:
    """Root mean square along ``axis`` (per channel for an (N, n_y) array)."""
    return np.sqrt(np.mean(np.square(np.asarray(x, dtype=float)), axis=axis))


def _window(t, theta, t_start):
    t = np.asarray(t, dtype=float)
    theta = np.asarray(theta, dtype=float)
    if t.ndim != 1 or theta.shape != t.shape:
        raise ValueError(f"theta: expected the shape of t {t.shape}, got {theta.shape}")
    if t.size > 1 and np.any(np.diff(t) <= 0.0):
        raise ValueError("t: sample times must be strictly increasing")
    if t_start is not None:
        keep = t >= float(t_start)
        t, theta = t[keep], theta[keep]
    return t, theta


def _crossings(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Interpolated times where ``x`` goes from negative to non-negative."""
    idx = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
    frac = x[idx] / (x[idx] - x[idx + 1])
    return t[idx] + frac * (t[idx + 1] - t[idx])


def upward_zero_crossings(t, theta, t_start=None) -> tuple[np.ndarray, float]:
    """Upward zero crossings of ``theta - mean`` and that mean.

    The mean is taken over the samples between the first and last crossing (whole
    periods); it starts from the mean of the whole window and is refined once.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s), strictly increasing.
    theta : array_like, shape (N,)
        Signal (e.g. swing angle, rad).
    t_start : float, optional
        Ignore samples before this time (s), e.g. the transient.

    Returns
    -------
    crossings_s : numpy.ndarray
        Crossing times (s); may be empty.
    mean : float
        The level that was removed (NaN for an empty window).
    """
    t, theta = _window(t, theta, t_start)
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


def oscillation_amplitude(t, theta, t_start=None) -> float:
    """Half the peak-to-peak of ``theta`` over whole periods after ``t_start``.

    The window runs from the first to the last upward zero crossing (of theta minus
    its mean); extremes are refined by a parabola through the three samples around
    them (uniform sampling assumed there).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times (s).
    theta : array_like, shape (N,)
        Signal, e.g. swing angle in rad; the result has its unit.
    t_start : float, optional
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
    crossings, _ = upward_zero_crossings(t, theta, t_start)
    if crossings.size < 2:
        return math.nan
    t, theta = _window(t, theta, t_start)
    inside = np.flatnonzero((t >= crossings[0]) & (t <= crossings[-1]))
    seg_t, seg = t[inside[0] : inside[-1] + 1], theta[inside[0] : inside[-1] + 1]
    k_max, k_min = int(np.argmax(seg)), int(np.argmin(seg))
    return 0.5 * (_peak(seg_t, seg, k_max) - _peak(seg_t, seg, k_min))


def oscillation_period(t, theta, t_start=None) -> float:
    """Mean period (s) from interpolated upward zero crossings after ``t_start``.

    ``(t_last - t_first) / (n_crossings - 1)``; NaN with fewer than two crossings.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 0.001)
    >>> round(oscillation_period(t, np.sin(2 * np.pi * t / 4.0)), 9)
    4.0
    """
    crossings, _ = upward_zero_crossings(t, theta, t_start)
    if crossings.size < 2:
        return math.nan
    return float((crossings[-1] - crossings[0]) / (crossings.size - 1))


def fundamental_frequency(t, theta, t_start=None) -> float:
    """Fundamental frequency (Hz) ``1 / oscillation_period``; NaN if undefined."""
    return 1.0 / oscillation_period(t, theta, t_start)


def dominant_frequency_fft(t, theta, t_start=None, zero_pad: int = 4) -> float:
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
    t, theta = _window(t, theta, t_start)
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


def _relative_error_pct(model: float, data: float) -> float:
    if not (math.isfinite(model) and math.isfinite(data)) or data == 0.0:
        return math.nan
    return 100.0 * (model - data) / data


def fit_metrics(
    time_s,
    measured,
    simulated,
    *,
    names: Sequence[str] | None = None,
    oscillation_channel: str | None = "theta_rad",
    t_start=None,
) -> dict[str, dict[str, float]]:
    """Model-vs-data metrics per channel, in the layout of the CLI ``fit`` block.

    Every channel gets ``rms`` (of measured minus simulated); the oscillation channel
    also gets ``amplitude_error_pct`` and ``frequency_error_pct``,
    ``100 (model - data) / data`` of :func:`oscillation_amplitude` and of the
    zero-crossing fundamental frequency, both after ``t_start``.

    Parameters
    ----------
    time_s : array_like, shape (N,)
    measured, simulated : mapping of name to array (N,), or arrays (N, n_y)
        Arrays need ``names``. Mappings are compared on the measured keys.
    names : sequence of str, optional
        Channel names for array input.
    oscillation_channel : str or None, default "theta_rad"
        Channel that gets amplitude and frequency errors (skipped if absent or None).
    t_start : float, optional
        Start of the amplitude and frequency analysis (s); rms uses every sample.

    Returns
    -------
    dict
        ``{name: {"rms": ..., ["amplitude_error_pct": ..., "frequency_error_pct": ...]}}``;
        undefined values are NaN.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 60.0, 0.01)
    >>> data = {"theta_rad": 0.30 * np.sin(2 * np.pi * t / 7.5)}
    >>> model = {"theta_rad": 0.33 * np.sin(2 * np.pi * t / 7.5)}
    >>> m = fit_metrics(t, data, model)["theta_rad"]
    >>> round(m["amplitude_error_pct"], 6), round(m["frequency_error_pct"], 6)
    (10.0, 0.0)
    """
    t = np.asarray(time_s, dtype=float)
    if isinstance(measured, Mapping):
        if not isinstance(simulated, Mapping):
            raise ValueError("simulated: expected a mapping like measured")
        missing = [k for k in measured if k not in simulated]
        if missing:
            raise ValueError(f"simulated: missing channel {missing[0]!r}")
        channels = {
            k: (np.asarray(measured[k], float), np.asarray(simulated[k], float)) for k in measured
        }
    else:
        z = np.asarray(measured, dtype=float)
        y = np.asarray(simulated, dtype=float)
        z = z[:, None] if z.ndim == 1 else z
        y = y[:, None] if y.ndim == 1 else y
        if y.shape != z.shape:
            raise ValueError(f"simulated: expected shape {z.shape}, got {y.shape}")
        if names is None or len(names) != z.shape[1]:
            raise ValueError(f"names: expected {z.shape[1]} channel names for array input")
        channels = {n: (z[:, k], y[:, k]) for k, n in enumerate(names)}
    out: dict[str, dict[str, float]] = {}
    for name, (z_k, y_k) in channels.items():
        if z_k.shape != t.shape or y_k.shape != t.shape:
            raise ValueError(f"{name}: expected {t.size} samples like time_s")
        entry = {"rms": float(rms(z_k - y_k))}
        if name == oscillation_channel:
            entry["amplitude_error_pct"] = _relative_error_pct(
                oscillation_amplitude(t, y_k, t_start), oscillation_amplitude(t, z_k, t_start)
            )
            entry["frequency_error_pct"] = _relative_error_pct(
                fundamental_frequency(t, y_k, t_start), fundamental_frequency(t, z_k, t_start)
            )
        out[name] = entry
    return out
