"""Simulation of the full and rotational models: single runs and the batch mode.

One simulator serves everything in pendctl (identification, diagnosis, Monte Carlo and
the report). The models are the compiled right-hand sides of :mod:`pendctl.model`, named
or given as a :class:`~pendctl.model.planar.PlanarModel`, and the integrator is the fixed-step
5th-order Dormand-Prince formula of :mod:`pendctl.model.integrator`: the output interval
``dt_s`` is split into equal internal steps no longer than ``max_step_s``. The default,
0.05 s, keeps the global theta error of the full model over a 900-s flight near 2e-9 rad;
0.1 s gives about 2e-7 rad.

Examples
--------
>>> import pendctl
>>> run = pendctl.simulate(pendctl.preset("cdt311"), model="rotational", duration_s=300.0)
>>> run.theta_rad.shape
(3001,)
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from .aero import TabulatedAero
from .core.arguments import check_keywords, renamed_arguments
from .core.oscillation import oscillation_amplitude, oscillation_period
from .core.plotting import control_plot, panel_axes
from .core.validation import require_finite, require_finite_array
from .model.augmented import AUGMENTED
from .model.domain import THETA_LIMIT_RAD
from .model.formulas import (
    airspeed_from_pressure,
    axial_coefficient_at_zero,
    steady_descent_pressure,
)
from .model.integrator import integrate_batch
from .model.outputs import measured_outputs, spatial_measured_outputs
from .model.planar import FULL, P_CA0, P_CNAD, P_VSS, ROTATIONAL, PlanarModel, planar_aux
from .model.spatial import SPATIAL_STATES, run_spatial, spatial_deriv
from .models import (
    FULL_INPUTS,
    FULL_OUTPUTS,
    ROT_INPUTS,
    ROT_OUTPUTS,
    air_relative,
    pack_params,
    rotational_coefficients,
)
from .params import Parameters, as_parameters, parameter_set_argument

__all__ = [
    "Wind",
    "standard_density_table",
    "Simulator",
    "SimulationResult",
    "BatchResult",
    "simulate",
    "simulate_batch",
    "NOISE_STD",
    "MODELS",
    "SimulationError",
    "THETA_LIMIT_RAD",
]

MODELS = ("full", "rotational")
_PLANAR_MODELS = {m.name: m for m in (FULL, ROTATIONAL, AUGMENTED)}
_SETUP_KEYWORDS = ("wind", "density", "altitude0_ft", "aero", "eq11_sign", "max_step_s")


class SimulationError(ValueError):
    """A simulation left the model's domain (non-finite state or |theta| too large)."""


#: Default measurement-noise standard deviations added when a noise seed is given.
NOISE_STD = {"theta_rad": 0.005, "v_down_air_fps": 0.3, "v_lat_air_fps": 0.3}

_KGM3_TO_SLUGFT3 = 1.0 / 515.378818
_FT_TO_M = 0.3048


