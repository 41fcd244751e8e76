"""High-rate records brought down to the rate the model needs (docs/flight-data.md).

The parachute model's outputs hold the swing (periods of several seconds), its second
harmonic in the descent speed and the lateral speed, and little above; a 100-Hz record
carries those at ten times the samples the fit needs, and the output-error fit costs in
proportion to the samples. :func:`for_model` decimates such a record by an integer
factor after a zero-phase anti-aliasing filter (:meth:`FlightData.decimate`) onto a step
of at most ``MODEL_DT_S`` and at least ``SAMPLES_PER_PERIOD`` samples per swing period;
records within ``MIN_FACTOR`` of that rate are used as they are.

Examples
--------
>>> import numpy as np
>>> from pendctl.flightdata import FlightData
>>> t = np.arange(0.0, 120.0, 0.01)
>>> f = FlightData(time_s=t, theta_rad=0.2 * np.sin(2 * np.pi * t / 8.0))
>>> decimation_factor(f), round(for_model(f).dt_s, 9)
(10, 0.1)
"""

from __future__ import annotations

import math

from ..core.oscillation import oscillation_periods

__all__ = ["MODEL_DT_S", "SAMPLES_PER_PERIOD", "MIN_FACTOR", "decimation_factor", "for_model"]

#: Longest step the parachute fit is given, s (the rate of the built-in flights).
MODEL_DT_S = 0.1
#: Least number of samples per swing period after decimation.
SAMPLES_PER_PERIOD = 40
#: A record is decimated only when its rate is at least this multiple of the need.
MIN_FACTOR = 4


def decimation_factor(flight) -> int:
    """The integer factor :func:`for_model` decimates ``flight`` by (1: none)."""
    target = MODEL_DT_S
    found = oscillation_periods(flight.time_s, flight.theta_rad)
    if math.isfinite(found.period_s):
        target = min(target, found.period_s / SAMPLES_PER_PERIOD)
    factor = int(math.floor(target / flight.dt_s * (1.0 + 1e-9)))
    return factor if factor >= MIN_FACTOR else 1


def for_model(flight):
    """``flight`` decimated to the rate the model needs, or itself (module docstring)."""
    factor = decimation_factor(flight)
    return flight if factor == 1 else flight.decimate(factor)
