"""Flight data: the record, the strict CSV reader and writer, units, sidecar and winds.

A flight is one CSV file (docs/flight-data.md): a header row, then one row per sample,
comma-separated with ``.`` as decimal point. Internally everything is ft, s, rad:

=====================  ======  ==========================================================
column                 unit    meaning
=====================  ======  ==========================================================
``time_s``             s       sample time, strictly increasing, uniform spacing
``theta_rad``          rad     swing angle in the plane of oscillation
``v_down_air_fps``     ft/s    V_n3,air: CM velocity relative to the air, down positive
``v_lat_air_fps``      ft/s    V_lat,air: magnitude of the horizontal air-relative velocity
``wind_plane_fps``     ft/s    horizontal wind along n1 of the oscillation plane
``wind_north_fps``,    ft/s    alternative to ``wind_plane_fps``, resolved with the plane
``wind_east_fps``              azimuth (:func:`resolve_wind_to_plane`)
``wind_down_fps``      ft/s    optional vertical wind, down positive (absent = unknown)
``altitude_ft``        ft      optional altitude for density (absent = constant density)
=====================  ======  ==========================================================

SI files use ``_mps`` and ``_m`` for every dimensional column and are converted on
read (1 ft = 0.3048 m exactly). Further columns are kept in :attr:`FlightData.extras`.
An optional sidecar ``NAME.toml`` next to ``NAME.csv`` holds ``name``, ``n_chutes``,
``plane_azimuth_deg``, ``rho_slug_ft3`` and a ``[params]`` table of Table 1/Table 2
overrides. The plane azimuth convention is set out in :mod:`pendctl.flightdata.wind`.

Modules
-------
=========  ==================================================================
record     :class:`FlightData` and its derived quantities (window, resample)
reader     :func:`read_flight`, the strict CSV reader
writer     :func:`write_flight`
sidecar    the sidecar TOML: :func:`read_sidecar`, metadata checks, writing
timebase   the sampling policy: uniform, jittered, gapped and epoch clocks
plausib.   per-channel plausibility (:mod:`~pendctl.flightdata.plausibility`)
units      column names, unit suffixes, the ft/m conversion, unit alternatives
wind       north/east winds resolved into the oscillation plane
errors     :class:`FlightDataError`, :class:`FlightDataWarning`
=========  ==================================================================

Examples
--------
>>> import numpy as np, pathlib, tempfile
>>> t = np.arange(0.0, 120.0, 0.5)
>>> flight = FlightData(time_s=t, theta_rad=0.2 * np.sin(2 * np.pi * t / 20.0),
...                     v_down_air_fps=np.full_like(t, 25.0), v_lat_air_fps=np.zeros_like(t),
...                     wind_plane_fps=np.zeros_like(t), name="demo")
>>> path = pathlib.Path(tempfile.mkdtemp()) / "demo.csv"
>>> _ = write_flight(flight, path)
>>> back = read_flight(path)
>>> back.n_samples, back.dt_s, bool(np.array_equal(back.theta_rad, flight.theta_rad))
(240, 0.5, True)
"""

from __future__ import annotations

from ..core.oscillation import PeriodEstimate, oscillation_periods
from .errors import FlightDataError, FlightDataWarning
from .plausibility import check_against_parameters, check_plausible
from .reader import UNIFORM_RTOL, read_flight
from .record import FlightData
from .sidecar import read_sidecar
from .units import M_PER_FT, OPTIONAL_COLUMNS, REQUIRED_COLUMNS
from .wind import plane_wind_to_north_east, resolve_wind_to_plane
from .writer import write_flight

__all__ = [
    "M_PER_FT",
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "UNIFORM_RTOL",
    "FlightDataError",
    "FlightDataWarning",
    "FlightData",
    "check_plausible",
    "check_against_parameters",
    "PeriodEstimate",
    "oscillation_periods",
    "resolve_wind_to_plane",
    "plane_wind_to_north_east",
    "read_sidecar",
    "read_flight",
    "write_flight",
]
