"""Plausibility of a flight record, channel by channel (docs/flight-data.md, "Plausibility").

A file can be well formed and still not be a parachute flight: columns swapped, m/s
under ``_fps`` names, degrees under ``_rad``, a time column in milliseconds. Each check
below states what physics requires of a channel, with a margin wide enough that no real
flight breaks it; a refusal says which channel, what was found and the likely cause.

=====================  ================================================================
channel                requirement
=====================  ================================================================
time step              ``MIN_STEP_S <= dt <= MAX_STEP_S`` (a swing of a few seconds
                       needs several samples per period)
record length          at most ``MAX_DURATION_S`` (a parachute descent from any altitude)
every channel          ``|value|`` below its bound (speeds, winds, altitude, angle)
theta_rad              ``|theta| <= pi/2`` (a swing beyond horizontal is no pendulum mode)
phi_rad                ``|phi| <= pi/2`` (the spatial model's domain: capsule below canopy)
v_down_air_fps         mean in ``[MIN_DESCENT_FPS, MAX_DESCENT_FPS]`` (down positive); with
                       a parameter set, mean / V_ss in ``DESCENT_RATIO``
v_lat_air_fps          a speed: its 5th percentile not below ``-max(2 ft/s, 4 noise)``;
                       mean below the mean descent speed
winds vs v_lat         a wind column must not follow the swing speed ``|dtheta/dt|`` much
                       better than ``v_lat_air_fps`` does (swapped columns)
theta_dot_rad_s        its integral matches theta (ratio in ``RATE_RATIO``)
altitude_ft            its mean descent rate matches the air-relative descent plus the
                       vertical wind (ratio in ``DESCENT_RATIO``)
=====================  ================================================================

Examples
--------
>>> import numpy as np
>>> from pendctl.flightdata import FlightData
>>> t = np.arange(0.0, 120.0, 0.1)
>>> flight = FlightData(time_s=t, theta_rad=np.degrees(0.2 * np.sin(t)))
>>> try:
...     check_plausible(flight, "demo.csv", kind="parachute")
... except FlightDataError as exc:
...     print(exc)  # doctest: +ELLIPSIS
demo.csv, column 'theta_rad': swing angle up to 11.46 rad beyond pi/2: degrees? ...
"""

from __future__ import annotations

import math

import numpy as np

from ..core.oscillation import oscillation_periods
from ..params import parameter_set_argument
from .errors import FlightDataError
from .units import ALTITUDE, PHI, THETA, TIME, V_DOWN, V_LAT, V_OUT, WIND_DOWN, WIND_PLANE

__all__ = [
    "MIN_STEP_S",
    "MAX_STEP_S",
    "MAX_DURATION_S",
    "MIN_DESCENT_FPS",
    "MAX_DESCENT_FPS",
    "DESCENT_RATIO",
    "RATE_RATIO",
    "check_plausible",
    "check_against_parameters",
]

#: Shortest and longest sample step, s (10 kHz; 1 Hz is four samples of a 4-s swing).
MIN_STEP_S = 1e-4
MAX_STEP_S = 1.0
#: Longest parachute record, s (4 h: a descent from 100,000 ft at 7 ft/s).
MAX_DURATION_S = 4 * 3600.0
#: Longest laboratory-pendulum record, s (one day).
MAX_PENDULUM_DURATION_S = 24 * 3600.0
#: Range of the mean air-relative descent speed, ft/s (a canopy near its landing speed
#: to a drogue at altitude).
MIN_DESCENT_FPS = 2.0
MAX_DESCENT_FPS = 1000.0
#: Allowed ratio of a measured descent speed to the one it must match (density over a
#: 40,000-ft span changes the steady descent by a factor of 1.7).
DESCENT_RATIO = (0.5, 2.0)
#: Allowed ratio of the integrated swing rate to the swing angle.
RATE_RATIO = (0.5, 2.0)
#: Largest magnitude per channel (internal units), beyond any parachute flight.
_BOUNDS = {
    V_DOWN: 2000.0,
    V_LAT: 2000.0,
    V_OUT: 2000.0,
    WIND_PLANE: 300.0,
    WIND_DOWN: 300.0,
    ALTITUDE: 200000.0,
}
_UNITS = {
    V_DOWN: "ft/s",
    V_LAT: "ft/s",
    V_OUT: "ft/s",
    WIND_PLANE: "ft/s",
    WIND_DOWN: "ft/s",
    ALTITUDE: "ft",
}


