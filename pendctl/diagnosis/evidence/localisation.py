"""Where the gap lies: the residual of a fit broken down by channel, time window,
frequency (the fundamental of the oscillation and its harmonics) and oscillation
phase/amplitude band, each share tested against a noise null made by circular block
bootstrap of the residual itself, so only structure that a stationary noise of the same
spectrum would rarely produce is flagged; and narrow spectral lines at any frequency
(:mod:`.lines`), against the smooth spectrum around them.
"""

from __future__ import annotations

import math

import numpy as np

from .lines import spectral_lines
from .measures import effective_sample_size

__all__ = ["localise"]


def _block_bootstrap_max(v, stat, n_boot, block, rng):
    """Distribution of ``stat`` over circular block-bootstrap resamples of rows of ``v``."""
    n = v.shape[0]
    nblocks = int(math.ceil(n / block))
    out = np.empty(n_boot)
    for i in range(n_boot):
        starts = rng.integers(0, n, nblocks)
        idx = (starts[:, None] + np.arange(block)[None, :]).ravel()[:n] % n
        out[i] = stat(v[idx])
    return out


def localise(
    time_s,
    residuals,
    channel_names,
    scale,
    angle=None,
    rate=None,
    fundamental_hz=None,
    *,
    n_windows=8,
    n_boot=200,
    alpha=0.01,
    seed=0,
    extra_bands=None,
    self_contrast=4.0,
    materiality=1.5,
) -> dict:
    """Where the residual lies, each share against a block-bootstrap noise null.

    Parameters
    ----------
    time_s : ndarray (N,)
    residuals : ndarray (N, n_y)
        Residuals of the re-identified baseline on one record.
    channel_names : sequence of str
    scale : ndarray (n_y,)
        Channel scales (std of the data) that normalise the residual.
    angle, rate : ndarray (N,), optional
        The oscillating state, for the phase-plane and amplitude breakdowns.
    fundamental_hz : float, optional
        Oscillation frequency, for the harmonic breakdown.
    n_windows : int
        Number of equal time windows.
    n_boot : int
        Bootstrap resamples of the null.
    alpha : float
        Family-wise significance level of a breakdown: a bin is flagged when its share
        exceeds the (1 - alpha) quantile of the null distribution of the largest share.
    extra_bands : dict, optional
        ``name -> boolean mask (N,)`` of further bins (e.g. amplitude bands).
    self_contrast : float
        A harmonic band is significant when its mean residual power per frequency bin
        exceeds this many times that of the bands beside it (and it holds > 10 % of the
        residual power): a narrow line, not the smooth spectrum of colored noise.
    materiality : float
        A time window, phase sector or amplitude band is flagged only when it is both
        statistically significant and holds more than this many times its expected share:
        a residual a few tens of percent larger where the swing is larger is what any
        model driven by gusts leaves, not evidence of a missing effect.

    Returns
    -------
    dict
        ``channels``, ``time_windows``, ``frequency``, ``phase_plane`` and
        ``significant`` (any flagged bin), in the docs/cli.md layout.
    """
    rng = np.random.default_rng(seed)
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(residuals, dtype=float) / np.asarray(scale, dtype=float)[None, :]
    n = v.shape[0]
    e = np.sum(v**2, axis=1)  # normalised squared error per sample
    total = float(np.sum(e))
    dt = float(np.median(np.diff(t)))
    has_f0 = bool(fundamental_hz and np.isfinite(fundamental_hz) and fundamental_hz > 0)
    block = _block_length(v, dt, fundamental_hz if has_f0 else None)

    out = {"significant": False}
    # Channels: share of the normalised squared error (no null needed for a share sum).
    ch = np.sum(v**2, axis=0)
    out["channels"] = {
        name: {"share": float(ch[k] / total), "nrms": float(np.sqrt(ch[k] / n))}
        for k, name in enumerate(channel_names)
    }
    out["time_windows"], out["time_windows_null_max_share"] = _time_windows(
        t, e, n_windows, n_boot, block, rng, alpha, materiality
    )
    out["significant"] |= any(w["significant"] for w in out["time_windows"])
    out["frequency"] = []
    if has_f0:
        out["frequency"] = _harmonic_bands(v, dt, fundamental_hz, self_contrast)
        out["significant"] |= any(f["significant"] for f in out["frequency"])
        # Narrow lines at any frequency: a forcing the model lacks (smooth noise has none).
        out["lines"] = spectral_lines(v, dt, fundamental_hz, channel_names, alpha)
        out["significant"] |= any(c["significant"] for c in out["lines"])
    out["phase_plane"] = {}
    if angle is not None and rate is not None and fundamental_hz:
        out["phase_plane"], flagged = _phase_plane(
            v, angle, rate, fundamental_hz, n_boot, block, rng, alpha, materiality
        )
        out["significant"] |= flagged
    if extra_bands:
        out["bands"] = {
            name: {"share": float(np.sum(e[mask]) / total), "fraction": float(np.mean(mask))}
            for name, mask in extra_bands.items()
        }
    return out


