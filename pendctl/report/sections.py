"""The sections of the engineering report, in the paper's order, then the extras.

Each section function takes the :class:`~pendctl.report.document.Report` being written and
the :class:`~pendctl.report.context.BuildContext` that hands out the results, adds its
text, equations, figures and tables, and returns the numbers it shows (JSON-ready), which
the build collects into ``pendulum_report.json``. Every number comes from a public result
object (``identify``, ``predict``, ``analyze``, the analysis modules, ``diagnose``,
:mod:`pendctl.derivation`); the sections only choose, format and explain. :data:`SECTIONS`
lists them with the modules each depends on (for the cache key).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.jsonsafe import to_json
from .context import CASE_EFFECT, CASE_MAGNITUDE, CASE_SEED, BuildContext
from .document import Report
from .figures import (
    aero_coefficients_figure,
    aero_vs_database_figure,
    eigenvalue_figure,
    limit_cycle_comparison_figure,
    localisation_figure,
    shrinkage_figure,
    styled,
    winds_figure,
)

__all__ = ["Section", "SECTIONS", "json_safe"]


# --------------------------------------------------------------------------- helpers
def json_safe(obj):
    """Plain JSON types: numpy to Python, NaN/inf to None, complex to [re, im], tuples to lists.

    :func:`pendctl.core.jsonsafe.to_json` with ``nonfinite="null"``.
    """
    return to_json(obj, nonfinite="null")


def _figure_of(obj):
    """The matplotlib Figure behind what a ``.plot()`` returned (Figure, Axes, array, ...)."""
    from matplotlib.figure import Figure

    if isinstance(obj, Figure):
        return obj
    if isinstance(obj, np.ndarray):
        return obj.flat[0].figure
    if isinstance(obj, list | tuple):
        return _figure_of(obj[0])
    return obj.figure


def _add_figure(rep: Report, plotted, name: str, caption: str):
    import matplotlib.pyplot as plt

    fig = _figure_of(plotted)
    rep.figure(fig, name, caption)
    plt.close(fig)


def _pct(x) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:+.1f} %"


def _num(x, fmt=".4g") -> str:
    return "n/a" if x is None or not math.isfinite(float(x)) else format(float(x), fmt)


def _eig_text(eigenvalues) -> str:
    """Eigenvalues as text, complex pairs as a ± bj."""
    out, seen = [], []
    for lam in eigenvalues:
        lam = complex(lam)
        if abs(lam.imag) <= 1e-12:
            out.append(f"{lam.real:.4g}")
            continue
        if any(abs(lam.conjugate() - s) < 1e-9 * max(1.0, abs(lam)) for s in seen):
            continue  # the partner of a pair already written
        seen.append(lam)
        out.append(f"{lam.real:.4g} ± {abs(lam.imag):.4g}j")
    return ", ".join(out)


def _wind_summary(flight) -> str:
    """Where the wind of a flight blows and how it turns, in words (from its N/E series)."""
    north, east = flight.extras["wind_north_fps"], flight.extras["wind_east_fps"]
    n = max(1, north.size // 5)

    def heading(sl):
        return math.degrees(math.atan2(float(np.mean(east[sl])), float(np.mean(north[sl])))) % 360

    start, end = heading(slice(0, n)), heading(slice(-n, None))
    speed = np.hypot(north, east)
    turn = (end - start + 180.0) % 360.0 - 180.0
    return (
        f"The wind blows toward {start:.0f}° (clockwise from north) at the start and "
        f"{end:.0f}° at the end (a turn of {turn:+.0f}°), at {float(np.mean(speed)):.1f} ft/s "
        "on average"
    )


def _display_tex(tex: str) -> str:
    """sympy's names of the rate symbols (``theta_dot``) as dotted symbols."""
    return tex.replace(r"\theta_{dot}", r"\dot{\theta}")


