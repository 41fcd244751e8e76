"""Dispersed inputs of the touchdown Monte Carlo: their description, TOML form and sampling.

Every dispersed input is named and carries its distribution and its parameters, the
way the TOML file spells it (``examples/dispersions.toml`` is the documented default)::

    [release]
    altitude_ft = { distribution = "normal", mean = 8000.0, std = 1500.0,
                    low = 5000.0, high = 12000.0 }

The inputs, what they mean and their defaults:

``aero``
    The five aerodynamic parameters of Table 2, a multivariate normal about the nominal
    values (default the parameter set's own) with Table 2's standard errors (0.05, 0.1,
    0.1, 0.1, 0.3) and no correlation; or the colored-residual covariance of an
    identification (:meth:`AeroDispersion.from_identification`, or
    ``covariance_from = "identify:FILE.json"``). Draws outside ``bounds`` (default the
    estimator's physical bounds, plus C_A(0) > 0) are redrawn: the distribution is the
    normal truncated to the bounds, and each run records its number of redraws.
``release.altitude_ft``
    Altitude of the system's mass centre at full open, ft.
``release.swing_amplitude_deg``, ``release.swing_phase_deg``
    Swing at full open, placed on the ellipse of the linearised swing of that run's
    parameters: theta0 = A cos(phase), theta_dot0 = -A omega1 sin(phase), with
    omega1 = sqrt(k1) of Eq. 14.
``wind.surface_fps``, ``wind.shear_fps_per_kft``
    Mean in-plane wind (+n1) at the ground and its increase per 1,000 ft of altitude:
    W(h) = surface + shear * h / 1000.
``wind.gust_std_fps``, ``wind.gust_time_s``, ``wind.vertical_gust_std_fps``
    First-order Gauss-Markov gusts (the recipe of :mod:`pendctl.synthetic`), in plane
    and vertical, sampled at 1 Hz.
``atmosphere.density`` (a choice, not dispersed) and ``atmosphere.density_scale``
    ``"standard"``: the ICAO atmosphere along the descent; ``"constant"``: the parameter
    set's ``rho_slug_ft3`` times ``density_scale``, which may be dispersed.

The simulator takes wind as a function of time, so each run's altitude profile is laid
on its own steady-descent altitude history h_ss(t) (the descent at that run's V_ss in
the chosen atmosphere); the swing changes the actual altitude at a given time by a few
feet only.

Reproducibility: each run's inputs come from ``numpy.random.default_rng([seed,
run_index, stream])`` alone, one stream each for the scalar inputs (one uniform per
input, in the fixed order of :data:`SCALAR_INPUTS`, turned into the input by its
inverse CDF), the aerodynamic draw and the two gust series. A run's inputs therefore
depend neither on the other runs, nor on how runs are grouped into tasks, nor on
which other inputs are dispersed.

Examples
--------
>>> import numpy as np
>>> d = Dispersions.default()
>>> d.inputs["release.altitude_ft"]
Normal(mean=8000.0, std=1500.0, low=5000.0, high=12000.0)
>>> runs = draw_runs(d, None, seed=1, run_indices=np.arange(3))
>>> runs.inputs.shape[0]
3
"""

from __future__ import annotations

import functools
import json
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.signal import lfilter
from scipy.special import ndtr, ndtri

from ..core.validation import format_value, require_finite, require_positive
from ..model.formulas import (
    airspeed_from_pressure,
    axial_coefficient_at_zero,
    steady_descent_pressure,
)
from ..params import (
    AERO_NAMES,
    DEFAULT_BOUNDS,
    G_FTPS2,
    RHO0_SLUG_FT3,
    Parameters,
    parameter_set_argument,
    preset,
)

__all__ = [
    "DispersionError",
    "Constant",
    "Normal",
    "Uniform",
    "AeroDispersion",
    "Dispersions",
    "SCALAR_INPUTS",
    "TOUCHDOWN_METRICS",
    "TABLE2_STDERR",
    "DEFAULT_LIMITS",
    "RunInputs",
    "draw_runs",
    "load_dispersions",
    "save_dispersions",
]


class DispersionError(ValueError):
    """A bad dispersion description; the message names the file and the key."""


#: Table 2's standard errors (colored-residual corrected), the default aero dispersion.
TABLE2_STDERR = {"CA0": 0.05, "CA_alpha": 0.1, "alpha_o": 0.1, "CN_alpha": 0.1, "CN_alphadot": 0.3}

