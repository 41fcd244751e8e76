"""Monte Carlo under faults: folder lock, lost scheduler, resume, refused parameters."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pendctl
from pendctl.cli import main as cli_main
from pendctl.montecarlo import (
    Dispersions,
    Study,
    StudyFolderBusy,
    Uniform,
    default_out_dir,
    run_montecarlo,
    save_dispersions,
)
from pendctl.montecarlo import runner as mc_runner

P = pendctl.preset("cdt311")
TINY = Dispersions.default().replace(inputs={"release.altitude_ft": Uniform(1500.0, 2000.0)})


def _strict(text):
    def refuse(token):
        raise ValueError(f"non-JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def test_default_folder_is_one_per_study():
    a = default_out_dir(Study(TINY, P, 1), 100)
    assert a == default_out_dir(Study(TINY, P, 1), 100)  # the same command resumes it
    others = {
        default_out_dir(Study(TINY, P, 2), 100),
        default_out_dir(Study(TINY, P, 1), 200),
        default_out_dir(Study(Dispersions.default(), P, 1), 100),
        default_out_dir(Study(TINY, P.replace(L_ft=240.0), 1), 100),
    }
    assert a not in others and len(others) == 4
    assert a.parent == Path("montecarlo-results") and a.name.startswith("cdt311-seed1-runs100-")


def test_a_second_writer_is_refused(tmp_path):
    out = tmp_path / "study"
    with mc_runner._folder_lock(out):
        with pytest.raises(StudyFolderBusy, match="in use by a running study"):
            run_montecarlo(2, TINY, seed=1, out_dir=out, overwrite=True)
        code = cli_main(["montecarlo", "--runs", "2", "--seed", "1", "--out-dir", str(out),
                         "--overwrite"])  # fmt: skip
        assert code == 2
    assert not any(out.glob("chunk-*"))  # nothing was written by the refused writers


@pytest.mark.slow  # imports distributed
def test_lost_scheduler_is_one_line_with_the_resume_command(tmp_path, monkeypatch, capsys):
    from distributed.client import FutureCancelledError

    out = tmp_path / "study"
    out.mkdir()
    (out / ".results.parquet.abc.tmp").write_bytes(b"x" * 10)  # left by a killed writer
    d = tmp_path / "d.toml"
    save_dispersions(TINY, d)

    def lost(client, study, todo, runs, sink):
        sink(todo[0], mc_runner.simulate_chunk(study, todo[0], runs))
        raise FutureCancelledError("pendctl-mc-x", "scheduler-connection-lost")

    monkeypatch.setattr(mc_runner, "_run_dask", lost)
    monkeypatch.setattr(mc_runner, "_dask_client", _no_cluster)
    argv = ["montecarlo", "--runs", "4", "--chunk-size", "2", "--seed", "5", "--dispersions",
            str(d), "--engine", "dask-local", "--out-dir", str(out), "--json",
            str(tmp_path / "m.json")]  # fmt: skip
    assert cli_main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err)
    last = err[-1]
    assert last.startswith("pendctl: error: study incomplete:") and "2 of 4 runs" in last
    assert f"resume with: pendctl montecarlo --runs 4 --seed 5 --dispersions {d}" in last
    assert not (tmp_path / "m.json").exists() and not list(out.glob(".*.tmp"))
    monkeypatch.undo()
    # The printed command resumes: one chunk reused, one computed.
    resume = last.split("resume with: pendctl ")[1].split()
    resume[resume.index("dask-local")] = "sequential"
    assert cli_main(resume) == 0
    data = _strict((tmp_path / "m.json").read_text())
    assert data["complete"] and data["chunks"] == {"computed": 1, "reused": 1, "total": 2}


class _no_cluster:
    def __init__(self, *args):
        pass

    def __enter__(self):
        return None, 1

    def __exit__(self, *exc):
        return False


def test_parameters_the_study_ignores_are_refused(tmp_path, capsys):
    out = tmp_path / "r"
    code = cli_main(["montecarlo", "--runs", "2", "--param", "rho_slug_ft3=1e-3",
                     "--out-dir", str(out)])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and "rho_slug_ft3" in err and "standard atmosphere" in err
    assert not out.exists()
    d = tmp_path / "d.toml"
    save_dispersions(TINY.replace(aero=TINY.aero.__class__(mean=dict(zip(
        pendctl.params.AERO_NAMES, (0.8, -0.2, 0.3, 0.4, 1.5), strict=True)))), d)  # fmt: skip
    code = cli_main(["montecarlo", "--runs", "2", "--dispersions", str(d), "--param",
                     "CN_alpha=0.3", "--out-dir", str(out)])  # fmt: skip
    assert code == 2 and "CN_alpha" in capsys.readouterr().err


def test_a_study_where_no_run_lands_reports_it(tmp_path, capsys):
    toml = tmp_path / "runaway.toml"
    toml.write_text(
        "[aero]\nstd = {}\nmean = { CA0 = 0.72, CA_alpha = -0.45, alpha_o = 0.456, "
        "CN_alpha = 0.23, CN_alphadot = 1.85 }\n[release]\naltitude_ft = 2000.0\n"
        "swing_amplitude_deg = 14.0\n"
    )
    out = tmp_path / "m.json"
    code = cli_main(["montecarlo", "--runs", "2", "--dispersions", str(toml), "--out-dir",
                     str(tmp_path / "r"), "--json", str(out)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0 and "no run landed" in err and "Traceback" not in err
    data = _strict(out.read_text())
    assert data["runs_by_class"]["left_validity"]["count"] == 2
    assert data["touchdown"]["swing_angle_deg"]["max"] is None
    assert data["exceedance"]["swing_angle_deg"]["counting_not_landed"]["probability"] == 1.0


@pytest.mark.slow
def test_sigkill_and_resume_lose_and_duplicate_nothing(tmp_path):
    """A study process killed mid-run is resumed to the same table as one uninterrupted."""
    d = tmp_path / "d.toml"
    save_dispersions(TINY, d)
    out = tmp_path / "study"
    argv = ["montecarlo", "--runs", "24", "--seed", "3", "--dispersions", str(d),
            "--chunk-size", "2", "--out-dir", str(out)]  # fmt: skip
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-m", "pendctl.cli", *argv], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 120.0
        while len(list(out.glob("chunk-*.parquet"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(30)
    written = len(list(out.glob("chunk-*.parquet")))
    assert 2 <= written < 12  # killed mid-run
    resumed = run_montecarlo(24, TINY, seed=3, chunk_size=2, out_dir=out)
    assert resumed.complete and resumed.chunks["reused"] >= 2
    whole = run_montecarlo(24, TINY, seed=3, chunk_size=2, out_dir=tmp_path / "whole")
    assert resumed.table.columns.equals(whole.table.columns)
    for col in whole.table.columns:
        np.testing.assert_array_equal(resumed.table[col], whole.table[col], err_msg=col)
    np.testing.assert_array_equal(resumed.table["run_index"], np.arange(24))


def test_an_endless_descent_is_refused_before_any_work(tmp_path, capsys):
    # Weights of 0.01 lbf under 50 canopies, each value inside its physical range:
    # V_ss = sqrt(2 W / (n S C_A(0) rho)) ~ 0.006 ft/s, a descent of 1e6 s whose wind tables
    # alone would take gigabytes. (n_chutes = 1e18 is refused earlier, by its range.)
    out = tmp_path / "r"
    code = cli_main(["montecarlo", "--runs", "5", "--param", "W_L_lbf=0.01", "--param",
                     "W_C_lbf=0.01", "--param", "n_chutes=50", "--out-dir", str(out)])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and "would descend for" in err and not out.exists()


def test_a_study_with_no_chunk_yet_has_a_strict_json(tmp_path):
    mc = run_montecarlo(10, TINY, seed=1, out_dir=tmp_path / "r", max_chunks=0)
    assert not mc.complete and mc.results_path is None
    data = _strict(json.dumps(mc.to_dict()))
    assert data["runs_present"] == 0 and data["runs_by_class"]["landed"]["count"] == 0
    assert data["exceedance"]["swing_angle_deg"]["probability"] is None
