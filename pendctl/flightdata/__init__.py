"""Flight data: the record, the strict CSV reader and writer, units, sidecar and winds.

A flight is one CSV file (docs/flight-data.md): a header row, then one row per sample,
comma-separated with ``.`` as decimal point. Internally everything is ft, s, rad:

========================  ===============================================================
record        :class:`FlightData` and its derived quantities (window, resample,
              decimate)
reader        :func:`read_flight`, the strict CSV reader (bulk parse of long files)
writer        :func:`write_flight`
sidecar       the sidecar TOML: :func:`read_sidecar`, metadata checks, writing
timebase      the sampling policy: uniform, jittered, gapped and epoch clocks
plausibility  per-channel plausibility: :func:`check_plausible`,
              :func:`check_against_parameters`
decimation    high-rate records at the rate the model needs
units         column names, unit suffixes, the ft/m conversion, unit alternatives
wind          north/east winds resolved into the oscillation plane
errors        :class:`FlightDataError`, :class:`FlightDataWarning`
============  ===============================================================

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
