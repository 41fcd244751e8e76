"""The flight record :class:`FlightData` and the quantities derived from it.

A record holds the columns of one flight in internal units (ft, s, rad; the column
table of docs/flight-data.md) and the metadata of its sidecar. It checks itself on
construction and offers the views the models need: a time window, a uniform
resampling, the parameter set with the sidecar's overrides applied.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0.0, 120.0, 0.5)
>>> flight = FlightData(time_s=t, theta_rad=0.2 * np.sin(2 * np.pi * t / 20.0), name="demo")
>>> flight.kind, flight.n_samples, flight.dt_s
('pendulum', 240, 0.5)
>>> flight.window(20.0, 80.0).n_samples
121
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.arguments import renamed_arguments
from ..core.oscillation import oscillation_periods
from ..core.plotting import control_plot, panel_axes
from ..core.validation import format_value, is_finite_number
from ..params import ParameterError, Parameters, preset
from .errors import FlightDataError, require_positive_finite
from .sidecar import sidecar_path, validate_metadata
from .units import CHANNELS, THETA, TIME

__all__ = ["FlightData"]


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
        Sidecar metadata; ``plane_azimuth_deg`` is the azimuth of n1
        (:mod:`pendctl.flightdata.wind`).
    params : dict of str to float
        Sidecar ``[params]`` overrides of Table 1/Table 2 (keys of ``PARAM_NAMES``).
    time_offset_s : float
        Offset removed from an epoch-like clock on read, s (``time_s`` is then relative
        to the first stamp; docs/flight-data.md, "Time base").
    notes : tuple of str
        What the reader did to the file's data: unit conversions, clock offset,
        regularisation, resampling, decimation (one line each).
    phi_rad : ndarray or None
        Out-of-plane tilt of the link, rad: phi = atan2(-b1 . n2, b1 . n3), a right-handed
        rotation about n1 (positive phi puts the capsule on the -n2 side of the
        canopies); the spatial model's second link angle (docs/flight-data.md,
        "Out-of-plane channels"). None for a planar record. Keyword only.
    v_out_air_fps : ndarray or None
        V_n2,air: CM velocity relative to the air along n2 = n3 x n1 (signed), ft/s.
        None for a planar record. Keyword only.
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
    time_offset_s: float = 0.0
    notes: tuple = ()
    phi_rad: np.ndarray | None = field(default=None, kw_only=True)
    v_out_air_fps: np.ndarray | None = field(default=None, kw_only=True)

    def __post_init__(self):
        label = self._label
        n = self._check_channels(label)
        self._check_extras(n, label)
        self._check_time(n, label)
        if self.source is not None:
            self.source = Path(self.source)
        meta = validate_metadata(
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
        self.time_offset_s = float(self.time_offset_s)
        self.notes = tuple(str(note) for note in self.notes)

    def _check_channels(self, label: str) -> int | None:
        """Named columns as 1-D float arrays of one length, which is returned."""
        n = None
        for column in CHANNELS:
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
        return n

    def _check_extras(self, n: int, label: str) -> None:
        """Extras as 1-D float arrays of ``n`` samples under valid, unreserved names."""
        extras = {}
        for column, value in dict(self.extras).items():
            if not isinstance(column, str) or not column or column in CHANNELS:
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

    def _check_time(self, n: int, label: str) -> None:
        """At least two samples, at strictly increasing times."""
        if n < 2:
            raise FlightDataError(f"{label}: column 'time_s': {n} sample(s), at least 2 needed")
        steps = np.diff(self.time_s)
        if not np.all(steps > 0.0):
            k = int(np.flatnonzero(~(steps > 0.0))[0]) + 1
            raise FlightDataError(
                f"{label}: row {k + 1}, column 'time_s': time not increasing "
                f"({self.time_s[k]!r} after {self.time_s[k - 1]!r})"
            )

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
    def out_of_plane(self) -> bool:
        """Whether the record carries an out-of-plane channel (``phi_rad``, ``v_out_air_fps``)."""
        return self.phi_rad is not None or self.v_out_air_fps is not None

    @property
    def columns(self) -> dict:
        """All columns present, in file order (named fields first, then the extras)."""
        present = {c: getattr(self, c) for c in CHANNELS if getattr(self, c) is not None}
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

    def _with_columns(self, columns: dict, note: str | None = None) -> FlightData:
        named = {c: columns.get(c) for c in CHANNELS}
        extras = {c: v for c, v in columns.items() if c not in CHANNELS}
        return FlightData(
            **named,
            extras=extras,
            name=self.name,
            source=self.source,
            n_chutes=self.n_chutes,
            plane_azimuth_deg=self.plane_azimuth_deg,
            rho_slug_ft3=self.rho_slug_ft3,
            params=dict(self.params),
            time_offset_s=self.time_offset_s,
            notes=self.notes + ((note,) if note else ()),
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
            (:func:`~pendctl.core.oscillation.oscillation_periods`); 0 disables the check.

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
        require_positive_finite(f"{self._label}: resample dt_s", dt_s)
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
        return self._with_columns(columns, f"resampled linearly onto a {dt_s:g}-s step")

    def decimate(self, factor: int) -> FlightData:
        """Every ``factor``-th sample after a zero-phase low-pass filter (anti-aliasing).

        The filter is a linear-phase FIR low-pass (Kaiser window, beta 9, ``20 factor +
        1`` taps, cutoff at 0.8 of the new Nyquist rate, unit gain at zero frequency)
        applied with
        its delay removed and the record extended by a fitted line at both ends
        (:func:`scipy.signal.resample_poly`, ``padtype="line"``). Its gain is flat to
        1e-4 below a fifth of the new Nyquist rate, so the swing, its harmonics and the
        mean descent keep their amplitude and phase while noise above the new Nyquist
        rate is removed instead of aliased (docs/flight-data.md, "High-rate records").
        (An IIR Chebyshev filter, as :func:`scipy.signal.decimate` uses by default,
        would scale the mean descent speed by its passband ripple.)

        Examples
        --------
        >>> import numpy as np
        >>> t = np.arange(0.0, 60.0, 0.01)
        >>> f = FlightData(time_s=t, theta_rad=0.2 * np.sin(2 * np.pi * t / 6.0))
        >>> g = f.decimate(10)
        >>> g.n_samples, round(g.dt_s, 12), bool(np.abs(g.theta_rad
        ...     - 0.2 * np.sin(2 * np.pi * g.time_s / 6.0)).max() < 1e-6)
        (600, 0.1, True)
        """
        from scipy.signal import firwin, resample_poly

        if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
            raise FlightDataError(
                f"{self._label}: decimate factor: expected an integer >= 1, got "
                f"{format_value(factor)}"
            )
        factor = int(factor)
        if factor == 1:
            return self
        if self.n_samples < 30 * factor:
            raise FlightDataError(
                f"{self._label}: decimate factor {factor}: record of {self.n_samples} samples "
                "too short to filter"
            )
        taps = firwin(20 * factor + 1, 0.8 / factor, window=("kaiser", 9.0))
        time_s = self.time_s[::factor]
        pad = 20 * factor  # a multiple of factor: the output grid stays on time_s

        def low_pass(v):
            # odd reflection at both ends keeps value and slope: no edge transient
            head, tail = 2.0 * v[0] - v[pad:0:-1], 2.0 * v[-1] - v[-2 : -pad - 2 : -1]
            ext = np.concatenate((head, v, tail))
            out = resample_poly(ext, 1, factor, window=taps)
            return out[pad // factor : pad // factor + time_s.size]

        columns = {c: low_pass(v) for c, v in self.columns.items() if c != TIME}
        columns[TIME] = time_s
        return self._with_columns(
            columns,
            f"decimated by {factor} to {self.dt_s * factor:.6g} s after a zero-phase "
            "anti-aliasing low-pass",
        )

    # ------------------------------------------------------------------ export
    def to_pandas(self):
        """A pandas DataFrame with one column per CSV column (docs/flight-data.md)."""
        return self.to_dataframe()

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
            where = self._label
            if self.source is not None and (self.params or changes):
                where = str(sidecar_path(self.source))
            raise ParameterError(f"{where}: {exc}") from None

    @renamed_arguments(axes="ax")
    def plot(self, ax=None):
        """Time histories: theta (deg), air-relative velocities and winds (ft/s).

        The out-of-plane channels, when present, join theta and the velocities.

        Parameters
        ----------
        ax : matplotlib Axes or sequence of them, optional
            One per panel (3 for a parachute flight, 1 for a pendulum record).

        Returns
        -------
        control.ControlPlot
            ``axes`` of shape (panels, 1).
        """
        panels = 3 if self.kind == "parachute" else 1
        grid = panel_axes(ax, (panels, 1), sharex=True, figsize=(8, 2.2 * panels + 0.6))
        axes = grid[:, 0]
        axes[0].plot(self.time_s, np.degrees(self.theta_rad), label="theta")
        if self.phi_rad is not None:
            axes[0].plot(self.time_s, np.degrees(self.phi_rad), label="phi (out of plane)")
        axes[0].set_ylabel("swing angle (deg)")
        if panels == 3:
            axes[1].plot(self.time_s, self.v_down_air_fps, label="V_n3,air (down)")
            axes[1].plot(self.time_s, self.v_lat_air_fps, label="V_lat,air")
            if self.v_out_air_fps is not None:
                axes[1].plot(self.time_s, self.v_out_air_fps, label="V_n2,air (out of plane)")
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
        return control_plot(grid)


def _float_array(value, label: str, column: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FlightDataError(f"{label}: column '{column}': not numeric ({exc})") from None
    if array.ndim != 1:
        raise FlightDataError(f"{label}: column '{column}': expected 1-D, got shape {array.shape}")
    return array
