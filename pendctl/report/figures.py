"""The report's own figures (those no result object's ``.plot()`` draws) and its style.

Every figure of the report is drawn inside :func:`styled`, so the ``.plot()`` methods of
the result objects and the functions here share one look: the same fonts, grid, line
widths and colours (flight data grey, identified model red, database dashed, the unstable
configuration red and the stable one blue, as in the paper's Fig. 1).
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

__all__ = [
    "STYLE",
    "styled",
    "aero_coefficients_figure",
    "winds_figure",
    "aero_vs_database_figure",
    "limit_cycle_comparison_figure",
    "eigenvalue_figure",
    "localisation_figure",
    "shrinkage_figure",
]

STYLE = {
    "font.size": 9.5,
    "axes.titlesize": 10.5,
    "axes.labelsize": 9.5,
    "legend.fontsize": 8,
    "legend.framealpha": 0.9,
    "xtick.labelsize": 8.5,
    "ytick.labelsize": 8.5,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.3,
    "figure.dpi": 100,
    "figure.constrained_layout.use": False,
    "svg.fonttype": "path",
    "svg.hashsalt": "pendctl-report",
}
DATA_COLOR, MODEL_COLOR, DB_COLOR = "0.45", "C3", "C0"
UNSTABLE_COLOR, STABLE_COLOR = "C3", "C0"


@contextlib.contextmanager
def styled():
    """Matplotlib settings of every report figure (Agg, no display needed)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    with matplotlib.rc_context(STYLE):
        yield


def _new(figsize):
    import matplotlib.pyplot as plt

    return plt.figure(figsize=figsize)


def aero_coefficients_figure(unstable, stable, alpha_max_rad: float = 0.8):
    """Fig. 1: C_N and C_A against alpha for an unstable and a stable configuration.

    Parameters
    ----------
    unstable, stable : Parameters
        E.g. the identified set and its stable variant (their names label the curves).
    """
    from ..aero import CubicAero

    fig = _new((10, 3.8))
    ax_n, ax_a = fig.subplots(1, 2)
    alpha = np.linspace(-alpha_max_rad, alpha_max_rad, 401)
    deg = np.degrees(alpha)
    for p, color, tag in ((unstable, UNSTABLE_COLOR, "unstable"), (stable, STABLE_COLOR, "stable")):
        aero = CubicAero.from_params(p)
        # the set's own name: a preset's, or "identified", never a preset the values left
        label = f"{tag} configuration ({p.name}, α_o = {np.degrees(p.alpha_o):.1f} deg)"
        ax_n.plot(deg, aero.CN(alpha), color=color, label=label)
        ax_a.plot(deg, aero.CA(alpha), color=color, label=label)
        for sign in (-1, 1):
            ax_n.plot(np.degrees(sign * p.alpha_o), 0.0, "o", color=color, mfc="white", ms=6)
    ax_n.plot([], [], "o", color="k", mfc="white", label="trim points C_N = 0 at ±α_o")
    ax_n.axhline(0.0, color="k", lw=0.6)
    # the wells are shallow (depth ~ C_Nalpha alpha_o): a zoom shows them
    zoom = ax_n.inset_axes((0.58, 0.07, 0.4, 0.36))
    a_zoom = np.linspace(-1.25 * unstable.alpha_o, 1.25 * unstable.alpha_o, 301)
    depth = 0.0
    for p, color in ((unstable, UNSTABLE_COLOR), (stable, STABLE_COLOR)):
        cn = CubicAero.from_params(p).CN(a_zoom)
        zoom.plot(np.degrees(a_zoom), cn, color=color)
        depth = max(
            depth,
            float(
                np.max(np.abs(CubicAero.from_params(p).CN(np.linspace(-p.alpha_o, p.alpha_o, 101))))
            ),
        )
    zoom.set_ylim(-1.6 * depth, 1.6 * depth)
    zoom.axhline(0.0, color="k", lw=0.5)
    zoom.set_title("zoom: the wells", fontsize=7.5)
    zoom.tick_params(labelsize=6.5)
    ax_n.set_xlabel("angle of attack α [deg]")
    ax_n.set_ylabel("normal-force coefficient C_N [–]")
    ax_n.set_title("C_N(α), Eq. 6")
    ax_a.set_xlabel("angle of attack α [deg]")
    ax_a.set_ylabel("axial-force coefficient C_A [–]")
    ax_a.set_title("C_A(α), Eq. 5")
    ax_n.legend(loc="upper center")
    ax_a.legend(loc="upper center")
    fig.tight_layout()
    return fig