#: Touchdown quantities a limit may be set on (all magnitudes).
TOUCHDOWN_METRICS = (
    "swing_angle_deg",
    "swing_rate_deg_s",
    "horizontal_speed_fps",
    "vertical_speed_fps",
)

#: Illustrative touchdown limits: no public Orion limit is known to this project.
DEFAULT_LIMITS = {"swing_angle_deg": 35.0, "horizontal_speed_fps": 45.0, "vertical_speed_fps": 50.0}

#: Probability floor of the inverse CDF: Generator.random() can return exactly 0.
_U_EPS = 2.0**-54
#: Wind tables are sampled at 1 Hz (as the synthetic flights' are).
WIND_DT_S = 1.0
#: The duration bound: the steady-descent time to the ground over this factor, plus a pad.
DESCENT_SPEED_FACTOR = 0.8
DESCENT_PAD_S = 10.0
#: The longest steady descent a run may have (its duration bound), s: two hours, many
#: times any parachute descent from the altitudes of a study.
MAX_DESCENT_S = 7200.0
#: Redraws of an aerodynamic vector outside its bounds before the bounds are declared empty.
MAX_REDRAWS = 1000


# --------------------------------------------------------------------------- distributions
def _check_number(where, key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DispersionError(f"{where}.{key}: expected a number, got {value!r}")
    return require_finite(f"{where}.{key}", value, error=DispersionError)


@dataclass(frozen=True)
class Constant:
    """An input held at ``value`` (still recorded with every run)."""

    value: float

    def ppf(self, u):
        return np.full(np.shape(u), self.value)

    @property
    def is_constant(self) -> bool:
        return True

    def to_dict(self) -> dict:
        return {"distribution": "constant", "value": self.value}


@dataclass(frozen=True)
class Normal:
    """Normal ``N(mean, std^2)``, truncated to [low, high] when bounds are given.

    Sampled by the inverse CDF restricted to the bounds, so truncation costs no
    rejection and a draw uses exactly one uniform.
    """

    mean: float
    std: float
    low: float = -math.inf
    high: float = math.inf

    def __post_init__(self):
        require_positive("std", self.std, error=DispersionError)
        if not self.low < self.high:
            raise DispersionError(f"low: must be < high, got low={self.low!r} high={self.high!r}")
        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        if ndtr(b) - ndtr(a) < 1e-12 and ndtr(-a) - ndtr(-b) < 1e-12:
            raise DispersionError("low/high: the bounds hold no probability of this normal")

    def ppf(self, u):
        u = np.asarray(u, dtype=float)
        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        if a > 0:  # upper tail: work with the mirror image for precision
            lo, hi = ndtr(-b), ndtr(-a)
            z = -ndtri(hi - u * (hi - lo))
        else:
            lo, hi = ndtr(a), ndtr(b)
            z = ndtri(lo + u * (hi - lo))
        return np.clip(self.mean + self.std * z, self.low, self.high)

    @property
    def is_constant(self) -> bool:
        return False

    def to_dict(self) -> dict:
        out = {"distribution": "normal", "mean": self.mean, "std": self.std}
        if math.isfinite(self.low):
            out["low"] = self.low
        if math.isfinite(self.high):
            out["high"] = self.high
        return out

    def __repr__(self):
        bounds = ""
        if math.isfinite(self.low) or math.isfinite(self.high):
            bounds = f", low={self.low!r}, high={self.high!r}"
        return f"Normal(mean={self.mean!r}, std={self.std!r}{bounds})"


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high)."""

    low: float
    high: float

    def __post_init__(self):
        if not self.low < self.high:
            raise DispersionError(f"low: must be < high, got low={self.low!r} high={self.high!r}")

    def ppf(self, u):
        return self.low + np.asarray(u, dtype=float) * (self.high - self.low)

    @property
    def is_constant(self) -> bool:
        return False

    def to_dict(self) -> dict:
        return {"distribution": "uniform", "low": self.low, "high": self.high}


_DISTRIBUTIONS = {
    "constant": (Constant, ("value",), ()),
    "normal": (Normal, ("mean", "std"), ("low", "high")),
    "uniform": (Uniform, ("low", "high"), ()),
}


def _distribution(where: str, value):
    """A distribution from its TOML form: a number (constant) or a table."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        section, _, key = where.rpartition(".")
        return Constant(_check_number(section, key, value))
    if not isinstance(value, dict):
        raise DispersionError(f"{where}: expected a number or a table with 'distribution'")
    kind = value.get("distribution")
    if kind not in _DISTRIBUTIONS:
        raise DispersionError(
            f"{where}.distribution: expected one of {', '.join(_DISTRIBUTIONS)}, got {kind!r}"
        )
    cls, required, optional = _DISTRIBUTIONS[kind]
    unknown = set(value) - {"distribution", *required, *optional}
    if unknown:
        raise DispersionError(
            f"{where}.{sorted(unknown)[0]}: unknown key for a {kind} distribution "
            f"(expected {', '.join(required + optional)})"
        )
    for key in required:
        if key not in value:
            raise DispersionError(f"{where}.{key}: missing (a {kind} distribution needs it)")
    kwargs = {k: _check_number(where, k, value[k]) for k in required + optional if k in value}
    try:
        return cls(**kwargs)
    except DispersionError as exc:
        raise DispersionError(f"{where}.{exc}") from None


