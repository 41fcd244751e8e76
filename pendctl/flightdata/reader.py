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
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.oscillation import oscillation_periods
from ..core.validation import format_value, is_finite_number
from .errors import FlightDataError, FlightDataWarning, require_positive_finite
from .plausibility import check_plausible
from .record import FlightData
from .sidecar import read_sidecar, sidecar_path
from .timebase import (
    UNIFORM_RTOL,
    ClockJudgement,
    judge_clock,
    printed_quantum,
    relative_clock,
    sort_and_merge,
    stamp_quanta,
)
from .units import (
    ALTERNATIVES,
    CHANNELS,
    PENDULUM_REQUIRED_COLUMNS,
    REQUIRED_COLUMNS,
    THETA,
    TIME,
    WIND_EAST,
    WIND_NORTH,
    WIND_PLANE,
    accepted_names,
    si_to_internal,
    to_si_name,
    unit_system,
)
from .wind import check_azimuth, resolve_record_wind

__all__ = ["UNIFORM_RTOL", "HEAD_BYTES", "Table", "read_table", "read_flight"]

#: A file up to this size is parsed strictly in one go; of a longer one, this much is
#: checked strictly before the bulk parse (early rejection).
HEAD_BYTES = 1 << 18
_CHUNK_BYTES = 1 << 24
#: Bytes the data rows of a clean file consist of (numbers, separators, line ends).
_DATA_BYTES = b"0123456789.+-eE \t,\r\n"
_BLANK_LINE = re.compile(rb"\n[ \t\r]*\n")
#: Names a file's time column may have (its stamps' printed precision is measured).
TIME_NAMES = tuple(accepted_names(TIME))

_KINDS = ("parachute", "pendulum")

_NUMBER = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*\Z", re.ASCII)
_NON_FINITE = re.compile(r"\s*[+-]?(?:nan|inf|infinity)\s*\Z", re.IGNORECASE)
_NUMBER_CHARS = frozenset("0123456789.+-eE \t")


