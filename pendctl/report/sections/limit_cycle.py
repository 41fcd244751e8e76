"""Sec. IV.B of the report, continued: the limit cycle by describing function, shooting and
simulation (Fig. R1)."""

from __future__ import annotations

import numpy as np

from ..document import Report
from ..figures import limit_cycle_comparison_figure, styled
from .formatting import add_figure, percent_text

__all__ = ["limit_cycle_subsection"]


def limit_cycle_subsection(rep: Report, an) -> dict:
    """The limit cycle by describing function, shooting and simulation: table and Fig. R1.

    ``an`` is the build's :class:`~pendctl.analysis.overview.AnalysisResult`; returns the
    numbers shown.
    """
    rep.subsection(
        "The limit cycle three ways",
        "The describing-function prediction beside the exact periodic orbits found by shooting "
        "(with their Floquet multipliers) and the settled amplitude and period of 900-s "
        "simulations, for both the rotational model (from which the DF is derived) and the "
        "full planar model.",
    )
    err, gap = an.errors, an.df_vs_full_gap
    rows = _three_ways_rows(an)
    rep.table(
        rows,
        "limit_cycle_three_ways",
        "The limit cycle by describing function, by shooting and by simulation; errors "
        "are (value − reference)/reference.",
        formats={
            "amplitude [rad]": "{:.5f}",
            "period [s]": "{:.4f}",
            "amplitude error [%]": "{:+.3g}",
            "period error [%]": "{:+.3g}",
            "max |μ| (Floquet)": "{:.3g}",
        },
    )
    pct = {
        k: percent_text(gap[k])
        for k in (
            "amplitude_gap_pct",
            "amplitude_df_approximation_pct",
            "amplitude_coupling_pct",
            "period_gap_pct",
        )
    }
    rep.paragraph(
        f"The paper finds the DF amplitude 25 % below the model's and blames the translational "
        f"coupling and the DF approximation. The exact cycles separate the two: the DF misses "
        f"the full model's cycle by {pct['amplitude_gap_pct']}, of which "
        f"{pct['amplitude_df_approximation_pct']} is the DF approximation (DF against "
        f"the exact rotational cycle) and {pct['amplitude_coupling_pct']} the coupling "
        f"(rotational against full cycle). The coupling dominates: holding the airspeed at "
        f"steady descent is what the rotational model, and hence the DF, gets wrong. The "
        f"periods agree to {pct['period_gap_pct']} because the two causes nearly cancel. "
        f"Simulations settle on the shooting cycles (errors below 10⁻⁴ %), and both cycles "
        f"are orbitally stable (max |μ| < 1).",
    )
    with styled():
        fig = limit_cycle_comparison_figure(an)
    add_figure(
        rep,
        fig,
        "limit_cycle_three_ways",
        "Fig. R1. Left: the exact cycles of the rotational (blue) and full (red) models, "
        "the settled 900-s simulation of the full model (orange dots, on the red "
        "cycle) and the DF sinusoid θ = A sin ωt (dashed), which sits close to the "
        "rotational cycle and well inside the full one. Right: one period of θ; the "
        "full model's wider swing and the near-sinusoidal waveforms.",
    )
    return {"limit_cycle": {"rows": rows, "df_vs_full_gap": gap, "errors": err}}


def _max_floquet(lc):
    """Largest nontrivial Floquet multiplier modulus of cycle ``lc`` (None without a cycle)."""
    return float(np.max(np.abs(lc.floquet_multipliers[1:]))) if lc is not None else None


def _three_ways_rows(an) -> list[dict]:
    """Rows of the table: describing function, shooting and simulation of both models."""
    err, gap = an.errors, an.df_vs_full_gap
    df = an.describing_function
    lc_rot, lc_full = an.limit_cycle["rotational"], an.limit_cycle["full"]
    sim = an.to_dict()["simulation"]
    rows = [
        {
            "method": "describing function (numeric N)",
            "model": "rotational",
            "amplitude [rad]": df.amplitude_rad,
            "period [s]": df.period_s,
            "reference": "full-model cycle",
            "amplitude error [%]": err["df_vs_full"]["amplitude_pct"],
            "period error [%]": err["df_vs_full"]["period_pct"],
            "max |μ| (Floquet)": None,
        },
        {
            "method": "describing function (closed form)",
            "model": "rotational",
            "amplitude [rad]": df.analytic[0].amplitude_rad if df.analytic else None,
            "period [s]": df.analytic[0].period_s if df.analytic else None,
            "reference": "numeric DF",
            "amplitude error [%]": err["analytic_vs_df"]["amplitude_pct"],
            "period error [%]": err["analytic_vs_df"]["period_pct"],
            "max |μ| (Floquet)": None,
        },
        {
            "method": "shooting",
            "model": "rotational",
            "amplitude [rad]": lc_rot.amplitude_rad if lc_rot else None,
            "period [s]": lc_rot.period_s if lc_rot else None,
            "reference": "full-model cycle",
            "amplitude error [%]": gap["amplitude_coupling_pct"],
            "period error [%]": gap["period_coupling_pct"],
            "max |μ| (Floquet)": _max_floquet(lc_rot),
        },
        {
            "method": "shooting",
            "model": "full",
            "amplitude [rad]": lc_full.amplitude_rad if lc_full else None,
            "period [s]": lc_full.period_s if lc_full else None,
            "reference": "–",
            "amplitude error [%]": None,
            "period error [%]": None,
            "max |μ| (Floquet)": _max_floquet(lc_full),
        },
    ]
    for model in ("rotational", "full"):
        s = sim[model]
        e = err["simulation_vs_shooting"][model]
        rows.append(
            {
                "method": "simulation, 900 s",
                "model": model,
                "amplitude [rad]": s["amplitude_rad"],
                "period [s]": s["period_s"],
                "reference": f"{model} cycle",
                "amplitude error [%]": e["amplitude_pct"],
                "period error [%]": e["period_pct"],
                "max |μ| (Floquet)": None,
            }
        )
    return rows