#: The scalar inputs: TOML key -> (results column, default distribution). The order is
#: part of the reproducibility contract (input i uses uniform i of its run's stream).
SCALAR_INPUTS = {
    "release.altitude_ft": (
        "release_altitude_ft",
        Normal(8000.0, 1500.0, 5000.0, 12000.0),
    ),
    "release.swing_amplitude_deg": ("swing_amplitude_deg", Uniform(0.0, 15.0)),
    "release.swing_phase_deg": ("swing_phase_deg", Uniform(0.0, 360.0)),
    "wind.surface_fps": ("wind_surface_fps", Normal(8.0, 6.0)),
    "wind.shear_fps_per_kft": ("wind_shear_fps_per_kft", Normal(1.0, 0.5)),
    "wind.gust_std_fps": ("gust_std_fps", Uniform(1.0, 4.0)),
    "wind.gust_time_s": ("gust_time_s", Constant(15.0)),
    "wind.vertical_gust_std_fps": ("vertical_gust_std_fps", Constant(0.0)),
    "atmosphere.density_scale": ("density_scale", Constant(1.0)),
}
_SECTIONS = ("release", "wind", "atmosphere")
_DENSITY_MODELS = ("standard", "constant")


# --------------------------------------------------------------------------- aero
def _default_bounds() -> dict:
    return {k: tuple(map(float, DEFAULT_BOUNDS[k])) for k in AERO_NAMES}