def winds_figure(flight, title: str):
    """Figs. 3 and 8: north/east winds, the in-plane component and the wind hodograph.

    A record without north/east columns gets the in-plane wind alone.
    """
    t = flight.time_s
    plane = flight.wind_plane_fps
    has_map = "wind_north_fps" in flight.extras and "wind_east_fps" in flight.extras
    fig = _new((10.5, 3.9))
    gs = fig.add_gridspec(1, 3)
    ax_t = fig.add_subplot(gs[0, :2] if has_map else gs[0, :])
    if has_map:
        north, east = flight.extras["wind_north_fps"], flight.extras["wind_east_fps"]
        ax_t.plot(t, north, color="C0", label="toward north")
        ax_t.plot(t, east, color="C2", label="toward east")
    ax_t.plot(
        t,
        plane,
        color="k",
        lw=1.8,
        label=f"in the plane of oscillation (azimuth {flight.plane_azimuth_deg:g}°)",
    )
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("horizontal wind [ft/s]")
    ax_t.set_title(title)
    ax_t.legend(loc="best")
    if has_map:
        _hodograph(fig.add_subplot(gs[0, 2]), north, east, flight.plane_azimuth_deg)
    fig.tight_layout()
    return fig


def _hodograph(ax_h, north, east, azimuth_deg: float):
    """The tip of the wind vector in map view, with the trace of the oscillation plane."""
    ax_h.plot(east, north, color="0.5", lw=0.8, label="wind vector tip")
    ax_h.plot(east[0], north[0], "o", color="C1", label="start of record")
    psi = math.radians(azimuth_deg)
    r = 1.1 * float(np.max(np.hypot(north, east))) or 1.0
    ax_h.plot(
        [-r * math.sin(psi), r * math.sin(psi)],
        [-r * math.cos(psi), r * math.cos(psi)],
        "k--",
        lw=1.2,
        label="oscillation plane (n1)",
    )
    ax_h.set_xlim(-r, r)
    ax_h.set_ylim(-r, r)
    ax_h.set_aspect("equal")
    ax_h.axhline(0, color="0.7", lw=0.5)
    ax_h.axvline(0, color="0.7", lw=0.5)
    ax_h.set_xlabel("wind toward east [ft/s]")
    ax_h.set_ylabel("wind toward north [ft/s]")
    ax_h.set_title("hodograph (map view)")
    ax_h.legend(loc="lower left", fontsize=7)


_AERO_LABELS = {
    "CN": ("normal-force coefficient C_N [–]", "C_N vs α"),
    "CNadot": ("unsteady derivative C_Nα̇ [1/(rad/s)]", "C_Nα̇ vs α"),
    "CA": ("axial-force coefficient C_A [–]", "C_A vs α"),
}


#: The measured channels of a fit figure: key, what, unit (θ in degrees throughout).
_FIT_CHANNELS = (
    ("theta_rad", "swing angle θ", "deg"),
    ("v_down_air_fps", "V_n3,air", "ft/s"),
    ("v_lat_air_fps", "V_lat,air", "ft/s"),
)


