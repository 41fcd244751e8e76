"""Conversion of results to strict JSON, and atomic JSON output.

:func:`to_json` turns what pendctl results hold (numpy scalars and arrays, tuples,
paths, complex numbers, dataclasses) into plain JSON types. JSON has no NaN or
Infinity (``json.dumps`` would write the non-standard tokens ``NaN``/``Infinity``), so
a non-finite number is refused with an error naming its key path, or, with
``nonfinite="null"``, written as ``null`` where a result defines "undefined" that way
(the ``identify`` and ``analyze`` JSON of docs/cli.md). :func:`dumps` and
:func:`dump_json` serialise with ``allow_nan=False``.

For finite data the text equals what ``json.dumps`` writes for the same values (floats
by their shortest repr, mapping order kept).

Examples
--------
>>> import numpy as np
>>> to_json({"period_s": np.float64(7.5), "n": np.int64(3), "x": np.array([0.5, 1.0])})
{'period_s': 7.5, 'n': 3, 'x': [0.5, 1.0]}
>>> try:
...     to_json({"fit": {"theta_rad": {"rms": np.nan}}})
... except ValueError as exc:
...     print(exc)
fit.theta_rad.rms: non-finite number nan is not valid JSON
>>> to_json([1.0, float("inf")], nonfinite="null")
[1.0, None]
>>> dumps({"runs": 3, "ok": np.bool_(True)})
'{"runs": 3, "ok": true}'
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import PurePath

import numpy as np

from .atomicio import atomic_write_text

__all__ = ["to_json", "dumps", "dump_json"]

_NONFINITE = ("error", "null")


def _key(key) -> str:
    # The key strings json.dumps itself writes for non-string keys.
    if isinstance(key, str):
        return key
    if isinstance(key, (bool, np.bool_)):
        return "true" if key else "false"
    if key is None:
        return "null"
    if isinstance(key, (int, np.integer)):
        return str(int(key))
    if isinstance(key, (float, np.floating)):
        return repr(float(key))
    raise TypeError(f"JSON object keys must be str, int, float, bool or None, got {key!r}")


def _join(path: str, key: str) -> str:
    return key if not path else f"{path}.{key}"


def _convert(obj, path: str, nonfinite: str):
    if obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        if math.isfinite(value):
            return value
        if nonfinite == "null":
            return None
        raise ValueError(f"{path or '<root>'}: non-finite number {value!r} is not valid JSON")
    if isinstance(obj, (complex, np.complexfloating)):
        return [
            _convert(float(obj.real), f"{path}[0]", nonfinite),
            _convert(float(obj.imag), f"{path}[1]", nonfinite),
        ]
    if isinstance(obj, dict):
        return {_key(k): _convert(v, _join(path, _key(k)), nonfinite) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
        if not isinstance(obj, list):  # a 0-d array
            return _convert(obj, path, nonfinite)
    if isinstance(obj, (list, tuple)):
        return [_convert(v, f"{path}[{i}]", nonfinite) for i, v in enumerate(obj)]
    if isinstance(obj, PurePath):
        return str(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
        return _convert(fields, path, nonfinite)
    raise TypeError(f"{path or '<root>'}: {type(obj).__name__} is not JSON serialisable")


def to_json(obj, *, nonfinite: str = "error"):
    """``obj`` as plain JSON types (dict, list, str, int, float, bool, None).

    Parameters
    ----------
    obj : object
        Mappings (keys become strings the way ``json.dumps`` writes them), lists,
        tuples and numpy arrays (to lists), numpy scalars, ``complex`` (to ``[re,
        im]``), paths (to ``str``) and dataclass instances (to a mapping of their
        fields), nested arbitrarily.
    nonfinite : {"error", "null"}
        What a NaN or infinity becomes: an error (strict JSON, the default) or None.

    Returns
    -------
    object
        A structure ``json.dumps(..., allow_nan=False)`` accepts.

    Raises
    ------
    ValueError
        For a non-finite number with ``nonfinite="error"``; the message names its key
        path (``fit.theta_rad.rms``, ``ranking[2].delta_bic``).
    TypeError
        For an object of another type, naming its key path.
    """
    if nonfinite not in _NONFINITE:
        raise ValueError(f"nonfinite: expected 'error' or 'null', got {nonfinite!r}")
    return _convert(obj, "", nonfinite)


def dumps(obj, *, indent: int | None = None, nonfinite: str = "error") -> str:
    """Strict JSON text of ``obj`` (see :func:`to_json`); ``indent`` as for ``json.dumps``."""
    return json.dumps(to_json(obj, nonfinite=nonfinite), indent=indent, allow_nan=False)


def dump_json(obj, path, *, indent: int | None = 2, nonfinite: str = "error") -> None:
    """Write ``obj`` as strict JSON plus a final newline to ``path``, atomically.

    The text is converted completely before the file is touched, so an error leaves
    ``path`` as it was (see :mod:`pendctl.core.atomicio`).

    Examples
    --------
    >>> import json, pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.json"
    >>> dump_json({"period_s": np.float64(7.5)}, target)
    >>> json.loads(target.read_text())
    {'period_s': 7.5}
    """
    atomic_write_text(path, dumps(obj, indent=indent, nonfinite=nonfinite) + "\n")
