"""Progress bars (pendctl.core.progress): one step per identify stage, diagnose candidate and
gapbench case; nothing when stderr is not a terminal; lines for a callable."""

import io
import re
import sys

import pytest

from pendctl.core.progress import Progress, progress_enabled
from pendctl.gapbench import bench
from pendctl.gapbench.bench import BenchCase, run_gapbench

from .test_pendulum_diagnosis import _truth


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _final_count(text: str) -> tuple[int, int]:
    """The last ``n/total`` a tqdm bar drew."""
    counts = re.findall(r"(\d+)/(\d+) \[", text)
    assert counts, f"no bar in {text!r}"
    return tuple(map(int, counts[-1]))


def test_auto_draws_only_on_a_terminal():
    assert progress_enabled("auto", _Terminal()) is True
    assert progress_enabled("auto", io.StringIO()) is False
    assert progress_enabled(True, io.StringIO()) is True
    assert progress_enabled(False, _Terminal()) is False
    assert progress_enabled(None, _Terminal()) is False
    with pytest.raises(ValueError, match="progress: expected 'auto', True, False or a callable"):
        progress_enabled("yes")


def test_bar_counts_steps_and_extensions_and_callable_gets_lines():
    log = io.StringIO()
    with Progress(3, desc="x", unit="step", progress=True, stream=log) as bar:
        for _ in range(3):
            bar.advance()
        bar.extend(2)
        bar.advance()
    assert _final_count(log.getvalue()) == (4, 5)
    quiet = io.StringIO()
    with Progress(3, desc="x", unit="step", stream=quiet) as bar:  # "auto", not a terminal
        bar.status("a")
        bar.advance("done")
    assert quiet.getvalue() == ""
    lines = []
    with Progress(2, desc="x", unit="step", progress=lines.append) as bar:
        bar.status("short", "now: first")
        bar.advance("first: done")
        bar.status("short only")
        bar.advance()
    assert lines == ["now: first", "first: done"]


def _stub_case(monkeypatch):
    """Cases without the flights and the diagnosis (the bar is what is tested here)."""

    class Verdict:
        verdict = {"effect": "none", "shrink_holdout_pct": 0.0}
        ranking = []

    monkeypatch.setattr(
        bench, "make_case", lambda *a, **k: type("S", (), {"train": 0, "holdout": 0})
    )
    monkeypatch.setattr(bench, "diagnose", lambda *a, **k: Verdict())


def test_gapbench_bar_counts_the_cases(monkeypatch):
    _stub_case(monkeypatch)
    cases = [BenchCase(None, 0.0, seed) for seed in range(3)]
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    result = run_gapbench(cases=cases, prior=None, progress=True)
    assert len(result.rows) == 3
    assert _final_count(sys.stderr.getvalue()) == (3, 3)
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal: "auto" draws nothing
    run_gapbench(cases=cases, prior=None)
    assert sys.stderr.getvalue() == ""


@pytest.mark.slow
def test_diagnose_bar_counts_the_candidates(monkeypatch):
    from pendctl.diagnosis import diagnose

    train = [_truth(a, 4.0, i, mu=0.2) for i, a in enumerate((1.0, 0.6))]
    holdout = [_truth(0.8, 4.0, 10, mu=0.2)]
    effects = ["coulomb_friction", "sensor_bias"]
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    diagnose(train, holdout, model="pendulum", effects=effects, progress=True)
    assert _final_count(sys.stderr.getvalue()) == (2, 2)


def test_identify_bar_counts_the_stages(monkeypatch, cdt311_flight):
    from pendctl.identification.parachute import horizon_ends_s, identify
    from pendctl.params import preset

    flight = cdt311_flight.window(0.0, 60.0)
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    est = identify(flight, preset("cdt311"), max_iterations=1, progress=True)
    n = len(horizon_ends_s(flight, 2.0))
    assert n == len(est.stages) >= 2
    assert _final_count(sys.stderr.getvalue()) == (n, n)
