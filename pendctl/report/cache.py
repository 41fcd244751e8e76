"""Result cache of the report build, keyed by what the results depend on.

A key is the SHA-256 of: the item's name, its inputs (a JSON-ready dict: parameters,
options), the pendctl version, the Python, numpy, scipy, sympy, control and matplotlib
versions, and the source of every pendctl module the item's entry modules import,
directly or not (:func:`module_closure`, from the import statements of the source, so a
lazy import inside a function counts too). Changing any of them gives a new key; the old
entry is then simply not found.

Two kinds of entries live under ``<root>``:

* ``results/<name>-<key>.pkl``: a computed result object (pickle), for the expensive
  computations (:meth:`ResultCache.load_result` / :meth:`ResultCache.store_result`);
* ``sections/<name>-<key>/``: a rendered report section, i.e. its document blocks and
  numbers as JSON plus its figure and table files, so that a re-run with unchanged inputs
  neither recomputes nor redraws it (:meth:`ResultCache.load_section` /
  :meth:`ResultCache.store_section`).

Every entry is verified on read: a result file carries the SHA-256 of its pickle, a
section's ``section.json`` the SHA-256 of its blocks and numbers and of each of its files.
An entry that fails the check (an altered number, a replaced table, a truncated figure, a
malformed or unreadable file) is removed and recomputed, with a one-line note; no state of
the cache can stop the build or change what it shows.

Examples
--------
>>> import tempfile
>>> cache = ResultCache(tempfile.mkdtemp())
>>> key = cache.key("demo", {"n": 3}, modules=("pendctl.params",))
>>> cache.load_result("demo", key) is None
True
>>> cache.store_result("demo", key, [1, 2, 3])
True
>>> cache.load_result("demo", key)
[1, 2, 3]
>>> path = cache.root / "results" / f"demo-{key}.pkl"
>>> _ = path.write_bytes(path.read_bytes()[:-1] + b"!")    # one byte altered
>>> notes = []
>>> cache.load_result("demo", key, note=notes.append) is None
True
>>> notes[0].endswith("(content does not match its hash); recomputing")
True
>>> key != cache.key("demo", {"n": 4}, modules=("pendctl.params",))
True
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import pickle
import shutil
import sys
from pathlib import Path

__all__ = [
    "CacheEntryError",
    "remove_entry",
    "ResultCache",
    "module_closure",
    "source_digest",
    "read_verified",
    "write_verified",
]

_PACKAGE_ROOT = Path(__file__).resolve().parents[1]  # .../pendctl
_VERSIONED = ("numpy", "scipy", "sympy", "control", "matplotlib", "numba", "pandas")
#: First line of every verified file; the second is the SHA-256 of the rest.
_MAGIC = b"pendctl-cache 1\n"


class CacheEntryError(ValueError):
    """A cache entry that fails verification (the message says why)."""


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def write_verified(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, after a header with its SHA-256."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    tmp.write_bytes(_MAGIC + _sha256(data).encode() + b"\n" + data)
    tmp.replace(path)


def remove_entry(path: Path) -> None:
    """Remove a cache entry (file or folder); in a read-only cache it is ignored all the same."""
    try:
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    except OSError:
        pass


def read_verified(path) -> bytes:
    """The content :func:`write_verified` wrote to ``path``.

    Raises
    ------
    CacheEntryError
        When the file is unreadable, lacks the header or its content does not match the
        hash (altered, truncated, replaced).
    """
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise CacheEntryError(f"unreadable ({exc.strerror or exc})") from None
    head, digest, data = (
        raw[: len(_MAGIC)],
        raw[len(_MAGIC) : len(_MAGIC) + 64],
        raw[len(_MAGIC) + 65 :],
    )
    if head != _MAGIC or raw[len(_MAGIC) + 64 : len(_MAGIC) + 65] != b"\n":
        raise CacheEntryError("not a pendctl cache file")
    if digest.decode("ascii", "replace") != _sha256(data):
        raise CacheEntryError("content does not match its hash")
    return data


def _module_file(name: str) -> Path | None:
    """Source file of pendctl module ``name`` (``pendctl.a.b``), or None if there is none."""
    parts = name.split(".")
    if parts[0] != "pendctl":
        return None
    base = _PACKAGE_ROOT.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> list[str]:
    """Modules an ``import from`` statement needs: the submodules it names, and the base
    module when it takes names from the base's own namespace."""
    if node.level == 0:
        base = node.module or ""
    else:
        parts = module.split(".")
        keep = len(parts) - node.level + (1 if is_package else 0)
        base = ".".join(parts[:keep] + ([node.module] if node.module else []))
    subs = [f"{base}.{a.name}" for a in node.names if _module_file(f"{base}.{a.name}")]
    from_namespace = len(subs) < len(node.names)
    return ([base] if from_namespace else []) + subs


