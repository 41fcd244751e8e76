"""Sec. II of the report: the planar model, Table 1 and Fig. 1."""

from __future__ import annotations

from ...params import AERO_NAMES, PARAM_NAMES
from ..context import BuildContext
from ..document import Report
from ..figures import aero_coefficients_figure, styled
from .formatting import add_figure

__all__ = ["model_section"]


def model_section(rep: Report, ctx: BuildContext) -> dict:
    """Sec. II: Table 1 with the derived quantities, Fig. 1."""
    from ...params import preset

    p = ctx.params
    # the paper's stable configuration: the identified set with the stable trim angle
    stable = p.replace(alpha_o=preset("stable").alpha_o, name="identified, α_o of preset stable")
    rep.section(
        "II. Planar model and parameters",
        "The planar dumbbell of Fig. 2: the canopies as one particle of mass m_C (dry mass "
        "and entrapped air) and the capsule as a particle of mass m_L, a rigid distance L "
        "apart, in a vertical plane. Eqs. 1 and 2 give the translational and rotational "
        "motion; the aerodynamics are the cubic C_A(α) and C_N(α) of Eqs. 5 and 6 with the "
        "unsteady term C_N,total = C_N(α) − C_Nα̇ θ̇ (the destabilising sign that the paper's "
        "text and Table 2 describe; the printed Eq. 11 has the opposite sign, see the "
        "errata). Units are ft, slug, lbf, s and rad throughout.",
    )
    table1 = [
        ("S_ref (single parachute)", "$S_{ref}$", p.S_ref_ft2, "ft²", "Table 1"),
        ("canopy-to-capsule distance", "$L$", p.L_ft, "ft", "Table 1"),
        ("capsule weight", "$W_L$", p.W_L_lbf, "lbf", "Table 1"),
        ("dry weight of the canopies", "$W_C$", p.W_C_lbf, "lbf", "Table 1"),
        ("mass of the canopies with entrapped air", "$m_C$", p.m_C_slug, "slug", "Table 1"),
        ("system CM to capsule CM", "$R_L$", p.R_L_ft, "ft", "Table 1"),
        ("number of canopies", "$n$", float(p.n_chutes), "–", "Sec. II"),
        ("air density (constant)", r"$\rho$", p.rho_slug_ft3, "slug/ft³", "sea level"),
        ("capsule mass W_L/g", "$m_L$", p.m_L_slug, "slug", "derived"),
        ("canopy lever arm L − R_L", "$R_C$", p.R_C_ft, "ft", "derived"),
        (
            "R_L from the masses, m_C L/(m_C + m_L)",
            r"$\bar{R}_L$",
            p.R_L_from_masses_ft,
            "ft",
            "derived (erratum E1)",
        ),
        ("steady descent speed", "$V_{ss}$", p.V_ss_fps, "ft/s", "derived"),
        ("steady dynamic pressure", "$q_{ss}$", p.q_ss_psf, "lbf/ft²", "derived"),
        ("axial coefficient at α = 0", "$C_A(0)$", p.CA_at_zero, "–", "derived (Eq. 5)"),
    ]
    rows = [
        {"parameter": a, "symbol": b, "value": float(c), "units": d, "source": e}
        for a, b, c, d, e in table1
    ]
    rep.table(
        rows,
        "table1_system_parameters",
        f"Table 1. System parameters ({_table1_source(ctx)}) and the quantities derived "
        "from them, with the identified aerodynamic parameters.",
        formats={"value": "{:.6g}"},
        math_columns=("symbol",),
    )
    with styled():
        fig = aero_coefficients_figure(p, stable)
    slope0 = -0.5 * p.CN_alpha
    add_figure(
        rep,
        fig,
        "fig01_cn_ca_stable_unstable",
        f"Fig. 1. C_N and C_A against α for the unstable configuration (red, the identified "
        f"parameters: α_o = {p.alpha_o:.4g} rad) and the stable one (blue, α_o = "
        f"{stable.alpha_o:g} rad). "
        f"The unstable C_N has a negative slope at α = 0 ({slope0:g} per rad) and two stable "
        f"trim points at ±α_o; the stable configuration moves them towards α = 0 and makes "
        f"the well {p.alpha_o / stable.alpha_o:.0f} times shallower (zoom), but keeps the "
        f"slope −C_Nα/2 at α = 0: Eq. 6 cannot flatten the slope at zero (erratum E5). Its "
        f"C_A falls off faster with α (C_A(0) = {stable.CA_at_zero:.3g} against "
        f"{p.CA_at_zero:.3g}): the paper's price of the more porous, stable canopy.",
    )
    return {
        "table1": {r["parameter"]: r["value"] for r in rows},
        "CN_slope_at_zero_per_rad": slope0,
        "V_ss_fps": p.V_ss_fps,
        "q_ss_psf": p.q_ss_psf,
    }


def _table1_source(ctx: BuildContext) -> str:
    """Where Table 1 comes from: the start set, and what the flight's sidecar changes in it."""
    given, used = ctx.settings.start, ctx.start
    changed = [
        n for n in PARAM_NAMES if n not in AERO_NAMES and getattr(given, n) != getattr(used, n)
    ]
    if changed:
        return f"{given.name}, with {', '.join(changed)} from the sidecar of {ctx.train.name}"
    return f"{given.name}; the sidecar of {ctx.train.name} changes none of them"
