"""Built-in synthetic flights standing in for CDT 3-11 and CDT 3-12.

The real flight data is export-controlled, so pendctl makes stand-ins on demand, seeded
and reproducible, from its own full planar model. How each is made (this is the whole
recipe; :func:`synthetic_flight` follows it line by line):

1. Parameters: the ``cdt311`` preset (Table 1 and the Table 2 estimates), constant
   sea-level density, the pinned C_Nadot sign. These are the truth the identification
   should recover.
2. Winds (Figs. 3 and 8): a north/east wind made of a mean profile plus gusts. The mean
   wind blows toward the north-east (the system drifts that way, as in both flights);
   its speed falls linearly with the descent from ``mean_speed_fps[0]`` to
   ``mean_speed_fps[1]`` and its direction turns by ``turn_deg`` (shear). Gusts are two
   independent first-order Gauss-Markov processes (one per axis; standard deviation
   ``gust_std_fps``, correlation time ``gust_time_s``), a one-pole stand-in for a Dryden
   spectrum, sampled at 1 Hz. The oscillation plane has azimuth ``plane_azimuth_deg``
   (direction of n1, clockwise from north); the in-plane component drives the model and
   is written as ``wind_plane_fps``, the N/E components beside it. No vertical wind is
   applied and none is written: the flights have no best-estimated vertical wind.
3. Initial state: steady descent at V_ss drifting with the wind, swing ``theta0_deg``
   (about 15 deg for CDT 3-11, where the swing had already developed; about 5 deg for
   CDT 3-12, where it started right after inflation), zero swing rate. The full model
   then grows the swing to its limit cycle near 24-26 deg.
4. Altitude: ``altitude0_ft`` minus the CM's descent (``altitude_ft`` column); it is
   written for effects that need it and not used by the baseline (constant density).
5. Measurement noise on theta, V_n3,air and V_lat,air: white Gaussian noise plus a
   low-pass (AR(1), correlation time ``noise_time_s``) component, so the residuals are
   colored the way smoothed flight reconstructions are. Standard deviations in
   ``noise_std`` (white) and ``colored_std`` (colored).
6. Sampling 10 Hz, duration ``duration_s``.

Examples
--------
>>> from pendctl.synthetic import synthetic_flight
>>> f = synthetic_flight("cdt311")
>>> round(f.duration_s), f.n_samples
(300, 3001)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .flightdata import FlightData, resolve_wind_to_plane
from .params import Parameters, parameter_set_argument, preset
from .simulation import Wind, simulate

__all__ = ["FlightRecipe", "RECIPES", "synthetic_flight", "wind_north_east"]


@dataclass(frozen=True)
class FlightRecipe:
    """Everything that defines one synthetic flight (see the module notes)."""

    name: str
    seed: int
    duration_s: float = 300.0
    dt_s: float = 0.1
    theta0_deg: float = 15.0
    altitude0_ft: float = 10000.0
    plane_azimuth_deg: float = 100.0
    wind_toward_deg: float = 45.0
    mean_speed_fps: tuple = (22.0, 12.0)
    turn_deg: float = 20.0
    gust_std_fps: float = 3.0
    gust_time_s: float = 15.0
    noise_std: dict = field(
        default_factory=lambda: {"theta_rad": 0.004, "v_down_air_fps": 0.25, "v_lat_air_fps": 0.25}
    )
    colored_std: dict = field(
        default_factory=lambda: {"theta_rad": 0.003, "v_down_air_fps": 0.2, "v_lat_air_fps": 0.2}
    )
    noise_time_s: float = 2.0
    preset: str = "cdt311"


RECIPES = {
    "cdt311": FlightRecipe(name="cdt311", seed=311, theta0_deg=15.0, duration_s=300.0),
    "cdt312": FlightRecipe(
        name="cdt312",
        seed=312,
        theta0_deg=5.0,
        duration_s=250.0,
        altitude0_ft=8500.0,
        plane_azimuth_deg=110.0,
        wind_toward_deg=35.0,
        mean_speed_fps=(18.0, 9.0),
        turn_deg=-15.0,
    ),
}


def _gauss_markov(rng, n, dt, std, tau):
    """First-order Gauss-Markov samples with stationary standard deviation ``std``."""
    a = np.exp(-dt / tau)
    e = rng.standard_normal(n) * std * np.sqrt(1 - a * a)
    x = np.empty(n)
    x[0] = std * rng.standard_normal()
    for i in range(1, n):
        x[i] = a * x[i - 1] + e[i]
    return x


def wind_north_east(recipe: FlightRecipe, rng, time_s):
    """North and east wind (ft/s) of the recipe on ``time_s``: mean profile plus gusts."""
    frac = time_s / time_s[-1]
    speed = recipe.mean_speed_fps[0] + (recipe.mean_speed_fps[1] - recipe.mean_speed_fps[0]) * frac
    heading = np.radians(recipe.wind_toward_deg + recipe.turn_deg * frac)
    dt = time_s[1] - time_s[0]
    gn = _gauss_markov(rng, time_s.size, dt, recipe.gust_std_fps, recipe.gust_time_s)
    ge = _gauss_markov(rng, time_s.size, dt, recipe.gust_std_fps, recipe.gust_time_s)
    return speed * np.cos(heading) + gn, speed * np.sin(heading) + ge


@parameter_set_argument(optional=True)
def synthetic_flight(
    name: str = "cdt311", seed: int | None = None, params: Parameters | None = None, **changes
) -> FlightData:
    """Make a built-in synthetic flight (``"cdt311"`` or ``"cdt312"``).

    Parameters
    ----------
    name : {"cdt311", "cdt312"}
    seed : int, optional
        Replaces the recipe's seed (winds and noise); the default gives the built-in flight.
    params : Parameters, optional
        Truth parameters; default the recipe's preset (``cdt311``).
    **changes
        Other :class:`FlightRecipe` fields to change (e.g. ``duration_s=600``).

    Returns
    -------
    FlightData
        With the truth kept in ``extras`` as ``theta_true_rad`` and the truth parameters in
        ``params`` (so the sidecar records them).
    """
    if name not in RECIPES:
        raise ValueError(f"name: unknown synthetic flight {name!r}; choose {', '.join(RECIPES)}")
    recipe = replace(RECIPES[name], **changes)
    if seed is not None:
        recipe = replace(recipe, seed=int(seed))
    params = params if params is not None else preset(recipe.preset)
    rng = np.random.default_rng(recipe.seed)

    wind_t = np.arange(0.0, recipe.duration_s + 1.0, 1.0)
    north, east = wind_north_east(recipe, rng, wind_t)
    plane, _ = resolve_wind_to_plane(north, east, recipe.plane_azimuth_deg)
    wind = Wind(wind_t, plane, np.zeros_like(plane))
    run = simulate(
        params,
        model="full",
        duration_s=recipe.duration_s,
        dt_s=recipe.dt_s,
        theta0_rad=np.radians(recipe.theta0_deg),
        wind=wind,
    )
    n = run.time_s.size
    measured = {}
    for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
        white = recipe.noise_std[key] * rng.standard_normal(n)
        colored = _gauss_markov(rng, n, recipe.dt_s, recipe.colored_std[key], recipe.noise_time_s)
        measured[key] = run.outputs[key] + white + colored
    t = run.time_s
    return FlightData(
        time_s=t,
        theta_rad=measured["theta_rad"],
        v_down_air_fps=measured["v_down_air_fps"],
        v_lat_air_fps=measured["v_lat_air_fps"],
        wind_plane_fps=np.interp(t, wind_t, plane),
        altitude_ft=recipe.altitude0_ft - run.z_ft,
        extras={
            "wind_north_fps": np.interp(t, wind_t, north),
            "wind_east_fps": np.interp(t, wind_t, east),
            "theta_true_rad": run.theta_rad,
        },
        name=recipe.name,
        n_chutes=params.n_chutes,
        plane_azimuth_deg=recipe.plane_azimuth_deg,
        rho_slug_ft3=params.rho_slug_ft3,
        params=params.to_dict(),
    )
