"""Truth simulator: the higher-fidelity model behind the sealed test flights of the diagnosis.

The diagnosis (``docs/effects.md``) is scored on flights whose answer it cannot see. They come
from this module, which is written apart from the baseline simulator on purpose, so that
the diagnosis cannot recognise the equations of its own model: its own right-hand side,
taken from ``docs/conventions.md`` in vector form, integrated by scipy's DOP853 (rtol 1e-9)
piece by piece between the wind samples, where the linearly interpolated wind has kinks
that an error-controlled integrator should not have to step over. With no effect switched
on it reproduces :func:`pendctl.simulation.simulate` (``model="full"``) to a few 1e-9 rad.

The right-hand side and its integration are in :mod:`.truth_model`.

Effects
-------
Each effect of :data:`~.effects.EFFECTS` is switched on with a dimensionless magnitude in
[0, 1] that maps to a documented physical range (:attr:`~.effects.EffectSpec.range`,
formula in :attr:`~.effects.EffectSpec.mapping`); magnitude 0 switches it off, so the run
is exactly the baseline. The truth forms differ on purpose from the candidate
augmentations the diagnosis fits (:attr:`~.effects.EffectSpec.candidate`);
``docs/effects_truth.md`` gives the formulas. ``canopy_breathing`` and
``transverse_swing`` lie outside the diagnosis' library. ``out_of_plane`` is the
dumbbell free in 3-D (:mod:`.truth_spatial`), seen in the recorded plane.

A sealed case (:func:`~.cases.make_case`) is a training and a holdout flight of one
vehicle (the ``cdt311`` parameters with the five aerodynamic parameters varied by up to
10 %) carrying the same effect, with different winds, initial states and noise. The
flights hold the columns of :data:`FLIGHT_COLUMNS` and a sidecar of name, n_chutes and
the sea-level density, whatever the effect; the answer stays in the
:class:`~.cases.TruthCase`.

Examples
--------
>>> import pendctl
>>> from pendctl.gapbench.effects import EFFECTS
>>> from pendctl.gapbench.truth import simulate_truth
>>> EFFECTS["capsule_drag"].range
(0.0, 400.0)
>>> run = simulate_truth(pendctl.preset("cdt311"), {"capsule_drag": 0.5}, duration_s=60.0)
>>> run.time_s.size, run.settings["capsule_drag"]["CDS_capsule_ft2"]
(601, 200.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter, lfilter_zi

from ..core.arguments import renamed_arguments
from ..core.plotting import control_plot, panel_axes
from ..flightdata import FlightData
from ..params import Parameters, parameter_set_argument
from ..simulation import Wind
from ..synthetic import FlightRecipe, colored_noise
from .effects import ALL_EFFECTS, resolve_effects
from .truth_model import _integrate, _realise, _TruthModel, icao_density_ratio
from .truth_spatial import spatial_truth

__all__ = [
    "FLIGHT_COLUMNS",
    "STATE_NAMES",
    "icao_density_ratio",
    "TruthRun",
    "simulate_truth",
]

#: Columns of every truth flight, whatever its effect.
FLIGHT_COLUMNS = (
    "time_s",
    "theta_rad",
    "v_down_air_fps",
    "v_lat_air_fps",
    "wind_plane_fps",
    "altitude_ft",
)
# The noise's seed stream: the one after the thirteen effects before ``out_of_plane``,
# whose stream comes after it, so that adding it left every other flight as it was.
_NOISE_STREAM = 13
#: Rigid-equivalent states of :attr:`TruthRun.states` (CM and the canopy-capsule line).
STATE_NAMES = ("x_ft", "z_ft", "u_fps", "w_fps", "theta_rad", "theta_dot_rad_s")


# ------------------------------------------------------------------------------ results
@dataclass(eq=False)
class TruthRun:
    """One truth flight: the record as a sensor sees it, and what lies behind it.

    Attributes
    ----------
    time_s : ndarray
        Sample times, s (0 to the duration).
    theta_rad, v_down_air_fps, v_lat_air_fps : ndarray
        Measured channels: sensor effects and (if asked) noise included. V_n3,air is
        formed against the known winds only, so it carries an unmeasured vertical wind.
    wind_plane_fps : ndarray
        Best-estimated horizontal wind in the recorded plane (what the record holds).
    altitude_ft : ndarray
        CM altitude.
    states : ndarray, shape (N, 6)
        True CM position and velocity and the canopy-capsule line's angle and rate
        (:data:`STATE_NAMES`); for ``transverse_swing`` in the yawed swing plane, for
        ``out_of_plane`` the angle seen in the recorded plane and its rate.
    clean : dict of ndarray
        The three measured channels without noise.
    truth : dict of ndarray
        ``theta_true_rad`` (line angle in the recorded plane before the sensor),
        ``alpha_rad``, ``rho_slug_ft3``, ``area_factor``, ``cn_static`` (quasi-steady
        C_N(alpha)) and ``cn_effective`` (after the lag), ``wind_down_true_fps`` (known +
        unmeasured), ``riser_stretch_ft``, ``riser_tension_lbf``, ``phi_rad`` (transverse
        swing).
    params : Parameters
    settings : dict
        Physical settings of the effects that are on (:func:`resolve_effects`).
    realisation : dict
        The flight's random draws per effect (phases, periods, initial disturbances).
    seed : int
    """

    time_s: np.ndarray
    theta_rad: np.ndarray
    v_down_air_fps: np.ndarray
    v_lat_air_fps: np.ndarray
    wind_plane_fps: np.ndarray
    altitude_ft: np.ndarray
    states: np.ndarray
    clean: dict
    truth: dict
    params: Parameters
    settings: dict
    realisation: dict
    seed: int
    state_names: tuple = STATE_NAMES

    def to_flight(self, name: str = "truth") -> FlightData:
        """The record as :class:`~pendctl.flightdata.FlightData` (:data:`FLIGHT_COLUMNS`).

        Sidecar: ``name``, ``n_chutes`` and the sea-level ``rho_slug_ft3`` the baseline
        holds; nothing about the effects.
        """
        return FlightData(
            time_s=self.time_s.copy(),
            theta_rad=self.theta_rad.copy(),
            v_down_air_fps=self.v_down_air_fps.copy(),
            v_lat_air_fps=self.v_lat_air_fps.copy(),
            wind_plane_fps=self.wind_plane_fps.copy(),
            altitude_ft=self.altitude_ft.copy(),
            name=name,
            n_chutes=self.params.n_chutes,
            rho_slug_ft3=self.params.rho_slug_ft3,
        )

    @renamed_arguments(axes="ax")
    def to_pandas(self):
        """Time, the measured channels, the winds, the true states and the truth channels."""
        import pandas as pd

        data = {
            "time_s": self.time_s,
            "theta_rad": self.theta_rad,
            "v_down_air_fps": self.v_down_air_fps,
            "v_lat_air_fps": self.v_lat_air_fps,
            "wind_plane_fps": self.wind_plane_fps,
            "altitude_ft": self.altitude_ft,
        }
        data.update({f"true_{k}": self.states[:, i] for i, k in enumerate(STATE_NAMES)})
        data.update({k: v for k, v in self.truth.items() if np.ndim(v) == 1})
        return pd.DataFrame(data)

    def plot(self, ax=None):
        """Measured and true swing angle, and V_n3,air, against time.

        ``ax``: the two panels (a new figure if None). Returns a :class:`control.ControlPlot`
        with ``axes`` of shape (2, 1).
        """
        axes = panel_axes(ax, (2, 1), figsize=(9, 5.5), sharex=True)
        ax_th, ax_v = axes.flat
        ax_th.plot(self.time_s, np.degrees(self.theta_rad), lw=0.8, label="theta, measured")
        ax_th.plot(self.time_s, np.degrees(self.truth["theta_true_rad"]), lw=1.0,
                   label="theta, true")  # fmt: skip
        ax_th.set_ylabel("swing angle [deg]")
        ax_v.plot(self.time_s, self.v_down_air_fps, lw=0.8, label="V_n3,air, measured")
        ax_v.set_ylabel("V_n3,air [ft/s]")
        ax_v.set_xlabel("time [s]")
        on = ", ".join(self.settings) or "no effect"
        ax_th.set_title(f"truth flight ({on})")
        for panel in axes.flat:
            panel.grid(True, alpha=0.3)
            panel.legend(loc="upper right")
        return control_plot(axes)

    def __repr__(self) -> str:
        on = ", ".join(self.settings) or "none"
        return (
            f"TruthRun(effects=[{on}], n={self.time_s.size}, "
            f"t=[0, {self.time_s[-1]:g}] s, seed={self.seed})"
        )


@parameter_set_argument()
def simulate_truth(
    params: Parameters,
    effects=None,
    wind: Wind | None = None,
    initial_state=None,
    duration_s: float = 300.0,
    dt_s: float = 0.1,
    seed: int = 0,
    *,
    altitude0_ft: float = 15000.0,
    wind_perp_fps=None,
    noise=None,
    rtol: float = 1e-9,
) -> TruthRun:
    """Simulate one truth flight with the given effects switched on.

    Parameters
    ----------
    params : Parameters
        Truth parameter set (the baseline's Table 1 / Table 2 values, possibly varied).
    effects : mapping, optional
        Effect name to magnitude in [0, 1] or to explicit settings
        (:func:`resolve_effects`). Several may be on at once. Default: none.
    wind : pendctl.simulation.Wind, optional
        Known winds: in-plane horizontal and vertical (the vertical part is known and
        subtracted from V_n3,air, unlike ``vertical_wind``). Default still air.
    initial_state : array_like of 6, optional
        ``x, z, u, w, theta, theta_dot`` of the CM and the line at t = 0. Default:
        steady descent at V_ss drifting with the wind, theta = 0.05 rad.
    duration_s, dt_s : float
        Record length and sample interval, s.
    seed : int
        Seeds the per-flight random draws of the effects (one independent stream per
        effect) and the noise.
    altitude0_ft : float
        Altitude of the CM at t = 0 (density and the ``altitude_ft`` column).
    wind_perp_fps : array_like, optional
        Horizontal wind across the recorded plane on ``wind.time_s``; only
        ``transverse_swing`` and ``out_of_plane`` use it. Default zero.
    noise : bool or pendctl.synthetic.FlightRecipe, optional
        Measurement noise by the synthetic-flight recipe (white + coloured of the
        recipe's ``noise_spectrum``); True takes the
        default :class:`~pendctl.synthetic.FlightRecipe` levels. Default none.
    rtol : float
        Relative tolerance of DOP853 (absolute tolerance ``rtol``, too).

    Returns
    -------
    TruthRun

    Notes
    -----
    Magnitudes give the random signs of ``sensor_bias`` and ``transverse_swing`` as +1
    (and ``out_of_plane`` its coning-onset form);
    :func:`make_case` draws them. With ``sensor_delay`` the angle before the record comes
    from integrating back from t = 0 over the delay plus eight filter time constants (an
    ``aero_lag`` state is held there, since a lag integrated backwards diverges); the
    record itself is the same as without the delay.

    Examples
    --------
    >>> import numpy as np, pendctl
    >>> p = pendctl.preset("cdt311")
    >>> run = simulate_truth(p, {"sensor_bias": 0.5}, duration_s=30.0)
    >>> round(float(np.degrees(np.mean(run.theta_rad - run.truth["theta_true_rad"]))), 6)
    1.5
    """
    wind, perp = _checked_inputs(
        params, wind, duration_s, dt_s, seed, altitude0_ft, wind_perp_fps, rtol
    )
    settings = resolve_effects(effects)
    streams = np.random.SeedSequence(int(seed)).spawn(len(ALL_EFFECTS) + 1)
    noise_stream = streams[_NOISE_STREAM]
    rngs = {
        name: np.random.default_rng(streams[i + (i >= _NOISE_STREAM)])
        for i, name in enumerate(ALL_EFFECTS)
    }
    realisation = {
        name: _realise(name, s, rngs[name], params, duration_s) for name, s in settings.items()
    }

    n_out = int(round(duration_s / dt_s)) + 1
    time_s = np.arange(n_out) * float(dt_s)
    if "out_of_plane" in settings:
        return _spatial_run(
            params, settings, realisation, wind, perp, initial_state, time_s, altitude0_ft,
            noise, noise_stream, seed,
        )  # fmt: skip
    duration = float(time_s[-1])
    model = _TruthModel(params, settings, realisation, wind, perp, altitude0_ft, duration)
    grid = _sensor_grid(settings.get("sensor_delay"), time_s, dt_s)
    S0 = _start_state(initial_state, wind, params, settings, realisation)
    breaks = list(wind.time_s) + [0.0]
    if "initial_conditions" in settings:
        breaks.append(settings["initial_conditions"]["fill_time_s"])
    y0 = model.initial_vector(S0, 0.0, realisation)
    Y = _integrate(model, y0, grid["t"], breaks, rtol)
    pre = _pre_roll(model, grid, y0, Y, breaks, rtol)
    theta_seen, theta_meas = _sensor_theta(model, settings, grid, pre, Y, time_s)

    # Velocity channels and truth diagnostics on the record's samples.
    Y_out = Y[grid["out_index"]]
    states = model.rigid_states(Y_out)
    column = _probe_columns(model, time_s, Y_out, breaks)
    wx_true, wz_true, wp_true = column("wind_x_fps"), column("wind_z_fps"), column("wind_perp_fps")
    wx_known, wz_known = wind.at(time_s)
    u_rel = states[:, 2] - wx_true
    if model.oop:
        v_lat = np.hypot(u_rel, Y_out[:, model.i_oop] - wp_true)
    else:
        v_lat = np.abs(u_rel)
    clean = {
        "theta_rad": theta_meas,
        "v_down_air_fps": states[:, 3] - wz_known,
        "v_lat_air_fps": v_lat,
    }
    if grid["delay"] and grid["delay"]["delay_s"] < 0.0:
        if model.oop:
            raise ValueError(
                "effects: sensor_delay with lagging velocity channels (delay_s < 0) cannot be "
                "combined with transverse_swing"
            )
        clean.update(_lagging_velocities(model, wind, grid, pre))
    measured = _with_noise(clean, noise, noise_stream, n_out, dt_s)
    truth = {
        "theta_true_rad": theta_seen[grid["out_index"]],
        "alpha_rad": column("alpha_rad"),
        "rho_slug_ft3": column("rho_slug_ft3"),
        "area_factor": column("area_factor"),
        "wind_down_true_fps": wz_true,
        "cn_static": column("cn_static"),
        "cn_effective": column("cn_effective"),
        "riser_stretch_ft": column("stretch_ft"),
        "riser_tension_lbf": column("tension_lbf"),
        "phi_rad": Y_out[:, model.i_oop + 1] if model.oop else np.zeros(n_out),
    }
    return _truth_run(time_s, measured, wx_known, altitude0_ft, states, clean, truth, params,
                      settings, realisation, seed)  # fmt: skip


def _truth_run(time_s, measured, wx_known, altitude0_ft, states, clean, truth, params,
               settings, realisation, seed) -> TruthRun:  # fmt: skip
    """The :class:`TruthRun` of a flight: its measured channels, states and truth."""
    return TruthRun(
        time_s=time_s,
        theta_rad=measured["theta_rad"],
        v_down_air_fps=measured["v_down_air_fps"],
        v_lat_air_fps=measured["v_lat_air_fps"],
        wind_plane_fps=np.asarray(wx_known, dtype=float),
        altitude_ft=float(altitude0_ft) - states[:, 1],
        states=states,
        clean=clean,
        truth=truth,
        params=params,
        settings=settings,
        realisation=realisation,
        seed=int(seed),
    )


def _spatial_run(params, settings, realisation, wind, perp, initial_state, time_s, altitude0_ft,
                 noise, noise_stream, seed) -> TruthRun:  # fmt: skip
    """An ``out_of_plane`` flight: the 3-D model (:mod:`.truth_spatial`), the same noise."""
    if len(settings) > 1:
        others = ", ".join(k for k in settings if k != "out_of_plane")
        raise ValueError(f"effects: out_of_plane (the 3-D truth) does not combine with {others}")
    S0 = _start_state(initial_state, wind, params, settings, realisation)
    clean, states, truth = spatial_truth(
        params, settings["out_of_plane"], realisation["out_of_plane"], wind, perp, S0, time_s
    )
    dt_s = float(time_s[1] - time_s[0])
    measured = _with_noise(clean, noise, noise_stream, time_s.size, dt_s)
    wx_known, _ = wind.at(time_s)
    return _truth_run(time_s, measured, wx_known, altitude0_ft, states, clean, truth, params,
                      settings, realisation, seed)  # fmt: skip


def _checked_inputs(params, wind, duration_s, dt_s, seed, altitude0_ft, wind_perp_fps, rtol):
    """One-line errors for bad arguments of :func:`simulate_truth`; the wind (still air by
    default) and the cross wind as arrays."""
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a pendctl.Parameters, got {type(params).__name__}")
    for key, value in (("duration_s", duration_s), ("dt_s", dt_s)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise ValueError(f"{key}: expected a number of seconds, got {value!r}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{key}: must be a positive number of seconds, got {value!r}")
    if duration_s < dt_s:
        raise ValueError(f"duration_s: must be at least dt_s = {dt_s!r}, got {duration_s!r}")
    if not (isinstance(altitude0_ft, (int, float, np.number)) and math.isfinite(altitude0_ft)):
        raise ValueError(f"altitude0_ft: must be a finite number, got {altitude0_ft!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    if not (0.0 < rtol < 1e-3):
        raise ValueError(f"rtol: must be in (0, 1e-3), got {rtol!r}")
    wind = Wind.constant() if wind is None else wind
    if not isinstance(wind, Wind):
        raise ValueError(f"wind: expected a pendctl.simulation.Wind, got {type(wind).__name__}")
    perp = None
    if wind_perp_fps is not None:
        perp = np.asarray(wind_perp_fps, dtype=float)
        if perp.shape != wind.time_s.shape or not np.all(np.isfinite(perp)):
            raise ValueError("wind_perp_fps: expected finite values on wind.time_s")
    return wind, perp


def _sensor_grid(delay, time_s, dt_s) -> dict:
    """Integration output grid ``t`` and the record's samples on it (``out_index``); with a
    sensor delay a fine grid, and the pre-roll grid before t = 0."""
    n_out = time_s.size
    if not delay:
        return {"t": time_s, "out_index": np.arange(n_out), "delay": None}
    # The delayed chain needs the motion before the record: integrate back from t = 0
    # over a pre-roll (|delay| + 8 filter time constants) on a grid of 200 Hz or finer.
    per_sample = max(1, math.ceil(dt_s / 0.005 - 1e-9))
    h_fine = dt_s / per_sample
    lag = abs(delay["delay_s"])
    steps_pre = math.ceil((lag + 8.0 * delay["filter_time_s"]) / h_fine - 1e-9)
    return {
        "t": np.arange((n_out - 1) * per_sample + 1) * h_fine,
        "out_index": np.arange(n_out) * per_sample,
        "delay": delay,
        "h_fine": h_fine,
        "steps_pre": steps_pre,
        "t_pre": -np.arange(steps_pre + 1) * h_fine,
    }


def _start_state(initial_state, wind, params, settings, realisation) -> np.ndarray:
    """Rigid initial state, with the disturbances of ``initial_conditions``."""
    if initial_state is None:
        wx0, _ = wind.at(0.0)
        S0 = np.array([0.0, 0.0, float(wx0), params.V_ss_fps, 0.05, 0.0])
    else:
        S0 = np.asarray(initial_state, dtype=float).copy()
        if S0.shape != (6,) or not np.all(np.isfinite(S0)):
            raise ValueError(
                "initial_state: expected 6 finite values (x_ft, z_ft, u_fps, w_fps, "
                "theta_rad, theta_dot_rad_s)"
            )
    if "initial_conditions" in settings:
        s, r = settings["initial_conditions"], realisation["initial_conditions"]
        S0[2] += r["extra_lateral_fps"]
        S0[3] /= math.sqrt(s["initial_area_fraction"])  # terminal speed of the smaller area
        S0[5] += r["extra_rate_rad_s"]
    return S0


def _pre_roll(model, grid, y0, Y, breaks, rtol):
    """With a sensor delay, the times and states of the pre-roll and the record's grid
    joined in time order (``t_all``, ``Y_all``); None without a delay."""
    if not grid["delay"]:
        return None
    t_pre_grid = grid["t_pre"]
    model.frozen_lag = True  # a lag integrated backwards would blow up; hold it
    Y_pre = _integrate(model, y0, t_pre_grid, breaks, rtol)
    model.frozen_lag = False
    return {
        "t_all": np.concatenate([t_pre_grid[:0:-1], grid["t"]]),
        "t_pre": t_pre_grid,
        "Y_pre": Y_pre,
        "Y_all": np.concatenate([Y_pre[:0:-1], Y]),
    }


def _slower_chain(values_all, t_all, grid) -> np.ndarray:
    """A signal through the slower sensor chain, on the record's samples: delayed by
    |delay_s| and filtered by the first-order low-pass of ``filter_time_s``."""
    delay, h_fine = grid["delay"], grid["h_fine"]
    shifted = np.interp(t_all - abs(delay["delay_s"]), t_all, values_all)
    tau = delay["filter_time_s"]
    a = math.exp(-h_fine / tau)
    b0 = 1.0 - tau * (1.0 - a) / h_fine  # exact for an input linear between grid points
    b1 = tau * (1.0 - a) / h_fine - a
    zi = lfilter_zi([b0, b1], [1.0, -a]) * shifted[0]  # at rest before the pre-roll
    filtered = lfilter([b0, b1], [1.0, -a], shifted, zi=zi)[0]
    return filtered[grid["steps_pre"] :][grid["out_index"]]


def _sensor_theta(model, settings, grid, pre, Y, time_s):
    """The angle in the recorded plane on the grid, and as measured on the record's
    samples: delayed and filtered when the angle's chain is the slower one, biased."""
    theta_seen = model.theta_seen(grid["t"], Y)
    theta_meas = theta_seen[grid["out_index"]]
    if grid["delay"] and grid["delay"]["delay_s"] > 0.0:
        seen_pre = model.theta_seen(pre["t_pre"], pre["Y_pre"])
        seen_all = np.concatenate([seen_pre[:0:-1], theta_seen])
        theta_meas = _slower_chain(seen_all, pre["t_all"], grid)
    if "sensor_bias" in settings:
        s = settings["sensor_bias"]
        duration = float(time_s[-1])
        drift = 1.0 + s["drift_fraction"] * (time_s / duration - 0.5)
        theta_meas = theta_meas + math.radians(s["bias_deg"]) * drift
    return theta_seen, theta_meas


def _lagging_velocities(model, wind, grid, pre) -> dict:
    """The air-relative velocity channels through the slower sensor chain (delay_s < 0):
    the sensed airspeed components, then the chain's delay and filter."""
    t_all = pre["t_all"]
    states = model.rigid_states(pre["Y_all"])
    wx, wz = wind.at(t_all)
    return {
        "v_down_air_fps": _slower_chain(states[:, 3] - wz, t_all, grid),
        "v_lat_air_fps": _slower_chain(np.abs(states[:, 2] - wx), t_all, grid),
    }


def _probe_columns(model, time_s, Y_out, breaks):
    """``column(key)``: a truth diagnostic of the right-hand side on the record's samples."""
    duration = float(time_s[-1])
    probes = []
    pieces = np.unique(np.concatenate([np.asarray(breaks, float), [0.0, duration]]))
    pieces = pieces[(pieces >= 0.0) & (pieces <= duration)]
    piece_of = np.clip(np.searchsorted(pieces, time_s, side="right"), 1, pieces.size - 1)
    for i in np.unique(piece_of):
        model.set_piece(pieces[i - 1], pieces[i])
        for k in np.flatnonzero(piece_of == i):
            probe = {}
            model.rhs(time_s[k], Y_out[k], probe)
            probes.append(probe)

    def column(key):
        return np.array([pr[key] for pr in probes])

    return column


def _with_noise(clean, noise, noise_stream, n_out, dt_s) -> dict:
    """The measured channels: ``clean`` plus the recipe's white and coloured noise."""
    measured = dict(clean)
    if noise is not None and noise is not False:
        recipe = FlightRecipe(name="noise", seed=0) if noise is True else noise
        if not isinstance(recipe, FlightRecipe):
            raise ValueError(f"noise: expected a bool or a FlightRecipe, got {noise!r}")
        rng = np.random.default_rng(noise_stream)
        for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
            white = recipe.noise_std[key] * rng.standard_normal(n_out)
            colored = colored_noise(
                rng, n_out, dt_s, recipe.colored_std[key], recipe.noise_time_s,
                recipe.noise_spectrum,
            )  # fmt: skip
            measured[key] = clean[key] + white + colored
    return measured