def fit_residual_figure(flight, simulated: dict, title: str, label: str = "model"):
    """Figs. 4 and 9: each measured channel with the model over it, and its residual below.

    Parameters
    ----------
    flight : FlightData
    simulated : dict of str to ndarray
        The model's outputs on the flight's time grid (``theta_rad`` in rad, velocities in
        ft/s), as ``IdentificationResult.simulated`` and ``PredictionResult.simulated``.
    title : str
    label : str
        Legend entry of the model curve.
    """
    fig = _new((9.5, 8.2))
    axes = fig.subplots(6, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.2] * 3})
    t = flight.time_s
    for k, (key, what, unit) in enumerate(_FIT_CHANNELS):
        data, model = np.asarray(getattr(flight, key)), np.asarray(simulated[key])
        if unit == "deg":
            data, model = np.degrees(data), np.degrees(model)
        ax, ax_r = axes[2 * k], axes[2 * k + 1]
        ax.plot(t, data, color=DATA_COLOR, lw=0.8, label="flight data")
        ax.plot(t, model, color=MODEL_COLOR, lw=1.1, label=label)
        ax.set_ylabel(f"{what} [{unit}]")
        residual = data - model
        rms = float(np.sqrt(np.mean(residual**2)))
        ax_r.plot(t, residual, color="0.3", lw=0.6, label=f"data − {label}\nrms {rms:.3g} {unit}")
        ax_r.axhline(0.0, color=MODEL_COLOR, lw=0.6)
        # The main panels' label size; two lines so the label fits the low panel.
        ax_r.set_ylabel(f"residual\n[{unit}]")
        _legend_outside(ax_r)
    _legend_outside(axes[0])
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    fig.align_ylabels(axes)
    fig.tight_layout()
    return fig


def _legend_outside(ax):
    """The legend right of the axes, beside the traces instead of over them."""
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), borderaxespad=0.0)


def aero_vs_database_figure(
    identified, database, quantity: str, alpha_max_rad: float = 0.8, label="identified model"
):
    """Figs. 5-7: one identified coefficient against the database curve.

    Parameters
    ----------
    identified : Parameters
        The identified parameter set (its cubic model).
    database : TabulatedAero
        E.g. :func:`pendctl.aero.example_database`.
    quantity : {"CN", "CNadot", "CA"}
    alpha_max_rad : float
        Half-width of the plotted range, rad.
    label : str
        Legend entry of the identified curve.
    """
    from ..aero import CubicAero

    if quantity not in _AERO_LABELS:
        raise ValueError(f"quantity: must be one of {', '.join(_AERO_LABELS)}, got {quantity!r}")
    model = CubicAero.from_params(identified)
    alpha = np.linspace(-alpha_max_rad, alpha_max_rad, 401)
    deg = np.degrees(alpha)
    fig = _new((6.4, 3.9))
    ax = fig.subplots()
    ylabel, title = _AERO_LABELS[quantity]
    ax.plot(
        deg,
        getattr(model, quantity)(alpha),
        color=MODEL_COLOR,
        lw=1.8,
        label=label,
    )
    ax.plot(
        deg,
        getattr(database, quantity)(alpha),
        "--",
        color=DB_COLOR,
        lw=1.6,
        label="aerodynamic database (illustrative)",
    )
    for sign in (-1, 1):
        ax.axvline(np.degrees(sign * identified.alpha_o), color=MODEL_COLOR, lw=0.7, ls=":")
    ax.plot(
        [],
        [],
        ":",
        color=MODEL_COLOR,
        lw=0.7,
        label=f"±α_o identified = ±{np.degrees(identified.alpha_o):.1f} deg",
    )
    if quantity == "CN":
        ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("angle of attack α [deg]")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{title}: identified model vs database")
    ax.legend(loc="best")
    fig.tight_layout()
    return fig