@dataclass(frozen=True)
class Wind:
    """Wind inputs on a uniform time grid (linear interpolation in between, ends held).

    Attributes
    ----------
    time_s : ndarray
        Uniformly spaced sample times, s (relative to the simulation start).
    wind_plane_fps : ndarray
        Horizontal wind along n1 of the oscillation plane, ft/s.
    wind_down_fps : ndarray
        Vertical wind, down positive, ft/s (zeros when unknown).
    """

    time_s: np.ndarray
    wind_plane_fps: np.ndarray
    wind_down_fps: np.ndarray = None

    def __post_init__(self):
        t = np.asarray(self.time_s, dtype=float)
        wx = np.asarray(self.wind_plane_fps, dtype=float)
        wz = np.zeros_like(wx) if self.wind_down_fps is None else np.asarray(self.wind_down_fps)
        if t.ndim != 1 or t.size < 1 or wx.shape != t.shape or wz.shape != t.shape:
            raise ValueError("wind: time_s, wind_plane_fps and wind_down_fps must be equal 1-D")
        for name, values in (("time_s", t), ("wind_plane_fps", wx), ("wind_down_fps", wz)):
            require_finite_array(f"wind {name}", values)
        if t.size > 1:
            d = np.diff(t)
            if np.any(d <= 0) or np.ptp(d) > 1e-6 * d.mean() + 1e-9:
                raise ValueError("wind: time_s must be uniformly spaced and increasing")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "wind_plane_fps", wx)
        object.__setattr__(self, "wind_down_fps", wz.astype(float))

    @classmethod
    def constant(cls, wind_plane_fps=0.0, wind_down_fps=0.0) -> Wind:
        return cls(np.array([0.0]), np.array([wind_plane_fps]), np.array([wind_down_fps]))

    @classmethod
    def from_csv(cls, path) -> Wind:
        """Read ``time_s,wind_plane_fps[,wind_down_fps]`` (the ``--wind-csv`` format)."""
        import pandas as pd

        df = pd.read_csv(path)
        for col in ("time_s", "wind_plane_fps"):
            if col not in df.columns:
                raise ValueError(f"{path}: missing column {col}")
        for col in df.columns:
            if not np.all(np.isfinite(pd.to_numeric(df[col], errors="coerce"))):
                raise ValueError(f"{path}: column {col} has non-numeric or non-finite values")
        down = df["wind_down_fps"].to_numpy(float) if "wind_down_fps" in df else None
        try:
            return cls(df["time_s"].to_numpy(float), df["wind_plane_fps"].to_numpy(float), down)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None

    def at(self, time_s):
        """(wind_plane_fps, wind_down_fps) at the given times."""
        if self.time_s.size == 1:
            shape = np.shape(time_s)
            return np.full(shape, self.wind_plane_fps[0]), np.full(shape, self.wind_down_fps[0])
        return (
            np.interp(time_s, self.time_s, self.wind_plane_fps),
            np.interp(time_s, self.time_s, self.wind_down_fps),
        )

    def _kernel_tables(self):
        t0 = float(self.time_s[0])
        wdt = float(self.time_s[1] - self.time_s[0]) if self.time_s.size > 1 else 1.0
        return t0, wdt, self.wind_plane_fps, self.wind_down_fps


def standard_density_table(h_min_ft=-1000.0, h_max_ft=60000.0, step_ft=100.0):
    """ICAO standard-atmosphere density (the ``ambiance`` package) tabulated for the kernels.

    Returns ``(altitude_ft, rho_slug_ft3)``; the kernels interpolate linearly, which on a
    100-ft grid is within 2e-7 relative of the closed form.
    """
    from ambiance import Atmosphere

    h = np.arange(h_min_ft, h_max_ft + step_ft, step_ft)
    rho = Atmosphere(h * _FT_TO_M).density * _KGM3_TO_SLUGFT3
    return h, np.asarray(rho, dtype=float)


def _aero_tables(aero):
    if aero is None:
        e = np.empty(0)
        return e, e, e, e
    if not isinstance(aero, TabulatedAero):
        raise TypeError("aero: expected a pendctl.aero.TabulatedAero or None (the cubic)")
    return aero.alpha_rad, aero.CN_table, aero.CA_table, aero.CNadot_table


def _steps(dt, max_step_s):
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt_s: must be a positive number of seconds, got {dt!r}")
    if not (max_step_s > 0 and math.isfinite(max_step_s)):
        raise ValueError(f"max_step_s: must be > 0, got {max_step_s!r}")
    every = max(1, math.ceil(dt / max_step_s - 1e-9))
    return dt / every, every


