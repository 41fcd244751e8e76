"""Sign claims decided with honest verdicts: proved, refuted by an exact point, or undecided.

:func:`check_sign` decides ``expr sense 0`` on a region (all of R^n, a box, or a set given
by inequalities) and returns a :class:`SignVerdict`; :func:`check_negative_semidefinite`,
:func:`check_positive_definite`, :func:`check_negative_definite` and
:func:`check_radially_unbounded` are the Lyapunov-function claims built on it.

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
>>> x, y = sp.symbols("x y", real=True)
>>> disc, square = [x**2 + y**2 <= 1], [(-2, 2), (-2, 2)]
>>> check_sign(1 - x * y, [x, y], ">", region=disc, box=square).holds
True
>>> v = check_sign(x * y, [x, y], ">=", box=[(-1, 1), (-1, 1)])
>>> v.holds, v.counterexample_value < 0
(False, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .branch_bound import BoxTest, branch_and_bound
from .expressions import (
    _check_free,
    _exact,
    _fmt_region,
    _parse_box,
    _parse_region,
    _states_tuple,
)
from .intervals import Enclosure, UnsupportedExpression, _interval_matrix_regular_or_pd
from .search import search_counterexample
from .signs import exact_sign_class, factor_split
from .tails import form_min_on_cube, polynomial_minorant, tail_radius

__all__ = [
    "SignVerdict",
    "check_sign",
    "check_negative_semidefinite",
    "check_negative_definite",
    "check_positive_definite",
    "check_radially_unbounded",
]

_SENSES = ("<=", "<", ">=", ">")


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


def _refuted(claim, expr, states, pt, val, how):
    """The verdict False with the exact counterexample and why it refutes the claim."""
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
        return _identically_zero_verdict(claim, expr, states, sense)

    # (1) exact algebra on all of R^n
    notes: list[str] = []
    if not reg and bx is None and expr.is_polynomial(*states):
        cls, notes = exact_sign_class(expr, states)
        if _class_proves(cls, sense):
            cert = "Factorisation: " + "; ".join(notes) + "."
            return SignVerdict(
                claim, True, expr, states, method="exact factorisation", certificate=cert
            )

    # (2) counterexample
    found = search_counterexample(expr, states, sense, reg, bx, seed=seed)
    if found is not None:
        return _refuted(claim, expr, states, *found, f"the claim {sense} 0 fails there")

    # (3) interval branch and bound on a bounded domain
    return _interval_verdict(
        claim, expr, states, sense, reg, bx, "; ".join(notes), seed=seed, max_boxes=max_boxes
    )


def _identically_zero_verdict(claim, expr, states, sense) -> SignVerdict:
    """``0 sense 0``: true for the weak senses, refuted at the origin for the strict ones."""
    if sense in ("<=", ">="):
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


def _class_proves(cls, sense) -> bool:
    """Does the exact sign class (None: undecided) prove ``expr sense 0`` on R^n?"""
    if cls is None:
        return False
    return {
        "<=": cls.sign <= 0,
        ">=": cls.sign >= 0,
        "<": cls.sign < 0 and cls.strict == "everywhere",
        ">": cls.sign > 0 and cls.strict == "everywhere",
    }[sense]


def _interval_verdict(
    claim, expr, states, sense, reg, bx, outcome_note, *, seed, max_boxes
) -> SignVerdict:
    """Step (3) of :func:`check_sign`: branch and bound on a box (given or from a tail bound)."""
    goal_expr, split_note = _drop_even_factors(expr, states, sense)
    domain = _proof_box(goal_expr, states, sense, bx)
    if domain is None:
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
    lo, hi, tail_note = domain
    inside, local_note = _tight_origin_cube(goal_expr, states, sense, lo, hi)
    try:
        test = BoxTest(
            region=[(Enclosure(e, states), s) for e, s in reg],
            goal=(Enclosure(goal_expr, states), sense),
            inside=inside,
        )
    except UnsupportedExpression as err:
        return SignVerdict(
            claim,
            None,
            expr,
            states,
            method="undecided",
            certificate=f"interval evaluation unsupported: {err}",
        )
    out = branch_and_bound(test, lo, hi, max_boxes=max_boxes)
    if out.proved:
        cert = (
            f"{split_note}{tail_note}{local_note}interval branch and bound proves "
            f"{sp.sstr(goal_expr.evalf(6))} {sense} 0 on every box meeting the region "
            f"({out.note}, {out.boxes} boxes examined)."
        )
        return SignVerdict(
            claim, True, expr, states, method="interval branch and bound", certificate=cert
        )
    found = search_counterexample(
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


def _drop_even_factors(expr, states, sense):
    """(goal, note): for a weak claim, the expression without its even-power factors (>= 0)."""
    goal_expr, split_note = expr, ""
    if expr.is_polynomial(*states) or expr.is_Mul:
        try:
            const, even, odd = factor_split(expr, states)
        except Exception:  # noqa: BLE001 - no factorisation: bound the whole expression
            const, even, odd = None, [], []
        if even and sense in ("<=", ">="):
            goal_expr = sp.expand(const * sp.prod([b**p for b, p in odd]))
            split_note = (
                "even-power factors "
                + ", ".join(f"({sp.sstr(b)})^{p}" for b, p in even)
                + " are >= 0; the remaining factor is bounded instead. "
            )
    return goal_expr, split_note


def _proof_box(goal_expr, states, sense, bx):
    """(lo, hi, note): the given box, or a cube outside which a tail bound proves the claim."""
    if bx is not None:
        lo, hi = bx
        return lo, hi, ""
    violating = -goal_expr if sense in ("<=", "<") else goal_expr
    R = tail_radius(violating, states)  # outside the cube the claim holds strictly
    if R is None:
        return None
    n = len(states)
    lo, hi = -R * np.ones(n), R * np.ones(n)
    return lo, hi, f"outside |x|_inf < {R:.6g} the claim holds strictly (polynomial minorant); "


def _tight_origin_cube(goal_expr, states, sense, lo, hi):
    """(inside, note): a cube around 0 on which a weak claim tight at 0 holds by Taylor.

    A non-strict claim that is tight at the origin (value and gradient zero) cannot be decided
    by intervals near 0; a definite interval Hessian on a small cube decides it there.
    """
    inside, local_note = [], ""
    n = len(states)
    zero = dict.fromkeys(states, sp.Integer(0))
    if sense in ("<=", ">=") and np.all(lo <= 0) and np.all(hi >= 0):
        signed = goal_expr if sense == ">=" else -goal_expr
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
    return inside, local_note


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
        cls, notes = exact_sign_class(V, states)  # on R^n, hence on any box
        if cls is not None and cls.sign > 0 and cls.strict == "origin":
            return SignVerdict(
                claim,
                True,
                V,
                states,
                method="exact factorisation",
                certificate="Factorisation: " + "; ".join(notes) + ".",
            )
    found = search_counterexample(V, states, ">", [], bx, exclude_origin=True, seed=seed)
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
        R = tail_radius(V, states)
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
        test = BoxTest(
            goal=(Enclosure(V, states), ">"), inside=[(-r0 * np.ones(n), r0 * np.ones(n))]
        )
    except UnsupportedExpression as err:
        return SignVerdict(claim, None, V, states, method="undecided", certificate=str(err))
    out = branch_and_bound(test, lo, hi)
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


def _hessian_pd_radius(V, states, r_max):
    """Largest r = r_max/4, /16, ... (at most 1) with a positive definite interval Hessian on
    |x|_inf <= r, or None below 1e-7."""
    n = len(states)
    try:
        rows = [[Enclosure(sp.diff(V, a, b), states) for b in states] for a in states]
    except UnsupportedExpression:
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
    W = polynomial_minorant(V, states)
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
    m_lo = form_min_on_cube(sp.expand(form), states) if d > 0 else None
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
