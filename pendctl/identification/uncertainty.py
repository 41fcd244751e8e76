"""Parameter uncertainty for output-error estimation.

Two covariance estimates of an output-error estimate are provided:

* the Cramer-Rao bound ``M^+``, with the Fisher information matrix
  ``M = sum_i S_i' R^-1 S_i`` (``S_i`` the output sensitivities at sample ``i``,
  ``R`` the output-noise covariance). It assumes white residuals.
* the colored-residual correction of Morelli and Klein (SIDPAC ``m_colores``),

  .. math::

     \\mathrm{Cov} = M^{-1} \\Big[\\sum_i \\sum_j S_i^T R^{-1} R_{vv}(i-j) R^{-1} S_j\\Big] M^{-1},

  with ``R_vv(k)`` the sample autocorrelation of the residuals. Real residuals are
  rarely white (unmodelled dynamics, turbulence, sensor filters), and the Cramer-Rao
  bound then understates the scatter of the estimates, often by a factor of 2 to 10.

The double sum runs over all sample pairs; it is evaluated exactly in the frequency
domain (zero-padded FFTs, ``O(N log N)``), so ``N = 10^4`` samples, five outputs and
twenty parameters take about 0.2 s. With every lag kept (``m_colores``) the bracket is
the residual periodogram weighted by the sensitivity spectra: right for broadband
sensitivities, biased low for narrow-band ones (a lightly damped oscillation), where
the fit itself removes the residual power in the band. A Bartlett lag window of
automatic length (:func:`automatic_max_lag`, Andrews 1991) fixes that and is what
:class:`~pendctl.identification.output_error.OutputErrorEstimator` uses by default.

References
----------
E. A. Morelli and V. Klein, "Determining the accuracy of maximum likelihood parameter
estimates with colored residuals", NASA CR-194893, 1994.
V. Klein and E. A. Morelli, *Aircraft System Identification: Theory and Practice*,
AIAA, 2006, Sec. 6.3.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> t = np.linspace(0.0, 10.0, 2001)
>>> S = rng.normal(size=(t.size, 1, 2))  # broadband sensitivities (N, n_y, n_p)
>>> v = rng.normal(0.0, 0.1, (t.size, 1))  # white residuals
>>> cov_cr, rank = pseudo_inverse(information_matrix(S, [0.01]))
>>> cov_col = colored_residual_covariance(S, v, [0.01])
>>> ratio = np.sqrt(np.diag(cov_col) / np.diag(cov_cr))
>>> bool(np.all(np.abs(ratio - 1.0) < 0.1))
True
"""

from __future__ import annotations

import math

import numpy as np
import scipy.fft

__all__ = [
    "information_matrix",
    "cost_gradient",
    "pseudo_inverse",
    "stderr_from_covariance",
    "correlation_matrix",
    "residual_autocorrelation",
    "automatic_max_lag",
    "colored_residual_covariance",
]


def _as_noise_inverse(noise_covariance, n_outputs: int) -> np.ndarray:
    """``R^-1`` as an (n_y, n_y) matrix from a diagonal vector or a full matrix."""
    R = np.asarray(noise_covariance, dtype=float)
    if R.ndim == 1:
        if R.shape != (n_outputs,):
            raise ValueError(
                f"noise_covariance: expected {n_outputs} diagonal entries, got {R.size}"
            )
        if np.any(~np.isfinite(R)) or np.any(R <= 0.0):
            raise ValueError("noise_covariance: diagonal entries must be finite and positive")
        return np.diag(1.0 / R)
    if R.shape != (n_outputs, n_outputs):
        raise ValueError(
            f"noise_covariance: expected shape ({n_outputs}, {n_outputs}), got {R.shape}"
        )
    if not np.all(np.isfinite(R)):
        raise ValueError("noise_covariance: entries must be finite")
    return np.linalg.inv(R)


def _check_sensitivities(sensitivities) -> np.ndarray:
    S = np.asarray(sensitivities, dtype=float)
    if S.ndim != 3:
        raise ValueError(f"sensitivities: expected shape (N, n_y, n_p), got {S.shape}")
    return S


