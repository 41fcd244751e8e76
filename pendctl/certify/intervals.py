"""Interval arithmetic: outward-rounded numpy intervals and mpmath.iv, and enclosures.

Two evaluators share one compiled form of a sympy expression (:func:`interval_function`):

- :class:`NumpyIntervals`: pairs ``(lo, hi)`` of float arrays, vectorised over many boxes,
  rounded outward by one ulp after every field operation; elementary functions are widened
  by ``2^-44`` (far above the few-ulp error of any current libm);
- :class:`MpmathIntervals`: ``mpmath.iv`` intervals (directed rounding, rigorous elementary
  functions), used to re-check what the fast evaluator found.

:class:`Enclosure` intersects the natural interval extension with the mean-value form, and
:func:`point_sign` decides the sign of a closed-form real number.

Examples
--------
>>> import numpy as np
>>> import sympy as sp
>>> x = sp.Symbol("x", real=True)
>>> lo, hi = Enclosure(x**2 - x, (x,)).enclose_np(np.array([[0.0]]), np.array([[1.0]]))
>>> bool(lo[0] <= -0.25 and hi[0] >= 0.0)
True
>>> point_sign(sp.sqrt(2) - sp.Rational(99, 70)), point_sign(sp.Rational(-1, 3))
(-1, -1)
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction

import numpy as np
import sympy as sp
from mpmath import iv

__all__ = [
    "NumpyIntervals",
    "MpmathIntervals",
    "UnsupportedExpression",
    "interval_function",
    "Enclosure",
    "point_sign",
]

# Absolute widening of numpy's elementary functions (values of modulus <= 1 or relative):
# about 60 ulp at 1, far above the few-ulp error of any current libm.
_ELEM_EPS = 2.0**-44


def _dn(x):
    """The next float towards -inf (outward rounding of a lower bound)."""
    return np.nextafter(x, -np.inf)


def _up(x):
    """The next float towards +inf (outward rounding of an upper bound)."""
    return np.nextafter(x, np.inf)


def _fix(lo, hi):
    """NaN bounds (e.g. 0 * inf) widened to the whole line."""
    lo = np.where(np.isnan(lo), -np.inf, lo)
    hi = np.where(np.isnan(hi), np.inf, hi)
    return lo, hi


class NumpyIntervals:
    """Interval operations on pairs (lo, hi) of float arrays, rounded outward."""

    @staticmethod
    def const(value: sp.Expr):
        if value.is_Rational:
            f = float(Fraction(int(value.p), int(value.q)))
            exact = Fraction(f) == Fraction(int(value.p), int(value.q))
        else:
            f = float(sp.N(value, 30))
            exact = False
        if exact:
            return np.float64(f), np.float64(f)
        return _dn(np.float64(f)), _up(np.float64(f))

    @staticmethod
    def add(a, b):
        return _fix(_dn(a[0] + b[0]), _up(a[1] + b[1]))

    @staticmethod
    def mul(a, b):
        with np.errstate(invalid="ignore"):
            p1, p2, p3, p4 = a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]
            lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))
            hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
        return _fix(_dn(lo), _up(hi))

    @staticmethod
    def _pow_nonneg(m, n):
        """Lower and upper bounds of m**n for m >= 0 by repeated outward-rounded products."""
        lo = hi = m
        for _ in range(n - 1):
            lo, hi = _dn(lo * m), _up(hi * m)
        return np.maximum(lo, 0.0), hi

    @classmethod
    def pow_int(cls, a, n: int):
        if n == 0:
            return np.ones_like(a[0]), np.ones_like(a[1])
        if n < 0:
            return cls.recip(cls.pow_int(a, -n))
        lo, hi = a
        if n == 1:
            return lo, hi
        if n % 2 == 0:
            mag_lo = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(np.abs(lo), np.abs(hi)))
            mag_hi = np.maximum(np.abs(lo), np.abs(hi))
            return cls._pow_nonneg(mag_lo, n)[0], cls._pow_nonneg(mag_hi, n)[1]
        lo_dn, lo_up = cls._pow_nonneg(np.abs(lo), n)
        hi_dn, hi_up = cls._pow_nonneg(np.abs(hi), n)
        return np.where(lo >= 0, lo_dn, -lo_up), np.where(hi >= 0, hi_up, -hi_dn)

    @staticmethod
    def recip(a):
        lo, hi = a
        bad = (lo <= 0) & (hi >= 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            r_lo, r_hi = _dn(1.0 / hi), _up(1.0 / lo)
        return np.where(bad, -np.inf, r_lo), np.where(bad, np.inf, r_hi)

    @staticmethod
    def _periodic(a, fn, max_at, min_at):
        lo, hi = a
        with np.errstate(invalid="ignore"):
            f_lo, f_hi = fn(lo), fn(hi)
        r_lo = np.minimum(f_lo, f_hi) - _ELEM_EPS
        r_hi = np.maximum(f_lo, f_hi) + _ELEM_EPS
        two_pi = 2.0 * np.pi
        pad = 1e-12 * (1.0 + np.abs(lo) + np.abs(hi))
        L, H = lo - pad, hi + pad  # conservative: a near-extremum counts as contained

        def contains(x0):
            return np.floor((H - x0) / two_pi) >= np.ceil((L - x0) / two_pi)

        r_hi = np.where(contains(max_at), 1.0, r_hi)
        r_lo = np.where(contains(min_at), -1.0, r_lo)
        wide = ~np.isfinite(lo) | ~np.isfinite(hi) | (hi - lo >= two_pi)
        return (
            np.where(wide, -1.0, np.maximum(r_lo, -1.0)),
            np.where(wide, 1.0, np.minimum(r_hi, 1.0)),
        )

    @classmethod
    def sin(cls, a):
        return cls._periodic(a, np.sin, 0.5 * np.pi, -0.5 * np.pi)

    @classmethod
    def cos(cls, a):
        return cls._periodic(a, np.cos, 0.0, np.pi)

    @staticmethod
    def _monotone(a, fn, lo_domain=-np.inf):
        lo, hi = a
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            f_lo = fn(np.maximum(lo, lo_domain))
            f_hi = fn(hi)
        f_lo = np.where(lo < lo_domain, -np.inf, f_lo)
        return _fix(f_lo - _ELEM_EPS * (1 + np.abs(f_lo)), f_hi + _ELEM_EPS * (1 + np.abs(f_hi)))

    @classmethod
    def exp(cls, a):
        lo, hi = cls._monotone(a, np.exp)
        return np.maximum(lo, 0.0), hi

    @classmethod
    def log(cls, a):
        return cls._monotone(a, np.log, lo_domain=0.0)

    @classmethod
    def tanh(cls, a):
        lo, hi = cls._monotone(a, np.tanh)
        return np.maximum(lo, -1.0), np.minimum(hi, 1.0)

    @classmethod
    def atan(cls, a):
        return cls._monotone(a, np.arctan)

    @staticmethod
    def sqrt(a):
        lo, hi = a
        with np.errstate(invalid="ignore"):
            r_lo = np.where(lo <= 0, 0.0, _dn(np.sqrt(np.maximum(lo, 0.0))))
            r_hi = np.where(hi < 0, np.nan, _up(np.sqrt(np.maximum(hi, 0.0))))
        return _fix(np.maximum(r_lo, 0.0), r_hi)

    @staticmethod
    def abs(a):
        lo, hi = a
        m_lo = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(np.abs(lo), np.abs(hi)))
        return m_lo, np.maximum(np.abs(lo), np.abs(hi))


class MpmathIntervals:
    """The same operations with mpmath.iv (directed rounding, rigorous elementary functions)."""

    @staticmethod
    def const(value: sp.Expr):
        if value.is_Rational:
            return iv.mpf(int(value.p)) / int(value.q)
        if value == sp.pi:
            return iv.pi
        if value == sp.E:
            return iv.e
        s = sp.N(value, 40)
        return iv.mpf([str(s - abs(s) * sp.Rational(1, 10**35)), str(s + abs(s) / 10**35)])

    add = staticmethod(lambda a, b: a + b)
    mul = staticmethod(lambda a, b: a * b)
    pow_int = staticmethod(lambda a, n: a**n if n >= 0 else 1 / a ** (-n))
    recip = staticmethod(lambda a: 1 / a)
    sin = staticmethod(iv.sin)
    cos = staticmethod(iv.cos)
    exp = staticmethod(iv.exp)
    log = staticmethod(iv.log)
    sqrt = staticmethod(iv.sqrt)

    @staticmethod
    def tanh(a):
        # increasing: enclose at each endpoint with tanh(x) = 1 - 2 / (exp(2x) + 1)
        lo = 1 - 2 / (iv.exp(2 * iv.mpf(a.a)) + 1)
        hi = 1 - 2 / (iv.exp(2 * iv.mpf(a.b)) + 1)
        return iv.mpf([lo.a, hi.b])

    @staticmethod
    def atan(a):
        lo = iv.atan2(iv.mpf(a.a), iv.mpf(1))
        hi = iv.atan2(iv.mpf(a.b), iv.mpf(1))
        return iv.mpf([lo.a, hi.b])

    @staticmethod
    def abs(a):
        lo, hi = a.a, a.b
        if lo >= 0:
            return a
        if hi <= 0:
            return -a
        return iv.mpf([0, max(-lo, hi)])


class UnsupportedExpression(ValueError):
    """An expression the interval evaluator does not handle."""


_FUNCS = {
    sp.sin: "sin",
    sp.cos: "cos",
    sp.exp: "exp",
    sp.log: "log",
    sp.tanh: "tanh",
    sp.atan: "atan",
    sp.Abs: "abs",
}


def interval_function(expr: sp.Expr, states, ops) -> Callable:
    """Compile ``expr`` into a function of a list of intervals (one per state)."""
    index = {s: i for i, s in enumerate(states)}

    def build(e):
        if e.is_Symbol:
            if e not in index:
                raise UnsupportedExpression(f"free symbol {e}")
            i = index[e]
            return lambda X: X[i]
        if e.is_Number or e.is_NumberSymbol:
            c = ops.const(sp.Rational(e) if e.is_Float else e)
            return lambda X: c
        if e.is_Add or e.is_Mul:
            fs = [build(a) for a in e.args]
            op = ops.add if e.is_Add else ops.mul

            def combine(X, fs=fs, op=op):
                acc = fs[0](X)
                for g in fs[1:]:
                    acc = op(acc, g(X))
                return acc

            return combine
        if e.is_Pow:
            base, ex = e.args
            fb = build(base)
            if ex.is_Integer:
                n = int(ex)
                return lambda X: ops.pow_int(fb(X), n)
            if ex == sp.Rational(1, 2):
                return lambda X: ops.sqrt(fb(X))
            if ex == sp.Rational(-1, 2):
                return lambda X: ops.recip(ops.sqrt(fb(X)))
            fe = build(ex)
            return lambda X: ops.exp(ops.mul(fe(X), ops.log(fb(X))))
        name = _FUNCS.get(type(e))
        if name is not None:
            fa = build(e.args[0])
            fn = getattr(ops, name)
            return lambda X: fn(fa(X))
        raise UnsupportedExpression(f"cannot enclose {type(e).__name__}")

    return build(expr)


class Enclosure:
    """A scalar expression compiled for float, numpy-interval and mpmath.iv evaluation.

    Enclosures intersect the natural interval extension with the mean-value form
    f(m) + grad f(B) . (B - m), which is what makes thin boxes near tangencies decidable.
    """

    def __init__(self, expr: sp.Expr, states):
        self.expr = expr
        self.states = states
        self.n = len(states)
        self.np_fn = interval_function(expr, states, NumpyIntervals)
        self.iv_fn = interval_function(expr, states, MpmathIntervals)
        grads = [sp.diff(expr, s) for s in states]
        self.np_grad = [interval_function(g, states, NumpyIntervals) for g in grads]
        self.iv_grad = [interval_function(g, states, MpmathIntervals) for g in grads]
        fl = sp.lambdify(states, expr, "numpy")
        self.float_fn = lambda pts: np.broadcast_to(
            np.asarray(fl(*pts.T), dtype=float), pts.shape[:1]
        )

    def enclose_np(self, lo, hi):
        m = lo.shape[0]

        def bc(v):
            return np.broadcast_to(np.asarray(v, dtype=float), (m,))

        X = [(lo[:, i], hi[:, i]) for i in range(self.n)]
        nat = self.np_fn(X)
        nat = bc(nat[0]), bc(nat[1])
        mid = 0.5 * (lo + hi)
        Xm = [(mid[:, i], mid[:, i]) for i in range(self.n)]
        fm = self.np_fn(Xm)
        acc = bc(fm[0]), bc(fm[1])
        for i in range(self.n):
            if np.all(hi[:, i] == lo[:, i]):
                continue
            g = self.np_grad[i](X)
            g = bc(g[0]), bc(g[1])
            d = (_dn(lo[:, i] - mid[:, i]), _up(hi[:, i] - mid[:, i]))
            acc = NumpyIntervals.add(acc, NumpyIntervals.mul(g, d))
        return np.maximum(nat[0], acc[0]), np.minimum(nat[1], acc[1])

    def enclose_iv(self, lo, hi):
        X = [iv.mpf([float(a), float(b)]) for a, b in zip(lo, hi, strict=True)]
        nat = iv.mpf(self.iv_fn(X))
        mid = [(float(a) + float(b)) / 2 for a, b in zip(lo, hi, strict=True)]
        acc = iv.mpf(self.iv_fn([iv.mpf(c) for c in mid]))
        for i in range(self.n):
            if lo[i] == hi[i]:
                continue
            acc = acc + self.iv_grad[i](X) * (X[i] - iv.mpf(mid[i]))
        # endpoints are 53-bit mpf values, so the float conversion is exact
        return max(float(nat.a), float(acc.a)), min(float(nat.b), float(acc.b))


def point_sign(value: sp.Expr) -> int | None:
    """Sign of a closed-form real number: exact for rationals, else a 60-digit mpmath.iv box."""
    value = sp.sympify(value)
    if value.is_Rational:
        return int(sp.sign(value))
    old = iv.dps
    try:
        iv.dps = 60
        r = interval_function(value, (), MpmathIntervals)([])
        if r.a > 0:
            return 1
        if r.b < 0:
            return -1
    except UnsupportedExpression:
        return None
    finally:
        iv.dps = old
    return None


def _interval_matrix_regular_or_pd(enc_rows, lo, hi, pd: bool) -> bool:
    """Is every matrix of an interval matrix positive definite (pd) / nonsingular (not pd)?"""
    n = len(enc_rows)
    M = [[enc_rows[i][j].enclose_iv(lo, hi) for j in range(n)] for i in range(n)]
    if n == 1:
        return M[0][0][0] > 0 if pd else (M[0][0][0] > 0 or M[0][0][1] < 0)
    if n == 2 and not pd:
        X = [[iv.mpf(list(M[i][j])) for j in range(2)] for i in range(2)]
        det = X[0][0] * X[1][1] - X[0][1] * X[1][0]
        return det.a > 0 or det.b < 0
    if pd:
        if n == 2:
            a, b, c, d = M[0][0], M[0][1], M[1][0], M[1][1]
            off = max(abs(b[0]), abs(b[1]), abs(c[0]), abs(c[1]))
            det_lo = iv.mpf(a[0]) * iv.mpf(d[0]) - iv.mpf(off) ** 2
            return a[0] > 0 and d[0] > 0 and det_lo.a > 0
        # Gershgorin bound on the smallest eigenvalue of every symmetric member
        for i in range(n):
            radius = sum(max(abs(M[i][j][0]), abs(M[i][j][1])) for j in range(n) if j != i)
            if M[i][i][0] - radius <= 0:
                return False
        return True
    return False
