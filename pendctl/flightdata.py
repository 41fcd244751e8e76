"""Flight data: the strict CSV reader and writer, units, and wind resolution.

A flight is one CSV file (``flight-data.md``): a header row, then one row per sample,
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
overrides.

Plane azimuth convention
------------------------
``plane_azimuth_deg`` (psi) is the compass direction of n1, the horizontal axis of the
oscillation plane along which positive theta swings the capsule: degrees from north,
clockwise (towards east). With n1 = (cos psi, sin psi) and n2 = n3 x n1 = (-sin psi,
cos psi) in (north, east) components,

    wind_plane = N cos psi + E sin psi,    wind_perp = -N sin psi + E cos psi.

psi and psi + 180 deg describe the same plane with opposite sign of n1, so the
azimuth must follow the direction of positive theta, not just the plane's line.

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

import csv
import io
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .core.atomicio import atomic_open, atomic_write_text
from .core.oscillation import PeriodEstimate, oscillation_periods
from .core.validation import format_value, is_finite_number
from .params import PARAM_NAMES, ParameterError, Parameters, preset

__all__ = [
    "M_PER_FT",
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "UNIFORM_RTOL",
    "FlightDataError",
    "FlightData",
    "PeriodEstimate",
    "oscillation_periods",
    "resolve_wind_to_plane",
    "plane_wind_to_north_east",
    "read_sidecar",
    "read_flight",
    "write_flight",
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

#: Columns a parachute flight must hold (plus one wind form, see ``flight-data.md``).
REQUIRED_COLUMNS = (TIME, THETA, V_DOWN, V_LAT)
#: Columns read into named fields when present.
OPTIONAL_COLUMNS = (WIND_PLANE, WIND_DOWN, ALTITUDE)
#: Columns of :class:`FlightData` in file order; everything else is an extra.
_CHANNELS = (TIME, THETA, V_DOWN, V_LAT, WIND_PLANE, WIND_DOWN, ALTITUDE)
#: Allowed relative deviation of a time step from the median step.
UNIFORM_RTOL = 1e-4

_IMPERIAL_TO_SI = {"fps": "mps", "ft": "m"}
_SI_TO_IMPERIAL = {si: imperial for imperial, si in _IMPERIAL_TO_SI.items()}
_SIDECAR_KEYS = ("name", "n_chutes", "plane_azimuth_deg", "rho_slug_ft3", "params")
_KINDS = ("parachute", "pendulum")

_NUMBER = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*\Z")
_NON_FINITE = re.compile(r"\s*[+-]?(?:nan|inf|infinity)\s*\Z", re.IGNORECASE)
_NUMBER_CHARS = frozenset("0123456789.+-eE \t")


class FlightDataError(ValueError):
    """Bad flight data; a one-line message naming the file, the column and the row.

    Rows of a file are named by their physical line number in the CSV file (``line
    N``), counting the header as line 1, so without blank lines data row k sits on
    line k + 1. Errors in the header say ``line 1 (header)``; errors that concern a
    whole column (too few oscillation periods, say) give the range of lines. Data
    held in memory (a :class:`FlightData` being built or written) is named by the
    1-based sample number instead (``row k``).
    """


def _unit_system(column: str) -> str | None:
    """'imperial', 'si' or None (dimensionless or unknown suffix) from a column name."""
    suffix = column.rsplit("_", 1)[-1] if "_" in column else ""
    if suffix in _IMPERIAL_TO_SI:
        return "imperial"
    if suffix in _SI_TO_IMPERIAL:
        return "si"
    return None


def _to_si_name(column: str) -> str:
    stem, _, suffix = column.rpartition("_")
    return f"{stem}_{_IMPERIAL_TO_SI[suffix]}" if stem and suffix in _IMPERIAL_TO_SI else column


def _to_imperial_name(column: str) -> str:
    stem, _, suffix = column.rpartition("_")
    return f"{stem}_{_SI_TO_IMPERIAL[suffix]}" if stem and suffix in _SI_TO_IMPERIAL else column


# --------------------------------------------------------------------------- winds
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
    psi = math.radians(_check_azimuth(azimuth_deg, "azimuth_deg"))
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
    psi = math.radians(_check_azimuth(azimuth_deg, "azimuth_deg"))
    wind_plane = np.asarray(wind_plane, dtype=float)
    wind_perp = np.asarray(wind_perp, dtype=float)
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    return wind_plane * cos_psi - wind_perp * sin_psi, wind_plane * sin_psi + wind_perp * cos_psi


def _check_azimuth(value, what: str) -> float:
    if not is_finite_number(value):
        raise FlightDataError(
            f"{what}: expected a finite number of degrees, got {format_value(value)}"
        )
    return float(value)


# ---------------------------------------------------------------------- FlightData
@dataclass(eq=False, repr=False)
class FlightData:
    """One flight record in internal units (ft, s, rad), with its sidecar metadata.

    Attributes
    ----------
    time_s, theta_rad : ndarray
        Sample times (strictly increasing) and swing angle.
    v_down_air_fps, v_lat_air_fps : ndarray or None
        V_n3,air (down positive) and V_lat,air (horizontal magnitude) of the CM relative
        to the air. None only for a laboratory-pendulum record (``kind == "pendulum"``).
    wind_plane_fps : ndarray or None
        Horizontal wind along n1 of the oscillation plane (the model's W_x).
    wind_down_fps : ndarray or None
        Vertical wind, down positive; None means unknown (the baseline model takes 0).
    altitude_ft : ndarray or None
        Altitude above the density reference; None means constant density.
    extras : dict of str to ndarray
        Further numeric columns, kept and written back, ignored by the models.
    name : str or None
        Label (sidecar ``name`` or the file stem); None for an unnamed record, which
        takes the file stem when written and read back.
    source : pathlib.Path or None
        File the record was read from.
    n_chutes, plane_azimuth_deg, rho_slug_ft3 : int, float, float or None
        Sidecar metadata; ``plane_azimuth_deg`` is the azimuth of n1 (module notes).
    params : dict of str to float
        Sidecar ``[params]`` overrides of Table 1/Table 2 (keys of ``PARAM_NAMES``).
    """

    time_s: np.ndarray
    theta_rad: np.ndarray
    v_down_air_fps: np.ndarray | None = None
    v_lat_air_fps: np.ndarray | None = None
    wind_plane_fps: np.ndarray | None = None
    wind_down_fps: np.ndarray | None = None
    altitude_ft: np.ndarray | None = None
    extras: dict = field(default_factory=dict)
    name: str | None = None
    source: Path | None = None
    n_chutes: int | None = None
    plane_azimuth_deg: float | None = None
    rho_slug_ft3: float | None = None
    params: dict = field(default_factory=dict)

    def __post_init__(self):
        label = self._label
        n = None
        for column in _CHANNELS:
            value = getattr(self, column)
            if value is None:
                if column in (TIME, THETA):
                    raise FlightDataError(f"{label}: column '{column}': required, got None")
                continue
            array = _float_array(value, label, column)
            n = array.size if n is None else n
            if array.size != n:
                raise FlightDataError(
                    f"{label}: column '{column}': {array.size} samples, time_s has {n}"
                )
            setattr(self, column, array)
        extras = {}
        for column, value in dict(self.extras).items():
            if not isinstance(column, str) or not column or column in _CHANNELS:
                raise FlightDataError(f"{label}: extra column {column!r}: invalid or reserved name")
            if any(c in column for c in ',"\r\n'):
                raise FlightDataError(
                    f"{label}: extra column {column!r}: name holds a CSV delimiter"
                )
            array = _float_array(value, label, column)
            if array.size != n:
                raise FlightDataError(
                    f"{label}: column '{column}': {array.size} samples, time_s has {n}"
                )
            extras[column] = array
        self.extras = extras
        if n < 2:
            raise FlightDataError(f"{label}: column 'time_s': {n} sample(s), at least 2 needed")
        steps = np.diff(self.time_s)
        if not np.all(steps > 0.0):
            k = int(np.flatnonzero(~(steps > 0.0))[0]) + 1
            raise FlightDataError(
                f"{label}: row {k + 1}, column 'time_s': time not increasing "
                f"({self.time_s[k]!r} after {self.time_s[k - 1]!r})"
            )
        if self.source is not None:
            self.source = Path(self.source)
        meta = _validate_metadata(
            {
                "name": self.name,
                "n_chutes": self.n_chutes,
                "plane_azimuth_deg": self.plane_azimuth_deg,
                "rho_slug_ft3": self.rho_slug_ft3,
                "params": self.params,
            },
            label,
        )
        self.n_chutes = meta["n_chutes"]
        self.plane_azimuth_deg = meta["plane_azimuth_deg"]
        self.rho_slug_ft3 = meta["rho_slug_ft3"]
        self.params = meta["params"]

    # ------------------------------------------------------------------ basics
    @property
    def _label(self) -> str:
        if self.source is not None:
            return str(self.source)
        return "unnamed flight" if self.name is None else f"flight '{self.name}'"

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.time_s.size)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def dt_s(self) -> float:
        """Sample interval, s: the mean step (exact for uniformly spaced records)."""
        return self.duration_s / (self.n_samples - 1)

    @property
    def kind(self) -> str:
        """``"parachute"`` when the velocity and wind channels are present, else ``"pendulum"``."""
        channels = (self.v_down_air_fps, self.v_lat_air_fps, self.wind_plane_fps)
        return "parachute" if all(c is not None for c in channels) else "pendulum"

    @property
    def columns(self) -> dict:
        """All columns present, in file order (named fields first, then the extras)."""
        present = {c: getattr(self, c) for c in _CHANNELS if getattr(self, c) is not None}
        present.update(self.extras)
        return present

    @property
    def metadata(self) -> dict:
        """Sidecar content: whichever of the sidecar keys are set."""
        meta = {} if self.name is None else {"name": self.name}
        for key in ("n_chutes", "plane_azimuth_deg", "rho_slug_ft3"):
            if getattr(self, key) is not None:
                meta[key] = getattr(self, key)
        if self.params:
            meta["params"] = dict(self.params)
        return meta

    def __repr__(self) -> str:
        meta = ", ".join(
            f"{key}={getattr(self, key)!r}"
            for key in ("n_chutes", "plane_azimuth_deg", "rho_slug_ft3")
            if getattr(self, key) is not None
        )
        return (
            f"FlightData(name={self.name!r}, kind={self.kind!r}, n_samples={self.n_samples}, "
            f"dt_s={self.dt_s:.6g}, t_s=[{self.time_s[0]:.6g}, {self.time_s[-1]:.6g}], "
            f"columns={list(self.columns)}"
            + (f", {meta}" if meta else "")
            + (f", params={self.params!r}" if self.params else "")
            + (f", source='{self.source}'" if self.source is not None else "")
            + ")"
        )

    def _with_columns(self, columns: dict) -> FlightData:
        named = {c: columns.get(c) for c in _CHANNELS}
        extras = {c: v for c, v in columns.items() if c not in _CHANNELS}
        return FlightData(
            **named,
            extras=extras,
            name=self.name,
            source=self.source,
            n_chutes=self.n_chutes,
            plane_azimuth_deg=self.plane_azimuth_deg,
            rho_slug_ft3=self.rho_slug_ft3,
            params=dict(self.params),
        )

    # --------------------------------------------------------------- selection
    def window(self, t_start_s=None, t_end_s=None, *, min_periods: float = 3.0) -> FlightData:
        """The samples with ``t_start_s <= time_s <= t_end_s`` (the pendulum portion).

        Parameters
        ----------
        t_start_s, t_end_s : float or None
            Window bounds, s (inclusive); None means the first/last sample. Times keep
            their absolute values.
        min_periods : float
            Least number of oscillation periods of theta the window must hold
            (:func:`oscillation_periods`); 0 disables the check.

        Returns
        -------
        FlightData
            A copy; metadata carried over.

        Raises
        ------
        FlightDataError
            If the bounds are not numbers or out of order, or the window holds fewer
            than two samples or fewer than ``min_periods`` periods.
        """
        label = self._label
        start = self.time_s[0] if t_start_s is None else t_start_s
        end = self.time_s[-1] if t_end_s is None else t_end_s
        for what, value in (("t_start_s", start), ("t_end_s", end)):
            if not is_finite_number(value):
                raise FlightDataError(
                    f"{label}: window {what}: expected a number, got {format_value(value)}"
                )
        if not start < end:
            raise FlightDataError(
                f"{label}: window [{start:g}, {end:g}] s: t_start_s must be < t_end_s"
            )
        keep = (self.time_s >= start) & (self.time_s <= end)
        count = int(keep.sum())
        if count < 2:
            raise FlightDataError(
                f"{label}: column 'time_s': window [{start:g}, {end:g}] s holds "
                f"{'no samples' if count == 0 else 'one sample'} "
                f"(data span [{self.time_s[0]:g}, {self.time_s[-1]:g}] s)"
            )
        sub = self._with_columns({c: v[keep].copy() for c, v in self.columns.items()})
        if min_periods > 0:
            found = oscillation_periods(sub.time_s, sub.theta_rad)
            if found.n_periods < min_periods:
                raise FlightDataError(
                    f"{label}: column 'theta_rad': window [{start:g}, {end:g}] s holds only "
                    f"{found.n_periods:.2f} oscillation periods ({found.n_crossings} zero "
                    f"crossings); at least {min_periods:g} needed"
                )
        return sub

    def resample(self, dt_s: float) -> FlightData:
        """Linear interpolation of every column onto ``t0 + k dt_s`` within the record.

        Linear interpolation does not low-pass filter: when downsampling by a large
        factor, filter first if the record holds content above the new Nyquist rate.

        Examples
        --------
        >>> import numpy as np
        >>> t = np.array([0.0, 0.4, 1.1, 2.0])
        >>> f = FlightData(time_s=t, theta_rad=2.0 * t).resample(0.5)
        >>> f.time_s.tolist(), f.theta_rad.tolist()
        ([0.0, 0.5, 1.0, 1.5, 2.0], [0.0, 1.0, 2.0, 3.0, 4.0])
        """
        if not is_finite_number(dt_s) or dt_s <= 0.0:
            raise FlightDataError(
                f"{self._label}: resample dt_s: expected > 0, got {format_value(dt_s)}"
            )
        # a hair of slack so that a span of exactly k steps keeps its last sample
        count = int(math.floor(self.duration_s / dt_s * (1.0 + 1e-12))) + 1
        if count < 2:
            raise FlightDataError(
                f"{self._label}: resample dt_s: {dt_s:g} s exceeds the record span "
                f"{self.duration_s:g} s"
            )
        grid = self.time_s[0] + dt_s * np.arange(count)
        grid[-1] = min(grid[-1], self.time_s[-1])
        columns = {c: np.interp(grid, self.time_s, v) for c, v in self.columns.items()}
        columns[TIME] = grid
        return self._with_columns(columns)

    # ------------------------------------------------------------------ export
    def to_dataframe(self):
        """A :class:`pandas.DataFrame` of all columns (internal units, file order)."""
        import pandas as pd

        return pd.DataFrame({c: np.array(v) for c, v in self.columns.items()})

    def parameters(self, base: Parameters | None = None) -> Parameters:
        """``base`` (default preset ``cdt311``) with this flight's sidecar overrides applied.

        ``n_chutes`` and ``rho_slug_ft3`` at the sidecar's top level and the ``[params]``
        table are all applied; the result is validated as any parameter set.
        """
        base = preset("cdt311") if base is None else base
        changes = dict(self.params)
        for key in ("n_chutes", "rho_slug_ft3"):
            if getattr(self, key) is not None:
                changes[key] = getattr(self, key)
        try:
            return base.replace(**changes)
        except ParameterError as exc:
            raise ParameterError(f"{self._label}: {exc}") from None

    def plot(self, axes=None):
        """Time histories: theta (deg), air-relative velocities and winds (ft/s).

        Parameters
        ----------
        axes : sequence of matplotlib Axes, optional
            One axis per panel (3 for a parachute flight, 1 for a pendulum record).

        Returns
        -------
        ndarray of matplotlib Axes
        """
        import matplotlib.pyplot as plt

        panels = 3 if self.kind == "parachute" else 1
        if axes is None:
            _, axes = plt.subplots(panels, 1, sharex=True, figsize=(8, 2.2 * panels + 0.6))
        axes = np.atleast_1d(axes)
        axes[0].plot(self.time_s, np.degrees(self.theta_rad), label="theta")
        axes[0].set_ylabel("swing angle (deg)")
        if panels == 3:
            axes[1].plot(self.time_s, self.v_down_air_fps, label="V_n3,air (down)")
            axes[1].plot(self.time_s, self.v_lat_air_fps, label="V_lat,air")
            axes[1].set_ylabel("air-relative velocity (ft/s)")
            axes[2].plot(self.time_s, self.wind_plane_fps, label="wind along n1")
            if self.wind_down_fps is not None:
                axes[2].plot(self.time_s, self.wind_down_fps, label="wind down")
            axes[2].set_ylabel("wind (ft/s)")
        for ax in axes:
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper right")
        axes[-1].set_xlabel("time (s)")
        axes[0].set_title(self.name or "")
        return axes


def _float_array(value, label: str, column: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FlightDataError(f"{label}: column '{column}': not numeric ({exc})") from None
    if array.ndim != 1:
        raise FlightDataError(f"{label}: column '{column}': expected 1-D, got shape {array.shape}")
    return array


# ------------------------------------------------------------------------ sidecar
def _validate_metadata(meta: dict, label: str) -> dict:
    """Check sidecar-style metadata; returns it normalised (floats, int n_chutes)."""
    out = dict(meta)
    name = meta.get("name")
    if name is not None and (not isinstance(name, str) or not name):
        raise FlightDataError(f"{label}: key 'name': expected a non-empty string, got {name!r}")
    n_chutes = meta.get("n_chutes")
    if n_chutes is not None:
        if isinstance(n_chutes, bool) or not isinstance(n_chutes, (int, np.integer)):
            raise FlightDataError(
                f"{label}: key 'n_chutes': expected an integer, got {format_value(n_chutes)}"
            )
        if n_chutes < 1:
            raise FlightDataError(
                f"{label}: key 'n_chutes': must be >= 1, got {format_value(n_chutes)}"
            )
        out["n_chutes"] = int(n_chutes)
    azimuth = meta.get("plane_azimuth_deg")
    if azimuth is not None:
        out["plane_azimuth_deg"] = _check_azimuth(azimuth, f"{label}: key 'plane_azimuth_deg'")
    rho = meta.get("rho_slug_ft3")
    if rho is not None:
        if not is_finite_number(rho) or rho <= 0.0:
            raise FlightDataError(
                f"{label}: key 'rho_slug_ft3': expected > 0, got {format_value(rho)}"
            )
        out["rho_slug_ft3"] = float(rho)
    params = meta.get("params") or {}
    if not isinstance(params, dict):
        raise FlightDataError(f"{label}: key 'params': expected a table, got {params!r}")
    clean = {}
    for key, value in params.items():
        if key not in PARAM_NAMES:
            raise FlightDataError(
                f"{label}: [params] key '{key}': unknown parameter; known: {', '.join(PARAM_NAMES)}"
            )
        if not is_finite_number(value):
            raise FlightDataError(
                f"{label}: [params] key '{key}': expected a number, got {format_value(value)}"
            )
        clean[key] = int(value) if key == "n_chutes" else float(value)
        top = out.get(key)
        if key in ("n_chutes", "rho_slug_ft3") and top is not None and top != clean[key]:
            raise FlightDataError(
                f"{label}: [params] key '{key}': {clean[key]!r} contradicts top-level {top!r}"
            )
    out["params"] = clean
    return out


def read_sidecar(path) -> dict:
    """Read and check a sidecar TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The ``NAME.toml`` file.

    Returns
    -------
    dict
        Keys ``name`` (None when absent), ``n_chutes``, ``plane_azimuth_deg``,
        ``rho_slug_ft3`` (None when absent) and ``params`` (dict).

    Raises
    ------
    FlightDataError
        Unreadable or invalid TOML, an unknown key, or a value of the wrong type;
        the message names the sidecar file and the key.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise FlightDataError(f"{path}: cannot read sidecar ({exc.strerror or exc})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        message = " ".join(str(exc).split())
        raise FlightDataError(f"{path}: invalid sidecar TOML ({message})") from None
    for key in data:
        if key not in _SIDECAR_KEYS:
            raise FlightDataError(
                f"{path}: key '{key}': unknown sidecar key; known: {', '.join(_SIDECAR_KEYS)}"
            )
    return _validate_metadata({key: data.get(key) for key in _SIDECAR_KEYS}, str(path))


# ------------------------------------------------------------------------- reader
def _parse_column(cells: list, column: str, lines: list, label: str) -> np.ndarray:
    """Cells of one column as floats; the first bad cell is reported by line."""
    # Fast path for clean columns; the strict character set keeps out what numpy would
    # accept but the format does not (digit separators, 'nan', decimal commas, ...).
    if not set("".join(cells)) - _NUMBER_CHARS:
        try:
            values = np.array(cells, dtype=float)
        except ValueError:
            values = None
        if values is not None and np.all(np.isfinite(values)):
            return values
    for cell, line in zip(cells, lines, strict=True):
        where = f"{label}: line {line}, column '{column}'"
        if _NUMBER.match(cell):
            if not math.isfinite(float(cell)):
                raise FlightDataError(f"{where}: value {cell.strip()!r} overflows to infinity")
        elif not cell.strip():
            raise FlightDataError(f"{where}: empty cell")
        elif _NON_FINITE.match(cell):
            raise FlightDataError(f"{where}: non-finite value {cell.strip()!r} (NaN/inf)")
        else:
            raise FlightDataError(f"{where}: non-numeric value {cell.strip()!r}")
    return np.array(cells, dtype=float)


def _read_table(path: Path, label: str):
    """Header, per-column cell lists and line numbers of a CSV file (structure checks)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise FlightDataError(f"{label}: cannot read file ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FlightDataError(f"{label}: not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise FlightDataError(f"{label}: line 1 (header): empty file, expected a header row")
    reader = csv.reader(io.StringIO(text, newline=""))
    header, header_line, rows, lines = None, 0, [], []
    try:
        for row in reader:
            if not row or (len(row) == 1 and not row[0].strip()):
                continue  # blank line
            if header is None:
                header, header_line = [name.strip() for name in row], reader.line_num
            else:
                rows.append(row)
                lines.append(reader.line_num)
    except csv.Error as exc:
        raise FlightDataError(f"{label}: line {reader.line_num}: malformed CSV ({exc})") from None
    where = f"{label}: line {header_line} (header)"
    if len(header) == 1 and any(sep in header[0] for sep in ";\t"):
        raise FlightDataError(
            f"{where}, column '{header[0][:40]}': one column only; "
            "columns must be separated by commas"
        )
    seen = {}
    for position, name in enumerate(header, start=1):
        if not name:
            raise FlightDataError(f"{where}: column {position} has an empty name")
        if name in seen:
            raise FlightDataError(
                f"{where}, column '{name}': duplicate column "
                f"(positions {seen[name]} and {position})"
            )
        seen[name] = position
    if not rows:
        raise FlightDataError(f"{where}: header only, no data rows")
    width = len(header)
    for row, line in zip(rows, lines, strict=True):
        if len(row) < width:
            raise FlightDataError(
                f"{label}: line {line}, column '{header[len(row)]}': missing cell "
                f"(row has {len(row)} cells, header {width})"
            )
        if len(row) > width:
            raise FlightDataError(
                f"{label}: line {line}: {len(row)} cells but the header names {width} columns "
                f"(last '{header[-1]}')"
            )
    columns = {name: [row[j] for row in rows] for j, name in enumerate(header)}
    return header, header_line, columns, lines


def read_flight(
    path,
    *,
    plane_azimuth_deg: float | None = None,
    resample_dt_s: float | None = None,
    min_periods: float = 3.0,
    kind: str = "parachute",
) -> FlightData:
    """Read a flight CSV strictly (``flight-data.md``).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file. A sidecar ``NAME.toml`` next to it is read when present.
    plane_azimuth_deg : float, optional
        Azimuth of n1 (degrees from north, clockwise) to resolve ``wind_north_fps`` /
        ``wind_east_fps`` into the plane; overrides the sidecar's ``plane_azimuth_deg``.
    resample_dt_s : float, optional
        Resample linearly onto this uniform step (:meth:`FlightData.resample`). Without
        it a non-uniform file is rejected.
    min_periods : float
        Least number of oscillation periods of theta (:func:`oscillation_periods`);
        0 disables the check.
    kind : {"parachute", "pendulum"}
        ``"parachute"`` requires the velocity and wind channels; ``"pendulum"`` (the
        laboratory-pendulum records) only ``time_s`` and ``theta_rad``, reading the
        other channels when present.

    Returns
    -------
    FlightData
        In ft, s, rad. ``wind_north_fps`` / ``wind_east_fps``, when present, stay in
        :attr:`FlightData.extras` after resolution.

    Raises
    ------
    FlightDataError
        One-line message naming the file, column and line (header = line 1) for: an
        empty file or a header without rows, an empty or duplicate column name, a
        row with the wrong number of cells, a missing required column, mixed unit
        suffixes, a non-numeric, empty or NaN/inf cell, time not strictly increasing,
        non-uniform spacing (unless resampling), N/E winds without an azimuth, fewer
        than ``min_periods`` periods, and any sidecar problem (named by its file).

    Notes
    -----
    A step counts as uniform when it is within ``UNIFORM_RTOL`` (relative) of the
    median step; that allows times printed with a few significant digits.
    """
    path = Path(path)
    label = str(path)
    if kind not in _KINDS:
        raise FlightDataError(f"kind: expected one of {', '.join(_KINDS)}, got {kind!r}")
    if not is_finite_number(min_periods) or min_periods < 0:
        raise FlightDataError(
            f"min_periods: expected a number >= 0, got {format_value(min_periods)}"
        )
    header, header_line, cells, lines = _read_table(path, label)
    where_header = f"{label}: line {header_line} (header)"

    systems = {}
    for column in header:
        system = _unit_system(column)
        if system is not None:
            systems.setdefault(system, column)
    if len(systems) > 1:
        raise FlightDataError(
            f"{where_header}, columns '{systems['imperial']}' and '{systems['si']}': mixed unit "
            "suffixes; use _fps/_ft throughout or _mps/_m throughout"
        )
    si = "si" in systems
    file_name = _to_si_name if si else (lambda column: column)

    required = REQUIRED_COLUMNS if kind == "parachute" else (TIME, THETA)
    for column in required:
        if file_name(column) not in cells:
            raise FlightDataError(
                f"{where_header}, column '{file_name(column)}': missing required column"
            )
    wind_columns = [file_name(c) for c in (WIND_NORTH, WIND_EAST)]
    has_north_east = [c in cells for c in wind_columns]
    if kind == "parachute" and file_name(WIND_PLANE) not in cells:
        if not any(has_north_east):
            raise FlightDataError(
                f"{where_header}, column '{file_name(WIND_PLANE)}': missing required column "
                f"(or '{wind_columns[0]}' with '{wind_columns[1]}')"
            )
        if not all(has_north_east):
            given, absent = wind_columns if has_north_east[0] else wind_columns[::-1]
            raise FlightDataError(
                f"{where_header}, column '{absent}': missing; '{given}' needs it "
                f"(or give '{file_name(WIND_PLANE)}')"
            )

    data = {}
    for column in header:
        values = _parse_column(cells[column], column, lines, label)
        if si and _unit_system(column) == "si":
            data[_to_imperial_name(column)] = values / M_PER_FT
        else:
            data[column] = values

    time_s = data[TIME]
    if time_s.size < 2:
        raise FlightDataError(
            f"{label}: line {lines[0]}, column '{TIME}': one data row, at least 2 needed"
        )
    steps = np.diff(time_s)
    backwards = np.flatnonzero(steps <= 0.0)
    if backwards.size:
        k = int(backwards[0]) + 1
        raise FlightDataError(
            f"{label}: line {lines[k]}, column '{TIME}': time not increasing "
            f"({time_s[k]!r} after {time_s[k - 1]!r} on line {lines[k - 1]})"
        )
    if resample_dt_s is None:
        median_step = float(np.median(steps))
        off = np.flatnonzero(np.abs(steps - median_step) > UNIFORM_RTOL * median_step)
        if off.size:
            named = ", ".join(str(lines[k + 1]) for k in off[:5])
            more = f" (+{off.size - 5} more)" if off.size > 5 else ""
            worst = int(off[np.argmax(np.abs(steps[off] - median_step))])
            raise FlightDataError(
                f"{label}: lines {named}{more}, column '{TIME}': non-uniform time step "
                f"(median {median_step:.6g} s, {steps[worst]:.6g} s before line "
                f"{lines[worst + 1]}); ask for resampling (resample_dt_s) or fix the file"
            )

    sidecar_path = path.with_suffix(".toml")
    meta = read_sidecar(sidecar_path) if sidecar_path.is_file() else {}
    azimuth = meta.get("plane_azimuth_deg")
    if plane_azimuth_deg is not None:
        azimuth = _check_azimuth(plane_azimuth_deg, "plane_azimuth_deg")
    if WIND_PLANE not in data and WIND_NORTH in data and WIND_EAST in data:
        if azimuth is not None:
            data[WIND_PLANE], _ = resolve_wind_to_plane(data[WIND_NORTH], data[WIND_EAST], azimuth)
        elif kind == "parachute":
            raise FlightDataError(
                f"{where_header}, columns '{wind_columns[0]}', '{wind_columns[1]}': N/E winds "
                f"need the plane azimuth; pass plane_azimuth_deg or set it in {sidecar_path.name}"
            )

    flight = FlightData(
        **{c: data.get(c) for c in _CHANNELS},
        extras={c: v for c, v in data.items() if c not in _CHANNELS},
        name=meta.get("name") or path.stem,
        source=path,
        n_chutes=meta.get("n_chutes"),
        plane_azimuth_deg=azimuth,
        rho_slug_ft3=meta.get("rho_slug_ft3"),
        params=meta.get("params") or {},
    )
    if resample_dt_s is not None:
        flight = flight.resample(resample_dt_s)
    if min_periods > 0:
        found = oscillation_periods(flight.time_s, flight.theta_rad)
        if found.n_periods < min_periods:
            period = f", period {found.period_s:.4g} s" if math.isfinite(found.period_s) else ""
            raise FlightDataError(
                f"{label}: lines {lines[0]}-{lines[-1]}, column '{file_name(THETA)}': only "
                f"{found.n_periods:.2f} oscillation periods of data ({found.n_crossings} zero "
                f"crossings in {flight.duration_s:.6g} s{period}); at least {min_periods:g} needed"
            )
    return flight


# ------------------------------------------------------------------------- writer
_WRITE_CHUNK_ROWS = 4096


def write_flight(flight: FlightData, path, *, si: bool = False) -> Path:
    """Write ``flight`` as CSV (and its sidecar TOML), atomically.

    Values are written with Python's shortest round-trip representation, so
    ``read_flight(write_flight(f, p))`` reproduces every value exactly (for ``si=True``
    to within the rounding of the ft/m conversion, about 1e-16 relative).

    Parameters
    ----------
    flight : FlightData
    path : str or os.PathLike
        Target CSV. The sidecar goes to the same path with suffix ``.toml``.
    si : bool
        Write ``_mps`` / ``_m`` columns (values times 0.3048) instead of ft.

    Returns
    -------
    pathlib.Path
        The CSV path.

    Notes
    -----
    Both files are written to temporary files in the target directory and renamed into
    place only when complete (:func:`pendctl._io.atomic_open`); a failure leaves the
    previous files untouched and no temporary file behind. The sidecar is written when
    the flight carries metadata other than a name equal to the file stem (which is
    then left out, as the stem supplies it); otherwise a
    sidecar left by an earlier write to the same path is removed, so that the pair
    always reads back as written.
    """
    path = Path(path)
    columns = flight.columns
    n = flight.n_samples
    for column, values in columns.items():
        if len(values) != n:
            raise FlightDataError(
                f"{path}: column '{column}': {len(values)} samples, time_s has {n}"
            )
    names = [_to_si_name(c) if si else c for c in columns]
    scales = [M_PER_FT if si and _unit_system(c) == "imperial" else 1.0 for c in columns]

    meta = flight.metadata
    if meta.get("name") == path.stem:
        del meta["name"]  # the stem names the flight already
    if not meta:
        sidecar_text = None
    else:
        import tomli_w

        sidecar_text = tomli_w.dumps(meta)

    with atomic_open(path, "w", newline="") as handle:
        handle.write(",".join(names) + "\n")
        for start in range(0, n, _WRITE_CHUNK_ROWS):
            stop = min(start + _WRITE_CHUNK_ROWS, n)
            block = np.empty((stop - start, len(names)))
            for j, (column, values) in enumerate(columns.items()):
                try:
                    block[:, j] = np.asarray(values[start:stop], dtype=float) * scales[j]
                except (TypeError, ValueError) as exc:
                    raise FlightDataError(
                        f"{path}: column '{column}', rows {start + 1}-{stop}: not numeric ({exc})"
                    ) from None
            bad = ~np.isfinite(block)
            if bad.any():
                row, j = (int(k) for k in np.argwhere(bad)[0])
                raise FlightDataError(
                    f"{path}: row {start + row + 1}, column '{names[j]}': non-finite value "
                    f"{format_value(block[row, j])} cannot be written"
                )
            handle.write("".join(",".join(map(repr, r)) + "\n" for r in block.tolist()))

    sidecar_path = path.with_suffix(".toml")
    if sidecar_text is not None:
        atomic_write_text(sidecar_path, sidecar_text)
    elif sidecar_path.is_file():
        sidecar_path.unlink()
    return path


# ------------------------------------------------------------------ synthetic flights
# Synthetic flights (simulated records with winds, sensor noise and truth effects) belong
# here, built on pendctl.simulate and returning FlightData.
