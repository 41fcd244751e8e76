"""Sec. IV.A of the report: phase portraits (Figs. 10-12) and the three configurations."""

from __future__ import annotations

import math

from ..context import BuildContext
from ..document import Report
from ..figures import styled
from .formatting import add_figure

__all__ = ["phase_plane_section"]


def phase_plane_section(rep: Report, ctx: BuildContext) -> dict:
    """Sec. IV.A: Figs. 10-12 and the amplitudes of the three configurations."""
    portraits, cc = ctx.portraits, ctx.comparison
    rep.section(
        "IV.A Phase plane",
        "Phase portraits of the rotational model (Eq. 14 with the full sin θ, airspeed held at "
        "steady descent) from initial conditions inside, near and outside the limit cycle, in "
        "the (θ, θ̇) plane and the (α, α̇) plane (α = θ + R_C θ̇ / V, Eq. 13). The black orbit "
        "is the exact cycle found by shooting.",
    )
    what = {
        "identified": (10, "fig10_phase_cdt311", "the identified parameters"),
        "CN_alpha -25%": (11, "fig11_phase_cnalpha_minus25", "C_Nα reduced by 25 %"),
        "stable": (12, "fig12_phase_stable", "the stable configuration"),
    }
    numbers = {}
    for label, pp in portraits.items():
        number, name, text = what[label]
        amp = pp.cycle.amplitude_rad if pp.cycle is not None else math.nan
        final = pp.final_amplitude_rad
        origin = pp.equilibria[0]["kind"] if pp.equilibria else "n/a"
        with styled():
            axes = pp.plot()
        add_figure(
            rep,
            axes,
            name,
            f"Fig. {number}. Phase portraits for {text}: every trajectory, from inside or "
            f"outside, ends on the limit cycle (A = {amp:.3f} rad; final amplitudes "
            f"{final.min():.3f}–{final.max():.3f} rad); the origin is an {origin}. Left θ, "
            f"right α.",
        )
        numbers[label] = {"cycle_amplitude_rad": amp, "final_amplitudes_rad": final.tolist()}
    # the comparison names its base configuration after the preset; here it is identified
    rows = [
        {k: ("identified" if v == "cdt311" and k == "configuration" else v) for k, v in r.items()}
        for r in cc.rows
    ]
    rep.table(
        rows,
        "configurations_figs10_12",
        "Limit-cycle amplitude and period of the configurations of Figs. 10-12 "
        "(shooting), and the amplitude relative to the identified configuration's.",
        "{:.4g}",
    )
    lines = []
    for model in dict.fromkeys(r["model"] for r in rows):
        r25, rst = cc.ratio("CN_alpha -25%", model), cc.ratio("stable", model)
        lines.append(
            f"{model} model: −25 % C_Nα changes the amplitude by {100 * (r25 - 1):+.1f} % "
            f"(the paper: a slight increase — {'holds' if r25 > 1 else 'does not hold'}); the "
            f"stable configuration divides it by {1 / rst:.2f} (the paper: by more than 2 — "
            f"{'holds' if 1 / rst > 2 else 'does not hold'})."
        )
        numbers[f"ratios_{model}"] = {"CN_alpha -25%": r25, "stable": rst}
    rep.bullets(lines)
    numbers["configurations"] = rows
    return numbers
