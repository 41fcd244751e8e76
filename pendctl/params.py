"""Parameter sets of the planar dumbbell model (Tables 1 and 2), presets and TOML I/O.

Units are carried in the names (ft, slug, lbf, s, rad), following the pinned
conventions. The five aerodynamic parameters of Table 2 are dimensionless or
per-radian and keep the paper's short names.

Examples
--------
>>> import pendctl
>>> p = pendctl.preset("cdt311")
>>> round(p.R_C_ft, 1)
121.0
>>> p2 = p.replace(CN_alpha=0.3)
>>> p2.CN_alpha
0.3
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .core.validation import require_finite, require_number, require_positive
from .model.formulas import (
    airspeed_from_pressure,
    axial_coefficient_at_zero,
    steady_descent_pressure,
)

__all__ = [
    "G_FTPS2",
    "RHO0_SLUG_FT3",
    "AERO_NAMES",
    "TABLE1_NAMES",
    "PARAM_NAMES",
    "DEFAULT_BOUNDS",
    "PHYSICAL_RANGES",
    "Parameters",
    "ParameterError",
    "preset",
    "PRESETS",
    "as_parameters",
    "parameter_set_argument",
    "load_toml",
    "save_toml",
]

#: Gravitational acceleration, ft/s^2 (docs/conventions.md).
G_FTPS2 = 32.174
#: Sea-level standard density, slug/ft^3 (docs/conventions.md).
RHO0_SLUG_FT3 = 0.0023769

#: Table 2: the parameters the output-error method estimates (Eq. 7 order).
AERO_NAMES = ("CA0", "CA_alpha", "alpha_o", "CN_alpha", "CN_alphadot")
#: Table 1 and the environment.
TABLE1_NAMES = (
    "S_ref_ft2",
    "L_ft",
    "W_L_lbf",
    "W_C_lbf",
    "m_C_slug",
    "R_L_ft",
    "n_chutes",
    "rho_slug_ft3",
)
PARAM_NAMES = TABLE1_NAMES + AERO_NAMES

#: Physical bounds (low, high) of the parameters the identification may free: the
#: Table 2 aerodynamic parameters and the initial state of a flight (theta0_rad,
#: theta_dot0_rad_s, u_air0_fps, w_air0_fps). The output-error estimator projects its
#: steps onto them; Monte Carlo dispersions are truncated to the aerodynamic ones.
DEFAULT_BOUNDS = {
    # C_A(0): a canopy always makes drag, and no bluff body reaches C_A of 3.
    "CA0": (0.05, 3.0),
    # dC_A/dalpha (1/rad): C_A may change by at most its own order over a ~1 rad swing.
    "CA_alpha": (-3.0, 3.0),
    # alpha_o (rad): the stable trims sit off the axis (> 1 deg) and below ~70 deg.
    "alpha_o": (0.02, 1.2),
    # C_N slope at the trims (1/rad): statically stable there, below thin-aerofoil 2 pi.
    "CN_alpha": (0.005, 5.0),
    # C_Nadot (1/(rad/s)): unsteady term of either sign, at most ~10x the static slope.
    "CN_alphadot": (-10.0, 10.0),
    # theta at the first sample (rad): the capsule hangs below the canopies (|theta| < 86 deg).
    "theta0_rad": (-1.5, 1.5),
    # theta_dot at the first sample (rad/s): well above any swing of a ~0.5 rad/s pendulum.
    "theta_dot0_rad_s": (-1.5, 1.5),
    # horizontal CM speed relative to the air (ft/s): below the descent speed scale.
    "u_air0_fps": (-150.0, 150.0),
    # vertical CM speed relative to the air (ft/s): descending, below free-fall speeds.
    "w_air0_fps": (0.5, 300.0),
}


#: Accepted range (low, high) of every parameter: far outside any parachute system is
#: refused up front (a 1e308 ft riser or a 1e-308 slug/ft^3 atmosphere only makes the
#: integration overflow or stall). Each range is wide (decades beyond the paper's
#: cluster) and contains the identification bounds of :data:`DEFAULT_BOUNDS`.
PHYSICAL_RANGES = {
    # one canopy: from a 1-ft^2 pilot chute to ten times the largest ever flown.
    "S_ref_ft2": (0.1, 1.0e6),
    # canopy to payload: from a small drogue's risers to a few thousand ft.
    "L_ft": (0.5, 1.0e4),
    # payload: from a sensor package to ten times the heaviest airdrop.
    "W_L_lbf": (1.0e-3, 1.0e7),
    "W_C_lbf": (1.0e-4, 1.0e6),
    # canopy mass with entrapped air.
    "m_C_slug": (1.0e-6, 1.0e6),
    "R_L_ft": (0.0, 1.0e4),
    # clusters of one to a few dozen canopies.
    "n_chutes": (1, 50),
    # air: from the thin air of 60 km (or Mars) to 40 times sea level.
    "rho_slug_ft3": (1.0e-7, 0.1),
    "CA0": (0.01, 10.0),
    "CA_alpha": (-10.0, 10.0),
    # alpha_o: strictly between 0 and 90 deg.
    "alpha_o": (0.0, 1.5),
    "CN_alpha": (-20.0, 20.0),
    "CN_alphadot": (-50.0, 50.0),
}

_UNITS = {
    "S_ref_ft2": " ft^2",
    "L_ft": " ft",
    "W_L_lbf": " lbf",
    "W_C_lbf": " lbf",
    "m_C_slug": " slug",
    "R_L_ft": " ft",
    "rho_slug_ft3": " slug/ft^3",
    "CA_alpha": " 1/rad",
    "alpha_o": " rad",
    "CN_alpha": " 1/rad",
    "CN_alphadot": " 1/(rad/s)",
}


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter."""


