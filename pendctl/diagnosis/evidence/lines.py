"""Narrow spectral lines in a residual: a periodic forcing the model lacks.

Smooth (colored) noise has no narrow lines; a forcing at a frequency of its own leaves
one. :func:`spectral_lines` finds the strongest line of each channel against the smooth
spectrum around it; :func:`swing_share` says how much of the swing itself lies at a
frequency (a fit's error at the swing's own frequencies is a form error, not a forcing).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["spectral_lines", "swing_share"]


def swing_share(angle, dt, f_hz, harmonics=4) -> float:
    """How much the swing itself holds at ``f_hz`` or the subharmonics ``f_hz / h``: the
    largest Hann periodogram ordinate of the angle there (nearest bin), over its peak."""
    x = np.asarray(angle, dtype=float)
    n = x.size
    p = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n))) ** 2
    df = 1.0 / (n * dt)
    bins = [int(round(f_hz / (h * df))) for h in range(1, harmonics + 1)]
    return float(max(p[b] for b in bins if 0 < b < p.size) / np.max(p[1:]))


def spectral_lines(v, dt, fundamental_hz, channel_names, alpha, min_share=0.1):
    """The strongest narrow line of each channel's residual spectrum.

    A Hann-windowed periodogram ordinate over the median of its neighbours (half a swing
    frequency either side, the line's own bins left out) is about exponential with mean
    1/ln 2 for a smooth noise spectrum; the threshold ln(m / alpha) over the m ordinates
    of all channels would bound the family-wise false-line rate by alpha if the ordinates
    were independent. They are not quite (the window couples neighbours, and colored
    noise is not flat over a neighbourhood), so a line must also hold ``min_share`` of the
    channel's residual power (its bins +/- 2): a line that matters, not a ripple.
    Only ordinates with the full neighbourhood on both sides are tested: over a one-sided
    one, a sloped (red) residual spectrum biases the ratio up (on a 120-s record without
    any effect, the lowest bins had passed as "lines" in 2 flights out of 10).
    """
    n = v.shape[0]
    freqs = np.fft.rfftfreq(n, dt)
    df = freqs[1] - freqs[0]
    spec = np.abs(np.fft.rfft((v - v.mean(axis=0)) * np.hanning(n)[:, None], axis=0)) ** 2
    half = max(int(round(0.5 * fundamental_hz / df)), 8)
    lo = max(int(round(0.5 * fundamental_hz / df)), half + 3)
    idx = np.arange(lo, freqs.size - half - 3)
    threshold = math.log(idx.size * v.shape[1] / alpha)
    out = []
    for k, name in enumerate(channel_names):
        p = spec[:, k]
        ratios = np.empty(idx.size)
        for j, i in enumerate(idx):
            a, b = max(1, i - half), min(freqs.size, i + half + 1)
            neigh = np.concatenate([p[a : max(a, i - 2)], p[min(b, i + 3) : b]])
            ratios[j] = p[i] * math.log(2.0) / max(np.median(neigh), 1e-300)
        j = int(np.argmax(ratios))
        i = idx[j]
        share = float(np.sum(p[i - 2 : i + 3]) / max(np.sum(p[1:]), 1e-300))
        out.append(
            {"channel": name, "f_hz": float(freqs[i]), "ratio": float(ratios[j]),
             "threshold": threshold, "share": share,
             "significant": bool(ratios[j] > threshold and share > min_share)}
        )  # fmt: skip
    return out
