"""Zero sets: where a map vanishes only at the origin (equilibria, the LaSalle condition).

:func:`only_common_zero_is_origin` proves that a map ``F: R^n -> R^n`` vanishes in a box only
at the origin (interval Jacobian nonsingular near 0, some component bounded away from 0 by
branch and bound elsewhere): applied to ``f`` it excludes other equilibria, applied to
``grad V`` other critical points. :func:`line_zero_only_at_origin` does the same for a function
of one variable on all of R (local slope, cover, polynomial tail bounds), and
:func:`lasalle_line_check` uses it to show that no orbit but the origin stays on a line
``{x_j = 0}`` where ``V_dot`` vanishes.

Examples
--------
>>> import numpy as np
>>> import sympy as sp
>>> x, y = sp.symbols("x y", real=True)
>>> only_common_zero_is_origin([y, -x - y], (x, y), -np.ones(2), np.ones(2))[0]
True
>>> line_zero_only_at_origin(x**3 + x, x, 1.0)[0]
True
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .branch_bound import BoxTest, branch_and_bound
from .intervals import Enclosure, UnsupportedExpression, _interval_matrix_regular_or_pd
from .tails import polynomial_minorant, root_radius

__all__ = ["only_common_zero_is_origin", "line_zero_only_at_origin", "lasalle_line_check"]


def only_common_zero_is_origin(F, states, lo, hi):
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
        rows = [[Enclosure(sp.diff(Fi, s), states) for s in states] for Fi in F]
        encs = [Enclosure(Fi, states) for Fi in F]
    except UnsupportedExpression as err:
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
    test = BoxTest(nonzero_any=encs, inside=[(-r0 * np.ones(n), r0 * np.ones(n))])
    out = branch_and_bound(test, lo, hi)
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
        W = polynomial_minorant(sign * g, (t,))
        if W is None or W == 0:
            continue
        P = sp.Poly(W, t)
        if P.degree() >= 1 and P.LC() > 0:
            return root_radius(P) + 1e-9, sign
    return None


def line_zero_only_at_origin(phi, s, r_box):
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
    enc = Enclosure(phi, (s,))
    p0 = sp.simplify(phi.xreplace({s: 0}))
    inside = []
    if p0 == 0:
        d_enc = Enclosure(sp.diff(phi, s), (s,))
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
    out = branch_and_bound(BoxTest(nonzero_any=[enc], inside=inside), [-R], [R])
    if not out.proved:
        return False, "cover inconclusive"
    notes.append(f"phi != 0 elsewhere on |s| <= {R:.4g} ({out.note}) and beyond (minorant)")
    return True, "; ".join(notes)


def lasalle_line_check(h, f, states, r_box):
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
    ok, note = line_zero_only_at_origin(phi, others[0], r_box)
    return (
        ok,
        f"on {xj} = 0: d{xj}/dt = {sp.sstr(phi.evalf(5))} vanishes only at the origin: {note}",
    )
