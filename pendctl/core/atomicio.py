"""Atomic file output: a file either holds its old content or the complete new content.

Output goes to a temporary file in the target's directory (same file system, so the
final :func:`os.replace` is atomic on POSIX and Windows); the temporary file is removed
if anything fails before the replace. Readers therefore never see a half-written CSV
or JSON file, and a failed command leaves no stray file behind.

Files that belong together (a flight CSV, its sidecar TOML and a JSON summary) are
written with :func:`atomic_file_set`: all are staged first, then renamed so that the
set's *key* file (the CSV) is absent while its partners change and appears last, so a
reader never finds a key file beside partners of another write. Temporary names carry
the writer's process id, and :func:`remove_stale_temps` removes those of processes that
no longer run (a killed earlier run). :func:`check_destination` refuses a missing or
unwritable folder before any computation.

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
import shutil
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

__all__ = [
    "atomic_open",
    "atomic_write_text",
    "atomic_file_set",
    "check_destination",
    "remove_stale_temps",
]

#: A temporary name without a process id (older writers) is stale after this long, s.
_UNTAGGED_STALE_S = 3600.0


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
    fd, tmp_name = tempfile.mkstemp(prefix=_temp_prefix(target), suffix=".tmp", dir=directory)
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


def _temp_prefix(target: Path) -> str:
    # ".NAME.PID." : remove_stale_temps tells a killed writer's leftovers by the PID.
    return f".{target.name}.{os.getpid()}."


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, owned by another user
        return True
    return True


def _is_stale(entry: Path, target_name: str) -> bool:
    middle = entry.name[len(target_name) + 2 : -len(".tmp")]
    pid_text = middle.split(".", 1)[0]
    if pid_text.isdigit() and "." in middle:
        return int(pid_text) != os.getpid() and not _process_alive(int(pid_text))
    try:
        return time.time() - entry.lstat().st_mtime > _UNTAGGED_STALE_S
    except FileNotFoundError:
        return False


def remove_stale_temps(path) -> list[Path]:
    """Remove the temporary files and folders that killed writes of ``path`` left.

    Temporary names are ``.NAME.PID.XXXX.tmp`` in the target's folder; those of a
    process that no longer runs are removed (and untagged ones older than an hour). A
    write in progress in another live process keeps its temporaries.

    Returns
    -------
    list of pathlib.Path
        What was removed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / ".out.csv.999999999.abc.tmp").write_text("partial")
    >>> [p.name for p in remove_stale_temps(d / "out.csv")]
    ['.out.csv.999999999.abc.tmp']
    """
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    removed = []
    try:
        entries = list(directory.glob(f".{target.name}.*.tmp"))
    except OSError:
        return removed
    for entry in entries:
        if not _is_stale(entry, target.name):
            continue
        with contextlib.suppress(OSError):
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
            removed.append(entry)
    return removed


def check_destination(path, *, what: str = "output") -> Path:
    """Refuse a target whose folder is missing, not a folder or not writable.

    Call it before a long computation so that it is not lost to a typo in the path.

    Raises
    ------
    FileNotFoundError, NotADirectoryError, PermissionError
        One line naming the target and its folder.

    Examples
    --------
    >>> check_destination("/nonexistent-folder/run.csv")
    Traceback (most recent call last):
    ...
    FileNotFoundError: output /nonexistent-folder/run.csv: folder /nonexistent-folder does not exist
    """
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.exists():
        raise FileNotFoundError(f"{what} {target}: folder {directory} does not exist")
    if not directory.is_dir():
        raise NotADirectoryError(f"{what} {target}: {directory} is not a folder")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise PermissionError(f"{what} {target}: folder {directory} is not writable")
    if target.is_dir():
        raise IsADirectoryError(f"{what} {target}: is a folder")
    return target


@contextlib.contextmanager
def atomic_file_set(targets: Sequence) -> Iterator[list[Path]]:
    """Write several files that belong together so that they appear as a set.

    Parameters
    ----------
    targets : sequence of path-like
        The final paths; the **last** is the set's key file (a flight CSV), whose
        presence tells a reader the set is complete. Folders must exist.

    Yields
    ------
    list of pathlib.Path
        Where to write each file: ``staged[i]`` has the name of ``targets[i]`` inside a
        private staging folder (``.NAME.PID.XXXX.tmp``, NAME that of the key file or, in
        another folder, of the last target there) next to the target, so a writer
        that derives a partner's name from a file's (``x.csv`` -> ``x.toml``) still works.
        A staged file left unwritten means that target is to be absent from the set (an
        old file of that name is removed).

    Notes
    -----
    On normal exit the existing targets are first moved into the staging folders, the
    key file first, so that no key file stands beside partners of another write; then
    the partners and last the key are renamed into place. If a rename fails, every
    target is restored as it was and the error re-raised; if the process is killed
    meanwhile, the key file is absent (a reader refuses the set) and the next
    :func:`remove_stale_temps` of each target removes the staging folders. On an
    exception inside the block nothing is touched and the staging folders are removed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_file_set([d / "run.toml", d / "run.csv"]) as (toml, csv):
    ...     _ = toml.write_text("n_chutes = 2\\n")
    ...     _ = csv.write_text("time_s\\n0.0\\n")
    >>> sorted(p.name for p in d.iterdir())
    ['run.csv', 'run.toml']
    """
    targets = [Path(t) for t in targets]
    if not targets:
        raise ValueError("targets: expected at least one path")
    stages: dict[Path, Path] = {}
    try:
        # Each folder's staging folder is named after its last target (the key file in
        # the key's folder), so remove_stale_temps of that target finds it.
        for t in reversed(targets):
            folder = t.parent if str(t.parent) else Path(".")
            if folder not in stages:
                stages[folder] = Path(
                    tempfile.mkdtemp(prefix=_temp_prefix(t), suffix=".tmp", dir=folder)
                )
        staged = [stages[t.parent if str(t.parent) else Path(".")] / t.name for t in targets]
        yield staged
        _commit_set(targets, staged)
    finally:
        for stage in stages.values():
            shutil.rmtree(stage, ignore_errors=True)


def _commit_set(targets: list[Path], staged: list[Path]) -> None:
    """Move the old targets aside (key first), then the new files in (key last)."""
    backups: list[tuple[Path, Path]] = []
    placed: list[Path] = []
    try:
        for target, new in zip(reversed(targets), reversed(staged), strict=True):
            if target.exists() or target.is_symlink():
                backup = new.with_name(f".old.{new.name}")
                os.replace(target, backup)
                backups.append((backup, target))
        for target, new in zip(targets, staged, strict=True):
            if new.exists():
                os.replace(new, target)
                placed.append(target)
    except BaseException:
        for target in placed:
            with contextlib.suppress(OSError):
                os.unlink(target)
        for backup, target in reversed(backups):
            with contextlib.suppress(OSError):
                os.replace(backup, target)
        raise
