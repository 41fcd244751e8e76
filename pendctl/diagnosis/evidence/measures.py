"""Evidence measures of the gap diagnosis: the gap, effective sample sizes, Delta BIC.

The gap measure (defined here only)
-----------------------------------
For one record with measured outputs z_k and model outputs y_k (k = channels),

    gap = sqrt( mean_k [ mean_t (z_k - y_k)^2 / var_t(z_k) ] ),

the root-mean normalised squared output error: 0 is a perfect model, 1 is no better than
the record's mean. Several records are pooled by summing the squared errors and
variances over the records of a side. ``shrink_pct = 100 (1 - gap_after / gap_before)``.

The residuals are colored, and counting every sample would call any wiggle significant:
evidence counts the *effective* number of independent residuals
(:func:`effective_sample_size`) instead.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "gap",
    "channel_gaps",
    "effective_sample_size",
    "channel_effective_sizes",
    "delta_bic",
    "holdout_score",
    "log_mse",
]


def _sq_terms(z, y):
    v = z - y
    return np.sum(v**2, axis=0), np.sum((z - z.mean(axis=0)) ** 2, axis=0)


def gap(z, y, slices=None) -> float:
    """The documented gap measure (module notes) of outputs ``y`` against data ``z``."""
    z = np.asarray(z, dtype=float)
    y = np.asarray(y, dtype=float)
    slices = slices or [slice(0, z.shape[0])]
    sse = np.zeros(z.shape[1])
    sst = np.zeros(z.shape[1])
    for sl in slices:
        a, b = _sq_terms(z[sl], y[sl])
        sse += a
        sst += b
    return float(math.sqrt(np.mean(sse / np.maximum(sst, 1e-300))))


def channel_gaps(z, y, slices=None) -> np.ndarray:
    """Per-channel normalised rms error sqrt(sse_k / sst_k)."""
    slices = slices or [slice(0, z.shape[0])]
    sse = np.zeros(z.shape[1])
    sst = np.zeros(z.shape[1])
    for sl in slices:
        a, b = _sq_terms(z[sl], y[sl])
        sse += a
        sst += b
    return np.sqrt(sse / np.maximum(sst, 1e-300))


def effective_sample_size(v, max_lag=None) -> float:
    """N / (1 + 2 sum_k rho_k) with a Bartlett window, for one residual channel.

    The lag window runs to the first lag where the autocorrelation falls below
    2/sqrt(N) (or ``max_lag``); negative sums are clipped so n_eff <= N.
    """
    v = np.asarray(v, dtype=float) - np.mean(v)
    n = v.size
    f = np.fft.rfft(v, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n] / n
    if acf[0] <= 0:
        return float(n)
    rho = acf / acf[0]
    limit = 2.0 / math.sqrt(n)
    if max_lag is None:
        below = np.nonzero(rho[1:] < limit)[0]
        max_lag = int(below[0]) + 1 if below.size else n // 4
    max_lag = max(1, min(int(3 * max_lag), n // 4))
    k = np.arange(1, max_lag + 1)
    tau = 1.0 + 2.0 * np.sum((1.0 - k / (max_lag + 1)) * rho[1 : max_lag + 1])
    return float(n / max(tau, 1.0))


def channel_effective_sizes(residuals) -> np.ndarray:
    """:func:`effective_sample_size` of every column of ``residuals``."""
    return np.array([effective_sample_size(residuals[:, k]) for k in range(residuals.shape[1])])


def delta_bic(residuals, residuals0, extra_params, n_eff=None) -> float:
    """BIC of a model against the baseline, with effective sample sizes.

    ``sum_k n_k ln(mse_k / mse0_k) + extra_params ln(sum_k n_k)``, where ``n_k`` is the
    effective number of independent residuals of channel k *under the model* (its own
    residual). The baseline's residual cannot set it: where a missing effect leaves slow
    structure (a vertical wind, a drift), that structure makes the baseline residual look
    strongly correlated and would discount the very evidence that explains it.
    ``n_eff`` may pass those sizes when the caller has them already.
    """
    if n_eff is None:
        n_eff = channel_effective_sizes(residuals)
    mse = np.mean(residuals**2, axis=0)
    mse0 = np.mean(residuals0**2, axis=0)
    return float(np.sum(n_eff * np.log(mse / mse0)) + extra_params * math.log(np.sum(n_eff)))


def holdout_score(gap_holdout, n_eff, extra_params, delta_chi2) -> float:
    """The ranking key: the holdout gap times sqrt(n / (n - k)) and exp(delta_chi2 / (2 N)).

    sqrt(n / (n - k)) is the unbiased-variance inflation of a gap for k parameters fitted
    on the same residuals (n the mean of the channels' effective sizes ``n_eff``);
    exp(delta_chi2 / (2 N)), N = sum(n_eff), expresses a change of the prior's chi-square
    as a factor on a gap (gap^2 ~ mse, and N ln of an mse ratio is the data's share of a
    Delta BIC), so the key ranks by the joint evidence of the holdout and the prior.
    """
    score = gap_holdout
    if extra_params > 0:
        n = float(np.mean(n_eff))
        score *= math.sqrt(n / max(n - extra_params, 1.0))
    if delta_chi2 != 0.0:
        score *= math.exp(delta_chi2 / (2.0 * float(np.sum(n_eff))))
    return score


def log_mse(residuals) -> float:
    """Concentrated output-error likelihood sum_k ln(mse_k): comparable across fits on the
    same data whatever noise covariance each estimated."""
    return float(np.sum(np.log(np.mean(residuals**2, axis=0))))