class Simulator:
    """A prepared simulation setup that runs batches of parameter sets and initial states.

    Everything that does not change between runs (model, time grid, winds, density and
    aerodynamic tables) is fixed at construction, so repeated calls (sensitivities
    in output-error identification, the diagnosis, Monte Carlo) pay only for the
    integration.

    Parameters
    ----------
    params : Parameters, str or path
        Template parameter set (or a preset name or TOML file); batch rows may override
        the aerodynamic parameters.
    model : {"full", "rotational", "augmented"} or PlanarModel
        The model of :mod:`pendctl.model` to integrate. ``"augmented"`` is the full model
        with the diagnosis' candidate terms (parameter rows of
        :data:`pendctl.model.augmented.N_Q` columns, built by the caller).
    duration_s, dt_s : float
        Length of the run and output sample interval, s.
    wind : Wind, optional
        Wind inputs (full model only). Default still air.
    density : {"constant", "standard"}
        Constant ``params.rho_slug_ft3`` or the standard atmosphere along the descent.
    altitude0_ft : float
        Altitude at t = 0 for ``density="standard"``.
    aero : TabulatedAero, optional
        Database aerodynamic tables instead of the cubic.
    eq11_sign : bool
        Use the printed Eq. 11 sign of the unsteady term instead of the pinned one.
    max_step_s : float
        Longest internal integration step, s.
    """

    @renamed_arguments(duration="duration_s", dt="dt_s")
    def __init__(
        self,
        params: Parameters,
        model: str | PlanarModel = "full",
        duration_s: float = 900.0,
        dt_s: float = 0.1,
        wind: Wind | None = None,
        density: str = "constant",
        altitude0_ft: float = 0.0,
        aero: TabulatedAero | None = None,
        eq11_sign: bool = False,
        max_step_s: float = 0.05,
    ):
        params = as_parameters(params)
        spec = _PLANAR_MODELS.get(model) if isinstance(model, str) else model
        if not isinstance(spec, PlanarModel):
            raise ValueError(f"model: must be one of {tuple(_PLANAR_MODELS)}, got {model!r}")
        if not (duration_s > 0 and math.isfinite(duration_s)):
            raise ValueError(
                f"duration_s: must be a positive number of seconds, got {duration_s!r}"
            )
        if density not in ("constant", "standard"):
            raise ValueError(f"density: must be 'constant' or 'standard', got {density!r}")
        if not spec.takes_inputs and (wind is not None or density != "constant"):
            raise ValueError(f"model: the {spec.name} model takes neither wind nor density profile")
        self.params = params
        self.spec = spec
        self.model = spec.name
        self.eq11_sign = bool(eq11_sign)
        self.h, self.every = _steps(float(dt_s), float(max_step_s))
        self.dt = float(dt_s)
        self.n_out = int(round(duration_s / dt_s)) + 1
        self.nsteps = (self.n_out - 1) * self.every
        self.time_s = np.arange(self.n_out) * self.dt
        self.wind = wind if wind is not None else Wind.constant()
        self.density = density
        self.altitude0_ft = float(altitude0_ft)
        self.aero = aero
        wind_t0, wind_dt, _, _ = self.wind._kernel_tables()
        self.aux = planar_aux(
            wind_t0,
            wind_dt,
            standard_density_table() if density == "standard" else None,
            _aero_tables(aero),
        )
        self.P0 = pack_params(params, self.eq11_sign, self.altitude0_ft)

    @property
    def state_names(self):
        return self.spec.state_names

    def with_model(self, model: str | PlanarModel) -> Simulator:
        """The same setup (grid, winds, tables) for another planar model."""
        spec = _PLANAR_MODELS.get(model) if isinstance(model, str) else model
        if not isinstance(spec, PlanarModel) or spec.takes_inputs != self.spec.takes_inputs:
            raise ValueError(f"model: {model!r} does not fit a {self.model} model's setup")
        other = copy.copy(self)
        other.spec, other.model = spec, spec.name
        return other

    def pack(self, aero_matrix=None, batch: int = 1) -> np.ndarray:
        """Parameter rows for a batch, overriding (CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot).

        The steady-descent speed V_ss depends on C_A(0), so it is recomputed per row.
        """
        if aero_matrix is None:
            return np.tile(self.P0, (batch, 1))
        A = np.atleast_2d(np.asarray(aero_matrix, dtype=float))
        P = np.tile(self.P0, (A.shape[0], 1))
        P[:, P_CA0 : P_CNAD + 1] = A
        p = self.params
        with np.errstate(invalid="ignore", divide="ignore"):
            q_ss = steady_descent_pressure(
                p.weight_lbf, p.n_chutes, p.S_ref_ft2, axial_coefficient_at_zero(*A[:, :3].T)
            )
            P[:, P_VSS] = airspeed_from_pressure(q_ss, p.rho_slug_ft3)
        return P

    @renamed_arguments(theta0="theta0_rad", theta_dot0="theta_dot0_rad_s")
    def default_initial_state(self, theta0_rad=0.05, theta_dot0_rad_s=0.0):
        """Steady descent at V_ss drifting with the wind (full), or just the swing state."""
        if self.model == "rotational":
            return np.array([theta0_rad, theta_dot0_rad_s])
        wx0, _ = self.wind.at(0.0)
        state = np.zeros(len(self.state_names))
        state[2:6] = float(wx0), self.params.V_ss_fps, theta0_rad, theta_dot0_rad_s
        return state

    def wind_tables(self, batch: int, wind_x=None, wind_z=None) -> np.ndarray:
        """The input tables ``U`` (batch, 2, n_wind) of the integrator; (batch, 0, 0) if none.

        ``wind_x, wind_z`` (batch, n_wind) replace the setup's wind per trajectory.
        """
        if not self.spec.takes_inputs:
            return np.empty((batch, 0, 0))
        _, _, wx, wz = self.wind._kernel_tables()
        U = np.empty((batch, 2, wx.size))
        U[:, 0] = wx if wind_x is None else wind_x
        U[:, 1] = wz if wind_z is None else wind_z
        return U

    def run(self, P=None, S0=None, wind_x=None, wind_z=None) -> np.ndarray:
        """Integrate a batch; returns states of shape (B, n_out, n_states).

        Parameters
        ----------
        P : ndarray (B, n_params), optional
            Parameter rows (see :meth:`pack`); default the template.
        S0 : ndarray (B, n_states), optional
            Initial states; default :meth:`default_initial_state`.
        wind_x, wind_z : ndarray (B, Nw), optional
            Per-trajectory wind tables on the setup's wind time grid (Monte Carlo).
        """
        if S0 is None:
            S0 = self.default_initial_state()[None, :]
        S0 = np.ascontiguousarray(np.atleast_2d(S0), dtype=float)
        P = self.pack(batch=S0.shape[0]) if P is None else np.atleast_2d(P)
        if P.shape[0] != S0.shape[0]:
            if P.shape[0] == 1:
                P = np.repeat(P, S0.shape[0], axis=0)
            elif S0.shape[0] == 1:
                S0 = np.repeat(S0, P.shape[0], axis=0)
            else:
                raise ValueError("P and S0 batch sizes differ")
        if P.shape[1] != self.spec.n_params:
            raise ValueError(
                f"P: the {self.model} model takes rows of {self.spec.n_params} parameters, "
                f"got {P.shape[1]}"
            )
        P = np.ascontiguousarray(P, dtype=float)
        U = self.wind_tables(S0.shape[0], wind_x, wind_z)
        if self.spec.prepare is not None:
            S0 = self.spec.prepare(S0, P, U, self.aux)
        return integrate_batch(
            self.spec.rhs, S0, P, U, self.aux, self.h, self.nsteps, self.every,
            runner=self.spec.runner,
        )  # fmt: skip

    # ------------------------------------------------------------ the 3-D dumbbell
    def spatial_initial_state(self, S_full, v_air_fps=0.0, phi_rad=0.0, phi_dot_rad_s=0.0,
                              wind_y0_fps=0.0):  # fmt: skip
        """Spatial states (B, 10) from full-model states (B, 6) and the out-of-plane values.

        ``(x, z, u, w, theta, theta_dot)`` keep their meaning
        (:data:`~pendctl.model.spatial.SPATIAL_STATES`); ``y = 0``, ``v = wind_y0_fps +
        v_air_fps`` and ``phi, phi_dot`` as given (scalars or arrays of B).
        """
        S_full = np.atleast_2d(np.asarray(S_full, dtype=float))
        S = np.zeros((S_full.shape[0], len(SPATIAL_STATES)))
        S[:, [0, 2, 3, 5, 6, 8]] = S_full
        S[:, 4] = wind_y0_fps + np.asarray(v_air_fps, dtype=float)
        S[:, 7] = phi_rad
        S[:, 9] = phi_dot_rad_s
        return S

    def run_spatial(self, P, S0, wind_y=None) -> np.ndarray:
        """Integrate the dumbbell free in 3-D on this setup; states (B, n_out, 10).

        The full model's time grid, internal step, winds, density and aerodynamic tables
        drive :func:`pendctl.model.spatial.spatial_deriv` through the same integrator, so
        a start with ``phi = phi_dot = v = 0`` in an in-plane wind stays planar and gives
        :meth:`run`'s trajectory (docs/spatial.md).

        Parameters
        ----------
        P : ndarray (B, n_params)
            Full-model parameter rows (:meth:`pack`).
        S0 : ndarray (B, 10)
            Initial states of :data:`~pendctl.model.spatial.SPATIAL_STATES`
            (:meth:`spatial_initial_state`).
        wind_y : ndarray (n_wind,) or (B, n_wind), optional
            The wind along n2 on the setup's wind grid, ft/s; default none.
        """
        if self.model != "full":
            raise ValueError(f"model: the spatial model extends the full one, not {self.model}")
        S0 = np.ascontiguousarray(np.atleast_2d(S0), dtype=float)
        P = np.ascontiguousarray(np.atleast_2d(P), dtype=float)
        planar = self.wind_tables(S0.shape[0])
        U = np.zeros((S0.shape[0], 3, planar.shape[2]))
        U[:, 0], U[:, 2] = planar[:, 0], planar[:, 1]
        if wind_y is not None:
            U[:, 1] = wind_y
        empty = np.empty(0)
        aux = (*self.aux, empty, empty, empty, empty)  # no altitude profile of the wind
        return integrate_batch(
            spatial_deriv, S0, P, U, aux, self.h, self.nsteps, self.every, runner=run_spatial
        )

    def spatial_outputs(self, states: np.ndarray, wind_y=None) -> dict:
        """The channels of a 3-D record from spatial states (docs/flight-data.md).

        ``theta_rad, v_down_air_fps, v_lat_air_fps, phi_rad, v_out_air_fps``
        (:func:`pendctl.model.outputs.spatial_measured_outputs`); ``wind_y`` as in
        :meth:`run_spatial` (one table).
        """
        wx, wz = self.wind.at(self.time_s)
        wy = 0.0
        if wind_y is not None:
            wy = np.interp(self.time_s, self.wind.time_s, wind_y) if wind_y.size > 1 else wind_y[0]
        s = np.asarray(states, dtype=float)
        channels = spatial_measured_outputs(
            s[..., 3], s[..., 4], s[..., 5], s[..., 6], s[..., 7], wx, wy, wz
        )
        names = ("theta_rad", "v_down_air_fps", "v_lat_air_fps", "phi_rad", "v_out_air_fps")
        return dict(zip(names, channels, strict=True))

    def outputs(self, states: np.ndarray) -> dict:
        """Measured outputs (theta, V_n3,air, V_lat,air) and alpha from batch states."""
        p = self.params
        if self.model == "rotational":
            co = rotational_coefficients(p, self.eq11_sign)
            th, thd = states[..., 0], states[..., 1]
            return {
                "theta_rad": th,
                "theta_dot_rad_s": thd,
                "alpha_rad": th + co.tau_s * thd,
                "v_down_air_fps": np.full_like(th, co.V_ss_fps),
                "v_lat_air_fps": np.zeros_like(th),
            }
        wx, wz = self.wind.at(self.time_s)
        air = air_relative(states, p, wx, wz)
        return {
            "theta_rad": states[..., 4],
            "theta_dot_rad_s": states[..., 5],
            "alpha_rad": air["alpha_rad"],
            "v_down_air_fps": air["v_down_air_fps"],
            "v_lat_air_fps": air["v_lat_air_fps"],
        }