def check_plausible(flight, where: str, *, kind: str = "parachute", names=None) -> None:
    """Refuse a record that no parachute flight (or laboratory pendulum) can have.

    Parameters
    ----------
    flight : FlightData
        In internal units.
    where : str
        The file and its lines, for the messages.
    kind : {"parachute", "pendulum"}
        A laboratory-pendulum record is checked for its time base, its swing rate and
        ``|theta| <= 2 pi`` only.
    names : dict, optional
        Internal column name -> the file's column name, for the messages.

    Raises
    ------
    FlightDataError
        Naming the channel, what was found and the likely cause.
    """
    names = names or {}

    def refuse(column, text):
        raise FlightDataError(f"{where}, column '{names.get(column, column)}': {text}")

    _check_clock(flight, kind, refuse)
    _check_rate(flight, refuse)
    if kind == "pendulum":
        if np.abs(flight.theta_rad).max() > 2.0 * math.pi:
            refuse(THETA, _degrees_hint(flight.theta_rad, "2 pi"))
        return
    theta_max = float(np.abs(flight.theta_rad).max())
    if theta_max > 0.5 * math.pi:
        refuse(THETA, _degrees_hint(flight.theta_rad, "pi/2"))
    # The second link angle: beyond pi/2 the capsule would be above the canopies.
    if flight.phi_rad is not None and np.abs(flight.phi_rad).max() > 0.5 * math.pi:
        refuse(PHI, _degrees_hint(flight.phi_rad, "pi/2", "phi_deg"))
    for column, bound in _BOUNDS.items():
        values = getattr(flight, column)
        if values is not None and np.abs(values).max() > bound:
            worst = float(values[np.argmax(np.abs(values))])
            refuse(
                column,
                f"value {worst:.6g} {_UNITS[column]} beyond any parachute flight "
                f"(|value| <= {bound:g}); a unit or column mistake?",
            )
    if flight.v_down_air_fps is None:
        return
    _check_descent(flight, refuse)
    _check_lateral(flight, refuse)
    _check_altitude(flight, refuse, names)


def _degrees_hint(theta, limit: str, degrees_name: str = "theta_deg") -> str:
    peak = float(np.abs(theta).max())
    return (
        f"swing angle up to {peak:.4g} rad beyond {limit}: degrees? (name the column "
        f"'{degrees_name}' to have it converted)"
    )


def _check_clock(flight, kind: str, refuse) -> None:
    dt, duration = flight.dt_s, flight.duration_s
    ms = " (time in milliseconds? name the column 'time_ms' to have it converted)"
    if dt > MAX_STEP_S:
        refuse(
            TIME, f"sample step {dt:.6g} s, longer than {MAX_STEP_S:g} s of any swing record{ms}"
        )
    if dt < MIN_STEP_S:
        refuse(
            TIME,
            f"sample step {dt:.3g} s, shorter than {MIN_STEP_S:g} s (above 10 kHz): "
            "time in another unit than seconds?",
        )
    longest = MAX_DURATION_S if kind == "parachute" else MAX_PENDULUM_DURATION_S
    if duration > longest:
        refuse(TIME, f"record of {duration:.6g} s, longer than any flight ({longest:g} s){ms}")


def _check_descent(flight, refuse) -> None:
    mean = float(np.mean(flight.v_down_air_fps))
    if not MIN_DESCENT_FPS <= mean <= MAX_DESCENT_FPS:
        cause = (
            "down is positive; is it a wind or the lateral column?"
            if mean < MIN_DESCENT_FPS
            else "a unit or column mistake?"
        )
        refuse(
            V_DOWN,
            f"mean descent speed {mean:.4g} ft/s outside "
            f"[{MIN_DESCENT_FPS:g}, {MAX_DESCENT_FPS:g}] ft/s of any parachute; "
            f"{cause}",
        )


def _check_lateral(flight, refuse) -> None:
    v_lat = flight.v_lat_air_fps
    noise = float(np.std(np.diff(v_lat)) / math.sqrt(2.0))
    floor = -max(2.0, 4.0 * noise)
    low = float(np.percentile(v_lat, 5.0))
    if low < floor:
        refuse(
            V_LAT,
            f"a speed (horizontal magnitude), but 5 % of its samples are below "
            f"{low:.4g} ft/s (noise allows {floor:.3g}); a wind column?",
        )
    lateral, descent = float(np.mean(v_lat)), float(np.mean(flight.v_down_air_fps))
    if lateral > descent:
        refuse(
            V_LAT,
            f"mean lateral air speed {lateral:.4g} ft/s exceeds the mean descent "
            f"speed {descent:.4g} ft/s (a swing below 45 deg cannot); columns "
            f"'{V_DOWN}' and '{V_LAT}' swapped?",
        )
    swing = _swing_speed(flight)
    if swing is None:
        return
    own = _correlation(v_lat, swing)
    for column in (WIND_PLANE, WIND_DOWN):
        wind = getattr(flight, column)
        if wind is None:
            continue
        other = _correlation(wind, swing)
        if other > 0.5 and other > own + 0.3:
            refuse(
                column,
                f"follows the swing speed |dtheta/dt| (correlation {other:.2f}) "
                f"as the lateral air speed should, while '{V_LAT}' does not "
                f"({own:.2f}); columns '{V_LAT}' and '{column}' swapped?",
            )