@dataclass(frozen=True)
class Parameters:
    """Validated parameter set of the planar dumbbell model.

    Attributes
    ----------
    S_ref_ft2 : float
        Reference area of a single canopy, ft^2.
    L_ft : float
        Canopy-to-capsule distance, ft.
    W_L_lbf : float
        Capsule weight, lbf.
    W_C_lbf : float
        Dry weight of the canopies, lbf.
    m_C_slug : float
        Mass of the canopies including entrapped air, slug.
    R_L_ft : float
        Distance from the system centre of mass to the capsule, ft (Table 1).
    n_chutes : int
        Number of canopies (2 for the paper's cluster).
    rho_slug_ft3 : float
        Air density for the constant-density model, slug/ft^3.
    CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot : float
        Aerodynamic parameters of Eqs. 5 and 6 and the unsteady term (Table 2);
        ``CA_alpha`` and ``CN_alpha`` in 1/rad, ``alpha_o`` in rad,
        ``CN_alphadot`` in 1/(rad/s).
    name : str
        Label (preset name or file stem); not a physical parameter.
    """

    S_ref_ft2: float = 10563.0
    L_ft: float = 235.0
    W_L_lbf: float = 21906.0
    W_C_lbf: float = 656.0
    m_C_slug: float = 614.0
    R_L_ft: float = 114.0
    n_chutes: int = 2
    rho_slug_ft3: float = RHO0_SLUG_FT3
    CA0: float = 0.8
    CA_alpha: float = -0.2
    alpha_o: float = 0.3
    CN_alpha: float = 0.4
    CN_alphadot: float = 1.5
    name: str = field(default="custom", compare=False)

    def __post_init__(self):
        for key in PARAM_NAMES:
            value = getattr(self, key)
            require_number(f"parameter {key}", value, error=ParameterError)
            require_finite(f"parameter {key}", value, error=ParameterError)
            if key == "n_chutes" and not float(value).is_integer():
                raise ParameterError(
                    f"parameter n_chutes: expected a whole number of canopies, got {value!r}"
                )
            object.__setattr__(self, key, int(value) if key == "n_chutes" else float(value))
        for key in (
            "S_ref_ft2",
            "L_ft",
            "W_L_lbf",
            "W_C_lbf",
            "m_C_slug",
            "R_L_ft",
            "rho_slug_ft3",
        ):
            require_positive(f"parameter {key}", getattr(self, key), error=ParameterError)
        if self.R_L_ft >= self.L_ft:
            raise ParameterError(
                f"parameter R_L_ft: must be < L_ft = {self.L_ft!r}, got {self.R_L_ft!r}"
            )
        if self.alpha_o <= 0.0:
            raise ParameterError(f"parameter alpha_o: must be > 0 rad, got {self.alpha_o!r}")
        if self.n_chutes < 1:
            raise ParameterError(f"parameter n_chutes: must be >= 1, got {self.n_chutes!r}")
        for key in PARAM_NAMES:
            _check_range(key, getattr(self, key))
        if self.CA0 - 0.5 * self.CA_alpha * self.alpha_o <= 0.0:
            raise ParameterError(
                "parameter CA0: the axial coefficient at alpha = 0, "
                "CA0 - CA_alpha*alpha_o/2, must be > 0 for a steady descent"
            )

    # ----------------------------------------------------------------- derived
    @property
    def m_L_slug(self) -> float:
        """Capsule mass m_L = W_L / g, slug."""
        return self.W_L_lbf / G_FTPS2

    @property
    def mass_slug(self) -> float:
        """Total mass m_C + m_L, slug."""
        return self.m_C_slug + self.m_L_slug

    @property
    def R_C_ft(self) -> float:
        """Distance from the system centre of mass to the canopies, R_C = L - R_L, ft."""
        return self.L_ft - self.R_L_ft

    @property
    def weight_lbf(self) -> float:
        """Total weight W_C + W_L, lbf (entrapped air has mass but no weight)."""
        return self.W_C_lbf + self.W_L_lbf

    @property
    def CA_at_zero(self) -> float:
        """C_A(alpha = 0) = CA0 - CA_alpha * alpha_o / 2 (Eq. 5)."""
        return axial_coefficient_at_zero(self.CA0, self.CA_alpha, self.alpha_o)

    @property
    def q_ss_psf(self) -> float:
        """Steady-descent dynamic pressure from W_C + W_L = n q S C_A(0), lbf/ft^2."""
        return steady_descent_pressure(
            self.weight_lbf, self.n_chutes, self.S_ref_ft2, self.CA_at_zero
        )

    @property
    def V_ss_fps(self) -> float:
        """Steady-descent airspeed at ``rho_slug_ft3``, ft/s."""
        return float(airspeed_from_pressure(self.q_ss_psf, self.rho_slug_ft3))

    @property
    def R_L_from_masses_ft(self) -> float:
        """R_L that the particle masses imply, m_C L / (m_C + m_L), ft (erratum E1)."""
        return self.m_C_slug * self.L_ft / self.mass_slug

    # ------------------------------------------------------------------ access
    def replace(self, **changes) -> Parameters:
        """Return a copy with some parameters changed (validated again)."""
        unknown = set(changes) - set(PARAM_NAMES) - {"name"}
        if unknown:
            raise ParameterError(
                f"parameter {sorted(unknown)[0]}: unknown name; known: {', '.join(PARAM_NAMES)}"
            )
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """Plain dict of the physical parameters (names as in docs/cli.md)."""
        return {key: getattr(self, key) for key in PARAM_NAMES}

    @classmethod
    def from_dict(cls, values: dict, name: str = "custom", base: Parameters | None = None):
        """Build from a dict; missing keys come from ``base`` (default: ``cdt311``)."""
        base = preset("cdt311") if base is None else base
        return base.replace(name=name, **values)

    def aero_vector(self) -> np.ndarray:
        """Theta of Eq. 7 as an array, in ``AERO_NAMES`` order."""
        return np.array([getattr(self, k) for k in AERO_NAMES])

    def with_aero_vector(self, theta) -> Parameters:
        """Copy with the five aerodynamic parameters taken from ``theta``."""
        return self.replace(**dict(zip(AERO_NAMES, map(float, theta), strict=True)))

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={getattr(self, k)!r}" for k in PARAM_NAMES)
        return f"Parameters(name={self.name!r}, {body})"


