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
   spectrum, or with ``gust_spectrum="dryden"`` the two-pole Dryden form itself, sampled
   at 1 Hz. The oscillation plane has azimuth ``plane_azimuth_deg``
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
   low-pass component (``noise_spectrum``, default first-order Gauss-Markov, correlation
   time ``noise_time_s``; :func:`colored_noise`), so the residuals are
   colored the way smoothed flight reconstructions are. Standard deviations in
   ``noise_std`` (white) and ``colored_std`` (colored).
6. Sampling 10 Hz, duration ``duration_s``.

With ``model="spatial"`` the same recipe flies the dumbbell free in 3-D
(:mod:`pendctl.model.spatial`, docs/spatial.md) on the same time grid, step and winds:
the wind across the plane (along n2) drives it too unless ``crosswind=False`` (then the
record's north/east winds are the in-plane wind alone), the link
starts at ``phi0_deg`` out of the plane with rate ``phi_dot0_deg_s``, and the record gains
``phi_rad`` and ``v_out_air_fps`` (docs/flight-data.md, "Out-of-plane channels"), with the
noise model of theta and V_lat,air. The planar channels' noise is drawn first, in the
planar order, so a spatial flight started in the plane (phi0 = phi_dot0 = 0, no
crosswind) has the planar flight's channels (to the integrators' rounding, 1e-9).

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

from .flightdata import FlightData, plane_wind_to_north_east, resolve_wind_to_plane
from .params import Parameters, parameter_set_argument, preset
from .simulation import Simulator, Wind, simulate

__all__ = [
    "FlightRecipe",
    "RECIPES",
    "MODELS",
    "SPECTRA",
    "synthetic_flight",
    "wind_north_east",
    "colored_noise",
]

#: The models a synthetic flight can be flown with.
MODELS = ("full", "spatial")
#: Spectra of the coloured noise and of the gusts (:func:`colored_noise`).
SPECTRA = ("gauss_markov", "second_order", "dryden", "white")
#: Which planar channel's noise model each out-of-plane channel takes.
_NOISE_LIKE = {"phi_rad": "theta_rad", "v_out_air_fps": "v_lat_air_fps"}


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
    #: Spectrum of the coloured noise (:data:`SPECTRA`), correlation time noise_time_s.
    noise_spectrum: str = "gauss_markov"
    #: Spectrum of the gusts (:data:`SPECTRA`), correlation time gust_time_s.
    gust_spectrum: str = "gauss_markov"
    preset: str = "cdt311"
    model: str = "full"
    phi0_deg: float = 0.0
    phi_dot0_deg_s: float = 0.0
    crosswind: bool = True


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


def _shaping_filter(spectrum: str, tau: float):
    """(A, B, C) of the continuous shaping filter of a two-pole spectrum, time scale tau:
    ``second_order`` 1/(1 + tau s)^2, ``dryden`` (1 + sqrt(3) tau s)/(1 + tau s)^2 (the
    Dryden lateral gust form with tau = L/V)."""
    A = np.array([[0.0, 1.0], [-1.0 / tau**2, -2.0 / tau]])
    B = np.array([[0.0], [1.0]])
    if spectrum == "second_order":
        C = np.array([[1.0 / tau**2, 0.0]])
    else:
        C = np.array([[1.0 / tau**2, np.sqrt(3.0) / tau]])
    return A, B, C


def colored_noise(rng, n: int, dt_s: float, std: float, time_s: float, spectrum: str):
    """Stationary coloured Gaussian samples of standard deviation ``std``.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Number of samples, ``dt_s`` apart.
    std : float
        Stationary standard deviation (0 gives zeros).
    time_s : float
        Correlation time (``gauss_markov``) or time scale tau of the two-pole spectra.
    spectrum : {"gauss_markov", "second_order", "dryden", "white"}
        First-order Gauss-Markov; critically damped second order 1/(1 + tau s)^2;
        the Dryden lateral form (1 + sqrt(3) tau s)/(1 + tau s)^2; or white.

    Notes
    -----
    The two-pole processes are discretised exactly (Van Loan's matrix exponential for
    the sampled noise covariance) and started from their stationary distribution, so
    their spectrum does not depend on the sample interval.

    Examples
    --------
    >>> x = colored_noise(np.random.default_rng(0), 200000, 0.1, 2.0, 1.5, "dryden")
    >>> round(float(np.std(x)), 1)
    2.0
    """
    if spectrum not in SPECTRA:
        raise ValueError(f"spectrum: expected one of {', '.join(SPECTRA)}, got {spectrum!r}")
    if spectrum == "white":
        return std * rng.standard_normal(n)
    if spectrum == "gauss_markov":
        return _gauss_markov(rng, n, dt_s, std, time_s)
    from scipy.linalg import expm, solve_discrete_lyapunov

    A, B, C = _shaping_filter(spectrum, float(time_s))
    k = A.shape[0]
    # Van Loan: the discrete transition and the covariance of the noise it accumulates.
    M = np.zeros((2 * k, 2 * k))
    M[:k, :k], M[:k, k:], M[k:, k:] = -A, B @ B.T, A.T
    F = expm(M * dt_s)
    Ad = F[k:, k:].T
    Qd = Ad @ F[:k, k:]
    P = solve_discrete_lyapunov(Ad, Qd)
    scale = std / np.sqrt((C @ P @ C.T)[0, 0])
    root_q, root_p = _psd_root(Qd), _psd_root(P)
    w = rng.standard_normal((n, k)) @ root_q.T
    x = root_p @ rng.standard_normal(k)
    y = np.empty(n)
    for i in range(n):
        y[i] = C[0] @ x
        x = Ad @ x + w[i]
    return scale * y


