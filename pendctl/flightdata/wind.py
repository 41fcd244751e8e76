"""Wind resolution: north/east winds of a record into the model's oscillation plane.

The model sees the horizontal wind along n1 of the plane of oscillation (W_x,
``wind_plane_fps``) and the vertical wind (``wind_down_fps``, down positive, taken
as is). A record may give the horizontal wind as north/east components instead;
this module resolves them with the plane azimuth (docs/flight-data.md,
"Plane azimuth").

Plane azimuth convention
------------------------
``plane_azimuth_deg`` (psi) is the compass direction of n1, the horizontal axis of the
oscillation plane along which positive theta swings the capsule: degrees from north,
clockwise (towards east). With n1 = (cos psi, sin psi) and n2 = n3 x n1 = (-sin psi,
cos psi) in (north, east) components,

    wind_plane = N cos psi + E sin psi,    wind_perp = -N sin psi + E cos psi.

psi and psi + 180 deg describe the same plane with opposite sign of n1, so the
azimuth must follow the direction of positive theta, not just the plane's line.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.validation import format_value, is_finite_number
from .errors import FlightDataError
from .units import WIND_EAST, WIND_NORTH, WIND_PLANE

__all__ = [
    "resolve_wind_to_plane",
    "plane_wind_to_north_east",
    "check_azimuth",
    "resolve_record_wind",
]


def check_azimuth(value, what: str) -> float:
    """``float(value)`` for a finite number of degrees, else a :class:`FlightDataError`.

    ``what`` names the value in the message (a key of a sidecar, an argument).
    """
    if not is_finite_number(value):
        raise FlightDataError(
            f"{what}: expected a finite number of degrees, got {format_value(value)}"
        )
    return float(value)


def resolve_wind_to_plane(north, east, azimuth_deg):
    """Resolve north/east winds into the oscillation plane.

    Parameters
    ----------
    north, east : array_like
        Horizontal wind components (towards north and towards east), any one unit.
    azimuth_deg : float
        Azimuth psi of n1, degrees from north, clockwise (see the module notes).

    Returns
    -------
    wind_plane : ndarray
        Component along n1, ``N cos psi + E sin psi`` (the model's W_x).
    wind_perp : ndarray
        Component along n2 = n3 x n1, ``-N sin psi + E cos psi`` (out of the plane);
        :func:`plane_wind_to_north_east` inverts the pair.

    Examples
    --------
    >>> plane, perp = resolve_wind_to_plane(3.0, 4.0, 90.0)
    >>> round(float(plane), 12), round(float(perp), 12)
    (4.0, -3.0)
    """
    psi = math.radians(check_azimuth(azimuth_deg, "azimuth_deg"))
    north = np.asarray(north, dtype=float)
    east = np.asarray(east, dtype=float)
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    return north * cos_psi + east * sin_psi, -north * sin_psi + east * cos_psi


def plane_wind_to_north_east(wind_plane, wind_perp, azimuth_deg):
    """Inverse of :func:`resolve_wind_to_plane`: (N, E) from the in- and out-of-plane parts.

    Examples
    --------
    >>> n, e = plane_wind_to_north_east(*resolve_wind_to_plane(1.0, 2.0, 33.0), 33.0)
    >>> round(float(n), 12), round(float(e), 12)
    (1.0, 2.0)
    """
    psi = math.radians(check_azimuth(azimuth_deg, "azimuth_deg"))
    wind_plane = np.asarray(wind_plane, dtype=float)
    wind_perp = np.asarray(wind_perp, dtype=float)
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    return wind_plane * cos_psi - wind_perp * sin_psi, wind_plane * sin_psi + wind_perp * cos_psi


def resolve_record_wind(data: dict, azimuth_deg: float | None) -> bool:
    """Add ``wind_plane_fps`` to the columns ``data`` from its north/east winds.

    Parameters
    ----------
    data : dict of str to ndarray
        Columns of a record in internal units; changed in place. The north/east
        columns stay (they become extras of the record).
    azimuth_deg : float or None
        Azimuth of n1, degrees; None when unknown.

    Returns
    -------
    bool
        False when the record gives north/east winds but no in-plane wind and the
        azimuth is unknown, so that the wind could not be resolved; else True.

    Examples
    --------
    >>> data = {"wind_north_fps": np.array([3.0]), "wind_east_fps": np.array([4.0])}
    >>> resolve_record_wind(data, 90.0), [round(float(w), 12) for w in data["wind_plane_fps"]]
    (True, [4.0])
    >>> resolve_record_wind({"wind_north_fps": 0.0, "wind_east_fps": 0.0}, None)
    False
    """
    if WIND_PLANE in data or WIND_NORTH not in data or WIND_EAST not in data:
        return True
    if azimuth_deg is None:
        return False
    data[WIND_PLANE], _ = resolve_wind_to_plane(data[WIND_NORTH], data[WIND_EAST], azimuth_deg)
    return True
