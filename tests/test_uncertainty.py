"""Cramer-Rao and colored-residual covariances: direct formulas and a Monte Carlo check
of interval coverage under white and AR(1) output noise.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from pendctl.identification import (
    OutputErrorEstimator,
    colored_residual_covariance,
    correlation_matrix,
    cost_gradient,
    information_matrix,
    pseudo_inverse,
    residual_autocorrelation,
)


def _direct_colored(S, v, R, unbiased=False, max_lag=None, bartlett=False):
    """The Morelli-Klein double sum written out sample by sample."""
    n, n_y, _ = S.shape
    R_inv = np.linalg.inv(np.diag(R))
    M = sum(S[i].T @ R_inv @ S[i] for i in range(n))
    M_inv = np.linalg.inv(M)

    def R_vv(k):  # E[v_i v_j'] with k = i - j
        if k < 0:
            return R_vv(-k).T
        acc = sum(np.outer(v[m + k], v[m]) for m in range(n - k))
        return acc / ((n - k) if unbiased else n)

    mid = np.zeros_like(M)
    for i in range(n):
        for j in range(n):
            k = i - j
            if max_lag is not None and abs(k) > max_lag:
                continue
            w = 1.0 - abs(k) / (max_lag + 1.0) if bartlett else 1.0
            mid += w * S[i].T @ R_inv @ R_vv(k) @ R_inv @ S[j]
    return M_inv @ mid @ M_inv


@pytest.fixture(scope="module")
def small_problem():
    rng = np.random.default_rng(11)
    n, n_y, n_p = 40, 2, 3
    S = rng.normal(size=(n, n_y, n_p))
    v = lfilter([1.0], [1.0, -0.7], rng.normal(size=(n, n_y)), axis=0)
    v[:, 1] += 0.5 * v[:, 0]  # cross-correlated outputs
    return S, v, np.array([0.5, 2.0])


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"autocorrelation": "unbiased"},
        {"max_lag": 5, "lag_window": "rectangular"},
        {"max_lag": 7, "lag_window": "bartlett"},
        {"max_lag": 6, "autocorrelation": "unbiased", "lag_window": "rectangular"},
    ],
)
def test_colored_covariance_equals_direct_double_sum(small_problem, options):
    S, v, R = small_problem
    fast = colored_residual_covariance(S, v, R, **options)
    direct = _direct_colored(
        S,
        v,
        R,
        unbiased=options.get("autocorrelation") == "unbiased",
        max_lag=options.get("max_lag"),
        bartlett=options.get("lag_window") == "bartlett",
    )
    np.testing.assert_allclose(fast, direct, rtol=1e-11, atol=1e-14 * np.abs(direct).max())


def test_information_matrix_and_gradient_against_loops(small_problem):
    S, v, R = small_problem
    R_inv = np.diag(1.0 / R)
    M_loop = sum(S[i].T @ R_inv @ S[i] for i in range(S.shape[0]))
    g_loop = sum(S[i].T @ R_inv @ v[i] for i in range(S.shape[0]))
    np.testing.assert_allclose(information_matrix(S, R), M_loop, rtol=1e-13)
    np.testing.assert_allclose(information_matrix(S, np.diag(R)), M_loop, rtol=1e-13)
    np.testing.assert_allclose(cost_gradient(S, v, R), g_loop, rtol=1e-12)
    with pytest.raises(ValueError, match="noise_covariance"):
        information_matrix(S, [1.0, -1.0])


def test_pseudo_inverse_drops_null_directions():
    a = np.array([1.0, 2.0, 0.0])
    b = np.array([0.0, 1.0, 1.0])
    M = np.outer(a, a) + 3.0 * np.outer(b, b)  # rank 2
    M_inv, rank = pseudo_inverse(M)
    assert rank == 2
    np.testing.assert_allclose(M @ M_inv @ M, M, atol=1e-12)
    np.testing.assert_allclose(M_inv, np.linalg.pinv(M), atol=1e-12)
    full_inv, rank = pseudo_inverse(np.diag([4.0, 1e-3]))
    assert rank == 2
    np.testing.assert_allclose(full_inv, np.diag([0.25, 1e3]))


def test_residual_autocorrelation_against_sums():
    v = np.random.default_rng(2).normal(size=(30, 2))
    r = residual_autocorrelation(v, max_lag=4)
    ru = residual_autocorrelation(v, max_lag=4, unbiased=True)
    for k in range(5):
        acc = sum(np.outer(v[m + k], v[m]) for m in range(30 - k))
        np.testing.assert_allclose(r[k], acc / 30, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ru[k], acc / (30 - k), rtol=1e-12, atol=1e-15)


def test_correlation_matrix():
    C = np.array([[4.0, 1.2], [1.2, 1.0]])
    np.testing.assert_allclose(correlation_matrix(C), [[1.0, 0.6], [0.6, 1.0]])


@pytest.mark.slow
def test_colored_covariance_of_white_residuals_on_a_large_record():
    # Its wall time is measured in benchmarks/bench_covariance.py.
    rng = np.random.default_rng(4)
    S = rng.normal(size=(10_000, 5, 20))
    v = rng.normal(size=(10_000, 5))
    cov = colored_residual_covariance(S, v, np.ones(5))
    # White residuals and broadband sensitivities: corrected ~ Cramer-Rao.
    cr, _ = pseudo_inverse(information_matrix(S, np.ones(5)))
    ratio = np.sqrt(np.diag(cov) / np.diag(cr))
    assert np.all(np.abs(ratio - 1.0) < 0.1)


# --------------------------------------------------------------------------------------
# Monte Carlo: first-order lag y' = -a y + b u, random binary input, AR(1) output noise
# --------------------------------------------------------------------------------------

DT_S, N_SAMPLES, N_RUNS = 0.05, 4000, 200
TRUTH = np.array([1.5, 2.0])
_INPUT = np.repeat(np.random.default_rng(123).choice([-1.0, 1.0], N_SAMPLES // 10), 10)


def _lag_batch(P):
    out = np.empty((P.shape[0], N_SAMPLES, 1))
    for k, (a, b) in enumerate(P):
        phi = np.exp(-a * DT_S)  # exact zero-order-hold discretisation
        out[k, :, 0] = lfilter([0.0, b * (1.0 - phi) / a], [1.0, -phi], _INPUT)
    return out


def _ar1_noise(seed, ar_coefficient, n_samples, sigma=0.1):
    e = np.random.default_rng(seed).normal(0.0, sigma, n_samples)
    # AR(1) scaled to a marginal standard deviation of sigma.
    return lfilter([np.sqrt(1.0 - ar_coefficient**2)], [1.0, -ar_coefficient], e)


def _monte_carlo(model_batch, truth, ar_coefficient, p_start):
    """Coverage of 95 % intervals: Cramer-Rao, automatic lag window, all lags."""
    y_true = model_batch(truth[None])[0]
    n_samples = y_true.shape[0]
    estimates, se = [], {"cr": [], "auto": [], "all_lags": []}
    for seed in range(N_RUNS):
        est = OutputErrorEstimator(None, p_start, model_batch=model_batch)
        fit = est.fit(y_true + _ar1_noise(seed, ar_coefficient, n_samples)[:, None])
        assert fit.converged, fit.message
        all_lags = colored_residual_covariance(
            est.sensitivities(), fit.residuals, np.diag(fit.R), information_inverse=fit.covariance
        )
        estimates.append(fit.parameters)
        se["cr"].append(fit.stderr)
        se["auto"].append(fit.stderr_colored)
        se["all_lags"].append(np.sqrt(np.diag(all_lags)))
    error = np.abs(np.asarray(estimates) - truth)
    out = {"scatter": np.std(estimates, axis=0, ddof=1)}
    for key, values in se.items():
        values = np.asarray(values)
        out[f"coverage_{key}"] = np.mean(error <= 1.96 * values, axis=0)
        out[f"se_{key}"] = values.mean(axis=0)
    return out


# Binomial sd of a 95 % coverage over 200 runs: 0.015. Bands below are ~4 sd wide.


@pytest.mark.slow
def test_coverage_broadband_white_noise():
    mc = _monte_carlo(_lag_batch, TRUTH, 0.0, [1.0, 1.0])
    # Measured: CR 0.960 / 0.955, auto window 0.960 / 0.950, all lags 0.965 / 0.955.
    for key in ("cr", "auto", "all_lags"):
        assert np.all((mc[f"coverage_{key}"] > 0.9) & (mc[f"coverage_{key}"] < 0.99)), key
    np.testing.assert_allclose(mc["se_auto"], mc["se_cr"], rtol=0.02)
    np.testing.assert_allclose(mc["se_all_lags"], mc["se_cr"], rtol=0.05)
    np.testing.assert_allclose(mc["se_cr"], mc["scatter"], rtol=0.15)


@pytest.mark.slow
def test_coverage_broadband_colored_noise():
    mc = _monte_carlo(_lag_batch, TRUTH, 0.9, [1.0, 1.0])
    # Measured: CR 0.43 / 0.515 (the bound is ~3.4x too small); auto window
    # 0.920 / 0.955; all lags 0.925 / 0.955; colored SE within 8 % of the scatter.
    assert np.all(mc["coverage_cr"] < 0.7)
    for key in ("auto", "all_lags"):
        assert np.all((mc[f"coverage_{key}"] > 0.88) & (mc[f"coverage_{key}"] < 0.99)), key
        np.testing.assert_allclose(mc[f"se_{key}"], mc["scatter"], rtol=0.15)
    assert np.all(mc["se_auto"] > 2.5 * mc["se_cr"])


# Narrow-band sensitivities: amplitude of a sinusoid with 10 periods in the record.
_NB_TIME_S = np.arange(2000) * 0.05
_NB_OMEGA = 2 * np.pi * 10 / _NB_TIME_S[-1]
_NB_REGRESSORS = np.stack([np.sin(_NB_OMEGA * _NB_TIME_S), np.cos(_NB_OMEGA * _NB_TIME_S)])


def _sinusoid_batch(P):
    return (P @ _NB_REGRESSORS)[:, :, None]


@pytest.mark.slow
def test_coverage_narrowband_sensitivities():
    truth = np.array([0.3, -0.2])
    white = _monte_carlo(_sinusoid_batch, truth, 0.0, [0.0, 0.0])
    colored = _monte_carlo(_sinusoid_batch, truth, 0.9, [0.0, 0.0])
    # Measured, white: CR 0.940 / 0.945, auto 0.945 / 0.945, all lags 0.655 / 0.665 (the
    # fit removes the residual power at the sinusoid's frequency: SE ratio 0.54).
    # AR(1) 0.9: CR 0.325 / 0.355, auto 0.925 / 0.905, all lags 0.625 / 0.635.
    for mc in (white, colored):
        assert np.all((mc["coverage_auto"] > 0.87) & (mc["coverage_auto"] < 0.99))
        assert np.all(mc["coverage_all_lags"] < 0.8)
    assert np.all((white["coverage_cr"] > 0.9) & (white["coverage_cr"] < 0.99))
    assert np.all(colored["coverage_cr"] < 0.6)
    # With every lag kept, the bracket is (1/N) sum_s G(s) G(s)' with G(s) the
    # sensitivity-residual cross-sum at shift s. For a fitted sinusoid in white noise
    # E[G G'] ~ M f (1 - f), f = |s| / N, instead of M (1 - f): the bracket is ~M / 3
    # and the SE ratio ~1/sqrt(3) = 0.577 (measured 0.54).
    np.testing.assert_allclose(white["se_all_lags"] / white["se_cr"], 3**-0.5, atol=0.06)
