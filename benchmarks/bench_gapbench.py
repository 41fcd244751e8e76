"""The blind benchmark's engines side by side (``benchmarks/run.py gapbench``).

Four short sealed cases (60-s train and holdout flights, two candidates, the flights
alone), wall time with the cluster's start-up included, median of three runs:
``sequential`` (the default on one machine) against ``dask-local`` with two
single-threaded worker processes, and the same cluster started beforehand (its client
passed: the cases alone); and whether the rows agree (all but ``seconds``).
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import median_time  # noqa: E402

from pendctl.gapbench import run_gapbench, sealed_cases  # noqa: E402

OPTIONS = {"duration_s": 60.0, "prior": None, "effects": ["capsule_drag", "sensor_bias"],
           "progress": False}  # fmt: skip


def _numbers(result):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in result.rows]


def run():
    from distributed import Client, LocalCluster

    cases = sealed_cases(12, 2026)[:4]
    results = {}

    def bench(engine, **kw):
        results[engine] = run_gapbench(cases=cases, engine=engine, **kw, **OPTIONS)

    bench("sequential")  # compile outside the timing
    t_seq = median_time(lambda: bench("sequential"), repeat=3)
    t_local = median_time(lambda: bench("dask-local", workers=2), repeat=3)
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    with cluster, Client(cluster) as client:
        bench("dask-distributed", client=client)  # the workers' first use of the kernels
        t_warm = median_time(lambda: bench("dask-distributed", client=client), repeat=3)
    same = all(_numbers(r) == _numbers(results["sequential"]) for r in results.values())
    print(f"gapbench, {len(cases)} cases of 60 s + 60 s: sequential {t_seq:.1f} s; "
          f"dask-local, 2 workers: {t_local:.1f} s with start-up (x{t_local / t_seq:.2f}), "
          f"{t_warm:.1f} s on a running cluster (x{t_warm / t_seq:.2f}); "
          f"rows identical: {same}")  # fmt: skip


if __name__ == "__main__":
    run()
