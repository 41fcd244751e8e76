"""The paper's errata: printed against derived, each claim checked with sympy.

:data:`_ERRATA` is the table. Each record says where in the paper, the printed form
(typed from the paper), the derived form, what differs, the status and the consequence.
Text fields are templates: ``@{name}`` or ``@{name:spec}`` is filled from the values its
``check`` returns (a sympy object becomes LaTeX, ``:unordered`` keeping its term order;
anything else is formatted with ``spec``). A check computes what the row states and whether
the claim holds (``verified``); numbers are for the ``cdt311`` preset. One function,
:func:`_build_row`, turns a record into an :class:`ErratumRow`.

Examples
--------
>>> rows = errata_table()
>>> [r.id for r in rows[:3]], rows[2].location
(['E1', 'E2', 'E3'], 'Eq. 2')
>>> render_errata_markdown().splitlines()[0]
'# Errata of the paper'
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import sympy as sp

from ..params import G_FTPS2, Parameters, preset
from .closure import CA_eq5, CN_eq6, aerodynamic_loads, canopy_air_velocity
from .equations import _degree_part, eq11, eq14, eq19_coefficients, eq19_coefficients_numeric
from .kane import _mass_centre_subs, kane_model
from .latex import _display_forms, _latex, _ordered_sum, _prod, eq14_latex
from .stability import _eq19_theta_ddot, describing_function, lyapunov_rate
from .symbols import _CN_FUNC, SYM

__all__ = ["ErratumRow", "errata_table", "render_errata_markdown"]


@dataclass(frozen=True)
class ErratumRow:
    """One row of the errata table.

    Attributes
    ----------
    id, location : str
        Identifier (E1, E2, ...) and where in the paper.
    printed : str
        The paper's expression or statement (Markdown with inline LaTeX), typed from it.
    derived : str
        What :mod:`pendctl.derivation` computes for the same quantity.
    difference : str
        Printed minus derived (a sympy difference; n = 2 where the paper writes 2).
    status : str
        ``agrees``, ``erratum``, ``inconsistent``, ``notation``, ``definition`` or ``note``.
    note : str
        What follows from it and what pendctl does.
    verified : bool
        Whether the sympy check of the row's claim holds.
    printed_expr, derived_expr, difference_expr : sympy objects or None
        The expressions behind the strings (not compared, not shown in repr).
    """

    id: str
    location: str
    printed: str
    derived: str
    difference: str
    status: str
    note: str
    verified: bool
    printed_expr: object = field(default=None, compare=False, repr=False)
    derived_expr: object = field(default=None, compare=False, repr=False)
    difference_expr: object = field(default=None, compare=False, repr=False)

    def __repr__(self) -> str:
        return (
            f"ErratumRow({self.id}, {self.location!r}, status={self.status!r}, "
            f"verified={self.verified})"
        )


# ------------------------------------------------------------- the paper as printed
def _printed_eq1_eq2():
    """Eq. 1 and Eq. 2 as printed, solved for (u_dot, w_dot, theta_ddot)."""
    S = SYM
    m = S.m_C + S.m_L
    sin, cos = sp.sin(S.theta), sp.cos(S.theta)
    return (
        -(S.A_x * sin + S.A_z * cos) / m,
        (S.W_C + S.W_L - S.A_x * cos + S.A_z * sin) / m,
        -((S.m_C * S.g - S.W_C) * sin - S.A_z) / (S.m_C * S.L),
    )


def _printed_eq11_lhs():
    """Eq. 11 as printed (lower-case w_C kept)."""
    S = SYM
    mL = S.m_C * S.L
    return (
        S.theta_ddot
        + 2 * S.q * S.S_ref * S.CN_alphadot / mL * S.theta_dot
        + (S.m_C * S.g - S.w_C_printed) / mL * sp.sin(S.theta)
        + 2 * S.q * S.S_ref / mL * _CN_FUNC(S.alpha)
    )


def _printed_eq14():
    """Eq. 14 as printed: (damping, stiffness, nonlinear part), lower-case w_C kept."""
    S = SYM
    mL = S.m_C * S.L
    damping = 2 * S.q * S.S_ref / mL * (S.CN_alphadot - S.CN_alpha * S.R_C / (2 * S.V))
    stiffness = (S.m_C * S.g - S.w_C_printed) / mL + S.q * S.S_ref / mL * S.CN_alpha
    nonlinear = (
        -(S.m_C * S.g - S.w_C_printed) / (6 * mL) * S.theta**3
        + S.q
        * S.S_ref
        * (S.CN_alpha)
        / (mL * S.alpha_o**2)
        * (S.theta + S.R_C * S.theta_dot / S.V) ** 3
    )
    return damping, stiffness, nonlinear


# ------------------------------------------------------------------------ the checks
# Each check takes the parameters and returns the values its record's templates name,
# ``verified`` and, where there are any, the expressions behind the row.
def _check_R_L(p: Parameters) -> dict:
    S = SYM
    cm = _mass_centre_subs()
    values = {S.m_C: p.m_C_slug, S.L: p.L_ft, S.W_L: p.W_L_lbf, S.g: G_FTPS2}
    RL_cm = cm[S.Rbar_L]
    RL_cm_num = float(RL_cm.subs(values))
    printed = sp.Float(114)
    diff_num = float(printed) - RL_cm_num
    # Use Table 1's arms in the inertia: the point B* is then not the mass centre and
    # Kane's mass matrix couples theta_ddot to the CM accelerations.
    M = kane_model().mass_matrix
    table_arms = {S.Rbar_L: p.R_L_ft, S.Rbar_C: p.L_ft - p.R_L_ft, S.m_L: p.m_L_slug}
    coupling = float((M[0, 2] / sp.cos(S.theta)).subs(table_arms).subs(values))
    return {
        "RL_mass": RL_cm.subs(S.W_L / S.g, S.m_L),
        "RL_num": RL_cm_num,
        "RC_num": float(cm[S.Rbar_C].subs(values)),
        "R_C": p.L_ft - p.R_L_ft,
        "diff_num": diff_num,
        "coupling": coupling,
        "verified": abs(diff_num) > 1.0 and abs(coupling) > 1.0 and p.R_L_ft == 114.0,
        "printed_expr": printed,
        "derived_expr": RL_cm,
        "difference_expr": sp.Float(diff_num),
    }


def _check_eq1(p: Parameters) -> dict:
    printed = _printed_eq1_eq2()[:2]
    derived = tuple(kane_model().accelerations[:2])
    to_mass = {SYM.W_L: SYM.m_L * SYM.g}
    diffs = [sp.simplify((pr - de).subs(to_mass)) for pr, de in zip(printed, derived, strict=True)]
    shown = [sp.factor(sp.simplify(d.subs(to_mass))) for d in derived]
    return {
        "u_dot": shown[0],
        "w_dot": shown[1],
        "diff": sp.Matrix(diffs).T,
        "verified": all(d == 0 for d in diffs),
        "printed_expr": printed,
        "derived_expr": derived,
        "difference_expr": diffs,
    }


def _check_eq2(p: Parameters) -> dict:
    printed = _printed_eq1_eq2()[2]
    derived = kane_model().accelerations[2]
    diff = sp.simplify(printed - derived)
    # Without the mass-centre condition theta_ddot couples to u_dot, w_dot.
    M = kane_model().mass_matrix
    return {
        "theta_ddot": derived,
        "diff": diff,
        "coupling": sp.factor(M[0, 2]),
        "verified": diff == 0 and sp.simplify(M[0, 2]) != 0,
        "printed_expr": printed,
        "derived_expr": derived,
        "difference_expr": diff,
    }


def _check_weight_vs_mass(p: Parameters) -> dict:
    S = SYM
    theta_ddot = kane_model().accelerations[2]
    k = eq14(False).gravity_stiffness
    heavy = sp.simplify(theta_ddot.subs(S.W_C, S.m_C * S.g))
    k_num = float(k.subs({S.m_C: p.m_C_slug, S.g: G_FTPS2, S.W_C: p.W_C_lbf, S.L: p.L_ft}))
    return {
        "k_form": _display_forms(False)["k"],
        "heavy": heavy,
        "k_num": k_num,
        "verified": sp.diff(heavy, S.g) == 0 and sp.diff(heavy, S.theta) == 0,
        "derived_expr": k,
    }


def _check_eq5_eq6(p: Parameters) -> dict:
    S = SYM
    a = S.alpha
    CN, CA = CN_eq6(a), CA_eq5(a)
    slope0 = sp.diff(CN, a).subs(a, 0)
    slope_o = sp.simplify(sp.diff(CN, a).subs(a, S.alpha_o))
    CA0_at_o = sp.simplify(CA.subs(a, S.alpha_o))
    CA_slope_o = sp.simplify(sp.diff(CA, a).subs(a, S.alpha_o))
    verified = (
        sp.simplify(slope0 + S.CN_alpha / 2) == 0
        and S.alpha_o not in slope0.free_symbols
        and sp.simplify(slope_o - S.CN_alpha) == 0
        and sp.simplify(CA0_at_o - S.CA0) == 0
        and sp.simplify(CA_slope_o - S.CA_alpha) == 0
    )
    return {
        "CA_o": CA0_at_o,
        "CA_slope_o": CA_slope_o,
        "CN_slope_o": slope_o,
        "CN_slope_0": slope0,
        "CN_min": sp.simplify(CN.subs(a, S.alpha_o / sp.sqrt(3))),
        "verified": verified,
    }


def _check_eq9(p: Parameters) -> dict:
    e = eq14(False)
    s_lap = sp.Symbol("s_L")
    Theta = sp.Symbol("Theta")
    lin = e.linear.subs(
        {SYM.theta_ddot: s_lap**2 * Theta, SYM.theta_dot: s_lap * Theta, SYM.theta: Theta},
        simultaneous=True,
    )
    G = sp.simplify(Theta / lin)
    G_std = 1 / (s_lap**2 + e.damping * s_lap + e.stiffness)
    jw = sp.I * SYM.omega
    return {
        "G_jw": _latex(1 / (jw**2 + SYM.b * jw + SYM.k1), imaginary_unit="j"),
        "verified": sp.simplify(G - G_std) == 0,
        "derived_expr": G_std,
    }


def _check_eq11_sign(p: Parameters) -> dict:
    S = SYM
    printed = _printed_eq11_lhs().subs(S.w_C_printed, S.W_C)
    pinned = eq11(False).subs(S.n, 2)
    printed_sign = eq11(True).subs(S.n, 2)
    diff = sp.simplify(printed - pinned)
    b_pin = eq19_coefficients_numeric(p, False)["b"]
    b_pr = eq19_coefficients_numeric(p, True)["b"]
    return {
        "term": _prod(_display_forms(False)["unsteady"], S.theta_dot),
        "diff": diff,
        "b_pin": b_pin,
        "b_pr": b_pr,
        "verified": sp.simplify(printed - printed_sign) == 0 and diff != 0 and b_pin < 0 < b_pr,
        "printed_expr": sp.expand(printed).coeff(S.theta_dot) * S.theta_dot,
        "derived_expr": sp.expand(pinned).coeff(S.theta_dot) * S.theta_dot,
        "difference_expr": diff,
    }


def _check_CNadot_rate(p: Parameters) -> dict:
    S = SYM
    loads = aerodynamic_loads()
    # The unsteady term multiplies theta_dot; Eq. 13 makes alpha_dot differ from it.
    alpha13 = S.theta + S.R_C * S.theta_dot / S.V
    alpha_dot = sp.diff(alpha13, S.theta) * S.theta_dot + sp.diff(alpha13, S.theta_dot) * (
        S.theta_ddot
    )
    unsteady = sp.diff(loads["A_z"], S.CN_alphadot)
    verified = (
        sp.simplify(unsteady - S.n * loads["q"] * S.S_ref * S.s * S.theta_dot) == 0
        and sp.simplify(alpha_dot - S.theta_dot) != 0
    )
    return {"alpha_dot": alpha_dot, "verified": verified}


def _check_w_C(p: Parameters) -> dict:
    S = SYM
    diff = sp.factor(sp.expand(_printed_eq11_lhs() - eq11(True).subs(S.n, 2)))
    verified = diff != 0 and sp.simplify(diff.subs(S.w_C_printed, S.W_C)) == 0
    return {"diff": diff, "verified": verified, "difference_expr": diff}


def _check_eq13(p: Parameters) -> dict:
    S = SYM
    vx, vz = canopy_air_velocity()
    still = {S.u: 0, S.w: S.V, S.W_x: 0, S.W_z: 0}
    vx, vz = vx.subs(still), vz.subs(still)
    # For vz > 0, atan2(vx, vz) = atan(vx/vz).
    alpha_exact = S.theta - sp.atan(vx / vz)
    first_order = sp.simplify(_degree_part(alpha_exact, (S.theta_dot,), 1)) + S.theta
    printed = S.theta + S.R_C * S.theta_dot / S.V
    diff = sp.simplify(printed - first_order)
    verified = sp.simplify(diff - S.R_C * S.theta_dot * (1 - sp.cos(S.theta)) / S.V) == 0
    return {
        "alpha_exact": alpha_exact,
        "first_order": first_order,
        "diff": diff,
        "tau": p.R_C_ft / p.V_ss_fps,
        "verified": verified,
        "derived_expr": alpha_exact,
        "difference_expr": diff,
    }


def _check_eq14_stiffness(p: Parameters) -> dict:
    S = SYM
    printed = _printed_eq14()[1].subs(S.w_C_printed, S.W_C)
    derived = eq14(None).stiffness
    diff = sp.factor(printed - derived.subs(S.n, 2))
    co = eq19_coefficients_numeric(p, False)
    k1_printed = co["k"] + co["c"] * p.CN_alpha / 2
    return {
        "k1_form": _display_forms(None)["k1"],
        "diff": diff,
        "k1": co["k1"],
        "omega": math.sqrt(co["k1"]),
        "k1_printed": k1_printed,
        "omega_printed": math.sqrt(k1_printed),
        "verified": sp.simplify(diff - 2 * S.q * S.S_ref * S.CN_alpha / (S.m_C * S.L)) == 0,
        "printed_expr": printed,
        "derived_expr": derived,
        "difference_expr": diff,
    }


def _check_eq14_damping(p: Parameters) -> dict:
    S = SYM
    printed = _printed_eq14()[0]
    pinned = eq14(False).damping.subs(S.n, 2)
    printed_sign = eq14(True).damping.subs(S.n, 2)
    diff = sp.factor(printed - pinned)
    diff_printed_sign = sp.simplify(printed - printed_sign)
    c = 2 * S.q * S.S_ref / (S.m_C * S.L)
    # Split each damping into its C_Nadot part and its C_N_alpha R_C/(2V) part.
    unsteady_agrees = (
        sp.simplify(sp.diff(printed, S.CN_alphadot) - sp.diff(printed_sign, S.CN_alphadot)) == 0
        and sp.simplify(sp.diff(printed, S.CN_alphadot) + sp.diff(pinned, S.CN_alphadot)) == 0
    )
    induced_agrees = all(
        sp.simplify(sp.diff(printed, S.CN_alpha) - sp.diff(d, S.CN_alpha)) == 0
        for d in (pinned, printed_sign)
    )
    verified = (
        diff_printed_sign == 0
        and sp.simplify(diff - 2 * c * S.CN_alphadot) == 0
        and unsteady_agrees
        and induced_agrees
    )
    # The display forms are checked against eq14(...).damping where they are built.
    return {
        "pinned_form": _display_forms(False)["b"],
        "printed_sign_form": _display_forms(True)["b"],
        "diff": diff,
        "verified": verified,
        "printed_expr": printed,
        "derived_expr": pinned,
        "difference_expr": diff,
    }


def _check_eq14_nonlinear(p: Parameters) -> dict:
    S = SYM
    printed = _printed_eq14()[2].subs(S.w_C_printed, S.W_C)
    derived = eq14(None).nonlinear_cubic
    diff = sp.simplify(sp.expand(printed - derived.subs(S.n, 2)))
    full = eq14(None).nonlinear
    verified = (
        diff == 0 and sp.simplify(_degree_part(full, (S.theta, S.theta_dot), 3) - derived) == 0
    )
    return {
        "nonlinear": eq14_latex(None)["nonlinear"],
        "diff": diff,
        "verified": verified,
        "printed_expr": printed,
        "derived_expr": full,
        "difference_expr": diff,
    }


def _check_three_chutes(p: Parameters) -> dict:
    S = SYM
    co = eq19_coefficients(None)
    scale = {
        S.n: sp.Rational(3, 2) * S.n,
        S.m_C: sp.Rational(3, 2) * S.m_C,
        S.W_C: sp.Rational(3, 2) * S.W_C,
    }
    c_ratio = sp.simplify(co["c"].subs(scale, simultaneous=True) / co["c"])
    k_ratio = sp.simplify(co["k"].subs(scale, simultaneous=True) / co["k"])
    n2 = eq19_coefficients_numeric(preset("cdt311"))
    n3 = eq19_coefficients_numeric(preset("three_chute"))
    q_ratio = n3["q_ss"] / n2["q_ss"]
    return {
        "c_form": _display_forms(None)["c"],
        "k_form": _display_forms(None)["k"],
        "q_ratio": q_ratio,
        "tau_ratio": n3["tau"] / n2["tau"],
        "b3": n3["b"],
        "k1_3": n3["k1"],
        "b2": n2["b"],
        "k1_2": n2["k1"],
        "verified": c_ratio == 1 and k_ratio == 1 and abs(n3["c"] / n2["c"] - q_ratio) < 1e-12,
    }


def _check_eq18(p: Parameters) -> dict:
    a1, b1, wt = sp.symbols("a_1 b_1 omega_t", real=True)
    printed = sp.atan(a1 / b1)
    derived = sp.atan2(a1, b1)
    # The fundamental a1 cos + b1 sin equals |N| A sin(omega t + phi) for phi = atan2(a1, b1).
    amplitude = sp.sqrt(a1**2 + b1**2)
    identity = sp.simplify(
        sp.expand_trig(amplitude * sp.sin(wt + derived)) - a1 * sp.cos(wt) - b1 * sp.sin(wt)
    )
    diff_at = sp.simplify((printed - derived).subs({a1: 1, b1: -1}))
    # The in-phase coefficient b1 = A Re N of Eq. 14's nonlinearity for Table 2.
    co = eq19_coefficients_numeric(preset("cdt311"))
    re_N = sp.lambdify(
        (SYM.A, SYM.omega),
        sp.re(describing_function()).subs({SYM.k: co["k"], SYM.K3: co["K3"], SYM.tau: co["tau"]}),
        "scipy",
    )
    amp, freq = np.meshgrid(np.linspace(0.02, 1.5, 40), np.linspace(0.02, 2.0, 40))
    b1_positive = bool(np.all(re_N(amp, freq) > 0))
    return {
        "phi": derived,
        "diff_at": diff_at,
        "verified": identity == 0 and diff_at == -sp.pi and b1_positive,
        "printed_expr": printed,
        "derived_expr": derived,
        "difference_expr": diff_at,
    }


def _check_eq19(p: Parameters) -> dict:
    S = SYM
    co = eq19_coefficients(None)
    th, thd = S.theta, S.theta_dot
    eq19_cubic = (
        co["k2"] * th**3
        + co["k2"] * co["a1"] * th**2 * thd
        + co["k2"] * co["a2"] * th * thd**2
        + co["k2"] * co["a3"] * thd**3
    )
    diff = sp.simplify(sp.expand(eq19_cubic - eq14(None).nonlinear_cubic))
    k2_def = sp.simplify(co["k2"] - (co["K3"] - co["k"] / 6))
    a_defs = [
        sp.simplify(co["k2"] * co["a1"] - 3 * co["tau"] * co["K3"]),
        sp.simplify(co["k2"] * co["a2"] - 3 * co["tau"] ** 2 * co["K3"]),
        sp.simplify(co["k2"] * co["a3"] - co["tau"] ** 3 * co["K3"]),
    ]
    num = eq19_coefficients_numeric(p)
    printed = S.k2 * (th**3 + S.a1 * th**2 * thd + S.a2 * thd**2 * th + S.a3 * thd**3)
    return {
        "diff": diff,
        **{key: num[key] for key in ("k2", "a1", "a2", "a3")},
        "verified": diff == 0 and k2_def == 0 and all(a == 0 for a in a_defs),
        "printed_expr": printed,
        "derived_expr": eq19_cubic,
        "difference_expr": diff,
    }


def _check_lyapunov(p: Parameters) -> dict:
    S = SYM
    th, thd = S.theta, S.theta_dot
    printed = -S.b * thd**2 - S.k2 * S.a1 * th**2 * thd**2 - S.k2 * S.a3 * thd**4
    frozen = lyapunov_rate("frozen")
    state = lyapunov_rate("state")
    no_k3 = lyapunov_rate("no_k3")
    theta_ddot = S.theta_ddot
    compact = printed + S.k2 * S.a2 * th**2 * thd * theta_ddot
    diff = sp.expand(printed - compact)
    shown = _ordered_sum(
        _prod(-1, S.b, thd**2),
        _prod(-1, S.k2, S.a1, th**2, thd**2),
        _prod(-1, S.k2, S.a3, thd**4),
        _prod(S.k2, S.a2, th**2, thd, theta_ddot),
    )
    checks = [
        sp.expand(frozen - printed) == 0,
        sp.expand(compact.subs(theta_ddot, _eq19_theta_ddot()) - state) == 0,
        sp.expand(no_k3 - printed + S.k2 * S.a2 * th * thd**3) == 0,
    ]
    # A point near the origin where the paper's V grows, with the printed sign (b > 0):
    # along theta_dot = -delta, V_dot ~ -b delta^2 + k1 k2 a2 theta^3 delta.
    num = eq19_coefficients_numeric(p, eq11_sign=True)
    vals = {
        S.b: num["b"],
        S.k1: num["k1"],
        S.k2: num["k2"],
        S.a1: num["a1"],
        S.a2: num["a2"],
        S.a3: num["a3"],
    }
    theta0 = 0.05
    delta = 0.5 * num["k1"] * num["k2"] * num["a2"] * theta0**3 / num["b"]
    V_dot_at = float(state.subs(vals).subs({th: theta0, thd: -delta}))
    checks.append(V_dot_at > 0)
    return {
        "shown": shown,
        "diff": diff,
        "V_dot_at": V_dot_at,
        "theta0": theta0,
        "theta_dot0": -delta,
        "verified": all(checks),
        "printed_expr": printed,
        "derived_expr": state,
        "difference_expr": diff,
    }


def _check_b_sign(p: Parameters) -> dict:
    S = SYM
    b_pin = eq19_coefficients_numeric(p, False)["b"]
    b_pr = eq19_coefficients_numeric(p, True)["b"]
    V25_on_axis = (-S.b * S.theta_dot**2 - S.k2 * S.a3 * S.theta_dot**4).subs(
        {S.theta_dot: sp.Rational(1, 100)}
    )
    num = eq19_coefficients_numeric(p, False)
    value = float(V25_on_axis.subs({S.b: num["b"], S.k2: num["k2"], S.a3: num["a3"]}))
    return {
        "b_form": _display_forms(False)["b"],
        "b_pin": b_pin,
        "b_pr": b_pr,
        "V_dot": value,
        "verified": b_pin < 0 < b_pr and value > 0,
        "derived_expr": eq19_coefficients(False)["b"],
    }


# ------------------------------------------------------------------------- the table
class _Erratum(NamedTuple):
    """One record of :data:`_ERRATA` (text fields are ``@{name}`` templates)."""

    id: str
    location: str
    status: str
    printed: str
    derived: str
    difference: str
    note: str
    check: Callable[[Parameters], dict]


_MODELLING_NOTE = "(modelling note)"

#: The errata in the order of the paper. Printed LaTeX is the paper's own.
_ERRATA = (
    _Erratum(
        id="E1",
        location="Table 1, R_L",
        status="inconsistent",
        printed=r"$R_L = 114\ \mathrm{ft}$",
        derived=r"$R_L = @{RL_mass} = @{RL_num:.2f}\ \mathrm{ft}$",
        difference=r"$@{diff_num:.2f}\ \mathrm{ft}$",
        note="Table 1's R_L does not follow from its masses (m_L = W_L/g). Kept as printed: "
        "R_C = L - R_L = @{R_C:.0f} ft is the canopy lever arm in v_C and Eq. 13; the inertia "
        "uses the mass centre (R̄_C = @{RC_num:.2f} ft), which Eq. 2 no longer contains. "
        "With Table 1's arms in the inertia the first moment m_L R_L - m_C R_C = "
        "@{coupling:.0f} slug ft would couple Eq. 1 and Eq. 2.",
        check=_check_R_L,
    ),
    _Erratum(
        id="E2",
        location="Eq. 1",
        status="agrees",
        printed=r"${}^{N}\mathbf{a}^{B^{\star}}=\frac{1}{m_{C}+m_{L}}\left\{-\left[A_{x} "
        r"\sin \theta+A_{z} \cos \theta\right] \hat{\mathbf{n}}_{1}+\left[W_{C}+W_{L}-A_{x} "
        r"\cos \theta+A_{z} \sin \theta\right] \hat{\mathbf{n}}_{3}\right\}$",
        derived=r"$\dot u = @{u_dot},\ \dot w = @{w_dot}$",
        difference="$@{diff}$",
        note="Kane's equations for the speeds u, w (mass-centre condition m_C R̄_C = m_L R̄_L, "
        "W_L = m_L g) are Eq. 1 term by term.",
        check=_check_eq1,
    ),
    _Erratum(
        id="E3",
        location="Eq. 2",
        status="agrees",
        printed=r"$\ddot{\theta}+\frac{1}{m_{C} L}\left[\left(m_{C} g-W_{C}\right) \sin \theta"
        r"-A_{z}\right]=0$",
        derived=r"$\ddot\theta = @{theta_ddot}$",
        difference="$@{diff}$",
        note="Kane's theta_dot equation. Exact once the lever arms satisfy the mass-centre "
        "condition and W_L = m_L g; then neither arm appears. Without it the mass matrix has "
        "off-diagonal terms $@{coupling}$ and Eq. 2 would not decouple.",
        check=_check_eq2,
    ),
    _Erratum(
        id="E4",
        location="Eqs. 1-2, Table 1",
        status="note",
        printed=r"$W_C + W_L \text{ (gravity)},\ m_C + m_L \text{ (inertia)}$",
        derived=r"$k = @{k_form:unordered};\ W_C = m_C g \Rightarrow \ddot\theta = @{heavy}$",
        difference=_MODELLING_NOTE,
        note="Not an error: m_C includes entrapped air, which is weightless (buoyant). The "
        "whole gravity restoring moment comes from that air: with W_C = m_C g, Kane's theta "
        "equation has no gravity term at all. For Table 1, k = @{k_num:.4g} 1/s^2.",
        check=_check_weight_vs_mass,
    ),
    _Erratum(
        id="E5",
        location="Eqs. 5-6, Fig. 1, Table 2",
        status="note",
        printed="C_Ao, C_Aα, C_Nα named as values/slopes; the stable configuration has "
        "C_N slope close to zero at α = 0 (Sec. I)",
        derived=r"$C_A(\alpha_o) = @{CA_o},\ C_A'(\alpha_o) = @{CA_slope_o},\ "
        r"C_N'(\alpha_o) = @{CN_slope_o},\ C_N'(0) = @{CN_slope_0},\ \min C_N = @{CN_min}$",
        difference=_MODELLING_NOTE,
        note="C_Ao and C_Aα, C_Nα are the value and slopes at α = ±α_o, not at 0 "
        "(C_A(0) = C_Ao - C_Aα α_o/2). The slope at 0 is -C_Nα/2 whatever α_o, so the "
        "`stable` preset (α_o = 0.1 rad) shrinks the unstable well (depth ∝ α_o) but keeps "
        "the slope at 0.",
        check=_check_eq5_eq6,
    ),
    _Erratum(
        id="E6",
        location="Eqs. 9-10",
        status="notation",
        printed=r"$G(j, \omega) N(A, \omega)+1=0$",
        derived=r"$G(j\omega) = @{G_jw}$",
        difference="(notation)",
        note="G is the frequency response of Eq. 14's linear part, G(s) = 1/(s^2 + b s + k1) "
        "evaluated at s = jω; Fig. 14 writes G(jω).",
        check=_check_eq9,
    ),
    _Erratum(
        id="E7",
        location="Eq. 11 vs Table 2 and Sec. III text",
        status="erratum",
        printed=r"$+\frac{2 q_{\infty} S_{\mathrm{ref}} C_{N_{\dot{\alpha}}}}{m_{C} L}"
        r" \dot{\theta}$",
        derived="$@{term:unordered}$ (pinned s = +1; s = -1 gives the printed term)",
        difference="$@{diff}$",
        note="Printed: C_N,total = C_N + C_Nα̇ θ̇, so a positive C_Nα̇ damps; the text and "
        "Table 2 call the positive value destabilising. Pinned: C_N,total = C_N - C_Nα̇ θ̇. "
        "Table 2 gives b = @{b_pin:.4g} 1/s (pinned, unstable origin) and "
        "b = @{b_pr:.4g} 1/s (printed sign). `eq11_sign=True` reproduces the print.",
        check=_check_eq11_sign,
    ),
    _Erratum(
        id="E8",
        location="Eq. 7, Eq. 11 (C_Nα̇)",
        status="notation",
        printed=r"$C_{N_{\dot{\alpha}}}\ (\mathrm{rad/s})^{-1} \text{ times } \dot\theta$",
        derived=r"$\dot\alpha = @{alpha_dot} \neq \dot\theta$",
        difference="(notation)",
        note="The 'α̇ derivative' multiplies the swing rate θ̇, not α̇, and is dimensional "
        "(no c/2V). pendctl follows the paper: C_N,total = C_N(α) - s C_Nα̇ θ̇.",
        check=_check_CNadot_rate,
    ),
    _Erratum(
        id="E9",
        location="Eqs. 11 and 14",
        status="notation",
        printed="$m_C g - w_C$",
        derived="$m_C g - W_C$",
        difference="$@{diff}$",
        note="Lower-case w_C is Table 1's dry canopy weight W_C "
        "(the difference vanishes for w_C = W_C).",
        check=_check_w_C,
    ),
    _Erratum(
        id="E10",
        location="Eq. 13",
        status="note",
        printed=r"$\alpha=\theta+\frac{R_{C} \dot{\theta}}{V_{\infty}}$",
        derived=r"$\alpha = @{alpha_exact} = @{first_order} + O(\dot\theta^2)$",
        difference="$@{diff}$ at first order in θ̇",
        note="Eq. 13 linearises the canopy angle of attack for a CM descending vertically in "
        "still air (also cos θ ≈ 1). The full model uses the atan2 form; the rotational "
        "model keeps Eq. 13 as pinned. The induced angle is not small: R_C/V_ss = "
        "@{tau:.3g} s.",
        check=_check_eq13,
    ),
    _Erratum(
        id="E11",
        location="Eq. 14, linear stiffness",
        status="erratum",
        printed=r"$\frac{m_{C} g-w_{C}}{m_{C} L}+\frac{q_{\infty} S_{\mathrm{ref}}}{m_{C} L}"
        r" C_{N_{\alpha}}$",
        derived="$@{k1_form:unordered}$",
        difference="$@{diff}$",
        note="Sign of the aerodynamic stiffness: Eq. 6's slope at α = 0 is -C_Nα/2, so the "
        "unstable C_N weakens the restoring moment. Table 1/2: k1 = @{k1:.4g} 1/s^2 derived "
        "(@{omega:.4g} rad/s), @{k1_printed:.4g} 1/s^2 printed (@{omega_printed:.4g} rad/s).",
        check=_check_eq14_stiffness,
    ),
    _Erratum(
        id="E12",
        location="Eq. 14, linear damping",
        status="erratum",
        printed=r"$\frac{2 q_{\infty} S_{\mathrm{ref}}}{m_{C} L}\left[C_{N_{\dot{\alpha}}}"
        r"-\frac{C_{N_{\alpha}} R_{C}}{2 V_{\infty}}\right]$",
        derived="$@{pinned_form:unordered}$ (pinned); with s = -1: "
        "$@{printed_sign_form:unordered}$",
        difference="$@{diff}$ (pinned); 0 with s = -1",
        note="The induced part -(nqS/(m_C L)) C_Nα R_C/(2V) (Eq. 6's slope -C_Nα/2 times "
        "Eq. 13's R_C θ̇/V) agrees under either sign; the C_Nα̇ part agrees only with the "
        "printed Eq. 11 sign (E7). The printed damping thus uses the slope -C_Nα/2 that the "
        "printed stiffness (E11) contradicts: Eq. 14 is not self-consistent as printed.",
        check=_check_eq14_damping,
    ),
    _Erratum(
        id="E13",
        location="Eq. 14, nonlinear part",
        status="agrees",
        printed=r"$-\frac{m_{C} g-w_{C}}{6 m_{C} L} \theta^{3}+\frac{q_{\infty} "
        r"S_{\mathrm{ref}} C_{N_{\alpha}}}{m_{C} L \alpha_{o}^{2}}\left(\theta+\frac{R_{C} "
        r"\dot{\theta}}{V_{\infty}}\right)^{3}$",
        derived="$@{nonlinear}$",
        difference="$@{diff}$ (sin at cubic order)",
        note="Agrees with sin θ truncated at θ^3 (Eq. 12). pendctl's rotational model keeps "
        "the full sin: the nonlinear part is k(sin θ - θ) + K3 α^3.",
        check=_check_eq14_nonlinear,
    ),
    _Erratum(
        id="E14",
        location="Sec. III (three parachutes)",
        status="note",
        printed="a coefficient of 3 replaces 2 in Eqs. 3 and 4; W_C, m_C of three canopies",
        derived=r"$c = @{c_form:unordered},\ k = @{k_form:unordered}$"
        ": unchanged by n, W_C, m_C × 3/2 at fixed q",
        difference=_MODELLING_NOTE,
        note="The 2 of Eqs. 11 and 14 is n as well. At fixed q the aerodynamic forces scale "
        "by 3/2, but so does the canopy inertia, so the rotational model changes only through "
        "q_ss (× @{q_ratio:.4f}) and τ = R_C/V_ss (× @{tau_ratio:.4f}). `three_chute`: "
        "b = @{b3:.4g} 1/s, k1 = @{k1_3:.4g} 1/s^2 (cdt311: @{b2:.4g}, @{k1_2:.4g}); the "
        "model does not explain the three-chute stability, as the paper says.",
        check=_check_three_chutes,
    ),
    _Erratum(
        id="E15",
        location="Eq. 18",
        status="erratum",
        printed=r"$\phi(N)=\tan ^{-1}\left(\frac{a_{1}}{b_{1}}\right)$",
        derived=r"$\phi(N) = @{phi}$",
        difference="$@{diff_at}$ at (a1, b1) = (1, -1)",
        note="tan⁻¹(a1/b1) loses the quadrant when b1 < 0 (off by π); N = (b1 + j a1)/A. "
        "For Eq. 14's nonlinearity `describing_function()` gives b1 > 0 for Table 2 "
        "(checked for A ≤ 1.5 rad, ω ≤ 2 rad/s), so the printed form does no harm there.",
        check=_check_eq18,
    ),
    _Erratum(
        id="E16",
        location="Eq. 19",
        status="definition",
        printed=r"$k_{2} \theta^{3}+k_{2} a_{1} \theta^{2} \dot{\theta}+k_{2} a_{2} "
        r"\dot{\theta}^{2} \theta+k_{2} a_{3} \dot{\theta}^{3}$",
        derived=r"$k_2 = K_3 - \frac{k}{6},\ k_2 a_1 = 3\tau K_3,\ k_2 a_2 = 3\tau^2 K_3,\ "
        r"k_2 a_3 = \tau^3 K_3$",
        difference="$@{diff}$ (cubic part, with these definitions)",
        note="One k2 for all cubic terms is a definition: k2 merges sin's -k/6 with "
        "K3 = nqS C_Nα/(2 m_C L α_o^2), so the a_i depend on gravity too and are undefined "
        "if K3 = k/6; θ^5 and higher terms of sin are dropped. Table 1/2: "
        "k2 = @{k2:.4g} 1/s^2, a1 = @{a1:.4g} s, a2 = @{a2:.4g} s^2, a3 = @{a3:.4g} s^3.",
        check=_check_eq19,
    ),
    _Erratum(
        id="E17",
        location="Eqs. 20-25",
        status="erratum",
        printed=r"$\dot{V}(\theta, \dot{\theta})=-b \dot{\theta}^{2}-k_{2} a_{1} \theta^{2} "
        r"\dot{\theta}^{2}-k_{2} a_{3} \dot{\theta}^{4}$",
        derived=r"$\dot V = @{shown:unordered}$, θ̈ from Eq. 19",
        difference="$@{diff}$",
        note="Eq. 25 holds only with k3 = k2 a2 θ̇² frozen while differentiating (dk3/dt "
        "dropped). With V of Eq. 22 as a function of the state the extra term contains "
        "-k1 k2 a2 θ³ θ̇, odd in θ̇, so V̇ takes both signs arbitrarily near the origin "
        "whatever b: with the printed sign, V̇ = @{V_dot_at:.2g} > 0 at (θ, θ̇) = "
        "(@{theta0}, @{theta_dot0:.3g}). With V free of k3, V̇ = Eq. 25 - k2 a2 θ θ̇³.",
        check=_check_lyapunov,
    ),
    _Erratum(
        id="E18",
        location="Sec. IV.C, conclusion after Eq. 25",
        status="erratum",
        printed="V̇ negative semi-definite; global stability of the pendulum limit cycle",
        derived="$b = @{b_form:unordered}$ = @{b_pin:.4g} 1/s",
        difference="Eq. 25 at (0, 0.01): V̇ = @{V_dot:.2g} > 0",
        note="With the pinned sign b < 0, so V̇ ≈ -b θ̇² > 0 near the origin (the unstable "
        "focus that feeds the limit cycle). With the printed sign b = @{b_pr:.4g} 1/s > 0 and "
        "Eq. 25 would make the origin globally attractive, leaving no limit cycle. Either "
        "way V̇ ≤ 0 would prove stability of the origin, not of a limit cycle.",
        check=_check_b_sign,
    ),
)

_FIELD = re.compile(r"@\{(\w+)(?::([^}]*))?\}")


def _fill(template: str, values: dict) -> str:
    """``template`` with each ``@{name}`` / ``@{name:spec}`` replaced from ``values``."""

    def one(match: re.Match) -> str:
        value, spec = values[match[1]], match[2] or ""
        if isinstance(value, (sp.Basic, sp.MatrixBase)):
            return _latex(value, order="none") if spec == "unordered" else _latex(value)
        return format(value, spec)

    return _FIELD.sub(one, template)


def _build_row(entry: _Erratum, params: Parameters) -> ErratumRow:
    """The :class:`ErratumRow` of one record: run its check, fill its templates."""
    values = entry.check(params)
    return ErratumRow(
        id=entry.id,
        location=entry.location,
        printed=_fill(entry.printed, values),
        derived=_fill(entry.derived, values),
        difference=_fill(entry.difference, values),
        status=entry.status,
        note=_fill(entry.note, values),
        verified=values["verified"],
        printed_expr=values.get("printed_expr"),
        derived_expr=values.get("derived_expr"),
        difference_expr=values.get("difference_expr"),
    )


@functools.lru_cache(maxsize=1)
def _errata_rows() -> tuple:
    params = preset("cdt311")
    return tuple(_build_row(entry, params) for entry in _ERRATA)


def errata_table() -> list[ErratumRow]:
    """The errata of the paper, each row checked with sympy (numbers for ``cdt311``).

    Examples
    --------
    >>> rows = errata_table()
    >>> rows[0].id, rows[0].status
    ('E1', 'inconsistent')
    >>> all(r.verified for r in rows)
    True
    """
    return list(_errata_rows())


# ---------------------------------------------------------------------- docs/errata.md
_HEADER = """# Errata of the paper

