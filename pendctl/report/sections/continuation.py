"""Sec. IV.B of the report, continued: the cycle continued in C_Nadot to its Hopf point
(Fig. R2)."""

from __future__ import annotations

from ..context import BuildContext
from ..document import Report
from ..figures import styled
from .formatting import add_figure, number_text

__all__ = ["continuation_subsection"]


def continuation_subsection(rep: Report, ctx: BuildContext) -> dict:
    """The cycle branch in C_Nadot, Fig. R2 and the Hopf points of both models."""
    cont, an = ctx.continuation, ctx.analysis
    hopf_rot, hopf_full = an.hopf, ctx.hopf_full
    rep.subsection(
        "Continuation and the Hopf point",
        "The cycle followed in C_Nα̇ from the identified value down to where it is born: the "
        "origin's complex pair crosses the imaginary axis (Hopf point) and the cycle "
        "amplitude grows as the square root of the distance from it.",
    )
    with styled():
        ax = cont.plot().axes[0, 0]
        ax.set_title("limit-cycle branch in C_Nα̇ and the Hopf point (rotational model)")
    h = cont.hopf
    add_figure(
        rep,
        ax,
        "continuation_hopf",
        f"Fig. R2. Amplitude of the rotational model's cycle against C_Nα̇ (points: converged "
        f"cycles, filled = stable). The origin loses stability at the Hopf point "
        f"C_Nα̇ = {h.value:.5g} (star), {h.criticality}: a small "
        f"{'stable' if h.criticality == 'supercritical' else 'unstable'} cycle is born "
        f"{h.cycle_side} it and follows the normal-form √ law (dotted). The identified "
        f"C_Nα̇ = {ctx.params.CN_alphadot:.4g} lies {ctx.params.CN_alphadot - h.value:+.3g} "
        "1/(rad/s) from it.",
    )
    rows = []
    for hp in (hopf_rot, hopf_full):
        if hp is None:
            continue
        rows.append(
            {
                "model": hp.model,
                "C_Nα̇ at Hopf [1/(rad/s)]": hp.value,
                "check (independent)": hp.value_numeric,
                "ω [rad/s]": hp.omega_rad_s,
                "dRe λ/dp": hp.dmu_dp,
                "first Lyapunov coefficient": hp.first_lyapunov_coefficient,
                "criticality": hp.criticality,
                "other unstable eigenvalues": hp.other_unstable_eigenvalues,
            }
        )
    rep.table(rows, "hopf", "Hopf points of the origin in C_Nα̇ (pinned sign).", "{:.5g}")
    full_note = ""
    if hopf_full is not None and hopf_full.other_unstable_eigenvalues:
        full_note = (
            f" The full model's origin has {hopf_full.other_unstable_eigenvalues} further real "
            "unstable eigenvalue(s) (the lateral divergence), so its cycle is born unstable in "
            "that direction and only becomes the attracting cycle further along."
        )
    rep.paragraph(
        f"Fit near the Hopf point: A² vanishes at C_Nα̇ = {number_text(cont.hopf_fit, '.5g')} "
        f"and log A grows with slope {number_text(cont.amplitude_exponent, '.3f')} in "
        f"log |p − p_H| (0.5 for a Hopf bifurcation).{full_note}",
    )
    return {
        "continuation": cont.to_dict(),
        "hopf": {
            "rotational": hopf_rot.to_dict() if hopf_rot else None,
            "full": hopf_full.to_dict() if hopf_full else None,
        },
    }