@dataclass
class SimulationResult:
    """One simulated trajectory (python-control ``*_response`` style).

    Attributes are plain numpy arrays sampled on ``time_s``. Unpacks as
    ``time_s, theta_rad = result``.
    """

    time_s: np.ndarray
    states: np.ndarray
    state_names: tuple
    model: str
    params: Parameters
    outputs: dict
    wind_plane_fps: np.ndarray
    wind_down_fps: np.ndarray
    altitude_ft: np.ndarray | None = None
    eq11_sign: bool = False
    noise_seed: int | None = None
    measured: dict = field(default_factory=dict)

    def __iter__(self):
        return iter((self.time_s, self.theta_rad))

    def __getattr__(self, name):
        # State and output channels by name: run.x_ft, run.alpha_rad, ...
        if name in ("states", "state_names", "outputs", "measured"):
            raise AttributeError(name)
        if name in self.state_names:
            return self.states[:, self.state_names.index(name)]
        if name in self.outputs:
            return self.outputs[name]
        raise AttributeError(f"SimulationResult has no attribute {name!r}")

    @property
    def amplitude_rad(self) -> float:
        """Limit-cycle amplitude: half peak-to-peak of theta over whole periods, second half."""
        return oscillation_amplitude(self.time_s, self.theta_rad, t_start_s=self.time_s[-1] / 2)

    @property
    def period_s(self) -> float:
        """Period from interpolated upward zero crossings over the second half of the run."""
        return oscillation_period(self.time_s, self.theta_rad, t_start_s=self.time_s[-1] / 2)

    def flight_columns(self) -> dict:
        """Columns of the flight-data CSV (docs/flight-data.md), noisy where a seed was given."""
        cols = {"time_s": self.time_s}
        for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
            cols[key] = self.measured.get(key, self.outputs[key])
        cols["wind_plane_fps"] = self.wind_plane_fps
        cols["wind_down_fps"] = self.wind_down_fps
        if self.altitude_ft is not None:
            cols["altitude_ft"] = self.altitude_ft
        return cols

    def to_pandas(self):
        """A pandas DataFrame of time, states and outputs (true values, no noise) and winds."""
        import pandas as pd

        data = {"time_s": self.time_s}
        data.update({k: self.states[:, i] for i, k in enumerate(self.state_names)})
        data.update({k: v for k, v in self.outputs.items() if k not in data})
        data["wind_plane_fps"] = self.wind_plane_fps
        data["wind_down_fps"] = self.wind_down_fps
        return pd.DataFrame(data)

    to_dataframe = to_pandas  # the first name of to_pandas

    def to_control(self):
        """The run as a :class:`control.TimeResponseData`, labelled as the model's iosys.

        States (n_states, N), outputs and inputs as :func:`pendctl.models.full_iosys` (inputs
        the winds ``wind_x_fps, wind_z_fps``, outputs ``theta_rad, v_down_air_fps,
        v_lat_air_fps``) or :func:`~pendctl.models.rotational_iosys` (input ``moment_rad_s2``,
        zero; output ``theta_rad``) names them; true values, without measurement noise.
        ``.to_pandas()`` of it is python-control's table.

        Examples
        --------
        >>> import pendctl
        >>> r = pendctl.simulate("cdt311", duration_s=10.0).to_control()
        >>> r.input_labels, r.states.shape
        (['wind_x_fps', 'wind_z_fps'], (6, 101))
        """
        winds = np.vstack([self.wind_plane_fps, self.wind_down_fps])
        return _time_response(self, self.states.T, self.outputs, winds, self.params.name)

    def plot(self, ax=None):
        """theta and alpha against time.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (a new figure if None).

        Returns
        -------
        control.ControlPlot
        """
        (ax,) = panel_axes(ax, figsize=(8, 3.5)).flat
        ax.plot(self.time_s, np.degrees(self.theta_rad), label="theta (swing angle)")
        ax.plot(self.time_s, np.degrees(self.outputs["alpha_rad"]), lw=0.8, label="alpha")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("angle [deg]")
        ax.set_title(f"{self.params.name}: {self.model} model")
        ax.legend(loc="upper right")
        ax.grid(True, alpha=0.3)
        return control_plot(ax)

    def __repr__(self):
        return (
            f"SimulationResult(model={self.model!r}, preset={self.params.name!r}, "
            f"n={self.time_s.size}, t=[0, {self.time_s[-1]:g}] s)"
        )