def limit_cycle_comparison_figure(analysis):
    """The cycle three ways: DF sinusoid, exact cycles by shooting, the 900-s simulation.

    Left: theta vs theta_dot. Right: theta over one period against the phase.
    """
    fig = _new((11, 4.3))
    ax_p, ax_t = fig.subplots(1, 2)
    styles = {"rotational": ("C0", "-"), "full": ("C3", "-")}
    for model, (color, ls) in styles.items():
        lc = analysis.limit_cycle.get(model)
        if lc is None:
            continue
        ax_p.plot(
            lc.theta_rad,
            lc.theta_dot_rad_s,
            color=color,
            ls=ls,
            lw=1.8,
            label=f"{model} model, shooting: A = {lc.amplitude_rad:.4f} rad",
        )
        phase = np.linspace(0.0, 1.0, lc.theta_rad.size)
        ax_t.plot(
            phase,
            lc.theta_rad,
            color=color,
            ls=ls,
            lw=1.8,
            label=f"{model} model, shooting: T = {lc.period_s:.3f} s",
        )
    df = analysis.describing_function
    if df is not None and df.solutions:
        s = np.linspace(0.0, 2.0 * np.pi, 361)
        A, w = df.amplitude_rad, df.omega_rad_s
        ax_p.plot(
            A * np.sin(s),
            A * w * np.cos(s),
            "k--",
            lw=1.3,
            label=f"describing function: A = {A:.4f} rad",
        )
        ax_t.plot(
            s / (2 * np.pi),
            A * np.sin(s),
            "k--",
            lw=1.3,
            label=f"describing function: T = {df.period_s:.3f} s",
        )
    run = analysis.simulation.get("full")
    if run is not None:  # on top: it should coincide with the full model's cycle
        late = run.time_s >= 0.5 * run.time_s[-1]
        ax_p.plot(
            run.theta_rad[late],
            run.theta_dot_rad_s[late],
            color="C1",
            lw=1.0,
            ls=(0, (1, 2)),
            zorder=5,
            label=f"full model, simulation t > {0.5 * run.time_s[-1]:g} s",
        )
    ax_p.plot([0.0], [0.0], "k+", ms=8)
    ax_p.set_xlabel("swing angle θ [rad]")
    ax_p.set_ylabel("swing rate dθ/dt [rad/s]")
    ax_p.set_title("limit cycle in the (θ, dθ/dt) plane")
    ax_p.legend(loc="center", fontsize=7)
    ax_t.set_xlabel("phase t/T [–] (from θ = 0 upward)")
    ax_t.set_ylabel("swing angle θ [rad]")
    ax_t.set_title("one period: waveform")
    ax_t.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    return fig


def eigenvalue_figure(equilibria_by_sign: dict):
    """Eigenvalues of the linearisations, one marker per equilibrium, both C_Nadot signs.

    Parameters
    ----------
    equilibria_by_sign : dict
        ``{"pinned": [Equilibrium, ...], "printed Eq. 11": [...]}``.
    """
    fig = _new((11, 4.2))
    axes = fig.subplots(1, len(equilibria_by_sign), squeeze=False)[0]
    markers = {
        ("rotational", "origin"): ("o", "C0"),
        ("full", "origin"): ("s", "C3"),
        ("full", "glide+"): ("^", "C2"),
        ("full", "glide-"): ("v", "C1"),
    }
    for ax, (sign, eqs) in zip(axes, equilibria_by_sign.items(), strict=True):
        for eq in eqs:
            marker, color = markers.get((eq.model, eq.name), ("x", "k"))
            lam = np.asarray(eq.eigenvalues)
            ax.plot(
                lam.real,
                lam.imag,
                marker,
                color=color,
                mfc="none",
                ms=8,
                mew=1.5,
                label=f"{eq.name} ({eq.model}): {eq.kind}",
            )
        ax.axvline(0.0, color="k", lw=0.8)
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.axvspan(0.0, ax.get_xlim()[1], color="C3", alpha=0.06, lw=0)
        ax.set_xlabel("Re λ [1/s]")
        ax.set_ylabel("Im λ [rad/s]")
        ax.set_title(f"eigenvalues, {sign} C_Nα̇ sign (shaded: unstable)")
        ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    return fig


