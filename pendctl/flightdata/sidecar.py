"""The sidecar TOML of a flight: reading, checking and writing its metadata.

An optional ``NAME.toml`` next to ``NAME.csv`` holds ``name``, ``n_chutes``,
``plane_azimuth_deg``, ``rho_slug_ft3`` and a ``[params]`` table of Table 1/Table 2
overrides (docs/flight-data.md, "Sidecar metadata").

Examples
--------
>>> import pathlib, tempfile
>>> csv_path = pathlib.Path(tempfile.mkdtemp()) / "drop.csv"
>>> text = sidecar_text({"name": "drop", "n_chutes": 2}, csv_path.stem)
>>> print(text, end="")
n_chutes = 2
>>> write_sidecar(csv_path, text)
>>> read_sidecar(sidecar_path(csv_path))["n_chutes"]
2
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from ..core.atomicio import atomic_write_text
from ..core.validation import format_value, is_finite_number
from ..params import PARAM_NAMES
from .errors import FlightDataError, require_positive_finite
from .wind import check_azimuth

__all__ = [
    "SIDECAR_KEYS",
    "sidecar_path",
    "validate_metadata",
    "read_sidecar",
    "sidecar_text",
    "write_sidecar",
]

#: Keys a sidecar may hold, in the order they are reported.
SIDECAR_KEYS = ("name", "n_chutes", "plane_azimuth_deg", "rho_slug_ft3", "params")


def sidecar_path(csv_path) -> Path:
    """The sidecar of a flight CSV: the same path with suffix ``.toml``."""
    return Path(csv_path).with_suffix(".toml")


# ---------------------------------------------------------------------- checking
def validate_metadata(meta: dict, label: str) -> dict:
    """Check sidecar-style metadata; returns it normalised (floats, int n_chutes).

    ``label`` (a file or a flight) starts every error message.
    """
    out = dict(meta)
    _check_name(meta.get("name"), label)
    n_chutes = meta.get("n_chutes")
    if n_chutes is not None:
        out["n_chutes"] = _check_n_chutes(n_chutes, label)
    azimuth = meta.get("plane_azimuth_deg")
    if azimuth is not None:
        out["plane_azimuth_deg"] = check_azimuth(azimuth, f"{label}: key 'plane_azimuth_deg'")
    rho = meta.get("rho_slug_ft3")
    if rho is not None:
        out["rho_slug_ft3"] = require_positive_finite(f"{label}: key 'rho_slug_ft3'", rho)
    out["params"] = _check_params(meta.get("params") or {}, out, label)
    return out


def _check_name(name, label: str) -> None:
    if name is not None and (not isinstance(name, str) or not name):
        raise FlightDataError(f"{label}: key 'name': expected a non-empty string, got {name!r}")


def _check_n_chutes(n_chutes, label: str) -> int:
    if isinstance(n_chutes, bool) or not isinstance(n_chutes, (int, np.integer)):
        raise FlightDataError(
            f"{label}: key 'n_chutes': expected an integer, got {format_value(n_chutes)}"
        )
    if n_chutes < 1:
        raise FlightDataError(
            f"{label}: key 'n_chutes': must be >= 1, got {format_value(n_chutes)}"
        )
    return int(n_chutes)


def _check_params(params, top_level: dict, label: str) -> dict:
    """The ``[params]`` table as floats (int ``n_chutes``), consistent with the top level."""
    if not isinstance(params, dict):
        raise FlightDataError(f"{label}: key 'params': expected a table, got {params!r}")
    clean = {}
    for key, value in params.items():
        if key not in PARAM_NAMES:
            raise FlightDataError(
                f"{label}: [params] key '{key}': unknown parameter; known: {', '.join(PARAM_NAMES)}"
            )
        if not is_finite_number(value):
            raise FlightDataError(
                f"{label}: [params] key '{key}': expected a number, got {format_value(value)}"
            )
        clean[key] = int(value) if key == "n_chutes" else float(value)
        top = top_level.get(key)
        if key in ("n_chutes", "rho_slug_ft3") and top is not None and top != clean[key]:
            raise FlightDataError(
                f"{label}: [params] key '{key}': {clean[key]!r} contradicts top-level {top!r}"
            )
    return clean


# ----------------------------------------------------------------------- reading
def read_sidecar(path) -> dict:
    """Read and check a sidecar TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The ``NAME.toml`` file.

    Returns
    -------
    dict
        Keys ``name`` (None when absent), ``n_chutes``, ``plane_azimuth_deg``,
        ``rho_slug_ft3`` (None when absent) and ``params`` (dict).

    Raises
    ------
    FlightDataError
        Unreadable or invalid TOML, an unknown key, or a value of the wrong type;
        the message names the sidecar file and the key.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
        data = tomllib.loads(raw.decode("utf-8-sig"))  # a BOM is accepted
    except OSError as exc:
        raise FlightDataError(f"{path}: cannot read sidecar ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise FlightDataError(
            f"{path}: line {line}: invalid sidecar TOML, not UTF-8 text (byte {exc.start}: "
            f"{raw[exc.start]:#04x})"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        message = " ".join(str(exc).split())
        raise FlightDataError(f"{path}: invalid sidecar TOML ({message})") from None
    for key in data:
        if key not in SIDECAR_KEYS:
            raise FlightDataError(
                f"{path}: key '{key}': unknown sidecar key; known: {', '.join(SIDECAR_KEYS)}"
            )
    return validate_metadata({key: data.get(key) for key in SIDECAR_KEYS}, str(path))


# ----------------------------------------------------------------------- writing
def sidecar_text(meta: dict, stem: str) -> str | None:
    """TOML text of the metadata ``meta`` of a flight written as ``stem.csv``.

    A ``name`` equal to ``stem`` is left out (the stem supplies it); None when
    nothing else remains, so that no sidecar is needed.
    """
    meta = dict(meta)
    if meta.get("name") == stem:
        del meta["name"]  # the stem names the flight already
    if not meta:
        return None
    import tomli_w

    return tomli_w.dumps(meta)


def write_sidecar(csv_path, text: str | None) -> None:
    """Write the sidecar of ``csv_path`` atomically, or remove a stale one for None.

    Removing a sidecar left by an earlier write to the same path keeps the pair
    reading back as written.
    """
    path = sidecar_path(csv_path)
    if text is not None:
        atomic_write_text(path, text)
    elif path.is_file():
        path.unlink()
