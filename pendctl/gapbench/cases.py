"""Sealed diagnosis cases: a training and a holdout truth flight of one vehicle carrying one
hidden effect, or two at once (:func:`make_case`), the answer kept apart in a
:class:`TruthCase`.

By default the vehicle is ``cdt311`` with its five aerodynamic parameters varied by up to
:data:`VEHICLE_SPREAD`, recorded at 10 Hz; the two flights differ in winds, initial state,
altitude and noise. A :class:`~.design.CaseDesign` (drawn by
:func:`~.design.random_design`) changes every other free choice: vehicle, masses and
lengths, sampling, record lengths, noise and gust spectra.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..flightdata import FlightData, resolve_wind_to_plane
from ..params import AERO_NAMES, Parameters, preset
from ..simulation import Wind
from ..synthetic import FlightRecipe, wind_north_east
from .design import CaseDesign
from .effects import EFFECTS, _check_magnitude
from .truth import TruthRun, simulate_truth

__all__ = ["VEHICLE_SPREAD", "TruthCase", "make_case"]

#: A sealed case's vehicle: each aerodynamic parameter of ``cdt311`` times a factor drawn
#: uniformly in 1 +/- VEHICLE_SPREAD.
VEHICLE_SPREAD = 0.1


@dataclass(eq=False)
class TruthCase:
    """A sealed diagnosis case: two flights of one vehicle with one effect, and the answer.

    Attributes
    ----------
    effect : str
        ``"none"``, a name of :data:`EFFECTS` or a pair ``"a+b"`` of them (the answer).
    magnitude : float or tuple of float
        Its magnitude in [0, 1] (the answer; 0 for ``"none"``; one per member for a pair).
    seed : int
    train, holdout : FlightData
        The records handed to the diagnosis (no trace of the answer).
    params : Parameters
        Truth baseline parameters (the vehicle with its parameters varied).
    known_params : Parameters
        What a user knows of the vehicle: the truth's masses and lengths, the preset's
        nominal aerodynamic parameters (the start values of a diagnosis).
    design : CaseDesign
        The free choices behind the case (vehicle, sampling, lengths, noise, gusts).
    settings : dict
        Physical settings of the effect, shared by both flights (empty for ``"none"``).
    train_run, holdout_run : TruthRun
        Everything behind the records.
    """

    effect: str
    magnitude: float
    seed: int
    train: FlightData
    holdout: FlightData
    params: Parameters
    settings: dict
    train_run: TruthRun = field(repr=False)
    holdout_run: TruthRun = field(repr=False)
    known_params: Parameters | None = field(default=None, repr=False)
    design: CaseDesign = field(default_factory=CaseDesign, repr=False)

    @property
    def answer(self) -> tuple:
        """``(effect, magnitude)``."""
        return self.effect, self.magnitude

    @property
    def sensor_noise(self) -> dict:
        """What a user's sensor datasheets give: each channel's noise standard deviation
        (white and coloured parts together), in the channel's units."""
        return sensor_noise(self.design)

    def __repr__(self) -> str:
        return (
            f"TruthCase(effect={self.effect!r}, magnitude={self.magnitude:g}, seed={self.seed}, "
            f"train={self.train.n_samples} samples, holdout={self.holdout.n_samples} samples)"
        )


#: The recorded channels, in the record's order.
_CHANNELS = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")


def sensor_noise(design: CaseDesign) -> dict:
    """The noise standard deviation of each recorded channel under ``design``: its white
    and coloured levels (:func:`_noise_levels`) added in power."""
    white, colored = _noise_levels(design)
    return {k: math.hypot(white[k], colored[k]) for k in _CHANNELS}


def _noise_levels(design: CaseDesign) -> tuple[dict, dict]:
    """The white and coloured noise levels of each recorded channel: the synthetic
    recipe's times the design's factors."""
    levels = FlightRecipe(name="levels", seed=0)
    white = dict(zip(_CHANNELS, design.white_scale, strict=True))
    colored = dict(zip(_CHANNELS, design.colored_scale, strict=True))
    return (
        {k: levels.noise_std[k] * f for k, f in white.items()},
        {k: levels.colored_std[k] * f for k, f in colored.items()},
    )


