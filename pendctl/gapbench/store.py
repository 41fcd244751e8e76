"""The results folder of a resumable blind benchmark: one file per finished case.

``run_gapbench(..., results_dir=DIR)`` writes each finished case's row and verdict to
``DIR/case-<index>-<key>.json``, atomically (:mod:`pendctl.core.atomicio`: a temporary
file renamed into place), so a case file that exists is complete, even after a kill.
``<key>`` is a short hash of the case definition (every field of the case, so fields a
case list gains later are covered), the flight length and the diagnosis options. The
manifest ``DIR/manifest.json`` (written the same way) records the case list and the
options; a run on a folder whose manifest differs is refused, and a run on a folder of
the same benchmark loads the finished cases and computes only the others
(docs/diagnosis.md, "Blind benchmark").

Numbers go through JSON unchanged (a float's shortest repr reads back to the same
bits); a non-finite number in a verdict is stored as ``null``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

from ..core.atomicio import atomic_write_text, remove_stale_temps
from ..core.jsonsafe import dump_json, to_json

__all__ = ["CaseStore", "MANIFEST", "canonical"]

MANIFEST = "manifest.json"
FORMAT = "pendctl-gapbench-cases/1"


def _plain(obj):
    """``obj`` as plain data with one spelling: dataclasses by field, mappings sorted."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"__type__": type(obj).__name__, **_plain(dataclasses.asdict(obj))}
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return repr(obj)


def canonical(obj) -> str:
    """A deterministic text of a case or of options (the input of the keys).

    Examples
    --------
    >>> canonical({"effects": ("capsule_drag",), "prior": None})
    '{"effects":["capsule_drag"],"prior":null}'
    """
    return json.dumps(_plain(obj), sort_keys=True, separators=(",", ":"))


def _key(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:12]


class CaseStore:
    """The case files and the manifest of one benchmark in ``directory``.

    Parameters
    ----------
    directory : path
        The results folder (created if missing).
    cases : sequence
        The case list, in order.
    duration_s : float
        Length of each of a case's two flights, s.
    options : dict
        The diagnosis options (prior included).
    """

    def __init__(self, directory, cases, duration_s, options):
        self.directory = Path(directory)
        self.options = canonical(options)
        self.cases = [canonical(case) for case in cases]
        head = canonical({"duration_s": float(duration_s), "options": self.options})
        self.keys = [_key(head + text) for text in self.cases]
        self.manifest = {
            "format": FORMAT,
            "n_cases": len(self.cases),
            "duration_s": float(duration_s),
            "options": self.options,
            "cases": [{"key": k, "case": c} for k, c in zip(self.keys, self.cases, strict=True)],
        }

    def path(self, i: int) -> Path:
        """The file of case ``i``."""
        return self.directory / f"case-{i:04d}-{self.keys[i]}.json"

    def open(self) -> dict:
        """Check the manifest (if the folder has one) and load the finished cases.

        Returns
        -------
        dict
            ``{index: (row, verdict)}`` of the cases found complete.

        Raises
        ------
        ValueError
            The folder is a file, or holds another benchmark (another case list, flight
            length or diagnosis options), or case files without a manifest.
        """
        where = self.directory
        if where.exists() and not where.is_dir():
            raise ValueError(f"results_dir: {where} is not a folder")
        manifest = where / MANIFEST
        if manifest.exists():
            self._check(manifest)
        elif where.exists() and any(where.glob("case-*.json")):
            raise ValueError(
                f"results_dir: {where} holds case files but no {MANIFEST}; use another folder"
            )
        # Temporaries of a writer killed mid-write: never a visible case file, removed here.
        for target in [manifest] + [self.path(i) for i in range(len(self.keys))]:
            remove_stale_temps(target)
        return {i: self._load(i) for i in range(len(self.keys)) if self.path(i).exists()}

    def _check(self, manifest: Path) -> None:
        try:
            old = json.loads(manifest.read_text())
        except ValueError:
            raise ValueError(f"{manifest}: unreadable manifest; use another folder") from None
        if old.get("format") != FORMAT:
            raise ValueError(f"results_dir: {self.directory} holds no gapbench cases ({manifest})")
        for key, what in (("duration_s", "flight length"), ("options", "diagnosis options"),
                          ("cases", "case list")):  # fmt: skip
            if old.get(key) != self.manifest[key]:
                raise ValueError(
                    f"results_dir: {self.directory} holds a benchmark with another {what}; "
                    "use another folder or remove it"
                )

    def _load(self, i: int):
        path = self.path(i)
        try:
            data = json.loads(path.read_text())
            if data["index"] != i or data["key"] != self.keys[i]:
                raise KeyError("index")
            return data["row"], data["verdict"]
        except (ValueError, KeyError, TypeError):
            raise ValueError(f"{path}: not a case file of this benchmark; remove it") from None

    def write(self, i: int, row: dict, verdict: dict):
        """Write case ``i`` atomically; returns its row and verdict as they read back.

        The folder and its manifest are made before the first case file (so a run that
        fails before any case is diagnosed leaves nothing behind).
        """
        manifest = self.directory / MANIFEST
        if not manifest.exists():
            self.directory.mkdir(parents=True, exist_ok=True)
            dump_json(self.manifest, manifest)
        payload = {
            "index": i,
            "key": self.keys[i],
            "row": to_json(row),
            "verdict": to_json(verdict, nonfinite="null"),
        }
        atomic_write_text(self.path(i), json.dumps(payload, indent=1, allow_nan=False) + "\n")
        return payload["row"], payload["verdict"]
