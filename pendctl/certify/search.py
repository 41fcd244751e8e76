"""Numerical searches whose results are then verified: counterexamples and extrema.

Nothing here proves anything by itself. :func:`search_counterexample` samples (grids, shells,
directions at infinity where the leading form violates the claim), polishes with Nelder-Mead,
and returns only a short rational point at which the violation is verified by exact rational
arithmetic (or a high-precision interval for transcendental values). :func:`numeric_extremum`
finds the optimal levels that the certificates then round outward and prove.

Examples
--------
>>> import sympy as sp
>>> x, y = sp.symbols("x y", real=True)
>>> pt, val = search_counterexample(x**2 - 3*x*y + y**2, (x, y), ">=", [], None)
>>> val < 0 and (pt[0]**2 - 3*pt[0]*pt[1] + pt[1]**2) == val
True
"""

from __future__ import annotations

import warnings

import numpy as np
import sympy as sp

from .intervals import point_sign

__all__ = ["search_counterexample", "numeric_extremum"]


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
    """Points on spheres of the given radii (fixed directions in 1-D and 2-D, random above)."""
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
        sg = point_sign(e.xreplace(subs))
        if sg is None or not {"<=": sg <= 0, "<": sg < 0, ">=": sg >= 0, ">": sg > 0}[s]:
            return None
    val = expr.xreplace(subs)  # a Rational for polynomials; else a closed-form number
    sg = point_sign(val)
    if sg is None:
        return None
    fails = {"<=": sg > 0, "<": sg >= 0, ">=": sg < 0, ">": sg <= 0}[sense]
    return val if fails else None


def search_counterexample(
    expr, states, sense, region, box, *, exclude_origin=False, seed=0, extra_points=None
):
    """Sampling + local optimisation for a violation, then exact rational verification.

    Parameters
    ----------
    expr : sympy.Expr
        Exact expression in ``states``.
    states : tuple of sympy.Symbol
    sense : {"<=", "<", ">=", ">"}
        The claim ``expr sense 0`` that a counterexample refutes.
    region : list of (sympy.Expr, str)
        Constraints ``e s 0`` the point must satisfy (exactly).
    box : (ndarray, ndarray) or None
        Bounds the point must lie in; None samples logarithmic shells over all of R^n.
    exclude_origin : bool
        Skip the origin (for definiteness claims).
    seed : int
        Seed of the sampler.
    extra_points : array (k, n), optional
        Points tried first (e.g. undecided boxes of a branch and bound).

    Returns
    -------
    (tuple of sympy.Rational, sympy.Expr) or None
        An exact point at which the claim fails and the exact value there, or None.
    """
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
        far = _far_directions(expr, states, sgn, rng)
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
        tried += _polished_violations(score, margin, pts, np.argsort(-key)[:6], strict)
    for x in tried:
        for pt in _rational_candidates(np.asarray(x)):
            val = _exact_point_check(expr, states, sense, region, pt, exclude_origin)
            if val is not None and (box is None or _point_in_box(pt, box)):
                return pt, val
    return None


def _far_directions(expr, states, sgn, rng):
    """Unit directions along which the leading form violates the claim (``sgn * lead > 0``):
    there the polynomial does too, far enough out."""
    n = len(states)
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
    return dirs[lv > 0]


def _polished_violations(score, margin, pts, starts, strict):
    """Nelder-Mead from the given sample points on the violation score penalised by the
    region margin; the end points that are feasible violations."""
    from scipy.optimize import minimize

    found = []
    scale = np.maximum(np.std(pts, axis=0), 1e-6)
    for i in starts:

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
            found.append(z[0])
    return found


def _point_in_box(pt, box):
    """Is the exact point inside the float box?"""
    return all(float(a) <= float(v) <= float(b) for v, a, b in zip(pt, box[0], box[1], strict=True))


def numeric_extremum(obj, cons_fn, box, maximise, rng):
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
