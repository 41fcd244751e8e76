"""Verified computation for polynomial and elementary-function claims on R^n.

Generic tools that decide sign claims and certify planar dynamics rigorously, returning
honest verdicts: proved, refuted by an exact counterexample, or undecided -- never guessed.
Nothing here knows about parachutes; :mod:`pendctl.analysis.lyapunov` applies it to the
rotational model. One job per module, bottom to top:

- :mod:`~pendctl.certify.expressions`: exact inputs (floats made exact rationals, states,
  regions, boxes) and the exact Lie derivative;
- :mod:`~pendctl.certify.intervals`: outward-rounded numpy intervals, ``mpmath.iv``, and
  mean-value enclosures of sympy expressions;
- :mod:`~pendctl.certify.branch_bound`: branch and bound over boxes with an ``mpmath.iv``
  re-check of the final cover;
- :mod:`~pendctl.certify.tails`: polynomial minorants and tail radii that reduce unbounded
  regions to boxes;
- :mod:`~pendctl.certify.signs`: exact sign classes of polynomials from their factorisation;
- :mod:`~pendctl.certify.search`: numerical searches for counterexamples and extrema, whose
  results are verified exactly before use;
- :mod:`~pendctl.certify.verdicts`: sign claims decided (:class:`SignVerdict`);
- :mod:`~pendctl.certify.zerosets`: maps that vanish only at the origin (equilibria, the
  LaSalle condition);
- :mod:`~pendctl.certify.certificates`: trapping annulus (Poincare-Bendixson) and global
  asymptotic stability certificates of planar systems.

Examples
--------
>>> import sympy as sp
>>> from pendctl.certify import check_sign, lie_derivative
>>> x, y = sp.symbols("x y", real=True)
>>> vdot = lie_derivative((x**2 + y**2) / 2, [y, -x - y**3], [x, y])
>>> vdot
-y**4
>>> check_sign(vdot, [x, y], "<=").holds
True
>>> check_sign(x**3 - y, [x, y], "<=").holds
False
"""

from .branch_bound import BoxTest, BranchAndBoundOutcome, branch_and_bound
from .certificates import (
    AnnulusCertificate,
    StabilityCertificate,
    certify_annulus,
    certify_global_asymptotic_stability,
)
from .expressions import lie_derivative
from .intervals import (
    Enclosure,
    MpmathIntervals,
    NumpyIntervals,
    UnsupportedExpression,
    interval_function,
    point_sign,
)
from .search import numeric_extremum, search_counterexample
from .signs import SignClass, exact_sign_class, factor_split
from .tails import form_min_on_cube, polynomial_minorant, root_radius, tail_radius
from .verdicts import (
    SignVerdict,
    check_negative_definite,
    check_negative_semidefinite,
    check_positive_definite,
    check_radially_unbounded,
    check_sign,
)
from .zerosets import lasalle_line_check, line_zero_only_at_origin, only_common_zero_is_origin

__all__ = [
    # claims and certificates
    "SignVerdict",
    "check_sign",
    "check_negative_semidefinite",
    "check_negative_definite",
    "check_positive_definite",
    "check_radially_unbounded",
    "AnnulusCertificate",
    "StabilityCertificate",
    "certify_annulus",
    "certify_global_asymptotic_stability",
    "lie_derivative",
    # building blocks
    "NumpyIntervals",
    "MpmathIntervals",
    "UnsupportedExpression",
    "interval_function",
    "Enclosure",
    "point_sign",
    "BoxTest",
    "BranchAndBoundOutcome",
    "branch_and_bound",
    "SignClass",
    "factor_split",
    "exact_sign_class",
    "polynomial_minorant",
    "root_radius",
    "tail_radius",
    "form_min_on_cube",
    "search_counterexample",
    "numeric_extremum",
    "only_common_zero_is_origin",
    "line_zero_only_at_origin",
    "lasalle_line_check",
]
