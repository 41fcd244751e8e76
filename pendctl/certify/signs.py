"""Exact sign classes of polynomials on R^n, decided factor by factor.

An expression is factorised (:func:`factor_split`: constant, even powers, odd powers) and each
odd-power factor is classified by exact rules: the monomial rule (even powers only, one
coefficient sign), principal minors of the homogenised matrix of a quadratic, Sturm real-root
counts of univariate polynomials and of dehomogenised binary forms. A factor no exact rule
decides may still be proved strictly signed by a tail bound plus interval branch and bound.
The result is a :class:`SignClass`: the sign, and whether the expression vanishes nowhere,
only at the origin, or possibly elsewhere.

Examples
--------
>>> import sympy as sp
>>> x, y = sp.symbols("x y", real=True)
>>> cls, notes = exact_sign_class(x**4 + y**2, (x, y))
>>> cls.sign, cls.strict
(1, 'origin')
>>> factor_split(-3 * x**2 * (y - 1), (x, y))
(-3, [(x, 2)], [(y - 1, 1)])
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .branch_bound import BoxTest, branch_and_bound
from .intervals import Enclosure, UnsupportedExpression, point_sign
from .tails import tail_radius

__all__ = ["SignClass", "factor_split", "exact_sign_class"]

_STRICT_RANK = {"everywhere": 0, "origin": 1, "weak": 2}


@dataclass(frozen=True)
class SignClass:
    """Sign of a function on R^n: +1/-1 (0: identically zero), and where it is nonzero.

    ``strict`` is "everywhere" (never zero), "origin" (zero only at x = 0) or "weak".
    """

    sign: int
    strict: str
    how: str


def _combine(a: SignClass, b: SignClass) -> SignClass:
    """Sign class of a product: signs multiply, the weakest strictness wins."""
    if a.sign == 0 or b.sign == 0:
        return SignClass(0, "weak", "zero factor")
    strict = max(a.strict, b.strict, key=_STRICT_RANK.get)
    return SignClass(a.sign * b.sign, strict, "")


def _principal_minors_nonneg(M: sp.Matrix) -> bool:
    """All principal minors >= 0: the symmetric matrix is positive semidefinite."""
    n = M.shape[0]
    for k in range(1, n + 1):
        for idx in itertools.combinations(range(n), k):
            if M.extract(list(idx), list(idx)).det() < 0:
                return False
    return True


def _leading_minors_pos(M: sp.Matrix) -> bool:
    """All leading minors > 0 (Sylvester): the symmetric matrix is positive definite."""
    return all(M[:k, :k].det() > 0 for k in range(1, M.shape[0] + 1))


def _classify_univariate(poly: sp.Poly, n_states: int) -> tuple[SignClass | None, str]:
    """Sign of a univariate polynomial on R by square-free decomposition and Sturm counts."""
    if poly.is_zero:
        return SignClass(0, "weak", "zero"), "zero"
    _, factors = poly.sqf_list()
    roots_total = 0
    only_zero_root = True
    for fac, mult in factors:
        count = fac.count_roots()
        roots_total += count
        if count and mult % 2 == 1:
            return None, f"{fac.as_expr()} has a real root of odd multiplicity (sign change)"
        if count and not (fac.degree() == 1 and fac.eval(0) == 0):
            only_zero_root = False
    s = 1 if poly.LC() > 0 else -1
    if roots_total == 0:
        return SignClass(s, "everywhere", "no real roots (Sturm)"), "no real roots"
    if only_zero_root and n_states == 1:
        return SignClass(s, "origin", "only real root is 0"), "root only at 0"
    return SignClass(s, "weak", "real roots of even multiplicity only (Sturm)"), "even roots"


def _classify_factor(f: sp.Expr, states) -> tuple[SignClass | None, str]:
    """Exact sign class of one polynomial factor on R^n, or (None, reason)."""
    if not f.free_symbols & set(states):
        s = point_sign(f)
        if s is None:
            return None, "constant of undecided sign"
        return SignClass(s, "everywhere" if s else "weak", "constant"), "constant"
    if not f.is_polynomial(*states):
        return None, f"{f} is not polynomial in the states"
    P = sp.Poly(f, *states)
    n = len(states)
    terms = P.terms()
    coeffs = [c for _, c in terms]
    # Monomial rule: every monomial an even power product, all coefficients of one sign.
    if all(all(e % 2 == 0 for e in m) for m, _ in terms):
        if all(c > 0 for c in coeffs) or all(c < 0 for c in coeffs):
            s = 1 if coeffs[0] > 0 else -1
            has_const = any(sum(m) == 0 for m, _ in terms)
            pure = all(any(m[i] > 0 and sum(m) == m[i] for m, _ in terms) for i in range(n))
            strict = "everywhere" if has_const else ("origin" if pure else "weak")
            return SignClass(s, strict, "monomial rule (even powers, one coefficient sign)"), ""
    # Quadratic (total degree <= 2): homogenised symmetric matrix, principal minors.
    if P.total_degree() <= 2:
        M = sp.zeros(n + 1, n + 1)
        for m, c in terms:
            idx = [i for i, e in enumerate(m) for _ in range(e)]
            if len(idx) == 0:
                M[0, 0] += c
            elif len(idx) == 1:
                M[0, idx[0] + 1] += c / 2
                M[idx[0] + 1, 0] += c / 2
            elif idx[0] == idx[1]:
                M[idx[0] + 1, idx[0] + 1] += c
            else:
                M[idx[0] + 1, idx[1] + 1] += c / 2
                M[idx[1] + 1, idx[0] + 1] += c / 2
        for s, Ms in ((1, M), (-1, -M)):
            if _principal_minors_nonneg(Ms):
                A = Ms[1:, 1:]
                lin_const_zero = all(Ms[0, j] == 0 for j in range(n + 1))
                if _leading_minors_pos(Ms):
                    strict = "everywhere"
                elif lin_const_zero and _leading_minors_pos(A):
                    strict = "origin"
                else:
                    strict = "weak"
                how = "quadratic: homogenised matrix is semidefinite (principal minors)"
                return SignClass(s, strict, how), ""
        return None, "quadratic with an indefinite homogenised matrix (sign change)"
    used = [i for i in range(n) if P.degree(states[i]) > 0]
    if len(used) == 1:
        x = states[used[0]]
        cls, why = _classify_univariate(sp.Poly(f, x), n)
        if cls is not None:
            cls = SignClass(cls.sign, cls.strict, "univariate: " + cls.how)
        return cls, why
    if len(used) == 2 and P.is_homogeneous:
        x, y = states[used[0]], states[used[1]]
        d = P.total_degree()
        if d % 2 == 1:
            return None, "binary form of odd degree (sign change)"
        t = sp.Dummy("t", real=True)
        h = sp.Poly(f.subs({x: t, y: 1}), t)
        cls, why = _classify_univariate(h, 1)
        if cls is None:
            return None, "dehomogenised form: " + why
        a_d = sp.Poly(f, x, y).coeff_monomial(x**d)
        if a_d * cls.sign < 0:
            return None, "binary form with opposite signs at y = 0 and y != 0"
        strict = "origin" if (cls.strict == "everywhere" and a_d != 0 and n == 2) else "weak"
        how = "binary form: f(t, 1) of one sign (Sturm), f(x, 0) consistent"
        return SignClass(cls.sign, strict, how), ""
    return None, "no exact rule applies"


def factor_split(expr: sp.Expr, states):
    """Split ``expr`` = even * odd with ``even`` a product of even powers (>= 0).

    Returns (constant, even_factors[(base, power)], odd_factors[(base, power)]).
    """
    const, factors = sp.factor_list(expr)
    even, odd = [], []
    for base, power in factors:
        if not base.free_symbols & set(states):
            const *= base**power
        elif power % 2 == 0:
            even.append((base, power))
        else:
            odd.append((base, power))
    return sp.nsimplify(const) if const.is_Float else const, even, odd


def _show(expr: sp.Expr, states=None, digits: int = 6) -> str:
    """Readable form: floats to ``digits``; a polynomial is divided by its largest |coefficient|
    (a positive factor, so the sign is unchanged) when that is far from 1."""
    expr = sp.sympify(expr)
    if states is not None and expr.is_polynomial(*states) and expr.free_symbols:
        big = max(abs(c) for c in sp.Poly(expr, *states).coeffs())
        if big > 10**6 or big < sp.Rational(1, 10**6):
            return f"{sp.Float(big, 3)} * ({sp.sstr((expr / big).evalf(digits))})"
    return sp.sstr(expr.evalf(digits))


def exact_sign_class(expr: sp.Expr, states, *, tail_bnb: bool = True):
    """Sign class of ``expr`` on R^n from its factorisation, or (None, notes)."""
    const, even, odd = factor_split(expr, states)
    s0 = point_sign(const)
    if s0 is None:
        return None, ["constant factor of undecided sign"]
    if s0 == 0:
        return SignClass(0, "weak", "identically zero"), ["identically zero"]
    total = SignClass(s0, "everywhere", "")
    notes = [] if const == 1 else [f"constant factor {sp.Float(const, 4)} (sign {s0:+d})"]
    for base, power in odd + even:
        cls, why = _classify_factor(base, states)
        if cls is None and tail_bnb:
            cls, why2 = _strict_sign_by_bnb(base, states)
            why = why2 if cls is not None else f"{why}; {why2}"
        if power % 2 == 0:
            strict = cls.strict if cls is not None else "weak"
            total = _combine(total, SignClass(1, strict, ""))
            notes.append(f"({_show(base, states)})^{power} >= 0 (even power)")
            continue
        if cls is None:
            return None, notes + [f"factor {_show(base, states)}: {why}"]
        total = _combine(total, cls)
        notes.append(f"factor {_show(base, states)}: sign {cls.sign:+d} [{cls.how}]")
    return total, notes


def _strict_sign_by_bnb(f: sp.Expr, states):
    """Prove f > 0 or f < 0 on all of R^n: tail radius + branch and bound, or (None, why)."""
    n = len(states)
    try:
        fl = sp.lambdify(states, f, "numpy")
        rng = np.random.default_rng(1)
        pts = rng.normal(size=(400, n)) * np.exp(rng.uniform(-3, 3, size=(400, 1)))
        vals = np.asarray(fl(*pts.T), dtype=float)
    except Exception:  # noqa: BLE001 - any evaluation failure just means "no proof"
        return None, "could not sample"
    if np.all(vals > 0):
        s = 1
    elif np.all(vals < 0):
        s = -1
    else:
        return None, "takes both signs on samples"
    h = s * f
    R = tail_radius(h, states)
    if R is None:
        return None, "no tail bound"
    try:
        test = BoxTest(goal=(Enclosure(h, states), ">"))
    except UnsupportedExpression as err:
        return None, str(err)
    out = branch_and_bound(test, -R * np.ones(n), R * np.ones(n), max_boxes=100_000)
    if not out.proved:
        return None, "branch and bound inconclusive"
    how = f"strictly of one sign: tail bound |x|_inf >= {R:.4g}, interval cover ({out.note})"
    return SignClass(s, "everywhere", how), ""
