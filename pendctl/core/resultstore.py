"""A resumable results folder: one JSON file per finished task, and a manifest.

The studies cut into independent tasks (the blind benchmark of the diagnosis, a
diagnosis of many flights) write each finished task's result to
``DIR/<noun>-<index>-<key>.json``, atomically (:mod:`pendctl.core.atomicio`: a temporary
file renamed into place), so a task file that exists is complete, even after a kill.
``<key>`` is a short hash of what the task's result depends on (:func:`short_hash` of
:func:`canonical` texts). The manifest ``DIR/manifest.json`` (written the same way,
before the first task file) records the study's format and definition; a run on a
folder whose manifest differs is refused with one line naming the folder, and a run on
a folder of the same study loads the finished tasks and computes only the others.

Numbers go through JSON unchanged (a float's shortest repr reads back to the same
bits); non-finite numbers are stored as ``null`` where the caller asks for it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

from .atomicio import atomic_write_text, remove_stale_temps
from .jsonsafe import dump_json

__all__ = ["MANIFEST", "ResultStore", "canonical", "short_hash"]

MANIFEST = "manifest.json"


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
    """A deterministic text of a task's definition or of options (the input of the keys).

    Examples
    --------
    >>> canonical({"effects": ("capsule_drag",), "prior": None})
    '{"effects":["capsule_drag"],"prior":null}'
    """
    return json.dumps(_plain(obj), sort_keys=True, separators=(",", ":"))


def short_hash(text: str) -> str:
    """The first 12 hexadecimal digits of the SHA-256 of ``text``.

    >>> short_hash("")
    'e3b0c44298fc'
    """
    return hashlib.sha256(text.encode()).hexdigest()[:12]


class ResultStore:
    """The task files and the manifest of one study in ``directory``.

    Parameters
    ----------
    directory : path
        The results folder (created at the first write).
    keys : sequence of str
        One key per task, in order (a hash of what the task's result depends on).
    manifest : dict
        The study's definition; ``format`` names the kind of study, and each entry of
        ``compared`` must match the manifest of an existing folder.
    compared : sequence of (str, str)
        ``(manifest key, what differs)`` pairs checked on an existing folder, in order;
        the first mismatch is named in the error (``holds a <study> with <what>``, e.g.
        ``another case list``).
    noun : str
        The file-name stem of a task (``case``, ``job``).
    study : str
        What the study is called in messages (``benchmark``).
    contents : str
        What the folder of such a study holds, in messages (``gapbench cases``).
    """

    def __init__(self, directory, keys, manifest, *, compared, noun, study, contents):
        self.directory = Path(directory)
        self.keys = list(keys)
        self.manifest = dict(manifest)
        self.compared = tuple(compared)
        self.noun, self.study, self.contents = noun, study, contents

    def path(self, i: int) -> Path:
        """The file of task ``i``."""
        return self.directory / f"{self.noun}-{i:04d}-{self.keys[i]}.json"

    def open(self) -> dict:
        """Check the manifest (if the folder has one) and load the finished tasks.

        Returns
        -------
        dict
            ``{index: fields}`` of the tasks found complete (the mapping given to
            :meth:`write`, as it reads back).

        Raises
        ------
        ValueError
            The folder is a file, or holds another study (another format or a
            different compared entry), or task files without a manifest.
        """
        where = self.directory
        if where.exists() and not where.is_dir():
            raise ValueError(f"results_dir: {where} is not a folder")
        manifest = where / MANIFEST
        if manifest.exists():
            self._check(manifest)
        elif where.exists() and any(where.glob(f"{self.noun}-*.json")):
            raise ValueError(
                f"results_dir: {where} holds {self.noun} files but no {MANIFEST}; "
                "use another folder"
            )
        # Temporaries of a writer killed mid-write: never a visible task file, removed here.
        for target in [manifest] + [self.path(i) for i in range(len(self.keys))]:
            remove_stale_temps(target)
        return {i: self._load(i) for i in range(len(self.keys)) if self.path(i).exists()}

    def _check(self, manifest: Path) -> None:
        try:
            old = json.loads(manifest.read_text())
        except ValueError:
            raise ValueError(f"{manifest}: unreadable manifest; use another folder") from None
        if not isinstance(old, dict) or old.get("format") != self.manifest["format"]:
            raise ValueError(f"results_dir: {self.directory} holds no {self.contents} ({manifest})")
        for key, what in self.compared:
            if old.get(key) != self.manifest[key]:
                raise ValueError(
                    f"results_dir: {self.directory} holds a {self.study} with {what}; "
                    "use another folder or remove it"
                )

    def _load(self, i: int) -> dict:
        path = self.path(i)
        try:
            data = json.loads(path.read_text())
            if data["index"] != i or data["key"] != self.keys[i]:
                raise KeyError("index")
            return {k: v for k, v in data.items() if k not in ("index", "key")}
        except (ValueError, KeyError, TypeError):
            raise ValueError(
                f"{path}: not a {self.noun} file of this {self.study}; remove it"
            ) from None

    def write(self, i: int, fields: dict) -> dict:
        """Write task ``i``'s ``fields`` (a mapping of plain JSON data, without the keys
        ``index`` and ``key`` that the file adds) atomically; returns them as they read
        back.

        The folder and its manifest are made before the first task file (so a run that
        fails before any task finishes leaves nothing behind).
        """
        manifest = self.directory / MANIFEST
        if not manifest.exists():
            self.directory.mkdir(parents=True, exist_ok=True)
            dump_json(self.manifest, manifest)
        payload = {"index": i, "key": self.keys[i], **fields}
        text = json.dumps(payload, indent=1, allow_nan=False) + "\n"
        atomic_write_text(self.path(i), text)
        return {k: v for k, v in json.loads(text).items() if k not in ("index", "key")}
