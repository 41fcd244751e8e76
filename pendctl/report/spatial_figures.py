"""Figures of the report's section "Beyond the plane": 3-D flights, regime map, triggers.

Each function takes the plain data of :class:`pendctl.report.spatial_study.SpatialStudy`
and returns a matplotlib Figure; the section draws them inside
:func:`pendctl.report.figures.styled`.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis.spatial_regimes import REGIMES

__all__ = [
    "REGIME_COLORS",
    "trajectories_figure",
    "regime_map_figure",
    "trigger_figure",
    "onset_fit",
    "onset_within_times",
]

REGIME_COLORS = {
    "steady": "#9e9e9e",
    "planar": "#1f77b4",
    "precessing": "#ff7f0e",
    "coning": "#2ca02c",
    "tumble": "#d62728",
}


def _new(figsize):
    import matplotlib.pyplot as plt

    return plt.figure(figsize=figsize)


def _link(flight, length_ft):
    """The capsule's position relative to the canopy cluster, L b1, in (n1, n2, n3), ft."""
    th, ph = flight["theta_rad"], flight["phi_rad"]
    return length_ft * np.stack([np.sin(th), -np.cos(th) * np.sin(ph), np.cos(th) * np.cos(ph)])


def trajectories_figure(trajectories, length_ft: float, cone_angle_rad: float | None):
    """Top view, side view and tilt of the 3-D flights.

    Parameters
    ----------
    trajectories : list of dict
        ``{"label", "time_s", "theta_rad", "phi_rad"}``.
    length_ft : float
        The link length L (the capsule is L b1 from the canopy cluster).
    cone_angle_rad : float or None
        The steady coning solution's cone angle, drawn for comparison.
    """
    fig = _new((12, 4.5))
    ax_top, ax_side, ax_tilt = fig.subplots(1, 3)
    colors = ("C3", "C0")
    for flight, color in zip(trajectories, colors, strict=False):
        t = flight["time_s"]
        r = _link(flight, length_ft)
        ok = np.all(np.isfinite(r), axis=0)
        last = ok & (t >= t[-1] - 0.25 * t[-1])
        ax_top.plot(r[1, ok], r[0, ok], color=color, lw=0.6, alpha=0.55)
        ax_top.plot(r[1, last], r[0, last], color=color, lw=1.4, label=flight["label"])
        ax_top.plot(r[1, 0], r[0, 0], "o", color=color, ms=5)
        ax_side.plot(r[0, ok], r[2, ok], color=color, lw=0.6, alpha=0.55)
        ax_side.plot(r[0, last], r[2, last], color=color, lw=1.4)
        tilt = np.degrees(np.arccos(np.clip(r[2] / length_ft, -1.0, 1.0)))
        ax_tilt.plot(t[ok], tilt[ok], color=color, lw=1.0)
    if cone_angle_rad is not None:
        s = np.linspace(0.0, 2.0 * math.pi, 181)
        rc = length_ft * math.sin(cone_angle_rad)
        ax_top.plot(rc * np.cos(s), rc * np.sin(s), "k--", lw=0.9,
                    label=f"steady cone, {math.degrees(cone_angle_rad):.1f}°")  # fmt: skip
        zc = length_ft * math.cos(cone_angle_rad)
        ax_side.plot([-rc, rc], [zc, zc], "k--", lw=0.9)
        ax_tilt.axhline(math.degrees(cone_angle_rad), color="k", ls="--", lw=0.9)
    ax_top.plot(0.0, 0.0, "k+", ms=8)
    ax_top.set_aspect("equal", adjustable="datalim")
    ax_top.set_xlabel("capsule offset along n2 [ft]")
    ax_top.set_ylabel("capsule offset along n1 [ft]")
    ax_top.set_title("top view (capsule about the canopy cluster)")
    ax_side.invert_yaxis()
    ax_side.set_xlabel("capsule offset along n1 [ft]")
    ax_side.set_ylabel("capsule depth below the canopy cluster [ft]")
    ax_side.set_title("side view (n1, n3 plane)")
    ax_tilt.set_xlabel("time [s]")
    ax_tilt.set_ylabel("tilt of the link from the vertical [deg]")
    ax_tilt.set_title("tilt")
    handles, labels = ax_top.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=7.5)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def regime_map_figure(rmap):
    """The dominant regime over (alpha_o, C_N_alphadot), one panel per C_N_alpha.

    Each cell: the regime most starts settled into, the share of starts that did, and a
    star where most starts were still changing at the end (unsettled).
    """
    from matplotlib.patches import Patch, Rectangle

    cna, ao, cnad = rmap.values
    dom = rmap.dominant()
    fig = _new((3.4 * cna.size + 1.6, 3.6))
    axes = fig.subplots(1, cna.size, squeeze=False)[0]
    for k, ax in enumerate(axes):
        for i in range(ao.size):
            for j in range(cnad.size):
                counts = rmap.counts[k, i, j]
                share = counts.max() / max(1, counts.sum())
                star = "*" if 2 * rmap.unsettled[k, i, j] > counts.sum() else ""
                regime = dom[k, i, j]
                ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, color=REGIME_COLORS[regime],
                                       alpha=0.6))  # fmt: skip
                ax.text(j, i, f"{regime}{star}\n{share:.0%}", ha="center", va="center",
                        fontsize=7)  # fmt: skip
        ax.set_xlim(-0.5, cnad.size - 0.5)
        ax.set_ylim(-0.5, ao.size - 0.5)
        ax.set_xticks(range(cnad.size), [f"{v:.3g}" for v in cnad])
        ax.set_yticks(range(ao.size), [f"{v:.3g}" for v in ao])
        ax.grid(False)
        ax.set_xlabel("unsteady derivative C_Nα̇ [1/(rad/s)]")
        ax.set_ylabel("trim angle α_o [rad]")
        ax.set_title(f"C_Nα = {cna[k]:.3g} /rad")
    handles = [Patch(color=REGIME_COLORS[r], alpha=0.6, label=r) for r in REGIMES]
    fig.legend(handles=handles, loc="center right", fontsize=7.5, title="settled motion",
               title_fontsize=8)  # fmt: skip
    fig.tight_layout(rect=(0, 0, 1.0 - 1.3 / fig.get_figwidth(), 1))
    return fig


