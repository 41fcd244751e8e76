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
bits); a non-finite number in a verdict is stored as ``null``. The folder itself (files,
manifest check, atomic writes) is :class:`pendctl.core.resultstore.ResultStore`.
"""

from __future__ import annotations

from ..core.jsonsafe import to_json
from ..core.resultstore import MANIFEST, ResultStore, canonical, short_hash

__all__ = ["CaseStore", "MANIFEST", "canonical"]

FORMAT = "pendctl-gapbench-cases/1"


class CaseStore(ResultStore):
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
        self.options = canonical(options)
        self.cases = [canonical(case) for case in cases]
        head = canonical({"duration_s": float(duration_s), "options": self.options})
        keys = [short_hash(head + text) for text in self.cases]
        manifest = {
            "format": FORMAT,
            "n_cases": len(self.cases),
            "duration_s": float(duration_s),
            "options": self.options,
            "cases": [{"key": k, "case": c} for k, c in zip(keys, self.cases, strict=True)],
        }
        compared = (("duration_s", "another flight length"), ("options", "other diagnosis options"),
                    ("cases", "another case list"))  # fmt: skip
        super().__init__(directory, keys, manifest, compared=compared, noun="case",
                         study="benchmark", contents="gapbench cases")  # fmt: skip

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
        found = super().open()
        for i, fields in found.items():
            if not {"row", "verdict"} <= set(fields):
                raise ValueError(f"{self.path(i)}: not a case file of this benchmark; remove it")
        return {i: (f["row"], f["verdict"]) for i, f in found.items()}

    def write(self, i: int, row: dict, verdict: dict):
        """Write case ``i`` atomically; returns its row and verdict as they read back.

        The folder and its manifest are made before the first case file (so a run that
        fails before any case is diagnosed leaves nothing behind).
        """
        fields = {"row": to_json(row), "verdict": to_json(verdict, nonfinite="null")}
        back = super().write(i, fields)
        return back["row"], back["verdict"]
