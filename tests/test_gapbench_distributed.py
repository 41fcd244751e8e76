"""The blind benchmark on dask.distributed and resumed from its folder of case files.

The cases are independent and fixed by their seeds, so every engine must give the rows of
the sequential run exactly (all but the wall-clock ``seconds``); the sequential run's
kernels use numba's whole thread pool, a Dask task's one thread, so the comparison also
shows that no number depends on the thread count.
"""

import json
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import pendctl.gapbench.bench as bench
from pendctl.cli import main as cli_main
from pendctl.gapbench.bench import BenchCase, run_gapbench
from pendctl.gapbench.store import MANIFEST, CaseStore

CASES = [BenchCase("capsule_drag", 0.8, 11), BenchCase("sensor_bias", 0.7, 13)]
#: Short flights and two candidates keep a case near a second.
SHORT = {"duration_s": 60.0, "prior": None, "effects": ["capsule_drag", "sensor_bias"],
         "progress": False}  # fmt: skip


def _numbers(result):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in result.rows]


def _table(result):
    """The Markdown table without its wall-clock column."""
    return [line.rsplit("|", 2)[0] for line in result.markdown().splitlines()]


@pytest.fixture(scope="module")
def sequential(tmp_path_factory):
    out = tmp_path_factory.mktemp("gapbench") / "sequential"
    return run_gapbench(cases=CASES, results_dir=out, **SHORT), out


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster on 127.0.0.1 of two single-threaded workers, in this process (the
    kernels are compiled already; the Monte Carlo's engine tests start worker processes
    through the same pendctl.core.distributed.dask_client)."""
    import logging

    from distributed import LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, host="127.0.0.1", protocol="tcp",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    yield cluster
    cluster.close()


def _stub_case(case, duration_s, options):
    """A case without flights or diagnosis: a row that follows from the case alone."""
    row = {"truth": case.effect or "none", "magnitude": case.magnitude, "verdict": "none",
           "combined_with": [], "indistinguishable": [], "top2": ["none"],
           "shrink_train_pct": 0.1 * case.seed, "shrink_holdout_pct": 1 / 3 + case.seed,
           "seconds": 0.0}  # fmt: skip
    return row, {"effect": "none", "delta_bic": float("inf"), "pad": "x" * 20000}


@pytest.fixture
def stubbed(monkeypatch):
    calls = []

    def counted(case, duration_s, options):
        calls.append(case.seed)
        return _stub_case(case, duration_s, options)

    monkeypatch.setattr(bench, "_run_case", counted)
    return calls


STUB_CASES = [BenchCase(None, 0.0, seed) for seed in range(5)]


# --------------------------------------------------------------------------- engines
def _without(out, i, tmp_path):
    """A copy of the results folder ``out`` without case ``i``'s file."""
    copy = tmp_path / f"without-{i}"
    shutil.copytree(out, copy)
    (gone,) = copy.glob(f"case-{i:04d}-*.json")
    gone.unlink()
    return copy


@pytest.mark.slow  # two short diagnoses sequentially, two on the cluster
def test_cluster_by_client_and_by_address_gives_the_sequential_rows(sequential, cluster, tmp_path):
    from distributed import Client

    seq, out = sequential
    assert (seq.engine, seq.resumed_cases, seq.computed_cases) == (
        {"kind": "sequential", "workers": 1}, 0, 2)  # fmt: skip
    assert [p.name[:9] for p in sorted(out.glob("case-*.json"))] == ["case-0000", "case-0001"]
    # The sequential run's kernels ran on numba's whole pool (one thread under make test,
    # which sets NUMBA_NUM_THREADS=1), each task's on one thread.
    # Each run resumes the sequential folder without one case: that case is computed on
    # the cluster (by a Client, then by the scheduler's address), the other read back.
    with Client(cluster) as client:
        by_client = run_gapbench(cases=CASES, client=client,
                                 results_dir=_without(out, 0, tmp_path), **SHORT)  # fmt: skip
    by_address = run_gapbench(cases=CASES, scheduler=cluster.scheduler_address,
                              results_dir=_without(out, 1, tmp_path), **SHORT)  # fmt: skip
    for remote in (by_client, by_address):
        assert remote.engine == {"kind": "dask-distributed", "workers": 2}
        assert (remote.resumed_cases, remote.computed_cases) == (1, 1)
        assert _numbers(remote) == _numbers(seq) and remote.verdicts == seq.verdicts
        assert _table(remote) == _table(seq)
    assert by_client.rows[1] == seq.rows[1] and by_address.rows[0] == seq.rows[0]


class _Borrowed(str):
    """The address of the module's cluster, standing in for the LocalCluster that the
    dask-local engine starts (and closes: here, nothing)."""

    def close(self):
        pass


