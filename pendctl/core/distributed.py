"""Independent tasks on ``dask.distributed`` or in this process: engines, clients, results.

The long studies (the touchdown Monte Carlo, the blind benchmark of the diagnosis) cut
their work into tasks whose results depend only on their inputs, and run them on one of
a few engines: in this process, on a :class:`distributed.LocalCluster` of one
single-threaded worker process per core (``"dask-local"``), or on any cluster
(``"dask-distributed"``: a scheduler address, a scheduler file or the caller's
:class:`distributed.Client`). This module holds what every such study shares:

- :func:`resolve_engine` checks the engine options with one-line messages;
- :func:`dask_client` opens (and closes) the client of an engine;
- :func:`run_tasks` submits the tasks and hands each result to a sink in this process,
  as it arrives, so that results are written by the caller (no shared file system);
- :func:`execute_tasks` runs a study's tasks on its engine: in this process one after
  another, or on the client of :func:`dask_client` through :func:`run_tasks`, with a
  lost cluster reported as :class:`ClusterLost`;
- :func:`lost_errors` are the exceptions that mean the cluster went away;
- :func:`numba_threads` runs a task's compiled kernels on a given number of threads (one
  inside a worker process, so workers do not oversubscribe the cores);
- :func:`blas_threads` does the same for the OpenBLAS libraries that numpy and scipy
  load. Unlike the kernels' (each trajectory integrated on its own), a BLAS product's
  last bits depend on its thread count (a blocked sum split over threads); Dask starts
  its worker processes with one BLAS thread, so a task that must give the numbers of an
  in-process run pins both sides to one thread.

``distributed`` is imported only when a Dask engine is used.
"""

from __future__ import annotations

import contextlib
import os
import uuid

import numpy as np

__all__ = [
    "ClusterLost",
    "LostTasks",
    "blas_threads",
    "dask_client",
    "execute_tasks",
    "lost_errors",
    "numba_threads",
    "resolve_engine",
    "run_tasks",
]


class LostTasks(Exception):
    """The Dask side stopped delivering results (a task was cancelled)."""


class ClusterLost(RuntimeError):
    """The scheduler or its workers went away after ``computed`` of ``total`` tasks had
    handed their results to the sink; the cause is the exception's ``__cause__``."""

    def __init__(self, computed: int, total: int, cause: BaseException):
        self.computed, self.total = computed, total
        super().__init__(f"{type(cause).__name__}: {cause}")


def resolve_engine(engine, scheduler, scheduler_file, client, workers, *, engines, default):
    """The engine to use, after checking the options that go with it.

    Parameters
    ----------
    engine : str or None
        One of ``engines``; None: ``"dask-distributed"`` when a ``scheduler``,
        ``scheduler_file`` or ``client`` is given, else ``default``.
    scheduler, scheduler_file, client : optional
        At most one of them; each only with ``"dask-distributed"``.
    workers : int, optional
        A positive integer if given.
    engines : sequence of str
        The engines of the calling study.
    default : str
        Its engine on one machine.

    Returns
    -------
    str

    Examples
    --------
    >>> resolve_engine(None, "tcp://10.0.0.5:8786", None, None, None,
    ...                engines=("sequential", "dask-distributed"), default="sequential")
    'dask-distributed'
    >>> resolve_engine("sequential", "tcp://10.0.0.5:8786", None, None, None,
    ...                engines=("sequential", "dask-distributed"), default="sequential")
    Traceback (most recent call last):
    ...
    ValueError: scheduler: only used by engine 'dask-distributed', not 'sequential'
    """
    remote = [k for k, v in (("scheduler", scheduler), ("scheduler_file", scheduler_file),
                             ("client", client)) if v is not None]  # fmt: skip
    if len(remote) > 1:
        raise ValueError(f"{remote[1]}: give one of scheduler, scheduler_file and client")
    if engine is None:
        engine = "dask-distributed" if remote else default
    if engine not in engines:
        raise ValueError(f"engine: expected one of {', '.join(engines)}, got {engine!r}")
    if engine == "dask-distributed" and not remote:
        raise ValueError(
            "scheduler: engine 'dask-distributed' needs a scheduler address, a scheduler "
            "file or a client"
        )
    if remote and engine != "dask-distributed":
        raise ValueError(f"{remote[0]}: only used by engine 'dask-distributed', not {engine!r}")
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1
    ):
        raise ValueError(f"workers: expected a positive integer, got {workers!r}")
    return engine


def lost_errors():
    """Exceptions that mean the scheduler, the connection or the workers went away."""
    from distributed.client import FutureCancelledError

    errors = [LostTasks, FutureCancelledError, OSError, TimeoutError]
    with contextlib.suppress(ImportError):
        from distributed.comm.core import CommClosedError

        errors.append(CommClosedError)
    with contextlib.suppress(ImportError):
        from distributed.scheduler import KilledWorker

        errors.append(KilledWorker)
    import asyncio
    import concurrent.futures

    errors += [asyncio.CancelledError, concurrent.futures.CancelledError]
    return tuple(errors)


