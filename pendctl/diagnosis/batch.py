"""A diagnosis of many flights: one :func:`~pendctl.diagnosis.diagnose` per job, in this
process or on ``dask.distributed``, resumable from a folder of one file per job.

:func:`diagnose_many` takes jobs (a training side and a holdout side each), runs each job
as one task on an engine of :mod:`pendctl.core.distributed` (``"sequential"``,
``"dask-local"``, ``"dask-distributed"``) and returns a :class:`DiagnosisBatch`. A task
returns its result's docs/cli.md ``diagnose`` JSON (:meth:`DiagnosisResult.to_dict`, strict:
non-finite numbers as null), never the object: the JSON is what a results folder can hold,
so a job read back from the folder and a job just computed (on any engine) are the same
:meth:`DiagnosisResult.from_dict` of the same data, and the payload that crosses the
network is small (the result object also holds the residual arrays). Each task runs its
kernels and BLAS on one thread (:func:`~pendctl.core.distributed.numba_threads`,
:func:`~pendctl.core.distributed.blas_threads`), the sequential engine BLAS too, so
every engine gives the same verdicts and numbers to the last bit.

With ``results_dir``, each finished job is written to ``job-<index>-<key>.json`` there
(:class:`pendctl.core.resultstore.ResultStore`: atomic files and a manifest); ``<key>``
hashes the job's definition (each record's file path and the SHA-256 of the file and of
its sidecar, or the arrays and metadata of a :class:`~pendctl.flightdata.FlightData`),
its name and the diagnosis options. A later call on the same folder computes only the
missing jobs; a folder of another job list or other options is refused
(docs/diagnosis.md, "Many flights on a cluster").
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.jsonsafe import to_json
from ..core.progress import Progress, check_progress
from ..core.resultstore import ResultStore, canonical, short_hash
from ..core.validation import require_positive
from ..flightdata import FlightData, read_flight
from ..flightdata.sidecar import sidecar_path
from .api import diagnose
from .results import DiagnosisResult

__all__ = ["DiagnosisBatch", "DiagnosisBatchInterrupted", "ENGINES", "diagnose_many"]

#: Engines of :func:`diagnose_many` (:mod:`pendctl.core.distributed`).
ENGINES = ("sequential", "dask-local", "dask-distributed")
FORMAT = "pendctl-diagnosis-jobs/1"


class DiagnosisBatchInterrupted(RuntimeError):
    """The Dask scheduler or its workers were lost before every job was diagnosed; with
    a ``results_dir`` the finished jobs are kept there and the same call resumes."""


@dataclass
class DiagnosisBatch:
    """The diagnoses of :func:`diagnose_many`, in job order.

    Attributes
    ----------
    names : list of str
        The jobs' names.
    results : list of DiagnosisResult
        One per job (rebuilt from its JSON: :meth:`DiagnosisResult.from_dict`).
    engine : dict
        Where the jobs ran: ``{"kind": engine, "workers": n}``.
    resumed_jobs, computed_jobs : int
        Jobs read back from ``results_dir``, and jobs diagnosed by this call.
    results_dir : pathlib.Path or None
        The results folder, if any.
    """

    names: list
    results: list
    engine: dict = field(default_factory=lambda: {"kind": "sequential", "workers": 1})
    resumed_jobs: int = 0
    computed_jobs: int = 0
    results_dir: Path | None = None

    def __len__(self):
        return len(self.results)

    def __getitem__(self, i):
        return self.results[i]

    def __iter__(self):
        return iter(self.results)

    def to_dict(self) -> list:
        """One entry per job: ``name`` and the keys of the job's ``diagnose`` JSON."""
        return [{"name": n, **r.to_dict()} for n, r in zip(self.names, self.results, strict=True)]

    def rows(self) -> list:
        """One summary row per job (the columns of :meth:`to_pandas`)."""
        rows = []
        for name, r in zip(self.names, self.results, strict=True):
            v = r.verdict
            best = next((c for c in r.ranking if c.effect == v["effect"]), None)
            rows.append({
                "name": name,
                "verdict": v["effect"],
                "confidence": v["confidence"],
                # The verdict's candidate; none and unexplained close nothing.
                "shrink_train_pct": best.shrink_train_pct if best else 0.0,
                "shrink_holdout_pct": v["shrink_holdout_pct"],
                "predicted_shrink_holdout_pct": v.get("predicted_shrink_holdout_pct"),
            })  # fmt: skip
        return rows

    def to_pandas(self):
        """One row per job: name, verdict, confidence, training and holdout shrinkage of
        the verdict's effect (%), predicted holdout shrinkage (%, None without one)."""
        import pandas as pd

        return pd.DataFrame(self.rows())

    def __repr__(self):
        verdicts = ", ".join(f"{n}: {r.verdict['effect']}" for n, r in
                             zip(self.names, self.results, strict=True))  # fmt: skip
        return f"DiagnosisBatch({len(self)} jobs on {self.engine['kind']}; {verdicts})"


