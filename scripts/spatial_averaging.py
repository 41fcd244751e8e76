"""The numbers of docs/spatial.md's "Harmonic balance" section.

For each preset: the harmonic-balance planar cycle and cone (with 1, 3 and 5 harmonics of
the tilt vector) beside the shooting solutions of pendctl.analysis.spatial, with the
relative errors; then the predicted attractor at points of the regime map and of the
alpha_o continuation.

Usage::

    python scripts/spatial_averaging.py [--presets cdt311 stable three_chute] [--no-shooting]
"""

from __future__ import annotations

import argparse
import sys
import time

from pendctl.analysis import spatial as A
from pendctl.analysis import spatial_averaging as H
from pendctl.params import preset

POINTS = (
    {},
    {"CN_alpha": 0.8, "alpha_o": 0.2, "CN_alphadot": 0.75},
    {"CN_alpha": 0.2, "alpha_o": 0.5, "CN_alphadot": 1.5},
    {"CN_alpha": 0.4, "alpha_o": 0.5, "CN_alphadot": 3.0},
    {"CN_alphadot": 0.0},
    {"CN_alpha": 0.2, "alpha_o": 0.4, "CN_alphadot": 3.0},
    {"alpha_o": 0.65},
    {"alpha_o": 0.675},
    {"alpha_o": 0.7},
)


def _err(a, b):
    return f"{100.0 * (a / b - 1.0):+.2f} %"


def _preset(name, shooting):
    p = preset(name)
    cyc = A.embedded_planar_cycle(p) if shooting else None
    for n in (1, 3, 5):
        t0 = time.perf_counter()
        pl = H.balance_motion(p, "planar", link_harmonics=n)
        wall = time.perf_counter() - t0
        line = (f"{name} link_harmonics={n}: planar {pl.amplitude_rad:.5f} rad, "
                f"{pl.period_s:.4f} s, in-plane |mu| {abs(pl.in_plane_multiplier):.4f}, "
                f"transverse {abs(pl.transverse_multiplier):.4f} ({wall:.2f} s)")  # fmt: skip
        if cyc is not None:
            mu_in, mu_tr = abs(cyc.in_plane_multipliers[1]), abs(cyc.transverse_multiplier)
            line += (f"; vs shooting {cyc.amplitude_rad:.5f} "
                     f"({_err(pl.amplitude_rad, cyc.amplitude_rad)}), "
                     f"{cyc.period_s:.4f} ({_err(pl.period_s, cyc.period_s)}), "
                     f"{mu_in:.4f} ({_err(abs(pl.in_plane_multiplier), mu_in)}), "
                     f"{mu_tr:.4f} ({_err(abs(pl.transverse_multiplier), mu_tr)})")  # fmt: skip
        print(line)
    co = H.balance_motion(p, "coning")
    line = (f"{name} cone: {co.amplitude_rad:.6f} rad, Omega {co.frequency_rad_s:.6f} rad/s, "
            f"leading |mu| {co.leading_multiplier:.5f}; planar / cone amplitude "
            f"{pl.amplitude_rad / co.amplitude_rad:.4f}")  # fmt: skip
    if shooting:
        d1 = co.coefficients["d"][co.coefficients["cm_orders"] == 1][0]
        guess = [co.amplitude_rad, co.frequency_rad_s, d1.real, d1.imag, co.coefficients["e0"]]
        sh = A.coning_solution(p, guess=guess)
        mu = max(abs(m) for m in sh.floquet_multipliers[1:])
        line += (f"; shooting {sh.cone_angle_rad:.6f} "
                 f"({_err(co.amplitude_rad, sh.cone_angle_rad)}), "
                 f"{sh.rotation_rate_rad_s:.6f}, |mu| {mu:.5f}; ratio "
                 f"{cyc.amplitude_rad / sh.cone_angle_rad:.4f}")  # fmt: skip
    print(line)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="*", default=["cdt311", "stable", "three_chute"])
    parser.add_argument("--no-shooting", action="store_true")
    args = parser.parse_args(argv)
    for name in args.presets:
        _preset(name, not args.no_shooting)
    base = preset("cdt311")
    for change in POINTS:
        t0 = time.perf_counter()
        hb = H.spatial_harmonic_balance(base.replace(**change))
        wall = time.perf_counter() - t0
        parts = []
        for m in hb.motions():
            mu = m.transverse_multiplier if m.kind == "planar" else m.leading_multiplier
            parts.append(f"{m.kind} {m.amplitude_rad:.4f} rad |mu| {abs(mu):.4f}"
                         f"{' stable' if m.stable else ''}")  # fmt: skip
        print(f"cdt311 {change or 'preset'}: attractor {hb.attractor}; {'; '.join(parts)} "
              f"({wall:.2f} s)")  # fmt: skip
    hb = H.spatial_harmonic_balance(base, eq11_sign=True)
    print(f"cdt311, printed Eq. 11 sign: attractor {hb.attractor}; glide exponents "
          f"{', '.join(f'{v:.4f}' for v in hb.glide_exponents)}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