@contextlib.contextmanager
def dask_client(engine, scheduler, workers, client=None, scheduler_file=None, security=None):
    """The client of a Dask engine and its number of workers, as a context manager.

    A caller's ``client`` is used as is and not closed; ``"dask-distributed"`` connects
    to ``scheduler`` or ``scheduler_file`` (with ``security``, TLS settings, if given);
    ``"dask-local"`` starts a LocalCluster of ``workers`` single-threaded processes
    (default one per core) on the loopback interface and closes it afterwards.
    """
    import logging

    from distributed import Client, LocalCluster

    if client is not None:  # the caller's: neither started nor closed here
        yield client, max(1, len(client.nthreads()))
        return
    if engine == "dask-distributed":
        kwargs = {"timeout": "30s"}
        if security is not None:
            kwargs["security"] = security
        if scheduler_file is not None:
            client = Client(scheduler_file=str(scheduler_file), **kwargs)
        else:
            client = Client(scheduler, **kwargs)
        try:
            yield client, max(1, len(client.nthreads()))
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    # The scheduler serves HTTP (health, metrics) even without a dashboard: a free
    # loopback port rather than 8787 on every interface.
    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    client = Client(cluster)
    try:
        yield client, n
    finally:
        client.close()
        cluster.close()


def run_tasks(client, func, tasks, sink, *, prefix):
    """Run ``func(*args)`` for each ``(index, args)`` of ``tasks`` on ``client``.

    Each result goes to ``sink(index, result)`` in this process as soon as it arrives
    (in completion order). An error inside a task is raised as the task's own exception;
    a cancelled task (the scheduler or the workers lost) raises :class:`LostTasks`. The
    tasks not yet finished are cancelled on any exit. Keys are ``{prefix}-{token}-{index}``
    with a token unique to this call: a shared scheduler may run several studies at once.
    """
    from distributed import as_completed

    token = uuid.uuid4().hex[:12]
    futures, index = [], {}
    for k, args in tasks:
        future = client.submit(func, *args, pure=False, key=f"{prefix}-{token}-{k}")
        futures.append(future)
        index[future.key] = k
    try:
        for future in as_completed(futures):
            if future.status == "error":  # a bug in a task: its own exception
                future.result()
            if future.status != "finished":  # cancelled: the scheduler or workers lost
                raise LostTasks(f"task {index[future.key]} {future.status}")
            sink(index[future.key], future.result())
            future.release()
    finally:
        with contextlib.suppress(Exception):
            client.cancel([f for f in futures if not f.done()])


def execute_tasks(kind, tasks, sink, *, local, remote, prefix, status=None) -> int:
    """Run a study's tasks on its engine; returns the engine's number of workers.

    Parameters
    ----------
    kind : dict
        ``engine`` (of :func:`resolve_engine`), ``scheduler``, ``scheduler_file``,
        ``client`` and ``workers``.
    tasks : list of (index, args)
        The tasks to run.
    sink : callable
        ``sink(index, result)``, called in this process as each result arrives.
    local, remote : callable
        What a task runs: ``local(*args)`` with the ``"sequential"`` engine (in this
        process, in the order of ``tasks``, on one BLAS thread as a Dask worker has),
        ``remote(*args)`` on a Dask worker (a module-level function, which pins its
        kernels and BLAS with :func:`numba_threads` and :func:`blas_threads`).
    prefix : str
        The Dask keys' prefix (:func:`run_tasks`).
    status : callable, optional
        ``status(index)`` before each task of the sequential engine.

    Raises
    ------
    ClusterLost
        The scheduler, the connection or the workers were lost (:func:`lost_errors`).
    """
    if kind["engine"] == "sequential":
        for i, args in tasks:
            if status is not None:
                status(i)
            with blas_threads(1):  # as in a task: BLAS's last bits depend on its threads
                result = local(*args)
            sink(i, result)
        return 1
    lost = lost_errors()
    computed = [0]

    def counted(i, result):
        sink(i, result)
        computed[0] += 1

    try:
        with dask_client(kind["engine"], kind["scheduler"], kind["workers"], kind["client"],
                         kind["scheduler_file"]) as (client, n_workers):  # fmt: skip
            if tasks:
                run_tasks(client, remote, tasks, counted, prefix=prefix)
    except lost as exc:
        raise ClusterLost(computed[0], len(tasks), exc) from exc
    return n_workers


@contextlib.contextmanager
def numba_threads(n):
    """Run the compiled kernels called inside the block on ``n`` threads (None: as they
    are), capped at numba's thread pool, and restore the previous count afterwards."""
    import numba

    previous = numba.get_num_threads()
    if n is not None:
        numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


def _openblas_controls():
    """(get, set) thread-count functions of each OpenBLAS library loaded in this process.

    Found by name in the process's memory map (Linux), as numpy and scipy wheels load
    their own copies (``scipy_openblas64_`` and ``scipy_openblas``); elsewhere, or for
    another BLAS, the list is empty.
    """
    import ctypes

    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split()[-1] for line in maps if "openblas" in line.lower()}
    except OSError:
        return []
    controls = []
    for path in sorted(p for p in paths if ".so" in os.path.basename(p)):
        try:
            lib = ctypes.CDLL(path)  # already loaded: the same library, not a second copy
        except OSError:
            continue
        for prefix, suffix in (("scipy_openblas", "64_"), ("scipy_openblas", ""),
                               ("openblas", "64_"), ("openblas", "")):  # fmt: skip
            get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
            put = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
            if get is not None and put is not None:
                get.restype, put.argtypes = ctypes.c_int, [ctypes.c_int]
                controls.append((get, put))
                break
    return controls


@contextlib.contextmanager
def blas_threads(n):
    """Run the OpenBLAS calls inside the block on ``n`` threads (None: as they are), and
    restore the previous counts afterwards; a no-op where no OpenBLAS is found.

    The count is the library's, shared by the threads of the process: a pool that runs
    blocks of different ``n`` at once gets one of them.
    """
    controls = [] if n is None else _openblas_controls()
    previous = [get() for get, _ in controls]
    for _, put in controls:
        put(max(1, int(n)))
    try:
        yield
    finally:
        for (_, put), count in zip(controls, previous, strict=True):
            put(count)