def _psd_root(S):
    """A matrix R with R R^T = S for a symmetric positive semi-definite S."""
    lam, U = np.linalg.eigh(0.5 * (S + S.T))
    return U * np.sqrt(np.clip(lam, 0.0, None))


def wind_north_east(recipe: FlightRecipe, rng, time_s):
    """North and east wind (ft/s) of the recipe on ``time_s``: mean profile plus gusts."""
    frac = time_s / time_s[-1]
    speed = recipe.mean_speed_fps[0] + (recipe.mean_speed_fps[1] - recipe.mean_speed_fps[0]) * frac
    heading = np.radians(recipe.wind_toward_deg + recipe.turn_deg * frac)
    dt = time_s[1] - time_s[0]
    std, tau, spectrum = recipe.gust_std_fps, recipe.gust_time_s, recipe.gust_spectrum
    gn = colored_noise(rng, time_s.size, dt, std, tau, spectrum)
    ge = colored_noise(rng, time_s.size, dt, std, tau, spectrum)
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
        Other :class:`FlightRecipe` fields to change (e.g. ``duration_s=600``;
        ``model="spatial"`` with ``phi0_deg``, ``phi_dot0_deg_s``, ``crosswind`` for a
        flight in 3-D, see the module notes).

    Returns
    -------
    FlightData
        With the truth kept in ``extras`` as ``theta_true_rad`` (and ``phi_true_rad`` of
        a spatial flight) and the truth parameters in ``params`` (so the sidecar records
        them).

    Examples
    --------
    >>> f = synthetic_flight("cdt311", duration_s=60.0, model="spatial", phi0_deg=3.0)
    >>> f.out_of_plane, round(float(f.extras["phi_true_rad"][0]), 6)
    (True, 0.05236)
    """
    if name not in RECIPES:
        raise ValueError(f"name: unknown synthetic flight {name!r}; choose {', '.join(RECIPES)}")
    recipe = replace(RECIPES[name], **changes)
    if seed is not None:
        recipe = replace(recipe, seed=int(seed))
    if recipe.model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {recipe.model!r}")
    params = params if params is not None else preset(recipe.preset)
    rng = np.random.default_rng(recipe.seed)

    wind_t = np.arange(0.0, recipe.duration_s + 1.0, 1.0)
    north, east = wind_north_east(recipe, rng, wind_t)
    plane, perp = resolve_wind_to_plane(north, east, recipe.plane_azimuth_deg)
    wind = Wind(wind_t, plane, np.zeros_like(plane))
    if recipe.model == "spatial":
        if not recipe.crosswind:  # the record's north/east winds are the in-plane wind
            north, east = plane_wind_to_north_east(plane, 0.0, recipe.plane_azimuth_deg)
        truth = _spatial_truth(recipe, params, wind, perp if recipe.crosswind else None)
    else:
        run = simulate(
            params,
            model="full",
            duration_s=recipe.duration_s,
            dt_s=recipe.dt_s,
            theta0_rad=np.radians(recipe.theta0_deg),
            wind=wind,
        )
        truth = dict(run.outputs, time_s=run.time_s, z_ft=run.z_ft)
    t = truth["time_s"]
    n = t.size
    measured = {}
    keys = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")
    for key in keys + (tuple(_NOISE_LIKE) if recipe.model == "spatial" else ()):
        like = _NOISE_LIKE.get(key, key)
        white = recipe.noise_std.get(key, recipe.noise_std[like]) * rng.standard_normal(n)
        std = recipe.colored_std.get(key, recipe.colored_std[like])
        colored = colored_noise(
            rng, n, recipe.dt_s, std, recipe.noise_time_s, recipe.noise_spectrum
        )
        measured[key] = truth[key] + white + colored
    extras = {
        "wind_north_fps": np.interp(t, wind_t, north),
        "wind_east_fps": np.interp(t, wind_t, east),
        "theta_true_rad": truth["theta_rad"],
    }
    if recipe.model == "spatial":
        extras["phi_true_rad"] = truth["phi_rad"]
    return FlightData(
        time_s=t,
        theta_rad=measured["theta_rad"],
        v_down_air_fps=measured["v_down_air_fps"],
        v_lat_air_fps=measured["v_lat_air_fps"],
        wind_plane_fps=np.interp(t, wind_t, plane),
        altitude_ft=recipe.altitude0_ft - truth["z_ft"],
        extras=extras,
        name=recipe.name,
        n_chutes=params.n_chutes,
        plane_azimuth_deg=recipe.plane_azimuth_deg,
        rho_slug_ft3=params.rho_slug_ft3,
        params=params.to_dict(),
        phi_rad=measured.get("phi_rad"),
        v_out_air_fps=measured.get("v_out_air_fps"),
    )


def _spatial_truth(recipe: FlightRecipe, params: Parameters, wind: Wind, wind_y) -> dict:
    """The true channels of the recipe flown in 3-D (the full model's setup and start)."""
    sim = Simulator(params, "full", duration_s=recipe.duration_s, dt_s=recipe.dt_s, wind=wind)
    start = sim.default_initial_state(np.radians(recipe.theta0_deg))
    wy0 = 0.0 if wind_y is None else float(wind_y[0])
    S0 = sim.spatial_initial_state(
        start,
        phi_rad=np.radians(recipe.phi0_deg),
        phi_dot_rad_s=np.radians(recipe.phi_dot0_deg_s),
        wind_y0_fps=wy0,
    )
    states = sim.run_spatial(sim.pack(), S0, wind_y)[0]
    if not np.all(np.isfinite(states)):
        raise ValueError(f"{recipe.name}: the spatial flight diverged; shorten it or tilt less")
    return dict(sim.spatial_outputs(states, wind_y), time_s=sim.time_s, z_ft=states[:, 2])