Generated by `pendctl.derivation.render_errata_markdown()`; do not edit by hand
(`python -m pendctl.derivation > docs/errata.md` rewrites it, and a test checks it is current).

*Printed* is typed from the paper. *Derived* is computed by `pendctl.derivation`
(Kane's method with `sympy.physics.mechanics`, then Eqs. 4, 6 and 13 substituted).
*Printed − derived* is their sympy difference, with n = 2 where the paper writes 2.
*Verified* says whether the module's sympy check of the row's claim holds.
Numbers are for the `cdt311` preset (Tables 1 and 2, placeholder values). pendctl follows
`conventions.md`: C_N,total = C_N(α) − s C_Nα̇ θ̇ with s = +1 (s = −1, `eq11_sign=True`,
reproduces the printed Eq. 11); R_C = L − R_L with Table 1's R_L in the aerodynamics.

Status: *erratum* (the print is wrong), *inconsistent* (printed values contradict each
other), *notation*, *definition* (a choice the paper leaves implicit), *note* (modelling
remark), *agrees*.
"""


def _cell(text: str) -> str:
    return text.replace("|", r"\vert ").replace("\n", " ")


def render_errata_markdown() -> str:
    """The errata table as Markdown (the content of ``docs/errata.md``)."""
    head = "| ID | Location | Printed | Derived | Printed − derived | Status | Verified | Note |"
    lines = [_HEADER, head, "|" + "---|" * 8]
    for r in errata_table():
        cells = [r.id, r.location, r.printed, r.derived, r.difference, r.status,
                 "yes" if r.verified else "**no**", r.note]  # fmt: skip
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"
