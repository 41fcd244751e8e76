"""Sec. IV.B of the report: Eqs. 11 and 14, the describing function (Fig. 14), Fig. 15.

The section goes on with the limit cycle three ways (:mod:`.limit_cycle`) and the
continuation to the Hopf point (:mod:`.continuation`).
"""

from __future__ import annotations

from ..context import BuildContext
from ..document import Report
from ..figures import styled
from .continuation import continuation_subsection
from .formatting import add_figure
from .limit_cycle import limit_cycle_subsection

__all__ = ["describing_function_section"]


def describing_function_section(rep: Report, ctx: BuildContext) -> dict:
    """Sec. IV.B: Eqs. 11 and 14 from sympy, Figs. 14 and 15, the cycle three ways, Hopf."""
    d, an = ctx.derivation, ctx.analysis
    rep.section(
        "IV.B Describing function",
        "Eq. 11 and its split into linear and nonlinear parts (Eq. 14) are derived here with "
        "sympy from Kane's equations (Eq. 2), Eq. 4, Eq. 6 and Eq. 13, not typed in; n is the "
        "number of canopies (the paper's 2).",
    )
    rep.equation(d["eq11"], "Eq. 11 (derived; pinned sign of the C_Nα̇ term)")
    rep.paragraph(
        "The printed Eq. 11 has +C_Nα̇ θ̇: with a positive C_Nα̇ (Table 2's) that damps the swing "
        "and removes the limit cycle (erratum E7). Substituting Eq. 6 and Eq. 13 and keeping "
        "the full sin θ:"
    )
    eq14 = d["eq14"]
    rep.equation(eq14["linear"], "Eq. 14, linear part: θ̈ + b θ̇ + k1 θ")
    rep.equation(eq14["nonlinear"], "Eq. 14, nonlinear part (full sin θ)")
    rep.equation(eq14["nonlinear_cubic"], "Eq. 14, nonlinear part with sin θ at cubic order")
    co = an.coefficients
    rep.paragraph(
        f"The derived linear stiffness has −n q S C_Nα/(2 m_C L) where the paper prints "
        f"+q S C_Nα/(m_C L) (erratum E11): the unstable C_N weakens the restoring moment. For "
        f"the identified parameters, b = {co.b:.4g} 1/s ({_origin_text(co.b, co.k1)}) and "
        f"k1 = {co.k1:.4g} 1/s². The nonlinear part is passed through Eqs. "
        "15-18 numerically to get N(A, ω); G(s) = 1/(s² + b s + k1).",
    )
    df = an.describing_function
    with styled():
        plotted = df.plot(title="Describing function: G(jω) and −1/N(A, ω)")
        _legend_every_marker(plotted)
    add_figure(
        rep,
        plotted,
        "fig14_describing_function",
        f"Fig. 14. Nyquist picture of Eq. 10: G(jω) (black, frequency marks in rad/s) and the "
        f"loci −1/N(A, ω) over ω for the {len(df.A)} plotted amplitudes A = "
        f"{float(df.A.min()):g}–{float(df.A.max()):g} rad (colour bar). Of the many crossings "
        f"only the one with matched frequency, where a fixed-ω locus (dashed) passes through "
        f"its own G(jω) square, is a limit-cycle prediction: A = {df.amplitude_rad:.4f} rad, "
        f"ω = {df.omega_rad_s:.4f} rad/s (red star; {'stable' if df.stable else 'unstable'} "
        f"by Loeb's criterion), found by harmonic balance in the search box A = "
        f"{df.A_range[0]:g}–{df.A_range[1]:g} rad, ω = {df.omega_range[0]:.3g}–"
        f"{df.omega_range[1]:.3g} rad/s.",
    )
    df_rows = []
    for kind, sols in (
        ("numeric N (full sin θ)", df.solutions),
        ("closed form (sin θ at cubic order)", df.analytic),
    ):
        for s in sols:
            df_rows.append(
                {
                    "describing function": kind,
                    "amplitude [rad]": s.amplitude_rad,
                    "ω [rad/s]": s.omega_rad_s,
                    "period [s]": s.period_s,
                    "stable (Loeb)": s.stable,
                }
            )
    rep.table(
        df_rows,
        "describing_function",
        "Matched-frequency solutions of G(jω) N(A, ω) + 1 = 0 (Eq. 9).",
        "{:.5g}",
    )
    h = an.harmonics
    with styled():
        ax = h.plot()
    add_figure(
        rep,
        ax,
        "fig15_dft",
        f"Fig. 15. Discrete Fourier transform of the full model's θ over the second half of a "
        f"900-s simulation (the settled cycle). Fundamental {h.fundamental_hz:.5f} Hz, third "
        f"harmonic {h.third_hz:.5f} Hz at {h.third_amplitude_rad / h.fundamental_amplitude_rad:.1%}"
        f" of the fundamental; the second harmonic "
        f"{'is present' if h.second_detected else 'is absent (the cycle is odd-symmetric)'}. "
        "The describing function keeps only the fundamental.",
    )
    harm = h.to_dict()
    rep.table(
        [
            {
                "harmonic": k.replace("_hz", ""),
                "frequency [Hz]": harm[k],
                "amplitude [rad]": harm[k.replace("_hz", "_amplitude_rad")],
            }
            for k in ("fundamental_hz", "second_hz", "third_hz")
        ],
        "harmonics_fig15",
        "Harmonics of θ (Fig. 15).",
        "{:.5g}",
    )
    numbers = {"describing_function": df.to_dict(), "harmonics": harm, "coefficients": co.as_dict()}
    numbers.update(limit_cycle_subsection(rep, an))
    numbers.update(continuation_subsection(rep, ctx))
    return numbers


def _origin_text(b: float, k1: float) -> str:
    """What the linear part θ̈ + b θ̇ + k1 θ says about the origin."""
    if k1 <= 0:
        return "k1 ≤ 0: the origin is a saddle of the linear part"
    kind = "focus" if b * b < 4 * k1 else "node"
    if b < 0:
        return f"negative: the origin is an unstable {kind} that feeds the cycle"
    if b > 0:
        return f"positive: the origin is a stable {kind}"
    return "zero: the linear part is undamped"


def _legend_every_marker(plotted):
    """Legend entries for the markers the describing-function plot draws unlabelled."""
    ax = plotted.axes.flat[0]
    ax.plot([], [], "ko", ms=4, label="frequency marks on G(jω)")
    ax.plot([], [], "s", color="0.75", mec="k", ms=6, label="G(jω) at each dashed locus' ω")
    ax.legend(fontsize=7, loc="best")
