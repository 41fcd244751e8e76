"""The numbers of docs/spatial.md's "Modes" section.

For each preset (and cdt311 with a reduced C_Nadot): the planar full-model cycle shot in
3-D with its out-of-plane Floquet multipliers, the growth per period of an out-of-plane
disturbance in a compiled flight, and steady coning (cone angle, rotation rate and period,
the CM's circle, the coning multipliers).

Usage::

    python scripts/spatial_modes.py [--presets cdt311 stable three_chute] [--cnad 0.75 0.3 0]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from pendctl.analysis import spatial as A
from pendctl.analysis.limit_cycle import NoLimitCycleError
from pendctl.params import preset


def _modes(label, params):
    try:
        cycle = A.embedded_planar_cycle(params)
    except NoLimitCycleError as exc:
        print(f"{label}: no planar cycle ({exc})")
        cycle = None
    if cycle is not None:
        out = ", ".join(f"{m.real:.6g}{m.imag:+.2g}j" for m in cycle.out_of_plane_multipliers)
        inp = ", ".join(f"{abs(m):.4g}" for m in cycle.in_plane_multipliers)
        print(f"{label}: cycle period {cycle.period_s:.4f} s, amplitude "
              f"{cycle.amplitude_rad:.4f} rad; in-plane |mu| [{inp}]; out-of-plane [{out}]; "
              f"transversely stable: {cycle.transversely_stable}")  # fmt: skip
        if not cycle.transversely_stable:
            flight = A.transverse_growth_from_simulation(
                params, cycle, phi_dot0_rad_s=1e-10, small_rad_s=1e-5
            )
            print(f"{label}: flight growth per period {flight.growth_per_period:.5f} "
                  f"({flight.periods_fitted} periods), ends at cone "
                  f"{flight.final_cone_angle_rad:.6f} rad")  # fmt: skip
    try:
        co = A.coning_solution(params)
    except A.NoConingError as exc:
        print(f"{label}: no coning ({exc})")
        return
    u_r, v_r, w = co.cm_velocity_rotating_fps
    mu = np.abs(co.floquet_multipliers)
    print(f"{label}: coning cone {co.cone_angle_rad:.5f} rad ({np.degrees(co.cone_angle_rad):.2f}"
          f" deg), Omega {co.rotation_rate_rad_s:.5f} rad/s, period {co.period_s:.4f} s, CM "
          f"descent {w:.3f} ft/s, speed {np.hypot(u_r, v_r):.3f} ft/s, circle "
          f"{co.cm_circle_radius_ft:.3f} ft, alpha_t {co.total_angle_of_attack_rad:.4f} rad; "
          f"|mu| {np.array2string(mu, precision=4)}; stable: {co.stable}")  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="*", default=["cdt311", "stable", "three_chute"])
    parser.add_argument("--cnad", nargs="*", type=float, default=[0.75, 0.3, 0.0])
    args = parser.parse_args(argv)
    for name in args.presets:
        _modes(name, preset(name))
    base = preset("cdt311")
    for cnad in args.cnad:
        _modes(f"cdt311 CN_alphadot={cnad:g}", base.replace(CN_alphadot=cnad))
    return 0


if __name__ == "__main__":
    sys.exit(main())