@functools.cache
def _imports(module: str) -> tuple[str, ...]:
    path = _module_file(module)
    if path is None:
        return ()
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            found += _resolve(module, is_package, node)
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module":
            # importlib.import_module(f".{name}", __name__): the package's lazy submodules
            if is_package:
                found += [
                    f"{module}.{p.stem}" for p in path.parent.glob("*.py") if p.stem != "__init__"
                ]
    # Parent packages are not followed: their __init__ runs, but what a module computes
    # does not depend on the siblings a package re-exports.
    out = [n for n in dict.fromkeys(found) if n.startswith("pendctl")]
    return tuple(n for n in out if _module_file(n) is not None)


def module_closure(modules) -> tuple[str, ...]:
    """The pendctl modules that ``modules`` import, directly or not (themselves included).

    Examples
    --------
    >>> "pendctl.params" in module_closure(["pendctl.simulation"])
    True
    """
    missing = [m for m in modules if _module_file(m) is None]
    if missing:
        # A renamed module must not drop out of a cache key silently.
        raise ValueError(f"modules: no source file for {', '.join(missing)}")
    seen: set[str] = set()
    stack = list(modules)
    while stack:
        name = stack.pop()
        if name in seen:
            continue
        seen.add(name)
        stack.extend(_imports(name))
    return tuple(sorted(seen))


def source_digest(modules=(), files=()) -> str:
    """SHA-256 over the sources of :func:`module_closure` of ``modules`` and of ``files``."""
    h = hashlib.sha256()
    for name in module_closure(modules):
        h.update(name.encode())
        h.update(_module_file(name).read_bytes())
    for path in sorted(map(Path, files)):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _versions() -> dict:
    from importlib import metadata

    out = {"python": sys.version.split()[0]}
    for dist in ("pendctl", *_VERSIONED):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


