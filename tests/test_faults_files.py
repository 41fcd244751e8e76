"""Output sets written atomically: a flight CSV, its sidecar and the JSON, together or not.

Faults injected at each rename of ``simulate --out`` (an I/O error, a kill), a missing
folder, the temporaries of a killed run (docs/cli.md, common behaviour).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import pendctl.core.atomicio as atomicio
from pendctl.cli import main
from pendctl.core.atomicio import atomic_file_set, remove_stale_temps
from pendctl.flightdata import FlightDataError, read_flight


def _simulate(folder: Path, *extra: str) -> int:
    argv = ["simulate", "--duration", "45", "--dt", "0.5", "--out", str(folder / "x.csv")]
    return main([*argv, "--json", str(folder / "x.json"), *extra])


def _snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture
def old_set(tmp_path):
    """A folder holding a complete earlier set (x.csv, x.toml, x.json) with CN_alpha 0.35."""
    assert _simulate(tmp_path, "--param", "CN_alpha=0.35") == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.csv", "x.json", "x.toml"]
    return tmp_path


@pytest.mark.parametrize("failing", ["x.toml", "x.json", "x.csv"])
def test_io_error_on_any_rename_keeps_the_old_set(old_set, monkeypatch, capsys, failing):
    before = _snapshot(old_set)
    real_replace = os.replace
    raised = []

    def replace(src, dst):  # the first rename onto the target fails, once
        if Path(dst) == old_set / failing and not raised:
            raised.append(dst)
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(atomicio.os, "replace", replace)
    assert _simulate(old_set, "--param", "CN_alpha=0.45") == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and "Traceback" not in err
    assert _snapshot(old_set) == before  # every file as it was, no temporary left
    assert read_flight(old_set / "x.csv").params["CN_alpha"] == 0.35


def test_set_appears_complete_and_consistent(old_set):
    assert _simulate(old_set, "--param", "CN_alpha=0.45") == 0
    assert sorted(p.name for p in old_set.iterdir()) == ["x.csv", "x.json", "x.toml"]
    assert read_flight(old_set / "x.csv").params["CN_alpha"] == 0.45
    assert json.loads((old_set / "x.json").read_text())["parameters"]["CN_alpha"] == 0.45


def test_kill_between_renames_leaves_no_csv_beside_another_sidecar(old_set):
    # A process killed (os._exit: no cleanup, as SIGKILL) when the sidecar and JSON are
    # already replaced and the CSV is not: the CSV must then be absent, never the old
    # CSV beside the new sidecar. The writer is pendctl.core.atomicio, loaded alone
    # (stdlib only), so the subprocess starts in a fraction of a second.
    targets = [old_set / "x.toml", old_set / "x.json", old_set / "x.csv"]
    script = textwrap.dedent(
        f"""
        import importlib.util, os
        from pathlib import Path
        spec = importlib.util.spec_from_file_location("atomicio", {atomicio.__file__!r})
        atomicio = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(atomicio)
        real = os.replace
        def replace(src, dst):
            if Path(dst) == Path({str(targets[-1])!r}):
                os._exit(9)
            return real(src, dst)
        atomicio.os.replace = replace
        targets = [Path(t) for t in {[str(t) for t in targets]!r}]
        with atomicio.atomic_file_set(targets) as staged:
            for path in staged:
                path.write_text("new " + path.name)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=60)
    assert done.returncode == 9, done.stderr.decode()
    assert not (old_set / "x.csv").exists()
    assert (old_set / "x.toml").read_text() == "new x.toml"  # alone: a reader refuses it
    with pytest.raises(FlightDataError, match="No such file"):
        read_flight(old_set / "x.csv")
    assert [p for p in old_set.iterdir() if p.name.endswith(".tmp")]  # the staging folder
    # The next run removes what the killed one left and writes a complete set.
    assert _simulate(old_set, "--param", "CN_alpha=0.4") == 0
    assert sorted(p.name for p in old_set.iterdir()) == ["x.csv", "x.json", "x.toml"]
    assert read_flight(old_set / "x.csv").params["CN_alpha"] == 0.4


