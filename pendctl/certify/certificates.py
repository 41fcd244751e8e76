"""Certificates for planar systems: trapping annulus (Poincare-Bendixson) and global
asymptotic stability (Barbashin-Krasovskii-LaSalle), with their result types.

:func:`certify_annulus` finds levels ``c_in < c_out`` of a function ``V`` such that the
annulus ``{c_in <= V <= c_out}`` is compact, positively invariant and free of equilibria,
and proves each step with the interval tools of :mod:`pendctl.certify`; it then contains a
periodic orbit (:class:`AnnulusCertificate`). :func:`certify_global_asymptotic_stability`
proves that the origin attracts every trajectory (:class:`StabilityCertificate`).

Examples
--------
>>> import sympy as sp
>>> x, y = sp.symbols("x y", real=True)
>>> r2 = x**2 + y**2
>>> cert = certify_annulus([y, -x + (4 - r2) * y], r2 / 2, [x, y])   # cycle: circle r = 2
>>> cert.periodic_orbit_certified, cert.globally_attracting, cert.c_in, cert.c_out
(True, True, 1.97, 2.03)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from .branch_bound import BoxTest, branch_and_bound
from .expressions import _check_free, _exact, _fmt_region, _parse_box, _states_tuple, lie_derivative
from .intervals import Enclosure
from .search import numeric_extremum
from .signs import exact_sign_class, factor_split
from .tails import tail_radius
from .verdicts import (
    check_negative_semidefinite,
    check_positive_definite,
    check_radially_unbounded,
)
from .zerosets import lasalle_line_check, only_common_zero_is_origin

__all__ = [
    "AnnulusCertificate",
    "StabilityCertificate",
    "certify_annulus",
    "certify_global_asymptotic_stability",
]


def _round_sig(x: float, sig: int, up: bool) -> sp.Rational:
    """x rounded up (or down) to ``sig`` significant decimal digits, as an exact rational."""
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
        """JSON-friendly form (floats, lists and strings)."""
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

        Returns
        -------
        control.ControlPlot
        """
        import control as ct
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
        legend = ax.legend(loc="best", fontsize=8)
        # certify sits beside pendctl.core, so python-control's ControlPlot is built here
        lines = np.empty((1, 1), dtype=object)
        lines[0, 0] = list(ax.get_lines())
        return ct.ControlPlot(lines, np.array([[ax]], dtype=object), ax.figure, legend)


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
    pb = _annulus_problem(f, V, states, margin)
    rng = np.random.default_rng(0)
    R_g = tail_radius(-pb.g_fac, pb.states)
    if box is None:
        if R_g is None:
            return _no_annulus(pb, "no tail bound for {V_dot > 0}; give a box")
        lo, hi = -R_g * np.ones(2), R_g * np.ones(2)
    else:
        lo, hi = _parse_box(box, pb.states)
    Vf = Enclosure(pb.V, pb.states).float_fn
    gf = Enclosure(pb.g_fac, pb.states).float_fn
    c_out_opt, _ = numeric_extremum(Vf, gf, (lo, hi), True, rng)
    c_in_opt, _ = numeric_extremum(Vf, lambda P: -gf(P), (lo, hi), False, rng)
    if c_out_opt is None or c_in_opt is None or not 0 < c_in_opt <= c_out_opt:
        return _no_annulus(pb, f"no annulus: inner level {c_in_opt}, outer level {c_out_opt}")
    encg = Enclosure(pb.g_fac, pb.states)
    outer = _outer_level(
        pb, encg, c_out_opt, R_g, (lo, hi), box is None, margin, significant_digits
    )
    if outer is None:
        return _no_annulus(pb, "no tail bound for {V <= c_out}; give a box")
    c_out, encV_out, out2, (lo, hi) = outer
    c_in, encV_in, out3 = _inner_level(pb, encg, c_in_opt, (lo, hi), margin, significant_digits)
    # 1. the outer sublevel set is inside the box and connected
    pb.steps.append(_outer_set_step(pb, encV_out, c_out, lo, hi))
    # 2. sign of g outside / inside
    pb.steps.append(
        (
            "V_dot <= 0 on {V >= c_out}",
            out2.proved,
            f"V_dot = ({sp.sstr(pb.e_fac)}) * g, g = {sp.sstr(pb.g_fac.evalf(5))}; g < 0 on "
            f"{{V >= {c_out}}} in the box ({out2.note})",
        )
    )
    pb.steps.append(
        (
            "V_dot >= 0 on {V <= c_in}",
            out3.proved,
            f"g > 0 on {{V <= {c_in}}} ({out3.note})",
        )
    )
    # 3. equilibria
    ok4, note4 = only_common_zero_is_origin(list(pb.f), pb.states, lo, hi)
    pb.steps.append(("equilibria", ok4, f"f = 0 in the box only at the origin: {note4}"))
    # x1 bounds on the annulus
    max_b, min_b = _x1_bounds(pb, encV_out, encV_in, c_in, (lo, hi), margin, rng)
    certified = all(ok for _, ok, _ in pb.steps)
    # 4. LaSalle ingredients and global attraction
    glob = _global_attraction(pb, R_g, hi, box) if certified else None
    return AnnulusCertificate(
        periodic_orbit_certified=certified,
        globally_attracting=glob,
        c_in=float(c_in),
        c_out=float(c_out),
        c_in_optimal=float(c_in_opt),
        c_out_optimal=float(c_out_opt),
        x1_max_bounds=max_b,
        x1_min_bounds=min_b,
        V=pb.V,
        f=pb.f,
        states=pb.states,
        vdot=pb.vdot,
        even_factor=pb.e_fac,
        sign_factor=pb.g_fac,
        origin_eigenvalues=pb.eig,
        box=(lo, hi),
        steps=pb.steps,
    )


