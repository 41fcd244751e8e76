"""The report's section "Beyond the plane": the dumbbell free in 3-D (docs/spatial.md).

The transverse stability of the pendulum plane (the planar cycle's out-of-plane Floquet
multipliers), steady coning, two 3-D flights, a coarse regime map and a trigger study, all
of the identified parameters, from :func:`pendctl.report.spatial_study.spatial_study`
through the build's verified result cache.
"""

from __future__ import annotations

import math

import numpy as np

from ...analysis.spatial_regimes import REGIMES
from ..context import BuildContext
from ..document import Report
from ..figures import styled
from ..spatial_figures import (
    onset_fit,
    onset_within_times,
    regime_map_figure,
    trajectories_figure,
    trigger_figure,
)
from ..spatial_study import FAST, FULL, SpatialStudy, spatial_study
from .formatting import add_figure, number_text

__all__ = ["spatial_section", "spatial_summary", "study_of", "GRADIENT_BIN_EDGES_PER_S"]

#: Bins of the trigger plot: one per decade of the trigger study's gradient range.
GRADIENT_BIN_EDGES_PER_S = np.logspace(-9.0, -2.0, 8)


def study_of(ctx: BuildContext) -> SpatialStudy:
    """The section's results, through the result cache (keyed by the parameters and sizes)."""
    settings = FAST if ctx.settings.fast else FULL
    params = ctx.params

    def compute():
        # The planar cycle, if the analysis of an earlier section already found it.
        an = ctx._values.get("analysis")
        planar = None if an is None else an.limit_cycle.get("full")
        return spatial_study(params, settings, planar=planar, log=ctx.log)

    return ctx._cached(
        "spatial_study",
        ("pendctl.report.spatial_study",),
        compute,
        inputs={"params": params.to_dict(), "spatial": settings.to_dict()},
    )


def _mu(pair) -> complex:
    return complex(pair[0], pair[1])


def _largest(pairs) -> float:
    return max((abs(_mu(p)) for p in pairs), default=math.nan)


def spatial_section(rep: Report, ctx: BuildContext) -> dict:
    """Beyond the plane: Floquet tables, 3-D flights, regime map, trigger probability."""
    study = study_of(ctx)
    rep.section(
        "Beyond the plane: the cluster in 3-D",
        "The paper's planar dumbbell cannot say whether the pendulum plane itself is stable, "
        "nor how the motion is triggered (Sec. III). Here the same two particles are free in "
        "3-D (docs/spatial.md): the link's two tilt angles θ and φ, the canopy's normal force "
        "in the plane of the link and its air-relative velocity, C_N of the total angle of "
        "attack, the unsteady term acting on both transverse rates of the link. Everything "
        "below is of the identified parameters, in still air unless a wind is stated: "
        f"{study.settings.n_simulations} 3-D flights and two shooting solves, "
        f"{sum(study.timings_s.values()):.1f} s of computation"
        + (" (read from the cache)." if _cached(ctx) else "."),
    )
    numbers = {"settings": study.settings.to_dict(), "timings_s": study.timings_s}
    numbers["modes"] = _modes(rep, study)
    _trajectories(rep, ctx, study)
    numbers["regime_map"] = _regime_map(rep, ctx, study)
    numbers["trigger"] = _trigger(rep, study)
    numbers["n_simulations"] = (
        study.regime_map.n_simulations + study.trigger["n_runs"] + len(study.trajectories)
    )
    return numbers