def _flight_recipe(rng, name, seed, duration_s, design: CaseDesign) -> FlightRecipe:
    """A seed-derived variation of the synthetic-flight wind recipe, with the design's
    sampling, noise and gust spectra."""
    white, colored = _noise_levels(design)
    return FlightRecipe(
        name=name,
        seed=seed,
        duration_s=float(duration_s),
        dt_s=float(design.dt_s),
        theta0_deg=float(rng.uniform(5.0, 18.0)),
        altitude0_ft=float(rng.uniform(12000.0, 25000.0)),
        plane_azimuth_deg=float(rng.uniform(0.0, 360.0)),
        wind_toward_deg=float(rng.uniform(0.0, 360.0)),
        mean_speed_fps=(float(rng.uniform(14.0, 28.0)), float(rng.uniform(6.0, 14.0))),
        turn_deg=float(rng.uniform(-30.0, 30.0)),
        gust_std_fps=float(rng.uniform(1.5, 4.0)),
        gust_time_s=float(rng.uniform(8.0, 25.0)),
        noise_std=white,
        colored_std=colored,
        noise_time_s=float(design.noise_time_s),
        noise_spectrum=design.noise_spectrum,
        gust_spectrum=design.gust_spectrum,
    )


def _case_flight(params, effects, flight_seq, name, duration_s, design):
    wind_seq, state_seq, sim_seq = flight_seq.spawn(3)
    sim_seed = int(sim_seq.generate_state(1)[0])
    rng = np.random.default_rng(state_seq)
    recipe = _flight_recipe(rng, name, sim_seed, duration_s, design)
    wind_t = np.arange(0.0, math.ceil(duration_s) + 1.0, 1.0)
    north, east = wind_north_east(recipe, np.random.default_rng(wind_seq), wind_t)
    plane, perp = resolve_wind_to_plane(north, east, recipe.plane_azimuth_deg)
    wind = Wind(wind_t, plane, np.zeros_like(plane))
    theta0 = math.radians(recipe.theta0_deg) * float(rng.choice((-1.0, 1.0)))
    initial = [
        0.0,
        0.0,
        float(plane[0]) + rng.uniform(-3.0, 3.0),
        params.V_ss_fps * rng.uniform(0.98, 1.02),
        theta0,
        rng.uniform(-0.04, 0.04),
    ]
    run = simulate_truth(
        params, effects, wind, initial, duration_s, design.dt_s, sim_seed,
        altitude0_ft=recipe.altitude0_ft, wind_perp_fps=perp, noise=recipe,
    )  # fmt: skip
    return run, run.to_flight(name)


