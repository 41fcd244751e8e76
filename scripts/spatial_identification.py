"""The numbers of docs/spatial.md's "Identification in 3-D" section.

Synthetic cdt311 flights flown in 3-D (``synthetic_flight(..., model="spatial")``, the
built-in winds with their crosswind, the built-in noise), each identified twice: with the
spatial model on the planar and out-of-plane channels, and with the planar model on the
planar channels alone. Prints, per seed, the errors of the five aerodynamic parameters in
colored standard errors, and over the seeds the coverage of the colored 95 % intervals
and the median absolute error in per cent of the truth.

Usage::

    python scripts/spatial_identification.py [--seeds 12] [--duration 100] [--phi0 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pendctl.analysis.spatial_regimes import classify_motion
from pendctl.identification.parachute import identify
from pendctl.params import AERO_NAMES, preset
from pendctl.synthetic import synthetic_flight


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--duration", type=float, default=100.0)
    parser.add_argument("--phi0", type=float, default=5.0, help="initial phi, deg")
    parser.add_argument("--phi-dot0", type=float, default=0.0, help="initial phi rate, deg/s")
    args = parser.parse_args(argv)
    truth = preset("cdt311")
    values = np.array([getattr(truth, k) for k in AERO_NAMES])
    z, pct, status = {"spatial": [], "planar": []}, {"spatial": [], "planar": []}, {}
    for seed in range(args.seeds):
        flight = synthetic_flight(
            "cdt311", seed=seed, duration_s=args.duration, model="spatial",
            phi0_deg=args.phi0, phi_dot0_deg_s=args.phi_dot0,
        )  # fmt: skip
        regime, modes = classify_motion(
            flight.time_s, flight.extras["theta_true_rad"], flight.extras["phi_true_rad"],
            window_s=args.duration / 2,
        )  # fmt: skip
        line = (
            f"seed {seed:2d}: {regime} over the second half (mode ratio {modes.mode_ratio:.2f}, "
            f"plane turning at {modes.precession_rate_rad_s:+.3f} rad/s, trend "
            f"{modes.swing_trend:.2f})"
        )
        for model in ("spatial", "planar"):
            t0 = time.perf_counter()
            est = identify(flight, model=model)
            seconds = time.perf_counter() - t0
            e = np.array([est.estimates[k][0] for k in AERO_NAMES])
            se = np.array([est.estimates[k][2] for k in AERO_NAMES])
            z[model].append((e - values) / se)
            pct[model].append(100 * np.abs(e - values) / np.abs(values))
            status.setdefault(model, []).append(est.status)
            line += f" | {model} {est.status} {seconds:.1f} s z " + " ".join(
                f"{v:+.1f}" for v in z[model][-1]
            )
        print(line, flush=True)
    for model in ("spatial", "planar"):
        zz, pp = np.array(z[model]), np.array(pct[model])
        cover = np.mean(np.abs(zz) <= 1.96, axis=0)
        print(
            f"{model}: converged {status[model].count('converged')}/{args.seeds}; "
            "coverage of colored 95 % intervals "
            + ", ".join(f"{k} {c:.2f}" for k, c in zip(AERO_NAMES, cover, strict=True))
            + "; median |error| % "
            + ", ".join(f"{k} {m:.2f}" for k, m in zip(AERO_NAMES, np.median(pp, 0), strict=True))
        )


if __name__ == "__main__":
    main()