@dataclass
class BatchResult:
    """A batch of trajectories: ``states`` has shape (B, n_time, n_states).

    ``wind_plane_fps`` and ``wind_down_fps`` are the winds on ``time_s`` (the same for every
    trajectory; zeros for the rotational model).
    """

    time_s: np.ndarray
    states: np.ndarray
    state_names: tuple
    model: str
    wind_plane_fps: np.ndarray | None = None
    wind_down_fps: np.ndarray | None = None
    name: str = "batch"

    def __len__(self):
        return self.states.shape[0]

    def channel(self, name) -> np.ndarray:
        return self.states[:, :, self.state_names.index(name)]

    @property
    def theta_rad(self):
        return self.channel("theta_rad")

    def to_control(self):
        """The batch as a multi-trace :class:`control.TimeResponseData` (one trace a run).

        Labels as :meth:`SimulationResult.to_control`; states (n_states, B, N), outputs
        (n_outputs, B, N), inputs (n_inputs, B, N); ``trace_labels`` ``run 0``, ``run 1``, ...
        """
        B, N = self.states.shape[:2]
        zeros = np.zeros(N)
        wx = zeros if self.wind_plane_fps is None else self.wind_plane_fps
        wz = zeros if self.wind_down_fps is None else self.wind_down_fps
        winds = np.broadcast_to(np.vstack([wx, wz])[:, None, :], (2, B, N))
        states = np.moveaxis(self.states, 2, 0)
        if self.model == "rotational":
            outputs = {"theta_rad": states[self.state_names.index("theta_rad")]}
        else:
            u, w, th = (states[self.state_names.index(k)] for k in ("u_fps", "w_fps", "theta_rad"))
            outputs = dict(
                zip(FULL_OUTPUTS, measured_outputs(u, w, th, winds[0], winds[1]), strict=True)
            )
        return _time_response(
            self, states, outputs, winds, self.name, [f"run {i}" for i in range(B)]
        )

    def to_pandas(self):
        """python-control's long table of :meth:`to_control`: a ``trace`` column, then signals."""
        return self.to_control().to_pandas()


