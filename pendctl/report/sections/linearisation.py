"""The report's linearisation section: equilibria, eigenvalues (Fig. R4), both C_Nadot signs."""

from __future__ import annotations

from ..context import BuildContext
from ..document import Report
from ..figures import eigenvalue_figure, styled
from .formatting import add_figure, eigenvalues_text

__all__ = ["linearisation_section"]


def linearisation_section(rep: Report, ctx: BuildContext) -> dict:
    """Equilibria and their linearisations, with the pinned and the printed C_Nadot sign."""
    from ...analysis.linearization import equilibria

    an = ctx.analysis
    by_sign = {"pinned": list(an.equilibria), "printed Eq. 11": equilibria(ctx.params, True)}
    rep.section(
        "Linearisation about the origin and the glide equilibria",
        "The origin (vertical descent, θ = 0) of both models and the glides of the full model "
        "(θ = 0 with the canopy trimmed at α = ±α_o, drifting sideways), linearised by "
        "central differences of the compiled right-hand side; the full model's x and z drop "
        "out (their Jacobian columns vanish).",
    )
    rows = []
    for sign, eqs in by_sign.items():
        for eq in eqs:
            rows.append(
                {
                    "C_Nα̇ sign": sign,
                    "equilibrium": eq.name,
                    "model": eq.model,
                    "θ [rad]": eq.theta_rad,
                    "α [rad]": eq.alpha_rad,
                    "eigenvalues [1/s]": eigenvalues_text(eq.eigenvalues),
                    "kind": eq.kind,
                    "stable": eq.stable,
                }
            )
    rep.table(rows, "equilibria", "Equilibria, eigenvalues and classification.", "{:.4g}")
    with styled():
        fig = eigenvalue_figure(by_sign)
    pinned, printed = by_sign["pinned"], by_sign["printed Eq. 11"]
    origin = pinned[0]
    all_unstable = not any(e.stable for e in pinned)
    printed_stable = [f"{e.name} ({e.model})" for e in printed if e.stable]
    add_figure(
        rep,
        fig,
        "linearisation_eigenvalues",
        f"Fig. R4. Eigenvalues of the linearisations. With the pinned sign (left) "
        f"{'every equilibrium is unstable' if all_unstable else 'some equilibria are stable'}: "
        f"the rotational origin is an {origin.kind} with growth rate "
        f"{origin.eigenvalues[0].real:.4g} 1/s (the swing grows into the cycle). With the "
        f"printed Eq. 11 sign (right) the pendulum pair is damped and "
        f"{', '.join(printed_stable) or 'no equilibrium'} become(s) stable, which is why the "
        f"printed equation has no limit cycle. The full model's real unstable eigenvalue at "
        f"the origin, under either sign, is the lateral divergence towards a glide.",
    )
    return {"equilibria": {s: [e.to_dict() for e in eqs] for s, eqs in by_sign.items()}}
