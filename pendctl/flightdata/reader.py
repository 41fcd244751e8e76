"""The strict flight CSV reader (docs/flight-data.md).

A flight is one CSV file: a header row, then one row per sample, comma-separated
with ``.`` as decimal point. The reader checks the file's structure, its columns and
units, every cell and the time base, and reports the first problem in a one-line
:class:`~pendctl.flightdata.FlightDataError` naming the file, the line (header =
line 1) and the column (docs/flight-data.md, "Errors").

Examples
--------
>>> import pathlib, tempfile
>>> path = pathlib.Path(tempfile.mkdtemp()) / "bad.csv"
>>> _ = path.write_text("time_s,theta_rad\\n0.0,0.1\\n0.5,x\\n")
>>> try:
...     read_flight(path, kind="pendulum", min_periods=0)
... except FlightDataError as exc:
...     print(str(exc).replace(str(path), "bad.csv"))
bad.csv: line 3, column 'theta_rad': non-numeric value 'x'
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np

from ..core.oscillation import oscillation_periods
from ..core.validation import format_value, is_finite_number
from .errors import FlightDataError
from .record import FlightData
from .sidecar import read_sidecar, sidecar_path
from .units import (
    CHANNELS,
    PENDULUM_REQUIRED_COLUMNS,
    REQUIRED_COLUMNS,
    THETA,
    TIME,
    WIND_EAST,
    WIND_NORTH,
    WIND_PLANE,
    si_to_internal,
    to_si_name,
    unit_system,
)
from .wind import check_azimuth, resolve_record_wind

__all__ = ["UNIFORM_RTOL", "read_flight"]

#: Allowed relative deviation of a time step from the median step.
UNIFORM_RTOL = 1e-4

_KINDS = ("parachute", "pendulum")

_NUMBER = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*\Z")
_NON_FINITE = re.compile(r"\s*[+-]?(?:nan|inf|infinity)\s*\Z", re.IGNORECASE)
_NUMBER_CHARS = frozenset("0123456789.+-eE \t")


def read_flight(
    path,
    *,
    plane_azimuth_deg: float | None = None,
    resample_dt_s: float | None = None,
    min_periods: float = 3.0,
    kind: str = "parachute",
) -> FlightData:
    """Read a flight CSV strictly (docs/flight-data.md).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file. A sidecar ``NAME.toml`` next to it is read when present.
    plane_azimuth_deg : float, optional
        Azimuth of n1 (degrees from north, clockwise) to resolve ``wind_north_fps`` /
        ``wind_east_fps`` into the plane; overrides the sidecar's ``plane_azimuth_deg``.
    resample_dt_s : float, optional
        Resample linearly onto this uniform step (:meth:`FlightData.resample`). Without
        it a non-uniform file is rejected.
    min_periods : float
        Least number of oscillation periods of theta
        (:func:`~pendctl.core.oscillation.oscillation_periods`); 0 disables the check.
    kind : {"parachute", "pendulum"}
        ``"parachute"`` requires the velocity and wind channels; ``"pendulum"`` (the
        laboratory-pendulum records) only ``time_s`` and ``theta_rad``, reading the
        other channels when present.

    Returns
    -------
    FlightData
        In ft, s, rad. ``wind_north_fps`` / ``wind_east_fps``, when present, stay in
        :attr:`FlightData.extras` after resolution.

    Raises
    ------
    FlightDataError
        One-line message naming the file, column and line (header = line 1) for: an
        empty file or a header without rows, an empty or duplicate column name, a
        row with the wrong number of cells, a missing required column, mixed unit
        suffixes, a non-numeric, empty or NaN/inf cell, time not strictly increasing,
        non-uniform spacing (unless resampling), N/E winds without an azimuth, fewer
        than ``min_periods`` periods, and any sidecar problem (named by its file).

    Notes
    -----
    A step counts as uniform when it is within ``UNIFORM_RTOL`` (relative) of the
    median step; that allows times printed with a few significant digits.
    """
    path = Path(path)
    label = str(path)
    _check_options(kind, min_periods)
    header, header_line, cells, lines = _read_table(path, label)
    where_header = f"{label}: line {header_line} (header)"
    si = _file_is_si(header, where_header)
    file_name = to_si_name if si else (lambda column: column)
    _check_required_columns(cells, kind, file_name, where_header)

    data = {}
    for column in header:
        values = _parse_column(cells[column], column, lines, label)
        name, values = si_to_internal(column, values) if si else (column, values)
        data[name] = values
    _check_time_base(data[TIME], lines, label, uniform=resample_dt_s is None)

    sidecar = sidecar_path(path)
    meta = read_sidecar(sidecar) if sidecar.is_file() else {}
    azimuth = meta.get("plane_azimuth_deg")
    if plane_azimuth_deg is not None:
        azimuth = check_azimuth(plane_azimuth_deg, "plane_azimuth_deg")
    if not resolve_record_wind(data, azimuth) and kind == "parachute":
        north, east = file_name(WIND_NORTH), file_name(WIND_EAST)
        raise FlightDataError(
            f"{where_header}, columns '{north}', '{east}': N/E winds "
            f"need the plane azimuth; pass plane_azimuth_deg or set it in {sidecar.name}"
        )

    flight = FlightData(
        **{c: data.get(c) for c in CHANNELS},
        extras={c: v for c, v in data.items() if c not in CHANNELS},
        name=meta.get("name") or path.stem,
        source=path,
        n_chutes=meta.get("n_chutes"),
        plane_azimuth_deg=azimuth,
        rho_slug_ft3=meta.get("rho_slug_ft3"),
        params=meta.get("params") or {},
    )
    if resample_dt_s is not None:
        flight = flight.resample(resample_dt_s)
    if min_periods > 0:
        _check_periods(flight, min_periods, lines, label, file_name(THETA))
    return flight


# ---------------------------------------------------------------- file structure
def _check_options(kind: str, min_periods) -> None:
    if kind not in _KINDS:
        raise FlightDataError(f"kind: expected one of {', '.join(_KINDS)}, got {kind!r}")
    if not is_finite_number(min_periods) or min_periods < 0:
        raise FlightDataError(
            f"min_periods: expected a number >= 0, got {format_value(min_periods)}"
        )


def _read_table(path: Path, label: str):
    """Header, per-column cell lists and line numbers of a CSV file (structure checks)."""
    text = _read_text(path, label)
    header, header_line, rows, lines = _split_rows(text, label)
    where = f"{label}: line {header_line} (header)"
    _check_header(header, where)
    if not rows:
        raise FlightDataError(f"{where}: header only, no data rows")
    _check_row_widths(header, rows, lines, label)
    columns = {name: [row[j] for row in rows] for j, name in enumerate(header)}
    return header, header_line, columns, lines


def _read_text(path: Path, label: str) -> str:
    """The file as text (UTF-8, an optional byte-order mark dropped), not blank."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise FlightDataError(f"{label}: cannot read file ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FlightDataError(f"{label}: not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise FlightDataError(f"{label}: line 1 (header): empty file, expected a header row")
    return text


def _split_rows(text: str, label: str):
    """Header (names stripped), its line, the data rows and their lines; blank lines skipped."""
    reader = csv.reader(io.StringIO(text, newline=""))
    header, header_line, rows, lines = None, 0, [], []
    try:
        for row in reader:
            if not row or (len(row) == 1 and not row[0].strip()):
                continue  # blank line
            if header is None:
                header, header_line = [name.strip() for name in row], reader.line_num
            else:
                rows.append(row)
                lines.append(reader.line_num)
    except csv.Error as exc:
        raise FlightDataError(f"{label}: line {reader.line_num}: malformed CSV ({exc})") from None
    return header, header_line, rows, lines


def _check_header(header: list, where: str) -> None:
    """Comma-separated, every column named, no name twice."""
    if len(header) == 1 and any(sep in header[0] for sep in ";\t"):
        raise FlightDataError(
            f"{where}, column '{header[0][:40]}': one column only; "
            "columns must be separated by commas"
        )
    seen = {}
    for position, name in enumerate(header, start=1):
        if not name:
            raise FlightDataError(f"{where}: column {position} has an empty name")
        if name in seen:
            raise FlightDataError(
                f"{where}, column '{name}': duplicate column "
                f"(positions {seen[name]} and {position})"
            )
        seen[name] = position


def _check_row_widths(header: list, rows: list, lines: list, label: str) -> None:
    """Every data row has one cell per header column."""
    width = len(header)
    for row, line in zip(rows, lines, strict=True):
        if len(row) < width:
            raise FlightDataError(
                f"{label}: line {line}, column '{header[len(row)]}': missing cell "
                f"(row has {len(row)} cells, header {width})"
            )
        if len(row) > width:
            raise FlightDataError(
                f"{label}: line {line}: {len(row)} cells but the header names {width} columns "
                f"(last '{header[-1]}')"
            )


# ------------------------------------------------------------- columns and units
def _file_is_si(header: list, where_header: str) -> bool:
    """True for a file in ``_mps`` / ``_m`` units; mixed unit suffixes are an error."""
    systems = {}
    for column in header:
        system = unit_system(column)
        if system is not None:
            systems.setdefault(system, column)
    if len(systems) > 1:
        raise FlightDataError(
            f"{where_header}, columns '{systems['imperial']}' and '{systems['si']}': mixed unit "
            "suffixes; use _fps/_ft throughout or _mps/_m throughout"
        )
    return "si" in systems


def _check_required_columns(cells: dict, kind: str, file_name, where_header: str) -> None:
    """The required columns of ``kind`` and, for a parachute, one complete wind form."""
    required = REQUIRED_COLUMNS if kind == "parachute" else PENDULUM_REQUIRED_COLUMNS
    for column in required:
        if file_name(column) not in cells:
            raise FlightDataError(
                f"{where_header}, column '{file_name(column)}': missing required column"
            )
    if kind != "parachute" or file_name(WIND_PLANE) in cells:
        return
    wind_columns = [file_name(c) for c in (WIND_NORTH, WIND_EAST)]
    has_north_east = [c in cells for c in wind_columns]
    if not any(has_north_east):
        raise FlightDataError(
            f"{where_header}, column '{file_name(WIND_PLANE)}': missing required column "
            f"(or '{wind_columns[0]}' with '{wind_columns[1]}')"
        )
    if not all(has_north_east):
        given, absent = wind_columns if has_north_east[0] else wind_columns[::-1]
        raise FlightDataError(
            f"{where_header}, column '{absent}': missing; '{given}' needs it "
            f"(or give '{file_name(WIND_PLANE)}')"
        )


def _parse_column(cells: list, column: str, lines: list, label: str) -> np.ndarray:
    """Cells of one column as floats; the first bad cell is reported by line."""
    # Fast path for clean columns; the strict character set keeps out what numpy would
    # accept but the format does not (digit separators, 'nan', decimal commas, ...).
    if not set("".join(cells)) - _NUMBER_CHARS:
        try:
            values = np.array(cells, dtype=float)
        except ValueError:
            values = None
        if values is not None and np.all(np.isfinite(values)):
            return values
    for cell, line in zip(cells, lines, strict=True):
        where = f"{label}: line {line}, column '{column}'"
        if _NUMBER.match(cell):
            if not math.isfinite(float(cell)):
                raise FlightDataError(f"{where}: value {cell.strip()!r} overflows to infinity")
        elif not cell.strip():
            raise FlightDataError(f"{where}: empty cell")
        elif _NON_FINITE.match(cell):
            raise FlightDataError(f"{where}: non-finite value {cell.strip()!r} (NaN/inf)")
        else:
            raise FlightDataError(f"{where}: non-numeric value {cell.strip()!r}")
    return np.array(cells, dtype=float)


# -------------------------------------------------------------------- time base
def _check_time_base(time_s: np.ndarray, lines: list, label: str, *, uniform: bool) -> None:
    """At least two rows, strictly increasing times and, if ``uniform``, a uniform step."""
    if time_s.size < 2:
        raise FlightDataError(
            f"{label}: line {lines[0]}, column '{TIME}': one data row, at least 2 needed"
        )
    steps = np.diff(time_s)
    backwards = np.flatnonzero(steps <= 0.0)
    if backwards.size:
        k = int(backwards[0]) + 1
        raise FlightDataError(
            f"{label}: line {lines[k]}, column '{TIME}': time not increasing "
            f"({time_s[k]!r} after {time_s[k - 1]!r} on line {lines[k - 1]})"
        )
    if not uniform:
        return
    median_step = float(np.median(steps))
    off = np.flatnonzero(np.abs(steps - median_step) > UNIFORM_RTOL * median_step)
    if off.size:
        named = ", ".join(str(lines[k + 1]) for k in off[:5])
        more = f" (+{off.size - 5} more)" if off.size > 5 else ""
        worst = int(off[np.argmax(np.abs(steps[off] - median_step))])
        raise FlightDataError(
            f"{label}: lines {named}{more}, column '{TIME}': non-uniform time step "
            f"(median {median_step:.6g} s, {steps[worst]:.6g} s before line "
            f"{lines[worst + 1]}); ask for resampling (resample_dt_s) or fix the file"
        )


def _check_periods(flight: FlightData, min_periods: float, lines, label, theta_column) -> None:
    """The record holds at least ``min_periods`` oscillation periods of theta."""
    found = oscillation_periods(flight.time_s, flight.theta_rad)
    if found.n_periods < min_periods:
        period = f", period {found.period_s:.4g} s" if math.isfinite(found.period_s) else ""
        raise FlightDataError(
            f"{label}: lines {lines[0]}-{lines[-1]}, column '{theta_column}': only "
            f"{found.n_periods:.2f} oscillation periods of data ({found.n_crossings} zero "
            f"crossings in {flight.duration_s:.6g} s{period}); at least {min_periods:g} needed"
        )
