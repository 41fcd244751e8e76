"""Narrow spectral lines in a residual: a periodic forcing the model lacks.

Smooth (coloured) noise has no narrow lines; a forcing at a frequency of its own leaves
one. :func:`spectral_lines` tests every frequency of a searched band with Thomson's
multitaper harmonic F-test, whose null law holds for any noise spectrum that is smooth
over the tapers' bandwidth (coloured noise of any correlation time), and takes the
largest F over the band and the channels (a max statistic, so the level is family-wise);
:func:`swing_share` says how much of the swing itself lies at a frequency (a fit's error
at the swing's own frequencies is a form error, not a forcing).

References: D. J. Thomson, "Spectrum estimation and harmonic analysis", Proc. IEEE 70
(1982), Sec. XIII; D. B. Percival and A. T. Walden, *Spectral Analysis for Physical
Applications* (1993), Sec. 10.11.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.signal.windows import dpss
from scipy.stats import f as f_dist

__all__ = ["spectral_lines", "swing_share", "harmonic_f_test", "LINE_TAPERS_NW"]

#: Time-bandwidth product of the line test: K = 2 NW - 1 = 7 tapers, half-bandwidth
#: W = NW / T (0.033 Hz on a 120-s record, 0.0044 Hz on a 900-s one).
LINE_TAPERS_NW = 4.0


def swing_share(angle, dt, f_hz, harmonics=4) -> float:
    """How much the swing itself holds at ``f_hz`` or the subharmonics ``f_hz / h``: the
    largest Hann periodogram ordinate of the angle there (nearest bin), over its peak."""
    x = np.asarray(angle, dtype=float)
    n = x.size
    p = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n))) ** 2
    df = 1.0 / (n * dt)
    bins = [int(round(f_hz / (h * df))) for h in range(1, harmonics + 1)]
    return float(max(p[b] for b in bins if 0 < b < p.size) / np.max(p[1:]))


@lru_cache(maxsize=32)
def _tapers(n: int, nw: float):
    k = int(round(2 * nw)) - 1
    v = dpss(n, nw, k)  # (K, n), unit energy
    return v, v.sum(axis=1)


def harmonic_f_test(v, nw: float = LINE_TAPERS_NW):
    """Thomson's harmonic F statistic of each column of ``v`` at every Fourier frequency.

    Parameters
    ----------
    v : ndarray (N, n_y)
        Residuals (any scale), one channel per column.
    nw : float
        Time-bandwidth product; K = 2 nw - 1 Slepian tapers.

    Returns
    -------
    F : ndarray (N // 2 + 1, n_y)
        F statistic; under the null (Gaussian noise whose spectrum is flat within
        +/- nw / T of the frequency) it follows F(2, 2K - 2) at each frequency.
    line_power : ndarray (N // 2 + 1, n_y)
        Power 2 |mu|^2 of the fitted sinusoid (mu its complex amplitude), in the units of
        ``v`` squared.
    n_tapers : int
    """
    x = np.asarray(v, dtype=float)
    x = x - x.mean(axis=0)
    tapers, u0 = _tapers(x.shape[0], float(nw))
    k = tapers.shape[0]
    y = np.fft.rfft(tapers[:, :, None] * x[None, :, :], axis=1)  # eigencoefficients
    mu = np.einsum("k,kfc->fc", u0, y) / np.sum(u0**2)
    rest = np.sum(np.abs(y - mu[None] * u0[:, None, None]) ** 2, axis=0)
    F = (k - 1) * np.abs(mu) ** 2 * np.sum(u0**2) / np.maximum(rest, 1e-300)
    return F, 2.0 * np.abs(mu) ** 2, k


def _band_edges(n: int, nw: float, lo_bin: int = 0):
    """Bins searched: at least 2 NW bins from zero and from the Nyquist frequency (the
    tapers' spectral windows reach there no further), from ``lo_bin`` up."""
    edge = int(math.ceil(2 * nw)) + 1
    return max(lo_bin, edge), n // 2 + 1 - edge


def spectral_lines(v, dt, fundamental_hz, channel_names, alpha, min_share=0.1):
    """The strongest narrow line of each channel's residual spectrum.

    Every Fourier frequency from half the swing frequency up to the Nyquist frequency
    is tested with the multitaper harmonic F-test (:func:`harmonic_f_test`). Its null
    law F(2, 2K - 2) needs the noise spectrum only to be smooth over the tapers'
    bandwidth 2 NW / T, so it holds for coloured noise of any correlation time and for
    any record length, without a model of the noise. The family-wise p-value of the
    largest F over the band and the channels is 1 - (1 - p)^m (Sidak), p the
    single-test tail of F(2, 2K - 2) and m the number of frequencies times channels. The
    F values of neighbouring Fourier frequencies share tapered data, but their upper
    tails are nearly independent: on Gaussian white noise the m that reproduces the
    simulated quantiles of the band maximum is 0.9-1.2 times the number of frequencies
    at levels 0.001-0.1, so the level is close to nominal, not merely bounded (tested in
    tests/test_diagnosis_lines.py). Channels correlated with each other only make the
    level conservative. A line is significant when that p-value is below ``alpha`` and
    the line holds more than ``min_share`` of the channel's residual power: a line that
    matters, not a ripple.

    Returns
    -------
    list of dict
        Per channel: ``channel``, ``f_hz``, ``ratio`` (the F statistic), ``threshold``
        (the F the family-wise level ``alpha`` needs), ``p_value`` (family-wise),
        ``share`` (the fitted sinusoid's power over the channel's variance) and
        ``significant``.
    """
    x = np.asarray(v, dtype=float)
    n = x.shape[0]
    freqs = np.fft.rfftfreq(n, dt)
    df = freqs[1] - freqs[0]
    lo, hi = _band_edges(n, LINE_TAPERS_NW, int(math.ceil(0.5 * fundamental_hz / df)))
    F, power, k = harmonic_f_test(x, LINE_TAPERS_NW)
    m = max(hi - lo, 1) * x.shape[1]
    # Single-test level whose m-fold family-wise level is alpha, and its F quantile.
    p_single = -math.expm1(math.log1p(-alpha) / m)
    threshold = float(f_dist.isf(p_single, 2, 2 * k - 2))
    var = np.maximum(np.var(x, axis=0), 1e-300)
    out = []
    for c, name in enumerate(channel_names):
        j = lo + int(np.argmax(F[lo:hi, c]))
        p_fw = -math.expm1(m * math.log1p(-float(f_dist.sf(F[j, c], 2, 2 * k - 2))))
        share = float(min(power[j, c] / var[c], 1.0))
        out.append(
            {"channel": name, "f_hz": float(freqs[j]), "ratio": float(F[j, c]),
             "threshold": threshold, "p_value": float(p_fw), "share": share,
             "significant": bool(p_fw < alpha and share > min_share)}
        )  # fmt: skip
    return out
