"""The numbers and figures of docs/spatial.md's "Regimes" and "Triggers" sections.

1. Regime maps: cdt311 over C_N_alpha x alpha_o x C_N_alphadot and three_chute over
   alpha_o x C_N_alphadot, 600-s flights from a spread of initial states, classified by
   :func:`pendctl.analysis.spatial_regimes.classify_motion` (figure ``regime_map.png``).
2. The coning branch and the planar cycle continued over C_N_alphadot and alpha_o, with
   their Floquet multipliers (where either crosses the unit circle).
3. The trigger study: Monte Carlo over random shear, veer and gusts from a steady descent
   (figure ``trigger_probability.png``).

Usage::

    python scripts/spatial_regimes.py [--out build/spatial] [--initial 20] [--runs 600]
        [--skip-branch]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from pendctl.analysis import spatial_regimes as R
from pendctl.analysis import spatial_trigger as T
from pendctl.core.jsonsafe import dump_json
from pendctl.params import preset

COLORS = {"steady": "#9e9e9e", "planar": "#1f77b4", "precessing": "#ff7f0e",
          "coning": "#2ca02c", "tumble": "#d62728"}  # fmt: skip
ALPHA_O = [0.1, 0.2, 0.3, 0.4, 0.5]
CNAD = [0.0, 0.3, 0.75, 1.5, 3.0]


def _print_map(label, m):
    dom = m.dominant()
    print(f"{label}: {m.n_simulations} flights of {m.duration_s:.0f} s in {m.wall_time_s:.1f} s")
    for idx in np.ndindex(*dom.shape):
        vals = ", ".join(f"{n}={v[i]:g}" for n, v, i in zip(m.names, m.values, idx, strict=True))
        counts = " ".join(f"{r}:{c}" for r, c in zip(R.REGIMES, m.counts[idx], strict=True) if c)
        cone = f", cone {m.cone_angle_rad[idx]:.4f} rad" if m.cone_angle_rad[idx] > 0 else ""
        print(f"  {vals}: {counts}{cone}; unsettled {m.unsettled[idx]}")


def _map_panel(ax, m, title):
    """Dominant regime over (alpha_o, CN_alphadot) with the fraction that reached it."""
    dom = m.dominant()
    ao, cnad = m.values[-2], m.values[-1]
    for i in range(ao.size):
        for j in range(cnad.size):
            r = dom[i, j]
            frac = m.counts[i, j].max() / m.counts[i, j].sum()
            star = "*" if 2 * m.unsettled[i, j] > m.counts[i, j].sum() else ""
            ax.add_patch(plt_rect(j - 0.5, i - 0.5, COLORS[r]))
            ax.text(j, i, f"{r[:4]}{star}\n{frac:.0%}", ha="center", va="center", fontsize=7)
    ax.set_xlim(-0.5, cnad.size - 0.5)
    ax.set_ylim(-0.5, ao.size - 0.5)
    ax.set_xticks(range(cnad.size), [f"{v:g}" for v in cnad])
    ax.set_yticks(range(ao.size), [f"{v:g}" for v in ao])
    ax.set_xlabel(r"$C_{N\dot\alpha}$ (1/(rad/s))")
    ax.set_ylabel(r"$\alpha_o$ (rad)")
    ax.set_title(title, fontsize=9)


def plt_rect(x, y, color):
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), 1, 1, color=color, alpha=0.6)


def regime_maps(out, n_initial):
    import matplotlib.pyplot as plt

    cdt = preset("cdt311")
    cn_alpha = [0.2, 0.4, 0.8]
    m1 = R.regime_map(cdt, {"CN_alpha": cn_alpha, "alpha_o": ALPHA_O, "CN_alphadot": CNAD},
                      n_initial=n_initial)  # fmt: skip
    _print_map("cdt311", m1)
    three = preset("three_chute")
    m2 = R.regime_map(three, {"alpha_o": ALPHA_O, "CN_alphadot": CNAD}, n_initial=n_initial)
    _print_map("three_chute", m2)
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2), constrained_layout=True)
    for k, cna in enumerate(cn_alpha):
        sub = R.RegimeMap(m1.names[1:], m1.values[1:], m1.counts[k], m1.cone_angle_rad[k],
                          m1.unsettled[k], 0, 0.0, m1.duration_s, m1.dt_s)  # fmt: skip
        _map_panel(axes[k], sub, rf"cdt311, $C_{{N\alpha}}$ = {cna:g} /rad")
    _map_panel(axes[3], m2, rf"three_chute, $C_{{N\alpha}}$ = {three.CN_alpha:g} /rad")
    n = m1.n_simulations + m2.n_simulations
    wall = m1.wall_time_s + m2.wall_time_s
    fig.suptitle(f"Settled motion after 600 s (dominant regime, share of {n_initial} starts); "
                 f"{n} simulations, {wall:.0f} s wall time; * most starts still changing at 600 s",
                 fontsize=10)  # fmt: skip
    fig.savefig(out / "regime_map.png", dpi=110)
    plt.close(fig)
    dump_json({"cdt311": m1.to_dict(), "three_chute": m2.to_dict()}, out / "regime_map.json")


def branches(out):
    cdt = preset("cdt311")
    rows = {}
    for name, values in (("CN_alphadot", [3.0, 2.0, 1.5, 1.0, 0.75, 0.5, 0.3, 0.15, 0.05]),
                         ("alpha_o", [0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.65, 0.675,
                                      0.7, 0.725, 0.75])):  # fmt: skip
        t0 = time.perf_counter()
        pts = R.coning_branch(cdt, name, values)
        print(f"branch over {name} ({time.perf_counter() - t0:.0f} s):")
        for q in pts:
            print(f"  {name}={q.value:g}: coning "
                  + (f"{q.cone_angle_rad:.4f} rad, {q.period_s:.2f} s, "
                     f"|mu| {q.coning_multiplier:.4f}"
                     if q.cone_angle_rad is not None else "none")
                  + "; planar "
                  + (f"amp {q.cycle_amplitude_rad:.4f} rad, transverse |mu| "
                     f"{q.transverse_multiplier:.4f}" if q.cycle_amplitude_rad is not None
                     else "none"))  # fmt: skip
        print(f"  unit-circle crossings: {R.stability_crossings(pts)}")
        rows[name] = [q.__dict__ for q in pts]
    dump_json(rows, out / "coning_branch.json")


def trigger(out, runs):
    import matplotlib.pyplot as plt

    cdt = preset("cdt311")
    st = T.trigger_study(cdt, n_runs=runs, duration_s=600.0)
    on = st.onset_times_s
    print(f"trigger study: {runs} flights of {st.duration_s:.0f} s in {st.wall_time_s:.1f} s; "
          f"lambda {st.lam_per_s:.4f} 1/s; settled: {st.regime_counts()}")  # fmt: skip
    edges = np.logspace(-9, -2, 15)
    centres = np.sqrt(edges[1:] * edges[:-1])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for within in (20.0, 30.0, 40.0, 600.0):
        prob, n = st.onset_probability(edges, within)
        a1.semilogx(centres[n > 0], prob[n > 0], "o-", label=f"onset within {within:g} s")
        print(
            f"  P(onset <= {within:g} s) per gradient bin: "
            + " ".join(f"{c:.1e}:{p:.2f}({k})" for c, p, k in zip(centres, prob, n, strict=True))
        )
    a1.set_xlabel(r"wind gradient $|dW/dh|$ at release (1/s)")
    a1.set_ylabel("probability of pendulum onset (tilt > 0.1 rad)")
    a1.legend(fontsize=8)
    g, gust = st.gradient_per_s, st.has_gust
    a2.semilogx(g[~gust], on[~gust], ".", label="shear and veer")
    a2.semilogx(g[gust], on[gust], "x", label="with a gust")
    ref = np.logspace(-9, -2, 50)
    fit = np.median(on[~gust] + np.log(g[~gust]) / st.lam_per_s)
    a2.semilogx(ref, fit - np.log(ref) / st.lam_per_s, "k--",
                label=rf"slope $-1/\lambda$, $\lambda$ = {st.lam_per_s:.3f} 1/s")  # fmt: skip
    a2.set_xlabel(r"wind gradient $|dW/dh|$ at release (1/s)")
    a2.set_ylabel("onset time (s)")
    a2.legend(fontsize=8)
    fig.suptitle(f"cdt311 from a steady descent: {runs} simulations of 600 s, "
                 f"{st.wall_time_s:.0f} s wall time", fontsize=10)  # fmt: skip
    fig.savefig(out / "trigger_probability.png", dpi=110)
    plt.close(fig)
    resid = on[~gust] - (fit - np.log(g[~gust]) / st.lam_per_s)
    offs = np.array([r.plane_offset_rad for r, gu in zip(st.results, gust, strict=True)
                     if r.plane_offset_rad is not None and not gu])  # fmt: skip
    print(f"  onset time - (c - ln(G)/lambda): rms {np.sqrt(np.mean(resid**2)):.3f} s, "
          f"c = {fit:.3f} s; swing plane at onset vs the wind's change (no gust): max "
          f"offset {np.degrees(offs.max()):.3g} deg")  # fmt: skip
    dump_json({"gradient_per_s": g, "has_gust": gust, "onset_time_s": np.where(
        np.isfinite(on), on, -1.0), "regimes": [r.regime for r in st.results],
        "wall_time_s": st.wall_time_s, "lambda_per_s": st.lam_per_s},
        out / "trigger_study.json")  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("build/spatial"))
    parser.add_argument("--initial", type=int, default=20)
    parser.add_argument("--runs", type=int, default=600)
    parser.add_argument("--skip-branch", action="store_true")
    parser.add_argument("--only", choices=["maps", "branch", "trigger"])
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.only in (None, "maps"):
        regime_maps(args.out, args.initial)
    if args.only in (None, "trigger"):
        trigger(args.out, args.runs)
    if args.only == "branch" or (args.only is None and not args.skip_branch):
        branches(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
