"""Gaussian prior on named parameters: the maximum a posteriori form of output error.

A prior ``{name: (mean, sd)}`` adds ``(1/2) sum ((p - mean) / sd)^2`` to the output-error
objective and ``1 / sd^2`` to the diagonal of the information matrix, so the reported
covariance is the posterior's (Klein and Morelli, *Aircraft System Identification*,
AIAA, 2006, Sec. 6.6). Parameters without a prior carry zero weight.

Examples
--------
>>> import numpy as np
>>> prior = GaussianPrior.from_mapping({"b": (3.0, 0.5)}, ("a", "b"))
>>> prior.weight.tolist(), prior.chi2([10.0, 4.0])
([0.0, 4.0], 4.0)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["GaussianPrior"]


@dataclass(frozen=True)
class GaussianPrior:
    """Independent Gaussian priors on some entries of the parameter vector.

    Attributes
    ----------
    mean : numpy.ndarray, shape (n_p,)
        Prior means (0 where there is no prior).
    weight : numpy.ndarray, shape (n_p,)
        ``1 / sd^2``, 0 where there is no prior.
    """

    mean: np.ndarray
    weight: np.ndarray

    @classmethod
    def from_mapping(cls, prior: Mapping | None, names: Sequence[str]) -> GaussianPrior:
        """Prior from ``{name: (mean, sd)}`` over the parameters ``names`` (None: no prior).

        Raises
        ------
        ValueError
            For an unknown name, a pair that is not two numbers, a non-finite mean or a
            non-positive sd.
        """
        n = len(names)
        mean, weight = np.zeros(n), np.zeros(n)
        for name, pair in (prior or {}).items():
            if name not in names:
                raise ValueError(f"prior: unknown parameter name {name!r}")
            try:
                m, sd = (float(x) for x in pair)
            except (TypeError, ValueError):
                raise ValueError(f"prior[{name!r}]: expected (mean, sd), got {pair!r}") from None
            if not (math.isfinite(m) and math.isfinite(sd) and sd > 0.0):
                raise ValueError(f"prior[{name!r}]: needs a finite mean and a positive sd")
            j = names.index(name)
            mean[j], weight[j] = m, sd**-2
        return cls(mean, weight)

    def chi2(self, p) -> float:
        """``sum ((p - mean) / sd)^2`` at ``p`` (0 without a prior)."""
        d = np.asarray(p, dtype=float) - self.mean
        return float(np.sum(self.weight * d * d))

    def add_to(self, M: np.ndarray, g: np.ndarray, p: np.ndarray):
        """Posterior information and gradient: ``M + diag(w)``, ``g - w (p - mean)``."""
        if not self.weight.any():
            return M, g
        return M + np.diag(self.weight), g - self.weight * (p - self.mean)