def localisation_figure(diagnosis, title: str):
    """Where the baseline's training residual lies: channels, time, harmonics, phase plane.

    Bars are the residual shares; red bars are significant against the noise null (the
    block-bootstrap of the residual), black ticks the share expected under that null.
    """
    loc = diagnosis.localisation
    fig = _new((11, 6.4))
    axes = fig.subplots(2, 3)
    sig = ("C3", "C0")

    def bars(
        ax, labels, shares, flags, expected=None, xlabel="", ylabel="share of squared residual [–]"
    ):
        x = np.arange(len(labels))
        ax.bar(x, shares, color=[sig[0] if f else sig[1] for f in flags], edgecolor="k", lw=0.5)
        top = max(list(shares) + list(expected if expected is not None else []))
        ax.set_ylim(0.0, 1.3 * top)  # headroom for the legend
        if expected is not None:
            ax.plot(x, expected, "k_", ms=18, mew=2, label="expected under the noise null")
            ax.legend(loc="upper left", fontsize=7)
        ax.set_xticks(x, labels, fontsize=7.5)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)

    ch = loc.get("channels", {})
    names = {"theta_rad": "θ", "v_down_air_fps": "V_n3,air", "v_lat_air_fps": "V_lat,air"}
    bars(
        axes[0, 0],
        [names.get(k, k) for k in ch],
        [v["share"] for v in ch.values()],
        [False] * len(ch),
        xlabel="measured channel",
    )
    axes[0, 0].set_title("by channel (normalised)")
    tw = loc.get("time_windows", [])
    if tw:
        ax = axes[0, 1]
        centers = [0.5 * (w["t_start_s"] + w["t_end_s"]) for w in tw]
        widths = [w["t_end_s"] - w["t_start_s"] for w in tw]
        ax.bar(
            centers,
            [w["share"] for w in tw],
            width=widths,
            color=[sig[0] if w["significant"] else sig[1] for w in tw],
            edgecolor="k",
            lw=0.5,
        )
        null = loc.get("time_windows_null_max_share")
        if null is not None:
            ax.axhline(null, color="k", ls="--", lw=1, label="noise-null limit")
        ax.axhline(1.0 / len(tw), color="k", ls=":", lw=1, label="uniform share")
        ax.set_ylim(0.0, 1.3 * max([w["share"] for w in tw] + [null or 0.0]))
        ax.legend(loc="upper left", fontsize=7, ncols=2)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("share of squared residual [–]")
    axes[0, 1].set_title("by time window")
    fr = loc.get("frequency", [])
    if fr:
        bars(
            axes[0, 2],
            [f"{f['harmonic']}f\n{f['f_hz']:.3f} Hz" for f in fr],
            [f["share"] for f in fr],
            [f["significant"] for f in fr],
            expected=[f["null_share"] for f in fr],
            xlabel="harmonic of the swing",
            ylabel="share of residual power [–]",
        )
    axes[0, 2].set_title("by frequency")
    pp = loc.get("phase_plane", {})
    sectors = pp.get("phase_sectors", [])
    if sectors:
        n = len(sectors)
        labels = [f"{360 * s['bin'] / n:.0f}–{360 * (s['bin'] + 1) / n:.0f}°" for s in sectors]
        bars(
            axes[1, 0],
            labels,
            [s["share"] for s in sectors],
            [s["significant"] for s in sectors],
            [s["expected_share"] for s in sectors],
            xlabel="swing phase sector (θ, dθ/dt plane)",
        )
        axes[1, 0].tick_params(axis="x", labelrotation=45)
    axes[1, 0].set_title("by swing phase")
    bands = pp.get("amplitude_bands", [])
    if bands:
        edges = pp.get("amplitude_band_edges_rad", [])
        labels = [
            f"{edges[i]:.2f}–{edges[i + 1]:.2f}" if len(edges) > i + 1 else str(i)
            for i in range(len(bands))
        ]
        bars(
            axes[1, 1],
            labels,
            [b["share"] for b in bands],
            [b["significant"] for b in bands],
            [b["expected_share"] for b in bands],
            xlabel="swing amplitude band [rad]",
        )
    axes[1, 1].set_title("by swing amplitude")
    thirds = loc.get("bands", {})
    if thirds:
        bars(
            axes[1, 2],
            [k.replace("_", " ") for k in thirds],
            [v["share"] for v in thirds.values()],
            [False] * len(thirds),
            expected=[v["fraction"] for v in thirds.values()],
            xlabel="part of the record",
        )
    axes[1, 2].set_title("by thirds of the record")
    verdict = "significant structure" if loc.get("significant") else "within the noise null"
    fig.suptitle(f"{title}: where the baseline residual lies ({verdict}; red = significant)")
    fig.tight_layout()
    return fig


