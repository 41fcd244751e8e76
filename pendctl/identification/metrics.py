"""Fit metrics: per-channel rms and model-vs-data errors of amplitude and frequency.

The oscillation measures (amplitude, period, zero crossings, dominant frequency) live
in :mod:`pendctl.core.oscillation` and are importable from here as well.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0.0, 60.0, 0.01)
>>> theta = 0.02 + 0.3 * np.sin(2 * np.pi * t / 7.5)
>>> round(oscillation_amplitude(t, theta), 6), round(oscillation_period(t, theta), 6)
(0.3, 7.5)
>>> float(rms(np.array([3.0, -3.0])))
3.0
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..core.arguments import renamed_arguments
from ..core.oscillation import (
    dominant_frequency_fft,
    fundamental_frequency,
    oscillation_amplitude,
    oscillation_period,
    upward_zero_crossings,
)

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


def _relative_error_pct(model: float, data: float) -> float:
    if not (math.isfinite(model) and math.isfinite(data)) or data == 0.0:
        return math.nan
    return 100.0 * (model - data) / data


@renamed_arguments(t_start="t_start_s")
def fit_metrics(
    time_s,
    measured,
    simulated,
    *,
    names: Sequence[str] | None = None,
    oscillation_channel: str | None = "theta_rad",
    t_start_s=None,
) -> dict[str, dict[str, float]]:
    """Model-vs-data metrics per channel, in the layout of the CLI ``fit`` block.

    Every channel gets ``rms`` (of measured minus simulated); the oscillation channel
    also gets ``amplitude_error_pct`` and ``frequency_error_pct``,
    ``100 (model - data) / data`` of :func:`oscillation_amplitude` and of the
    zero-crossing fundamental frequency, both after ``t_start_s``.

    Parameters
    ----------
    time_s : array_like, shape (N,)
    measured, simulated : mapping of name to array (N,), or arrays (N, n_y)
        Arrays need ``names``. Mappings are compared on the measured keys.
    names : sequence of str, optional
        Channel names for array input.
    oscillation_channel : str or None, default "theta_rad"
        Channel that gets amplitude and frequency errors (skipped if absent or None).
    t_start_s : float, optional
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
                oscillation_amplitude(t, y_k, t_start_s), oscillation_amplitude(t, z_k, t_start_s)
            )
            entry["frequency_error_pct"] = _relative_error_pct(
                fundamental_frequency(t, y_k, t_start_s), fundamental_frequency(t, z_k, t_start_s)
            )
        out[name] = entry
    return out