@dataclass
class _AnnulusProblem:
    """What every step of :func:`certify_annulus` works on: the system, ``V_dot = e * g``
    (``even`` the even-power factors of ``e``), the origin's eigenvalues, the steps so far."""

    f: tuple
    V: sp.Expr
    states: tuple
    vdot: sp.Expr
    even: list
    e_fac: sp.Expr
    g_fac: sp.Expr
    eig: list
    steps: list


def _annulus_problem(f, V, states, margin) -> _AnnulusProblem:
    """Validated inputs, ``V_dot`` split into even factors and the rest, and step 0 (origin)."""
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
    vdot = lie_derivative(V, f, states)
    const, even, odd = factor_split(vdot, states)
    e_fac = sp.prod([b**p for b, p in even]) if even else sp.Integer(1)
    g_fac = sp.expand(const * sp.prod([b**p for b, p in odd]))
    eig, origin_step = _origin_step(f, states)
    return _AnnulusProblem(f, V, states, vdot, even, e_fac, g_fac, eig, [origin_step])


def _origin_step(f, states):
    """Step 0: f(0) = 0 and both eigenvalues of the linearisation in Re > 0."""
    zero = dict.fromkeys(states, sp.Integer(0))
    J0 = sp.Matrix(f).jacobian(states).xreplace(zero)
    eig = [complex(sp.N(ev)) for ev in J0.eigenvals(multiple=True)]
    unstable = all(z.real > 0 for z in eig)
    f0_zero = all(sp.simplify(fi.xreplace(zero)) == 0 for fi in f)
    step = (
        "origin",
        f0_zero and unstable,
        f"f(0) = 0, linearisation eigenvalues {', '.join(f'{z:.4g}' for z in eig)} "
        f"({'both with positive real part: repelling' if unstable else 'not repelling'})",
    )
    return eig, step


def _no_annulus(pb: _AnnulusProblem, reason: str) -> AnnulusCertificate:
    """The certificate when no pair of levels can be found or proved."""
    pb.steps.append(("levels", False, reason))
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
        pb.V,
        pb.f,
        pb.states,
        pb.vdot,
        pb.e_fac,
        pb.g_fac,
        pb.eig,
        (None, None),
        pb.steps,
    )


def _outer_level(pb, encg, c_out_opt, R_g, box, from_tails, margin, significant_digits):
    """Outer level c_out >= c* with g < 0 proved on {V >= c_out}: (c_out, enclosure of
    V - c_out, outcome, box), or None without a tail bound for {V <= c_out}.

    Levels are rounded outward by the margin; if a numerical optimum was inaccurate the proof
    fails, and the margin is widened (3x, then 10x) before giving up. Without a given box
    (``from_tails``) the box grows to contain {V <= c_out}.
    """
    lo, hi = box
    for widen in (1, 3, 10):
        m = min(margin * widen, 0.5)
        c_out = _round_sig(c_out_opt * (1 + m), significant_digits, up=True)
        if from_tails:
            R_V = tail_radius(pb.V - c_out, pb.states)
            if R_V is None:
                return None
            R = max(R_g, R_V)
            lo, hi = -R * np.ones(2), R * np.ones(2)
        encV_out = Enclosure(sp.expand(pb.V - c_out), pb.states)
        out2 = branch_and_bound(BoxTest(region=[(encV_out, ">=")], goal=(encg, "<")), lo, hi)
        if out2.proved:
            break
    return c_out, encV_out, out2, (lo, hi)


def _inner_level(pb, encg, c_in_opt, box, margin, significant_digits):
    """Inner level c_in <= the optimal one with g > 0 proved on {V <= c_in} (margin widened
    as for the outer level): (c_in, enclosure of V - c_in, outcome)."""
    lo, hi = box
    for widen in (1, 3, 10):
        c_in = _round_sig(c_in_opt * (1 - min(margin * widen, 0.5)), significant_digits, up=False)
        encV_in = Enclosure(sp.expand(pb.V - c_in), pb.states)
        out3 = branch_and_bound(BoxTest(region=[(encV_in, "<=")], goal=(encg, ">")), lo, hi)
        if out3.proved:
            break
    return c_in, encV_in, out3


