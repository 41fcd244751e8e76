"""Sec. IV.C of the report: Eq. 19, the paper's Lyapunov claim, what holds, the certificate."""

from __future__ import annotations

import numpy as np

from ..context import BuildContext
from ..document import Report
from ..figures import styled
from .formatting import add_figure, display_tex

__all__ = ["lyapunov_section"]


_COEF_UNITS = {
    "b": "1/s",
    "k1": "1/s²",
    "k2": "1/s²",
    "a1": "s",
    "a2": "s²",
    "a3": "s³",
    "k": "1/s²",
    "K3": "1/s²",
}


def lyapunov_section(rep: Report, ctx: BuildContext) -> dict:
    """Sec. IV.C: Eq. 19 coefficients, the paper's claim, what holds, the certificate."""
    d, an = ctx.derivation, ctx.analysis
    ly = an.lyapunov
    rep.section(
        "IV.C Lyapunov's direct method",
        "Eq. 14 with sin θ at cubic order, written as Eq. 19: θ̈ + b θ̇ + k1 θ + k2 θ³ + "
        "k2 a1 θ² θ̇ + k2 a2 θ θ̇² + k2 a3 θ̇³ = 0, with the coefficients (derived):",
    )
    for key in ("b", "k1", "k2", "a1", "a2", "a3", "k", "K3"):
        rep.equation(d["eq19"][key])
    num, num_printed = d["eq19_numeric"], d["eq19_numeric_printed_sign"]
    _coefficients_table(rep, num, num_printed)
    _paper_claim(rep, ly)
    _what_holds(rep, ly, num["b"])
    _checks_table(rep, ly, num["b"])
    _certificate(rep, ly, an.limit_cycle["rotational"])
    return {"eq19": {"pinned": num, "printed_sign": num_printed}, "lyapunov": ly.to_dict()}


def _coefficients_table(rep: Report, num: dict, num_printed: dict):
    """The Eq. 19 coefficients for Tables 1 and 2, under both C_Nadot signs."""
    rows = [
        {
            "coefficient": k,
            "value (pinned sign)": num[k],
            "value (printed Eq. 11 sign)": num_printed[k],
            "units": _COEF_UNITS[k],
        }
        for k in _COEF_UNITS
    ]
    rep.table(
        rows,
        "eq19_coefficients",
        "Eq. 19 coefficients of the identified parameters (Table 1 and the estimates).",
        "{:.5g}",
    )


def _paper_claim(rep: Report, ly):
    """The paper's V (Eq. 22) and its V_dot (Eq. 25)."""
    import sympy as sp

    rep.subsection("What the paper claims")
    rep.paragraph(
        "With V = θ̇²/2 + (k1 + k3) θ²/2 + k2 θ⁴/4 (Eq. 22, k3 = k2 a2 θ̇² treated as a "
        "constant), the paper obtains Eq. 25 and concludes from V̇ ≤ 0 the global stability "
        "of the pendulum limit cycle:"
    )
    rep.equation(r"\dot{V}_{Eq.\,25} = " + display_tex(sp.latex(ly.vdot_eq25)))


def _what_holds(rep: Report, ly, b: float):
    """The actual V_dot along Eq. 19 and the term Eq. 25 drops, with the sign of ``b``."""
    import sympy as sp

    rep.subsection("What holds")
    rep.paragraph("Differentiating Eq. 22 (k3 = 0) along Eq. 19 gives instead:")
    rep.equation(r"\dot{V} = " + display_tex(sp.latex(ly.vdot)))
    sign_note = (
        f"b = {b:.4g} 1/s < 0, so even Eq. 25 is positive near the origin"
        if b < 0
        else f"b = {b:.4g} 1/s > 0, so Eq. 25 alone would be negative semi-definite"
    )
    rep.paragraph(
        f"that is Eq. 25 plus the dropped term below, odd in θ̇; and with the identified values "
        f"{sign_note}:"
    )
    rep.equation(r"\dot{V} - \dot{V}_{Eq.\,25} = " + display_tex(sp.latex(ly.dropped_terms)))


