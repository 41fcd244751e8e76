"""3-D dumbbell throughput (``benchmarks/run.py spatial``).

Wall time of 10,000 compiled 3-D flights of 600 s (cdt311, still air, a spread of swings
and cones about the steady descent, :func:`pendctl.analysis.spatial_regimes.initial_state_spread`)
through :func:`pendctl.analysis.spatial_regimes.simulate_spatial` (``run_spatial`` on both
cores, chunks of 1,000, states kept every 0.4 s) and their classification, at the
integration steps 0.1 s and 0.2 s (target <= 2 minutes on this 2-core machine). The CPU
time over all threads is printed too: on a shared machine half of it is what two free
cores would take. At h = 0.2 s some starts diverge numerically (178 of 10,000, counted as
``tumble``): the regime maps use 0.1 s.
"""

from __future__ import annotations

import time

from pendctl.analysis.spatial_regimes import classify_batch, initial_state_spread, simulate_spatial
from pendctl.models import pack_params
from pendctl.params import preset

RUNS = 10_000
DURATION_S = 600.0


def spatial_batch_time(runs=RUNS, dt_s=0.1, duration_s=DURATION_S):
    """(simulation s, its CPU s over all threads, classification s, regime counts)."""
    p = preset("cdt311")
    S0 = initial_state_spread(p, runs, seed=1)
    t0, c0 = time.perf_counter(), time.process_time()
    Y, sample_dt = simulate_spatial(S0, pack_params(p), duration_s, dt_s, sample_dt_s=0.4)
    t1, c1 = time.perf_counter(), time.process_time()
    labels = classify_batch(Y, sample_dt)
    t2 = time.perf_counter()
    counts = {}
    for regime, _ in labels:
        counts[regime] = counts.get(regime, 0) + 1
    return t1 - t0, c1 - c0, t2 - t1, counts


def run():
    spatial_batch_time(runs=4, duration_s=10.0)  # compile or load outside the timing
    for dt in (0.1, 0.2):
        sim, cpu, cls, counts = spatial_batch_time(dt_s=dt)
        print(
            f"{RUNS} x {DURATION_S:.0f} s 3-D flights, h = {dt:g} s: simulation {sim:.1f} s "
            f"({cpu:.1f} CPU s on all threads), classification {cls:.1f} s, total "
            f"{sim + cls:.1f} s (target <= 120 s); {counts}"
        )
