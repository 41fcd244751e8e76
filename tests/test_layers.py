"""The layering of docs/architecture.md, as import-linter contracts (.importlinter).

A lower layer never imports a higher one: the model core imports nothing of pendctl, the
diagnosis does not import the test-data generator that scores it, and so on. The second
test plants an upward import in a copy of the package and checks that the contract
catches it, so the first one cannot pass vacuously.
"""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / ".importlinter"


def _lint(package_parent: Path) -> subprocess.CompletedProcess:
    code = (
        "import sys; from importlinter.cli import lint_imports; "
        f"sys.exit(lint_imports(config_filename={str(CONFIG)!r}, no_cache=True))"
    )
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=package_parent,
        env={"PYTHONPATH": str(package_parent), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_layers_hold():
    run = _lint(ROOT)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert " kept, 0 broken" in run.stdout


def test_an_upward_import_breaks_the_contract(tmp_path):
    shutil.copytree(
        ROOT / "pendctl",
        tmp_path / "pendctl",
        ignore=shutil.ignore_patterns("*.nb*", "__pycache__"),
    )
    params = tmp_path / "pendctl" / "params.py"
    params.write_text(params.read_text() + "\nfrom . import report  # noqa: E402, F401\n")
    run = _lint(tmp_path)
    assert run.returncode == 1
    assert "pendctl.params is not allowed to import pendctl.report" in run.stdout
