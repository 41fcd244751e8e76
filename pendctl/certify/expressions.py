"""Exact symbolic inputs: expressions with exact rationals, state tuples, regions, boxes.

Every verified computation in :mod:`pendctl.certify` starts here: floats in a sympy expression
are replaced by the exact rational value of their binary number (so that exact algebra and the
interval evaluators see the same function), states are checked to be distinct symbols, and
regions (sympy inequalities) and boxes are parsed into one normal form. The Lie derivative
``V_dot = grad V . f`` is computed exactly from such inputs.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

__all__ = ["lie_derivative"]


def _exact(expr) -> sp.Expr:
    """sympify and replace every Float by the exact rational value of its binary number."""
    expr = sp.sympify(expr)
    floats = expr.atoms(sp.Float)
    if floats:
        expr = expr.xreplace({f: sp.Rational(f) for f in floats})
    return expr


def _states_tuple(states, name="states") -> tuple[sp.Symbol, ...]:
    """The states as a tuple of distinct sympy Symbols (a single Symbol is allowed)."""
    if isinstance(states, sp.Symbol):
        states = [states]
    states = tuple(states)
    if not states or not all(isinstance(s, sp.Symbol) for s in states):
        raise ValueError(f"{name}: expected a non-empty sequence of sympy Symbols")
    if len(set(states)) != len(states):
        raise ValueError(f"{name}: repeated symbol")
    return states


def _check_free(expr, states, name):
    """Reject an expression with free symbols other than the states."""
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
    """Box as float arrays (lo, hi), from (lo, hi) pairs per state or a dict by state."""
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
    """The region in words, e.g. ``"x - 1 >= 0 and box [0, 1] x [0, 1]"``."""
    parts = [f"{sp.sstr(e)} {s} 0" for e, s in region]
    if box is not None:
        lo, hi = box
        parts.append(
            "box " + " x ".join(f"[{a:.6g}, {b:.6g}]" for a, b in zip(lo, hi, strict=True))
        )
    return " and ".join(parts) if parts else f"R^{n}"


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
