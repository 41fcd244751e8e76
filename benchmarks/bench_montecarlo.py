"""Touchdown Monte Carlo throughput (``benchmarks/run.py montecarlo``).

The default dispersions (release 5,000-12,000 ft, descents of 150-450 s, output every
0.5 s, integration step 0.1 s). Printed side by side, on 1,000 runs, wall time with any
cluster's start-up included (the start-up alone as well): runs per second in one process
(``threads``, the default: one chunk per core at a time, each kernel on one thread;
``sequential``: one chunk at a time, the kernel on every core), Dask's local
cluster with 1 and 2 single-threaded worker processes, and one worker process with two
threads through a scheduler address; then the wall time of 10,000 runs through the
default engine (target <= 30 s on this 2-core machine at low load).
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
    rows = [
        ("threads (one process, a chunk per core)", 0.0,
         median_time(lambda: _study(RUNS, engine="threads"), repeat=3)),
        ("sequential (one process, numba on every core)", 0.0,
         median_time(lambda: _study(RUNS, engine="sequential"), repeat=3)),
    ]  # fmt: skip
    for workers in (1, 2):
        start = median_time(lambda w=workers: _startup(w), repeat=3)
        t = median_time(lambda w=workers: _study(RUNS, engine="dask-local", workers=w), repeat=3)
        rows.append((f"dask-local, {workers} worker process(es)", start, t))
    rows.append(("1 worker process x 2 threads, by address", 0.0, median_time(_threaded, 3)))
    print(f"{RUNS} runs per engine (wall, start-up included):")
    print(f"  {'engine':<48} {'wall s':>7} {'runs/s':>7} {'start-up s':>10}")
    for name, start, t in rows:
        print(f"  {name:<48} {t:7.1f} {RUNS / t:7.0f} {start:10.1f}")

    t0 = time.perf_counter()
    mc = _study(10_000)
    wall = time.perf_counter() - t0
    print(
        f"10,000 runs, default engine ({mc.engine['kind']}): {wall:.1f} s, "
        f"{10_000 / wall:.0f} runs/s (target <= 30 s)"
    )
    classes = mc.run_classes()
    print("  " + ", ".join(f"{v['count']} {k}" for k, v in classes.items()))
    for name, block in mc.exceedance().items():
        lo, hi = block["ci95"]
        print(f"  P({name} > {block['limit']:g}) = {block['probability']:.4f} [{lo:.4f}, {hi:.4f}]")
