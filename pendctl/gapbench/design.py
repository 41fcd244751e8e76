"""The free choices of a sealed case that a real flight test makes for itself
(:class:`CaseDesign`), and their random draw (:func:`random_design`).

A diagnosis that is right only on its own generator's choices is tuned to that
generator. :func:`random_design` therefore draws, per case, everything that a record from
another simulator or another rig would do differently:

- the vehicle (``cdt311`` or ``three_chute``), its five aerodynamic parameters within
  +/- 20 % and its masses and lengths within +/- 20 % (the masses and lengths are told
  to the diagnosis, as a user weighs and measures the vehicle; the aerodynamics are not);
- the sampling rate (10-50 Hz) and the two record lengths (120-900 s, log-uniform);
- the measurement noise: spectrum (white, first-order Gauss-Markov, the critically
  damped second order), correlation time 0.2-3 s (log-uniform), and per channel the
  white and coloured levels within a factor of 2 of the recipe's;
- the gust spectrum (first-order Gauss-Markov or the two-pole Dryden form).

The effect's own signs (bias, drift, which sensor chain lags, yaw) are drawn by
:mod:`.effects`; winds, altitude and the initial state per flight by :mod:`.cases`.

Examples
--------
>>> import numpy as np
>>> d = random_design(np.random.default_rng(4))
>>> d.vehicle in VEHICLES, 120.0 <= d.train_duration_s <= 900.0, 10.0 <= 1 / d.dt_s <= 50.0
(True, True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "VEHICLES",
    "SAMPLE_RATES_HZ",
    "NOISE_SPECTRA",
    "GUST_SPECTRA",
    "RANDOM_SPREAD",
    "CaseDesign",
    "random_design",
]

#: Vehicle presets a randomised case flies.
VEHICLES = ("cdt311", "three_chute")
#: Sampling rates a randomised case is recorded at, Hz.
SAMPLE_RATES_HZ = (10.0, 12.5, 20.0, 25.0, 50.0)
#: Measurement-noise spectra (:func:`pendctl.synthetic.colored_noise`).
NOISE_SPECTRA = ("white", "gauss_markov", "second_order")
#: Gust spectra.
GUST_SPECTRA = ("gauss_markov", "dryden")
#: Half-width of the uniform draw of a randomised vehicle's parameters (+/- 20 %).
RANDOM_SPREAD = 0.2
_LENGTHS_S = (120.0, 900.0)
_NOISE_TIMES_S = (0.2, 3.0)
_LEVEL_FACTOR = 2.0


@dataclass(frozen=True)
class CaseDesign:
    """The free choices behind one sealed case (see the module notes).

    Attributes
    ----------
    vehicle : str
        Preset the vehicle varies from.
    aero_spread, table1_spread : float
        Half-widths of the uniform relative draws of the aerodynamic parameters and of
        the masses and lengths (``S_ref_ft2``, ``L_ft``, ``R_L_ft``, ``W_L_lbf``, and
        ``W_C_lbf`` with ``m_C_slug`` by one factor).
    dt_s : float
        Sample interval of both records, s.
    train_duration_s, holdout_duration_s : float or None
        Record lengths, s (None: those :func:`~.cases.make_case` is given).
    noise_spectrum : str
        Spectrum of the coloured noise.
    noise_time_s : float
        Its correlation time (two-pole spectra: the time scale tau), s.
    white_scale, colored_scale : tuple of 3 float
        Factors on the recipe's white and coloured levels of theta, V_n3,air, V_lat,air.
    gust_spectrum : str
        Spectrum of the horizontal gusts.
    """

    vehicle: str = "cdt311"
    aero_spread: float = 0.1
    table1_spread: float = 0.0
    dt_s: float = 0.1
    train_duration_s: float | None = None
    holdout_duration_s: float | None = None
    noise_spectrum: str = "gauss_markov"
    noise_time_s: float = 2.0
    white_scale: tuple = (1.0, 1.0, 1.0)
    colored_scale: tuple = (1.0, 1.0, 1.0)
    gust_spectrum: str = "gauss_markov"

    def summary(self) -> dict:
        """The design as flat JSON-safe values (the gapbench row's ``design``)."""
        return {
            "vehicle": self.vehicle,
            "sample_rate_hz": round(1.0 / self.dt_s, 6),
            "train_duration_s": self.train_duration_s,
            "holdout_duration_s": self.holdout_duration_s,
            "noise_spectrum": self.noise_spectrum,
            "noise_time_s": self.noise_time_s,
            "gust_spectrum": self.gust_spectrum,
        }


def random_design(rng) -> CaseDesign:
    """Draw a :class:`CaseDesign` (the module notes give the ranges)."""
    lo, hi = (math.log(x) for x in _LENGTHS_S)
    tlo, thi = (math.log(x) for x in _NOISE_TIMES_S)
    k = math.log(_LEVEL_FACTOR)
    return CaseDesign(
        vehicle=str(rng.choice(VEHICLES)),
        aero_spread=RANDOM_SPREAD,
        table1_spread=RANDOM_SPREAD,
        dt_s=1.0 / float(rng.choice(SAMPLE_RATES_HZ)),
        train_duration_s=round(math.exp(rng.uniform(lo, hi)), 1),
        holdout_duration_s=round(math.exp(rng.uniform(lo, hi)), 1),
        noise_spectrum=str(rng.choice(NOISE_SPECTRA)),
        noise_time_s=round(math.exp(rng.uniform(tlo, thi)), 3),
        white_scale=tuple(float(x) for x in np.exp(rng.uniform(-k, k, 3))),
        colored_scale=tuple(float(x) for x in np.exp(rng.uniform(-k, k, 3))),
        gust_spectrum=str(rng.choice(GUST_SPECTRA)),
    )