def _swing_speed(flight):
    """|dtheta/dt| of theta smoothed over a twentieth of its period, or None."""
    found = oscillation_periods(flight.time_s, flight.theta_rad)
    if not math.isfinite(found.period_s) or found.n_periods < 2:
        return None
    width = max(1, int(round(0.05 * found.period_s / flight.dt_s)))
    smooth = np.convolve(flight.theta_rad, np.ones(width) / width, mode="same")
    return np.abs(np.gradient(smooth, flight.time_s))


def _correlation(a, b) -> float:
    sa, sb = float(np.std(a)), float(np.std(b))
    if sa == 0.0 or sb == 0.0:
        return 0.0
    return float(np.mean((a - a.mean()) * (b - b.mean())) / (sa * sb))


def _check_rate(flight, refuse) -> None:
    """A swing-rate column integrates to the swing angle (units and time base agree)."""
    rate = flight.extras.get("theta_dot_rad_s")
    if rate is None or flight.n_samples < 10:
        return
    t = flight.time_s
    integral = np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))))
    # remove mean and linear trend (a rate bias integrates to a drift)
    design = np.column_stack([np.ones_like(t), t - t.mean()])
    theta = flight.theta_rad - design @ np.linalg.lstsq(design, flight.theta_rad, rcond=None)[0]
    integral = integral - design @ np.linalg.lstsq(design, integral, rcond=None)[0]
    norm = float(np.dot(theta, theta))
    if norm == 0.0:
        return
    ratio = float(np.dot(theta, integral) / norm)
    if not RATE_RATIO[0] <= ratio <= RATE_RATIO[1]:
        refuse(
            "theta_dot_rad_s",
            f"the integral of the swing rate is {ratio:.4g} times the "
            "swing angle (expected 1): degrees per second, or a time "
            "column in another unit?",
        )


def _check_altitude(flight, refuse, names) -> None:
    altitude = flight.altitude_ft
    if altitude is None or np.ptp(altitude) == 0.0:
        return
    sink = -float(np.polyfit(flight.time_s - flight.time_s[0], altitude, 1)[0])
    wind_down = 0.0 if flight.wind_down_fps is None else float(np.mean(flight.wind_down_fps))
    expected = float(np.mean(flight.v_down_air_fps)) + wind_down
    ratio = sink / expected
    if not DESCENT_RATIO[0] <= ratio <= DESCENT_RATIO[1]:
        down = names.get(V_DOWN, V_DOWN)
        refuse(
            ALTITUDE,
            f"altitude falls at {sink:.4g} ft/s (over '{names.get(TIME, TIME)}') "
            f"but the air-relative descent '{down}' plus the vertical wind is "
            f"{expected:.4g} ft/s (ratio {ratio:.3g}); metres under '_ft', m/s "
            "under '_fps', or a time column in another unit?",
        )


@parameter_set_argument()
def check_against_parameters(flight, params, where: str | None = None) -> None:
    """The mean descent speed is near the steady descent V_ss of the parameter set.

    Parameters
    ----------
    flight : FlightData
    params : Parameters
        The parameter set the flight is to be fitted with (its V_ss_fps).
    where : str, optional
        The record, for the message (default its source or name).

    Raises
    ------
    FlightDataError
        When mean(v_down_air_fps) / V_ss is outside :data:`DESCENT_RATIO`: m/s under
        ``_fps`` names, swapped velocity and wind columns, or parameters of another
        system.
    """
    if flight.v_down_air_fps is None:
        return
    where = where or (str(flight.source) if flight.source is not None else flight.name)
    v_ss = float(params.V_ss_fps)
    mean = float(np.mean(flight.v_down_air_fps))
    ratio = mean / v_ss
    if not DESCENT_RATIO[0] <= ratio <= DESCENT_RATIO[1]:
        raise FlightDataError(
            f"{where}, column '{V_DOWN}': mean descent speed {mean:.4g} ft/s is {ratio:.3g} "
            f"times the steady descent {v_ss:.4g} ft/s of the parameters (expected "
            f"{DESCENT_RATIO[0]:g}-{DESCENT_RATIO[1]:g}): m/s under '_fps' names, swapped "
            "columns, or parameters of another parachute?"
        )