def _check_range(key: str, value) -> None:
    """Refuse a value outside :data:`PHYSICAL_RANGES`, naming the range."""
    low, high = PHYSICAL_RANGES[key]
    # Positive quantities exclude their lower end; the rest include both ends.
    closed = low < 0.0 or key == "n_chutes"
    if not (low <= value <= high if closed else low < value <= high):
        unit = _UNITS.get(key, "")
        interval = f"{'[' if closed else '('}{low:g}, {high:g}]"
        raise ParameterError(
            f"parameter {key}: {value:g}{unit} is outside any parachute system; "
            f"accepted range {interval}{unit} (docs/cli.md, Parameter options)"
        )


def _cdt311() -> Parameters:
    return Parameters(name="cdt311")


def _stable() -> Parameters:
    return Parameters(name="stable", alpha_o=0.1)


def _three_chute() -> Parameters:
    base = Parameters()
    return Parameters(
        name="three_chute",
        n_chutes=3,
        W_C_lbf=base.W_C_lbf * 1.5,
        m_C_slug=base.m_C_slug * 1.5,
    )


PRESETS = {"cdt311": _cdt311, "stable": _stable, "three_chute": _three_chute}


def preset(name: str) -> Parameters:
    """Return a named parameter set: ``cdt311``, ``stable`` or ``three_chute``.

    Examples
    --------
    >>> preset("stable").alpha_o
    0.1
    """
    try:
        return PRESETS[name]()
    except KeyError:
        raise ParameterError(
            f"unknown preset {name!r}; choose one of: {', '.join(PRESETS)}"
        ) from None


