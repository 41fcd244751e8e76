"""Sec. III of the report: output-error identification, Table 2 and Figs. 3-9."""

from __future__ import annotations

import math

import numpy as np

from ..context import BuildContext
from ..document import Report
from ..figures import aero_vs_database_figure, fit_residual_figure, styled, winds_figure
from .formatting import add_figure

__all__ = ["identification_section", "TABLE2_FORMATS"]


def _wind_summary(flight) -> str:
    """Where the wind of a flight blows and how it turns, in words (from its N/E series)."""
    if "wind_north_fps" not in flight.extras or "wind_east_fps" not in flight.extras:
        plane = flight.wind_plane_fps
        return (
            "the record gives the wind in the plane of oscillation only (black), "
            f"{float(np.mean(plane)):+.1f} ft/s on average, from {float(np.min(plane)):+.1f} "
            f"to {float(np.max(plane)):+.1f} ft/s."
        )
    north, east = flight.extras["wind_north_fps"], flight.extras["wind_east_fps"]
    n = max(1, north.size // 5)

    def heading(sl):
        return math.degrees(math.atan2(float(np.mean(east[sl])), float(np.mean(north[sl])))) % 360

    start, end = heading(slice(0, n)), heading(slice(-n, None))
    speed = np.hypot(north, east)
    turn = (end - start + 180.0) % 360.0 - 180.0
    return (
        "the north and east components (blue, green) and their projection on the plane of "
        "oscillation (black), the only wind the planar model sees. The wind blows toward "
        f"{start:.0f}° (clockwise from north) at the start and {end:.0f}° at the end (a turn "
        f"of {turn:+.0f}°), at {float(np.mean(speed)):.1f} ft/s on average (right: the tip "
        "of the wind vector, map view, with the plane's trace)."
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
    train, holdout = ctx.train, ctx.holdout
    est, pred = ctx.identification, ctx.prediction
    rep.section("III. Output-error identification", _introduction(ctx))
    _identification_figures(rep, ctx)
    start_rows = _start_table(rep, ctx)
    stages = _convergence(rep, est)
    rows = _table2(rep, est, ctx.reference, train.name)
    _standard_errors_paragraph(rep, rows, ctx.reference)
    _fit_table(rep, est, pred, train.name, None if holdout is None else holdout.name)
    _database_figures(rep, est, train.name)
    if holdout is None:
        rep.paragraph(
            "No holdout flight was given (--holdout), so the prediction of another flight "
            "with these estimates (Figs. 8 and 9) is not shown."
        )
    else:
        _prediction_figures(rep, holdout, pred, train.name)
    return {
        "table2": {
            n: {"estimate": e, "stderr": s, "stderr_colored": sc}
            for n, (e, s, sc) in est.estimates.items()
        },
        "start": {r["parameter"]: r["start"] for r in start_rows},
        "start_source": ctx.start_description,
        "reference": ctx.reference,
        "flights": {"train": train.name, "holdout": None if holdout is None else holdout.name},
        "identification": {
            "converged": est.converged,
            "iterations": est.iterations,
            "cost": est.cost,
            "fit": est.fit,
            "stages": stages,
        },
        "prediction_cdt312": None if pred is None else {"fit": pred.fit},
    }


def _introduction(ctx: BuildContext) -> str:
    """What the section is fitted to, from the build's inputs."""
    train = ctx.train
    method = (
        "The output-error method estimates Θ = [C_A0, C_Aα, α_o, C_Nα, C_Nα̇] (Eq. 7) "
        "together with the initial swing rate and air-relative velocities, starting from "
        f"{ctx.start_description}."
    )
    if ctx.demo:
        return (
            "The flight records of CDT 3-11 and CDT 3-12 are export-controlled, so this "
            "build uses pendctl's synthetic stand-ins (pendctl.synthetic_flight): the full "
            "planar model at the cdt311 values driven by a sheared, gusty north/east wind "
            "resolved into the plane of oscillation, with white plus colored measurement "
            "noise on θ, V_n3,air and V_lat,air. The truth is therefore known: the estimates "
            "can be checked against it, and their standard errors against their errors. " + method
        )
    dt = float(np.median(np.diff(train.time_s)))
    held = (
        f" The holdout flight {ctx.holdout.name} is predicted with the estimates."
        if ctx.holdout is not None
        else " No holdout flight was given."
    )
    truth = (
        " Its sidecar records aerodynamic values, which the tables compare the estimates with."
        if ctx.reference
        else " Its sidecar records no aerodynamic values: there is no truth to compare with."
    )
    return (
        f"The training flight is {train.name}: {train.n_samples} samples every {dt:g} s, "
        f"t = {train.time_s[0]:g} to {train.time_s[-1]:g} s.{truth}{held} " + method
    )


def _start_table(rep: Report, ctx: BuildContext) -> list[dict]:
    """Where the identification started, where it ended, and the reference if known."""
    est, ref = ctx.identification, ctx.reference or {}
    rows = []
    for name, (e, _, sc) in est.estimates.items():
        s0 = float(getattr(ctx.start, name))
        r = ref.get(name)
        rows.append(
            {
                "parameter": name,
                "units": _AERO_UNITS[name],
                "start": s0,
                "estimate": e,
                "s (colored residuals)": sc,
                "sidecar value": r,
                "(start − sidecar) / s colored": None if r is None else (s0 - r) / sc,
                "(estimate − sidecar) / s colored": None if r is None else (e - r) / sc,
            }
        )
    caption = f"Start of the identification ({ctx.start_description}) and its estimates" + (
        f", against the values recorded in the sidecar of {ctx.train.name}."
        if ref
        else f"; the sidecar of {ctx.train.name} records no aerodynamic values."
    )
    rep.table(
        rows,
        "identification_start",
        caption,
        formats={
            "start": "{:.5g}",
            "estimate": "{:.5g}",
            "s (colored residuals)": "{:.3g}",
            "sidecar value": "{:.5g}",
            "(start − sidecar) / s colored": "{:+.1f}",
            "(estimate − sidecar) / s colored": "{:+.2f}",
        },
    )
    return rows


def _convergence(rep: Report, est) -> list[dict]:
    """The growing-horizon stages and the last stage's cost, iteration by iteration."""
    stages = [
        {
            "stage": k + 1,
            "window end [s]": s["t_end_s"],
            "iterations": s["iterations"],
            "model evaluations": s["model_evaluations"],
            "converged": s["converged"],
        }
        for k, s in enumerate(est.stages)
    ]
    r_changes = [h["R_change_pct"] for h in est.result.history if "R_change_pct" in h]
    tail = (
        "; over its iterations the noise covariance R changed by "
        + ", ".join(f"{c:.2g}" for c in r_changes)
        + " %"
        if r_changes
        else ""
    )
    total = sum(s["iterations"] for s in est.stages)
    status = "converged" if est.converged else f"did not converge ({est.result.message})"
    rep.table(
        stages,
        "identification_convergence",
        f"Convergence history: each stage fits a longer window from the previous stage's "
        f"estimate; the last fits the whole record and {status} after {est.iterations} "
        f"iterations{tail}; {total} iterations over the {len(stages)} stages.",
        "{:.4g}",
    )
    return stages


def _identification_figures(rep: Report, ctx: BuildContext):
    """Figs. 3 and 4: the winds of the training flight and the identified model's fit."""
    flight, est = ctx.train, ctx.identification
    with styled():
        fig = winds_figure(flight, f"{flight.name}: winds")
    add_figure(
        rep,
        fig,
        "fig03_winds_cdt311",
        f"Fig. 3. Winds of {flight.name}: {_wind_summary(flight)}",
    )
    th = est.fit["theta_rad"]
    total = sum(s["iterations"] for s in est.stages)
    status = (
        f"Converged: {total} iterations over {len(est.stages)} growing-horizon stages, "
        f"{est.iterations} on the whole record."
        if est.converged
        else f"Did not converge after {est.iterations} iterations ({est.result.message})."
    )
    with styled():
        plotted = fit_residual_figure(
            flight, est.simulated, f"{flight.name}: identified model vs flight data"
        )
    add_figure(
        rep,
        plotted,
        "fig04_fit_cdt311",
        f"Fig. 4. Output-error model (red) against {flight.name} (grey): swing angle θ, "
        f"air-relative down velocity V_n3,air and lateral velocity V_lat,air, each with its "
        f"residual (data − model) below. After the "
        f"transient the amplitude error is {th['amplitude_error_pct']:+.2f} %, the frequency "
        f"error {th['frequency_error_pct']:+.2f} % and the θ rms residual "
        f"{math.degrees(th['rms']):.2f} deg. {status}",
    )


def _table2(rep: Report, est, reference: dict | None, flight_name: str) -> list[dict]:
    """Table 2: the estimates with both errors, the paper's values and the reference."""
    from ...montecarlo.dispersions import TABLE2_STDERR
    from ...params import preset

    paper = preset("cdt311")
    rows = []
    for name, (e, s, sc) in est.estimates.items():
        ref = None if reference is None else reference.get(name)
        rows.append(
            {
                "parameter": name,
                "symbol": _AERO_TEX[name],
                "units": _AERO_UNITS[name],
                "paper estimate": float(getattr(paper, name)),
                "paper s": TABLE2_STDERR[name],
                "estimate": e,
                "s (Cramér-Rao)": s,
                "s (colored residuals)": sc,
                "(estimate − truth) / s colored": None if ref is None else (e - ref) / sc,
            }
        )
    truth = (
        "the last column says how many colored standard errors each estimate is from the "
        f"value recorded in the sidecar of {flight_name} (its truth, for a simulated flight)"
        if reference
        else f"the sidecar of {flight_name} records no truth, so the last column is empty"
    )
    rep.table(
        rows,
        "table2_estimates",
        f"Table 2. Parameter estimates from {flight_name} with their Cramér-Rao standard "
        "errors and the errors corrected for colored residuals (as SIDPAC's m_colores), "
        f"beside the paper's Table 2; {truth}.",
        formats=TABLE2_FORMATS,
        math_columns=("symbol",),
    )
    return rows


def _standard_errors_paragraph(rep: Report, rows: list[dict], reference: dict | None):
    """How much the colored-residual correction widens the errors, and the worst estimate."""
    ratio = np.median([r["s (colored residuals)"] / r["s (Cramér-Rao)"] for r in rows])
    text = (
        f"The colored-residual correction raises the standard errors by a factor of about "
        f"{ratio:.1f} over the Cramér-Rao bound: the residuals are "
        + ("correlated in time." if ratio > 1.2 else "nearly white.")
    )
    scored = [r for r in rows if r["(estimate − truth) / s colored"] is not None]
    if scored:
        worst = max(scored, key=lambda r: abs(r["(estimate − truth) / s colored"]))
        truth = reference[worst["parameter"]]
        worst_cr = (worst["estimate"] - truth) / worst["s (Cramér-Rao)"]
        text += (
            f" The estimates lie within {abs(worst['(estimate − truth) / s colored']):.1f} "
            f"corrected standard errors of the recorded values (the largest, "
            f"{worst['parameter']}, is {abs(worst_cr):.1f} Cramér-Rao bounds away)."
        )
    cnadot = next(r for r in rows if r["parameter"] == "CN_alphadot")
    e, sc = cnadot["estimate"], cnadot["s (colored residuals)"]
    if abs(e) < 2.0 * sc:
        sign = "not distinguishable from zero (within two standard errors)"
    elif e > 0:
        sign = "positive: dynamically unstable, as in the paper"
    else:
        sign = "negative: dynamically stable, unlike the paper's"
    rep.paragraph(text + f" C_Nα̇ = {e:.4g} ± {sc:.2g} 1/(rad/s) is {sign}.")


def _fit_table(rep: Report, est, pred, train_name: str, holdout_name: str | None):
    """Fit metrics of the identification and of the prediction of the holdout flight."""
    fit_rows = [_fit_row(f"{train_name}, identification", est.fit, est.converged, est.iterations)]
    if pred is not None:
        fit_rows.append(_fit_row(f"{holdout_name}, prediction", pred.fit))
    rep.table(
        fit_rows,
        "fit_metrics",
        f"Fit of the identified model on {train_name}"
        + (
            f" and its prediction of {holdout_name} with these estimates"
            if pred is not None
            else " (no holdout flight given)"
        )
        + " (after the transient; amplitude as half the peak-to-peak, frequency from zero "
        "crossings).",
        "{:.4g}",
    )


def _database_figures(rep: Report, est, flight_name: str):
    """Figs. 5-7: the identified coefficients against the aerodynamic database."""
    from ...aero import CubicAero, example_database
    from ..inputs import database_start

    database = example_database()
    fitted, p = database_start(database), est.parameters
    model = CubicAero.from_params(p)
    alpha = np.linspace(-p.alpha_o, p.alpha_o, 201)
    cnadot = database.CNadot(alpha)
    captions = {
        "CN": (
            5,
            "fig05_cn_vs_database",
            f"the static C_N: the database's trims sit at α_o ≈ {fitted.alpha_o:.3f} rad "
            f"(Eq. 6 fitted to it), the identified ones at {p.alpha_o:.3f} rad; the slope "
            f"at the trim is {fitted.CN_alpha:.3g} per rad (database fit) against "
            f"{p.CN_alpha:.3g} per rad (identified)",
        ),
        "CNadot": (
            6,
            "fig06_cnadot_vs_database",
            f"the unsteady derivative: the model's C_Nα̇ is constant, {p.CN_alphadot:.3g} "
            f"1/(rad/s); the database's varies with α from {cnadot.min():.3g} to "
            f"{cnadot.max():.3g} 1/(rad/s) between ±α_o",
        ),
        "CA": (
            7,
            "fig07_ca_vs_database",
            f"C_A: at α = 0 the model gives {float(model.CA(0.0)):.3g} and the database "
            f"{float(database.CA(0.0)):.3g}",
        ),
    }
    for quantity, (number, name, caption) in captions.items():
        with styled():
            fig = aero_vs_database_figure(
                p, database, quantity, label=f"identified ({flight_name})"
            )
        add_figure(
            rep,
            fig,
            name,
            f"Fig. {number}. Identified model (red) against the aerodynamic database "
            f"(dashed; an illustrative stand-in, the real one is export-controlled) for "
            f"{caption}.",
        )


def _prediction_figures(rep: Report, flight, pred, train_name: str):
    """Figs. 8 and 9: the winds of the holdout flight and the prediction of it."""
    with styled():
        fig = winds_figure(flight, f"{flight.name}: winds")
    add_figure(
        rep,
        fig,
        "fig08_winds_cdt312",
        f"Fig. 8. Winds of the holdout flight {flight.name}: {_wind_summary(flight)}",
    )
    pth = pred.fit["theta_rad"]
    with styled():
        plotted = fit_residual_figure(
            flight,
            pred.simulated,
            f"{flight.name}: prediction with the {train_name} model",
            label="prediction",
        )
    add_figure(
        rep,
        plotted,
        "fig09_prediction_cdt312",
        f"Fig. 9. The model identified from {train_name} predicting {flight.name} (only its "
        f"initial state fitted), with the residuals below each channel. The swing starts at "
        f"{math.degrees(abs(flight.theta_rad[0])):.0f} deg; after the transient the amplitude "
        f"error is {pth['amplitude_error_pct']:+.2f} % and the frequency error "
        f"{pth['frequency_error_pct']:+.2f} %.",
    )