def make_case(
    effect,
    magnitude: float,
    seed: int,
    duration_s: float = 300.0,
    holdout_duration_s: float = 300.0,
    *,
    dt_s: float = 0.1,
    name: str = "case",
    design: CaseDesign | None = None,
) -> TruthCase:
    """Make a sealed diagnosis case: a training and a holdout flight with one effect.

    Parameters
    ----------
    effect : str or None
        A name of :data:`EFFECTS`, a pair ``"a+b"`` of two of them (both on at once), or
        None / ``"none"`` for a flight without effect.
    magnitude : float or pair of float
        In [0, 1] (ignored for no effect); a pair takes one for both members or one each.
    seed : int
        Everything follows from it: the vehicle's aerodynamic parameters (``cdt311``
        varied uniformly by up to +/- :data:`VEHICLE_SPREAD`), the effect's random
        signs, and per flight the winds (the synthetic recipe with seed-varied mean
        speed, direction, shear and gusts), the initial state, the altitude
        (12,000-25,000 ft), the effect's realisation and the noise.
    duration_s, holdout_duration_s : float
        Lengths of the two records, s.
    dt_s : float
        Sample interval (10 Hz).
    name : str
        The flights are named ``{name}_train`` and ``{name}_holdout``.
    design : CaseDesign, optional
        The other free choices (:mod:`.design`): vehicle and the spreads of its
        parameters, sampling (it replaces ``dt_s``), record lengths (when set, they
        replace ``duration_s`` and ``holdout_duration_s``), noise and gust spectra.
        Default: ``cdt311``, aerodynamic spread :data:`VEHICLE_SPREAD`, the recipe's noise.

    Returns
    -------
    TruthCase

    Examples
    --------
    >>> from pendctl.gapbench.truth import FLIGHT_COLUMNS
    >>> case = make_case("capsule_drag", 0.5, seed=3, duration_s=40.0, holdout_duration_s=40.0)
    >>> case.answer, list(case.train.columns) == list(FLIGHT_COLUMNS)
    (('capsule_drag', 0.5), True)
    """
    if effect is None or effect == "none":
        effect, magnitude = "none", 0.0
    members = [] if effect == "none" else effect.split("+")
    bad = next((m for m in members if m not in EFFECTS), None)
    if bad is not None or len(set(members)) != len(members) or len(members) > 2:
        raise ValueError(
            f"effect: unknown {effect!r}; choose none, one of {', '.join(EFFECTS)} or a pair a+b"
        )
    if len(members) == 2:
        mags = tuple(magnitude) if np.ndim(magnitude) else (magnitude, magnitude)
        if len(mags) != 2:
            raise ValueError(f"magnitude: a pair needs one or two magnitudes, got {magnitude!r}")
        magnitude = tuple(_check_magnitude(m, e) for m, e in zip(mags, members, strict=True))
    elif members:
        magnitude = _check_magnitude(magnitude, effect)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    if design is None:
        design = CaseDesign(aero_spread=VEHICLE_SPREAD, dt_s=float(dt_s))
    if design.train_duration_s is not None:
        duration_s = design.train_duration_s
    if design.holdout_duration_s is not None:
        holdout_duration_s = design.holdout_duration_s
    params_seq, settings_seq, train_seq, holdout_seq = np.random.SeedSequence(int(seed)).spawn(4)
    params, known = _vehicle(design, np.random.default_rng(params_seq))

    settings = {}
    if len(members) == 1 and magnitude > 0.0:
        settings = {
            effect: EFFECTS[effect].settings(magnitude, np.random.default_rng(settings_seq))
        }
    elif len(members) == 2:
        # One independent stream of random signs per member.
        for m, mag, seq in zip(members, magnitude, settings_seq.spawn(2), strict=True):
            if mag > 0.0:
                settings[m] = EFFECTS[m].settings(mag, np.random.default_rng(seq))
    train_run, train = _case_flight(
        params, settings, train_seq, f"{name}_train", duration_s, design
    )
    holdout_run, holdout = _case_flight(
        params, settings, holdout_seq, f"{name}_holdout", holdout_duration_s, design
    )
    return TruthCase(
        effect=effect,
        magnitude=magnitude,
        seed=int(seed),
        train=train,
        holdout=holdout,
        params=params,
        settings=settings,
        train_run=train_run,
        holdout_run=holdout_run,
        known_params=known,
        design=design,
    )


def _vehicle(design: CaseDesign, rng) -> tuple:
    """The truth vehicle (aerodynamics, then masses and lengths, drawn uniformly within the
    design's spreads) and what a user knows of it (its masses and lengths, the preset's
    aerodynamics)."""
    base = preset(design.vehicle)
    spread = design.aero_spread
    factors = 1.0 + rng.uniform(-spread, spread, 5)
    params = base.with_aero_vector(base.aero_vector() * factors).replace(name="truth")
    if design.table1_spread > 0.0:
        f = 1.0 + rng.uniform(-design.table1_spread, design.table1_spread, 5)
        params = params.replace(
            S_ref_ft2=base.S_ref_ft2 * f[0],
            L_ft=base.L_ft * f[1],
            R_L_ft=base.R_L_ft * f[2],
            W_L_lbf=base.W_L_lbf * f[3],
            W_C_lbf=base.W_C_lbf * f[4],
            m_C_slug=base.m_C_slug * f[4],
        )
    aero = dict(zip(AERO_NAMES, base.aero_vector(), strict=True))
    known = params.replace(name=design.vehicle, **aero)
    return params, known