@pytest.mark.slow  # a short diagnosis on the cluster
def test_dask_local_gives_the_sequential_rows(sequential, cluster, monkeypatch):
    import distributed

    asked = []
    borrowed = _Borrowed(cluster.scheduler_address)
    monkeypatch.setattr(distributed, "LocalCluster", lambda **kw: asked.append(kw) or borrowed)
    local = run_gapbench(cases=CASES[:1], engine="dask-local", workers=2, **SHORT)
    assert asked[0]["n_workers"] == 2 and asked[0]["threads_per_worker"] == 1
    assert asked[0]["processes"] and asked[0]["host"] == "127.0.0.1"
    assert local.engine == {"kind": "dask-local", "workers": 2}
    assert _numbers(local) == _numbers(sequential[0])[:1]
    assert local.verdicts == sequential[0].verdicts[:1]


# --------------------------------------------------------------------------- the folder
def test_an_interrupted_run_keeps_complete_case_files_and_resumes(
    stubbed, tmp_path, interrupt_after
):
    out = tmp_path / "cases"
    stop_after_two = interrupt_after(2)
    with pytest.raises(KeyboardInterrupt):
        run_gapbench(cases=STUB_CASES, results_dir=out, progress=stop_after_two, prior=None)
    files = sorted(out.glob("case-*.json"))
    assert len(files) == 2 and stubbed == [0, 1]
    for path in files:  # complete: strict JSON, the row of its case
        data = json.loads(path.read_text(), parse_constant=lambda t: 1 / 0)
        assert data["row"]["shrink_holdout_pct"] == 1 / 3 + data["index"]
        assert data["verdict"]["delta_bic"] is None  # non-finite: null, never a token
    assert not list(out.glob(".*.tmp"))
    # A killed writer's temporary file is never a case file, and is removed on resume.
    missing = CaseStore(out, STUB_CASES, 300.0, {"prior": None}).path(2)
    stale = out / f".{missing.name}.999999999.ab.tmp"
    stale.write_text('{"index": 2')
    lines = []
    again = run_gapbench(cases=STUB_CASES, results_dir=out, progress=lines.append, prior=None)
    assert stubbed == [0, 1, 2, 3, 4] and again.computed_cases == 3 and again.resumed_cases == 2
    assert sum("resumed from" in line for line in lines) == 2 and len(lines) == 5
    assert [r["shrink_holdout_pct"] for r in again.rows] == [1 / 3 + s for s in range(5)]
    assert not list(out.glob(".*.tmp"))


def test_a_folder_of_another_benchmark_is_refused(stubbed, tmp_path, capsys):
    out = tmp_path / "cases"
    run_gapbench(cases=STUB_CASES[:2], results_dir=out, prior=None, effects=["capsule_drag"])
    before = sorted(p.name for p in out.iterdir())
    for kwargs in ({"cases": STUB_CASES[:3], "effects": ["capsule_drag"]},
                   {"cases": STUB_CASES[:2], "effects": ["sensor_bias"]},
                   {"cases": STUB_CASES[:2], "effects": ["capsule_drag"], "duration_s": 90.0},
                   {"cases": [BenchCase(None, 0.0, 9), STUB_CASES[1]],
                    "effects": ["capsule_drag"]}):  # fmt: skip
        with pytest.raises(ValueError, match=f"results_dir: {out} holds a benchmark with") as e:
            run_gapbench(results_dir=out, prior=None, **kwargs)
        assert "\n" not in str(e.value)
    assert sorted(p.name for p in out.iterdir()) == before and len(stubbed) == 2
    (out / MANIFEST).unlink()
    with pytest.raises(ValueError, match="holds case files but no manifest.json"):
        run_gapbench(cases=STUB_CASES[:2], results_dir=out, prior=None)


