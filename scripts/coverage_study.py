"""Coverage of the output-error confidence intervals on the CDT 3-11 stand-in.

Monte Carlo over noise (and gust) seeds of ``synthetic_flight("cdt311", seed=k)``, whose
truth is the ``cdt311`` preset. Each flight is identified with ``pendctl.identify`` (five
aerodynamic parameters and the initial state, growing horizon) from a start 10-20 % off
the truth, or from the truth itself with ``--start truth``. For each parameter the table
gives the coverage of nominal 95 % intervals ``estimate +/- 1.96 s.e.`` with the
Cramer-Rao standard errors and with the colored-residual ones, the mean and standard
deviation of ``z = (estimate - truth) / s.e.`` (0 and 1 for correct intervals), the
mean ratio of the two standard errors, and the scatter of the estimates over the mean
colored standard error.

Fits run one after the other; each uses both cores through the batch simulator.

Usage::

    python scripts/coverage_study.py [--seeds 50] [--duration 300] [--start offset|truth]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from scipy.stats import binom

from pendctl.identification.parachute import identify
from pendctl.params import AERO_NAMES, preset
from pendctl.synthetic import synthetic_flight

#: Start values relative to the truth (CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot).
START_SCALE = np.array([1.1, 0.8, 0.9, 1.15, 0.85])
Z95 = 1.959963984540054


def run_study(n_seeds: int, duration_s: float, start: str, first_seed: int = 0):
    """Fit ``n_seeds`` stand-ins; returns (estimates, stderr, stderr_colored, converged)."""
    from tqdm import tqdm

    truth = preset("cdt311")
    params = (
        truth if start == "truth" else truth.with_aero_vector(truth.aero_vector() * START_SCALE)
    )
    rows = []
    for seed in tqdm(range(first_seed, first_seed + n_seeds), desc="fits", file=sys.stderr):
        est = identify(synthetic_flight("cdt311", seed=seed, duration_s=duration_s), params)
        rows.append(
            (
                [est.estimates[k][0] for k in AERO_NAMES],
                [est.estimates[k][1] for k in AERO_NAMES],
                [est.estimates[k][2] for k in AERO_NAMES],
                est.converged,
            )
        )
    estimates, stderr, stderr_colored, converged = (np.array(c) for c in zip(*rows, strict=True))
    return estimates, stderr, stderr_colored, converged


def coverage_table(estimates, stderr, stderr_colored, truth) -> str:
    """Markdown table of coverage and z statistics per parameter."""
    z_cr = (estimates - truth) / stderr
    z_col = (estimates - truth) / stderr_colored
    header = (
        "| parameter | truth | mean estimate | coverage CR | coverage colored "
        "| mean z CR | std z CR | mean z colored | std z colored "
        "| mean s.e. colored / CR | scatter / mean s.e. colored |"
    )
    lines = [header, "|" + "---|" * 11]
    for j, name in enumerate(AERO_NAMES):
        lines.append(
            f"| {name} | {truth[j]:g} | {estimates[:, j].mean():.5g} "
            f"| {100 * np.mean(np.abs(z_cr[:, j]) < Z95):.0f} % "
            f"| {100 * np.mean(np.abs(z_col[:, j]) < Z95):.0f} % "
            f"| {z_cr[:, j].mean():+.2f} | {z_cr[:, j].std(ddof=1):.2f} "
            f"| {z_col[:, j].mean():+.2f} | {z_col[:, j].std(ddof=1):.2f} "
            f"| {np.mean(stderr_colored[:, j] / stderr[:, j]):.2f} "
            f"| {estimates[:, j].std(ddof=1) / stderr_colored[:, j].mean():.2f} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50, help="number of noise seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="first seed (default 0)")
    parser.add_argument("--duration", type=float, default=300.0, help="flight length, s")
    parser.add_argument("--start", choices=("offset", "truth"), default="offset")
    args = parser.parse_args(argv)
    if args.seeds < 2:
        parser.error("--seeds: at least 2 are needed for a standard deviation")

    t0 = time.perf_counter()
    estimates, stderr, stderr_colored, converged = run_study(
        args.seeds, args.duration, args.start, args.first_seed
    )
    elapsed = time.perf_counter() - t0
    n = args.seeds
    lo, hi = (binom.ppf(q, n, 0.95) / n for q in (0.025, 0.975))
    start = "the truth" if args.start == "truth" else "10-20 % off the truth"
    print(
        f"Coverage study: {n} seeds ({args.first_seed}..{args.first_seed + n - 1}) of the "
        f"{args.duration:g}-s cdt311 stand-in, start {start}; {int(converged.sum())} of {n} "
        f"fits converged; {elapsed:.0f} s."
    )
    print()
    print(coverage_table(estimates, stderr, stderr_colored, preset("cdt311").aero_vector()))
    print()
    print(
        f"A correct 95 % interval covers between {100 * lo:.0f} and {100 * hi:.0f} % of "
        f"{n} fits (central binomial 95 % range); std z has a sampling spread of about "
        f"+/-{100 / np.sqrt(2 * (n - 1)):.0f} %. The five estimates are strongly correlated "
        "(one noise realisation moves them together), so the columns are not independent."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
