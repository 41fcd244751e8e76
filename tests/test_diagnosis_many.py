"""A diagnosis of many flights: engines, the resumable folder of job files, the command.

Every engine must give the results of the sequential run exactly (each task's kernels run
on one thread, the sequential run's on numba's whole pool, BLAS on one thread in both), so
the comparison is equality of every number, not a tolerance. The folder and command tests
replace the diagnosis of a job by a stub whose result follows from the job's records, so
that they count the jobs computed without diagnosing any.
"""

import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import pendctl
import pendctl.diagnosis.batch as batch
from pendctl.cli import main as cli_main
from pendctl.diagnosis import CandidateResult, DiagnosisResult, diagnose_many
from pendctl.flightdata import FlightData, write_flight
from pendctl.gapbench.cases import make_case

from .strictjson import strict_load

#: Two candidates' worth of work on 60-s flights keeps a job near a second.
OPTIONS = {"model": "parachute", "effects": ["capsule_drag"], "prior": None}


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    """Two jobs: a capsule-drag case given as CSV paths, a no-effect case as records."""
    where = tmp_path_factory.mktemp("flights")
    drag = make_case("capsule_drag", 0.8, 11, duration_s=60, holdout_duration_s=60)
    quiet = make_case(None, 0.0, 13, duration_s=60, holdout_duration_s=60)
    write_flight(drag.train, where / "drag-train.csv")
    write_flight(drag.holdout, where / "drag-holdout.csv")
    return [
        {
            "name": "drag",
            "train": where / "drag-train.csv",
            "holdout": [where / "drag-holdout.csv"],
        },
        (quiet.train, quiet.holdout),
    ]