def test_cli_options_and_keys(stubbed, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(bench, "sealed_cases", lambda n, seed, **_: STUB_CASES[:n])
    out, js = tmp_path / "cases", tmp_path / "b.json"
    argv = ["gapbench", "--cases", "3", "--no-prior", "--quiet", "--results-dir", str(out)]
    assert cli_main([*argv, "--json", str(js)]) == 0
    data = json.loads(js.read_text())
    assert data["engine"] == {"kind": "sequential", "workers": 1}
    assert (data["resumed_cases"], data["computed_cases"], len(data["cases"])) == (0, 3, 3)
    assert cli_main([*argv, "--json", str(js)]) == 0
    assert (json.loads(js.read_text())["resumed_cases"], len(stubbed)) == (3, 3)
    capsys.readouterr()
    for bad in (["--engine", "dask-local", "--scheduler", "tcp://127.0.0.1:1"],
                ["--engine", "dask-distributed"], ["--workers", "2"],
                ["--scheduler", "tcp://127.0.0.1:1", "--scheduler-file", "s.json"]):  # fmt: skip
        never = ["--results-dir", str(tmp_path / "never"), "--json", str(tmp_path / "x.json")]
        assert cli_main([*argv[:-2], *bad, *never]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err[-1].startswith("pendctl: error: ") and "Traceback" not in "\n".join(err)
    assert not (tmp_path / "x.json").exists() and not (tmp_path / "never").exists()
    other = ["gapbench", "--cases", "4", "--no-prior", "--quiet", "--results-dir", str(out)]
    assert cli_main(other) == 2 and len(stubbed) == 3
    assert "another case list" in capsys.readouterr().err


def test_sigkill_leaves_only_complete_case_files(tmp_path):
    # The writer of the case files, loaded without the rest of pendctl so that the
    # subprocess starts in a fraction of a second, killed while it writes large cases.
    out = tmp_path / "cases"
    root = Path(bench.__file__).parents[2]
    cases = [("none", 0.0, seed) for seed in range(400)]
    script = textwrap.dedent(f"""
        import sys, types
        for name in ("pendctl", "pendctl.gapbench"):
            package = types.ModuleType(name)
            package.__path__ = [{str(root)!r} + "/" + name.replace(".", "/")]
            sys.modules[name] = package
        from pendctl.gapbench.store import CaseStore
        store = CaseStore({str(out)!r}, {cases!r}, 60.0, {{}})
        store.open()
        for i in range(len(store.keys)):
            store.write(i, {{"truth": "none", "pad": "x" * 2_000_000}}, {{}})
    """)  # fmt: skip
    proc = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.monotonic() + 60
    while len(list(out.glob("case-*.json"))) < 3 and time.monotonic() < deadline:
        assert proc.poll() is None
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    files = sorted(out.glob("case-*.json"))
    assert 3 <= len(files) < len(cases)
    for path in files:  # every visible case file is complete
        assert len(json.loads(path.read_text())["row"]["pad"]) == 2_000_000
    store = CaseStore(out, cases, 60.0, {})
    assert sorted(store.open()) == list(range(len(files)))  # and resumes: none is lost
    assert not list(out.glob(".*.tmp"))  # the killed writer's temporary file is removed


# --------------------------------------------------------------------------- threads
def test_blas_runs_on_one_thread_in_every_case_and_is_restored(monkeypatch):
    # OpenBLAS's products change in the last bits with its thread count, and Dask starts
    # its workers with one BLAS thread: the sequential engine must pin it to one as well.
    from pendctl.core.distributed import _openblas_controls, blas_threads

    controls = _openblas_controls()
    if not controls:
        pytest.skip("no OpenBLAS library found in this process")
    before = [get() for get, _ in controls]
    seen = []

    def record(case, duration_s, options):
        seen.append([get() for get, _ in controls])
        return _stub_case(case, duration_s, options)

    monkeypatch.setattr(bench, "_run_case", record)
    run_gapbench(cases=STUB_CASES[:2], prior=None, progress=False)
    assert seen == [[1] * len(controls)] * 2
    assert [get() for get, _ in controls] == before
    with blas_threads(1):
        assert [get() for get, _ in controls] == [1] * len(controls)
    assert [get() for get, _ in controls] == before
    with blas_threads(None):  # None: as they are
        assert [get() for get, _ in controls] == before


def test_the_finished_cases_of_a_folder_are_reported_without_diagnosing(
    stubbed, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "cases"
    run_gapbench(cases=STUB_CASES[:2], results_dir=out, prior=None)
    (next(out.glob("case-0000-*.json"))).unlink()  # as if case 0 had not finished yet
    report = run_gapbench(cases=STUB_CASES[:2], results_dir=out, prior=None, finished_only=True)
    assert len(stubbed) == 2  # nothing diagnosed
    assert report.case_indices == [1] and report.missing_cases == 1
    assert report.rows[0]["shrink_holdout_pct"] == 1 / 3 + 1
    text = report.markdown()
    assert text.startswith("cases: 1 finished, 1 still to diagnose")
    assert "\n| 1 | none |" in text  # the case's own index
    with pytest.raises(ValueError, match="finished_only: needs the results_dir"):
        run_gapbench(cases=STUB_CASES[:2], prior=None, finished_only=True)
    monkeypatch.setattr(bench, "sealed_cases", lambda n, seed, **_: STUB_CASES[:n])
    js = tmp_path / "b.json"
    argv = ["gapbench", "--cases", "2", "--no-prior", "--quiet", "--results-dir", str(out)]
    assert cli_main([*argv, "--finished-only", "--json", str(js)]) == 0
    data = json.loads(js.read_text())
    assert (data["case_indices"], data["missing_cases"], len(stubbed)) == ([1], 1, 2)
    assert "1 cases finished" in capsys.readouterr().err
