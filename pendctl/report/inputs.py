"""What the report is built on: the flights, the holdout and the identification's start.

The report takes a training flight and optionally a holdout flight (flight-data CSVs,
docs/flight-data.md) and a stated start of the identification: a preset name, a parameter
TOML, or ``"database"`` (Eqs. 5-6 fitted to the aerodynamic database by
:func:`database_start`). Without a flight it is built on the built-in synthetic stand-ins of
CDT 3-11 (training) and CDT 3-12 (holdout), which the ``cdt311`` parameters generated; the
default start is the database, so the identification does not start from that truth.

The system parameters (Table 1) of the identification are the start set with the training
flight's sidecar applied over it; its five aerodynamic parameters are the start values.

Examples
--------
>>> start = database_start()
>>> round(start.alpha_o, 3), start.name
(0.387, 'database')
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..params import AERO_NAMES, PRESETS, Parameters, load_toml, preset

__all__ = [
    "DATABASE_FIT_ALPHA_RAD",
    "DEMO_FLIGHTS",
    "ReportInputs",
    "database_start",
    "resolve_start",
]

#: The built-in flights of the demonstration build: (training, holdout).
DEMO_FLIGHTS = ("cdt311", "cdt312")
#: Half-width of the angle-of-attack range of the database fit, rad.
DATABASE_FIT_ALPHA_RAD = 0.6


def database_start(database=None, base: Parameters | None = None) -> Parameters:
    """Start values of Theta from an aerodynamic database: Eqs. 5-6 fitted by least squares.

    On ``|alpha| <= DATABASE_FIT_ALPHA_RAD``, C_N = c3 alpha^3 + c1 alpha gives
    ``alpha_o = sqrt(-c1 / c3)`` and ``CN_alpha = -2 c1`` (Eq. 6), C_A = d0 + d2 alpha^2
    gives ``CA_alpha = 2 alpha_o d2`` and ``CA0 = d0 + CA_alpha alpha_o / 2`` (Eq. 5), and
    ``CN_alphadot`` is the mean of the database's C_Nadot on the range.

    Parameters
    ----------
    database : TabulatedAero, optional
        Default :func:`pendctl.aero.example_database`.
    base : Parameters, optional
        System parameters (Table 1); default ``cdt311``.

    Returns
    -------
    Parameters
        ``base`` with the fitted aerodynamic parameters, named ``"database"``.
    """
    from ..aero import example_database

    database = example_database() if database is None else database
    base = preset("cdt311") if base is None else base
    a = database.alpha_rad
    keep = np.abs(a) <= DATABASE_FIT_ALPHA_RAD
    a = a[keep]
    c3, c1 = np.linalg.lstsq(np.column_stack([a**3, a]), database.CN_table[keep], rcond=None)[0]
    if not (c3 > 0.0 and c1 < 0.0):
        raise ValueError(
            "database: its C_N has no stable trims within "
            f"+/-{DATABASE_FIT_ALPHA_RAD:g} rad, so Eq. 6 cannot be fitted to it"
        )
    alpha_o = float(np.sqrt(-c1 / c3))
    design = np.column_stack([np.ones_like(a), a**2])
    d0, d2 = np.linalg.lstsq(design, database.CA_table[keep], rcond=None)[0]
    CA_alpha = float(2.0 * alpha_o * d2)
    values = {
        "CA0": float(d0 + 0.5 * CA_alpha * alpha_o),
        "CA_alpha": CA_alpha,
        "alpha_o": alpha_o,
        "CN_alpha": float(-2.0 * c1),
        "CN_alphadot": float(np.mean(database.CNadot_table[keep])),
    }
    return base.replace(name="database", **values)


def resolve_start(spec: str) -> tuple[Parameters, str]:
    """The start parameter set of ``spec`` and a sentence saying where it comes from.

    ``spec`` is ``"database"``, a preset name or the path of a parameter TOML.
    """
    if spec == "database":
        return database_start(), (
            "the aerodynamic database (pendctl.aero.example_database): Eqs. 5-6 fitted by "
            f"least squares on |α| ≤ {DATABASE_FIT_ALPHA_RAD:g} rad, C_Nα̇ its mean there"
        )
    if spec in PRESETS:
        return preset(spec), f"the preset {spec}"
    path = Path(spec)
    if path.suffix != ".toml":
        raise ValueError(
            f"start: expected 'database', a preset ({', '.join(PRESETS)}) or a .toml file, "
            f"got {spec!r}"
        )
    if not path.is_file():
        raise ValueError(f"{path}: parameter file not found")
    return load_toml(path), f"the parameter file {path.name}"


def _digest(path: Path) -> str:
    """SHA-256 of a flight CSV and its sidecar (both shape the flight)."""
    h = hashlib.sha256(path.read_bytes())
    sidecar = path.with_suffix(".toml")
    if sidecar.is_file():
        h.update(sidecar.read_bytes())
    return h.hexdigest()


@dataclass(frozen=True)
class ReportInputs:
    """The flights and the start of a report build.

    Attributes
    ----------
    flight : str or None
        Training flight CSV; None builds on the synthetic CDT 3-11 stand-in.
    holdout : str or None
        Holdout flight CSV; None with no ``flight`` means the CDT 3-12 stand-in, None with
        a ``flight`` means no holdout (the prediction and the diagnosis say so).
    start : str
        Start of the identification: ``"database"``, a preset name or a TOML path.
    """

    flight: str | None = None
    holdout: str | None = None
    start: str = "database"

    def __post_init__(self):
        if self.holdout is not None and self.flight is None:
            raise ValueError("holdout: a holdout flight needs a training flight")
        for label in ("flight", "holdout"):
            path = getattr(self, label)
            if path is not None and not Path(path).is_file():
                raise ValueError(f"{path}: {label} file not found")
        resolve_start(self.start)  # a bad start is refused before anything is computed

    @property
    def demo(self) -> bool:
        """True when the report is built on the built-in stand-ins."""
        return self.flight is None

    def start_parameters(self) -> tuple[Parameters, str]:
        """:func:`resolve_start` of ``start``."""
        return resolve_start(self.start)

    def key(self) -> dict:
        """The cache-key part of the inputs: file contents (not names) and the start."""
        start, _ = self.start_parameters()
        return {
            "flight": "demo" if self.flight is None else _digest(Path(self.flight)),
            "holdout": None if self.holdout is None else _digest(Path(self.holdout)),
            "start": start.to_dict(),
        }

    def load(self) -> tuple:
        """(training, holdout or None) as FlightData."""
        if self.demo:
            from ..synthetic import synthetic_flight

            return tuple(synthetic_flight(name) for name in DEMO_FLIGHTS)
        from ..flightdata import read_flight

        train = read_flight(self.flight)
        holdout = None if self.holdout is None else read_flight(self.holdout)
        for record in (train, holdout):
            if record is not None and record.kind != "parachute":
                raise ValueError(
                    f"{record.name}: the report needs a parachute flight (theta, the "
                    "air-relative velocities and the wind); this record has theta only"
                )
        return train, holdout


def reference_values(flight) -> dict | None:
    """The aerodynamic parameters a flight's sidecar records (a simulated flight's truth).

    None when the sidecar gives none of them: a real flight has no truth to compare with.
    """
    recorded = {n: float(flight.params[n]) for n in AERO_NAMES if n in flight.params}
    return recorded or None