def test_stale_temporaries_of_dead_processes_are_removed(tmp_path):
    dead = tmp_path / ".x.csv.999999999.k2j3.tmp"
    dead.write_text("partial")
    (tmp_path / ".x.csv.999999998.abcd.tmp").mkdir()
    alive = tmp_path / f".x.csv.{os.getppid()}.live.tmp"  # a writer still running
    alive.write_text("in progress")
    other = tmp_path / ".y.csv.999999999.k2j3.tmp"  # another target's
    other.write_text("")
    removed = remove_stale_temps(tmp_path / "x.csv")
    assert sorted(p.name for p in removed) == [
        ".x.csv.999999998.abcd.tmp",
        ".x.csv.999999999.k2j3.tmp",
    ]
    assert alive.exists() and other.exists()


def test_destination_is_checked_before_the_computation(tmp_path, monkeypatch, capsys):
    import pendctl.simulation

    def no_simulation(*args, **kwargs):
        raise AssertionError("simulated although the output folder is missing")

    monkeypatch.setattr(pendctl.simulation, "simulate", no_simulation)
    missing = tmp_path / "nope" / "x.csv"
    assert main(["simulate", "--out", str(missing)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"pendctl: error: --out {missing}: folder {missing.parent} does not exist"
    json_missing = tmp_path / "nope" / "r.json"
    assert main(["analyze", "--json", str(json_missing)]) == 2
    assert "folder" in capsys.readouterr().err and list(tmp_path.iterdir()) == []


def test_exception_inside_the_set_touches_nothing(tmp_path):
    (tmp_path / "a.csv").write_text("old")
    with (
        pytest.raises(RuntimeError),
        atomic_file_set([tmp_path / "a.toml", tmp_path / "a.csv"]) as (
            toml,
            csv,
        ),
    ):
        csv.write_text("new")
        raise RuntimeError("interrupted")
    assert _snapshot(tmp_path) == {"a.csv": b"old"}


def test_partner_left_unwritten_is_removed(tmp_path):
    # A set without a sidecar must not keep the sidecar of an earlier write.
    (tmp_path / "a.toml").write_text("n_chutes = 3\n")
    (tmp_path / "a.csv").write_text("old")
    with atomic_file_set([tmp_path / "a.toml", tmp_path / "a.csv"]) as (_, csv):
        csv.write_text("new")
    assert _snapshot(tmp_path) == {"a.csv": b"new"}


def test_sigterm_while_writing_removes_the_temporaries(old_set, monkeypatch, capsys):
    import signal
    import time

    import pendctl.flightdata

    before = _snapshot(old_set)
    handler = signal.getsignal(signal.SIGTERM)

    def write_then_terminated(flight, path, **kwargs):
        Path(path).write_text("time_s,theta_rad\n0.0,")  # half a file in the staging folder
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(10)  # the handler interrupts this
        raise AssertionError("SIGTERM did not stop the write")

    monkeypatch.setattr(pendctl.flightdata, "write_flight", write_then_terminated)
    assert _simulate(old_set) == 128 + signal.SIGTERM
    assert capsys.readouterr().err.strip().endswith("pendctl: terminated")
    assert _snapshot(old_set) == before
    assert signal.getsignal(signal.SIGTERM) is handler  # the caller's handler restored


def test_staging_folders_are_named_after_a_target_in_their_folder(tmp_path):
    # So that the next run's remove_stale_temps of either output finds a killed run's.
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    with atomic_file_set([b / "x.json", a / "x.csv"]) as (json_path, csv_path):
        json_path.write_text("{}")
        csv_path.write_text("time_s\n")
        pid = os.getpid()
        assert [p.name.startswith(f".x.csv.{pid}.") for p in a.iterdir()] == [True]
        assert [p.name.startswith(f".x.json.{pid}.") for p in b.iterdir()] == [True]
    assert [p.name for p in a.iterdir()] == ["x.csv"] and [p.name for p in b.iterdir()] == [
        "x.json"
    ]