# ------------------------------------------------------------------------------ modes
def _modes_text(cyc, cone, cyc_note, cone_note) -> str:
    if cyc is None:
        plane = (
            f"The planar model has no limit cycle here ({cyc_note}), so there is no "
            "pendulum plane to test. "
        )
    else:
        mu_t = abs(_mu(cyc["out_of_plane_multipliers"][1]))
        mu_in = _largest(cyc["in_plane_multipliers"][1:])
        plane = (
            f"The planar cycle (amplitude {cyc['amplitude_rad']:.4f} rad, period "
            f"{cyc['period_s']:.3f} s) is a periodic orbit of the 3-D model. Its in-plane "
            f"multipliers are the planar model's (largest non-trivial |μ| = {mu_in:.3g}); of "
            "the out-of-plane ones, one is 1 (the cycle turned about the vertical is again a "
            f"cycle) and the largest other has |μ| = {mu_t:.4g}: the pendulum plane is "
            + (
                "transversely stable, a swing started slightly out of its plane returns to it. "
                if cyc["transversely_stable"]
                else f"transversely unstable, an out-of-plane disturbance grows {mu_t:.3g}-fold "
                "per swing period. "
            )
        )
    if cone is None:
        return plane + f"No steady coning was found ({cone_note})."
    beta, omega = cone["cone_angle_rad"], cone["rotation_rate_rad_s"]
    mu_c = _largest(cone["floquet_multipliers"][1:])
    sense = "clockwise" if omega > 0 else "counter-clockwise"
    text = (
        f"Steady coning exists: the link at {beta:.4f} rad ({math.degrees(beta):.1f}°) from "
        f"the vertical turns about it at Ω = {omega:+.4f} rad/s, one turn in "
        f"{cone['period_s']:.3f} s ({sense} seen from above; its mirror image turns the "
        f"other way), the CM on a circle of {cone['cm_circle_radius_ft']:.3g} ft, at a total "
        f"angle of attack of {cone['total_angle_of_attack_rad']:.4f} rad; its largest "
        f"non-trivial multiplier has |μ| = {mu_c:.3g}: it is "
        + ("stable." if cone["stable"] else "unstable.")
    )
    if cyc is not None and cone["stable"] and not cyc["transversely_stable"]:
        text += (
            " So the cluster does not keep a pendulum plane: a planar swing opens into the "
            "cone (Fig. S1)."
        )
    return plane + text


def _modes(rep: Report, study: SpatialStudy) -> dict:
    cyc, cone = study.cycle, study.coning
    rep.subsection(
        "The pendulum plane and steady coning",
        _modes_text(cyc, cone, study.cycle_note, study.coning_note),
    )
    rows = []
    if cyc is not None:
        nontrivial = cyc["in_plane_multipliers"][1:] + cyc["out_of_plane_multipliers"][1:]
        rows.append(
            {
                "motion": "planar limit cycle in 3-D",
                "amplitude or cone angle [rad]": cyc["amplitude_rad"],
                "period [s]": cyc["period_s"],
                "rotation rate Ω [rad/s]": None,
                "CM circle radius [ft]": None,
                "largest non-trivial |μ|": _largest(nontrivial),
                "stable in 3-D": bool(_largest(nontrivial) < 1.0),
                "shooting residual": cyc["residual"],
            }
        )
    if cone is not None:
        rows.append(
            {
                "motion": "steady coning",
                "amplitude or cone angle [rad]": cone["cone_angle_rad"],
                "period [s]": cone["period_s"],
                "rotation rate Ω [rad/s]": cone["rotation_rate_rad_s"],
                "CM circle radius [ft]": cone["cm_circle_radius_ft"],
                "largest non-trivial |μ|": _largest(cone["floquet_multipliers"][1:]),
                "stable in 3-D": cone["stable"],
                "shooting residual": cone["residual"],
            }
        )
    if rows:
        rep.table(
            rows,
            "spatial_modes",
            "The planar cycle and steady coning as solutions of the 3-D model (shooting; "
            "Ω about the downward vertical, positive clockwise seen from above).",
            "{:.5g}",
            formats={"shooting residual": "{:.2g}"},
        )
        rep.table(
            _floquet_rows(cyc, cone),
            "spatial_floquet",
            "Floquet multipliers μ of the planar cycle (in-plane block u, w, θ, θ̇ and "
            "out-of-plane block v, φ, φ̇, split by the reflection symmetry) and of steady "
            "coning (a periodic orbit of the reduced state); |μ| > 1 is unstable.",
            "{:.5g}",
        )
    return {"cycle": cyc, "cycle_note": study.cycle_note, "coning": cone,
            "coning_note": study.coning_note}  # fmt: skip


