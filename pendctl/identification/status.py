"""What a fit may claim: identifiability, bounds, convergence and plausibility.

An optimiser that stops because its step and cost changes are small has found a
stationary point, not necessarily an estimate: a parameter the data carry no information
about keeps its start value (with a Cramer-Rao error of zero, since the pseudo-inverse
drops its direction), a parameter pushed onto a bound is not at a stationary point of the
likelihood at all, and a model fitted to mislabelled columns can be stationary and far
from the data. :func:`fit_status` combines the three conditions of a trustworthy
estimate (the optimiser's criteria, a full-rank information matrix, no estimate on a
bound); :func:`residual_checks` tests whether the residuals can be measurement noise.

Status values (docs/cli.md, ``identify``): ``"converged"``, ``"not_converged"``,
``"not_identifiable"``, ``"at_bound"`` and ``"implausible"``.

Examples
--------
>>> import numpy as np
>>> M = np.array([[4.0, 0.0], [0.0, 0.0]])  # the outputs do not depend on p1
>>> identifiability(M, np.array([1.0, 2.0]), ("p0", "p1"), rcond=1e-12)
{'p1': 'no information: the outputs do not depend on it'}
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "STATUSES",
    "identifiability",
    "fit_status",
    "residual_checks",
]

#: Every status a fit can end with, the trustworthy one first.
STATUSES = ("converged", "not_converged", "not_identifiable", "at_bound", "implausible")

#: A parameter whose marginal Cramer-Rao error exceeds this multiple of its own size is
#: treated as carrying no information (the data cannot tell it from 0 or 1e6 times it).
_NO_INFORMATION_RELATIVE_SE = 1e6
#: Component of a parameter in a null direction of the scaled information matrix above
#: which it is named as part of an undetermined combination.
_NULL_COMPONENT = 0.2


def identifiability(information_matrix, parameters, names, *, rcond: float) -> dict:
    """The parameters the information matrix does not determine, with the reason.

    Parameters
    ----------
    information_matrix : array_like, shape (n_p, n_p)
        Fisher information ``M`` at the estimate.
    parameters : array_like, shape (n_p,)
        The estimate (sets the scale of "no information").
    names : sequence of str
    rcond : float
        Relative eigenvalue cut-off of the scaled matrix (the estimator's SVD cut-off).

    Returns
    -------
    dict
        ``name -> reason``; empty when every parameter is determined. Non-finite ``M``
        makes every parameter undetermined.

    Notes
    -----
    ``M`` is first scaled to unit diagonal, ``D^-1/2 M D^-1/2`` (a unit-free matrix, so
    the test does not depend on the parameters' units). A parameter with zero diagonal,
    or whose marginal error ``1/sqrt(M_jj)`` exceeds 1e6 times its own magnitude, has no
    information. The others are named when they take part (component above 0.2) in an
    eigenvector of the scaled matrix whose eigenvalue is below ``rcond`` times the
    largest: a combination of them leaves the outputs unchanged.
    """
    M = np.asarray(information_matrix, dtype=float)
    p = np.asarray(parameters, dtype=float)
    names = tuple(names)
    if not np.all(np.isfinite(M)):
        return {n: "no information: non-finite sensitivities at the estimate" for n in names}
    diag = np.clip(np.diag(M), 0.0, None)
    scale = np.where(np.abs(p) > 0.0, np.abs(p), 1.0)
    with np.errstate(divide="ignore"):
        relative_se = np.where(diag > 0.0, 1.0 / (np.sqrt(diag) * scale), math.inf)
    empty = relative_se > _NO_INFORMATION_RELATIVE_SE
    reason = "no information: the outputs do not depend on it"
    out = {n: reason for n, e in zip(names, empty, strict=True) if e}
    keep = np.flatnonzero(~empty)
    if keep.size:
        d = np.sqrt(diag[keep])
        scaled = M[np.ix_(keep, keep)] / np.outer(d, d)
        eigenvalues, vectors = np.linalg.eigh(0.5 * (scaled + scaled.T))
        null = eigenvalues < rcond * max(eigenvalues[-1], np.finfo(float).tiny)
        for vector in vectors[:, null].T:
            members = [names[keep[j]] for j in np.flatnonzero(np.abs(vector) > _NULL_COMPONENT)]
            for n in members:
                others = [m for m in members if m != n]
                out.setdefault(
                    n,
                    "not separable from " + ", ".join(others) + " (singular information matrix)"
                    if others
                    else "singular information matrix",
                )
    return out


def fit_status(*, optimizer_converged: bool, not_identifiable: dict, at_bound) -> str:
    """The status of a fit from its three conditions (see :data:`STATUSES`).

    An undetermined parameter is reported first (the other two conditions mean little
    then), a bound next, the optimiser's criteria last.

    Examples
    --------
    >>> fit_status(optimizer_converged=True, not_identifiable={}, at_bound=[])
    'converged'
    >>> fit_status(optimizer_converged=True, not_identifiable={}, at_bound=["CA0"])
    'at_bound'
    """
    if not_identifiable:
        return "not_identifiable"
    if len(at_bound):
        return "at_bound"
    if not optimizer_converged:
        return "not_converged"
    return "converged"


def residual_checks(measured, residuals, names, *, max_rms_ratio: float = 1.2) -> list[dict]:
    """Can the residuals of each output be measurement noise?

    For the right model the residual of a channel is its noise, whose rms cannot exceed
    the rms of the measured channel (signal plus noise) by more than the sampling
    scatter. A residual larger than the data it fits that is also strongly correlated
    from sample to sample (lag-1 autocorrelation above 0.5: a systematic error, not
    noise) means a model that cannot be right for that channel: a mislabelled or
    swapped column, wrong units, a wrong Table 1.

    Parameters
    ----------
    measured, residuals : array_like, shape (N, n_y)
    names : sequence of str
        Output names.
    max_rms_ratio : float
        Largest accepted ``rms(residual) / rms(measured)`` for a correlated residual.

    Returns
    -------
    list of dict
        One per output: ``check`` (``"residual_" + name``), ``output``, ``rms_ratio``
        (residual over measured rms), ``lag1_autocorrelation`` of the residual (its
        whiteness: near 0 for white noise) and ``passed``.

    Examples
    --------
    >>> t = np.linspace(0.0, 60.0, 601)
    >>> z = np.sin(t)[:, None]
    >>> noise = 0.05 * np.random.default_rng(1).standard_normal(z.shape)
    >>> [c["passed"] for c in residual_checks(z + noise, noise, ["x"])]
    [True]
    >>> [c["passed"] for c in residual_checks(z, z + 2.0, ["x"])]  # fitted -2 to sin(t)
    [False]
    """
    z = np.asarray(measured, dtype=float)
    v = np.asarray(residuals, dtype=float)
    out = []
    for k, name in enumerate(names):
        rms_z = float(np.sqrt(np.mean(z[:, k] ** 2)))
        rms_v = float(np.sqrt(np.mean(v[:, k] ** 2)))
        ratio = rms_v / rms_z if rms_z > 0.0 else (math.inf if rms_v > 0.0 else 0.0)
        centred = v[:, k] - v[:, k].mean()
        power = float(centred @ centred)
        # A constant offset has no centred power but is as systematic as an error gets.
        lag1 = float(centred[1:] @ centred[:-1]) / power if power > 0.0 else 1.0
        out.append(
            {
                "check": f"residual_{name}",
                "output": name,
                "rms_ratio": ratio,
                "lag1_autocorrelation": lag1,
                "passed": not (ratio > max_rms_ratio and lag1 > 0.5),
            }
        )
    return out
