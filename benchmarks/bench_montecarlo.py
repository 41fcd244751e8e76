"""Touchdown Monte Carlo throughput (``benchmarks/run.py montecarlo``).

The default dispersions (release 5,000-12,000 ft, descents of 150-450 s, output every
0.5 s, integration step 0.1 s). Printed:

- runs per second in one process (the ``sequential`` engine: the compiled batch kernel
  on both cores) against Dask's local cluster with 1 and 2 single-threaded worker
  processes, on 1,000 runs, wall time including the cluster's start-up (measured alone
  as well, so the compute scaling can be read off);
- the same through one worker process with two threads (the threaded alternative);
- the wall time of 10,000 runs through the default engine (``dask-local``, both cores),
  start-up included (target <= 60 s on this 2-core machine).
"""

from __future__ import annotations

import logging
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import median_time  # noqa: E402

from pendctl.montecarlo import Dispersions, run_montecarlo  # noqa: E402

RUNS = 1000
SEED = 1


def _study(runs, **kw):
    with tempfile.TemporaryDirectory() as out:
        return run_montecarlo(runs, Dispersions.default(), seed=SEED, out_dir=out, **kw)


def _startup(workers):
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    client = Client(cluster)
    client.submit(lambda: None).result()
    elapsed = time.perf_counter() - t0
    client.close()
    cluster.close()
    return elapsed


def _threaded():
    from distributed import LocalCluster

    cluster = LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, host="127.0.0.1", protocol="tcp",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    try:
        _study(RUNS, scheduler=cluster.scheduler_address)
    finally:
        cluster.close()


def run():
    _study(20, engine="sequential")  # load the compiled kernels outside the timing
    t_seq = median_time(lambda: _study(RUNS, engine="sequential"), repeat=3)
    print(
        f"{RUNS} runs, one process (numba on 2 threads): {t_seq:.1f} s, {RUNS / t_seq:.0f} runs/s"
    )
    times = {}
    for workers in (1, 2):
        start = median_time(lambda w=workers: _startup(w), repeat=3)
        times[workers] = median_time(
            lambda w=workers: _study(RUNS, engine="dask-local", workers=w), repeat=3
        )
        t = times[workers]
        print(
            f"{RUNS} runs, dask local, {workers} worker(s): {t:.1f} s, {RUNS / t:.0f} runs/s "
            f"(start-up alone {start:.1f} s; compute {RUNS / max(t - start, 1e-9):.0f} runs/s)"
        )
    print(f"  scaling 1 -> 2 workers: {times[1] / times[2]:.2f}x (wall, start-up included)")
    t = median_time(_threaded, repeat=3)
    print(
        f"{RUNS} runs, one worker process with 2 threads (through a scheduler): {t:.1f} s, "
        f"{RUNS / t:.0f} runs/s"
    )

    t0 = time.perf_counter()
    mc = _study(10_000)
    wall = time.perf_counter() - t0
    print(
        f"10,000 runs, dask local ({mc.engine['workers']} workers, start-up included): "
        f"{wall:.1f} s, {10_000 / wall:.0f} runs/s (target <= 60 s)"
    )
    ex = mc.exceedance()
    for name, block in ex.items():
        lo, hi = block["ci95"]
        print(f"  P({name} > {block['limit']:g}) = {block['probability']:.4f} [{lo:.4f}, {hi:.4f}]")