def onset_within_times(onset_time_s) -> list:
    """The quartiles of the finite onset times, rounded to whole seconds (distinct)."""
    on = np.asarray(onset_time_s, dtype=float)
    on = on[np.isfinite(on)]
    if on.size == 0:
        return []
    return sorted({float(round(q)) for q in np.percentile(on, [25, 50, 75])})


def onset_fit(trigger: dict):
    """(c, rms): t_on = c - ln(|dW/dh| x 1 s) / lambda over the flights without a gust.

    c is the median of t_on + ln(G) / lambda; rms the residuals' (None without such flights).
    """
    g, gust = np.asarray(trigger["gradient_per_s"]), np.asarray(trigger["has_gust"], bool)
    on = np.asarray(trigger["onset_time_s"], dtype=float)
    use = ~gust & np.isfinite(on) & (g > 0)
    if not np.any(use):
        return None, None
    lam = trigger["lam_per_s"]
    c = float(np.median(on[use] + np.log(g[use]) / lam))
    resid = on[use] - (c - np.log(g[use]) / lam)
    return c, float(np.sqrt(np.mean(resid**2)))


def _decades(ax):
    """Plain-text decade labels (1e-9, ...) on a log x axis: no mathtext to typeset."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    lo, hi = (math.floor(math.log10(v)) for v in ax.get_xlim())
    ax.xaxis.set_major_locator(FixedLocator([10.0**k for k in range(lo, hi + 2)]))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"1e{math.log10(v):.0f}"))
    ax.xaxis.set_minor_locator(NullLocator())


def trigger_figure(trigger: dict, bin_edges):
    """Probability of onset vs the wind gradient (left), onset time vs gradient (right)."""
    g, gust = np.asarray(trigger["gradient_per_s"]), np.asarray(trigger["has_gust"], bool)
    on = np.asarray(trigger["onset_time_s"], dtype=float)
    fig = _new((11, 4.2))
    ax_p, ax_t = fig.subplots(1, 2)
    centres = np.sqrt(bin_edges[1:] * bin_edges[:-1])
    idx = np.digitize(g, bin_edges) - 1
    for within in (*onset_within_times(on[~gust]), trigger["duration_s"]):
        n = np.array([np.count_nonzero(~gust & (idx == b)) for b in range(centres.size)])
        k = np.array([np.count_nonzero(~gust & (on <= within) & (idx == b))
                      for b in range(centres.size)])  # fmt: skip
        has = n > 0
        ax_p.semilogx(centres[has], k[has] / n[has], "o-", ms=4,
                      label=f"onset within {within:g} s")  # fmt: skip
    ax_p.set_ylim(-0.05, 1.05)
    ax_p.set_xlabel("wind gradient |dW/dh| at release [1/s]")
    ax_p.set_ylabel(f"probability of onset (tilt > {trigger['threshold_rad']:g} rad) [–]")
    ax_p.set_title("probability of pendulum onset (flights without a gust)")
    ax_p.legend(loc="upper left", fontsize=7)
    fin = np.isfinite(on)
    ax_t.semilogx(g[~gust & fin], on[~gust & fin], ".", color="C0", label="shear and veer")
    if np.any(gust & fin):
        ax_t.semilogx(g[gust & fin], on[gust & fin], "x", color="C1", label="with a gust")
    c, _ = onset_fit(trigger)
    if c is not None:
        lam = trigger["lam_per_s"]
        ref = np.logspace(math.log10(bin_edges[0]), math.log10(bin_edges[-1]), 50)
        ax_t.semilogx(ref, c - np.log(ref) / lam, "k--", lw=1.0,
                      label=f"{c:.2f} s − ln(|dW/dh|·1 s)/λ, λ = {lam:.4f} 1/s")  # fmt: skip
    ax_t.set_xlabel("wind gradient |dW/dh| at release [1/s]")
    ax_t.set_ylabel("onset time [s]")
    ax_t.set_title("time to onset")
    ax_t.legend(loc="upper right", fontsize=7)
    for ax in (ax_p, ax_t):
        _decades(ax)
    fig.tight_layout()
    return fig