class ResultCache:
    """Pickled results and rendered sections under ``root``, keyed by :meth:`key`.

    Parameters
    ----------
    root : path
        Cache folder (created on first store).
    enabled : bool
        With False nothing is read (every load misses); stores still write, so the next
        enabled run finds fresh entries.
    """

    def __init__(self, root, enabled: bool = True):
        self.root = Path(root)
        self.enabled = bool(enabled)

    def key(self, name: str, inputs: dict, modules=(), files=()) -> str:
        """Hex key of ``name`` with ``inputs`` (JSON-ready), the sources of ``modules`` (and
        the modules they import) and the content of ``files``."""
        payload = json.dumps(
            {
                "name": name,
                "inputs": inputs,
                "versions": _versions(),
                "sources": source_digest(modules, files),
            },
            sort_keys=True,
            default=repr,
        )
        return hashlib.sha256(payload.encode()).hexdigest()[:20]

    def _drop(self, path: Path, reason: str, note) -> None:
        """Remove a bad entry and say so in one line."""
        try:
            rel = path.relative_to(self.root)
        except ValueError:
            rel = path
        if note is not None:
            note(f"cache: dropped {rel} ({reason}); recomputing")
        remove_entry(path)

    # ------------------------------------------------------------------ results
    def _result_path(self, name, key) -> Path:
        return self.root / "results" / f"{name}-{key}.pkl"

    def load_result(self, name: str, key: str, note=None):
        """The stored object, or None when absent, disabled or failing verification.

        Parameters
        ----------
        note : callable, optional
            ``note(message)`` is told, in one line, of an entry that was dropped.
        """
        path = self._result_path(name, key)
        if not self.enabled or not (path.exists() or path.is_symlink()):
            return None
        try:
            data = read_verified(path)
        except CacheEntryError as exc:
            self._drop(path, str(exc), note)
            return None
        try:
            return pickle.loads(data)
        except Exception as exc:  # noqa: BLE001 - a verified pickle of an older class
            self._drop(path, f"cannot be unpickled: {type(exc).__name__}", note)
            return None

    def store_result(self, name: str, key: str, obj) -> bool:
        """Pickle ``obj``; False (nothing stored) when it cannot be pickled or written."""
        path = self._result_path(name, key)
        try:
            data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, TypeError, AttributeError):
            return False
        try:
            write_verified(path, data)
        except OSError:
            return False
        _prune(path.parent, name, keep=path.name)
        return True

    # ------------------------------------------------------------------ sections
    def _section_dir(self, name, key) -> Path:
        return self.root / "sections" / f"{name}-{key}"

    def load_section(self, name: str, key: str, out_dir, note=None) -> dict | None:
        """Restore a section's files into ``out_dir``; its ``{"blocks", "numbers"}`` or None.

        The entry's blocks, numbers and every file are checked against their hashes before
        anything is copied; an entry that fails is removed (``note`` is told) and None
        returned, so the section is computed again.
        """
        folder = self._section_dir(name, key)
        if not self.enabled or not (folder.exists() or folder.is_symlink()):
            return None
        try:
            entry, files = _verified_section(folder)
            for rel, data in files.items():
                target = Path(out_dir) / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
        except CacheEntryError as exc:
            self._drop(folder, str(exc), note)
            return None
        except OSError as exc:
            self._drop(folder, f"cannot be restored: {exc.strerror or exc}", note)
            return None
        return entry

    def store_section(self, name: str, key: str, blocks: list, numbers: dict, out_dir) -> bool:
        """Keep a section's blocks, numbers and the files its blocks name, with their hashes.

        Returns False (nothing kept) when the entry cannot be written.
        """
        folder = self._section_dir(name, key)
        tmp = folder.with_name(folder.name + ".part")
        try:
            shutil.rmtree(tmp, ignore_errors=True)
            files = {}
            for block in blocks:
                for k in ("png", "svg", "pdf", "csv"):
                    if k in block:
                        rel = block[k]
                        data = (Path(out_dir) / rel).read_bytes()
                        target = tmp / "files" / rel
                        target.parent.mkdir(parents=True, exist_ok=True)
                        target.write_bytes(data)
                        files[rel] = _sha256(data)
            tmp.mkdir(parents=True, exist_ok=True)
            entry = {"blocks": blocks, "numbers": numbers, "files": files}
            write_verified(tmp / "section.json", json.dumps(entry, sort_keys=True).encode())
            shutil.rmtree(folder, ignore_errors=True)
            tmp.replace(folder)
        except (OSError, TypeError, ValueError):
            shutil.rmtree(tmp, ignore_errors=True)
            return False
        _prune(folder.parent, name, keep=folder.name)
        return True


def _verified_section(folder: Path) -> tuple[dict, dict]:
    """The entry of a section folder and its files' bytes, all checked against their hashes."""
    data = read_verified(folder / "section.json")
    try:
        entry = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise CacheEntryError("section.json is not JSON") from None
    if not (
        isinstance(entry, dict)
        and isinstance(entry.get("blocks"), list)
        and all(isinstance(b, dict) for b in entry["blocks"])
        and isinstance(entry.get("numbers"), dict)
        and isinstance(entry.get("files"), dict)
    ):
        raise CacheEntryError("section.json lacks its blocks, numbers or files")
    files = {}
    for rel, digest in entry["files"].items():
        path = folder / "files" / rel
        if not isinstance(digest, str) or ".." in Path(rel).parts or Path(rel).is_absolute():
            raise CacheEntryError(f"bad file entry {rel!r}")
        try:
            content = path.read_bytes()
        except OSError:
            raise CacheEntryError(f"{rel} is missing") from None
        if _sha256(content) != digest:
            raise CacheEntryError(f"{rel} does not match its hash")
        files[rel] = content
    return entry, files


def _prune(folder: Path, name: str, keep: str):
    """Remove the entries of ``name`` with other keys (stale: their inputs changed)."""
    for old in folder.glob(f"{name}-*"):
        if old.name == keep or old.name.endswith(".part"):
            continue
        # only exact "<name>-<20 hex>" entries: "identify" must not remove "identify-fast-..."
        stem = old.name.removesuffix(".pkl")
        if stem[len(name) + 1 :].isalnum() and len(stem) == len(name) + 21:
            if old.is_dir():
                shutil.rmtree(old, ignore_errors=True)
            else:
                old.unlink(missing_ok=True)