def diagnose_many(jobs, *, engine=None, scheduler=None, scheduler_file=None, client=None,
                  workers=None, results_dir=None, progress="auto", resample_dt_s=None,
                  **options):  # fmt: skip
    """Diagnose many flights, one job per pair of training and holdout records.

    Parameters
    ----------
    jobs : sequence
        Each job a ``(train, holdout)`` pair or a mapping ``{"name", "train",
        "holdout"}`` (``name`` optional, default ``job-<k>`` for the k-th job, from 0);
        each side a record or a list of them, a record
        being a :class:`~pendctl.flightdata.FlightData` or the path of a flight CSV. A
        path is read on the worker that runs the job (:func:`~pendctl.flightdata.read_flight`,
        with its sidecar), so it must be visible to the workers under the same name
        (it is made absolute here).
    engine : {"sequential", "dask-local", "dask-distributed"}, optional
        ``"sequential"`` (the default: this process, one job after another),
        ``"dask-local"`` (a LocalCluster of ``workers`` single-threaded processes,
        default one per core) or ``"dask-distributed"`` (the default when a
        ``scheduler`` address, a ``scheduler_file`` or a ``client`` is given).
    scheduler, scheduler_file, client : optional
        The cluster of ``"dask-distributed"`` (at most one of them); a ``client`` is used
        as is and not closed.
    workers : int, optional
        Worker processes of ``"dask-local"``.
    results_dir : path, optional
        Folder of one file per finished job; a later call on it computes only the
        missing jobs (module notes).
    progress : "auto", bool, None or callable
        A bar over the jobs on stderr, or a callable called with one line per job
        (:mod:`pendctl.core.progress`).
    resample_dt_s : float, optional
        Step, s, onto which the records given as paths are resampled when read
        (:func:`~pendctl.flightdata.read_flight`); FlightData records are used as given.
    **options
        Passed to :func:`~pendctl.diagnosis.diagnose` (``model``, ``effects``,
        ``params``, ``prior``, ...) for every job.

    Returns
    -------
    DiagnosisBatch

    Raises
    ------
    ValueError
        A malformed job, a missing file (naming ``jobs[k].train`` or ``.holdout``), bad
        engine options, or a ``results_dir`` of another batch.
    DiagnosisBatchInterrupted
        The cluster was lost part way (the finished jobs stay in ``results_dir``).
    """
    from ..core.distributed import ClusterLost, execute_tasks, resolve_engine

    check_progress(progress)
    engine = resolve_engine(engine, scheduler, scheduler_file, client, workers,
                            engines=ENGINES, default="sequential")  # fmt: skip
    if workers is not None and engine != "dask-local":
        raise ValueError(f"workers: only used by engine 'dask-local', not {engine!r}")
    if "progress" in options or "train" in options or "holdout" in options:
        bad = next(k for k in ("progress", "train", "holdout") if k in options)
        raise TypeError(f"diagnose_many() got an unexpected keyword argument {bad!r}")
    if resample_dt_s is not None:
        resample_dt_s = require_positive("resample_dt_s", resample_dt_s)
    specs = [_job(job, k) for k, job in enumerate(jobs)]
    names = [s["name"] for s in specs]
    read = {"resample_dt_s": resample_dt_s}
    store = None if results_dir is None else _store(results_dir, specs, {**options, **read})
    done = {} if store is None else {i: f["result"] for i, f in store.open().items()}
    todo = [i for i in range(len(specs)) if i not in done]
    with Progress(len(specs), desc="diagnose", unit="job", progress=progress) as bar:
        for i in sorted(done):
            bar.advance(f"[{i + 1}/{len(specs)}] {names[i]} -> {done[i]['verdict']['effect']} "
                        f"(resumed from {store.directory})", short="resumed")  # fmt: skip

        def sink(i, payload):
            done[i] = payload if store is None else store.write(i, {"result": payload})["result"]
            effect = done[i]["verdict"]["effect"]
            bar.advance(f"[{i + 1}/{len(specs)}] {names[i]} -> {effect}",
                        short=f"{names[i]} -> {effect}")  # fmt: skip

        kind = dict(engine=engine, scheduler=scheduler, scheduler_file=scheduler_file,
                    client=client, workers=workers)  # fmt: skip
        tasks = [(i, (specs[i]["train"], specs[i]["holdout"], read, options)) for i in todo]
        try:
            n_workers = execute_tasks(kind, tasks, sink, local=_run_job, remote=_job_task,
                                      prefix="pendctl-diagnose",
                                      status=lambda i: bar.status(names[i]))  # fmt: skip
        except ClusterLost as exc:
            kept = f"; the finished jobs are kept in {store.directory}" if store else ""
            raise DiagnosisBatchInterrupted(
                f"the Dask cluster was lost after {exc.computed} of {len(todo)} jobs ({exc}){kept}"
            ) from exc.__cause__
    return DiagnosisBatch(
        names=names,
        results=[DiagnosisResult.from_dict(done[i]) for i in range(len(specs))],
        engine={"kind": engine, "workers": int(n_workers)},
        resumed_jobs=len(specs) - len(todo),
        computed_jobs=len(todo),
        results_dir=None if store is None else store.directory,
    )