def shrinkage_figure(diagnosis, title: str):
    """How far the gap shrinks: candidates' holdout shrinkage, and per-channel gaps.

    Left: holdout gap shrinkage of every candidate (green: supported by Delta BIC and
    shrinkage). Right: holdout gap per channel before (baseline) and after adding the
    verdict's effect.
    """
    from matplotlib.patches import Patch

    fig = _new((11, 4.2))
    ax_r, ax_c = fig.subplots(1, 2)
    ranking = diagnosis.ranking
    names = [c.effect for c in ranking][::-1]
    vals = [c.shrink_holdout_pct if math.isfinite(c.shrink_holdout_pct) else 0.0 for c in ranking]
    colors = ["C2" if c.supported else "0.6" for c in ranking]
    # a candidate that makes the holdout much worse would squash the others: clip its bar
    lo = max(min(vals + [0.0]), -25.0)
    hi = max(vals + [10.0])
    shown = [max(v, lo) for v in vals]
    ax_r.barh(names, shown[::-1], color=colors[::-1], edgecolor="k", lw=0.5)
    for i, v in enumerate(vals[::-1]):
        if v < lo:
            ax_r.text(lo, i, f" {v:.0f} % (clipped)", va="center", ha="left", fontsize=7)
    ax_r.set_xlim(1.05 * lo - 1.0, 1.1 * hi)
    ax_r.axvline(0.0, color="k", lw=0.8)
    ax_r.legend(
        handles=[
            Patch(color="C2", label="supported (ΔBIC and shrinkage)"),
            Patch(color="0.6", label="not supported"),
        ],
        loc="center right",
        fontsize=7,
    )
    ax_r.set_xlabel("holdout gap shrinkage [%]")
    ax_r.set_title("which effect: holdout shrinkage per candidate")
    before = np.asarray(diagnosis.baseline.get("channel_gaps_holdout", []), float)
    effect = diagnosis.verdict["effect"]
    chosen = next((c for c in ranking if c.effect == effect), None)
    labels = ["θ", "V_n3,air", "V_lat,air"][: before.size]
    x = np.arange(before.size)
    ax_c.bar(x - 0.2, before, 0.4, color="C0", edgecolor="k", lw=0.5, label="baseline (before)")
    if chosen is not None and chosen.channel_gaps_holdout:
        after = np.asarray(chosen.channel_gaps_holdout, float)
        ax_c.bar(
            x + 0.2, after, 0.4, color="C2", edgecolor="k", lw=0.5, label=f"with {effect} (after)"
        )
    else:
        ax_c.text(
            0.5,
            0.93,
            f"verdict {effect}: nothing added",
            transform=ax_c.transAxes,
            ha="center",
            va="top",
        )
    top = max(
        [float(np.max(before, initial=0.0))]
        + (list(chosen.channel_gaps_holdout) if chosen is not None else [])
    )
    ax_c.set_ylim(0.0, 1.25 * top or 1.0)
    ax_c.set_xticks(x, labels)
    ax_c.set_xlabel("measured channel")
    ax_c.set_ylabel("holdout gap (normalised rms error) [–]")
    ax_c.set_title("how far: holdout gap before and after")
    ax_c.legend(loc="upper left", fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
