"""The flight CSV writer: a record and its sidecar, written atomically.

Values are written with Python's shortest round-trip representation, so that the
strict reader gives back every value exactly (docs/flight-data.md).

Examples
--------
>>> import numpy as np, pathlib, tempfile
>>> from pendctl.flightdata.record import FlightData
>>> flight = FlightData(time_s=[0.0, 0.5, 1.0], theta_rad=[0.1, 0.0, -0.1], name="lab")
>>> path = write_flight(flight, pathlib.Path(tempfile.mkdtemp()) / "lab.csv")
>>> print(path.read_text(), end="")
time_s,theta_rad
0.0,0.1
0.5,0.0
1.0,-0.1
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.atomicio import atomic_open
from ..core.validation import format_value
from .errors import FlightDataError
from .record import FlightData
from .sidecar import sidecar_text, write_sidecar
from .units import si_scale, to_si_name

__all__ = ["write_flight"]

#: Rows converted and checked at a time (bounds the memory of a long record).
_WRITE_CHUNK_ROWS = 4096


def write_flight(flight: FlightData, path, *, si: bool = False) -> Path:
    """Write ``flight`` as CSV (and its sidecar TOML), atomically.

    Values are written with Python's shortest round-trip representation, so
    ``read_flight(write_flight(f, p))`` reproduces every value exactly (for ``si=True``
    to within the rounding of the ft/m conversion, about 1e-16 relative).

    Parameters
    ----------
    flight : FlightData
    path : str or os.PathLike
        Target CSV. The sidecar goes to the same path with suffix ``.toml``.
    si : bool
        Write ``_mps`` / ``_m`` columns (values times 0.3048) instead of ft.

    Returns
    -------
    pathlib.Path
        The CSV path.

    Notes
    -----
    Both files are written to temporary files in the target directory and renamed into
    place only when complete (:func:`pendctl.core.atomicio.atomic_open`); a failure
    leaves the previous files untouched and no temporary file behind. The sidecar is
    written when the flight carries metadata other than a name equal to the file stem
    (which is then left out, as the stem supplies it); otherwise a sidecar left by an
    earlier write to the same path is removed, so that the pair always reads back as
    written.
    """
    path = Path(path)
    columns = flight.columns
    n = flight.n_samples
    for column, values in columns.items():
        if len(values) != n:
            raise FlightDataError(
                f"{path}: column '{column}': {len(values)} samples, time_s has {n}"
            )
    names = [to_si_name(c) if si else c for c in columns]
    scales = [si_scale(c) if si else 1.0 for c in columns]
    text = sidecar_text(flight.metadata, path.stem)
    with atomic_open(path, "w", newline="") as handle:
        handle.write(",".join(names) + "\n")
        for start in range(0, n, _WRITE_CHUNK_ROWS):
            stop = min(start + _WRITE_CHUNK_ROWS, n)
            block = _value_block(columns, names, scales, start, stop, path)
            handle.write("".join(",".join(map(repr, r)) + "\n" for r in block.tolist()))
    write_sidecar(path, text)
    return path


def _value_block(columns: dict, names: list, scales: list, start: int, stop: int, path):
    """Rows ``start:stop`` of every column as a float array in file units, all finite."""
    block = np.empty((stop - start, len(names)))
    for j, (column, values) in enumerate(columns.items()):
        try:
            block[:, j] = np.asarray(values[start:stop], dtype=float) * scales[j]
        except (TypeError, ValueError) as exc:
            raise FlightDataError(
                f"{path}: column '{column}', rows {start + 1}-{stop}: not numeric ({exc})"
            ) from None
    bad = ~np.isfinite(block)
    if bad.any():
        row, j = (int(k) for k in np.argwhere(bad)[0])
        raise FlightDataError(
            f"{path}: row {start + row + 1}, column '{names[j]}': non-finite value "
            f"{format_value(block[row, j])} cannot be written"
        )
    return block