def _eq25_detail(verdict, b: float) -> str:
    """Why Eq. 25 as printed, ``-b θ̇² - k2 a1 θ² θ̇² - k2 a3 θ̇⁴ <= 0``, holds or fails.

    Near the origin its ``-b θ̇²`` term rules, so with ``b < 0`` it is positive there; the
    verdict's counterexample, when it has one, is quoted.
    """
    if verdict.holds is None:
        return "undecided"
    if verdict.holds:
        return f"holds (b = {b:.4g} 1/s)"
    ce = verdict.counterexample_float()
    where = f"; counterexample θ = {ce[0]:g} rad, θ̇ = {ce[1]:g} rad/s" if ce else ""
    if b < 0:
        return f"fails: b = {b:.4g} 1/s < 0, so −b θ̇² > 0 rules near the origin{where}"
    return f"fails although b = {b:.4g} 1/s ≥ 0{where}"


def _checks_table(rep: Report, ly, b: float):
    """Each statement of Sec. IV.C with its verdict."""
    ce = ly.counterexample
    checks = [
        ("V of Eq. 22 (k3 = 0) positive definite", ly.paper_V_verdict.holds, "first property"),
        (
            "V̇ ≤ 0 along Eq. 19 (paper's V)",
            ly.vdot_negative_semidefinite,
            f"counterexample θ = {ce[0]:g} rad, θ̇ = {ce[1]:g} rad/s" if ce else "",
        ),
        ("Eq. 25 as printed ≤ 0", ly.eq25_verdict.holds, _eq25_detail(ly.eq25_verdict, b)),
        (
            "V̇ ≤ 0 with k3 = k2 a2 θ̇² inside V",
            ly.k3_state_verdict.holds,
            "the other reading of the k3 step",
        ),
        (
            "the paper's conclusion",
            ly.paper_claim_holds,
            "V̇ ≤ 0 would prove the origin stable, which excludes a limit cycle",
        ),
        (
            "periodic orbit certified (trapping annulus)",
            ly.periodic_orbit_certified,
            f"c_in = {ly.inner_level:.4g}, c* = {ly.trapping_level:.4g}",
        ),
        (
            "every trajectory but the origin tends to it",
            ly.globally_attracting,
            "LaSalle-type argument on the tails",
        ),
    ]
    rep.table(
        [{"statement": a, "holds": ok, "detail": c} for a, ok, c in checks],
        "lyapunov",
        "Sec. IV.C checked (exact rational arithmetic and interval branch-and-bound of "
        "pendctl.certify, applied by pendctl.analysis.lyapunov).",
    )


def _certificate(rep: Report, ly, lc):
    """The trapping-annulus certificate: the argument, its steps and Fig. R3 with cycle ``lc``."""
    rep.subsection("The certificate")
    bounds = ly.annulus_theta_bounds_rad
    rep.paragraph(
        "What can be proved instead uses the mechanical energy of the full-sin rotational "
        "model, V = θ̇²/2 + P(θ), whose derivative is θ̇² (−b − K3 τ (3θ² + 3τ θ θ̇ + τ² θ̇²)): "
        "it is positive inside a small level set (the origin repels) and negative outside "
        f"a larger one, so the annulus c_in ≤ V ≤ c* is positively invariant and free of "
        f"equilibria, and by Poincaré-Bendixson it contains a periodic orbit, whose maximum θ "
        f"lies in [{bounds[0]:.3f}, {bounds[1]:.3f}] rad (the shooting cycle: "
        f"{lc.amplitude_rad:.3f} rad). The proof steps:",
    )
    rep.table(
        [{"step": name, "passed": ok, "argument": note} for name, ok, note in ly.annulus.steps],
        "lyapunov_certificate",
        "Steps of the trapping-annulus certificate.",
        layout="records",
    )
    with styled():
        ax = ly.plot(trajectory=np.column_stack([lc.theta_rad, lc.theta_dot_rad_s])).axes[0, 0]
        ax.set_title("trapping annulus c_in ≤ V ≤ c* with the limit cycle")
        ax.set_xlabel("swing angle θ [rad]")
        ax.set_ylabel("swing rate dθ/dt [rad/s]")
    add_figure(
        rep,
        ax,
        "lyapunov_annulus",
        "Fig. R3. The certificate: V̇ = θ̇² g with g > 0 in the shaded ellipse around the "
        "origin (the energy grows there: the origin repels) and g < 0 outside it. The inner "
        "level set V = c_in (blue) lies inside the ellipse and the outer one V = c* (green) "
        "outside, so trajectories enter the annulus between them and never leave; it holds "
        "no equilibrium, hence a periodic orbit. The exact limit cycle (black) runs inside it.",
    )