def _outer_set_step(pb, encV_out, c_out, lo, hi):
    """Step 1: V > c_out on the box boundary and grad V = 0 only at 0 (connected sublevel)."""
    ok1 = True
    for i in range(2):
        for side in (lo[i], hi[i]):
            a, b = lo.copy(), hi.copy()
            a[i] = b[i] = side
            ok1 &= branch_and_bound(BoxTest(goal=(encV_out, ">")), a, b).proved
    gradV = [sp.diff(pb.V, s) for s in pb.states]
    okc, notec = only_common_zero_is_origin(gradV, pb.states, lo, hi)
    return (
        "outer set bounded and connected",
        ok1 and okc,
        f"V > {c_out} on the boundary of the {_fmt_region([], (lo, hi), 2)}; grad V = 0 "
        f"only at the origin ({notec}), so every component of {{V <= c_out}} would hold a "
        "critical point: the set is connected",
    )


def _x1_bounds(pb, encV_out, encV_in, c_in, box, margin, rng):
    """Step 3a: bounds on max x1 and min x1 of a periodic orbit in the annulus (appended to
    the steps); returns (x1_max_bounds, x1_min_bounds)."""
    x1 = pb.states[0]
    x1_bounds = {
        sgn: _x1_extent(pb, encV_out, encV_in, c_in, box, margin, rng, sgn) for sgn in (1, -1)
    }
    max_b = (x1_bounds[1][0], x1_bounds[1][1])
    min_b = (-x1_bounds[-1][1], -x1_bounds[-1][0])
    okx = x1_bounds[1][2] and x1_bounds[-1][2]
    pb.steps.append(
        (
            "x1 bounds",
            okx,
            f"{{V <= c_out}} lies in {min_b[0]:.4g} < {x1} < {max_b[1]:.4g}; the segments from 0 "
            f"to witnesses at {x1} = {max_b[0]:.4g} and {min_b[1]:.4g} lie in {{V < c_in}}, which "
            "any periodic orbit in the annulus surrounds",
        )
    )
    return max_b, min_b


def _x1_extent(pb, encV_out, encV_in, c_in, box, margin, rng, sgn):
    """(witness, bound, proved) for ``sgn * x1``: {V <= c_out} lies in ``sgn * x1 < bound``
    and the segment from 0 to a witness point at ``sgn * x1 = witness`` lies in {V < c_in}."""
    lo, hi = box
    states = pb.states
    val_out, _ = numeric_extremum(
        lambda P, s=sgn: s * P[:, 0], lambda P: -encV_out.float_fn(P), (lo, hi), True, rng
    )
    hi_b = _round_sig(val_out * (1 + margin), 4, up=True)
    region = [(Enclosure(sp.expand(sgn * states[0] - hi_b), states), ">=")]
    okb = branch_and_bound(BoxTest(region=region, goal=(encV_out, ">")), lo, hi).proved
    val_in, arg_in = numeric_extremum(
        lambda P, s=sgn: s * P[:, 0], lambda P: -encV_in.float_fn(P), (lo, hi), True, rng
    )
    witness = [_round_sig(v * (1 - margin), 4, up=v < 0) for v in arg_in]
    s_par = sp.Dummy("s", real=True)
    seg = sp.expand(
        pb.V.xreplace({st: s_par * w for st, w in zip(states, witness, strict=True)}) - c_in
    )
    okw = branch_and_bound(BoxTest(goal=(Enclosure(seg, (s_par,)), "<")), [0.0], [1.0]).proved
    return float(sgn * witness[0]), float(hi_b), okb and okw


def _global_attraction(pb, R_g, hi, box):
    """Step 4 and the global steps (appended): True if every trajectory but the origin tends
    to a periodic orbit in the annulus, else None."""
    notes = []
    ok_l = True
    for base, _ in pb.even:
        okb, note = lasalle_line_check(base, pb.f, pb.states, float(hi[0]))
        notes.append(note)
        ok_l = ok_l and bool(okb)
    pb.steps.append(
        (
            "LaSalle: {V_dot = 0} holds no orbit but the origin",
            ok_l,
            "; ".join(notes) if notes else "V_dot has no even factor",
        )
    )
    ru = check_radially_unbounded(pb.V, pb.states)
    tails_ok = R_g is not None and R_g <= float(hi[0]) and box is None
    pb.steps.append(
        (
            "global",
            bool(ru.holds) and tails_ok,
            f"V radially unbounded: {ru.holds} ({ru.certificate}); g < 0 and V > c_out outside "
            f"the box: {tails_ok}",
        )
    )
    return True if (ok_l and ru.holds and tails_ok) else None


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
        """The argument, step by step."""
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
    const, even, odd = factor_split(vdot, states)
    g = sp.expand(const * sp.prod([b**p for b, p in odd]))
    cls, _ = exact_sign_class(g, states)
    g_strict = cls is not None and cls.sign < 0 and cls.strict == "everywhere"
    steps.append(("remaining factor < 0 everywhere", g_strict, sp.sstr(g.evalf(5))))
    ok_l = g_strict
    for base, _ in even:
        okb, note = lasalle_line_check(base, f, states, 1.0)
        steps.append(("LaSalle line", okb, note))
        ok_l = ok_l and bool(okb)
    holds = True if (pd.holds and ru.holds and nsd.holds and ok_l) else None
    if nsd.holds is False:
        holds = False
    return StabilityCertificate(holds, bool(holds), steps)
