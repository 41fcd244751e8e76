"""Colored-residual covariance on a long record (``benchmarks/run.py covariance``).

:func:`pendctl.identification.colored_residual_covariance` (the Morelli-Klein correction of
the Cramer-Rao bound for colored residuals) on N = 10^4 samples, n_y = 5 outputs and
n_p = 20 parameters, white residuals and random sensitivities. The FFT-based sum used to
take 0.15 s here; the direct double sum over lags is O(N^2) and takes minutes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import median_time  # noqa: E402

from pendctl.identification import colored_residual_covariance  # noqa: E402

N, N_Y, N_P = 10_000, 5, 20


def run():
    rng = np.random.default_rng(4)
    S = rng.normal(size=(N, N_Y, N_P))
    v = rng.normal(size=(N, N_Y))
    R = np.ones(N_Y)
    colored_residual_covariance(S[:100], v[:100], R)  # warm up the FFT plans
    t = median_time(lambda: colored_residual_covariance(S, v, R), repeat=7)
    print(
        f"colored_residual_covariance, N = {N}, n_y = {N_Y}, n_p = {N_P}: "
        f"{t * 1e3:.0f} ms (median of 7; target < 1 s)"
    )
