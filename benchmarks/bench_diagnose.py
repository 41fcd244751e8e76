"""Benchmark: ``diagnose`` on a 300-s training flight plus a 300-s holdout, full library.

Candidate fits share the machine's two cores through the simulator's parallel batch mode
(every sensitivity batch of a fit is integrated in parallel), one candidate after another.
"""

from __future__ import annotations

import time

from pendctl.diagnosis import diagnose
from pendctl.gapbench.bench import population_prior
from pendctl.gapbench.cases import make_case


def run():
    # (effect, magnitude, seed, with the aerodynamic database as prior)
    cases = [
        ("capsule_drag", 0.6, 5, False),
        (None, 0.0, 7, False),
        ("apparent_mass", 0.8, 5, True),
    ]
    for effect, magnitude, seed, with_prior in cases:
        case = make_case(effect, magnitude, seed, 300.0, 300.0)
        diagnose(case.train, case.holdout, effects=["sensor_bias"])  # compile outside timing
        prior = population_prior() if with_prior else None
        t0 = time.perf_counter()
        result = diagnose(case.train, case.holdout, prior=prior)
        wall = time.perf_counter() - t0
        print(
            f"diagnose, 300 s + 300 s, {len(result.ranking)} candidates, truth "
            f"{effect or 'none'}{' (database prior)' if with_prior else ''}: verdict "
            f"{result.verdict['effect']} in {wall:.1f} s (target <= 60 s)"
        )