def read_flight(
    path,
    *,
    plane_azimuth_deg: float | None = None,
    resample_dt_s: float | None = None,
    min_periods: float | None = None,
    kind: str = "parachute",
    check_plausibility: bool = True,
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
        Resample linearly onto this uniform step (:meth:`FlightData.resample`), after
        sorting reversed and merging duplicated stamps. Without it a record with a gap,
        a misplaced, duplicated or reversed stamp is rejected; a jittered clock is
        resampled onto its median step with a :class:`FlightDataWarning`.
    min_periods : float, optional
        Least number of oscillation periods of theta
        (:func:`~pendctl.core.oscillation.oscillation_periods`); 0 disables the check.
        Default 3 for a parachute record and 0 for a laboratory-pendulum record, whose
        diagnosis counts the turning points of free swing itself and says what a short
        record would need (docs/pendulum_diagnosis.md).
    kind : {"parachute", "pendulum"}
        ``"parachute"`` requires the velocity and wind channels; ``"pendulum"`` (the
        laboratory-pendulum records) only ``time_s`` and ``theta_rad``, reading the
        other channels when present.
    check_plausibility : bool
        Refuse channels that no parachute flight has
        (:func:`~pendctl.flightdata.plausibility.check_plausible`); default True.

    Returns
    -------
    FlightData
        In ft, s, rad. ``wind_north_fps`` / ``wind_east_fps``, when present, stay in
        :attr:`FlightData.extras` after resolution; :attr:`FlightData.notes` records the
        conversions and what was done to the clock.

    Raises
    ------
    FlightDataError
        One-line message naming the file, column and line (header = line 1) for: an
        empty file or a header without rows, an empty or duplicate column name, a
        row with the wrong number of cells, a missing required column, mixed unit
        suffixes, a non-numeric, empty or NaN/inf cell, a duplicated or reversed stamp
        or a gap (unless resampling), N/E winds without an azimuth, fewer than
        ``min_periods`` periods, an implausible channel, and any sidecar problem (named
        by its file).

    Warns
    -----
    FlightDataWarning
        One line when a jittered clock is resampled onto its median step.
    """
    path = Path(path)
    label = str(path)
    if min_periods is None:
        min_periods = 0.0 if kind == "pendulum" else 3.0
    _check_options(kind, min_periods)
    if resample_dt_s is not None:
        resample_dt_s = require_positive_finite(f"{label}: resample dt_s", resample_dt_s)
    table = read_table(path, label)
    header, lines = table.header, table.lines
    where_header = f"{label}: line {table.header_line} (header)"
    si = _file_is_si(header, where_header)
    file_name = to_si_name if si else (lambda column: column)
    _check_required_columns(header, kind, file_name, where_header)
    data, notes, origin = _convert_columns(table.columns, si, where_header)
    scale = ALTERNATIVES[origin[TIME]][1] if origin[TIME] in ALTERNATIVES else 1.0
    quanta_s = scale * stamp_quanta(table.columns[origin[TIME]], table.time_printed)
    data, clock = _time_base(data, lines, label, quanta_s, resample_dt_s)
    notes += clock.notes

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
        time_offset_s=clock.offset_s,
        notes=notes,
    )
    if resample_dt_s is not None:
        flight = flight.resample(resample_dt_s)
    elif clock.kind == "jittered":
        flight = flight.resample(clock.dt_s)
        warnings.warn(f"{label}: {clock.notes[-1]}", FlightDataWarning, stacklevel=2)
    where_rows = f"{label}: lines {lines[0]}-{lines[-1]}"
    if check_plausibility:
        check_plausible(flight, where_rows, kind=kind, names=origin)
    if min_periods > 0:
        _check_periods(flight, min_periods, lines, label, origin[THETA])
    return flight


def _convert_columns(columns: dict, si: bool, where_header: str):
    """Columns in internal units under internal names, the conversions as notes, and the
    file name of each internal column."""
    data, notes, origin = {}, (), {}
    if si:
        notes += ("SI file: _mps and _m columns converted to ft (1 ft = 0.3048 m)",)
    for column, values in columns.items():
        name = column
        if column in ALTERNATIVES:
            name, factor, conversion = ALTERNATIVES[column]
            values = values * factor
            notes += (f"column '{column}' read as '{name}' ({conversion})",)
        elif si:
            name, values = si_to_internal(column, values)
        if name in origin:
            raise FlightDataError(
                f"{where_header}, columns '{origin[name]}' and '{column}': both give "
                f"'{name}'; keep one"
            )
        origin[name] = column
        data[name] = values
    return data, notes, origin


def _time_base(data: dict, lines, label: str, quanta_s, resample_dt_s):
    """The columns on the judged clock (sorted and merged when resampling), the judgement."""
    time_s = data[TIME]
    if time_s.size < 2:
        raise FlightDataError(
            f"{label}: line {lines[0]}, column '{TIME}': one data row, at least 2 needed"
        )
    if resample_dt_s is None:
        clock = judge_clock(time_s, lines, label, quanta_s=quanta_s)
        data[TIME] = clock.time_s
        return data, clock
    others = {c: v for c, v in data.items() if c != TIME}
    time_s, merged, notes = sort_and_merge(time_s, others, f"{label}: column '{TIME}'")
    offset, note = relative_clock(time_s)
    merged[TIME] = time_s - offset
    return merged, ClockJudgement("resampled", time_s, resample_dt_s, offset, 0.0, notes + note)


# ---------------------------------------------------------------- file structure
def _check_options(kind: str, min_periods) -> None:
    if kind not in _KINDS:
        raise FlightDataError(f"kind: expected one of {', '.join(_KINDS)}, got {kind!r}")
    if not is_finite_number(min_periods) or min_periods < 0:
        raise FlightDataError(
            f"min_periods: expected a number >= 0, got {format_value(min_periods)}"
        )


@dataclass(frozen=True)
class Table:
    """The cells of a flight file as numbers, before any unit or clock handling.

    Attributes
    ----------
    header : list of str
        Column names as in the file (stripped).
    header_line : int
        Line of the header.
    columns : dict of str to ndarray
        Column name -> values.
    lines : ndarray of int
        File line of each data row.
    time_printed : tuple
        How the time stamps are printed (:func:`~pendctl.flightdata.timebase.printed_quantum`).
    """

    header: list
    header_line: int
    columns: dict
    lines: np.ndarray
    time_printed: tuple


def read_table(path: Path, label: str) -> Table:
    """Header, numeric columns and line numbers of a CSV file (structure and cell checks).

    A file up to :data:`HEAD_BYTES` is parsed strictly in one go. A longer one has its
    first :data:`HEAD_BYTES` checked strictly first (so a file that is wrong from its
    first lines is rejected at once), then its data are parsed in bulk by numpy when
    every byte is one a number or a separator can hold and no line is blank; anything
    else falls back to the strict parse, which names the first bad line.
    """
    try:
        with open(path, "rb") as stream:
            head = stream.read(HEAD_BYTES + 1)
    except OSError as exc:
        raise FlightDataError(f"{label}: cannot read file ({exc.strerror or exc})") from None
    if len(head) <= HEAD_BYTES:
        return _strict_table(_decode(head, label), label)
    cut = head.rfind(b"\n")
    head_table = _strict_table(_decode(head[: cut + 1], label), label, complete=False)
    table = _bulk_table(path, head_table)
    if table is not None:
        return table
    return _strict_table(_read_text(path, label), label)


def _strict_table(text: str, label: str, *, complete: bool = True) -> Table:
    """Every cell checked in Python; ``complete=False`` for the head of a longer file."""
    if not text.strip():
        raise FlightDataError(f"{label}: line 1 (header): empty file, expected a header row")
    header, header_line, rows, lines = _split_rows(text, label)
    where = f"{label}: line {header_line} (header)"
    _check_header(header, where)
    if not rows:
        if not complete:  # a header longer than the head: judged by the full parse
            return Table(header, header_line, {}, np.array([], dtype=int), ("exact", 0.0))
        raise FlightDataError(f"{where}: header only, no data rows")
    _check_row_widths(header, rows, lines, label)
    cells = {name: [row[j] for row in rows] for j, name in enumerate(header)}
    time_cells = next((cells[c] for c in TIME_NAMES if c in cells), [])
    columns = {name: _parse_column(cells[name], name, lines, label) for name in header}
    return Table(header, header_line, columns, np.array(lines), printed_quantum(time_cells[:1000]))


def _bulk_table(path: Path, head: Table) -> Table | None:
    """The whole file parsed by numpy, or None when it needs the strict parse."""
    if not head.columns:
        return None
    width = len(head.header)
    n_lines, last = 0, b"\n"
    with open(path, "rb") as stream:
        for _ in range(head.header_line):
            stream.readline()
        start = stream.tell()
        while chunk := stream.read(_CHUNK_BYTES):
            if chunk.translate(None, _DATA_BYTES) or _BLANK_LINE.search(last + chunk):
                return None
            n_lines += chunk.count(b"\n")
            last = chunk[-1:]
        n_lines += last != b"\n"
        stream.seek(start)
        try:
            values = np.loadtxt(stream, delimiter=",", comments=None, ndmin=2, dtype=float)
        except ValueError:
            return None
    if values.shape != (n_lines, width) or not np.isfinite(values).all():
        return None
    columns = {name: values[:, j].copy() for j, name in enumerate(head.header)}
    del values
    lines = head.header_line + 1 + np.arange(n_lines)
    return Table(head.header, head.header_line, columns, lines, head.time_printed)


def _decode(raw: bytes, label: str) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise FlightDataError(
            f"{label}: line {line}: not UTF-8 text (byte {exc.start}: {raw[exc.start]:#04x})"
        ) from None


def _read_text(path: Path, label: str) -> str:
    """The file as text (UTF-8, an optional byte-order mark dropped)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise FlightDataError(f"{label}: cannot read file ({exc.strerror or exc})") from None
    return _decode(raw, label)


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


def _check_required_columns(header: list, kind: str, file_name, where_header: str) -> None:
    """The required columns of ``kind`` and, for a parachute, one complete wind form."""
    required = REQUIRED_COLUMNS if kind == "parachute" else PENDULUM_REQUIRED_COLUMNS
    present = set(header)
    for column in required:
        alternatives = [a for a, (target, _, _) in ALTERNATIVES.items() if target == column]
        if not present & {file_name(column), *alternatives}:
            others = [n for n in accepted_names(column) if n != file_name(column)]
            raise FlightDataError(
                f"{where_header}, column '{file_name(column)}': missing required column "
                f"(accepted alternatives: {', '.join(repr(n) for n in others)})"
            )
    if kind != "parachute" or file_name(WIND_PLANE) in present:
        return
    wind_columns = [file_name(c) for c in (WIND_NORTH, WIND_EAST)]
    has_north_east = [c in present for c in wind_columns]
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


# -------------------------------------------------------------------- periods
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