@dataclass(frozen=True)
class AeroDispersion:
    """Multivariate normal of (CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot), truncated.

    Attributes
    ----------
    std : dict
        Standard deviation of each parameter (0: held at the mean).
    correlation : tuple of tuples
        5 x 5 correlation matrix in :data:`~pendctl.params.AERO_NAMES` order.
    mean : dict or None
        Mean values; None takes the parameter set's own (the Table 2 values for cdt311).
    bounds : dict
        ``name -> (low, high)``; draws outside (or with C_A(0) <= 0) are redrawn.
    source : str
        Where the numbers come from (a label, kept with the results).
    """

    std: dict = field(default_factory=lambda: dict(TABLE2_STDERR))
    correlation: tuple = tuple(tuple(float(i == j) for j in range(5)) for i in range(5))
    mean: dict | None = None
    bounds: dict = field(default_factory=_default_bounds)
    source: str = field(default="Table 2 standard errors, uncorrelated", compare=False)

    def __post_init__(self):
        std = {k: 0.0 for k in AERO_NAMES}
        for key, value in self.std.items():
            if key not in AERO_NAMES:
                raise DispersionError(f"aero.std.{key}: unknown parameter")
            std[key] = _check_number("aero.std", key, value)
            if std[key] < 0:
                raise DispersionError(f"aero.std.{key}: must be >= 0, got {format_value(value)}")
        object.__setattr__(self, "std", std)
        C = np.asarray(self.correlation, dtype=float)
        if C.shape != (5, 5) or not np.all(np.isfinite(C)):
            raise DispersionError("aero.correlation: expected a finite 5 x 5 matrix")
        if not np.allclose(C, C.T, atol=1e-12) or not np.allclose(np.diag(C), 1.0):
            raise DispersionError("aero.correlation: must be symmetric with a unit diagonal")
        if np.linalg.eigvalsh(C).min() < -1e-10:
            raise DispersionError("aero.correlation: not positive semi-definite")
        object.__setattr__(self, "correlation", tuple(tuple(map(float, r)) for r in C))
        if self.mean is not None:
            mean = {}
            for key in AERO_NAMES:
                if key not in self.mean:
                    raise DispersionError(f"aero.mean.{key}: missing")
                mean[key] = _check_number("aero.mean", key, self.mean[key])
            unknown = set(self.mean) - set(AERO_NAMES)
            if unknown:
                raise DispersionError(f"aero.mean.{sorted(unknown)[0]}: unknown parameter")
            object.__setattr__(self, "mean", mean)
        bounds = _default_bounds()
        for key, value in self.bounds.items():
            if key not in AERO_NAMES:
                raise DispersionError(f"aero.bounds.{key}: unknown parameter")
            if not (isinstance(value, (list, tuple)) and len(value) == 2):
                raise DispersionError(f"aero.bounds.{key}: expected [low, high]")
            lo, hi = (_check_number("aero.bounds", key, v) for v in value)
            if not lo < hi:
                raise DispersionError(f"aero.bounds.{key}: low must be < high")
            bounds[key] = (lo, hi)
        object.__setattr__(self, "bounds", bounds)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_covariance(cls, mean, covariance, source="covariance", bounds=None):
        """From a mean vector and a 5 x 5 covariance (``AERO_NAMES`` order)."""
        cov = np.asarray(covariance, dtype=float)
        if cov.shape != (5, 5) or not np.all(np.isfinite(cov)):
            raise DispersionError("aero.covariance: expected a finite 5 x 5 matrix")
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(std, std)
        zero = std == 0
        corr[zero, :] = 0.0
        corr[:, zero] = 0.0
        np.fill_diagonal(corr, 1.0)
        corr = 0.5 * (corr + corr.T)
        return cls(
            std=dict(zip(AERO_NAMES, map(float, std), strict=True)),
            correlation=corr,
            mean=dict(zip(AERO_NAMES, map(float, np.asarray(mean, dtype=float)), strict=True)),
            bounds=bounds or {},
            source=source,
        )

    @classmethod
    def from_identification(cls, estimate, bounds=None) -> AeroDispersion:
        """The estimate and colored-residual covariance of an identification.

        Parameters
        ----------
        estimate : pendctl.identification.parachute.IdentificationResult
            ``estimate.parameters`` gives the mean, ``estimate.result.covariance_colored``
            the covariance (its aerodynamic block; parameters that were not estimated
            are held at their value).
        """
        res = estimate.result
        names = list(res.names)
        mean = estimate.parameters.aero_vector()
        cov = np.zeros((5, 5))
        idx = [(i, names.index(n)) for i, n in enumerate(AERO_NAMES) if n in names]
        for i, a in idx:
            for j, b in idx:
                cov[i, j] = res.covariance_colored[a, b]
        label = f"identification of {getattr(estimate.flight, 'name', 'a flight')} (colored)"
        return cls.from_covariance(mean, cov, source=label, bounds=bounds)

    @classmethod
    def from_identify_json(cls, path, bounds=None) -> AeroDispersion:
        """Estimates and ``stderr_colored`` of a ``pendctl identify --json`` file.

        The docs/cli.md ``identify`` JSON holds no correlations, so the draws are
        uncorrelated; :meth:`from_identification` keeps them.
        """
        path = Path(path)
        try:
            data = json.loads(path.read_text())
            block = data["parameters"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise DispersionError(f"{path}: not an identify JSON ({exc})") from None
        mean, std = {}, {}
        for name in AERO_NAMES:
            entry = block.get(name)
            if entry is None:
                raise DispersionError(f"{path}: parameters.{name} missing")
            for key in ("estimate", "stderr_colored"):
                if not isinstance(entry.get(key), (int, float)):
                    raise DispersionError(f"{path}: parameters.{name}.{key} is not a number")
            mean[name], std[name] = float(entry["estimate"]), float(entry["stderr_colored"])
        return cls(std=std, mean=mean, bounds=bounds or {}, source=f"identify:{path}")

    # ------------------------------------------------------------------ use
    @property
    def covariance(self) -> np.ndarray:
        s = np.array([self.std[k] for k in AERO_NAMES])
        return np.asarray(self.correlation) * np.outer(s, s)

    def mean_vector(self, params: Parameters) -> np.ndarray:
        if self.mean is None:
            return params.aero_vector()
        return np.array([self.mean[k] for k in AERO_NAMES])

    def factor(self) -> np.ndarray:
        """A square root L of the covariance (L L' = covariance), by eigen-decomposition."""
        w, V = np.linalg.eigh(self.covariance)
        return V * np.sqrt(np.clip(w, 0.0, None))

    def to_dict(self) -> dict:
        out = {"source": self.source, "std": dict(self.std)}
        if self.mean is not None:
            out["mean"] = dict(self.mean)
        if not np.array_equal(np.asarray(self.correlation), np.eye(5)):
            out["correlation"] = [list(r) for r in self.correlation]
        out["bounds"] = {k: list(v) for k, v in self.bounds.items()}
        return out


# --------------------------------------------------------------------------- dispersions
@dataclass(frozen=True)
class Dispersions:
    """The dispersed inputs of a touchdown study and the limits checked against.

    Attributes
    ----------
    aero : AeroDispersion
    inputs : dict
        ``"section.name" -> Constant | Normal | Uniform`` for every key of
        :data:`SCALAR_INPUTS` (defaults fill what is not given).
    density : {"standard", "constant"}
        Density model along the descent.
    limits : dict
        ``metric -> limit`` (exceeded when the touchdown value is greater); metrics in
        :data:`TOUCHDOWN_METRICS`. Illustrative defaults (:data:`DEFAULT_LIMITS`).
    """

    aero: AeroDispersion = field(default_factory=AeroDispersion)
    inputs: dict = field(default_factory=dict)
    density: str = "standard"
    limits: dict = field(default_factory=lambda: dict(DEFAULT_LIMITS))

    def __post_init__(self):
        inputs = {k: v for k, (_, v) in SCALAR_INPUTS.items()}
        for key, dist in self.inputs.items():
            if key not in SCALAR_INPUTS:
                raise DispersionError(f"{key}: unknown input; known: {', '.join(SCALAR_INPUTS)}")
            if not isinstance(dist, (Constant, Normal, Uniform)):
                dist = _distribution(key, dist)
            inputs[key] = dist
        object.__setattr__(self, "inputs", inputs)
        if self.density not in _DENSITY_MODELS:
            raise DispersionError(
                f"atmosphere.density: expected 'standard' or 'constant', got {self.density!r}"
            )
        scale = inputs["atmosphere.density_scale"]
        if self.density == "standard" and not (scale.is_constant and scale.value == 1.0):
            raise DispersionError(
                "atmosphere.density_scale: a scaled density needs atmosphere.density = 'constant'"
            )
        for key, (lo, hi) in {
            "release.altitude_ft": (500.0, 60000.0),
            "wind.gust_std_fps": (0.0, math.inf),
            "wind.gust_time_s": (1e-3, math.inf),
            "wind.vertical_gust_std_fps": (0.0, math.inf),
            "atmosphere.density_scale": (1e-3, math.inf),
        }.items():
            support = _support(inputs[key])
            if support[0] < lo or support[1] > hi:
                raise DispersionError(
                    f"{key}: values must lie in [{lo:g}, {hi:g}]; give bounds (low/high) "
                    "that keep the draws there"
                )
        limits = {}
        for key, value in self.limits.items():
            if key not in TOUCHDOWN_METRICS:
                raise DispersionError(
                    f"limits.{key}: unknown touchdown metric; known: {', '.join(TOUCHDOWN_METRICS)}"
                )
            limits[key] = _check_number("limits", key, value)
            require_positive(f"limits.{key}", value, error=DispersionError)
        object.__setattr__(self, "limits", limits)

    @classmethod
    def default(cls) -> Dispersions:
        """The documented defaults (those of ``examples/dispersions.toml``)."""
        return cls()

    def replace(self, **changes) -> Dispersions:
        """A copy with fields changed; ``inputs`` entries are merged into the current ones."""
        if "inputs" in changes:
            changes["inputs"] = {**self.inputs, **changes["inputs"]}
        return replace(self, **changes)

    @property
    def dispersed(self) -> tuple:
        """Results columns of the inputs that vary from run to run."""
        cols = [k for k in AERO_NAMES if self.aero.std[k] > 0]
        cols += [SCALAR_INPUTS[k][0] for k, d in self.inputs.items() if not d.is_constant]
        return tuple(cols)

    def to_dict(self) -> dict:
        """The TOML form (:func:`load_dispersions` reads it back to an equal object)."""
        out = {"aero": self.aero.to_dict()}
        for section in _SECTIONS:
            out[section] = {}
        for key, dist in self.inputs.items():
            section, name = key.split(".")
            out[section][name] = dist.to_dict()
        out["atmosphere"]["density"] = self.density
        out["limits"] = dict(self.limits)
        return out

    @classmethod
    def from_dict(cls, data: dict, where: str = "dispersions", base_dir=None) -> Dispersions:
        """Build from the TOML form; errors name ``where`` and the key."""
        try:
            return cls._from_dict(dict(data), base_dir)
        except DispersionError as exc:
            raise DispersionError(f"{where}: {exc}") from None

    @classmethod
    def _from_dict(cls, data, base_dir):
        unknown = set(data) - {"aero", "limits", *_SECTIONS}
        if unknown:
            raise DispersionError(
                f"{sorted(unknown)[0]}: unknown table; expected aero, release, wind, "
                "atmosphere, limits"
            )
        aero = _aero_from_dict(data.get("aero", {}), base_dir)
        inputs = {}
        density = "standard"
        for section in _SECTIONS:
            table = data.get(section, {})
            if not isinstance(table, dict):
                raise DispersionError(f"{section}: expected a table")
            for name, value in table.items():
                key = f"{section}.{name}"
                if key == "atmosphere.density":
                    density = value
                    continue
                if key not in SCALAR_INPUTS:
                    known = [k.split(".")[1] for k in SCALAR_INPUTS if k.startswith(section)]
                    extra = ["density"] if section == "atmosphere" else []
                    raise DispersionError(
                        f"{key}: unknown input; known in [{section}]: {', '.join(known + extra)}"
                    )
                inputs[key] = _distribution(key, value)
        limits = data.get("limits", DEFAULT_LIMITS)
        if not isinstance(limits, dict):
            raise DispersionError("limits: expected a table of metric = limit")
        return cls(aero=aero, inputs=inputs, density=density, limits=limits)


def _support(dist):
    if isinstance(dist, Constant):
        return dist.value, dist.value
    return dist.low, dist.high


def _aero_from_dict(table, base_dir) -> AeroDispersion:
    if not isinstance(table, dict):
        raise DispersionError("aero: expected a table")
    allowed = {"std", "mean", "correlation", "bounds", "covariance_from", "source"}
    unknown = set(table) - allowed
    if unknown:
        raise DispersionError(
            f"aero.{sorted(unknown)[0]}: unknown key; expected {', '.join(sorted(allowed))}"
        )
    bounds = table.get("bounds", {})
    if not isinstance(bounds, dict):
        raise DispersionError("aero.bounds: expected a table of name = [low, high]")
    source = table.get("covariance_from")
    if source is not None:
        clash = {"std", "mean", "correlation"} & set(table)
        if clash:
            raise DispersionError(
                f"aero.{sorted(clash)[0]}: not allowed together with aero.covariance_from"
            )
        if not (isinstance(source, str) and source.startswith("identify:")):
            raise DispersionError(
                f"aero.covariance_from: expected 'identify:FILE.json', got {source!r}"
            )
        path = Path(source.removeprefix("identify:"))
        if base_dir is not None and not path.is_absolute():
            path = Path(base_dir) / path
        return AeroDispersion.from_identify_json(path, bounds=bounds)
    kwargs = {"bounds": bounds}
    for key in ("std", "mean"):
        if key in table:
            if not isinstance(table[key], dict):
                raise DispersionError(f"aero.{key}: expected a table of parameter = value")
            kwargs[key] = table[key]
    if "correlation" in table:
        kwargs["correlation"] = table["correlation"]
    if "source" in table:
        kwargs["source"] = str(table["source"])
    elif "std" in table or "mean" in table:
        kwargs["source"] = "dispersion file"
    return AeroDispersion(**kwargs)


def load_dispersions(path) -> Dispersions:
    """Read a dispersion TOML file (see the module notes and ``examples/dispersions.toml``).

    Raises
    ------
    DispersionError
        One line naming the file and the offending key.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise DispersionError(f"{path}: cannot read dispersion file ({exc})") from None
    return Dispersions.from_dict(data, where=str(path), base_dir=path.parent)


def save_dispersions(dispersions: Dispersions, path) -> None:
    """Write ``dispersions`` as TOML that :func:`load_dispersions` reads back equal."""
    import tomli_w

    from ..core.atomicio import atomic_write_text

    atomic_write_text(path, tomli_w.dumps(dispersions.to_dict()))


# --------------------------------------------------------------------------- sampling
@functools.lru_cache(maxsize=1)
def _density_table():
    from ..simulation import standard_density_table

    h, rho = standard_density_table(h_min_ft=0.0)
    return h, rho


@functools.lru_cache(maxsize=1)
def _stretched_height():
    """tau(h) = integral_0^h sqrt(rho(h')/rho0) dh' on the standard-atmosphere grid, ft.

    At constant dynamic pressure V(h) = V0 sqrt(rho0/rho(h)), so the steady-descent time
    from h0 to h is (tau(h0) - tau(h)) / V0, with V0 the sea-level-density speed.
    """
    h, rho = _density_table()
    g = np.sqrt(rho / RHO0_SLUG_FT3)
    tau = np.concatenate([[0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(h))])
    return h, tau


@dataclass
class RunInputs:
    """Inputs of a set of runs, ready for the simulator.

    Attributes
    ----------
    inputs : pandas.DataFrame
        One row per run: ``run_index``, the five aerodynamic parameters, ``aero_redraws``,
        every scalar input (columns of :data:`SCALAR_INPUTS`), ``theta0_rad``,
        ``theta_dot0_rad_s`` and ``duration_bound_s``.
    initial_states : ndarray (n, 6)
        Full-model states at full open: x, z, u, w, theta, theta_dot.
    wind_plane_fps, wind_down_fps : list of ndarray
        Each run's wind tables at 1 Hz from t = 0, long enough for ``duration_bound_s``.
    density : str
    """

    inputs: object
    initial_states: np.ndarray
    wind_plane_fps: list
    wind_down_fps: list
    density: str

    def __len__(self):
        return len(self.inputs)

    def wind(self, i):
        """The :class:`~pendctl.simulation.Wind` of run ``i`` (position in this set)."""
        from ..simulation import Wind

        wx = self.wind_plane_fps[i]
        return Wind(np.arange(wx.size) * WIND_DT_S, wx, self.wind_down_fps[i])

    def params(self, i, base: Parameters) -> Parameters:
        """``base`` with run ``i``'s aerodynamic parameters (and density, if constant)."""
        row = self.inputs.iloc[i]
        changes = {k: float(row[k]) for k in AERO_NAMES}
        if self.density == "constant":
            changes["rho_slug_ft3"] = base.rho_slug_ft3 * float(row["density_scale"])
        return base.replace(**changes)


def _gauss_markov(rng, n, std, tau_s):
    """First-order Gauss-Markov series at WIND_DT_S, stationary standard deviation ``std``."""
    a = math.exp(-WIND_DT_S / tau_s)
    e = rng.standard_normal(n)
    e[0] *= std
    e[1:] *= std * math.sqrt(1.0 - a * a)
    return lfilter([1.0], [1.0, -a], e)


def _steady_descent_speed(params: Parameters, aero: np.ndarray, rho) -> np.ndarray:
    """V = sqrt(2 q / rho) with q from W = n q S C_A(0), per run (aero rows)."""
    ca_zero = axial_coefficient_at_zero(aero[:, 0], aero[:, 1], aero[:, 2])
    q = steady_descent_pressure(params.weight_lbf, params.n_chutes, params.S_ref_ft2, ca_zero)
    return airspeed_from_pressure(q, rho)


def _swing_frequency(params: Parameters, aero: np.ndarray) -> np.ndarray:
    """omega1 = sqrt(k1) of Eq. 14 per run; sqrt(k) where k1 <= 0 (no linear restoring)."""
    mL = params.m_C_slug * params.L_ft
    k = (params.m_C_slug * G_FTPS2 - params.W_C_lbf) / mL
    ca_zero = aero[:, 0] - 0.5 * aero[:, 1] * aero[:, 2]
    c = params.weight_lbf / ca_zero / mL  # n q S / (m_C L) at steady descent
    k1 = k - 0.5 * c * aero[:, 3]
    return np.sqrt(np.where(k1 > 0, k1, k))


def _draw_aero(aero: AeroDispersion, mean, factor, rng):
    lo = np.array([aero.bounds[k][0] for k in AERO_NAMES])
    hi = np.array([aero.bounds[k][1] for k in AERO_NAMES])
    for redraws in range(MAX_REDRAWS):
        x = mean + (factor * rng.standard_normal(5)).sum(axis=1)
        if np.all(x >= lo) and np.all(x <= hi) and x[0] - 0.5 * x[1] * x[2] > 0:
            return x, redraws
    raise DispersionError(
        f"aero.bounds: no draw inside the bounds in {MAX_REDRAWS} tries; widen the bounds"
    )


@parameter_set_argument(optional=True)
def draw_runs(
    dispersions: Dispersions,
    params: Parameters | None,
    seed: int,
    run_indices,
    duration_factor: float = 1.0,
) -> RunInputs:
    """The inputs of runs ``run_indices`` of the study ``(dispersions, params, seed)``.

    Parameters
    ----------
    dispersions : Dispersions
    params : Parameters or None
        Nominal parameter set (Table 1, and the aerodynamic mean unless the dispersion
        gives one); default ``cdt311``.
    seed : int
        Study seed (a non-negative integer).
    run_indices : array_like of int
        Which runs; run i's inputs depend only on (seed, i).
    duration_factor : float
        Multiplies the duration bound (and the wind tables' length) for runs that did
        not reach the ground within it.

    Returns
    -------
    RunInputs
    """
    import pandas as pd

    params = preset("cdt311") if params is None else params
    seed = _check_seed(seed)
    idx = np.asarray(run_indices, dtype=np.int64).reshape(-1)
    n = idx.size
    keys = list(SCALAR_INPUTS)
    U = np.empty((n, len(keys)))
    aero = np.empty((n, 5))
    redraws = np.zeros(n, dtype=np.int64)
    mean, factor = dispersions.aero.mean_vector(params), dispersions.aero.factor()
    for j, i in enumerate(idx):
        U[j] = np.random.default_rng([seed, int(i), 0]).random(len(keys)) + _U_EPS
        aero[j], redraws[j] = _draw_aero(
            dispersions.aero, mean, factor, np.random.default_rng([seed, int(i), 1])
        )
    cols = {"run_index": idx}
    cols.update({k: aero[:, m] for m, k in enumerate(AERO_NAMES)})
    cols["aero_redraws"] = redraws
    for m, key in enumerate(keys):
        cols[SCALAR_INPUTS[key][0]] = dispersions.inputs[key].ppf(U[:, m])
    h0 = cols["release_altitude_ft"]

    # Steady descent: speed at release and the altitude history h_ss(t).
    if dispersions.density == "standard":
        h_tab, rho_tab = _density_table()
        rho_ref = np.full(n, RHO0_SLUG_FT3)
        rho0 = np.interp(h0, h_tab, rho_tab)
        h_grid, tau_grid = _stretched_height()
        tau0 = np.interp(h0, h_grid, tau_grid)
    else:
        rho_ref = rho0 = params.rho_slug_ft3 * cols["density_scale"]
        tau0 = h0
    v_ref = _steady_descent_speed(params, aero, rho_ref)  # speed where tau is measured
    bound = duration_factor * (tau0 / v_ref / DESCENT_SPEED_FACTOR + DESCENT_PAD_S)
    slow = ~(bound <= duration_factor * MAX_DESCENT_S)
    if slow.any():  # bounded work: no parachute descends for hours
        j = int(np.argmax(slow))
        raise DispersionError(
            f"release.altitude_ft: run {int(idx[j])} would descend for {bound[j]:.3g} s "
            f"(steady descent {v_ref[j]:.3g} ft/s at sea level; more than "
            f"{MAX_DESCENT_S:g} s); check the parameter set (weight, area, n_chutes)"
        )
    cols["duration_bound_s"] = bound

    # Swing at full open on the linearised ellipse.
    amp = np.radians(cols["swing_amplitude_deg"])
    phase = np.radians(cols["swing_phase_deg"])
    omega = _swing_frequency(params, aero)
    theta0, theta_dot0 = amp * np.cos(phase), -amp * omega * np.sin(phase)
    cols["theta0_rad"], cols["theta_dot0_rad_s"] = theta0, theta_dot0

    wind_x, wind_z = [], []
    for j, i in enumerate(idx):
        m = int(math.ceil(bound[j] / WIND_DT_S)) + 2
        t = np.arange(m) * WIND_DT_S
        tau = np.maximum(tau0[j] - v_ref[j] * t, 0.0)
        if dispersions.density == "standard":
            h = np.interp(tau, tau_grid, h_grid)
        else:
            h = tau
        mean_wind = cols["wind_surface_fps"][j] + cols["wind_shear_fps_per_kft"][j] * h / 1000.0
        gust = _gauss_markov(
            np.random.default_rng([seed, int(i), 2]),
            m,
            cols["gust_std_fps"][j],
            cols["gust_time_s"][j],
        )
        wind_x.append(mean_wind + gust)
        if cols["vertical_gust_std_fps"][j] > 0:
            wz = _gauss_markov(
                np.random.default_rng([seed, int(i), 3]),
                m,
                cols["vertical_gust_std_fps"][j],
                cols["gust_time_s"][j],
            )
        else:
            wz = np.zeros(m)
        wind_z.append(wz)

    v0 = _steady_descent_speed(params, aero, rho0)
    S0 = np.zeros((n, 6))
    S0[:, 2] = [w[0] for w in wind_x]
    S0[:, 3] = v0 + np.array([w[0] for w in wind_z])
    S0[:, 4], S0[:, 5] = theta0, theta_dot0
    return RunInputs(pd.DataFrame(cols), S0, wind_x, wind_z, dispersions.density)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise DispersionError(f"seed: expected a non-negative integer, got {format_value(seed)}")
    return int(seed)
