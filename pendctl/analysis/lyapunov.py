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
The generic verified computation lives in :mod:`pendctl.certify` and is re-exported here:

- :func:`lie_derivative`: ``V_dot = grad V . f`` exactly (sympy).
- :func:`check_sign`, :func:`check_negative_semidefinite`, :func:`check_positive_definite`,
  :func:`check_negative_definite`, :func:`check_radially_unbounded`: decide a sign claim and
  return a :class:`SignVerdict` (``holds`` is True, False or None = undecided); how verdicts
  are reached is described in :mod:`pendctl.certify.verdicts`.
- :func:`certify_annulus`: trapping annulus and Poincare-Bendixson certificate for a planar
  system with a repelling origin (:class:`AnnulusCertificate`).
- :func:`certify_global_asymptotic_stability`: Barbashin-Krasovskii-LaSalle certificate.

This module holds the parachute application: :func:`rotational_lyapunov_model` (exact
rotational model and its energy functions), the check of the paper's claim and the
certificate for the parachute, :func:`lyapunov_analysis` (:class:`LyapunovAnalysis`).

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

from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..certify import (
    AnnulusCertificate,
    SignVerdict,
    StabilityCertificate,
    certify_annulus,
    certify_global_asymptotic_stability,
    check_negative_definite,
    check_negative_semidefinite,
    check_positive_definite,
    check_radially_unbounded,
    check_sign,
    factor_split,
    lie_derivative,
)
from ..core.plotting import control_plot, panel_axes
from ..params import Parameters, parameter_set_argument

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


@parameter_set_argument()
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
    const, even, odd = factor_split(expr, states)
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
        """The ``lyapunov`` block of the analyze JSON (docs/cli.md keys first), floats and lists."""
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
        (ax,) = panel_axes(ax, figsize=(6, 5)).flat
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
        return control_plot(ax)


@parameter_set_argument()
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
