"""Touchdown runs in batches, on Dask or in-process, streamed to resumable Parquet chunks.

A study of ``runs`` runs is cut into chunks of ``chunk_size`` consecutive run indices.
One task computes one chunk: it draws the chunk's inputs (each run from (seed, run
index) alone, :func:`~pendctl.montecarlo.dispersions.draw_runs`), integrates them
through the batch simulator and finds each touchdown. The client writes every finished
chunk to ``chunk-<k>.parquet`` in the output folder, atomically (a temporary file, then
a rename), so a file that exists is complete. A run that is started again on the same
folder skips the chunks it finds; a manifest in the folder guards against mixing
studies (a different seed, dispersion, parameter set or step). The final table is the
concatenation sorted by run index, checked to hold every run once.

Engines: ``"threads"`` (the default: this process, one chunk per core at a time on a
pool of threads; the compiled kernels release the GIL, so one thread integrates while
another draws inputs and finds touchdowns), ``"sequential"`` (this process, one chunk at
a time, the batch kernel in parallel over the chunk's trajectories), ``"dask-local"``
(a :class:`distributed.LocalCluster` of one single-threaded worker process per core, no
set-up) and ``"dask-distributed"`` (any ``dask.distributed`` cluster: a scheduler
address, a scheduler file or the caller's client). Inside a Dask task, as in a thread of
the pool, the kernel runs on one thread so workers do not oversubscribe the cores. Every
trajectory is integrated on its own with a fixed step, and a run's numbers depend only
on its inputs and its group (fixed by the study), so every engine, worker count and
thread count gives bit-identical results on one machine (the kernels are compiled for
the host CPU, so a cluster of different CPUs may differ in the last bits).
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

from ..core.distributed import dask_client as _dask_client
from ..core.distributed import lost_errors as _lost_errors
from ..core.distributed import resolve_engine, run_tasks
from ..core.progress import progress_enabled, tqdm_bar
from ..model.domain import ALPHA_LIMIT_RAD, VALIDITY_LIMITS, first_exit
from ..params import Parameters, parameter_set_argument, preset
from .dispersions import Dispersions, draw_runs
from .flights import capsule_altitude, capsule_velocity, simulate_runs
from .storage import (
    RESULTS,
    StudyFolderBusy,
    _chunk_complete,
    _chunk_path,
    _collect,
    _folder_lock,
    _prepare_out_dir,
    _write_parquet,
    default_out_dir,
    load_results,
)
from .study import Study, simulate_chunk

__all__ = [
    "ENGINES",
    "capsule_velocity",
    "capsule_altitude",
    "simulate_runs",
    "Study",
    "simulate_chunk",
    "run_montecarlo",
    "load_results",
    "default_out_dir",
    "StudyInterrupted",
    "StudyFolderBusy",
    "VALIDITY_LIMITS",
    "ALPHA_LIMIT_RAD",
    "first_exit",
]

ENGINES = ("threads", "sequential", "dask-local", "dask-distributed")


class StudyInterrupted(RuntimeError):
    """The computation stopped before every chunk was written (the scheduler or its
    workers were lost); the folder holds the finished chunks and the study resumes."""

    def __init__(self, message, out_dir, runs_present, runs):
        super().__init__(message)
        self.out_dir, self.runs_present, self.runs = out_dir, runs_present, runs


def _progress(total, initial, progress):
    return tqdm_bar(
        total, desc="montecarlo", unit="run", initial=initial,
        disable=not progress_enabled(progress), smoothing=0.1,
    )  # fmt: skip


def _run_sequential(study, todo, runs, sink, numba_threads):
    for k in todo:
        sink(k, simulate_chunk(study, k, runs, numba_threads))


def _run_threads(study, todo, runs, sink, threads):
    """Chunks on ``threads`` threads, each kernel on one; results sunk in this thread.

    At most two chunks per thread are in flight, so memory stays bounded; a chunk's
    numbers do not depend on the thread that computes it.
    """
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    pending = {}
    queue = list(reversed(todo))
    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="pendctl-mc") as pool:
        try:
            while queue or pending:
                while queue and len(pending) < 2 * threads:
                    k = queue.pop()
                    pending[pool.submit(simulate_chunk, study, k, runs, 1)] = k
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in sorted(done, key=pending.get):
                    sink(pending.pop(future), future.result())
        finally:  # an error or an interrupt: drop the chunks not yet started
            for future in pending:
                future.cancel()


def _run_dask(client, study, todo, runs, sink):
    run_tasks(client, simulate_chunk, [(k, (study, k, runs, 1)) for k in todo], sink,
              prefix="pendctl-mc")  # fmt: skip


@parameter_set_argument(optional=True)
def run_montecarlo(
    runs: int,
    dispersions: Dispersions | None = None,
    *,
    params: Parameters | None = None,
    seed: int = 0,
    engine: str | None = None,
    scheduler: str | None = None,
    scheduler_file=None,
    client=None,
    security=None,
    workers: int | None = None,
    out_dir=None,
    chunk_size: int = 250,
    dt_s: float = 0.5,
    max_step_s: float = 0.1,
    overwrite: bool = False,
    progress="auto",
    max_chunks: int | None = None,
):
    """Run (or resume) a touchdown Monte Carlo study.

    Parameters
    ----------
    runs : int
        Number of runs.
    dispersions : Dispersions, optional
        Dispersed inputs and limits; default :meth:`Dispersions.default`.
    params : Parameters, optional
        Nominal parameter set; default ``cdt311``.
    seed : int
        Study seed; run i's inputs come from (seed, i) alone.
    engine : {"threads", "sequential", "dask-local", "dask-distributed"}, optional
        Default ``"dask-distributed"`` when a ``scheduler``, ``scheduler_file`` or
        ``client`` is given, else ``"threads"`` (the fastest on one machine: no
        start-up, one chunk per core at a time; docs/montecarlo.md).
    scheduler : str, optional
        Address of a ``dask.distributed`` scheduler (e.g. ``"tcp://10.0.0.5:8786"``);
        its workers must import pendctl and, to write nothing themselves, need no
        shared file system (chunks come back to this process).
    scheduler_file : path, optional
        A scheduler file (``dask scheduler --scheduler-file``) instead of the address.
    client : distributed.Client, optional
        A client of the caller's (any cluster); used as is, not closed.
    security : distributed.Security, optional
        TLS settings passed to the client this function opens.
    workers : int, optional
        Threads of the ``"threads"`` engine or worker processes of the local cluster
        (default: one per core).
    out_dir : path, optional
        Folder of the chunk files, the manifest and ``results.parquet``; an existing
        folder of the same study is resumed. Default :func:`default_out_dir`, one
        folder per study under ``montecarlo-results``.
    chunk_size : int
        Runs per task and per file.
    dt_s, max_step_s : float
        Output interval and longest integration step, s (see the module notes).
    overwrite : bool
        Discard what ``out_dir`` holds instead of resuming it.
    progress : "auto", bool or None
        A progress bar on stderr: ``"auto"`` (default) when stderr is a terminal, True
        always, False or None never (:mod:`pendctl.core.progress`).
    max_chunks : int, optional
        Compute at most this many missing chunks, then stop and return what the folder
        holds (the table then lacks runs; a later call completes it).

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    StudyFolderBusy
        Another process holds the folder's lock.
    StudyInterrupted
        The Dask scheduler or its workers were lost; the finished chunks are kept and
        the same call resumes.

    Examples
    --------
    >>> import tempfile
    >>> from pendctl.montecarlo import Dispersions, run_montecarlo
    >>> d = Dispersions.default().replace(inputs={"release.altitude_ft": 1500.0})
    >>> mc = run_montecarlo(4, d, seed=3, engine="sequential", out_dir=tempfile.mkdtemp())
    >>> len(mc.table), mc.complete, bool(mc.table["reached_ground"].all())
    (4, True, True)
    """
    from .results import MonteCarloResult

    if isinstance(runs, bool) or not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise ValueError(f"runs: expected a positive integer, got {runs!r}")
    runs = int(runs)
    engine = _resolve_engine(engine, scheduler, scheduler_file, client, workers)
    study = Study(
        dispersions if dispersions is not None else Dispersions.default(),
        params if params is not None else preset("cdt311"),
        seed,
        chunk_size,
        float(dt_s),
        float(max_step_s),
    )
    draw_runs(study.dispersions, study.params, study.seed, [0])  # bad draws: before any file
    out_dir = Path(out_dir) if out_dir is not None else default_out_dir(study, runs)
    with _folder_lock(out_dir):
        _prepare_out_dir(out_dir, study, overwrite)
        n_chunks = math.ceil(runs / study.chunk_size)
        missing = [
            k
            for k in range(n_chunks)
            if not _chunk_complete(_chunk_path(out_dir, k), study.chunk_runs(k, runs))
        ]
        reused = n_chunks - len(missing)
        todo = missing if max_chunks is None else missing[: max(0, int(max_chunks))]
        done_runs = runs - sum(study.chunk_runs(k, runs).size for k in missing)
        bar = _progress(runs, done_runs, progress)
        present = [done_runs]  # counted here: a disabled bar counts nothing

        def sink(k, frame):
            _write_parquet(frame, _chunk_path(out_dir, k))
            present[0] += len(frame)
            bar.update(len(frame))

        lost = _lost_errors() if engine.startswith("dask") else ()
        start = time.perf_counter()
        try:
            if engine == "sequential":
                workers_used = 1
                if todo:
                    _run_sequential(study, todo, runs, sink, None)
            elif engine == "threads":
                workers_used = workers or os.cpu_count() or 1
                if todo:
                    _run_threads(study, todo, runs, sink, workers_used)
            else:
                cluster = _dask_client(engine, scheduler, workers, client, scheduler_file, security)
                with cluster as (dask_client, workers_used):
                    if todo:
                        _run_dask(dask_client, study, todo, runs, sink)
        except lost as exc:
            raise StudyInterrupted(
                f"the Dask cluster was lost after {present[0]} of {runs} runs "
                f"({type(exc).__name__}: {exc}); the finished chunks are kept in {out_dir}",
                out_dir, present[0], runs,
            ) from exc  # fmt: skip
        finally:
            bar.close()
        elapsed = time.perf_counter() - start
        table, complete = _collect(out_dir, study, runs, n_chunks)
        results_path = out_dir / RESULTS
        if complete:
            _write_parquet(table, results_path)
    return MonteCarloResult(
        table=table,
        runs=runs,
        seed=study.seed,
        engine={"kind": engine, "workers": int(workers_used)},
        dispersions=study.dispersions,
        params=study.params,
        results_path=results_path if complete else None,
        out_dir=out_dir,
        complete=complete,
        chunks={"computed": len(todo), "reused": reused, "total": n_chunks},
        elapsed_s=elapsed,
        integration={"dt_s": study.dt_s, "max_step_s": study.max_step_s},
    )


def _resolve_engine(engine, scheduler, scheduler_file, client, workers) -> str:
    return resolve_engine(
        engine, scheduler, scheduler_file, client, workers, engines=ENGINES, default="threads"
    )