def _floquet_rows(cyc, cone) -> list:
    rows = []

    def add(solution, block, pairs, first_note):
        for k, pair in enumerate(pairs):
            mu = _mu(pair)
            rows.append(
                {
                    "solution": solution,
                    "block": block,
                    "k": k + 1,
                    "Re μ": mu.real,
                    "Im μ": mu.imag,
                    "|μ|": abs(mu),
                    "note": first_note if k == 0 else ("unstable" if abs(mu) > 1 else ""),
                }
            )

    if cyc is not None:
        add("planar cycle", "in-plane", cyc["in_plane_multipliers"], "along the orbit (1)")
        add("planar cycle", "out-of-plane", cyc["out_of_plane_multipliers"],
            "rotation about the vertical (1)")  # fmt: skip
    if cone is not None:
        add("steady coning", "all", cone["floquet_multipliers"], "along the orbit (1)")
    return rows


# ------------------------------------------------------------------------ trajectories
def _trajectories(rep: Report, ctx: BuildContext, study: SpatialStudy):
    cone = study.coning
    beta = None if cone is None else cone["cone_angle_rad"]
    with styled():
        fig = trajectories_figure(study.trajectories, ctx.params.L_ft, beta)
    ends = []
    for flight in study.trajectories:
        th, ph = flight["theta_rad"][-1], flight["phi_rad"][-1]
        tilt = math.acos(min(1.0, math.cos(th) * math.cos(ph)))
        ends.append(f"{flight['label']}: {math.degrees(tilt):.1f}°")
    duration = study.trajectories[0]["time_s"][-1]
    add_figure(
        rep,
        fig,
        "spatial_trajectories",
        f"Fig. S1. Two 3-D flights of {duration:.0f} s in still air (h = "
        f"{study.settings.dt_s:g} s): the planar cycle with φ̇ = "
        f"{study.settings.out_of_plane_rate_rad_s:g} rad/s added (red), and a start of the "
        "regime map's spread (blue). Top view and side view of the capsule's position about "
        "the canopy cluster (L b1, L = "
        f"{ctx.params.L_ft:g} ft; dots: start, bold: the last quarter), and the link's tilt "
        "from the vertical. Tilt at the end: "
        + "; ".join(ends)
        + (
            f"; steady coning (dashed): {math.degrees(beta):.1f}°."
            if beta is not None
            else "; no steady coning was found."
        ),
    )


# -------------------------------------------------------------------------- regime map
def _regime_map(rep: Report, ctx: BuildContext, study: SpatialStudy) -> dict:
    m, s = study.regime_map, study.settings
    totals = m.counts.reshape(-1, len(REGIMES)).sum(axis=0)
    shares = ", ".join(f"{r} {n}" for r, n in zip(REGIMES, totals.tolist(), strict=True) if n)
    own = _own_point(m, ctx.params)
    own_text = ""
    if own is not None:
        c = m.counts[own]
        own_text = (
            " At the identified values themselves: "
            + ", ".join(f"{n} {r}" for r, n in zip(REGIMES, c.tolist(), strict=True) if n)
            + (f" (mean cone angle {m.cone_angle_rad[own]:.4f} rad)." if c[3] else ".")
        )
    rep.subsection(
        "Regime map",
        f"Which motion the cluster settles into, from {s.n_initial} starts per point (tilt "
        "0.01-0.6 rad, both link rates within ±0.3 rad/s), over multiples of the identified "
        f"C_Nα, α_o and C_Nα̇. Over the whole map: {shares} flights, "
        f"{int(m.unsettled.sum())} of them still changing by more than 5 % over the "
        f"classification window.{own_text}",
    )
    with styled():
        fig = regime_map_figure(m)
    grid = "; ".join(
        f"{name} ∈ {{{', '.join(f'{v:.3g}' for v in values)}}}"
        for name, values in zip(m.names, m.values, strict=True)
    )
    add_figure(
        rep,
        fig,
        "spatial_regime_map",
        f"Fig. S2. Regime map: the motion most of the {s.n_initial} starts per cell settled "
        f"into after {m.duration_s:g} s (classified over the last {s.map_window_s:g} s; "
        "share of starts; * most starts still changing). Grid "
        f"{' × '.join(str(v.size) for v in m.values)} ({grid}): {m.n_simulations} "
        f"simulations at h = {m.dt_s:g} s (those classified tumble flown again at h/5), "
        f"{m.wall_time_s:.1f} s wall time"
        + (" (computed for an earlier build, read from the cache)." if _cached(ctx) else "."),
    )
    out = m.to_dict()
    out["totals"] = dict(zip(REGIMES, totals.tolist(), strict=True))
    return out


