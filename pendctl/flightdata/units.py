"""Column names, unit suffixes and the ft/m conversion of flight files.

Internally every record is in ft, s, rad (docs/flight-data.md, "Columns"). A file may
instead use ``_mps`` and ``_m`` for every dimensional column; the suffix of a column
name says its unit system, and 1 ft = 0.3048 m exactly.

Examples
--------
>>> unit_system("v_down_air_mps"), unit_system("altitude_ft"), unit_system("theta_rad")
('si', 'imperial', None)
>>> to_si_name("wind_plane_fps"), to_imperial_name("altitude_m")
('wind_plane_mps', 'altitude_ft')
>>> si_to_internal("altitude_m", np.array([3.048]))[0]
'altitude_ft'
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "M_PER_FT",
    "TIME",
    "THETA",
    "V_DOWN",
    "V_LAT",
    "WIND_PLANE",
    "WIND_NORTH",
    "WIND_EAST",
    "WIND_DOWN",
    "ALTITUDE",
    "PHI",
    "V_OUT",
    "OUT_OF_PLANE_COLUMNS",
    "REQUIRED_COLUMNS",
    "PENDULUM_REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "CHANNELS",
    "unit_system",
    "to_si_name",
    "to_imperial_name",
    "si_to_internal",
    "si_scale",
    "ALTERNATIVES",
    "accepted_names",
]

#: Metres per foot (exact, international foot).
M_PER_FT = 0.3048

TIME = "time_s"
THETA = "theta_rad"
V_DOWN = "v_down_air_fps"
V_LAT = "v_lat_air_fps"
WIND_PLANE = "wind_plane_fps"
WIND_NORTH = "wind_north_fps"
WIND_EAST = "wind_east_fps"
WIND_DOWN = "wind_down_fps"
ALTITUDE = "altitude_ft"
#: The out-of-plane channels of a 3-D record (docs/flight-data.md): the link's tilt
#: phi about n1 and the CM's air-relative velocity along n2.
PHI = "phi_rad"
V_OUT = "v_out_air_fps"
OUT_OF_PLANE_COLUMNS = (PHI, V_OUT)

#: Columns a parachute flight must hold (plus one wind form, see docs/flight-data.md).
REQUIRED_COLUMNS = (TIME, THETA, V_DOWN, V_LAT)
#: Columns a laboratory-pendulum record must hold.
PENDULUM_REQUIRED_COLUMNS = (TIME, THETA)
#: Columns read into named fields when present.
OPTIONAL_COLUMNS = (WIND_PLANE, WIND_DOWN, ALTITUDE, PHI, V_OUT)
#: Columns of :class:`~pendctl.flightdata.FlightData` in file order; the rest are extras.
CHANNELS = (TIME, THETA, V_DOWN, V_LAT, WIND_PLANE, WIND_DOWN, ALTITUDE, PHI, V_OUT)

_IMPERIAL_TO_SI = {"fps": "mps", "ft": "m"}
_SI_TO_IMPERIAL = {si: imperial for imperial, si in _IMPERIAL_TO_SI.items()}


def unit_system(column: str) -> str | None:
    """'imperial', 'si' or None (dimensionless or unknown suffix) from a column name."""
    suffix = column.rsplit("_", 1)[-1] if "_" in column else ""
    if suffix in _IMPERIAL_TO_SI:
        return "imperial"
    if suffix in _SI_TO_IMPERIAL:
        return "si"
    return None


def to_si_name(column: str) -> str:
    """``column`` with an imperial suffix replaced by its SI one (others unchanged)."""
    stem, _, suffix = column.rpartition("_")
    return f"{stem}_{_IMPERIAL_TO_SI[suffix]}" if stem and suffix in _IMPERIAL_TO_SI else column


def to_imperial_name(column: str) -> str:
    """``column`` with an SI suffix replaced by its imperial one (others unchanged)."""
    stem, _, suffix = column.rpartition("_")
    return f"{stem}_{_SI_TO_IMPERIAL[suffix]}" if stem and suffix in _SI_TO_IMPERIAL else column


def si_to_internal(column: str, values: np.ndarray) -> tuple[str, np.ndarray]:
    """Name and values of an SI file column in internal units (ft); others unchanged."""
    if unit_system(column) == "si":
        return to_imperial_name(column), values / M_PER_FT
    return column, values


def si_scale(column: str) -> float:
    """Factor from internal units to SI for ``column``: 0.3048 for ft-based, else 1."""
    return M_PER_FT if unit_system(column) == "imperial" else 1.0


#: Unit-suffixed alternative columns, converted on read: file name -> (internal name,
#: factor from the file's unit to the internal one, the conversion as recorded).
ALTERNATIVES = {
    "theta_deg": (THETA, math.pi / 180.0, "deg -> rad (x pi/180)"),
    "phi_deg": (PHI, math.pi / 180.0, "deg -> rad (x pi/180)"),
    "theta_dot_deg_s": ("theta_dot_rad_s", math.pi / 180.0, "deg/s -> rad/s (x pi/180)"),
    "time_ms": (TIME, 1e-3, "ms -> s (x 0.001)"),
}


def accepted_names(column: str) -> list[str]:
    """The file names accepted for internal ``column``: itself, its SI and unit alternatives.

    Examples
    --------
    >>> accepted_names("theta_rad"), accepted_names("v_lat_air_fps")
    (['theta_rad', 'theta_deg'], ['v_lat_air_fps', 'v_lat_air_mps'])
    """
    names = [column]
    if to_si_name(column) != column:
        names.append(to_si_name(column))
    names += [alt for alt, (target, _, _) in ALTERNATIVES.items() if target == column]
    return names
