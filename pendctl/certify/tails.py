"""Tail bounds: reduce a claim on an unbounded region to a box.

:func:`polynomial_minorant` replaces bounded terms (``c sin(.)``, ``c cos(.)``, ``tanh``,
``atan``) by ``-|c|`` times their bound, giving a polynomial ``W <= h``; :func:`tail_radius`
turns it into a radius ``R`` with ``h > 0`` for ``|x|_inf >= R``, either term by term
(separable minorants) or from a positive lower bound of the leading form on the unit cube's
surface (:func:`form_min_on_cube`). Real roots are isolated exactly (:func:`root_radius`).

Examples
--------
>>> import sympy as sp
>>> x, y = sp.symbols("x y", real=True)
>>> R = tail_radius(x**2 + y**4 - 5 + sp.cos(x), (x, y))
>>> 6**0.5 <= R < 2.5
True
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import sympy as sp

from .branch_bound import BoxTest, branch_and_bound
from .intervals import Enclosure, NumpyIntervals, _dn, _up, interval_function

__all__ = ["polynomial_minorant", "root_radius", "tail_radius", "form_min_on_cube"]


_BOUNDED = {sp.sin: 1, sp.cos: 1, sp.tanh: 1, sp.atan: sp.Rational(15708, 10000)}


def polynomial_minorant(h: sp.Expr, states) -> sp.Expr | None:
    """A polynomial W <= h everywhere: bounded terms c*sin(.) etc. replaced by -|c| * bound."""
    poly = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(h)):
        if term.is_polynomial(*states):
            poly += term
            continue
        coeff, rest = term.as_independent(*states, as_Add=False)
        if coeff.free_symbols:
            return None
        bound, square = sp.Integer(1), True
        for base, power in rest.as_powers_dict().items():
            b = _BOUNDED.get(type(base))
            if b is None or not (power.is_Integer and power > 0):
                return None
            bound *= b**power
            square &= power % 2 == 0
        if not (square and coeff > 0):  # a positive multiple of a square is >= 0
            poly -= abs(coeff) * bound
    return sp.expand(poly)


def root_radius(poly: sp.Poly) -> float:
    """An upper bound (float, rounded up) on the modulus of every real root of poly."""
    ints = poly.intervals(eps=sp.Rational(1, 10**9))
    if not ints:
        return 0.0
    r = max(max(abs(a), abs(b)) for (a, b), _ in ints)
    return float(_up(np.float64(float(r)))) * (1 + 1e-12) + 1e-12


def _univariate_lower_bound(w: sp.Poly) -> float:
    """A rigorous lower bound of a univariate polynomial of even degree, positive LC, on R."""
    if w.degree() <= 0:
        return float(_dn(np.float64(float(w.as_expr()))))
    rho = max(root_radius(w), 1e-6)
    t = w.gens[0]
    f = interval_function(w.as_expr(), (t,), NumpyIntervals)
    edges = np.linspace(-rho, rho, 2049)
    lo, _ = f([(edges[:-1], edges[1:])])
    return float(min(0.0, np.min(lo)))


def tail_radius(h: sp.Expr, states) -> float | None:
    """R such that h(x) > 0 whenever |x|_inf >= R, from a polynomial minorant; None if none."""
    W = polynomial_minorant(h, states)
    if W is None or W == 0:
        return None
    if not W.free_symbols:
        return 1.0 if W > 0 else None  # h >= W > 0 everywhere: any cube will do
    P = sp.Poly(W, *states)
    terms = P.terms()
    separable = all(sum(1 for e in m if e) <= 1 for m, _ in terms)
    if separable:
        const = sum((c for m, c in terms if sum(m) == 0), sp.Integer(0))
        parts, lows = [], []
        for i, x in enumerate(states):
            w = sum((c * x ** m[i] for m, c in terms if m[i] > 0), sp.Integer(0))
            wp = sp.Poly(w, x) if w != 0 else None
            if wp is None or wp.degree() % 2 or wp.LC() <= 0:
                return None
            parts.append(wp)
            lows.append(_univariate_lower_bound(wp))
        R = 0.0
        for j, wp in enumerate(parts):
            # w_j(t) + const + sum_{i != j} min w_i > 0 beyond its largest root
            shift = sp.Rational(sum(Fraction(v) for v in lows[:j] + lows[j + 1 :])) + const
            R = max(R, root_radius(wp + sp.Poly(shift, wp.gens[0])))
        return R + 1e-9
    d = P.total_degree()
    form = sum(
        (
            c * sp.prod([s**e for s, e in zip(states, m, strict=True)])
            for m, c in terms
            if sum(m) == d
        )
    )
    m_lo = form_min_on_cube(sp.expand(form), states)
    if m_lo is None or m_lo <= 0:
        return None
    C = [sp.Integer(0)] * d
    for m, c in terms:
        if sum(m) < d:
            C[sum(m)] += abs(c)
    r = sp.Dummy("r")
    p = sp.Poly(sp.Rational(m_lo) * r**d - sum(C[j] * r**j for j in range(d)), r)
    # One sign change (Descartes), so p > 0 beyond its unique positive root.
    return max(root_radius(p), 0.0) + 1e-9


def form_min_on_cube(form: sp.Expr, states) -> float | None:
    """A rigorous positive lower bound of a form on the surface of [-1, 1]^n, or None."""
    n = len(states)
    enc = Enclosure(form, states)
    rng = np.random.default_rng(2)
    pts = rng.uniform(-1, 1, size=(4000, n))
    face = rng.integers(0, n, size=4000)
    pts[np.arange(4000), face] = rng.choice([-1.0, 1.0], size=4000)
    sampled = float(np.min(enc.float_fn(pts)))
    if sampled <= 0:
        return None
    m0 = 0.5 * sampled
    shifted = Enclosure(sp.expand(form - sp.Rational(m0)), states)
    test = BoxTest(goal=(shifted, ">"))
    for i in range(n):
        for side in (-1.0, 1.0):
            lo, hi = -np.ones(n), np.ones(n)
            lo[i] = hi[i] = side
            if not branch_and_bound(test, lo, hi, max_boxes=50_000).proved:
                return None
    return m0