def _own_point(m, params):
    """Index of the grid point at the parameter set's own values, or None."""
    idx = []
    for name, values in zip(m.names, m.values, strict=True):
        hit = np.flatnonzero(np.isclose(values, getattr(params, name), rtol=1e-12, atol=0.0))
        if hit.size == 0:
            return None
        idx.append(int(hit[0]))
    return tuple(idx)


def _cached(ctx: BuildContext) -> bool:
    return bool(ctx.cached_results.get("spatial_study", False))


# ----------------------------------------------------------------------------- trigger
def _trigger(rep: Report, study: SpatialStudy) -> dict:
    tr = study.trigger
    lam = tr["lam_per_s"]
    on = np.asarray(tr["onset_time_s"], dtype=float)
    gust = np.asarray(tr["has_gust"], dtype=bool)
    c, rms = onset_fit(tr)
    n_on = int(np.count_nonzero(np.isfinite(on)))
    rep.subsection(
        "What triggers the motion",
        f"The vertical descent is itself unstable: its linearisation has a real eigenvalue "
        f"λ = {lam:.4f} 1/s (an e-fold every {1.0 / lam:.2f} s, one in each vertical plane). "
        "A wind that changes along the descent (shear, veer) or a gust only sets the first "
        f"tilt, which then grows as exp(λt). Of {tr['n_runs']} flights from the steady "
        f"descent through random shear-and-veer profiles, {n_on} reached the onset "
        f"(tilt > {tr['threshold_rad']:g} rad) within {tr['duration_s']:g} s"
        + (
            f"; without a gust the onset time follows t_on = {c:.2f} s − ln(|dW/dh|·1 s)/λ "
            f"(rms {rms:.3f} s): only the gradient's magnitude matters."
            if c is not None
            else "."
        ),
    )
    with styled():
        fig = trigger_figure(tr, GRADIENT_BIN_EDGES_PER_S)
    within = onset_within_times(on[~gust])
    add_figure(
        rep,
        fig,
        "spatial_trigger_probability",
        f"Fig. S3. Trigger study: {tr['n_runs']} simulations of {tr['duration_s']:g} s "
        f"({int(np.count_nonzero(gust))} with a 5-s gust), {tr['wall_time_s']:.1f} s wall "
        "time. Wind speed 0-30 ft/s at a 10,000-ft release, random direction, |dW/dh| "
        "log-uniform in 1e-9-1e-2 1/s split at random between shear and veer. Left: the "
        "share of flights without a gust, per decade of the gradient, whose tilt passed "
        f"{tr['threshold_rad']:g} rad within "
        + ", ".join(f"{w:g}" for w in (*within, tr["duration_s"]))
        + " s (all but the last: quartiles of the onset times). Right: onset times; "
        + (
            f"dashed, the fit with slope −1/λ (rms {number_text(rms, '.3f')} s)."
            if c is not None
            else "no onset to fit."
        ),
    )
    return {
        "n_runs": tr["n_runs"],
        "wall_time_s": tr["wall_time_s"],
        "lam_per_s": lam,
        "onsets": n_on,
        "onset_fit_c_s": c,
        "onset_fit_rms_s": rms,
        "within_s": within,
        "gradient_per_s": tr["gradient_per_s"],
        "onset_time_s": on,
        "has_gust": gust,
    }


def spatial_summary(numbers: dict) -> str:
    """The summary's line on the 3-D results (``numbers`` as the section returned them)."""
    cyc, cone = numbers["modes"]["cycle"], numbers["modes"]["coning"]
    parts = []
    if cyc is not None:
        mu = abs(_mu(cyc["out_of_plane_multipliers"][1]))
        parts.append(
            "the pendulum plane is transversely "
            + ("stable" if cyc["transversely_stable"] else "unstable")
            + f" (out-of-plane |μ| = {mu:.3g})"
        )
    if cone is not None:
        parts.append(
            f"steady coning at {cone['cone_angle_rad']:.4f} rad, {cone['period_s']:.2f} s per "
            f"turn, {'stable' if cone['stable'] else 'unstable'}"
        )
    else:
        parts.append("no steady coning found")
    tr = numbers["trigger"]
    parts.append(f"the vertical descent diverges at λ = {tr['lam_per_s']:.4f} 1/s")
    return "Beyond the plane (3-D): " + "; ".join(parts) + "."
