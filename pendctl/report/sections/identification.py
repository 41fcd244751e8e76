"""Sec. III of the report: output-error identification, Table 2 and Figs. 3-9."""

from __future__ import annotations

import math

import numpy as np

from ..context import BuildContext
from ..document import Report
from ..figures import aero_vs_database_figure, styled, winds_figure
from .formatting import add_figure

__all__ = ["identification_section", "TABLE2_FORMATS"]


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
    """One row of the fit-metrics table from a ``fit`` dict of the identification."""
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
    _identification_figures(rep, f311, est)
    rows = _table2(rep, est, f311.params)
    _standard_errors_paragraph(rep, rows)
    _fit_table(rep, est, pred)
    _database_figures(rep, est)
    _prediction_figures(rep, f312, pred)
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


def _identification_figures(rep: Report, flight, est):
    """Figs. 3 and 4: the winds of the training flight and the identified model's fit."""
    with styled():
        fig = winds_figure(flight, "CDT 3-11 stand-in: winds")
    add_figure(
        rep,
        fig,
        "fig03_winds_cdt311",
        "Fig. 3. Winds of the CDT 3-11 stand-in: the north and east components (blue, "
        "green) and their projection on the plane of oscillation (black), the only "
        f"wind the planar model sees. {_wind_summary(flight)} (right: the tip of the wind "
        "vector, map view, with the plane's trace).",
    )
    th = est.fit["theta_rad"]
    with styled():
        plotted = est.plot(title="CDT 3-11 stand-in: identified model vs flight data")
    add_figure(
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


def _table2(rep: Report, est, truth) -> list[dict]:
    """Table 2: the estimates against the truth (the paper's values), with both errors."""
    from ...montecarlo.dispersions import TABLE2_STDERR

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
    return rows


def _standard_errors_paragraph(rep: Report, rows: list[dict]):
    """How much the colored-residual correction widens the errors, and the worst estimate."""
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


def _fit_table(rep: Report, est, pred):
    """Fit metrics of the identification and of the prediction of the holdout flight."""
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


#: Figs. 5-7: the quantity compared with the database, its figure number, name and caption.
_DATABASE_FIGURES = {
    "CN": (
        5,
        "fig05_cn_vs_database",
        "the static C_N: the database has a greater α_o but a shallower slope at α_o "
        "(a smaller restoring force), as the paper describes",
    ),
    "CNadot": (
        6,
        "fig06_cnadot_vs_database",
        "the damping derivative: the model's C_Nα̇ is constant and larger (more "
        "dynamic instability) than the database's, which varies with α",
    ),
    "CA": (7, "fig07_ca_vs_database", "C_A: similar trends, the database constant between ±α_o"),
}


def _database_figures(rep: Report, est):
    """Figs. 5-7: the identified coefficients against the aerodynamic database."""
    from ...aero import example_database

    database = example_database()
    for quantity, (number, name, caption) in _DATABASE_FIGURES.items():
        with styled():
            fig = aero_vs_database_figure(est.parameters, database, quantity)
        add_figure(
            rep,
            fig,
            name,
            f"Fig. {number}. Identified model (red) against the aerodynamic database "
            f"(dashed; an illustrative stand-in, the real one is export-controlled) for "
            f"{caption}.",
        )


def _prediction_figures(rep: Report, flight, pred):
    """Figs. 8 and 9: the winds of the holdout flight and the prediction of it."""
    with styled():
        fig = winds_figure(flight, "CDT 3-12 stand-in: winds")
    add_figure(
        rep,
        fig,
        "fig08_winds_cdt312",
        "Fig. 8. Winds of the CDT 3-12 stand-in, resolved into its plane of oscillation "
        f"(black). {_wind_summary(flight)}.",
    )
    pth = pred.fit["theta_rad"]
    with styled():
        plotted = pred.plot(title="CDT 3-12 stand-in: prediction with the CDT 3-11 model")
    add_figure(
        rep,
        plotted,
        "fig09_prediction_cdt312",
        f"Fig. 9. The model identified from CDT 3-11 predicting the CDT 3-12 stand-in (only its "
        f"initial state fitted). The swing starts at "
        f"{math.degrees(abs(flight.theta_rad[0])):.0f} deg and grows onto the same limit cycle; "
        f"after the transient the amplitude error is "
        f"{pth['amplitude_error_pct']:+.2f} % and the frequency error "
        f"{pth['frequency_error_pct']:+.2f} %.",
    )
