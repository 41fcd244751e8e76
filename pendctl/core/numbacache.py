"""Where numba keeps pendctl's compiled kernels, so that a read-only install still runs.

numba caches a ``cache=True`` function in the first writable folder of: ``NUMBA_CACHE_DIR``,
the ``__pycache__`` beside the source, the user cache folder (``~/.cache/numba``); with
none writable the *decoration* raises, so ``import pendctl`` itself would fail on a
shared or read-only install. :func:`configure_numba_cache` runs before the kernels are
defined: when none of those folders is writable it points numba at a per-user folder in
the temporary directory, and when that is not writable either the kernels are compiled
without a cache (:data:`NUMBA_CACHE` is False). Either fallback prints one note on stderr.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

__all__ = ["NUMBA_CACHE", "configure_numba_cache", "writable_folder"]

#: The folder whose ``__pycache__`` numba's in-tree cache uses for pendctl's kernels.
_KERNEL_FOLDER = Path(__file__).resolve().parent.parent / "model"


def writable_folder(path) -> bool:
    """True if ``path`` exists or can be created, and a file can be written in it.

    The same test numba applies to a cache folder.
    """
    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except (OSError, ValueError):
        return False
    return True


def _user_cache_folder() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "numba"


def _fallback_folder() -> Path:
    user = os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
    return Path(tempfile.gettempdir()) / f"pendctl-numba-cache-{user}"


def _set_cache_dir(folder: Path) -> None:
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    numba_config = sys.modules.get("numba.core.config")
    if numba_config is not None:  # numba already imported: its config read the old value
        numba_config.CACHE_DIR = str(folder)


def configure_numba_cache(kernel_folder=_KERNEL_FOLDER, *, note=None) -> bool:
    """Make sure numba can cache pendctl's kernels; returns whether caching is on.

    Parameters
    ----------
    kernel_folder : path-like
        Folder of the modules that define cached kernels (``pendctl/model``).
    note : callable, optional
        Receives the one-line note of a fallback (default: print to stderr).

    Returns
    -------
    bool
        True when a writable cache folder exists (possibly the fallback folder, then
        set as ``NUMBA_CACHE_DIR``); False when the kernels must compile without cache.
    """
    note = note or (lambda message: print(message, file=sys.stderr))
    candidates = [Path(kernel_folder) / "__pycache__", _user_cache_folder()]
    configured = os.environ.get("NUMBA_CACHE_DIR")
    if configured:
        candidates.insert(0, Path(configured))
    if any(writable_folder(c) for c in candidates):
        return True
    fallback = _fallback_folder()
    if writable_folder(fallback):
        _set_cache_dir(fallback)
        note(
            f"pendctl: note: numba cache in {fallback} "
            "(the package and user cache folders are not writable)"
        )
        return True
    note("pendctl: note: no writable numba cache folder; compiling without a cache")
    return False


#: Whether pendctl's kernels are compiled with ``cache=True`` (docs/architecture.md).
NUMBA_CACHE = configure_numba_cache()