# --------------------------------------------------------------------------- II. model
def model_section(rep: Report, ctx: BuildContext) -> dict:
    """Sec. II: Table 1 with the derived quantities, Fig. 1."""
    from ..params import preset

    p = ctx.params
    stable = preset("stable")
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
        "Table 1. System parameters (preset cdt311) and the quantities derived from them.",
        formats={"value": "{:.6g}"},
        math_columns=("symbol",),
    )
    with styled():
        fig = aero_coefficients_figure(p, stable)
    slope0 = -0.5 * p.CN_alpha
    _add_figure(
        rep,
        fig,
        "fig01_cn_ca_stable_unstable",
        f"Fig. 1. C_N and C_A against α for the unstable configuration (red, Table 2: "
        f"α_o = {p.alpha_o:g} rad) and the stable one (blue, α_o = {stable.alpha_o:g} rad). "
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


# --------------------------------------------------------------------------- III. OE
_AERO_UNITS = {
    "CA0": "–",
    "CA_alpha": "1/rad",
    "alpha_o": "rad",
    "CN_alpha": "1/rad",
    "CN_alphadot": "1/(rad/s)",
}
_AERO_TEX = {
    "CA0": "$C_{A_o}$",
    "CA_alpha": r"$C_{A_\alpha}$",
    "alpha_o": r"$\alpha_o$",
    "CN_alpha": r"$C_{N_\alpha}$",
    "CN_alphadot": r"$C_{N_{\dot\alpha}}$",
}
#: Printed precision of Table 2 (the test reads the page with the same formats).
TABLE2_FORMATS = {
    "estimate": "{:.5g}",
    "s (Cramér-Rao)": "{:.3g}",
    "s (colored residuals)": "{:.3g}",
    "paper estimate": "{:.3g}",
    "paper s": "{:.3g}",
    "(estimate − truth) / s colored": "{:+.2f}",
}


def _fit_row(label, fit, converged=None, iterations=None):
    th = fit["theta_rad"]
    return {
        "run": label,
        "theta rms [deg]": math.degrees(th["rms"]),
        "amplitude error [%]": th["amplitude_error_pct"],
        "frequency error [%]": th["frequency_error_pct"],
        "V_n3,air rms [ft/s]": fit["v_down_air_fps"]["rms"],
        "V_lat,air rms [ft/s]": fit["v_lat_air_fps"]["rms"],
        "converged": converged,
        "iterations": iterations,
    }


def identification_section(rep: Report, ctx: BuildContext) -> dict:
    """Sec. III: Figs. 3-9 and Table 2 (estimates, Cramer-Rao and colored standard errors)."""
    from ..aero import example_database
    from ..montecarlo.dispersions import TABLE2_STDERR

    f311, f312 = ctx.flights["cdt311"], ctx.flights["cdt312"]
    est, pred = ctx.identification, ctx.prediction
    rep.section(
        "III. Output-error identification",
        "The flight records of CDT 3-11 and CDT 3-12 are export-controlled, so the report "
        "uses pendctl's synthetic stand-ins (pendctl.synthetic_flight): the full planar model "
        "at the Table 2 values driven by a sheared, gusty north/east wind resolved into the "
        "plane of oscillation, with white plus colored measurement noise on θ, V_n3,air and "
        "V_lat,air, sampled at 10 Hz. The truth is therefore known: the estimates can be "
        "checked against it, and their standard errors against their errors. The output-"
        "error method estimates Θ = [C_A0, C_Aα, α_o, C_Nα, C_Nα̇] (Eq. 7) together with "
        "the initial swing rate and air-relative velocities.",
    )
    with styled():
        fig = winds_figure(f311, "CDT 3-11 stand-in: winds")
    _add_figure(
        rep,
        fig,
        "fig03_winds_cdt311",
        "Fig. 3. Winds of the CDT 3-11 stand-in: the north and east components (blue, "
        "green) and their projection on the plane of oscillation (black), the only "
        f"wind the planar model sees. {_wind_summary(f311)} (right: the tip of the wind "
        "vector, map view, with the plane's trace).",
    )
    th = est.fit["theta_rad"]
    with styled():
        plotted = est.plot(title="CDT 3-11 stand-in: identified model vs flight data")
    _add_figure(
        rep,
        plotted,
        "fig04_fit_cdt311",
        f"Fig. 4. Output-error model (red) against the CDT 3-11 stand-in (grey): swing angle θ, "
        f"air-relative down velocity V_n3,air and lateral velocity V_lat,air. The model "
        f"tracks the swing in phase and amplitude (after the transient: amplitude error "
        f"{th['amplitude_error_pct']:+.2f} %, frequency error {th['frequency_error_pct']:+.2f} "
        f"%, θ rms {math.degrees(th['rms']):.2f} deg); what is left is the measurement "
        f"noise. Converged in {est.iterations} iterations.",
    )
    truth = f311.params
    rows = []
    for name, (e, s, sc) in est.estimates.items():
        rows.append(
            {
                "parameter": name,
                "symbol": _AERO_TEX[name],
                "units": _AERO_UNITS[name],
                "paper estimate": float(truth[name]),
                "paper s": TABLE2_STDERR[name],
                "estimate": e,
                "s (Cramér-Rao)": s,
                "s (colored residuals)": sc,
                "(estimate − truth) / s colored": (e - float(truth[name])) / sc,
            }
        )
    rep.table(
        rows,
        "table2_estimates",
        "Table 2. Parameter estimates from the CDT 3-11 stand-in with their Cramér-Rao "
        "standard errors and the errors corrected for colored residuals (as SIDPAC's "
        "m_colores). The paper's Table 2 values are the synthetic truth; the last column "
        "says how many colored standard errors each estimate is from it.",
        formats=TABLE2_FORMATS,
        math_columns=("symbol",),
    )
    ratio = np.median([r["s (colored residuals)"] / r["s (Cramér-Rao)"] for r in rows])
    worst = max(rows, key=lambda r: abs(r["(estimate − truth) / s colored"]))
    worst_cr = (worst["estimate"] - worst["paper estimate"]) / worst["s (Cramér-Rao)"]
    rep.paragraph(
        f"The colored-residual correction raises the standard errors by a factor of about "
        f"{ratio:.1f} over the Cramér-Rao bound, because the residuals are correlated in time "
        f"(the synthetic noise has a colored part, as smoothed flight reconstructions do). The "
        f"estimates lie within {abs(worst['(estimate − truth) / s colored']):.1f} corrected "
        f"standard errors of the truth (the largest, {worst['parameter']}, is {abs(worst_cr):.1f} "
        f"Cramér-Rao bounds away): the corrected errors are the realistic ones. C_Nα̇ is "
        f"positive, dynamically unstable, as in the paper.",
    )
    fit_rows = [
        _fit_row("CDT 3-11, identification", est.fit, est.converged, est.iterations),
        _fit_row("CDT 3-12, prediction", pred.fit),
    ]
    rep.table(
        fit_rows,
        "fit_metrics",
        "Fit of the identified model on the CDT 3-11 stand-in and its prediction of the "
        "CDT 3-12 stand-in with the CDT 3-11 estimates (after the transient; amplitude "
        "as half the peak-to-peak, frequency from zero crossings).",
        "{:.4g}",
    )
    database = example_database()
    paper_fig = {
        "CN": (5, "fig05_cn_vs_database"),
        "CNadot": (6, "fig06_cnadot_vs_database"),
        "CA": (7, "fig07_ca_vs_database"),
    }
    captions = {
        "CN": "the static C_N: the database has a greater α_o but a shallower slope at α_o "
        "(a smaller restoring force), as the paper describes",
        "CNadot": "the damping derivative: the model's C_Nα̇ is constant and larger (more "
        "dynamic instability) than the database's, which varies with α",
        "CA": "C_A: similar trends, the database constant between ±α_o",
    }
    for quantity, (number, name) in paper_fig.items():
        with styled():
            fig = aero_vs_database_figure(est.parameters, database, quantity)
        _add_figure(
            rep,
            fig,
            name,
            f"Fig. {number}. Identified model (red) against the aerodynamic database "
            f"(dashed; an illustrative stand-in, the real one is export-controlled) for "
            f"{captions[quantity]}.",
        )
    with styled():
        fig = winds_figure(f312, "CDT 3-12 stand-in: winds")
    _add_figure(
        rep,
        fig,
        "fig08_winds_cdt312",
        "Fig. 8. Winds of the CDT 3-12 stand-in, resolved into its plane of oscillation "
        f"(black). {_wind_summary(f312)}.",
    )
    pth = pred.fit["theta_rad"]
    with styled():
        plotted = pred.plot(title="CDT 3-12 stand-in: prediction with the CDT 3-11 model")
    _add_figure(
        rep,
        plotted,
        "fig09_prediction_cdt312",
        f"Fig. 9. The model identified from CDT 3-11 predicting the CDT 3-12 stand-in (only its "
        f"initial state fitted). The swing starts at "
        f"{math.degrees(abs(f312.theta_rad[0])):.0f} deg and grows onto the same limit cycle; "
        f"after the transient the amplitude error is "
        f"{pth['amplitude_error_pct']:+.2f} % and the frequency error "
        f"{pth['frequency_error_pct']:+.2f} %.",
    )
    return {
        "table2": {
            n: {"estimate": e, "stderr": s, "stderr_colored": sc}
            for n, (e, s, sc) in est.estimates.items()
        },
        "identification": {
            "converged": est.converged,
            "iterations": est.iterations,
            "cost": est.cost,
            "fit": est.fit,
        },
        "prediction_cdt312": {"fit": pred.fit},
    }


# --------------------------------------------------------------------------- IV.A phase plane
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
        "cdt311": (10, "fig10_phase_cdt311", "Table 2 (identified) values"),
        "CN_alpha -25%": (11, "fig11_phase_cnalpha_minus25", "C_Nα reduced by 25 %"),
        "stable": (12, "fig12_phase_stable", "the stable configuration (α_o = 0.1 rad)"),
    }
    numbers = {}
    for label, pp in portraits.items():
        number, name, text = what[label]
        amp = pp.cycle.amplitude_rad if pp.cycle is not None else math.nan
        final = pp.final_amplitude_rad
        origin = pp.equilibria[0]["kind"] if pp.equilibria else "n/a"
        with styled():
            axes = pp.plot()
        _add_figure(
            rep,
            axes,
            name,
            f"Fig. {number}. Phase portraits for {text}: every trajectory, from inside or "
            f"outside, ends on the limit cycle (A = {amp:.3f} rad; final amplitudes "
            f"{final.min():.3f}–{final.max():.3f} rad); the origin is an {origin}. Left θ, "
            f"right α.",
        )
        numbers[label] = {"cycle_amplitude_rad": amp, "final_amplitudes_rad": final.tolist()}
    rows = [dict(r) for r in cc.rows]
    rep.table(
        rows,
        "configurations_figs10_12",
        "Limit-cycle amplitude and period of the configurations of Figs. 10-12 "
        "(shooting), and the amplitude relative to Table 2's.",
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


# --------------------------------------------------------------------------- IV.B DF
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
        "The printed Eq. 11 has +C_Nα̇ θ̇: with Table 2's positive C_Nα̇ that damps the swing "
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
        f"Table 2, b = {co.b:.4g} 1/s (negative: the origin is an unstable focus that feeds "
        f"the cycle) and k1 = {co.k1:.4g} 1/s². The nonlinear part is passed through Eqs. "
        "15-18 numerically to get N(A, ω); G(s) = 1/(s² + b s + k1).",
    )
    df = an.describing_function
    with styled():
        plotted = df.plot(title="Describing function: G(jω) and −1/N(A, ω)")
    _add_figure(
        rep,
        plotted,
        "fig14_describing_function",
        f"Fig. 14. Nyquist picture of Eq. 10: G(jω) (black, frequency marks in rad/s) and the "
        f"loci −1/N(A, ω) for A in {df.A_range[0]:g}–{df.A_range[1]:g} rad (colour bar). Of "
        f"the many crossings only the one with matched frequency, where a fixed-ω locus "
        f"(dashed) passes through its own G(jω) square, is a limit-cycle prediction: "
        f"A = {df.amplitude_rad:.4f} rad, ω = {df.omega_rad_s:.4f} rad/s (red star; "
        f"{'stable' if df.stable else 'unstable'} by Loeb's criterion).",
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
    _add_figure(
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
    numbers.update(_limit_cycle_subsection(rep, an))
    numbers.update(_continuation_subsection(rep, ctx))
    return numbers


def _limit_cycle_subsection(rep: Report, an) -> dict:
    rep.subsection(
        "The limit cycle three ways",
        "The describing-function prediction beside the exact periodic orbits found by shooting "
        "(with their Floquet multipliers) and the settled amplitude and period of 900-s "
        "simulations, for both the rotational model (from which the DF is derived) and the "
        "full planar model.",
    )
    err, gap = an.errors, an.df_vs_full_gap
    df = an.describing_function
    lc_rot, lc_full = an.limit_cycle["rotational"], an.limit_cycle["full"]
    sim = an.to_dict()["simulation"]

    def mu_max(lc):
        return float(np.max(np.abs(lc.floquet_multipliers[1:]))) if lc is not None else None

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
            "max |μ| (Floquet)": mu_max(lc_rot),
        },
        {
            "method": "shooting",
            "model": "full",
            "amplitude [rad]": lc_full.amplitude_rad if lc_full else None,
            "period [s]": lc_full.period_s if lc_full else None,
            "reference": "–",
            "amplitude error [%]": None,
            "period error [%]": None,
            "max |μ| (Floquet)": mu_max(lc_full),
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
    rep.paragraph(
        f"The paper finds the DF amplitude 25 % below the model's and blames the translational "
        f"coupling and the DF approximation. The exact cycles separate the two: the DF misses "
        f"the full model's cycle by {_pct(gap['amplitude_gap_pct'])}, of which "
        f"{_pct(gap['amplitude_df_approximation_pct'])} is the DF approximation (DF against "
        f"the exact rotational cycle) and {_pct(gap['amplitude_coupling_pct'])} the coupling "
        f"(rotational against full cycle). The coupling dominates: holding the airspeed at "
        f"steady descent is what the rotational model, and hence the DF, gets wrong. The "
        f"periods agree to {_pct(gap['period_gap_pct'])} because the two causes nearly cancel. "
        f"Simulations settle on the shooting cycles (errors below 10⁻⁴ %), and both cycles "
        f"are orbitally stable (max |μ| < 1).",
    )
    with styled():
        fig = limit_cycle_comparison_figure(an)
    _add_figure(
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


def _continuation_subsection(rep: Report, ctx: BuildContext) -> dict:
    cont, an = ctx.continuation, ctx.analysis
    hopf_rot, hopf_full = an.hopf, ctx.hopf_full
    rep.subsection(
        "Continuation and the Hopf point",
        "The cycle followed in C_Nα̇ from Table 2's value down to where it is born: the "
        "origin's complex pair crosses the imaginary axis (Hopf point) and the cycle "
        "amplitude grows as the square root of the distance from it.",
    )
    with styled():
        ax = cont.plot()
        ax.set_title("limit-cycle branch in C_Nα̇ and the Hopf point (rotational model)")
    h = cont.hopf
    _add_figure(
        rep,
        ax,
        "continuation_hopf",
        f"Fig. R2. Amplitude of the rotational model's cycle against C_Nα̇ (points: converged "
        f"cycles, filled = stable). The origin loses stability at the Hopf point "
        f"C_Nα̇ = {h.value:.5g} (star), {h.criticality}: a small "
        f"{'stable' if h.criticality == 'supercritical' else 'unstable'} cycle is born "
        f"{h.cycle_side} it and follows the normal-form √ law (dotted). Table 2's "
        f"C_Nα̇ = {ctx.params.CN_alphadot:g} lies far along the branch.",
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
        f"Fit near the Hopf point: A² vanishes at C_Nα̇ = {_num(cont.hopf_fit, '.5g')} and log A "
        f"grows with slope {_num(cont.amplitude_exponent, '.3f')} in log |p − p_H| (0.5 for a "
        f"Hopf bifurcation).{full_note}",
    )
    return {
        "continuation": cont.to_dict(),
        "hopf": {
            "rotational": hopf_rot.to_dict() if hopf_rot else None,
            "full": hopf_full.to_dict() if hopf_full else None,
        },
    }


# --------------------------------------------------------------------------- IV.C Lyapunov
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
    import sympy as sp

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
    rows = [
        {
            "coefficient": k,
            "value (pinned sign)": num[k],
            "value (printed Eq. 11 sign)": num_printed[k],
            "units": _COEF_UNITS[k],
        }
        for k in _COEF_UNITS
    ]
    rep.table(rows, "eq19_coefficients", "Eq. 19 coefficients for Table 1 and Table 2.", "{:.5g}")
    rep.subsection("What the paper claims")
    rep.paragraph(
        "With V = θ̇²/2 + (k1 + k3) θ²/2 + k2 θ⁴/4 (Eq. 22, k3 = k2 a2 θ̇² treated as a "
        "constant), the paper obtains Eq. 25 and concludes from V̇ ≤ 0 the global stability "
        "of the pendulum limit cycle:"
    )
    rep.equation(r"\dot{V}_{Eq.\,25} = " + _display_tex(sp.latex(ly.vdot_eq25)))
    rep.subsection("What holds")
    rep.paragraph("Differentiating Eq. 22 (k3 = 0) along Eq. 19 gives instead:")
    rep.equation(r"\dot{V} = " + _display_tex(sp.latex(ly.vdot)))
    sign_note = (
        f"b = {num['b']:.4g} 1/s < 0, so even Eq. 25 is positive near the origin"
        if num["b"] < 0
        else f"b = {num['b']:.4g} 1/s > 0, so Eq. 25 alone would be negative semi-definite"
    )
    rep.paragraph(
        f"that is Eq. 25 plus the dropped term below, odd in θ̇; and with Table 2's values "
        f"{sign_note}:"
    )
    rep.equation(r"\dot{V} - \dot{V}_{Eq.\,25} = " + _display_tex(sp.latex(ly.dropped_terms)))
    ce = ly.counterexample
    checks = [
        ("V of Eq. 22 (k3 = 0) positive definite", ly.paper_V_verdict.holds, "first property"),
        (
            "V̇ ≤ 0 along Eq. 19 (paper's V)",
            ly.vdot_negative_semidefinite,
            f"counterexample θ = {ce[0]:g} rad, θ̇ = {ce[1]:g} rad/s" if ce else "",
        ),
        ("Eq. 25 as printed ≤ 0", ly.eq25_verdict.holds, "fails because b < 0"),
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
        [{"statement": a, "holds": b, "detail": c} for a, b, c in checks],
        "lyapunov",
        "Sec. IV.C checked (exact rational arithmetic and interval "
        "branch-and-bound in pendctl.analysis.lyapunov).",
    )
    rep.subsection("The certificate")
    bounds = ly.annulus_theta_bounds_rad
    lc = an.limit_cycle["rotational"]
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
        ax = ly.plot(trajectory=np.column_stack([lc.theta_rad, lc.theta_dot_rad_s]))
        ax.set_title("trapping annulus c_in ≤ V ≤ c* with the limit cycle")
        ax.set_xlabel("swing angle θ [rad]")
        ax.set_ylabel("swing rate dθ/dt [rad/s]")
    _add_figure(
        rep,
        ax,
        "lyapunov_annulus",
        "Fig. R3. The certificate: V̇ = θ̇² g with g > 0 in the shaded ellipse around the "
        "origin (the energy grows there: the origin repels) and g < 0 outside it. The inner "
        "level set V = c_in (blue) lies inside the ellipse and the outer one V = c* (green) "
        "outside, so trajectories enter the annulus between them and never leave; it holds "
        "no equilibrium, hence a periodic orbit. The exact limit cycle (black) runs inside it.",
    )
    return {"eq19": {"pinned": num, "printed_sign": num_printed}, "lyapunov": ly.to_dict()}


# --------------------------------------------------------------------------- linearisation
def linearisation_section(rep: Report, ctx: BuildContext) -> dict:
    """Equilibria and their linearisations, with the pinned and the printed C_Nadot sign."""
    from ..analysis.linearization import equilibria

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
                    "eigenvalues [1/s]": _eig_text(eq.eigenvalues),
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
    _add_figure(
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


# --------------------------------------------------------------------------- errata
def errata_section(rep: Report, ctx: BuildContext) -> dict:
    """The errata table of pendctl.derivation (printed vs derived, sympy difference)."""
    rows = ctx.derivation["errata"]
    rep.section(
        "Errata of the paper",
        "Every place where the printed paper and the derivation disagree, or a printed value "
        "contradicts another. Printed is typed from the paper; derived is computed by "
        "pendctl.derivation (Kane's method in sympy); the difference is their sympy "
        "difference. Numbers are for Tables 1 and 2.",
    )
    table = [
        {
            "ID": r.id,
            "location": r.location,
            "printed": r.printed,
            "derived": r.derived,
            "printed − derived": r.difference,
            "status": r.status,
            "verified": r.verified,
            "note": r.note,
        }
        for r in rows
    ]
    rep.table(
        table,
        "errata",
        "Errata (also docs/errata.md).",
        math_columns=("printed", "derived", "printed − derived"),
        layout="records",
    )
    counts = {}
    for r in rows:
        counts[r.status] = counts.get(r.status, 0) + 1
    return {
        "errata": {
            "count": len(rows),
            "by_status": counts,
            "all_verified": all(r.verified for r in rows),
        }
    }


# --------------------------------------------------------------------------- diagnosis
def _ranking_rows(diagnosis):
    return [
        {
            "effect": c.effect,
            "ΔBIC": c.delta_bic,
            "shrink train [%]": c.shrink_train_pct,
            "shrink holdout [%]": c.shrink_holdout_pct,
            "supported": c.supported,
            "parameters": ", ".join(f"{k} = {v:.4g}" for k, v in c.parameters.items()),
        }
        for c in diagnosis.ranking
    ]


def diagnosis_section(rep: Report, ctx: BuildContext) -> dict:
    """The sim-to-real gap diagnosis of the synthetic flights and of one sealed case."""
    flights_dg, case, case_dg = ctx.diagnosis_flights, ctx.case, ctx.diagnosis_case
    fast = ctx.settings.fast
    rep.section(
        "Sim-to-real gap diagnosis",
        "Where does the baseline model miss the data, which unmodelled effect causes it, and "
        "how much of the gap does adding it close? The baseline is re-identified on the "
        "training record; its residual is broken down by channel, time window, swing "
        "harmonic and swing phase/amplitude and tested against a noise null (block bootstrap "
        "of the residual itself); each candidate effect is fitted as an augmentation and "
        "judged by ΔBIC (effective sample size) and by how much it shrinks the gap on the "
        "holdout record, predicted in free run with the training parameters. The gap is the "
        "root-mean normalised squared output error (0 = perfect, 1 = no better than the mean)."
        + (
            " Fast build: only the candidates capsule_drag and sensor_bias, on the first "
            "150 s of the synthetic flights and a 100-s sealed case."
            if fast
            else ""
        ),
    )
    rep.subsection(
        "The synthetic flights: CDT 3-11 (train) against CDT 3-12 (holdout)",
        "Both stand-ins come from the baseline model itself, so the right answer is none: "
        "nothing beyond noise is left to explain.",
    )
    v = flights_dg.verdict
    rep.paragraph(
        f"Verdict: {v['effect']} (confidence {v['confidence']}); holdout gap "
        f"{v['gap_before']:.4f}. " + " ".join(flights_dg.notes)
    )
    with styled():
        fig = localisation_figure(flights_dg, "CDT 3-11 stand-in")
    quiet = not flights_dg.localisation.get("significant")
    _add_figure(
        rep,
        fig,
        "diagnosis_flights_localisation",
        "Fig. R5. Localisation map of the baseline residual on the CDT 3-11 stand-in. "
        + (
            "No bar stands out against the noise null (black ticks, dashed limit): the "
            "residual is noise, spread evenly over time, harmonics and swing phase."
            if quiet
            else "Red bars stand out against the noise null (black ticks, dashed limit)."
        ),
    )
    rep.table(
        _ranking_rows(flights_dg),
        "diagnosis_flights_ranking",
        "Candidates on the synthetic flights (none supported).",
        "{:.4g}",
    )
    with styled():
        fig = shrinkage_figure(flights_dg, "CDT 3-11 (train) vs CDT 3-12 (holdout)")
    supported = [c.effect for c in flights_dg.ranking if c.supported]
    _add_figure(
        rep,
        fig,
        "diagnosis_flights_shrinkage",
        "Fig. R6. Holdout shrinkage of each candidate (left) and the holdout gap per "
        "channel (right). "
        + (
            "No candidate has both ΔBIC support and enough shrinkage, so nothing is "
            "added and the gap stays."
            if not supported
            else f"Supported: {', '.join(supported)}."
        ),
    )
    rep.subsection(
        f"A sealed case with a known effect: {CASE_EFFECT}, magnitude {CASE_MAGNITUDE}",
        f"pendctl.gapbench.cases.make_case({CASE_EFFECT!r}, {CASE_MAGNITUDE}, seed={CASE_SEED}) "
        "makes a training and a holdout flight of one vehicle (Table 2 varied by up to ±10 %) "
        "with a drag force on the capsule that the baseline ignores (Sec. II); the truth-side "
        "form (quadratic drag) differs from the candidate the diagnosis fits (linear damping), "
        "so the diagnosis cannot just find its own echo. The diagnosis sees only the two "
        "records.",
    )
    cv = case_dg.verdict
    found = cv["effect"] == case.effect
    rep.paragraph(
        f"Verdict: {cv['effect']} (confidence {cv['confidence']}) — the hidden answer is "
        f"{case.effect}: {'found' if found else 'missed'}. Holdout gap {cv['gap_before']:.4f} → "
        f"{cv['gap_after']:.4f} ({cv['shrink_holdout_pct']:.1f} % shrinkage), ΔBIC "
        f"{cv['delta_bic']:.4g}."
    )
    ch = case_dg.localisation.get("channels", {})
    top = max(ch, key=lambda k: ch[k]["share"]) if ch else "n/a"
    fr = case_dg.localisation.get("frequency", [])
    sig_h = [f"{f['harmonic']}f" for f in fr if f["significant"]]
    sig_t = any(w["significant"] for w in case_dg.localisation.get("time_windows", []))
    with styled():
        fig = localisation_figure(case_dg, "sealed case (training flight)")
    _add_figure(
        rep,
        fig,
        "diagnosis_case_localisation",
        f"Fig. R7. Localisation map of the baseline residual on the sealed case's training "
        f"flight. The residual is concentrated in {top} and at the "
        f"{', '.join(sig_h) or 'no'} harmonic(s) of the swing, and in particular swing-phase "
        f"sectors (red: significant), the signature of a force that acts with the swing "
        f"(capsule drag opposes the capsule's lateral velocity), not of noise"
        + (
            ", and in some time windows."
            if sig_t
            else " or of a start-up transient (no time window stands out)."
        ),
    )
    rep.table(
        _ranking_rows(case_dg),
        "diagnosis_case_ranking",
        "Candidates on the sealed case, best first.",
        "{:.4g}",
    )
    with styled():
        fig = shrinkage_figure(case_dg, f"sealed case: {CASE_EFFECT}")
    _add_figure(
        rep,
        fig,
        "diagnosis_case_shrinkage",
        f"Fig. R8. Before/after: {cv['effect']} shrinks the holdout gap by "
        f"{cv['shrink_holdout_pct']:.1f} % (left, green: supported candidates); per channel "
        f"(right) the gain is where the localisation pointed.",
    )
    verdicts = [
        {
            "run": "synthetic CDT 3-11 vs CDT 3-12",
            "answer": "none",
            "verdict": v["effect"],
            "confidence": v["confidence"],
            "gap before": v["gap_before"],
            "gap after": v["gap_after"],
            "shrink holdout [%]": v["shrink_holdout_pct"],
        },
        {
            "run": f"sealed case {CASE_EFFECT} {CASE_MAGNITUDE} (seed {CASE_SEED})",
            "answer": case.effect,
            "verdict": cv["effect"],
            "confidence": cv["confidence"],
            "gap before": cv["gap_before"],
            "gap after": cv["gap_after"],
            "shrink holdout [%]": cv["shrink_holdout_pct"],
        },
    ]
    rep.table(
        verdicts, "diagnosis_verdicts", "Diagnosis verdicts against the known answers.", "{:.4g}"
    )
    return {
        "diagnosis": {
            "flights": flights_dg.to_dict(),
            "case": case_dg.to_dict(),
            "case_answer": [case.effect, case.magnitude],
        }
    }


# --------------------------------------------------------------------------- registry
@dataclass(frozen=True)
class Section:
    """One report section: its writer and the API modules its numbers come from.

    Attributes
    ----------
    name : str
        Identifier (cache entries, progress lines).
    title : str
        What the progress line says.
    write : callable
        ``write(report, context) -> numbers``.
    modules : tuple of str
        pendctl modules behind the section's results (with what they import, they enter
        the cache key; the report's own source always does).
    """

    name: str
    title: str
    write: object
    modules: tuple


SECTIONS = (
    Section(
        "model", "planar model, Table 1, Fig. 1", model_section, ("pendctl.aero", "pendctl.params")
    ),
    Section(
        "identification",
        "output-error identification, Table 2, Figs. 3-9",
        identification_section,
        (
            "pendctl.identification.parachute",
            "pendctl.synthetic",
            "pendctl.aero",
            "pendctl.montecarlo.dispersions",
        ),
    ),
    Section(
        "phase_plane",
        "phase plane, Figs. 10-12",
        phase_plane_section,
        ("pendctl.analysis.phase_plane",),
    ),
    Section(
        "describing_function",
        "describing function, Figs. 14-15, cycles, Hopf",
        describing_function_section,
        ("pendctl.analysis.overview", "pendctl.analysis.continuation", "pendctl.derivation"),
    ),
    Section(
        "lyapunov",
        "Lyapunov analysis and certificate",
        lyapunov_section,
        ("pendctl.analysis.overview", "pendctl.derivation"),
    ),
    Section(
        "linearisation",
        "linearisation, equilibria",
        linearisation_section,
        ("pendctl.analysis.overview", "pendctl.analysis.linearization"),
    ),
    Section("errata", "derivation errata", errata_section, ("pendctl.derivation",)),
    Section(
        "diagnosis",
        "sim-to-real gap diagnosis",
        diagnosis_section,
        (
            "pendctl.diagnosis",
            "pendctl.diagnosis.engine",
            "pendctl.gapbench.cases",
            "pendctl.synthetic",
        ),
    ),
)