def information_matrix(sensitivities, noise_covariance) -> np.ndarray:
    """Fisher information matrix ``M = sum_i S_i' R^-1 S_i`` of an output-error fit.

    Parameters
    ----------
    sensitivities : array_like, shape (N, n_y, n_p)
        Output sensitivities ``dy_i/dp`` at each sample.
    noise_covariance : array_like, shape (n_y,) or (n_y, n_y)
        Output-noise covariance ``R`` (diagonal entries or the full matrix).

    Returns
    -------
    numpy.ndarray, shape (n_p, n_p)
        Symmetric positive semi-definite information matrix.
    """
    S = _check_sensitivities(sensitivities)
    R_inv = _as_noise_inverse(noise_covariance, S.shape[1])
    n_p = S.shape[2]
    weighted = np.einsum("ij,kjb->kib", R_inv, S).reshape(-1, n_p)
    M = S.reshape(-1, n_p).T @ weighted
    return 0.5 * (M + M.T)


def cost_gradient(sensitivities, residuals, noise_covariance) -> np.ndarray:
    """Descent direction ``g = sum_i S_i' R^-1 v_i`` (minus the gradient of the cost).

    Parameters
    ----------
    sensitivities : array_like, shape (N, n_y, n_p)
    residuals : array_like, shape (N, n_y)
        ``v = z - y``, measured minus model outputs.
    noise_covariance : array_like, shape (n_y,) or (n_y, n_y)

    Returns
    -------
    numpy.ndarray, shape (n_p,)
    """
    S = _check_sensitivities(sensitivities)
    v = np.asarray(residuals, dtype=float)
    if v.shape != S.shape[:2]:
        raise ValueError(f"residuals: expected shape {S.shape[:2]}, got {v.shape}")
    R_inv = _as_noise_inverse(noise_covariance, S.shape[1])
    return np.einsum("kia,ij,kj->a", S, R_inv, v)