def as_parameters(params, name: str = "params") -> Parameters:
    """A parameter set from a Parameters object, a preset name or a TOML file path.

    Every public function that takes a parameter set accepts these three forms.

    Examples
    --------
    >>> as_parameters("stable") == preset("stable")
    True
    """
    if isinstance(params, Parameters):
        return params
    if isinstance(params, (str, Path)):
        if str(params).endswith(".toml"):
            return load_toml(params)
        if isinstance(params, str):
            return preset(params)
    raise ParameterError(
        f"{name}: expected a Parameters object, a preset name ({', '.join(PRESETS)}) or a "
        f"TOML file, got {type(params).__name__}"
    )


def parameter_set_argument(argument: str = "params", optional: bool = False):
    """Decorator: the argument ``argument`` takes any form :func:`as_parameters` accepts.

    The wrapped function receives a :class:`Parameters`; with ``optional``, None passes
    through. The wrapper carries ``parameter_set_argument = argument``, which the API test
    uses to check that every public entry point with a parameter set accepts a preset name.

    Examples
    --------
    >>> @parameter_set_argument()
    ... def mass(params):
    ...     return params.mass_slug
    >>> mass("cdt311") == mass(preset("cdt311"))
    True
    """

    def decorate(func):
        names = list(inspect.signature(func).parameters)
        position = names.index(argument)

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            if len(args) > position:
                value = args[position]
                if not (optional and value is None):
                    args = (
                        args[:position] + (as_parameters(value, argument),) + args[position + 1 :]
                    )
            elif argument in kwargs and not (optional and kwargs[argument] is None):
                kwargs[argument] = as_parameters(kwargs[argument], argument)
            return func(*args, **kwargs)

        wrapper.parameter_set_argument = argument
        return wrapper

    return decorate


def load_toml(path) -> Parameters:
    """Read a parameter set from TOML.

    The file may hold ``preset = "cdt311"`` (the base, default ``cdt311``),
    ``name``, and the parameters either at top level or in a ``[params]`` table (not
    both for the same key). It must be UTF-8 (a byte-order mark is accepted). Every
    error names the file and the key.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cl.toml"
    >>> _ = p.write_text('CA0 = 0.7\\n[params]\\nCA0 = 0.9\\n')
    >>> load_toml(p)
    Traceback (most recent call last):
    ...
    pendctl.params.ParameterError: ...cl.toml: key 'CA0' is given both at top level and in [params]
    """
    path = Path(path)
    data = _read_toml_table(path)
    base_name = data.pop("preset", "cdt311")
    if not isinstance(base_name, str):
        raise ParameterError(
            f"{path}: key 'preset': expected a preset name ({', '.join(PRESETS)}), "
            f"got {type(base_name).__name__} {base_name!r}"
        )
    name = data.pop("name", path.stem)
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{path}: key 'name': expected a non-empty string, got {name!r}")
    table = data.pop("params", {})
    if not isinstance(table, dict):
        raise ParameterError(
            f"{path}: key 'params': expected a table ([params]), got {type(table).__name__}"
        )
    both = sorted(set(table) & set(data))
    if both:
        raise ParameterError(f"{path}: key '{both[0]}' is given both at top level and in [params]")
    values = {**table, **data}
    for key, value in values.items():
        if isinstance(value, dict):
            raise ParameterError(f"{path}: key '{key}': unknown table; parameters go in [params]")
    try:
        return Parameters.from_dict(values, name=name, base=preset(base_name))
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None


def _read_toml_table(path: Path) -> dict:
    """The parsed TOML of ``path``; one-line errors naming the file (and line for bad bytes)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ParameterError(
            f"{path}: cannot read parameter file ({exc.strerror or type(exc).__name__})"
        ) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ParameterError(
            f"{path}: line {line}: not UTF-8 text (byte 0x{raw[exc.start]:02x}); "
            "save the parameter file as UTF-8"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from None


def save_toml(params: Parameters, path) -> None:
    """Write ``params`` to a TOML file that :func:`load_toml` reads back exactly."""
    import tomli_w

    Path(path).write_text(tomli_w.dumps({"name": params.name, "params": params.to_dict()}))