def _time_response(result, states, outputs, winds, name, trace_labels=None):
    """TimeResponseData of a run or a batch, labelled as the model's python-control adapter."""
    import control as ct

    rotational = result.model == "rotational"
    input_labels = ROT_INPUTS if rotational else FULL_INPUTS
    output_labels = ROT_OUTPUTS if rotational else FULL_OUTPUTS
    inputs = np.zeros((1,) + winds.shape[1:]) if rotational else winds
    return ct.TimeResponseData(
        result.time_s,
        np.stack([np.asarray(outputs[k]) for k in output_labels]),
        states,
        inputs,
        output_labels=list(output_labels),
        state_labels=list(result.state_names),
        input_labels=list(input_labels),
        title=f"{name}: {result.model} model",
        multi_trace=trace_labels is not None,
        trace_labels=trace_labels,
        # python-control's names for a response from an initial state under given inputs
        trace_types=None if trace_labels is None else ["forced"] * len(trace_labels),
        sysname=f"pendulum_{result.model}",
        issiso=False,
    )


@renamed_arguments(
    duration="duration_s", theta0="theta0_rad", theta_dot0="theta_dot0_rad_s", dt="dt_s"
)
@parameter_set_argument()
def simulate(
    params: Parameters,
    model: str = "full",
    duration_s: float = 900.0,
    theta0_rad: float = 0.05,
    theta_dot0_rad_s: float = 0.0,
    dt_s: float = 0.1,
    wind: Wind | None = None,
    eq11_sign: bool = False,
    density: str = "constant",
    altitude0_ft: float = 0.0,
    aero: TabulatedAero | None = None,
    initial_state=None,
    noise_seed: int | None = None,
    noise_std: dict | None = None,
    max_step_s: float = 0.05,
) -> SimulationResult:
    """Simulate one trajectory of the full or the rotational model.

    Parameters
    ----------
    params : Parameters, str or path
        Parameter set (e.g. ``pendctl.preset("cdt311")``), a preset name or a TOML file.
    model : {"full", "rotational"}
    duration_s : float
        Length, s.
    theta0_rad, theta_dot0_rad_s : float
        Initial swing angle (rad) and rate (rad/s). The full model starts from steady
        descent at V_ss drifting with the wind unless ``initial_state`` is given.
    dt_s : float
        Output sample interval, s.
    wind : Wind, optional
        In-plane and vertical wind (full model).
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term (makes Table 2 stable).
    density : {"constant", "standard"}, altitude0_ft : float
        Density model; the standard atmosphere follows the altitude altitude0_ft - z.
    aero : TabulatedAero, optional
        Database aerodynamic tables instead of the cubic of Eqs. 5-6.
    initial_state : array_like, optional
        Full state vector (overrides theta0_rad, theta_dot0_rad_s).
    noise_seed : int, optional
        Add Gaussian measurement noise (``noise_std``, default :data:`NOISE_STD`) to the
        measured channels; the true outputs stay in ``result.outputs``.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        When the state becomes non-finite or |theta| reaches pi/2
        (:data:`THETA_LIMIT_RAD`): the error names the time and the state.
    ValueError
        For invalid arguments, e.g. ``theta0_rad`` beyond pi (degrees by mistake).
    """
    params = as_parameters(params)
    sim = Simulator(
        params, model, duration_s, dt_s, wind, density, altitude0_ft, aero, eq11_sign, max_step_s
    )
    require_finite("theta0_rad", theta0_rad)
    require_finite("theta_dot0_rad_s", theta_dot0_rad_s)
    _check_initial_angle(float(theta0_rad))
    if initial_state is None:
        S0 = sim.default_initial_state(theta0_rad, theta_dot0_rad_s)
    else:
        S0 = np.asarray(initial_state, dtype=float)
        if S0.shape != (len(sim.state_names),) or not np.all(np.isfinite(S0)):
            raise ValueError(
                f"initial_state: expected {len(sim.state_names)} finite values "
                f"({', '.join(sim.state_names)})"
            )
    states = sim.run(S0=S0[None, :])[0]
    _check_domain(sim, states)
    outputs = sim.outputs(states)
    if model == "full":
        wx, wz = sim.wind.at(sim.time_s)
    else:
        wx = wz = np.zeros_like(sim.time_s)
    altitude = altitude0_ft - states[:, 1] if model == "full" else None
    measured = {}
    if noise_seed is not None:
        rng = np.random.default_rng(noise_seed)
        std = dict(NOISE_STD, **(noise_std or {}))
        for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
            measured[key] = outputs[key] + std[key] * rng.standard_normal(sim.n_out)
    return SimulationResult(
        time_s=sim.time_s,
        states=states,
        state_names=sim.state_names,
        model=model,
        params=params,
        outputs=outputs,
        wind_plane_fps=np.asarray(wx, dtype=float),
        wind_down_fps=np.asarray(wz, dtype=float),
        altitude_ft=altitude,
        eq11_sign=eq11_sign,
        noise_seed=noise_seed,
        measured=measured,
    )