def pseudo_inverse(matrix, rcond: float | None = None) -> tuple[np.ndarray, int]:
    """SVD pseudo-inverse that drops singular values below ``rcond * sigma_max``.

    Parameters
    ----------
    matrix : array_like, shape (n, n)
    rcond : float, optional
        Relative singular-value cut-off. Default ``n * eps``. The SIDPAC output-error
        routine uses ``N * eps`` with ``N`` the number of samples.

    Returns
    -------
    inverse : numpy.ndarray, shape (n, n)
    rank : int
        Number of singular values kept.
    """
    A = np.asarray(matrix, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"matrix: expected a square matrix, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError("matrix: entries must be finite")
    if rcond is None:
        rcond = A.shape[0] * np.finfo(float).eps
    U, sigma, Vt = np.linalg.svd(A)
    if sigma.size == 0 or sigma[0] == 0.0:
        return np.zeros_like(A.T), 0
    keep = sigma / sigma[0] >= rcond
    inv_sigma = np.where(keep, 1.0 / np.where(keep, sigma, 1.0), 0.0)
    return (Vt.T * inv_sigma) @ U.T, int(keep.sum())


def stderr_from_covariance(covariance) -> np.ndarray:
    """Standard errors ``sqrt(diag(Cov))`` (negative round-off on the diagonal gives NaN)."""
    C = np.asarray(covariance, dtype=float)
    d = np.diag(C)
    with np.errstate(invalid="ignore"):
        return np.where(d >= 0.0, np.sqrt(np.abs(d)), np.nan)


def correlation_matrix(covariance) -> np.ndarray:
    """Correlation matrix ``C_ij / sqrt(C_ii C_jj)``; rows of zero variance are NaN."""
    C = np.asarray(covariance, dtype=float)
    se = stderr_from_covariance(C)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = C / np.outer(se, se)
    corr = np.clip(corr, -1.0, 1.0)
    finite = np.isfinite(se) & (se > 0.0)
    np.fill_diagonal(corr, np.where(finite, 1.0, np.nan))
    return corr


def _fft_length(n_samples: int) -> int:
    # Zero padding to at least 2N - 1 makes circular correlation and convolution
    # equal to the linear ones for every lag |k| < N.
    return scipy.fft.next_fast_len(2 * n_samples - 1, real=True)


def residual_autocorrelation(residuals, max_lag: int | None = None, unbiased: bool = False):
    """Sample auto- and cross-correlation matrices of the residuals.

    ``R_vv(k) = (1/N) sum_m v(m+k) v(m)'`` for ``k = 0..max_lag`` (the biased
    estimate; it is the autocorrelation of a positive semi-definite sequence), or with
    ``1/(N-k)`` when ``unbiased``. Negative lags follow from ``R_vv(-k) = R_vv(k)'``.

    Parameters
    ----------
    residuals : array_like, shape (N,) or (N, n_y)
    max_lag : int, optional
        Largest lag returned, default ``N - 1``.
    unbiased : bool, default False

    Returns
    -------
    numpy.ndarray, shape (max_lag + 1, n_y, n_y)
        ``out[k, c, d] = R_vv(k)[c, d]``; no mean is removed.

    Examples
    --------
    >>> import numpy as np
    >>> r = residual_autocorrelation(np.array([1.0, -1.0, 1.0, -1.0]))
    >>> r[:, 0, 0].tolist()
    [1.0, -0.75, 0.5, -0.25]
    """
    v = np.asarray(residuals, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    if v.ndim != 2 or v.shape[0] < 1:
        raise ValueError(f"residuals: expected shape (N,) or (N, n_y), got {v.shape}")
    n_samples = v.shape[0]
    max_lag = n_samples - 1 if max_lag is None else int(max_lag)
    if not 0 <= max_lag < n_samples:
        raise ValueError(f"max_lag: must be in [0, {n_samples - 1}], got {max_lag}")
    circular = _circular_cross_correlation(v)
    lags = np.arange(max_lag + 1)
    norm = (n_samples - lags) if unbiased else np.full(lags.size, n_samples)
    return circular[: max_lag + 1] / norm[:, None, None]


def _circular_cross_correlation(v: np.ndarray) -> np.ndarray:
    """``out[k, c, d] = sum_m v_c(m+k) v_d(m)`` in circular layout (index L-k is lag -k)."""
    n_fft = _fft_length(v.shape[0])
    V = scipy.fft.rfft(v, n=n_fft, axis=0)
    cross = V[:, :, None] * np.conj(V[:, None, :])
    return scipy.fft.irfft(cross, n=n_fft, axis=0)


def automatic_max_lag(residuals) -> int:
    """Lag-window length from an AR(1) fit of each residual channel (Andrews, 1991).

    For the Bartlett window the asymptotically mean-square-optimal bandwidth is
    ``1.1447 (alpha N)^(1/3)`` with ``alpha = 4 rho^2 / ((1 - rho)^2 (1 + rho)^2)`` and
    ``rho`` the lag-one autocorrelation; the largest value over the channels is used.

    Parameters
    ----------
    residuals : array_like, shape (N,) or (N, n_y)

    Returns
    -------
    int
        ``max_lag`` for :func:`colored_residual_covariance` (0 for white residuals).

    References
    ----------
    D. W. K. Andrews, "Heteroskedasticity and autocorrelation consistent covariance
    matrix estimation", *Econometrica* 59(3), 1991, 817-858.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> e = np.random.default_rng(0).normal(size=4000)
    >>> automatic_max_lag(e) < 5, 40 < automatic_max_lag(lfilter([1], [1, -0.9], e)) < 120
    (True, True)
    """
    v = np.asarray(residuals, dtype=float)
    v = v[:, None] if v.ndim == 1 else v
    n_samples = v.shape[0]
    if n_samples < 3:
        return 0
    r = residual_autocorrelation(v, max_lag=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.diagonal(r[1]) / np.diagonal(r[0])
    rho = np.clip(np.nan_to_num(rho), -0.99, 0.99)
    alpha = 4.0 * rho**2 / ((1.0 - rho) ** 2 * (1.0 + rho) ** 2)
    bandwidth = 1.1447 * (alpha.max() * n_samples) ** (1.0 / 3.0)
    # Bartlett weights 1 - |k| / (max_lag + 1) vanish at the bandwidth.
    return int(min(max(math.ceil(bandwidth) - 1, 0), n_samples - 1))


def colored_residual_covariance(
    sensitivities,
    residuals,
    noise_covariance,
    *,
    information_inverse=None,
    autocorrelation: str = "biased",
    max_lag: int | str | None = None,
    lag_window: str = "bartlett",
    rcond: float | None = None,
) -> np.ndarray:
    """Parameter covariance corrected for colored residuals (Morelli and Klein).

    ``Cov = M^+ [sum_i sum_j S_i' R^-1 R_vv(i-j) R^-1 S_j] M^+``, with ``R_vv(k)`` the
    residual auto/cross-correlation matrices of :func:`residual_autocorrelation` and
    ``R_vv(i-j)`` standing for ``E[v_i v_j']``. The double sum over all sample pairs is
    evaluated exactly through zero-padded FFTs.

    Parameters
    ----------
    sensitivities : array_like, shape (N, n_y, n_p)
        Output sensitivities at the estimate.
    residuals : array_like, shape (N, n_y)
        Residuals ``z - y`` at the estimate.
    noise_covariance : array_like, shape (n_y,) or (n_y, n_y)
        The ``R`` of the cost function (usually the mean squared residuals).
    information_inverse : array_like, shape (n_p, n_p), optional
        ``M^+`` if already computed; otherwise it is formed from the sensitivities.
    autocorrelation : {"biased", "unbiased"}, default "biased"
        ``1/N`` or ``1/(N-|k|)`` normalisation of ``R_vv(k)``. The biased estimate keeps
        the bracketed matrix positive semi-definite; SIDPAC ``m_colores`` uses the
        unbiased one, whose large-lag terms are noisy.
    max_lag : int or "auto", optional
        Drop lags ``|k| > max_lag``. The default keeps all ``N - 1`` lags, as
        ``m_colores``; the bracket is then the residual periodogram weighted by the
        sensitivity spectra. That is accurate for broadband sensitivities (rich
        inputs), but for narrow-band ones (a lightly damped or self-excited
        oscillation) it scatters from record to record and is biased low, because
        the fit removes the residual power exactly in the band of the sensitivities.
        A lag window smooths the spectrum instead; ``"auto"`` takes the length from
        :func:`automatic_max_lag`.
    lag_window : {"bartlett", "rectangular"}, default "bartlett"
        Taper applied with ``max_lag``: ``1 - |k|/(max_lag + 1)`` keeps the bracket
        positive semi-definite; "rectangular" truncates without a taper.
    rcond : float, optional
        Cut-off for the pseudo-inverse of ``M`` (see :func:`pseudo_inverse`).

    Returns
    -------
    numpy.ndarray, shape (n_p, n_p)
        Symmetric covariance matrix; ``sqrt(diag(...))`` are the corrected standard
        errors. For white residuals it approaches ``M^+``.
    """
    S = _check_sensitivities(sensitivities)
    v = _check_residuals(residuals, S.shape)
    if autocorrelation not in ("biased", "unbiased"):
        raise ValueError(
            f"autocorrelation: expected 'biased' or 'unbiased', got {autocorrelation!r}"
        )
    R_inv = _as_noise_inverse(noise_covariance, S.shape[1])
    M_inv = _information_inverse(S, noise_covariance, information_inverse, rcond)
    R_vv_hat = _windowed_residual_spectrum(v, autocorrelation, max_lag, lag_window)
    bracket = _colored_bracket(S, R_inv, R_vv_hat, _fft_length(S.shape[0]))
    cov = M_inv @ bracket @ M_inv.T
    return 0.5 * (cov + cov.T)


def _check_residuals(residuals, sensitivity_shape) -> np.ndarray:
    n_samples, n_outputs, _ = sensitivity_shape
    v = np.asarray(residuals, dtype=float)
    if v.ndim == 1 and n_outputs == 1:
        v = v[:, None]
    if v.shape != (n_samples, n_outputs):
        raise ValueError(f"residuals: expected shape {(n_samples, n_outputs)}, got {v.shape}")
    return v


def _information_inverse(S, noise_covariance, information_inverse, rcond) -> np.ndarray:
    """The given ``M^+`` (shape-checked), or the pseudo-inverse of ``M`` formed from ``S``."""
    n_params = S.shape[2]
    if information_inverse is None:
        M = information_matrix(S, noise_covariance)
        information_inverse, _ = pseudo_inverse(M, rcond)
    M_inv = np.asarray(information_inverse, dtype=float)
    if M_inv.shape != (n_params, n_params):
        raise ValueError(
            f"information_inverse: expected shape ({n_params}, {n_params}), got {M_inv.shape}"
        )
    return M_inv


def _windowed_residual_spectrum(v, autocorrelation: str, max_lag, lag_window: str):
    """FFT of the residual correlation sequence, normalised, cut and tapered over lags.

    Returns ``R_vv_hat`` of shape ``(F, n_y, n_y)`` on the zero-padded FFT grid.
    """
    n_samples = v.shape[0]
    n_fft = _fft_length(n_samples)
    # Lag sequence of R_vv in circular layout, with the chosen normalisation and cut.
    lag_seq = _circular_cross_correlation(v)
    lag = np.arange(n_fft)
    lag = np.where(lag < n_fft - lag, lag, lag - n_fft)  # signed lag of each slot
    valid = np.abs(lag) < n_samples
    taper = np.ones(n_fft)
    if isinstance(max_lag, str):
        if max_lag != "auto":
            raise ValueError(f"max_lag: expected an integer, None or 'auto', got {max_lag!r}")
        max_lag = automatic_max_lag(v)
    if max_lag is not None:
        if max_lag < 0:
            raise ValueError(f"max_lag: must be >= 0, got {max_lag}")
        if lag_window not in ("bartlett", "rectangular"):
            raise ValueError(
                f"lag_window: expected 'bartlett' or 'rectangular', got {lag_window!r}"
            )
        valid &= np.abs(lag) <= max_lag
        if lag_window == "bartlett":
            taper = 1.0 - np.abs(lag) / (max_lag + 1.0)
    norm = (n_samples - np.abs(lag)) if autocorrelation == "unbiased" else np.full(n_fft, n_samples)
    weights = np.where(valid, taper / np.maximum(norm, 1), 0.0)
    return scipy.fft.rfft(lag_seq * weights[:, None, None], axis=0)  # (F, n_y, n_y)


def _colored_bracket(S, R_inv, R_vv_hat, n_fft: int) -> np.ndarray:
    """``sum_i sum_j S_i' R^-1 R_vv(i-j) R^-1 S_j`` from the residual spectrum."""
    n_outputs, n_params = S.shape[1], S.shape[2]
    # A_i = R^-1 S_i. The bracket is sum_i A_i' B_i with B = R_vv * A (a linear
    # convolution over lags), i.e. (1/L) sum_f A_hat(f)^H R_vv_hat(f) A_hat(f).
    A = np.einsum("ij,kjb->kib", R_inv, S)
    A_hat = scipy.fft.rfft(A, n=n_fft, axis=0)  # (F, n_y, n_p)
    # rfft keeps f = 0..L/2; the other half contributes the complex conjugates.
    freq_weight = np.full(A_hat.shape[0], 2.0 / n_fft)
    freq_weight[0] = 1.0 / n_fft
    if n_fft % 2 == 0:
        freq_weight[-1] = 1.0 / n_fft
    A_hat = np.ascontiguousarray(A_hat.transpose(1, 0, 2))  # (n_y, F, n_p)
    coeff = freq_weight[:, None, None] * R_vv_hat  # (F, n_y, n_y)
    bracket = np.zeros((n_params, n_params))
    for c in range(n_outputs):
        # B_c(f) = sum_d R_vv_hat(f)[c, d] A_d(f); then sum_f A_c(f)^H B_c(f).
        B_c = np.einsum("fd,dfb->fb", coeff[:, c, :], A_hat)
        bracket += (np.conj(A_hat[c]).T @ B_c).real
    return 0.5 * (bracket + bracket.T)
