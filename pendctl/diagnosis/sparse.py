"""Sparse-regression suggestion of a missing term from a residual (SINDy-style STLSQ).

When no candidate closes a significant gap, the diagnosis says what the residual looks
like: the second derivative of the smoothed output residual r is regressed on a small
library of state functions plus r and r_dot themselves (the linearised error dynamics),
by sequentially thresholded least squares; the surviving state terms are the suggestion.
"""

from __future__ import annotations

import numpy as np

__all__ = ["stlsq", "suggest_terms"]


def stlsq(X, y, threshold=0.1, iterations=10):
    """Sequentially thresholded least squares on standardised columns.

    Returns coefficients for the standardised columns (|c| < threshold * max|c| zeroed).
    """
    scale = np.std(X, axis=0)
    scale[scale == 0] = 1.0
    Xs = X / scale
    coef = np.linalg.lstsq(Xs, y, rcond=None)[0]
    for _ in range(iterations):
        small = np.abs(coef) < threshold * np.max(np.abs(coef))
        coef[small] = 0.0
        big = ~small
        if not np.any(big):
            break
        coef[big] = np.linalg.lstsq(Xs[:, big], y, rcond=None)[0]
    return coef


def _smooth(x, k):
    kernel = np.ones(2 * k + 1) / (2 * k + 1)
    return np.convolve(np.pad(x, k, mode="edge"), kernel, mode="valid")


def suggest_terms(time_s, residual, angle, rate, threshold=0.15, max_terms=3):
    """Describe an output residual by the state terms that best drive it.

    Returns a list of short strings: the residual's rms and dominant terms with their
    share of the explained variance.
    """
    t = np.asarray(time_s, dtype=float)
    dt = float(np.median(np.diff(t)))
    k = max(1, int(round(1.0 / dt)))
    r = _smooth(np.asarray(residual, dtype=float), k)
    r_dot = np.gradient(r, t)
    r_ddot = np.gradient(_smooth(r_dot, k), t)
    th = np.asarray(angle, dtype=float)
    thd = np.asarray(rate, dtype=float)
    library = {
        "1": np.ones_like(th),
        "theta": th,
        "theta_dot": thd,
        "theta^3": th**3,
        "theta^2 theta_dot": th**2 * thd,
        "theta_dot^3": thd**3,
        "theta_dot|theta_dot|": thd * np.abs(thd),
        "sign(theta_dot)": np.tanh(thd / (0.05 * np.std(thd) + 1e-12)),
    }
    names = list(library) + ["r", "r_dot"]
    X = np.column_stack(list(library.values()) + [r, r_dot])
    sl = slice(2 * k, -2 * k or None)
    coef = stlsq(X[sl], r_ddot[sl], threshold=threshold)
    contrib = np.array(
        [np.var(X[sl, j] / (np.std(X[sl, j]) or 1.0) * coef[j]) for j in range(len(names))]
    )
    order = [j for j in np.argsort(-contrib) if names[j] not in ("r", "r_dot") and coef[j] != 0]
    total = np.sum(contrib) or 1.0
    out = [f"theta residual rms {np.std(residual):.3g} rad"]
    for j in order[:max_terms]:
        out.append(
            f"suggested term: {names[j]} "
            f"(share {100 * contrib[j] / total:.0f} % of the fitted residual dynamics)"
        )
    if len(out) == 1:
        out.append("no state term explains the residual dynamics (looks like noise or an input)")
    return out
