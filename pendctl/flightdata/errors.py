"""The exception and warning types of flight-data problems (docs/flight-data.md, "Errors")."""

from __future__ import annotations

from ..core.validation import require_finite, require_number, require_positive

__all__ = ["FlightDataError", "FlightDataWarning", "require_positive_finite"]


class FlightDataError(ValueError):
    """Bad flight data; a one-line message naming the file, the column and the row.

    Rows of a file are named by their physical line number in the CSV file (``line
    N``), counting the header as line 1, so without blank lines data row k sits on
    line k + 1. Errors in the header say ``line 1 (header)``; errors that concern a
    whole column (too few oscillation periods, say) give the range of lines. Data
    held in memory (a :class:`~pendctl.flightdata.FlightData` being built or written)
    is named by the 1-based sample number instead (``row k``).
    """


class FlightDataWarning(UserWarning):
    """A flight file accepted after a repair the user should know of (one line).

    Issued when a jittered clock is resampled onto its median step
    (docs/flight-data.md, "Time base").
    """


def require_positive_finite(name: str, value) -> float:
    """``float(value)`` for a finite number > 0, else a :class:`FlightDataError`.

    Examples
    --------
    >>> require_positive_finite("dt_s", 0.5)
    0.5
    >>> try:
    ...     require_positive_finite("flt.toml: key 'rho_slug_ft3'", -1.0)
    ... except FlightDataError as exc:
    ...     print(exc)
    flt.toml: key 'rho_slug_ft3': must be > 0, got -1.0
    """
    require_number(name, value, error=FlightDataError)
    require_finite(name, value, error=FlightDataError)
    return require_positive(name, value, error=FlightDataError)
