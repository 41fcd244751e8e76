"""Output sensitivities of a simulated model by central differences (SIDPAC half steps).

The output-error iterations of :mod:`pendctl.identification.output_error` need
``dy/dp`` at every sample; this module forms them from ``2 n_p`` perturbed runs, all
passed to the model in one batch.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["central_difference_sensitivities"]


def _perturbation_sizes(p: np.ndarray, rel_step: float, abs_step: float) -> np.ndarray:
    # SIDPAC: 1 % of |p_j|, or an absolute 1e-4 for parameters at or near zero.
    return np.where(np.abs(p) <= abs_step, abs_step, rel_step * np.abs(p))


def central_difference_sensitivities(
    simulate_batch: Callable[[np.ndarray], np.ndarray],
    p,
    *,
    rel_step: float = 0.01,
    abs_step: float = 1e-4,
    lower=None,
    upper=None,
    y_nominal=None,
) -> np.ndarray:
    """Output sensitivities ``dy/dp`` by central differences with half steps.

    Parameter ``j`` is moved to ``p_j +/- delta_j / 2`` with ``delta_j = rel_step |p_j|``
    (``abs_step`` if ``|p_j| <= abs_step``) and the output difference is divided by
    ``delta_j`` (SIDPAC's half-step scheme). A perturbation that would cross a bound is
    clipped to it; a side whose outputs are non-finite is replaced by the nominal
    point (one-sided difference), which needs ``y_nominal``.

    Parameters
    ----------
    simulate_batch : callable
        ``P (B, n_p) -> Y (B, N, n_y)``.
    p : array_like, shape (n_p,)
    rel_step, abs_step : float
    lower, upper : array_like, optional
        Bounds the perturbed points must respect.
    y_nominal : array_like, shape (N, n_y), optional
        Outputs at ``p``, used only for one-sided fall-backs.

    Returns
    -------
    numpy.ndarray, shape (N, n_y, n_p)
        Non-finite entries mean both sides failed for that parameter.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> batch = lambda P: (P[:, None, 0] * t + P[:, None, 1] * t**2)[:, :, None]
    >>> S = central_difference_sensitivities(batch, [2.0, 3.0])
    >>> bool(np.allclose(S[:, 0, :], np.stack([t, t**2], axis=1)))
    True
    """
    p = np.asarray(p, dtype=float)
    n_params = p.size
    delta = _perturbation_sizes(p, rel_step, abs_step)
    lower = np.full(n_params, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    upper = np.full(n_params, np.inf) if upper is None else np.asarray(upper, dtype=float)
    hi = np.minimum(p + 0.5 * delta, upper)
    lo = np.maximum(p - 0.5 * delta, lower)
    clipped = (hi != p + 0.5 * delta) | (lo != p - 0.5 * delta)
    P = np.tile(p, (2 * n_params, 1))
    idx = np.arange(n_params)
    P[idx, idx] = hi
    P[n_params + idx, idx] = lo
    Y = np.asarray(simulate_batch(P), dtype=float)
    Y_hi, Y_lo = Y[:n_params], Y[n_params:]
    step = np.where(clipped, hi - lo, delta)
    bad_hi = ~np.all(np.isfinite(Y_hi), axis=(1, 2))
    bad_lo = ~np.all(np.isfinite(Y_lo), axis=(1, 2))
    if (bad_hi | bad_lo).any() and y_nominal is not None:
        y0 = np.asarray(y_nominal, dtype=float)
        for j in np.flatnonzero(bad_hi & ~bad_lo):
            Y_hi[j], step[j] = y0, p[j] - lo[j]
        for j in np.flatnonzero(bad_lo & ~bad_hi):
            Y_lo[j], step[j] = y0, hi[j] - p[j]
    with np.errstate(invalid="ignore", divide="ignore"):
        S = (Y_hi - Y_lo) / step[:, None, None]
    return np.ascontiguousarray(S.transpose(1, 2, 0))