def _check_initial_angle(theta0_rad: float) -> None:
    if abs(theta0_rad) > math.pi:
        raise ValueError(
            f"theta0_rad: {theta0_rad:g} rad is more than half a turn; degrees by mistake? "
            f"({theta0_rad:g} deg = {math.radians(theta0_rad):.6g} rad)"
        )
    if abs(theta0_rad) >= THETA_LIMIT_RAD:
        raise ValueError(
            f"theta0_rad: {theta0_rad:g} rad is outside the model's domain "
            f"|theta| < pi/2 = {THETA_LIMIT_RAD:.6g} rad"
        )


def _check_domain(sim: Simulator, states: np.ndarray) -> None:
    """Raise SimulationError at the first sample where the run left the model's domain."""
    theta = states[:, sim.state_names.index("theta_rad")]
    finite = np.all(np.isfinite(states), axis=1)
    inside = finite & (np.abs(np.where(finite, theta, 0.0)) < THETA_LIMIT_RAD)
    if inside.all():
        return
    i = int(np.argmin(inside))
    t = sim.time_s[i]
    if not finite[i]:
        bad = [n for n, v in zip(sim.state_names, states[i], strict=True) if not math.isfinite(v)]
        if i == 0:
            raise SimulationError(
                f"the {sim.model} model's initial state is not finite ({', '.join(bad)}); "
                f"check the parameters (steady descent V_ss = {sim.params.V_ss_fps:.6g} ft/s)"
            )
        raise SimulationError(
            f"the {sim.model} model diverged: {', '.join(bad)} non-finite at t = {t:g} s "
            f"(last finite theta {float(theta[max(i - 1, 0)]):.4g} rad at t = "
            f"{sim.time_s[max(i - 1, 0)]:g} s); check the parameters and max_step_s"
        )
    raise SimulationError(
        f"the {sim.model} model left its domain at t = {t:g} s: theta = {float(theta[i]):.4g} rad, "
        f"beyond |theta| < pi/2 (the cluster tumbles); check the parameters"
    )


