"""Lyapunov's direct method with honest verdicts (paper Sec. IV.C, Eqs. 19-25).

Sec. IV.C writes the rotational dynamics as Eq. 19, replaces ``k2 a2 theta_dot^2`` by a
"positive time varying quantity" ``k3`` (Eq. 20), differentiates the energy ``V`` of Eq. 22 as
if ``k3`` were constant (Eq. 23) and concludes from Eq. 25, "V_dot <= 0", that the pendulum
limit cycle is globally stable. Three things are wrong with that argument:

1. Eq. 25 is not the derivative of Eq. 22 along Eq. 19 in any reading: with
   ``k3 = k2 a2 theta_dot^2`` the term ``k3_dot theta^2 / 2 = k2 a2 theta^2 theta_dot
   theta_ddot`` is missing; with ``k3 = 0`` (``V`` the energy of Eq. 19's conservative part)
   the term ``-k2 a2 theta theta_dot^3`` is; with ``k3`` a true constant the left-over is
   ``k3 theta theta_dot - k2 a2 theta theta_dot^3``;
2. with the destabilising damping of Table 2 (``b < 0``), ``V_dot = -b theta_dot^2 + ...`` is
   positive near the origin, so it is not negative semi-definite (Eq. 25 itself is not either);
3. a negative semi-definite ``V_dot`` would prove convergence to an *equilibrium*; it can
   never prove the existence or stability of a limit cycle.

This module checks such claims instead of asserting them, and builds the argument that does
hold: for the full-sin rotational model the mechanical energy
``V = theta_dot^2/2 + P(theta)`` has ``V_dot = theta_dot^2 (-b - Q(theta, theta_dot))`` with
``Q`` a positive definite quadratic form, so ``V`` grows inside an ellipse and decays outside
it. A level ``c*`` above the ellipse and a level ``c_in`` below it bound a positively invariant
annulus without equilibria, which by Poincare-Bendixson contains a periodic orbit.

Tools
-----
- :func:`lie_derivative`: ``V_dot = grad V . f`` exactly (sympy).
- :func:`check_sign`, :func:`check_negative_semidefinite`, :func:`check_positive_definite`,
  :func:`check_negative_definite`, :func:`check_radially_unbounded`: decide a sign claim and
  return a :class:`SignVerdict` (``holds`` is True, False or None = undecided).
- :func:`certify_annulus`: trapping annulus and Poincare-Bendixson certificate for a planar
  system with a repelling origin (:class:`AnnulusCertificate`).
- :func:`certify_global_asymptotic_stability`: Barbashin-Krasovskii-LaSalle certificate.
- :func:`lyapunov_analysis`: the parachute application (:class:`LyapunovAnalysis`).

How verdicts are reached
------------------------
``holds=False`` always comes with a counterexample: an exact rational state at which the
claim is verified to fail by exact rational arithmetic (or, for transcendental expressions,
by a high-precision ``mpmath.iv`` interval that excludes the claimed sign). ``holds=True``
comes from exact algebra (factorisation into even powers and factors whose sign is decided
by the monomial rule, Sylvester-type minors of quadratic forms or Sturm real-root counts of
univariate and dehomogenised binary forms) or from interval branch-and-bound: outward-rounded
floating-point intervals (one ulp after every field operation; elementary functions widened
by 2^-44) discard boxes, and every box of the final cover is re-checked with ``mpmath.iv``
(above 60 000 boxes the re-check is skipped and the certificate says so).
Unbounded regions are reduced to a box by explicit tail bounds (polynomial minorants whose
real roots are isolated exactly). Anything else is reported as undecided, never guessed.

Examples
--------
>>> import sympy as sp
>>> x, v = sp.symbols("x v", real=True)
>>> V = (x**2 + v**2) / 2
>>> vdot = lie_derivative(V, [v, -x - v / 5], [x, v])      # damped oscillator
>>> check_negative_semidefinite(vdot, [x, v]).holds
True
>>> bad = check_negative_semidefinite(lie_derivative(V, [v, -x + v / 5], [x, v]), [x, v])
>>> bad.holds, bad.counterexample_value > 0
(False, True)
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy as sp
from mpmath import iv

from ..params import Parameters

__all__ = [
    "SignVerdict",
    "AnnulusCertificate",
    "StabilityCertificate",
    "LyapunovAnalysis",
    "lie_derivative",
    "check_sign",
    "check_negative_semidefinite",
    "check_negative_definite",
    "check_positive_definite",
    "check_radially_unbounded",
    "certify_annulus",
    "certify_global_asymptotic_stability",
    "rotational_lyapunov_model",
    "lyapunov_analysis",
]

_SENSES = ("<=", "<", ">=", ">")
# Absolute widening of numpy's elementary functions (values of modulus <= 1 or relative):
# about 60 ulp at 1, far above the few-ulp error of any current libm.
_ELEM_EPS = 2.0**-44


# =============================================================================================
# Input handling
# =============================================================================================
def _exact(expr) -> sp.Expr:
    """sympify and replace every Float by the exact rational value of its binary number."""
    expr = sp.sympify(expr)
    floats = expr.atoms(sp.Float)
    if floats:
        expr = expr.xreplace({f: sp.Rational(f) for f in floats})
    return expr


def _states_tuple(states, name="states") -> tuple[sp.Symbol, ...]:
    if isinstance(states, sp.Symbol):
        states = [states]
    states = tuple(states)
    if not states or not all(isinstance(s, sp.Symbol) for s in states):
        raise ValueError(f"{name}: expected a non-empty sequence of sympy Symbols")
    if len(set(states)) != len(states):
        raise ValueError(f"{name}: repeated symbol")
    return states


def _check_free(expr, states, name):
    extra = expr.free_symbols - set(states)
    if extra:
        names = ", ".join(sorted(str(s) for s in extra))
        raise ValueError(f"{name}: free symbols other than the states: {names}")


def _parse_region(region, states) -> list[tuple[sp.Expr, str]]:
    """Region as a list of (expr, sense) meaning ``expr sense 0``."""
    if region is None:
        return []
    if isinstance(region, sp.core.relational.Relational):
        region = [region]
    out = []
    kinds = {
        sp.GreaterThan: ">=",
        sp.StrictGreaterThan: ">",
        sp.LessThan: "<=",
        sp.StrictLessThan: "<",
    }
    for rel in region:
        sense = kinds.get(type(rel))
        if sense is None:
            raise ValueError(f"region: expected sympy inequalities (>=, >, <=, <), got {rel!r}")
        expr = _exact(rel.lhs - rel.rhs)
        _check_free(expr, states, "region")
        out.append((expr, sense))
    return out


def _parse_box(box, states) -> tuple[np.ndarray, np.ndarray] | None:
    if box is None:
        return None
    if isinstance(box, dict):
        try:
            box = [box[s] for s in states]
        except KeyError as err:
            raise ValueError(f"box: no bounds for state {err.args[0]}") from None
    box = [tuple(b) for b in box]
    if len(box) != len(states) or any(len(b) != 2 for b in box):
        raise ValueError("box: expected one (lo, hi) pair per state")
    lo = np.array([float(b[0]) for b in box])
    hi = np.array([float(b[1]) for b in box])
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
        raise ValueError("box: bounds must be finite with lo <= hi")
    return lo, hi


def _fmt_region(region, box, n) -> str:
    parts = [f"{sp.sstr(e)} {s} 0" for e, s in region]
    if box is not None:
        lo, hi = box
        parts.append(
            "box " + " x ".join(f"[{a:.6g}, {b:.6g}]" for a, b in zip(lo, hi, strict=True))
        )
    return " and ".join(parts) if parts else f"R^{n}"


# =============================================================================================
# Interval arithmetic: numpy (outward rounded, vectorised over boxes) and mpmath.iv
# =============================================================================================
def _dn(x):
    return np.nextafter(x, -np.inf)


def _up(x):
    return np.nextafter(x, np.inf)


def _fix(lo, hi):
    lo = np.where(np.isnan(lo), -np.inf, lo)
    hi = np.where(np.isnan(hi), np.inf, hi)
    return lo, hi


class _NumpyIntervals:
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


class _MpmathIntervals:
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


class _Unsupported(ValueError):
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


def _build(expr: sp.Expr, states, ops) -> Callable:
    """Compile ``expr`` into a function of a list of intervals (one per state)."""
    index = {s: i for i, s in enumerate(states)}

    def build(e):
        if e.is_Symbol:
            if e not in index:
                raise _Unsupported(f"free symbol {e}")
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
        raise _Unsupported(f"cannot enclose {type(e).__name__}")

    return build(expr)


class _Enclosure:
    """A scalar expression compiled for float, numpy-interval and mpmath.iv evaluation.

    Enclosures intersect the natural interval extension with the mean-value form
    f(m) + grad f(B) . (B - m), which is what makes thin boxes near tangencies decidable.
    """

    def __init__(self, expr: sp.Expr, states):
        self.expr = expr
        self.states = states
        self.n = len(states)
        self.np_fn = _build(expr, states, _NumpyIntervals)
        self.iv_fn = _build(expr, states, _MpmathIntervals)
        grads = [sp.diff(expr, s) for s in states]
        self.np_grad = [_build(g, states, _NumpyIntervals) for g in grads]
        self.iv_grad = [_build(g, states, _MpmathIntervals) for g in grads]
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
            acc = _NumpyIntervals.add(acc, _NumpyIntervals.mul(g, d))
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


def _satisfies(interval, sense):
    lo, hi = interval
    return {"<=": hi <= 0, "<": hi < 0, ">=": lo >= 0, ">": lo > 0}[sense]


def _violates(interval, sense):
    lo, hi = interval
    return {"<=": lo > 0, "<": lo >= 0, ">=": hi < 0, ">": hi <= 0}[sense]


def _iv_point_sign(value: sp.Expr) -> int | None:
    """Sign of a closed-form real number: exact for rationals, else a 60-digit mpmath.iv box."""
    value = sp.sympify(value)
    if value.is_Rational:
        return int(sp.sign(value))
    old = iv.dps
    try:
        iv.dps = 60
        r = _build(value, (), _MpmathIntervals)([])
        if r.a > 0:
            return 1
        if r.b < 0:
            return -1
    except _Unsupported:
        return None
    finally:
        iv.dps = old
    return None


# =============================================================================================
# Branch and bound
# =============================================================================================
class _BoxTest:
    """Decides whether a box is discharged.

    A box is discharged if it lies outside the region (some constraint definitely violated),
    if the goal definitely holds on it, if one of ``nonzero_any`` definitely excludes 0 on it,
    or if it lies inside one of ``inside`` (boxes handled by a separate argument).
    """

    def __init__(self, region=(), goal=None, nonzero_any=(), inside=()):
        self.region = list(region)
        self.goal = goal
        self.nonzero_any = list(nonzero_any)
        self.inside = [(np.asarray(a, float), np.asarray(b, float)) for a, b in inside]

    def numpy(self, lo, hi):
        done = np.zeros(lo.shape[0], dtype=bool)
        for a, b in self.inside:
            done |= np.all(lo >= a, axis=1) & np.all(hi <= b, axis=1)
        for enc, sense in self.region:
            idx = np.flatnonzero(~done)
            if idx.size == 0:
                return done
            done[idx] |= _violates(enc.enclose_np(lo[idx], hi[idx]), sense)
        if self.goal is not None:
            idx = np.flatnonzero(~done)
            if idx.size:
                enc, sense = self.goal
                done[idx] |= _satisfies(enc.enclose_np(lo[idx], hi[idx]), sense)
        for enc in self.nonzero_any:
            idx = np.flatnonzero(~done)
            if idx.size == 0:
                break
            r_lo, r_hi = enc.enclose_np(lo[idx], hi[idx])
            done[idx] |= (r_lo > 0) | (r_hi < 0)
        return done

    def mpmath(self, lo, hi):
        for a, b in self.inside:
            if np.all(lo >= a) and np.all(hi <= b):
                return True
        for enc, sense in self.region:
            if _violates(enc.enclose_iv(lo, hi), sense):
                return True
        if self.goal is not None and _satisfies(self.goal[0].enclose_iv(lo, hi), self.goal[1]):
            return True
        for enc in self.nonzero_any:
            r_lo, r_hi = enc.enclose_iv(lo, hi)
            if r_lo > 0 or r_hi < 0:
                return True
        return False


@dataclass
class _BnBOutcome:
    proved: bool
    boxes: int
    cover: int
    candidates: np.ndarray
    note: str


def _branch_and_bound(
    test: _BoxTest,
    lo0,
    hi0,
    *,
    max_boxes: int = 400_000,
    min_rel_width: float = 1e-9,
    mpmath_cover_limit: int = 60_000,
) -> _BnBOutcome:
    """Breadth-first bisection until every box is discharged by ``test``.

    The cover (discharged boxes) is re-checked box by box with mpmath.iv; a box that fails
    the re-check is split up to four more times in mpmath before the proof is abandoned.
    """
    lo0 = np.asarray(lo0, float)
    hi0 = np.asarray(hi0, float)
    span = np.where(hi0 > lo0, hi0 - lo0, 1.0)
    lo, hi = lo0[None, :].copy(), hi0[None, :].copy()
    cover_lo, cover_hi = [], []
    boxes = 0
    while lo.shape[0]:
        boxes += lo.shape[0]
        ok = test.numpy(lo, hi)
        cover_lo.append(lo[ok])
        cover_hi.append(hi[ok])
        lo, hi = lo[~ok], hi[~ok]
        if lo.shape[0] == 0:
            break
        rel = (hi - lo) / span
        if boxes > max_boxes or rel.max(axis=1).min() < min_rel_width:
            order = np.argsort(-rel.max(axis=1))
            centres = 0.5 * (lo + hi)[order[:200]]
            why = "box budget exhausted" if boxes > max_boxes else "boxes too thin to decide"
            return _BnBOutcome(False, boxes, 0, centres, why)
        dim = np.argmax(rel, axis=1)
        rows = np.arange(lo.shape[0])
        mid = 0.5 * (lo[rows, dim] + hi[rows, dim])
        hi_left = hi.copy()
        hi_left[rows, dim] = mid
        lo_right = lo.copy()
        lo_right[rows, dim] = mid
        lo = np.concatenate([lo, lo_right])
        hi = np.concatenate([hi_left, hi])
    cover_lo = np.concatenate(cover_lo)
    cover_hi = np.concatenate(cover_hi)
    n_cover = cover_lo.shape[0]
    if n_cover > mpmath_cover_limit:
        return _BnBOutcome(
            True,
            boxes,
            n_cover,
            np.empty((0, lo0.size)),
            f"{n_cover} boxes, outward-rounded float intervals (mpmath re-check skipped)",
        )
    for a, b in zip(cover_lo, cover_hi, strict=True):
        if not _mpmath_recheck(test, a, b, depth=4):
            return _BnBOutcome(
                False, boxes, n_cover, (0.5 * (a + b))[None, :], "mpmath re-check failed"
            )
    return _BnBOutcome(True, boxes, n_cover, np.empty((0, lo0.size)), f"{n_cover} boxes")


def _mpmath_recheck(test, lo, hi, depth):
    if test.mpmath(lo, hi):
        return True
    if depth == 0:
        return False
    d = int(np.argmax(hi - lo))
    mid = 0.5 * (lo[d] + hi[d])
    h1 = hi.copy()
    h1[d] = mid
    l2 = lo.copy()
    l2[d] = mid
    return _mpmath_recheck(test, lo, h1, depth - 1) and _mpmath_recheck(test, l2, hi, depth - 1)


# =============================================================================================
# Exact sign classes of polynomial factors
# =============================================================================================
_STRICT_RANK = {"everywhere": 0, "origin": 1, "weak": 2}


@dataclass(frozen=True)
class _Sign:
    """Sign of a function on R^n: +1/-1 (0: identically zero), and where it is nonzero.

    ``strict`` is "everywhere" (never zero), "origin" (zero only at x = 0) or "weak".
    """

    sign: int
    strict: str
    how: str


def _combine(a: _Sign, b: _Sign) -> _Sign:
    if a.sign == 0 or b.sign == 0:
        return _Sign(0, "weak", "zero factor")
    strict = max(a.strict, b.strict, key=_STRICT_RANK.get)
    return _Sign(a.sign * b.sign, strict, "")


def _principal_minors_nonneg(M: sp.Matrix) -> bool:
    n = M.shape[0]
    for k in range(1, n + 1):
        for idx in itertools.combinations(range(n), k):
            if M.extract(list(idx), list(idx)).det() < 0:
                return False
    return True


def _leading_minors_pos(M: sp.Matrix) -> bool:
    return all(M[:k, :k].det() > 0 for k in range(1, M.shape[0] + 1))


def _classify_univariate(poly: sp.Poly, n_states: int) -> tuple[_Sign | None, str]:
    """Sign of a univariate polynomial on R by square-free decomposition and Sturm counts."""
    if poly.is_zero:
        return _Sign(0, "weak", "zero"), "zero"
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
        return _Sign(s, "everywhere", "no real roots (Sturm)"), "no real roots"
    if only_zero_root and n_states == 1:
        return _Sign(s, "origin", "only real root is 0"), "root only at 0"
    return _Sign(s, "weak", "real roots of even multiplicity only (Sturm)"), "even roots"


def _classify_factor(f: sp.Expr, states) -> tuple[_Sign | None, str]:
    """Exact sign class of one polynomial factor on R^n, or (None, reason)."""
    if not f.free_symbols & set(states):
        s = _iv_point_sign(f)
        if s is None:
            return None, "constant of undecided sign"
        return _Sign(s, "everywhere" if s else "weak", "constant"), "constant"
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
            return _Sign(s, strict, "monomial rule (even powers, one coefficient sign)"), ""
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
                return _Sign(s, strict, how), ""
        return None, "quadratic with an indefinite homogenised matrix (sign change)"
    used = [i for i in range(n) if P.degree(states[i]) > 0]
    if len(used) == 1:
        x = states[used[0]]
        cls, why = _classify_univariate(sp.Poly(f, x), n)
        if cls is not None:
            cls = _Sign(cls.sign, cls.strict, "univariate: " + cls.how)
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
        return _Sign(cls.sign, strict, how), ""
    return None, "no exact rule applies"


def _factor_split(expr: sp.Expr, states):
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


def _exact_class(expr: sp.Expr, states, *, tail_bnb: bool = True):
    """Sign class of ``expr`` on R^n from its factorisation, or (None, notes)."""
    const, even, odd = _factor_split(expr, states)
    s0 = _iv_point_sign(const)
    if s0 is None:
        return None, ["constant factor of undecided sign"]
    if s0 == 0:
        return _Sign(0, "weak", "identically zero"), ["identically zero"]
    total = _Sign(s0, "everywhere", "")
    notes = [] if const == 1 else [f"constant factor {sp.Float(const, 4)} (sign {s0:+d})"]
    for base, power in odd + even:
        cls, why = _classify_factor(base, states)
        if cls is None and tail_bnb:
            cls, why2 = _strict_sign_by_bnb(base, states)
            why = why2 if cls is not None else f"{why}; {why2}"
        if power % 2 == 0:
            strict = cls.strict if cls is not None else "weak"
            total = _combine(total, _Sign(1, strict, ""))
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
    R = _tail_radius(h, states)
    if R is None:
        return None, "no tail bound"
    try:
        test = _BoxTest(goal=(_Enclosure(h, states), ">"))
    except _Unsupported as err:
        return None, str(err)
    out = _branch_and_bound(test, -R * np.ones(n), R * np.ones(n), max_boxes=100_000)
    if not out.proved:
        return None, "branch and bound inconclusive"
    how = f"strictly of one sign: tail bound |x|_inf >= {R:.4g}, interval cover ({out.note})"
    return _Sign(s, "everywhere", how), ""


# =============================================================================================
# Tail bounds for unbounded regions
# =============================================================================================
_BOUNDED = {sp.sin: 1, sp.cos: 1, sp.tanh: 1, sp.atan: sp.Rational(15708, 10000)}


def _polynomial_minorant(h: sp.Expr, states) -> sp.Expr | None:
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


def _root_radius(poly: sp.Poly) -> float:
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
    rho = max(_root_radius(w), 1e-6)
    t = w.gens[0]
    f = _build(w.as_expr(), (t,), _NumpyIntervals)
    edges = np.linspace(-rho, rho, 2049)
    lo, _ = f([(edges[:-1], edges[1:])])
    return float(min(0.0, np.min(lo)))


def _tail_radius(h: sp.Expr, states) -> float | None:
    """R such that h(x) > 0 whenever |x|_inf >= R, from a polynomial minorant; None if none."""
    W = _polynomial_minorant(h, states)
    if W is None or W == 0:
        return None
    if not W.free_symbols:
        return 1.0 if W > 0 else None  # h >= W > 0 everywhere: any cube will do
    P = sp.Poly(W, *states)
    len(states)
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
            R = max(R, _root_radius(wp + sp.Poly(shift, wp.gens[0])))
        return R + 1e-9
    d = P.total_degree()
    form = sum(
        (
            c * sp.prod([s**e for s, e in zip(states, m, strict=True)])
            for m, c in terms
            if sum(m) == d
        )
    )
    m_lo = _form_min_on_cube(sp.expand(form), states)
    if m_lo is None or m_lo <= 0:
        return None
    C = [sp.Integer(0)] * d
    for m, c in terms:
        if sum(m) < d:
            C[sum(m)] += abs(c)
    r = sp.Dummy("r")
    p = sp.Poly(sp.Rational(m_lo) * r**d - sum(C[j] * r**j for j in range(d)), r)
    # One sign change (Descartes), so p > 0 beyond its unique positive root.
    return max(_root_radius(p), 0.0) + 1e-9


def _form_min_on_cube(form: sp.Expr, states) -> float | None:
    """A rigorous positive lower bound of a form on the surface of [-1, 1]^n, or None."""
    n = len(states)
    enc = _Enclosure(form, states)
    rng = np.random.default_rng(2)
    pts = rng.uniform(-1, 1, size=(4000, n))
    face = rng.integers(0, n, size=4000)
    pts[np.arange(4000), face] = rng.choice([-1.0, 1.0], size=4000)
    sampled = float(np.min(enc.float_fn(pts)))
    if sampled <= 0:
        return None
    m0 = 0.5 * sampled
    shifted = _Enclosure(sp.expand(form - sp.Rational(m0)), states)
    test = _BoxTest(goal=(shifted, ">"))
    for i in range(n):
        for side in (-1.0, 1.0):
            lo, hi = -np.ones(n), np.ones(n)
            lo[i] = hi[i] = side
            if not _branch_and_bound(test, lo, hi, max_boxes=50_000).proved:
                return None
    return m0


# =============================================================================================
# Verdicts
# =============================================================================================
@dataclass
class SignVerdict:
    """Outcome of a sign claim ``expression <sense> 0`` on a region.

    Attributes
    ----------
    claim : str
        The claim in words, e.g. ``"-2*y**2 <= 0 on R^2"``.
    holds : bool or None
        True: proved; False: refuted by ``counterexample``; None: undecided.
    expression : sympy.Expr
        The expression (exact rational coefficients).
    states : tuple of sympy.Symbol
    counterexample : tuple of sympy.Rational or None
        An exact state at which the claim fails.
    counterexample_value : sympy.Expr or None
        The exact value of the expression there.
    method : str
        How the verdict was reached.
    certificate : str
        The argument (proof steps, or why the counterexample refutes the claim).
    """

    claim: str
    holds: bool | None
    expression: sp.Expr
    states: tuple
    counterexample: tuple | None = None
    counterexample_value: sp.Expr | None = None
    method: str = ""
    certificate: str = ""

    def __repr__(self):
        s = f"SignVerdict(holds={self.holds}, claim={self.claim!r}, method={self.method!r}"
        if self.counterexample is not None:
            pt = ", ".join(
                f"{k}={v}" for k, v in zip(self.states, self.counterexample, strict=True)
            )
            s += f", counterexample=({pt}), value={float(self.counterexample_value):.6g}"
        return s + ")"

    def counterexample_float(self) -> list[float] | None:
        """The counterexample as floats (None if there is none)."""
        if self.counterexample is None:
            return None
        return [float(v) for v in self.counterexample]

    def to_dict(self) -> dict:
        """JSON-friendly form (floats and strings)."""
        return {
            "claim": self.claim,
            "holds": self.holds,
            "counterexample": self.counterexample_float(),
            "counterexample_value": None
            if self.counterexample_value is None
            else float(self.counterexample_value),
            "method": self.method,
            "certificate": self.certificate,
        }


def lie_derivative(V, f: Sequence, states) -> sp.Expr:
    """Exact derivative of ``V`` along ``x' = f(x)``: ``grad V . f``, expanded.

    Parameters
    ----------
    V : sympy expression
    f : sequence of sympy expressions, one per state
    states : sequence of sympy.Symbol

    Returns
    -------
    sympy.Expr
        ``sum_i dV/dx_i * f_i`` with floats made exact rationals, expanded (so that cancelling
        terms, e.g. the sin terms of a mechanical energy, cancel).

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y", real=True)
    >>> lie_derivative(x**2 + y**2, [-x**3 + y, -x - y**3], [x, y])
    -2*x**4 - 2*y**4
    """
    states = _states_tuple(states)
    f = [_exact(fi) for fi in f]
    if len(f) != len(states):
        raise ValueError(f"f: expected {len(states)} components, got {len(f)}")
    V = _exact(V)
    return sp.expand(sum(sp.diff(V, s) * fi for s, fi in zip(states, f, strict=True)))


def _sample_points(n, box, rng, n_grid=None):
    """Sample states: a grid (plus jitter) in a box, or logarithmic shells in all directions."""
    if box is not None:
        lo, hi = box
        k = {1: 801, 2: 121, 3: 25}.get(n, None)
        if k is not None:
            axes = [np.linspace(a, b, k) for a, b in zip(lo, hi, strict=True)]
            pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, n)
        else:
            pts = rng.uniform(lo, hi, size=(20000, n))
        centre = 0.5 * (lo + hi)
        half = 0.5 * (hi - lo)
        shells = centre + half * np.clip(_shell_points(n, rng, np.logspace(-4, 0, 17)), -1.0, 1.0)
        return np.concatenate([pts, shells])
    return _shell_points(n, rng, np.logspace(-3, 3, 31))


def _shell_points(n, rng, radii):
    if n == 1:
        dirs = np.array([[1.0], [-1.0]])
    elif n == 2:
        ang = np.linspace(0, 2 * np.pi, 97)[:-1]
        dirs = np.stack([np.cos(ang), np.sin(ang)], 1)
    else:
        dirs = rng.normal(size=(400, n))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    return (radii[:, None, None] * dirs[None, :, :]).reshape(-1, n)


def _rational_candidates(x: np.ndarray):
    """Short rational approximations of a float point, simplest first."""
    seen = set()
    for d in range(1, 13):
        pt = tuple(sp.Rational(round(float(v), d)).limit_denominator(10**d) for v in x)
        if pt not in seen:
            seen.add(pt)
            yield pt
    for d in range(2, 18):
        pt = tuple(sp.Rational(f"{float(v):.{d}g}") for v in x)
        if pt not in seen:
            seen.add(pt)
            yield pt


def _exact_point_check(expr, states, sense, region, pt, exclude_origin=False):
    """Exact check that ``pt`` lies in the region and violates ``expr sense 0``.

    Returns the exact value at pt on success, else None.
    """
    if exclude_origin and all(v == 0 for v in pt):
        return None
    subs = dict(zip(states, pt, strict=True))
    for e, s in region:
        sg = _iv_point_sign(e.xreplace(subs))
        if sg is None or not {"<=": sg <= 0, "<": sg < 0, ">=": sg >= 0, ">": sg > 0}[s]:
            return None
    val = expr.xreplace(subs)  # a Rational for polynomials; else a closed-form number
    sg = _iv_point_sign(val)
    if sg is None:
        return None
    fails = {"<=": sg > 0, "<": sg >= 0, ">=": sg < 0, ">": sg <= 0}[sense]
    return val if fails else None


def _search_counterexample(
    expr, states, sense, region, box, *, exclude_origin=False, seed=0, extra_points=None
):
    """Sampling + local optimisation for a violation, then exact rational verification."""
    from scipy.optimize import minimize

    n = len(states)
    rng = np.random.default_rng(seed)
    try:
        fn = sp.lambdify(states, expr, "numpy")
        cons = [(sp.lambdify(states, e, "numpy"), s) for e, s in region]
    except Exception:  # noqa: BLE001
        return None
    sgn = 1.0 if sense in ("<=", "<") else -1.0  # violation score: sgn * expr > 0 (or >= 0)

    def score(P):
        with np.errstate(all="ignore"):
            v = sgn * np.broadcast_to(np.asarray(fn(*P.T), float), P.shape[:1])
        return np.where(np.isfinite(v), v, -np.inf)

    def margin(P):
        m = np.full(P.shape[0], np.inf)
        with np.errstate(all="ignore"):
            for c, s in cons:
                v = np.broadcast_to(np.asarray(c(*P.T), float), P.shape[:1])
                m = np.minimum(m, v if s in (">=", ">") else -v)
        if box is not None:
            m = np.minimum(m, np.min(np.minimum(P - box[0], box[1] - P), axis=1))
        return np.where(np.isnan(m), -np.inf, m)

    pts = _sample_points(n, box, rng)
    if box is None and expr.is_polynomial(*states):
        # directions at infinity: where the leading form violates the claim, so does the
        # polynomial far enough out along that direction
        P = sp.Poly(expr, *states)
        d = P.total_degree()
        lead = sum(
            (c * sp.prod([v**e for v, e in zip(states, m, strict=True)]))
            for m, c in P.terms()
            if sum(m) == d
        )
        dirs = _shell_points(n, rng, np.ones(1))
        with np.errstate(all="ignore"):
            lv = sgn * np.broadcast_to(
                np.asarray(sp.lambdify(states, lead, "numpy")(*dirs.T), float), dirs.shape[:1]
            )
        far = dirs[lv > 0]
        if far.size:
            pts = np.concatenate(
                [pts, (np.logspace(3, 12, 10)[:, None, None] * far).reshape(-1, n)]
            )
    if extra_points is not None and len(extra_points):
        pts = np.concatenate([np.asarray(extra_points, float).reshape(-1, n), pts])
    if exclude_origin:
        pts = pts[np.any(pts != 0, axis=1)]
    sc, mg = score(pts), margin(pts)
    feasible = mg >= 0
    strict = sense in ("<", ">")
    hits = np.flatnonzero(feasible & ((sc >= 0) if strict else (sc > 0)))
    # prefer large violations at moderate distances: simple, well-conditioned witnesses
    degree = sp.Poly(expr, *states).total_degree() if expr.is_polynomial(*states) else 4
    rank = sc[hits] / (1.0 + np.linalg.norm(pts[hits], axis=1)) ** (degree + 2)
    order = hits[np.argsort(-rank)][:40]
    tried = [pts[i] for i in order]
    if len(order) < 5:
        # local search from the best feasible (or least infeasible) samples
        key = np.where(feasible, sc, -1e6 + mg)
        scale = np.maximum(np.std(pts, axis=0), 1e-6)
        for i in np.argsort(-key)[:6]:

            def obj(z):
                P = (z * scale)[None, :]
                return -(score(P)[0]) + 1e3 * max(0.0, -margin(P)[0])

            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(
                    obj,
                    pts[i] / scale,
                    method="Nelder-Mead",
                    options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 2000},
                )
            z = (res.x * scale)[None, :]
            if margin(z)[0] >= 0 and (score(z)[0] >= 0 if strict else score(z)[0] > 0):
                tried.append(z[0])
    for x in tried:
        for pt in _rational_candidates(np.asarray(x)):
            val = _exact_point_check(expr, states, sense, region, pt, exclude_origin)
            if val is not None and (box is None or _point_in_box(pt, box)):
                return pt, val
    return None


def _point_in_box(pt, box):
    return all(float(a) <= float(v) <= float(b) for v, a, b in zip(pt, box[0], box[1], strict=True))


def _refuted(claim, expr, states, pt, val, how):
    pts = ", ".join(f"{s} = {v}" for s, v in zip(states, pt, strict=True))
    cert = f"At {pts} the expression equals {sp.sstr(val)} ~ {float(val):.6g} (exact): {how}."
    return SignVerdict(claim, False, expr, states, pt, val, "counterexample", cert)


def check_sign(
    expr,
    states,
    sense: str,
    region=None,
    box=None,
    *,
    seed: int = 0,
    max_boxes: int = 400_000,
) -> SignVerdict:
    """Decide the claim ``expr <sense> 0`` for all states in a region.

    Parameters
    ----------
    expr : sympy expression in ``states`` (floats are taken as their exact binary values)
    states : sequence of sympy.Symbol
    sense : {"<=", "<", ">=", ">"}
    region : sympy inequality or sequence of them, optional
        The claim is made on the set where all hold (e.g. ``[V >= c]``); default all of R^n.
    box : sequence of (lo, hi) per state or dict, optional
        Restrict the claim to this box. Without a box an unbounded region is reduced to a
        bounded one by a tail bound, when one can be derived.
    seed : int
        Seed of the counterexample sampler (the verdict does not depend on it when it is
        True; a False verdict is exact whatever the seed).
    max_boxes : int
        Budget of the interval branch and bound.

    Returns
    -------
    SignVerdict

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y", real=True)
    >>> check_sign(x**2 - x*y + y**2, [x, y], ">=").holds
    True
    >>> v = check_sign(x**2 - 3*x*y + y**2, [x, y], ">=")
    >>> v.holds, v.counterexample_value < 0
    (False, True)
    """
    if sense not in _SENSES:
        raise ValueError(f"sense: expected one of {_SENSES}, got {sense!r}")
    states = _states_tuple(states)
    expr = _exact(expr)
    _check_free(expr, states, "expr")
    reg = _parse_region(region, states)
    bx = _parse_box(box, states)
    where = _fmt_region(reg, bx, len(states))
    claim = f"{sp.sstr(expr.evalf(6))} {sense} 0 on {where}"

    if expr == 0:
        ok = sense in ("<=", ">=")
        if ok:
            return SignVerdict(
                claim, True, expr, states, method="exact", certificate="identically zero"
            )
        return _refuted(
            claim,
            expr,
            states,
            (sp.Integer(0),) * len(states),
            sp.Integer(0),
            "the expression is identically zero",
        )

    # (1) exact algebra on all of R^n
    notes: list[str] = []
    if not reg and bx is None and expr.is_polynomial(*states):
        cls, notes = _exact_class(expr, states)
        if cls is not None:
            ok = {
                "<=": cls.sign <= 0,
                ">=": cls.sign >= 0,
                "<": cls.sign < 0 and cls.strict == "everywhere",
                ">": cls.sign > 0 and cls.strict == "everywhere",
            }[sense]
            if ok:
                cert = "Factorisation: " + "; ".join(notes) + "."
                return SignVerdict(
                    claim, True, expr, states, method="exact factorisation", certificate=cert
                )

    # (2) counterexample
    found = _search_counterexample(expr, states, sense, reg, bx, seed=seed)
    if found is not None:
        return _refuted(claim, expr, states, *found, f"the claim {sense} 0 fails there")

    # (3) interval branch and bound on a bounded domain
    outcome_note = "; ".join(notes)
    goal_expr, goal_sense, split_note = expr, sense, ""
    if expr.is_polynomial(*states) or expr.is_Mul:
        try:
            const, even, odd = _factor_split(expr, states)
        except Exception:  # noqa: BLE001 - no factorisation: bound the whole expression
            const, even, odd = None, [], []
        if even and sense in ("<=", ">="):
            goal_expr = sp.expand(const * sp.prod([b**p for b, p in odd]))
            split_note = (
                "even-power factors "
                + ", ".join(f"({sp.sstr(b)})^{p}" for b, p in even)
                + " are >= 0; the remaining factor is bounded instead. "
            )
    if bx is None:
        violating = -goal_expr if goal_sense in ("<=", "<") else goal_expr
        R = _tail_radius(violating, states)  # outside the cube the claim holds strictly
        if R is None:
            return SignVerdict(
                claim,
                None,
                expr,
                states,
                method="undecided",
                certificate=(
                    "no exact rule and no tail bound for an "
                    f"unbounded region; give a box. {outcome_note}"
                ),
            )
        n = len(states)
        lo, hi = -R * np.ones(n), R * np.ones(n)
        tail_note = f"outside |x|_inf < {R:.6g} the claim holds strictly (polynomial minorant); "
    else:
        lo, hi = bx
        tail_note = ""
    # A non-strict claim that is tight at the origin (value and gradient zero) cannot be
    # decided by intervals near 0; a definite interval Hessian on a small cube decides it there.
    inside, local_note = [], ""
    n = len(states)
    zero = dict.fromkeys(states, sp.Integer(0))
    if goal_sense in ("<=", ">=") and np.all(lo <= 0) and np.all(hi >= 0):
        signed = goal_expr if goal_sense == ">=" else -goal_expr
        try:
            tight = sp.simplify(signed.xreplace(zero)) == 0 and all(
                sp.simplify(sp.diff(signed, v).xreplace(zero)) == 0 for v in states
            )
        except Exception:  # noqa: BLE001
            tight = False
        if tight:
            r0 = _hessian_pd_radius(signed, states, float(np.max(np.abs(np.r_[lo, hi]))))
            if r0 is not None:
                inside = [(-r0 * np.ones(n), r0 * np.ones(n))]
                local_note = (
                    f"value and gradient vanish at 0 and the interval Hessian is definite on "
                    f"|x|_inf <= {r0:.3g} (Taylor: the claim holds there); "
                )
    try:
        test = _BoxTest(
            region=[(_Enclosure(e, states), s) for e, s in reg],
            goal=(_Enclosure(goal_expr, states), goal_sense),
            inside=inside,
        )
    except _Unsupported as err:
        return SignVerdict(
            claim,
            None,
            expr,
            states,
            method="undecided",
            certificate=f"interval evaluation unsupported: {err}",
        )
    out = _branch_and_bound(test, lo, hi, max_boxes=max_boxes)
    if out.proved:
        cert = (
            f"{split_note}{tail_note}{local_note}interval branch and bound proves "
            f"{sp.sstr(goal_expr.evalf(6))} {goal_sense} 0 on every box meeting the region "
            f"({out.note}, {out.boxes} boxes examined)."
        )
        return SignVerdict(
            claim, True, expr, states, method="interval branch and bound", certificate=cert
        )
    found = _search_counterexample(
        expr, states, sense, reg, bx, seed=seed + 1, extra_points=out.candidates
    )
    if found is not None:
        return _refuted(claim, expr, states, *found, f"the claim {sense} 0 fails there")
    return SignVerdict(
        claim,
        None,
        expr,
        states,
        method="undecided",
        certificate=(f"no proof ({out.note}) and no verified counterexample. {outcome_note}"),
    )


def check_negative_semidefinite(vdot, states, region=None, box=None, **kwargs) -> SignVerdict:
    """Decide ``vdot <= 0`` on a region (all of R^n by default). See :func:`check_sign`.

    Examples
    --------
    >>> import sympy as sp
    >>> x, v = sp.symbols("x v", real=True)
    >>> check_negative_semidefinite(-2 * v**2 / 5, [x, v]).holds
    True
    """
    return check_sign(vdot, states, "<=", region=region, box=box, **kwargs)


def check_positive_definite(V, states, box=None, *, seed: int = 0) -> SignVerdict:
    """Decide ``V(0) = 0`` and ``V(x) > 0`` for ``x != 0`` (in ``box``, or on all of R^n).

    Polynomials are decided by exact factorisation where possible. Otherwise: the gradient at
    0 must vanish exactly, an interval Hessian on a small cube ``B0`` around 0 must be positive
    definite for every matrix it contains (then ``V(x) = x' H(xi) x / 2 > 0`` on ``B0 \\ {0}``
    by Taylor's theorem), and interval branch and bound covers the rest of the box; on R^n the
    box comes from a tail bound.

    Examples
    --------
    >>> import sympy as sp
    >>> th, w = sp.symbols("theta w", real=True)
    >>> check_positive_definite(w**2 / 2 + 1 - sp.cos(th), [th, w], box=[(-3, 3), (-3, 3)]).holds
    True
    """
    states = _states_tuple(states)
    V = _exact(V)
    _check_free(V, states, "V")
    bx = _parse_box(box, states)
    n = len(states)
    where = _fmt_region([], bx, n)
    claim = f"{sp.sstr(V.evalf(6))} > 0 for x != 0 on {where}, = 0 at 0"
    zero = dict.fromkeys(states, sp.Integer(0))
    v0 = sp.simplify(V.xreplace(zero))
    if v0 != 0:
        return SignVerdict(
            claim, False, V, states, (sp.Integer(0),) * n, v0, "counterexample", f"V(0) = {v0} != 0"
        )
    notes = []
    if V.is_polynomial(*states):
        cls, notes = _exact_class(V, states)  # on R^n, hence on any box
        if cls is not None and cls.sign > 0 and cls.strict == "origin":
            return SignVerdict(
                claim,
                True,
                V,
                states,
                method="exact factorisation",
                certificate="Factorisation: " + "; ".join(notes) + ".",
            )
    found = _search_counterexample(V, states, ">", [], bx, exclude_origin=True, seed=seed)
    if found is not None:
        return _refuted(claim, V, states, *found, "V <= 0 at a nonzero state")
    grad0 = [sp.simplify(sp.diff(V, s).xreplace(zero)) for s in states]
    if any(g != 0 for g in grad0):
        return SignVerdict(
            claim,
            None,
            V,
            states,
            method="undecided",
            certificate=f"gradient at 0 is {grad0}, not zero",
        )
    if bx is None:
        R = _tail_radius(V, states)
        if R is None:
            return SignVerdict(
                claim,
                None,
                V,
                states,
                method="undecided",
                certificate="no tail bound on R^n; give a box",
            )
        lo, hi = -R * np.ones(n), R * np.ones(n)
        tail = f"V > 0 for |x|_inf >= {R:.6g} (polynomial minorant); "
    else:
        lo, hi = bx
        tail = ""
        if np.any(lo > 0) or np.any(hi < 0):
            lo, hi = np.minimum(lo, 0), np.maximum(hi, 0)
    r0 = _hessian_pd_radius(V, states, float(np.max(np.abs(np.r_[lo, hi]))))
    if r0 is None:
        return SignVerdict(
            claim,
            None,
            V,
            states,
            method="undecided",
            certificate="no cube around 0 with a positive definite interval Hessian",
        )
    try:
        test = _BoxTest(
            goal=(_Enclosure(V, states), ">"), inside=[(-r0 * np.ones(n), r0 * np.ones(n))]
        )
    except _Unsupported as err:
        return SignVerdict(claim, None, V, states, method="undecided", certificate=str(err))
    out = _branch_and_bound(test, lo, hi)
    if out.proved:
        cert = (
            f"V(0) = 0, grad V(0) = 0; the interval Hessian on |x|_inf <= {r0:.4g} is positive "
            f"definite for every matrix in it, so V > 0 there except at 0; {tail}interval "
            f"branch and bound proves V > 0 on the rest ({out.note})."
        )
        return SignVerdict(
            claim, True, V, states, method="Hessian + branch and bound", certificate=cert
        )
    return SignVerdict(
        claim,
        None,
        V,
        states,
        method="undecided",
        certificate=f"branch and bound inconclusive ({out.note})",
    )


def check_negative_definite(expr, states, box=None, **kwargs) -> SignVerdict:
    """Decide ``expr(0) = 0`` and ``expr(x) < 0`` for ``x != 0`` (see check_positive_definite).

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y", real=True)
    >>> check_negative_definite(-2 * x**4 - 2 * y**4, [x, y]).holds
    True
    """
    states = _states_tuple(states)
    expr = _exact(expr)
    v = check_positive_definite(-expr, states, box=box, **kwargs)
    claim = v.claim.replace(sp.sstr((-expr).evalf(6)), sp.sstr(expr.evalf(6)), 1)
    claim = claim.replace("> 0 for x != 0", "< 0 for x != 0", 1)
    val = None if v.counterexample_value is None else -v.counterexample_value
    return SignVerdict(
        claim,
        v.holds,
        expr,
        states,
        v.counterexample,
        val,
        v.method,
        v.certificate.replace("V", "-expr"),
    )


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


def _hessian_pd_radius(V, states, r_max):
    n = len(states)
    try:
        rows = [[_Enclosure(sp.diff(V, a, b), states) for b in states] for a in states]
    except _Unsupported:
        return None
    r = min(max(r_max / 4, 1e-3), 1.0)
    while r > 1e-7:
        if _interval_matrix_regular_or_pd(rows, -r * np.ones(n), r * np.ones(n), pd=True):
            return r
        r /= 4
    return None


def check_radially_unbounded(V, states) -> SignVerdict:
    """Decide ``V(x) -> infinity`` as ``|x| -> infinity`` via a polynomial minorant.

    Sufficient test: ``V >= W`` with ``W`` polynomial (bounded terms such as ``c cos(theta)``
    replaced by ``-|c|``) and either ``W`` a sum of univariate polynomials of even degree and
    positive leading coefficient in every state, or the leading form of ``W`` positive on the
    unit cube's surface. Returns holds=True with the argument, else None (undecided).

    Examples
    --------
    >>> import sympy as sp
    >>> th, w = sp.symbols("theta w", real=True)
    >>> check_radially_unbounded(w**2 / 2 - sp.cos(th) + th**4, [th, w]).holds
    True
    """
    states = _states_tuple(states)
    V = _exact(V)
    claim = f"{sp.sstr(V.evalf(6))} radially unbounded"
    W = _polynomial_minorant(V, states)
    if W is None:
        return SignVerdict(
            claim, None, V, states, method="undecided", certificate="no polynomial minorant"
        )
    P = sp.Poly(W, *states)
    terms = P.terms()
    if all(sum(1 for e in m if e) <= 1 for m, _ in terms):
        ok = True
        for i, x in enumerate(states):
            w = sum((c * x ** m[i] for m, c in terms if m[i] > 0), sp.Integer(0))
            if w == 0:
                ok = False
                break
            wp = sp.Poly(w, x)
            ok &= wp.degree() % 2 == 0 and wp.LC() > 0
        if ok:
            cert = (
                f"V >= {sp.sstr(W.evalf(6))}, a sum of univariate polynomials of even degree "
                "with positive leading coefficients"
            )
            return SignVerdict(
                claim, True, V, states, method="separable minorant", certificate=cert
            )
    d = P.total_degree()
    form = sum(
        (
            c * sp.prod([s**e for s, e in zip(states, m, strict=True)])
            for m, c in terms
            if sum(m) == d
        )
    )
    m_lo = _form_min_on_cube(sp.expand(form), states) if d > 0 else None
    if m_lo is not None:
        cert = f"the leading form of the minorant is >= {m_lo:.4g} on the unit cube's surface"
        return SignVerdict(claim, True, V, states, method="leading form", certificate=cert)
    return SignVerdict(
        claim,
        None,
        V,
        states,
        method="undecided",
        certificate="minorant not separable and leading form not definite",
    )


# =============================================================================================
# Zero sets: equilibria and the LaSalle condition
# =============================================================================================
def _only_common_zero_is_origin(F, states, lo, hi):
    """Prove that the map F (n expressions) vanishes in the box only at the origin.

    Near 0 an interval Jacobian that is nonsingular for every member gives uniqueness
    (mean-value theorem: F(x) = J x with J in the interval hull); elsewhere some component
    of F is shown to exclude 0. Returns (proved, note).
    """
    n = len(states)
    zero = dict.fromkeys(states, sp.Integer(0))
    if any(sp.simplify(Fi.xreplace(zero)) != 0 for Fi in F):
        return False, "F(0) != 0"
    try:
        rows = [[_Enclosure(sp.diff(Fi, s), states) for s in states] for Fi in F]
        encs = [_Enclosure(Fi, states) for Fi in F]
    except _Unsupported as err:
        return False, str(err)
    r = min(0.25 * float(np.min(hi - lo)), 1.0)
    r0 = None
    while r > 1e-7:
        if _interval_matrix_regular_or_pd(rows, -r * np.ones(n), r * np.ones(n), pd=False):
            r0 = r
            break
        r /= 4
    if r0 is None:
        return False, "no cube around 0 with a nonsingular interval Jacobian"
    test = _BoxTest(nonzero_any=encs, inside=[(-r0 * np.ones(n), r0 * np.ones(n))])
    out = _branch_and_bound(test, lo, hi)
    if not out.proved:
        return False, f"branch and bound inconclusive ({out.note})"
    return True, (
        f"interval Jacobian nonsingular on |x|_inf <= {r0:.3g} (unique zero there), "
        f"some component nonzero elsewhere ({out.note})"
    )


def _halfline_sign(phi, s, direction):
    """(R, sign) with sign*phi(s) > 0 for direction*s >= R, from polynomial minorants."""
    t = sp.Dummy("t", real=True)
    g = sp.expand(phi.xreplace({s: direction * t}))
    for sign in (1, -1):
        W = _polynomial_minorant(sign * g, (t,))
        if W is None or W == 0:
            continue
        P = sp.Poly(W, t)
        if P.degree() >= 1 and P.LC() > 0:
            return _root_radius(P) + 1e-9, sign
    return None


def _line_zero_only_at_origin(phi, s, r_box):
    """Prove phi(s) != 0 for real s != 0 (phi(0) = 0 allowed): local slope, cover, tails."""
    phi = sp.expand(phi)
    notes = []
    bounds = []
    for direction in (1, -1):
        hs = _halfline_sign(phi, s, direction)
        if hs is None:
            return False, "no tail bound on a half-line"
        bounds.append(hs[0])
    R = max(max(bounds), r_box)
    enc = _Enclosure(phi, (s,))
    p0 = sp.simplify(phi.xreplace({s: 0}))
    inside = []
    if p0 == 0:
        d_enc = _Enclosure(sp.diff(phi, s), (s,))
        r = min(R / 4, 1.0)
        while r > 1e-7:
            lo_d, hi_d = d_enc.enclose_iv(np.array([-r]), np.array([r]))
            if lo_d > 0 or hi_d < 0:
                break
            r /= 4
        else:
            return False, "slope at 0 not bounded away from zero"
        inside = [(np.array([-r]), np.array([r]))]
        notes.append(f"phi' != 0 on |s| <= {r:.3g}")
    out = _branch_and_bound(_BoxTest(nonzero_any=[enc], inside=inside), [-R], [R])
    if not out.proved:
        return False, "cover inconclusive"
    notes.append(f"phi != 0 elsewhere on |s| <= {R:.4g} ({out.note}) and beyond (minorant)")
    return True, "; ".join(notes)


def _lasalle_line_check(h, f, states, r_box):
    """For an even-factor base h that is a state x_j (planar): on {x_j = 0}, L_f h = 0 only at 0.

    Then no trajectory other than the origin stays in {h = 0}: the set where the even factor
    of V_dot vanishes contains no invariant set except the equilibrium.
    """
    if h not in states and (-h) not in states:
        return None, f"even factor base {h} is not a state variable"
    xj = h if h in states else -h
    others = [s for s in states if s != xj]
    if len(others) != 1:
        return None, "line check implemented for planar systems"
    Lfh = sp.expand(sum(sp.diff(xj, s) * fi for s, fi in zip(states, f, strict=True)))
    phi = sp.expand(Lfh.xreplace({xj: 0}))
    ok, note = _line_zero_only_at_origin(phi, others[0], r_box)
    return (
        ok,
        f"on {xj} = 0: d{xj}/dt = {sp.sstr(phi.evalf(5))} vanishes only at the origin: {note}",
    )


# =============================================================================================
# Planar annulus certificate (Poincare-Bendixson)
# =============================================================================================
def _round_sig(x: float, sig: int, up: bool) -> sp.Rational:
    if x == 0:
        return sp.Integer(0)
    e = math.floor(math.log10(abs(x))) - sig + 1
    q = sp.Rational(10) ** e
    k = sp.Rational(x) / q
    return (sp.ceiling(k) if up else sp.floor(k)) * q


@dataclass
class AnnulusCertificate:
    """Trapping annulus ``{c_in <= V <= c_out}`` of a planar system and what it proves.

    Attributes
    ----------
    periodic_orbit_certified : bool
        All proof steps passed: the annulus is compact, positively invariant and free of
        equilibria, so (Poincare-Bendixson) it contains a periodic orbit.
    globally_attracting : bool or None
        Every trajectory except the origin has a periodic orbit in the annulus as its
        omega-limit set (LaSalle-type argument on the tails; None if a global step failed).
    c_in, c_out : float
        Certified levels (c_in below, c_out above the true optimal levels).
    c_in_optimal, c_out_optimal : float
        Numerical optimal levels: min of V where V_dot <= 0 (inner) and sup of V where
        V_dot > 0 (outer) -- the smallest trapping level c*.
    x1_max_bounds, x1_min_bounds : (float, float)
        Any periodic orbit in the annulus has max x1 in x1_max_bounds and min x1 in
        x1_min_bounds (x1 = first state).
    vdot, even_factor, sign_factor : sympy.Expr
        V_dot = even_factor * sign_factor with even_factor >= 0.
    origin_eigenvalues : list of complex
    box : (ndarray, ndarray)
        The box of the interval proofs.
    steps : list of (str, bool, str)
        Each proof step: name, passed, note.
    """

    periodic_orbit_certified: bool
    globally_attracting: bool | None
    c_in: float
    c_out: float
    c_in_optimal: float
    c_out_optimal: float
    x1_max_bounds: tuple
    x1_min_bounds: tuple
    V: sp.Expr
    f: tuple
    states: tuple
    vdot: sp.Expr
    even_factor: sp.Expr
    sign_factor: sp.Expr
    origin_eigenvalues: list
    box: tuple
    steps: list = field(default_factory=list)

    def __repr__(self):
        return (
            f"AnnulusCertificate(periodic_orbit_certified={self.periodic_orbit_certified}, "
            f"globally_attracting={self.globally_attracting}, c_in={self.c_in:.6g}, "
            f"c_out={self.c_out:.6g}, x1_max_bounds=({self.x1_max_bounds[0]:.4g}, "
            f"{self.x1_max_bounds[1]:.4g}))"
        )

    @property
    def certificate(self) -> str:
        """The argument, step by step."""
        lines = [f"[{'ok' if ok else 'FAILED'}] {name}: {note}" for name, ok, note in self.steps]
        if self.periodic_orbit_certified:
            lines.append(
                "Hence A = {c_in <= V <= c_out} is compact and positively invariant (V_dot <= 0 "
                "on {V >= c_out}, V_dot >= 0 on {V <= c_in}; weak inequalities suffice for "
                "invariance because they hold on the whole outer/inner set, not only on the "
                "level curve) and has no equilibrium, so by Poincare-Bendixson it contains a "
                "periodic orbit, which surrounds the origin and the inner set."
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            "periodic_orbit_certified": bool(self.periodic_orbit_certified),
            "globally_attracting": self.globally_attracting,
            "c_in": float(self.c_in),
            "c_out": float(self.c_out),
            "c_in_optimal": float(self.c_in_optimal),
            "c_out_optimal": float(self.c_out_optimal),
            "x1_max_bounds": [float(v) for v in self.x1_max_bounds],
            "x1_min_bounds": [float(v) for v in self.x1_min_bounds],
            "origin_eigenvalues": [[float(z.real), float(z.imag)] for z in self.origin_eigenvalues],
            "steps": [{"name": n, "passed": bool(ok), "note": s} for n, ok, s in self.steps],
        }

    def plot(self, ax=None, trajectory=None, labels=None, n_grid=301):
        """Level sets c_in, c_out, the region V_dot > 0 shaded, and optionally a trajectory.

        Parameters
        ----------
        ax : matplotlib Axes, optional
        trajectory : array (N, 2), optional
            States to overlay (e.g. a simulated limit cycle).
        labels : (str, str), optional
            Axis labels with units; default the state names.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        V = sp.lambdify(self.states, self.V, "numpy")
        Vd = sp.lambdify(self.states, self.vdot, "numpy")
        # frame: the part of the proof box where V <= 1.2 c*, padded
        lo, hi = self.box
        X, Y = np.meshgrid(np.linspace(lo[0], hi[0], n_grid), np.linspace(lo[1], hi[1], n_grid))
        inside = np.broadcast_to(V(X, Y), X.shape) <= 1.2 * self.c_out
        if inside.any():
            ext_x = 1.1 * np.max(np.abs(X[inside]))
            ext_y = 1.1 * np.max(np.abs(Y[inside]))
        else:
            ext_x, ext_y = float(hi[0]), float(hi[1])
        X, Y = np.meshgrid(np.linspace(-ext_x, ext_x, n_grid), np.linspace(-ext_y, ext_y, n_grid))
        VV = np.broadcast_to(V(X, Y), X.shape)
        DD = np.broadcast_to(Vd(X, Y), X.shape)
        ax.contourf(X, Y, (DD > 0).astype(float), levels=[0.5, 1.5], colors=["tab:red"], alpha=0.25)
        ax.plot([], [], color="tab:red", alpha=0.4, lw=8, label="V_dot > 0")
        ax.contour(X, Y, VV, levels=[self.c_in], colors=["tab:blue"])
        ax.contour(X, Y, VV, levels=[self.c_out], colors=["tab:green"])
        ax.plot([], [], color="tab:blue", label=f"V = c_in = {self.c_in:.4g}")
        ax.plot([], [], color="tab:green", label=f"V = c* = {self.c_out:.4g}")
        if trajectory is not None:
            tr = np.asarray(trajectory, float)
            ax.plot(tr[:, 0], tr[:, 1], color="k", lw=1.0, label="trajectory")
        xl, yl = labels if labels is not None else (str(self.states[0]), str(self.states[1]))
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title("Trapping annulus {c_in <= V <= c*}")
        ax.legend(loc="best", fontsize=8)
        return ax


def _numeric_extremum(obj, cons_fn, box, maximise, rng):
    """Extremum of obj(x) over {cons_fn(x) >= 0} in a box: grid, then SLSQP polishing."""
    from scipy.optimize import minimize

    lo, hi = box
    n = lo.size
    pts = _sample_points(n, box, rng)
    ov = obj(pts)
    feas = cons_fn(pts) >= 0
    if not feas.any():
        return None, None
    sgn = -1.0 if maximise else 1.0
    idx = np.flatnonzero(feas)
    best = idx[np.argsort(sgn * ov[idx])[:8]]
    val, arg = ov[best[0]], pts[best[0]]
    for i in best:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(
                lambda z: sgn * obj(z[None, :])[0],
                pts[i],
                method="SLSQP",
                constraints=[{"type": "ineq", "fun": lambda z: cons_fn(z[None, :])[0]}],
                bounds=list(zip(lo, hi, strict=True)),
                options={"ftol": 1e-15, "maxiter": 500},
            )
        if cons_fn(res.x[None, :])[0] >= -1e-12 and sgn * obj(res.x[None, :])[0] < sgn * val:
            val, arg = obj(res.x[None, :])[0], res.x
    return float(val), arg


def certify_annulus(
    f: Sequence,
    V,
    states,
    *,
    box=None,
    margin: float = 0.01,
    significant_digits: int = 3,
) -> AnnulusCertificate:
    """Certify a trapping annulus of a planar system with a repelling origin.

    Writes ``V_dot = e * g`` with ``e`` a product of even powers (``e >= 0``), and finds

    - ``c* = sup {V : g > 0}``, the smallest level with ``V_dot <= 0`` on ``{V >= c*}``;
    - ``c_in = inf {V : g < 0}``, the largest level with ``V_dot >= 0`` on ``{V <= c_in}``;

    numerically, then rounds them outward by ``margin`` (relative) and proves rigorously:

    0. the origin is an equilibrium whose linearisation has both eigenvalues in Re > 0;
    1. ``V > c_out`` on the boundary of the box, and ``grad V`` vanishes in the box only at
       the origin, so ``{V <= c_out}`` (in the box) is one compact set: every component of a
       sublevel set holds a critical point;
    2. ``g < 0`` on ``{V >= c_out}`` and ``g > 0`` on ``{V <= c_in}`` (interval branch and bound);
    3. the only equilibrium in the box is the origin (interval Jacobian + cover);
    3a. bounds on the first state: ``{V <= c_out}`` lies in a slab (cover), and segments from
       0 to witness points lie in ``{V < c_in}``, which every periodic orbit in the annulus
       surrounds -- so the orbit's max of x1 lies in ``x1_max_bounds``;
    4. on ``{h = 0}`` (h the base of the even factor, e.g. ``theta_dot``) ``dh/dt`` vanishes
       only at the origin, so no orbit other than the origin lies where ``V_dot = 0`` -- the
       LaSalle ingredient: strict decrease outside a level set is impossible since
       ``V_dot = 0`` on the whole line ``{h = 0}``, but trajectories cross that line.

    Steps 1-3 give a compact, positively invariant annulus without equilibria, hence a
    periodic orbit (Poincare-Bendixson). With step 4, tail bounds (``g < 0`` and ``V > c_out``
    outside the box) and radial unboundedness of ``V``, every trajectory except the origin
    tends to a periodic orbit in the annulus (``globally_attracting``).

    Parameters
    ----------
    f : two sympy expressions, the vector field
    V : sympy expression, the candidate function (``V(0) = 0``, positive nearby)
    states : two sympy Symbols
    box : optional ((lo, hi), (lo, hi)); default from tail bounds
    margin : float
        Relative outward rounding of the levels (smaller: tighter annulus, more boxes).
    significant_digits : int
        Digits of the certified levels.

    Returns
    -------
    AnnulusCertificate

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y", real=True)
    >>> f = [y, -x + (1 - x**2 - y**2) * y]                     # limit cycle: unit circle
    >>> cert = certify_annulus(f, (x**2 + y**2) / 2, [x, y])
    >>> cert.periodic_orbit_certified, round(cert.c_out_optimal, 9), cert.c_out
    (True, 0.5, 0.506)
    """
    states = _states_tuple(states)
    if len(states) != 2:
        raise ValueError("states: certify_annulus needs a planar system (two states)")
    f = tuple(_exact(fi) for fi in f)
    if len(f) != 2:
        raise ValueError("f: expected two components")
    V = _exact(V)
    for name, e in (("f", f[0]), ("f", f[1]), ("V", V)):
        _check_free(e, states, name)
    if not 0 < margin < 0.5:
        raise ValueError(f"margin: expected 0 < margin < 0.5, got {margin!r}")
    rng = np.random.default_rng(0)
    steps: list[tuple[str, bool, str]] = []
    vdot = lie_derivative(V, f, states)
    const, even, odd = _factor_split(vdot, states)
    e_fac = sp.prod([b**p for b, p in even]) if even else sp.Integer(1)
    g_fac = sp.expand(const * sp.prod([b**p for b, p in odd]))
    zero = dict.fromkeys(states, sp.Integer(0))
    J0 = sp.Matrix(f).jacobian(states).xreplace(zero)
    eig = [complex(sp.N(ev)) for ev in J0.eigenvals(multiple=True)]
    unstable = all(z.real > 0 for z in eig)
    f0_zero = all(sp.simplify(fi.xreplace(zero)) == 0 for fi in f)
    steps.append(
        (
            "origin",
            f0_zero and unstable,
            f"f(0) = 0, linearisation eigenvalues {', '.join(f'{z:.4g}' for z in eig)} "
            f"({'both with positive real part: repelling' if unstable else 'not repelling'})",
        )
    )

    def fail(reason):
        steps.append(("levels", False, reason))
        nan = float("nan")
        return AnnulusCertificate(
            False,
            None,
            nan,
            nan,
            nan,
            nan,
            (nan, nan),
            (nan, nan),
            V,
            f,
            states,
            vdot,
            e_fac,
            g_fac,
            eig,
            (None, None),
            steps,
        )

    R_g = _tail_radius(-g_fac, states)
    if box is None:
        if R_g is None:
            return fail("no tail bound for {V_dot > 0}; give a box")
        lo, hi = -R_g * np.ones(2), R_g * np.ones(2)
    else:
        lo, hi = _parse_box(box, states)
    Vf = _Enclosure(V, states).float_fn
    gf = _Enclosure(g_fac, states).float_fn
    c_out_opt, _ = _numeric_extremum(Vf, gf, (lo, hi), True, rng)
    c_in_opt, _ = _numeric_extremum(Vf, lambda P: -gf(P), (lo, hi), False, rng)
    if c_out_opt is None or c_in_opt is None or not 0 < c_in_opt <= c_out_opt:
        return fail(f"no annulus: inner level {c_in_opt}, outer level {c_out_opt}")
    encg = _Enclosure(g_fac, states)
    # Levels rounded outward by the margin; if a numerical optimum was inaccurate the proof
    # fails, and the margin is widened (3x, then 10x) before giving up.
    for widen in (1, 3, 10):
        m = min(margin * widen, 0.5)
        c_out = _round_sig(c_out_opt * (1 + m), significant_digits, up=True)
        if box is None:
            R_V = _tail_radius(V - c_out, states)
            if R_V is None:
                return fail("no tail bound for {V <= c_out}; give a box")
            R = max(R_g, R_V)
            lo, hi = -R * np.ones(2), R * np.ones(2)
        encV_out = _Enclosure(sp.expand(V - c_out), states)
        out2 = _branch_and_bound(_BoxTest(region=[(encV_out, ">=")], goal=(encg, "<")), lo, hi)
        if out2.proved:
            break
    for widen in (1, 3, 10):
        c_in = _round_sig(c_in_opt * (1 - min(margin * widen, 0.5)), significant_digits, up=False)
        encV_in = _Enclosure(sp.expand(V - c_in), states)
        out3 = _branch_and_bound(_BoxTest(region=[(encV_in, "<=")], goal=(encg, ">")), lo, hi)
        if out3.proved:
            break
    # 1. the outer sublevel set is inside the box and connected
    ok1 = True
    for i in range(2):
        for side in (lo[i], hi[i]):
            a, b = lo.copy(), hi.copy()
            a[i] = b[i] = side
            ok1 &= _branch_and_bound(_BoxTest(goal=(encV_out, ">")), a, b).proved
    gradV = [sp.diff(V, s) for s in states]
    okc, notec = _only_common_zero_is_origin(gradV, states, lo, hi)
    steps.append(
        (
            "outer set bounded and connected",
            ok1 and okc,
            f"V > {c_out} on the boundary of the {_fmt_region([], (lo, hi), 2)}; grad V = 0 "
            f"only at the origin ({notec}), so every component of {{V <= c_out}} would hold a "
            "critical point: the set is connected",
        )
    )
    # 2. sign of g outside / inside
    steps.append(
        (
            "V_dot <= 0 on {V >= c_out}",
            out2.proved,
            f"V_dot = ({sp.sstr(e_fac)}) * g, g = {sp.sstr(g_fac.evalf(5))}; g < 0 on "
            f"{{V >= {c_out}}} in the box ({out2.note})",
        )
    )
    steps.append(
        (
            "V_dot >= 0 on {V <= c_in}",
            out3.proved,
            f"g > 0 on {{V <= {c_in}}} ({out3.note})",
        )
    )
    # 3. equilibria
    ok4, note4 = _only_common_zero_is_origin(list(f), states, lo, hi)
    steps.append(("equilibria", ok4, f"f = 0 in the box only at the origin: {note4}"))
    # x1 bounds on the annulus
    x1 = states[0]
    x1_bounds = {}
    for sgn in (1, -1):
        val_out, _ = _numeric_extremum(
            lambda P, s=sgn: s * P[:, 0], lambda P: -encV_out.float_fn(P), (lo, hi), True, rng
        )
        hi_b = _round_sig(val_out * (1 + margin), 4, up=True)
        region = [(_Enclosure(sp.expand(sgn * x1 - hi_b), states), ">=")]
        okb = _branch_and_bound(_BoxTest(region=region, goal=(encV_out, ">")), lo, hi).proved
        val_in, arg_in = _numeric_extremum(
            lambda P, s=sgn: s * P[:, 0], lambda P: -encV_in.float_fn(P), (lo, hi), True, rng
        )
        witness = [_round_sig(v * (1 - margin), 4, up=v < 0) for v in arg_in]
        s_par = sp.Dummy("s", real=True)
        seg = sp.expand(
            V.xreplace({st: s_par * w for st, w in zip(states, witness, strict=True)}) - c_in
        )
        okw = _branch_and_bound(
            _BoxTest(goal=(_Enclosure(seg, (s_par,)), "<")), [0.0], [1.0]
        ).proved
        x1_bounds[sgn] = (float(sgn * witness[0]), float(hi_b), okb and okw)
    max_b = (x1_bounds[1][0], x1_bounds[1][1])
    min_b = (-x1_bounds[-1][1], -x1_bounds[-1][0])
    okx = x1_bounds[1][2] and x1_bounds[-1][2]
    steps.append(
        (
            "x1 bounds",
            okx,
            f"{{V <= c_out}} lies in {min_b[0]:.4g} < {x1} < {max_b[1]:.4g}; the segments from 0 "
            f"to witnesses at {x1} = {max_b[0]:.4g} and {min_b[1]:.4g} lie in {{V < c_in}}, which "
            "any periodic orbit in the annulus surrounds",
        )
    )
    certified = all(ok for _, ok, _ in steps)
    # 4. LaSalle ingredients and global attraction
    glob: bool | None = None
    if certified:
        notes = []
        ok_l = True
        for base, _ in even:
            okb, note = _lasalle_line_check(base, f, states, float(hi[0]))
            notes.append(note)
            ok_l = ok_l and bool(okb)
        steps.append(
            (
                "LaSalle: {V_dot = 0} holds no orbit but the origin",
                ok_l,
                "; ".join(notes) if notes else "V_dot has no even factor",
            )
        )
        ru = check_radially_unbounded(V, states)
        tails_ok = R_g is not None and R_g <= float(hi[0]) and box is None
        steps.append(
            (
                "global",
                bool(ru.holds) and tails_ok,
                f"V radially unbounded: {ru.holds} ({ru.certificate}); g < 0 and V > c_out outside "
                f"the box: {tails_ok}",
            )
        )
        glob = True if (ok_l and ru.holds and tails_ok) else None
    return AnnulusCertificate(
        periodic_orbit_certified=certified,
        globally_attracting=glob,
        c_in=float(c_in),
        c_out=float(c_out),
        c_in_optimal=float(c_in_opt),
        c_out_optimal=float(c_out_opt),
        x1_max_bounds=max_b,
        x1_min_bounds=min_b,
        V=V,
        f=f,
        states=states,
        vdot=vdot,
        even_factor=e_fac,
        sign_factor=g_fac,
        origin_eigenvalues=eig,
        box=(lo, hi),
        steps=steps,
    )


@dataclass
class StabilityCertificate:
    """Global asymptotic stability of the origin by Barbashin-Krasovskii-LaSalle.

    Attributes
    ----------
    holds : bool or None
    periodic_orbit_excluded : bool
        No periodic orbit exists (it would need V_dot = 0 along it).
    steps : list of (str, bool or None, str)
    """

    holds: bool | None
    periodic_orbit_excluded: bool
    steps: list

    @property
    def certificate(self) -> str:
        return "\n".join(f"[{ok}] {name}: {note}" for name, ok, note in self.steps)

    def __repr__(self):
        return (
            f"StabilityCertificate(holds={self.holds}, "
            f"periodic_orbit_excluded={self.periodic_orbit_excluded})"
        )


def certify_global_asymptotic_stability(f: Sequence, V, states) -> StabilityCertificate:
    """Certify that the origin of a planar ``x' = f(x)`` is globally asymptotically stable.

    Needs: V positive definite and radially unbounded, V_dot <= 0 on R^2, and the set
    {V_dot = 0} containing no trajectory but the origin (checked on the zero lines of the
    even factors of V_dot; the remaining factor must be strictly signed).

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y", real=True)
    >>> certify_global_asymptotic_stability([y, -x - y], (x**2 + y**2) / 2, [x, y]).holds
    True
    """
    states = _states_tuple(states)
    f = tuple(_exact(fi) for fi in f)
    V = _exact(V)
    steps = []
    pd = check_positive_definite(V, states)
    steps.append(("V positive definite", pd.holds, pd.certificate))
    ru = check_radially_unbounded(V, states)
    steps.append(("V radially unbounded", ru.holds, ru.certificate))
    vdot = lie_derivative(V, f, states)
    nsd = check_negative_semidefinite(vdot, states)
    steps.append(("V_dot <= 0", nsd.holds, nsd.certificate))
    const, even, odd = _factor_split(vdot, states)
    g = sp.expand(const * sp.prod([b**p for b, p in odd]))
    cls, _ = _exact_class(g, states)
    g_strict = cls is not None and cls.sign < 0 and cls.strict == "everywhere"
    steps.append(("remaining factor < 0 everywhere", g_strict, sp.sstr(g.evalf(5))))
    ok_l = g_strict
    for base, _ in even:
        okb, note = _lasalle_line_check(base, f, states, 1.0)
        steps.append(("LaSalle line", okb, note))
        ok_l = ok_l and bool(okb)
    holds = True if (pd.holds and ru.holds and nsd.holds and ok_l) else None
    if nsd.holds is False:
        holds = False
    return StabilityCertificate(holds, bool(holds), steps)


# =============================================================================================
# Parachute application (Eqs. 14 and 19-25)
# =============================================================================================
THETA, THETA_DOT = sp.symbols("theta theta_dot", real=True)


@dataclass(frozen=True)
class RotationalLyapunovModel:
    """Exact symbolic pieces of the rotational model for one parameter set.

    ``f_full`` uses the full sin(theta) (Eq. 14); ``f_eq19`` the cubic truncation (Eq. 19).
    ``V_energy = theta_dot^2/2 + P(theta)`` with P the potential of the conservative part of
    Eq. 14; ``V_paper`` is Eq. 22 with k3 = 0 (the energy of Eq. 19's conservative part).
    Coefficients are exact rationals equal to the binary floats of
    :func:`pendctl.models.rotational_coefficients`.
    """

    states: tuple
    numbers: dict
    f_full: tuple
    f_eq19: tuple
    potential: sp.Expr
    V_energy: sp.Expr
    V_paper: sp.Expr
    eq19_coefficients: dict


def rotational_lyapunov_model(params: Parameters, eq11_sign: bool = False):
    """Exact sympy model of the rotational dynamics and its energy functions.

    The split ``theta_ddot + b theta_dot + k1 theta + n(theta, theta_dot) = 0`` with
    ``n = k (sin theta - theta) + K3 (theta + tau theta_dot)^3`` is built from the numbers of
    :func:`pendctl.models.rotational_coefficients`; Eq. 19's ``k2, a1, a2, a3`` are obtained by
    expanding the cubic-truncated ``n`` and matching coefficients, and the potential by
    ``P(theta) = int_0^theta (k1 s + n(s, 0)) ds``.
    """
    from ..models import rotational_coefficients

    co = rotational_coefficients(params, eq11_sign=eq11_sign)
    q = {k: sp.Rational(getattr(co, k)) for k in ("b", "k1", "k_s2", "K3", "tau_s")}
    b, k1, k, K3, tau = q["b"], q["k1"], q["k_s2"], q["K3"], q["tau_s"]
    th, thd = THETA, THETA_DOT
    alpha = th + tau * thd
    n_full = k * (sp.sin(th) - th) + K3 * alpha**3
    f_full = (thd, -b * thd - k1 * th - n_full)
    n_cubic = sp.expand(k * (sp.sin(th).series(th, 0, 4).removeO() - th) + K3 * alpha**3)
    poly = sp.Poly(n_cubic, th, thd)
    k2 = poly.coeff_monomial(th**3)
    eq19 = {
        "k2": k2,
        "a1": poly.coeff_monomial(th**2 * thd) / k2,
        "a2": poly.coeff_monomial(th * thd**2) / k2,
        "a3": poly.coeff_monomial(thd**3) / k2,
    }
    f_19 = (thd, sp.expand(-b * thd - k1 * th - n_cubic))
    s = sp.Dummy("s", real=True)
    P = sp.integrate(k1 * s + n_full.xreplace({thd: 0, th: s}), (s, 0, th))
    V_energy = thd**2 / 2 + sp.expand(P)
    V_paper = thd**2 / 2 + k1 * th**2 / 2 + k2 * th**4 / 4
    nums = {"b": b, "k1": k1, "k": k, "K3": K3, "tau": tau, **eq19}
    return RotationalLyapunovModel(
        (th, thd), nums, f_full, f_19, sp.expand(P), V_energy, V_paper, eq19
    )


def _show_product(expr, states) -> str:
    """``even * (rest)`` with the rest in floats, e.g. ``theta_dot**2*(0.42 - 4.6*theta**2...)``."""
    const, even, odd = _factor_split(expr, states)
    e = sp.prod([b**p for b, p in even]) if even else sp.Integer(1)
    g = sp.expand(const * sp.prod([b**p for b, p in odd]))
    return f"{sp.sstr(e)}*({sp.sstr(g.evalf(6))})" if even else sp.sstr(g.evalf(6))


def _paper_algebra():
    """Eqs. 19-25 with symbolic coefficients: actual V_dot, Eq. 25 and the dropped terms."""
    b, k1, k2, k3, a1, a2, a3 = sp.symbols("b k1 k2 k3 a1 a2 a3", real=True)
    th, thd = THETA, THETA_DOT
    thdd = -b * thd - k1 * th - k2 * th**3 - k2 * a1 * th**2 * thd - k2 * a2 * thd**2 * th
    thdd -= k2 * a3 * thd**3
    f = (thd, thdd)
    V_k3 = thd**2 / 2 + (k1 + k3) * th**2 / 2 + k2 * th**4 / 4  # Eq. 22
    eq25 = -b * thd**2 - k2 * a1 * th**2 * thd**2 - k2 * a3 * thd**4
    vdot_k3 = lie_derivative(V_k3, f, (th, thd))  # k3 a constant: Eq. 22 along Eq. 19
    vdot_0 = sp.expand(vdot_k3.subs(k3, 0))
    # k3 as the state function k2 a2 theta_dot^2 that the paper substitutes
    vdot_state = lie_derivative(V_k3.subs(k3, k2 * a2 * thd**2), f, (th, thd))
    return {
        "symbols": dict(b=b, k1=k1, k2=k2, k3=k3, a1=a1, a2=a2, a3=a3),
        "eq25": eq25,
        "vdot": vdot_0,
        "dropped": sp.expand(vdot_0 - eq25),
        "vdot_k3": vdot_k3,
        "dropped_k3": sp.expand(vdot_k3 - eq25),
        "vdot_k3_state": vdot_state,
        "dropped_k3_state": sp.expand(vdot_state - eq25),
    }


@dataclass
class LyapunovAnalysis:
    """Sec. IV.C checked: the paper's claim, and what can be certified instead.

    Attributes
    ----------
    paper_claim_holds : bool
        Does the conclusion of Sec. IV.C hold (V_dot <= 0 for the paper's V along the actual
        Eq. 19, *and* a limit cycle whose stability that would establish)? False for cdt311
        (V_dot > 0 near the origin) and also with the printed Eq. 11 sign (V_dot <= 0 then,
        but it proves the origin globally asymptotically stable and excludes any cycle).
    vdot_negative_semidefinite : bool or None
        Verdict on V_dot of Eq. 22 (k3 = 0) along Eq. 19 (truncated sin).
    counterexample : list of float or None
        ``[theta, theta_dot]`` where that V_dot > 0 (exact rational point, as floats).
    trapping_level : float
        Certified c* (full sin, energy V): V_dot <= 0 on {V >= c*}; 0 when V_dot <= 0 everywhere.
    periodic_orbit_certified : bool
    vdot, vdot_eq25, dropped_terms : sympy.Expr
        Symbolic (paper's coefficient names): actual V_dot, Eq. 25, actual - Eq. 25.
    vdot_numeric : sympy.Expr
        V_dot for the parameter set (exact rationals).
    dropped_terms_k3 : sympy.Expr
        Actual minus Eq. 25 with k3 kept as a constant: ``k3 theta theta_dot - k2 a2 theta
        theta_dot^3``. For any constant k3 != 0 its quadratic part ``k3 theta theta_dot - b
        theta_dot^2`` has determinant ``-k3^2/4 < 0``, so V_dot is indefinite near the origin
        whatever the sign of b.
    paper_verdict : SignVerdict
        ``vdot_numeric <= 0`` (the verdict behind ``vdot_negative_semidefinite``).
    paper_V_verdict : SignVerdict
        Positive definiteness of Eq. 22 with k3 = 0 (it holds: the first property is fine).
    eq25_verdict : SignVerdict
        Eq. 25 as printed, ``<= 0``: with b < 0 it fails too (the paper's own formula).
    dropped_terms_k3_state : sympy.Expr
        Actual minus Eq. 25 with k3 = k2 a2 theta_dot^2 inside V: ``k3_dot theta^2 / 2``,
        i.e. ``k2 a2 theta^2 theta_dot theta_ddot`` with theta_ddot from Eq. 19.
    k3_state_verdict : SignVerdict
        The other reading of the trick: k3 = k2 a2 theta_dot^2 substituted into V *before*
        differentiating (then the extra V terms contribute to V_dot).
    energy_vdot : sympy.Expr
        V_dot of the full-sin energy: theta_dot^2 (-b - Q).
    annulus : AnnulusCertificate or None
        With b < 0 (origin repelling).
    stability : StabilityCertificate or None
        With b > 0: global asymptotic stability of the origin.
    annulus_theta_bounds_rad : (float, float) or None
        Any periodic orbit in the annulus has max theta within these bounds.
    """

    paper_claim_holds: bool
    vdot_negative_semidefinite: bool | None
    counterexample: list | None
    trapping_level: float
    periodic_orbit_certified: bool
    inner_level: float | None
    annulus_theta_bounds_rad: tuple | None
    vdot: sp.Expr
    vdot_eq25: sp.Expr
    dropped_terms: sp.Expr
    dropped_terms_k3: sp.Expr
    dropped_terms_k3_state: sp.Expr
    vdot_numeric: sp.Expr
    energy_function: sp.Expr
    energy_vdot: sp.Expr
    paper_verdict: SignVerdict
    eq25_verdict: SignVerdict
    paper_V_verdict: SignVerdict
    k3_state_verdict: SignVerdict
    annulus: AnnulusCertificate | None
    stability: StabilityCertificate | None
    model: RotationalLyapunovModel
    eq11_sign: bool = False
    origin_globally_asymptotically_stable: bool | None = None
    globally_attracting: bool | None = None

    def __repr__(self):
        return (
            f"LyapunovAnalysis(paper_claim_holds={self.paper_claim_holds}, "
            f"vdot_negative_semidefinite={self.vdot_negative_semidefinite}, "
            f"counterexample={self.counterexample}, trapping_level={self.trapping_level:.6g}, "
            f"periodic_orbit_certified={self.periodic_orbit_certified})"
        )

    def to_dict(self) -> dict:
        """The ``lyapunov`` block of the analyze JSON (cli.md keys first), floats and lists."""
        d = {
            "paper_claim_holds": bool(self.paper_claim_holds),
            "vdot_negative_semidefinite": self.vdot_negative_semidefinite,
            "counterexample": self.counterexample,
            "trapping_level": float(self.trapping_level),
            "periodic_orbit_certified": bool(self.periodic_orbit_certified),
            "inner_level": None if self.inner_level is None else float(self.inner_level),
            "annulus_theta_bounds_rad": None
            if self.annulus_theta_bounds_rad is None
            else [float(v) for v in self.annulus_theta_bounds_rad],
            "globally_attracting": self.globally_attracting,
            "origin_globally_asymptotically_stable": self.origin_globally_asymptotically_stable,
            "eq11_sign": bool(self.eq11_sign),
            "vdot": sp.sstr(self.vdot),
            "vdot_eq25": sp.sstr(self.vdot_eq25),
            "dropped_terms": sp.sstr(self.dropped_terms),
            "dropped_terms_k3": sp.sstr(self.dropped_terms_k3),
            "energy_vdot": _show_product(self.energy_vdot, self.model.states),
            "eq25_negative_semidefinite": self.eq25_verdict.holds,
            "k3_state_negative_semidefinite": self.k3_state_verdict.holds,
        }
        if self.annulus is not None:
            d["annulus"] = self.annulus.to_dict()
        return d

    def plot(self, ax=None, trajectory=None):
        """Level sets c_in and c*, the region V_dot > 0 shaded, optional trajectory overlay."""
        labels = ("theta [rad]", "theta_dot [rad/s]")
        if self.annulus is not None:
            return self.annulus.plot(ax=ax, trajectory=trajectory, labels=labels)
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        V = sp.lambdify(self.model.states, self.energy_function, "numpy")
        X, Y = np.meshgrid(np.linspace(-1, 1, 201), np.linspace(-0.5, 0.5, 201))
        ax.contour(X, Y, V(X, Y), levels=8, colors="tab:blue", linewidths=0.8)
        ax.plot([], [], color="tab:blue", label="level sets of V (V_dot <= 0 everywhere)")
        if trajectory is not None:
            tr = np.asarray(trajectory, float)
            ax.plot(tr[:, 0], tr[:, 1], color="k", lw=1.0, label="trajectory")
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.legend(loc="best", fontsize=8)
        return ax


def lyapunov_analysis(params: Parameters, eq11_sign: bool = False, **annulus_kwargs):
    """Check Sec. IV.C for a parameter set and certify what does hold.

    The paper's claim is checked on Eq. 19 (sin truncated at cubic order, as the paper does):
    V of Eq. 22 with k3 = 0 along Eq. 19, plus Eq. 25 itself and both readings of the k3
    trick. The certificate uses the full-sin rotational model (Eq. 14) with the mechanical
    energy ``V = theta_dot^2/2 + P(theta)``, whose derivative is
    ``theta_dot^2 (-b - K3 tau (3 theta^2 + 3 tau theta theta_dot + tau^2 theta_dot^2))``:

    - ``b < 0`` (pinned sign, cdt311): trapping annulus, periodic orbit (Poincare-Bendixson),
      every other trajectory tends to a periodic orbit in the annulus;
    - ``b > 0`` (``eq11_sign=True``): ``V_dot <= 0`` everywhere and the origin is globally
      asymptotically stable (LaSalle); no periodic orbit exists.

    Parameters
    ----------
    params : Parameters
    eq11_sign : bool
        Use the unsteady-term sign printed in Eq. 11.
    **annulus_kwargs
        Passed to :func:`certify_annulus` (``margin``, ``significant_digits``).

    Returns
    -------
    LyapunovAnalysis

    Examples
    --------
    >>> import pendctl
    >>> an = lyapunov_analysis(pendctl.preset("cdt311"))
    >>> an.paper_claim_holds, an.vdot_negative_semidefinite, an.periodic_orbit_certified
    (False, False, True)
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a pendctl Parameters object, got {type(params)}")
    model = rotational_lyapunov_model(params, eq11_sign=eq11_sign)
    th, thd = model.states
    alg = _paper_algebra()
    sym = alg["symbols"]
    nums = model.numbers
    subs = {sym[k]: nums[k] for k in ("b", "k1", "k2", "a1", "a2", "a3")}
    vdot_num = sp.expand(alg["vdot"].xreplace(subs))
    # the same V_dot straight from the exact model (independent of the symbolic algebra)
    direct = lie_derivative(model.V_paper, model.f_eq19, model.states)
    if sp.expand(direct - vdot_num) != 0:
        raise ArithmeticError("V_dot of Eq. 22 along Eq. 19 disagrees with the algebra")
    states = (th, thd)
    paper = check_negative_semidefinite(vdot_num, states)
    eq25 = check_negative_semidefinite(sp.expand(alg["eq25"].xreplace(subs)), states)
    paper_V = check_positive_definite(model.V_paper, states)
    k3_state = check_negative_semidefinite(sp.expand(alg["vdot_k3_state"].xreplace(subs)), states)
    energy_vdot = lie_derivative(model.V_energy, model.f_full, states)
    annulus = stability = None
    trapping = 0.0
    c_in = None
    theta_bounds = None
    certified = False
    gas = None
    glob = None
    b = nums["b"]
    if b < 0:
        annulus = certify_annulus(model.f_full, model.V_energy, states, **annulus_kwargs)
        certified = annulus.periodic_orbit_certified
        trapping = annulus.c_out
        c_in = annulus.c_in
        theta_bounds = annulus.x1_max_bounds
        glob = annulus.globally_attracting
    else:
        stability = certify_global_asymptotic_stability(model.f_full, model.V_energy, states)
        gas = stability.holds
    # The conclusion needs both: V_dot <= 0 for the paper's V along the actual dynamics, and
    # a limit cycle. With V_dot <= 0 and {V_dot = 0} free of orbits (the LaSalle check of the
    # stability certificate) no cycle can exist, so the conclusion fails in either case.
    paper_claim = paper.holds is True and certified
    return LyapunovAnalysis(
        paper_claim_holds=paper_claim,
        vdot_negative_semidefinite=paper.holds,
        counterexample=paper.counterexample_float(),
        trapping_level=float(trapping),
        periodic_orbit_certified=bool(certified),
        inner_level=c_in,
        annulus_theta_bounds_rad=theta_bounds,
        vdot=alg["vdot"],
        vdot_eq25=alg["eq25"],
        dropped_terms=alg["dropped"],
        dropped_terms_k3=alg["dropped_k3"],
        dropped_terms_k3_state=alg["dropped_k3_state"],
        vdot_numeric=vdot_num,
        energy_function=model.V_energy,
        energy_vdot=energy_vdot,
        paper_verdict=paper,
        eq25_verdict=eq25,
        paper_V_verdict=paper_V,
        k3_state_verdict=k3_state,
        annulus=annulus,
        stability=stability,
        model=model,
        eq11_sign=bool(eq11_sign),
        origin_globally_asymptotically_stable=gas,
        globally_attracting=glob,
    )
