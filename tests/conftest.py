"""Shared test fixtures: the vendored real data sets and the expensive objects several
test modules build from the cdt311 preset.

Session fixtures are built once per test run and shared, so a test must not mutate what
it receives from them (results are treated as read-only everywhere in the suite).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

DATA_DIR = Path(__file__).resolve().parent / "data"

#: Doctests (collected from pendctl/ by ``--doctest-modules``) that take seconds: marked
#: slow here, as a docstring cannot carry a marker.
SLOW_DOCTESTS = {
    "pendctl.analysis.lyapunov.certify_annulus",
    "pendctl.analysis.lyapunov.lyapunov_analysis",
    "pendctl.certify.certificates",
    "pendctl.certify.certificates.certify_annulus",
    "pendctl.gapbench.twins.twin_gaps",
    "pendctl.identification.parachute",
    "pendctl.identification.parachute.identify",
    "pendctl.model.integrator",
}


#: The longest test modules, longest first. `make test` runs the suite on every core with
#: pytest-xdist, one module per worker at a time (``--dist loadfile``: module fixtures are
#: built once); handing out the longest modules first keeps the workers equally loaded.
LONGEST_MODULES = (
    "test_report.py",
    "test_truth.py",
    "test_diagnosis_parachute.py",
    "test_montecarlo.py",
    "test_pendulum_diagnosis.py",
    "test_parachute_identify.py",
    "test_output_error.py",
    "test_lyapunov.py",
)


#: The compiled kernels in two halves of about equal compile time (pendctl.model.precompile).
KERNEL_HALVES = (("full", "rotational", "full_rhs", "pendulum"), ("augmented", "spatial"))


def pytest_sessionstart(session):
    """Under pytest-xdist, compile the kernels once before the workers start.

    Every worker would otherwise compile each kernel it meets (20-30 s each) at the same
    time as the others; compiled once here, in two processes, they are read from numba's
    cache by all. A run in one process compiles each kernel on first use anyway.
    """
    if hasattr(session.config, "workerinput") or not getattr(
        session.config.option, "numprocesses", None
    ):
        return
    jobs = [
        subprocess.Popen([sys.executable, "-m", "pendctl.model.precompile", *half])
        for half in KERNEL_HALVES
    ]
    for job in jobs:
        if job.wait() != 0:
            raise pytest.UsageError("pendctl.model.precompile failed (see above)")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if isinstance(item, pytest.DoctestItem) and item.name in SLOW_DOCTESTS:
            item.add_marker(pytest.mark.slow)
    rank = {name: i for i, name in enumerate(LONGEST_MODULES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: order kept


@pytest.fixture(scope="session")
def data_path():
    """``data_path(*parts)``: the path of a file under ``tests/data``, which must exist.

    The data sets ship with the repository (see ``tests/data/README.md``), so a missing
    file fails the test instead of skipping it.
    """

    def path(*parts: str) -> Path:
        p = DATA_DIR.joinpath(*parts)
        if not p.exists():
            raise FileNotFoundError(f"test data missing: {p} (tests/data ships with the repo)")
        return p

    return path


# ------------------------------------------------------------------ cdt311 / cdt312 objects
@pytest.fixture(scope="session")
def cdt311_params():
    """The built-in cdt311 parameter set."""
    from pendctl.params import preset

    return preset("cdt311")


@pytest.fixture(scope="session")
def cdt311_flight():
    """``synthetic_flight("cdt311")`` with its defaults."""
    from pendctl.synthetic import synthetic_flight

    return synthetic_flight("cdt311")


@pytest.fixture(scope="session")
def cdt312_flight():
    """``synthetic_flight("cdt312")`` with its defaults."""
    from pendctl.synthetic import synthetic_flight

    return synthetic_flight("cdt312")


@pytest.fixture(scope="session")
def cdt311_limit_cycles(cdt311_params):
    """``find_limit_cycle(cdt311, model)`` for the rotational and the full model."""
    from pendctl.analysis import find_limit_cycle

    return {m: find_limit_cycle(cdt311_params, m) for m in ("rotational", "full")}


@pytest.fixture(scope="session")
def cdt311_describing_function(cdt311_params):
    """``parachute_describing_function(cdt311)`` with its defaults."""
    from pendctl.analysis import parachute_describing_function

    return parachute_describing_function(cdt311_params)


@pytest.fixture(scope="session")
def cdt311_lyapunov(cdt311_params):
    """``lyapunov_analysis(cdt311)`` with its defaults."""
    from pendctl.analysis import lyapunov_analysis

    return lyapunov_analysis(cdt311_params)


# ----------------------------------------------------------------------------- the report
@pytest.fixture(scope="session")
def fast_report(tmp_path_factory):
    """``(out_dir, BuildResult)`` of one cold ``build_report(out_dir, fast=True)``.

    The report build is the slowest step of the suite, so a test run makes it once, even
    on several pytest-xdist workers: the first worker to ask builds it under a file lock,
    the others wait and read its result. Tests may build again into ``out_dir`` (from the
    cache); :func:`fast_report_pages` is a copy of the pages nobody writes to.
    """
    import fcntl
    import os
    import pickle
    import shutil

    from pendctl.report import build_report

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the run's folder, shared by its workers
    out, pages, done = root / "fast-report", root / "fast-report-pages", root / "fast-report.pkl"
    with open(root / "fast-report.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file is closed
        if not done.is_file():
            result = build_report(out, fast=True, progress=False)
            shutil.copytree(out, pages, ignore=shutil.ignore_patterns(".cache"))
            done.write_bytes(pickle.dumps(result))
        return out, pickle.loads(done.read_bytes())


@pytest.fixture(scope="session")
def fast_report_pages(fast_report):
    """The folder of the cold build's pages (HTML, PDF, figures, tables) as first written;
    no test writes to it."""
    out, _ = fast_report
    return out.with_name("fast-report-pages")


@pytest.fixture
def interrupt_after():
    """``interrupt_after(n)``: a progress callback that raises KeyboardInterrupt on its
    n-th line, as a user's Ctrl-C part way through a long run."""

    def make(n: int):
        seen = []

        def callback(line):
            seen.append(line)
            if len(seen) == n:
                raise KeyboardInterrupt

        return callback

    return make