@renamed_arguments(duration="duration_s", dt="dt_s")
@parameter_set_argument()
def simulate_batch(
    params: Parameters,
    initial_states,
    model: str = "full",
    duration_s: float = 900.0,
    dt_s: float = 0.1,
    aero_matrix=None,
    **setup,
) -> BatchResult:
    """Integrate many initial conditions and/or aerodynamic parameter sets at once.

    Parameters
    ----------
    params : Parameters
        Template parameter set.
    initial_states : array_like (B, n_states)
    model : {"full", "rotational"}
    duration_s, dt_s : float
        Length of the runs and output sample interval, s.
    aero_matrix : array_like (B, 5), optional
        Per-trajectory (CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot).
    **setup
        Passed to :class:`Simulator` (wind, density, altitude0_ft, aero, eq11_sign, max_step_s).

    Examples
    --------
    >>> import numpy as np, pendctl
    >>> p = pendctl.preset("cdt311")
    >>> S0 = np.column_stack([np.linspace(0.05, 0.5, 4), np.zeros(4)])
    >>> simulate_batch(p, S0, model="rotational", duration_s=60.0).states.shape
    (4, 601, 2)
    """
    check_keywords("simulate_batch", setup, _SETUP_KEYWORDS)
    sim = Simulator(params, model, duration_s, dt_s, **setup)
    S0 = np.atleast_2d(np.asarray(initial_states, dtype=float))
    P = sim.pack(aero_matrix, batch=S0.shape[0])
    if model == "full":
        wx, wz = (np.asarray(w, dtype=float) for w in sim.wind.at(sim.time_s))
    else:
        wx = wz = np.zeros_like(sim.time_s)
    states = sim.run(P, S0)
    return BatchResult(sim.time_s, states, sim.state_names, model, wx, wz, sim.params.name)
