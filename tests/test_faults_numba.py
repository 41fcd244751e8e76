"""pendctl imports and caches its kernels when the install and user cache are read-only.

Running as root makes permission bits meaningless, so "not writable" is made with a
path that cannot be a folder for anyone: one below a regular file.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import pendctl
import pendctl.core.numbacache as numbacache

PACKAGE = Path(pendctl.__file__).resolve().parent


def test_writable_folder(tmp_path):
    assert numbacache.writable_folder(tmp_path / "new" / "cache")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert not numbacache.writable_folder(blocker / "cache")


def test_without_any_writable_folder_kernels_compile_uncached(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocker / "numba"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker / "cache"))
    monkeypatch.setattr(numbacache, "_fallback_folder", lambda: blocker / "tmp")
    notes = []
    assert numbacache.configure_numba_cache(blocker / "model", note=notes.append) is False
    assert notes == ["pendctl: note: no writable numba cache folder; compiling without a cache"]
    assert os.environ["NUMBA_CACHE_DIR"] == str(blocker / "numba")  # left as it was


def test_a_writable_candidate_is_used_silently(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    notes = []
    assert numbacache.configure_numba_cache(tmp_path / "file" / "model", note=notes.append)
    assert notes == []


@pytest.mark.slow
def test_read_only_install_imports_and_caches_in_the_user_temp_folder(tmp_path):
    # A copy of the package whose kernel folder cannot hold a __pycache__, with
    # NUMBA_CACHE_DIR and the user cache folder unusable as well.
    install = tmp_path / "site"
    shutil.copytree(PACKAGE, install / "pendctl", ignore=shutil.ignore_patterns("__pycache__"))
    (install / "pendctl" / "model" / "__pycache__").write_text("")
    blocker = tmp_path / "file"
    blocker.write_text("")
    temp = tmp_path / "tmp"
    temp.mkdir()
    kernel = tmp_path / "kernel.py"
    kernel.write_text(
        textwrap.dedent(
            """
            import numba as nb
            from pendctl.core.numbacache import NUMBA_CACHE

            @nb.njit(cache=NUMBA_CACHE)
            def twice(x):
                return 2.0 * x
            """
        )
    )
    script = (
        "import pendctl, os, sys; sys.path.insert(0, sys.argv[1]); import kernel; "
        "print(os.environ['NUMBA_CACHE_DIR']); print(kernel.twice(2.5))"
    )
    env = {
        **os.environ,
        "PYTHONPATH": str(install),
        "PYTHONDONTWRITEBYTECODE": "1",
        "NUMBA_CACHE_DIR": str(blocker / "numba"),
        "XDG_CACHE_HOME": str(blocker / "cache"),
        "HOME": str(blocker),
        "TMPDIR": str(temp),
    }
    done = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    fallback = temp / f"pendctl-numba-cache-{os.getuid()}"
    assert done.stdout.split() == [str(fallback), "5.0"]
    assert done.stderr.strip().splitlines() == [
        f"pendctl: note: numba cache in {fallback} "
        "(the package and user cache folders are not writable)"
    ]
    assert any(p.suffix == ".nbi" for p in fallback.rglob("*"))  # the kernel was cached