def _job(job, k: int) -> dict:
    """A job as ``{"name", "train", "holdout"}``, each side a list of FlightData and
    absolute path strings, checked (one-line messages naming ``jobs[k]``)."""
    if isinstance(job, Mapping):
        unknown = sorted(set(job) - {"name", "train", "holdout"})
        if unknown or "train" not in job or "holdout" not in job:
            raise ValueError(
                f"jobs[{k}]: expected keys name, train and holdout, got {', '.join(map(str, job))}"
            )
        name, train, holdout = job.get("name"), job["train"], job["holdout"]
    elif isinstance(job, (list, tuple)) and len(job) == 2:
        (train, holdout), name = job, None
    else:
        raise ValueError(f"jobs[{k}]: expected a (train, holdout) pair or a mapping")
    if name is not None and not (isinstance(name, str) and name):
        raise ValueError(f"jobs[{k}].name: expected a non-empty string, got {name!r}")
    return {
        "name": name or f"job-{k}",
        "train": _side(train, f"jobs[{k}].train"),
        "holdout": _side(holdout, f"jobs[{k}].holdout"),
    }


def _side(side, label: str) -> list:
    items = [side] if isinstance(side, (FlightData, str, os.PathLike)) else list(side)
    if not items:
        raise ValueError(f"{label}: no record")
    out = []
    for item in items:
        if isinstance(item, FlightData):
            out.append(item)
        elif isinstance(item, (str, os.PathLike)):
            path = Path(item)
            if not path.is_file():
                raise ValueError(f"{label}: {path}: flight file not found")
            out.append(str(path.resolve()))
        else:
            raise ValueError(
                f"{label}: expected FlightData or a file path, got {type(item).__name__}"
            )
    return out


def _store(results_dir, specs, options) -> ResultStore:
    """The results folder of these jobs and options (module notes)."""
    opts = canonical(options)
    jobs = [canonical({"name": s["name"], "train": [_describe(r) for r in s["train"]],
                       "holdout": [_describe(r) for r in s["holdout"]]})
            for s in specs]  # fmt: skip
    keys = [short_hash(opts + text) for text in jobs]
    manifest = {
        "format": FORMAT,
        "n_jobs": len(jobs),
        "options": opts,
        "jobs": [{"key": key, "job": job} for key, job in zip(keys, jobs, strict=True)],
    }
    compared = (("options", "other diagnosis options"), ("jobs", "another job list"))
    return ResultStore(results_dir, keys, manifest, compared=compared, noun="job",
                       study="diagnosis batch", contents="diagnosis jobs")  # fmt: skip


def _describe(record) -> dict:
    """What a job's result depends on of one record: its file and the file's content
    (with the sidecar's), or the record's arrays and metadata."""
    if isinstance(record, str):
        sidecar = sidecar_path(record)
        return {
            "path": record,
            "sha256": _file_digest(record),
            "sidecar_sha256": _file_digest(sidecar) if sidecar.is_file() else None,
        }
    digest = hashlib.sha256()
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        items = sorted(value.items()) if f.name == "extras" else [(f.name, value)]
        for key, item in items:
            digest.update(key.encode())
            if isinstance(item, np.ndarray):
                digest.update(f"{item.dtype}{item.shape}".encode())
                digest.update(np.ascontiguousarray(item).tobytes())
            else:
                digest.update(canonical(item).encode())
    return {"flight_sha256": digest.hexdigest()}


def _file_digest(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _run_job(train, holdout, read, options) -> dict:
    """One job: its records read (paths, with the ``read`` options of
    :func:`~pendctl.flightdata.read_flight`), diagnosed, and the result as strict JSON."""
    read = {"kind": "pendulum" if options.get("model") == "pendulum" else "parachute", **read}
    train = [read_flight(r, **read) if isinstance(r, str) else r for r in train]
    holdout = [read_flight(r, **read) if isinstance(r, str) else r for r in holdout]
    result = diagnose(train, holdout, **options, progress=False)  # one bar: the jobs'
    return to_json(result.to_dict(), nonfinite="null")


def _job_task(train, holdout, read, options) -> dict:
    """One job as a Dask task: the compiled kernels and BLAS on one thread each (the
    kernels' numbers do not depend on it, BLAS's do: the sequential engine pins it too)."""
    from ..core.distributed import blas_threads, numba_threads

    with numba_threads(1), blas_threads(1):
        return _run_job(train, holdout, read, options)