@pytest.fixture(scope="module")
def sequential(flights, tmp_path_factory):
    out = tmp_path_factory.mktemp("many") / "sequential"
    return diagnose_many(flights, results_dir=out, progress=False, **OPTIONS), out


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster on 127.0.0.1 of two single-threaded workers, in this process."""
    import logging

    from distributed import LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, host="127.0.0.1", protocol="tcp",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    yield cluster
    cluster.close()


@pytest.mark.slow  # two short diagnoses sequentially, two on the cluster
def test_a_client_on_a_cluster_gives_the_sequential_results(sequential, flights, cluster):
    from distributed import Client

    seq, out = sequential
    assert (seq.names, seq.engine) == (["drag", "job-1"], {"kind": "sequential", "workers": 1})
    assert (seq.resumed_jobs, seq.computed_jobs) == (0, 2)
    assert [r.verdict["effect"] for r in seq] == ["capsule_drag", "none"]
    # Each job file holds the job's docs/cli.md diagnose JSON, strict, and reads back to it.
    for i, path in enumerate(sorted(out.glob("job-*.json"))):
        stored = json.loads(path.read_text(), parse_constant=lambda t: 1 / 0)
        assert path.name.startswith(f"job-{i:04d}-") and stored["result"] == seq[i].to_dict()
    with Client(cluster) as client:
        remote = diagnose_many(flights, client=client, progress=False, **OPTIONS)
    assert remote.engine == {"kind": "dask-distributed", "workers": 2}
    assert (remote.resumed_jobs, remote.computed_jobs) == (0, 2)
    # Every number, verdict and note identical: the JSON of each job compared whole.
    assert remote.to_dict() == seq.to_dict()
    assert remote.to_pandas().equals(seq.to_pandas())
    table = seq.to_pandas()
    columns = ["name", "verdict", "confidence", "shrink_train_pct", "shrink_holdout_pct",
               "predicted_shrink_holdout_pct"]  # fmt: skip
    assert list(table.columns) == columns
    assert table.loc[0, "shrink_holdout_pct"] == seq[0].verdict["shrink_holdout_pct"] > 0


# --------------------------------------------------------------------------- the folder
def _payload(shrink_pct: float) -> dict:
    """A diagnose JSON with one candidate, its numbers following from ``shrink_pct``."""
    cand = CandidateResult(
        "capsule_drag", {"k": shrink_pct / 7}, -12.5, 0.2, 0.1, shrink_pct, shrink_pct / 3,
        [0.1, 0.2], True, supported=True, delta_bic_holdout=math.nan,
    )  # fmt: skip
    verdict = {"effect": "capsule_drag", "confidence": "high", "shrink_holdout_pct": shrink_pct / 3}
    return {"family": "parachute", "baseline": {"gap_holdout": 0.3}, "localisation": {},
            "ranking": [cand.to_dict()], "verdict": verdict, "envelope": {},
            "discrimination": [], "notes": ["stub"]}  # fmt: skip


@pytest.fixture
def stubbed(monkeypatch):
    """Jobs "diagnosed" by a stub: the result's shrinkage is the first training sample's
    theta (records) or the length of the first training file (paths); calls counted."""
    calls = []

    def stub(train, holdout, read, options):
        first = train[0]
        value = (
            float(first.theta_rad[0])
            if isinstance(first, FlightData)
            else float(len(Path(first).read_text()))
        )
        calls.append(value)
        return _payload(value)

    monkeypatch.setattr(batch, "_run_job", stub)
    return calls


def _record(value: float) -> FlightData:
    t = np.arange(0.0, 30.0, 0.5)
    return FlightData(time_s=t, theta_rad=value + 0.1 * np.sin(t), name=f"r{value:g}")


JOBS = [(_record(v), _record(v + 0.5)) for v in (1.0, 2.0, 3.0, 4.0)]


def test_an_interrupted_batch_resumes_computing_only_the_missing_jobs(
    stubbed, tmp_path, interrupt_after
):
    out = tmp_path / "jobs"
    stop_after_two = interrupt_after(2)
    with pytest.raises(KeyboardInterrupt):
        diagnose_many(JOBS, results_dir=out, progress=stop_after_two, effects=["capsule_drag"])
    assert stubbed == [1.0, 2.0] and len(list(out.glob("job-*.json"))) == 2
    lines = []
    again = diagnose_many(JOBS, results_dir=out, progress=lines.append, effects=["capsule_drag"])
    assert stubbed == [1.0, 2.0, 3.0, 4.0]  # jobs 0 and 1 read back, not diagnosed again
    assert (again.resumed_jobs, again.computed_jobs) == (2, 2)
    assert sum("resumed from" in line for line in lines) == 2 and len(lines) == 4
    assert [r.verdict["shrink_holdout_pct"] for r in again] == [v / 3 for v in (1, 2, 3, 4)]
    # null (a number that was not finite) reads back as NaN and writes as null again.
    assert math.isnan(again[0].ranking[0].delta_bic_holdout)
    assert again[0].to_dict() == _payload(1.0)
    assert not list(out.glob(".*.tmp"))
    third = diagnose_many(JOBS, results_dir=out, progress=False, effects=["capsule_drag"])
    assert (third.resumed_jobs, third.computed_jobs, len(stubbed)) == (4, 0, 4)


def test_a_folder_of_another_batch_is_refused_in_one_line(stubbed, tmp_path):
    out, data = tmp_path / "jobs", tmp_path / "train.csv"
    data.write_text("first\n")
    jobs = [{"name": "a", "train": data, "holdout": data}, JOBS[0]]
    diagnose_many(jobs, results_dir=out, progress=False, effects=["capsule_drag"])
    before = sorted(p.name for p in out.iterdir())
    others = [
        (jobs, {"effects": ["sensor_bias"]}, "other diagnosis options"),
        (jobs, {"effects": ["capsule_drag"], "resample_dt_s": 0.2}, "other diagnosis options"),
        (jobs[:1], {"effects": ["capsule_drag"]}, "another job list"),
        ([jobs[0], JOBS[1]], {"effects": ["capsule_drag"]}, "another job list"),  # other records
    ]
    for these, options, what in others:
        with pytest.raises(ValueError, match=f"results_dir: {out} holds a diagnosis batch "
                                             f"with {what}") as err:  # fmt: skip
            diagnose_many(these, results_dir=out, progress=False, **options)
        assert "\n" not in str(err.value)
    data.write_text("second\n")  # the same path, another content: another job
    with pytest.raises(ValueError, match="another job list"):
        diagnose_many(jobs, results_dir=out, progress=False, effects=["capsule_drag"])
    assert sorted(p.name for p in out.iterdir()) == before and len(stubbed) == 2


def test_bad_jobs_are_named(tmp_path):
    there = tmp_path / "a.csv"
    there.write_text("x\n")
    for jobs, message in (
        ([(there, there), {"train": there, "holdout": tmp_path / "no.csv"}],
         r"jobs\[1\].holdout: .*no.csv: flight file not found"),
        ([(there,)], r"jobs\[0\]: expected a \(train, holdout\) pair or a mapping"),
        ([{"train": there, "holdout": there, "seed": 1}], r"jobs\[0\]: expected keys"),
        ([(there, [])], r"jobs\[0\].holdout: no record"),
    ):  # fmt: skip
        with pytest.raises(ValueError, match=message):
            diagnose_many(jobs, results_dir=tmp_path / "never")
    with pytest.raises(ValueError, match="workers: only used by engine 'dask-local'"):
        diagnose_many([(there, there)], workers=2)
    assert not (tmp_path / "never").exists()
    assert pendctl.diagnose_many is diagnose_many


# --------------------------------------------------------------------------- the command
def _jobs_file(tmp_path, lines) -> tuple:
    for k, name in enumerate(("t1.csv", "h1.csv", "t2.csv", "h2.csv"), start=1):
        (tmp_path / name).write_text("x" * k)  # the stub's result: the length
    jobs = tmp_path / "jobs.csv"
    jobs.write_text("\n".join(["# name, training and holdout records", *lines]) + "\n")
    return jobs, tmp_path / "out", tmp_path / "many.json"


def test_cli_writes_one_json_entry_per_job_and_resumes(stubbed, tmp_path, capsys):
    jobs, out, js = _jobs_file(tmp_path, ["name,train,holdout", "first,t1.csv,h1.csv",
                                          "second, t2.csv;t1.csv , h2.csv"])  # fmt: skip
    argv = ["diagnose-many", str(jobs), "--effects", "capsule_drag", "--quiet",
            "--results-dir", str(out), "--json", str(js)]  # fmt: skip
    assert cli_main(argv) == 0
    entries = strict_load(js)  # no NaN or Infinity token
    assert [e["name"] for e in entries] == ["first", "second"]
    keys = {"name", *DiagnosisResult.from_dict(_payload(1.0)).to_dict()}
    assert all(set(e) == keys for e in entries)
    # The second job's first training record is t2.csv (3 characters), the first's t1.csv.
    assert [e["verdict"]["shrink_holdout_pct"] for e in entries] == [1 / 3, 3 / 3]
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith("| job | verdict |") and table[2].startswith("| first |")
    assert len(table) == 4 and len(stubbed) == 2
    assert cli_main(argv) == 0 and len(stubbed) == 2  # resumed: nothing computed again
    assert "2 jobs resumed" in capsys.readouterr().err


@pytest.mark.parametrize(
    "lines, message",
    [
        (["name,train,holdout", "a,t1.csv,h1.csv", "b,t2.csv,gone.csv"],
         r"jobs.csv: line 4: holdout file .*gone.csv not found"),
        (["name,train,holdout", "a,t1.csv"], "jobs.csv: line 3: expected 3 fields, got 2"),
        (["name,train", "a,t1.csv"], "jobs.csv: line 2: expected the header name,train,holdout"),
        (["name,train,holdout", "a,t1.csv,h1.csv", "a,t2.csv,h2.csv"],
         "jobs.csv: line 4: name 'a' already on line 3"),
        (["name,train,holdout", "a,,h1.csv"], "jobs.csv: line 3: no train file"),
    ],
)  # fmt: skip
def test_a_bad_jobs_file_exits_2_naming_the_line_and_writes_nothing(
    stubbed, tmp_path, capsys, lines, message
):
    jobs, out, js = _jobs_file(tmp_path, lines)
    argv = ["diagnose-many", str(jobs), "--results-dir", str(out), "--json", str(js)]
    assert cli_main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pendctl: error: ")
    assert re.search(message, err[0])
    assert not out.exists() and not js.exists() and stubbed == []


def test_a_lost_cluster_is_reported_with_the_count_of_finished_jobs(tmp_path, monkeypatch):
    from pendctl.core import distributed

    def lose(*args, **kwargs):
        raise distributed.ClusterLost(1, 3, OSError("connection refused"))

    monkeypatch.setattr(distributed, "execute_tasks", lose)
    with pytest.raises(batch.DiagnosisBatchInterrupted, match="lost after 1 of 4 jobs"):
        diagnose_many(JOBS, scheduler="tcp://127.0.0.1:1", results_dir=tmp_path / "o")


def test_copying_a_folder_keeps_it_resumable(stubbed, tmp_path):
    out = tmp_path / "jobs"
    diagnose_many(JOBS[:2], results_dir=out, progress=False)
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    again = diagnose_many(JOBS[:2], results_dir=copy, progress=False)
    assert (again.resumed_jobs, len(stubbed)) == (2, 2)


def test_cli_engine_default_and_options(tmp_path, monkeypatch, capsys):
    # From four jobs on several cores the command spreads them over local processes
    # (as gapbench does); the engine options are diagnose_many's, checked before any job.
    lines = ["name,train,holdout", *(f"j{k},t1.csv,h1.csv" for k in range(4))]
    jobs, out, js = _jobs_file(tmp_path, lines)
    asked = []

    def record(jobs, **kwargs):
        asked.append((len(jobs), kwargs["engine"], kwargs["workers"]))
        return batch.DiagnosisBatch(names=[], results=[])

    monkeypatch.setattr(batch, "diagnose_many", record)
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    assert cli_main(["diagnose-many", str(jobs), "--quiet"]) == 0
    assert cli_main(["diagnose-many", str(jobs), "--engine", "sequential", "--quiet"]) == 0
    monkeypatch.setattr("os.cpu_count", lambda: 1)
    assert cli_main(["diagnose-many", str(jobs), "--workers", "3", "--quiet"]) == 0
    assert asked == [(4, "dask-local", None), (4, "sequential", None), (4, "sequential", 3)]
    monkeypatch.undo()
    capsys.readouterr()
    for bad in (["--engine", "dask-distributed"], ["--workers", "2", "--engine", "sequential"],
                ["--scheduler", "tcp://127.0.0.1:1", "--scheduler-file", "s.json"]):  # fmt: skip
        argv = ["diagnose-many", str(jobs), *bad, "--results-dir", str(out), "--json", str(js)]
        assert cli_main(argv) == 2
        assert capsys.readouterr().err.splitlines()[-1].startswith("pendctl: error: ")
    assert not out.exists() and not js.exists()
