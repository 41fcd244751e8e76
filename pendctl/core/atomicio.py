"""Atomic file output: a file either holds its old content or the complete new content.

Output goes to a temporary file in the target's directory (same file system, so the
final :func:`os.replace` is atomic on POSIX and Windows); the temporary file is removed
if anything fails before the replace. Readers therefore never see a half-written CSV
or JSON file, and a failed command leaves no stray file behind.

Examples
--------
>>> import json, pathlib, tempfile
>>> target = pathlib.Path(tempfile.mkdtemp()) / "out.json"
>>> atomic_write_text(target, json.dumps({"runs": 3}))
>>> json.loads(target.read_text())["runs"]
3
>>> try:
...     with atomic_open(target) as f:
...         _ = f.write('{"runs": ')
...         raise RuntimeError("interrupted")
... except RuntimeError:
...     pass
>>> json.loads(target.read_text())["runs"]  # the old content is intact
3
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_open", "atomic_write_text"]


def _current_umask() -> int:
    # os.umask can only be read by setting it; restore it at once.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


@contextlib.contextmanager
def atomic_open(
    path, mode: str = "w", *, encoding: str | None = "utf-8", newline=None
) -> Iterator[IO]:
    """Open ``path`` for writing so that it appears only once complete.

    Parameters
    ----------
    path : str or os.PathLike
        Target file. Its directory must exist.
    mode : {"w", "wb"}
        Text or binary writing.
    encoding : str or None
        Text encoding (ignored in binary mode).
    newline : str or None
        As for :func:`open` (pass ``""`` for the :mod:`csv` module).

    Yields
    ------
    file object
        A temporary file in the target's directory. On normal exit it is flushed,
        synced and renamed onto ``path``; on an exception it is deleted and ``path``
        keeps whatever it held before.

    Notes
    -----
    A new file gets the permissions an ordinary ``open`` would give (0o666 less the
    umask); an existing target keeps its permission bits.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode: expected 'w' or 'wb', got {mode!r}")
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    try:
        try:
            file_mode = os.stat(target).st_mode & 0o7777
        except FileNotFoundError:
            file_mode = 0o666 & ~_UMASK
        os.chmod(tmp_name, file_mode)
        if mode == "wb":
            handle = os.fdopen(fd, "wb")
        else:
            handle = os.fdopen(fd, "w", encoding=encoding, newline=newline)
    except BaseException:
        os.close(fd)
        os.unlink(tmp_name)
        raise
    try:
        with handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise


def atomic_write_text(path, text: str, *, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_open`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> atomic_write_text(p, "hello\\n")
    >>> p.read_text()
    'hello\\n'
    """
    with atomic_open(path, "w", encoding=encoding, newline="") as handle:
        handle.write(text)
