"""Aerodynamic coefficients of one canopy: C_A (Eq. 5), C_N (Eq. 6) and the unsteady term.

Sign of the unsteady term (docs/conventions.md): the total normal-force coefficient is

    C_N,total = C_N(alpha) - s * C_Nadot * theta_dot,

with s = +1 (pinned: a positive C_Nadot destabilises, as Table 2 and the text say) or
s = -1 (``eq11_sign=True``: the sign printed in Eq. 11, which makes Table 2 stable).

A :class:`TabulatedAero` replaces the cubic by a database curve (Figs. 5-7): C_N, C_A
and optionally C_Nadot tabulated against alpha and interpolated linearly.

Examples
--------
>>> import numpy as np, pendctl
>>> aero = CubicAero.from_params(pendctl.preset("cdt311"))
>>> [abs(float(aero.CN(a))) < 1e-15 for a in (-0.3, 0.0, 0.3)]   # the three trims
[True, True, True]
>>> round(float(aero.CA(0.0)), 12)
0.83
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .core.validation import require_finite_array
from .model.formulas import (
    axial_coefficient_cubic,
    normal_coefficient_cubic,
    unsteady_normal_coefficient,
)

__all__ = [
    "CA_cubic",
    "CN_cubic",
    "CubicAero",
    "TabulatedAero",
    "example_database",
    "unsteady_sign",
]


def CA_cubic(alpha_rad, CA0, CA_alpha, alpha_o):
    """Axial-force coefficient of Eq. 5: CA0 + CA_alpha * alpha_o / 2 * (alpha^2/alpha_o^2 - 1)."""
    return axial_coefficient_cubic(np.asarray(alpha_rad, dtype=float), CA0, CA_alpha, alpha_o)


def CN_cubic(alpha_rad, CN_alpha, alpha_o):
    """Static normal-force coefficient of Eq. 6: CN_alpha/(2 alpha_o^2) (alpha^3 - alpha_o^2 alpha).

    Its slope is -CN_alpha/2 at alpha = 0 (unstable trim) and +CN_alpha at alpha = +/- alpha_o
    (the two stable trims of Fig. 1).
    """
    return normal_coefficient_cubic(np.asarray(alpha_rad, dtype=float), CN_alpha, alpha_o)


def unsteady_sign(eq11_sign: bool = False) -> float:
    """The factor s in C_N,total = C_N - s C_Nadot theta_dot: +1 pinned, -1 as printed in Eq. 11."""
    return -1.0 if eq11_sign else 1.0


@dataclass(frozen=True)
class CubicAero:
    """The paper's aerodynamic model (Eqs. 5 and 6) with a constant C_Nadot."""

    CA0: float
    CA_alpha: float
    alpha_o: float
    CN_alpha: float
    CN_alphadot: float

    @classmethod
    def from_params(cls, params) -> CubicAero:
        return cls(params.CA0, params.CA_alpha, params.alpha_o, params.CN_alpha, params.CN_alphadot)

    def CA(self, alpha_rad):
        return CA_cubic(alpha_rad, self.CA0, self.CA_alpha, self.alpha_o)

    def CN(self, alpha_rad):
        return CN_cubic(alpha_rad, self.CN_alpha, self.alpha_o)

    def CNadot(self, alpha_rad):
        return np.full_like(np.asarray(alpha_rad, dtype=float), self.CN_alphadot)

    def CN_total(self, alpha_rad, theta_dot_rad_s, eq11_sign=False):
        """C_N(alpha) - s C_Nadot(alpha) theta_dot."""
        return unsteady_normal_coefficient(
            self.CN(alpha_rad),
            self.CNadot(alpha_rad),
            np.asarray(theta_dot_rad_s),
            unsteady_sign(eq11_sign),
        )


@dataclass(frozen=True)
class TabulatedAero:
    """Aerodynamic coefficients tabulated against alpha (a database curve).

    Parameters
    ----------
    alpha_rad : array_like
        Strictly increasing angle-of-attack grid, rad.
    CN, CA : array_like
        Coefficients on the grid.
    CNadot : array_like or float, optional
        C_Nadot on the grid (Fig. 6), or a constant. Default 0.

    Outside the grid the end values are held (no extrapolation).
    """

    alpha_rad: np.ndarray
    CN_table: np.ndarray
    CA_table: np.ndarray
    CNadot_table: np.ndarray

    def __init__(self, alpha_rad, CN, CA, CNadot=0.0):
        alpha = np.asarray(alpha_rad, dtype=float)
        if alpha.ndim != 1 or alpha.size < 2 or np.any(np.diff(alpha) <= 0):
            raise ValueError("alpha_rad: must be a strictly increasing 1-D grid of >= 2 points")
        tables = {}
        for key, values in (("CN", CN), ("CA", CA), ("CNadot", CNadot)):
            arr = np.broadcast_to(np.asarray(values, dtype=float), alpha.shape).copy()
            tables[key] = require_finite_array(key, arr, what="table values")
        object.__setattr__(self, "alpha_rad", alpha)
        object.__setattr__(self, "CN_table", tables["CN"])
        object.__setattr__(self, "CA_table", tables["CA"])
        object.__setattr__(self, "CNadot_table", tables["CNadot"])

    @classmethod
    def from_cubic(cls, params, alpha_max_rad=1.2, n=241) -> TabulatedAero:
        """Tabulate the cubic model of ``params`` (useful as a check of the table path)."""
        alpha = np.linspace(-alpha_max_rad, alpha_max_rad, n)
        cubic = CubicAero.from_params(params)
        return cls(alpha, cubic.CN(alpha), cubic.CA(alpha), params.CN_alphadot)

    def CA(self, alpha_rad):
        return np.interp(alpha_rad, self.alpha_rad, self.CA_table)

    def CN(self, alpha_rad):
        return np.interp(alpha_rad, self.alpha_rad, self.CN_table)

    def CNadot(self, alpha_rad):
        return np.interp(alpha_rad, self.alpha_rad, self.CNadot_table)

    def CN_total(self, alpha_rad, theta_dot_rad_s, eq11_sign=False):
        return unsteady_normal_coefficient(
            self.CN(alpha_rad),
            self.CNadot(alpha_rad),
            np.asarray(theta_dot_rad_s),
            unsteady_sign(eq11_sign),
        )


def example_database(alpha_max_rad: float = 1.2, n: int = 241) -> TabulatedAero:
    """An illustrative stand-in for the MPCV aerodynamic database curves (Figs. 5-7).

    The real database is export-controlled. This curve has the features the paper
    describes: a greater alpha_o (0.38 rad) and a shallower C_N slope there than the
    identified cubic, a C_Nadot that varies with alpha (largest near alpha = 0), and a
    C_A that is constant between +/- alpha_o. It is not flight data.
    """
    alpha = np.linspace(-alpha_max_rad, alpha_max_rad, n)
    ao = 0.38
    cn = 0.28 / (2 * ao**2) * (alpha**3 - ao**2 * alpha) * np.exp(-0.8 * alpha**2)
    cnadot = 0.6 + 0.5 * np.exp(-((alpha / 0.25) ** 2))
    ca = np.where(np.abs(alpha) <= ao, 0.82, 0.82 - 0.15 * (np.abs(alpha) - ao))
    return TabulatedAero(alpha, cn, ca, cnadot)