def _block_length(v, dt, fundamental_hz):
    """Bootstrap block: a few correlation times of the residual, at least 2 s of data and
    one swing period, at most a quarter of the record."""
    n = v.shape[0]
    tau = n / max(effective_sample_size(np.mean(v, axis=1)), 1.0)
    block = int(max(2.0 / dt, 3 * tau, 10))
    if fundamental_hz is not None:
        # Blocks of at least one swing period keep the null's phase structure honest.
        block = max(block, int(round(1.0 / (fundamental_hz * dt))))
    return min(block, max(n // 4, 1))


def _time_windows(t, e, n_windows, n_boot, block, rng, alpha, materiality):
    """Share of the squared error in each time window against a stationary null; returns
    the windows and the null's upper quantile of the largest share."""
    n = e.size
    edges = np.linspace(0, n, n_windows + 1).astype(int)

    def window_shares(ee):
        tot = np.sum(ee)
        return np.array([np.sum(ee[a:b]) for a, b in zip(edges[:-1], edges[1:], strict=True)]) / tot

    shares = window_shares(e)
    boot = _block_bootstrap_max(
        e[:, None], lambda x: np.max(window_shares(x[:, 0])), n_boot, block, rng
    )
    # Upper quantile of the null distribution of the largest share (max statistic).
    q = float(np.quantile(boot, 1.0 - alpha))
    flags = [bool(s > q) and s > materiality / n_windows for s in shares]
    windows = [
        {
            "t_start_s": float(t[a]),
            "t_end_s": float(t[b - 1]),
            "share": float(s),
            "significant": f,
        }
        for (a, b), s, f in zip(zip(edges[:-1], edges[1:], strict=True), shares, flags, strict=True)
    ]
    return windows, q


def _harmonic_bands(v, dt, fundamental_hz, self_contrast):
    """Residual power at the fundamental and its harmonics against the bands beside them.

    Block-bootstrapped residuals keep the spectrum below ~1/block only, so the null here
    is spectral: a smooth (noise) spectrum puts about as much power per hertz in a
    harmonic band as in the bands of the same width just outside it; periodic structure
    makes a narrow peak.
    """
    n = v.shape[0]
    freqs = np.fft.rfftfreq(n, dt)
    width = 0.3 * fundamental_hz
    nyq = 0.5 / dt
    harmonics = [h for h in (1, 2, 3, 4) if h * fundamental_hz + width < nyq]
    spec = np.sum(np.abs(np.fft.rfft(v - v.mean(axis=0), axis=0)) ** 2, axis=1)
    tot = np.sum(spec[1:])
    shares = np.array(
        [np.sum(spec[np.abs(freqs - h * fundamental_hz) <= width]) / tot for h in harmonics]
    )
    out = []
    for h, s in zip(harmonics, shares, strict=True):
        fc = h * fundamental_hz
        inner = np.abs(freqs - fc) <= width
        side = (np.abs(freqs - fc) > width) & (np.abs(freqs - fc) <= 2 * width) & (freqs > 0)
        density = np.mean(spec[inner]) if np.any(inner) else 0.0
        side_density = np.mean(spec[side]) if np.any(side) else np.inf
        s0 = float(side_density * np.sum(inner) / tot)
        sig = bool(density > self_contrast * side_density and s > 0.1)
        out.append(
            {"f_hz": float(fc), "harmonic": h, "share": float(s), "null_share": s0,
             "significant": sig}
        )  # fmt: skip
    return out


def _phase_plane(v, angle, rate, fundamental_hz, n_boot, block, rng, alpha, materiality):
    """Squared error by oscillation phase sector and amplitude band; returns the breakdown
    and whether any bin is flagged."""
    w = 2 * np.pi * fundamental_hz
    phase = np.arctan2(-np.asarray(rate) / w, np.asarray(angle))
    amp = np.hypot(angle, np.asarray(rate) / w)
    sector = np.floor((phase + np.pi) / (2 * np.pi) * 8).astype(int) % 8
    qs = np.quantile(amp, [0, 1 / 3, 2 / 3, 1])
    band = np.clip(np.searchsorted(qs[1:-1], amp, side="right"), 0, 2)

    def bin_shares(x, labels, nb):
        ee = np.sum(x**2, axis=1)
        tot = np.sum(ee)
        return np.array([np.sum(ee[labels == b]) / tot for b in range(nb)])

    out, flagged = {}, False
    for key, labels, nb in (("phase_sectors", sector, 8), ("amplitude_bands", band, 3)):
        sh = bin_shares(v, labels, nb)
        counts = np.array([np.mean(labels == b) for b in range(nb)])
        # Null: residual rows resampled in blocks, labels kept: shares follow counts.
        boot = _block_bootstrap_max(
            v, lambda x, lab=labels, m=nb, c=counts: np.max(bin_shares(x, lab, m) - c),
            n_boot, block, rng,
        )  # fmt: skip
        q = np.quantile(boot, 1.0 - alpha)
        flags = [bool(s - c > q and s > materiality * c) for s, c in zip(sh, counts, strict=True)]
        out[key] = [
            {"bin": b, "share": float(s), "expected_share": float(c), "significant": f}
            for b, (s, c, f) in enumerate(zip(sh, counts, flags, strict=True))
        ]
        flagged |= any(flags)
    out["amplitude_band_edges_rad"] = [float(x) for x in qs]
    return out, flagged
