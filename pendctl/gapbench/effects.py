"""The effects of the truth simulator: what each one does and how its magnitude maps to
physical settings (:data:`EFFECTS`, :func:`resolve_effects`).

Each effect is switched on with a dimensionless magnitude in [0, 1] that maps to a
documented physical range (:attr:`EffectSpec.range`, formula in :attr:`EffectSpec.mapping`);
magnitude 0 switches it off. The truth forms differ on purpose from the candidate
augmentations the diagnosis fits (:attr:`EffectSpec.candidate`); ``docs/effects.md`` names
the candidates.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "LIBRARY_EFFECTS",
    "OUT_OF_LIBRARY_EFFECTS",
    "OUT_OF_PLANE_EFFECTS",
    "ALL_EFFECTS",
    "EffectSpec",
    "EFFECTS",
    "resolve_effects",
]

#: Effects the diagnosis has a candidate augmentation for (docs/effects.md).
LIBRARY_EFFECTS = (
    "vertical_wind",
    "density_altitude",
    "riser_elasticity",
    "capsule_drag",
    "sensor_bias",
    "sensor_delay",
    "cn_shape",
    "damping_alpha",
    "initial_conditions",
    "aero_lag",
    "apparent_mass",
)
#: Effects outside the library, for the blind benchmark (expected verdict: ``unexplained``).
OUT_OF_LIBRARY_EFFECTS = ("canopy_breathing", "transverse_swing")
#: Effects of the 3-D model (the ``out_of_plane`` candidate), a benchmark group of their own.
OUT_OF_PLANE_EFFECTS = ("out_of_plane",)
ALL_EFFECTS = LIBRARY_EFFECTS + OUT_OF_LIBRARY_EFFECTS + OUT_OF_PLANE_EFFECTS

_SECH2_ONE = 1.0 / math.cosh(1.0) ** 2


# --------------------------------------------------------------------------- effect table
def _sign(rng) -> float:
    """+1 without a generator, else a random sign (the direction of a bias, a drift, a yaw)."""
    return 1.0 if rng is None else float(rng.choice((-1.0, 1.0)))


def _out_of_plane_settings(m, rng) -> dict:
    """Coning onset (tilt out of the swing plane) or a precessing plane (an elliptic
    swing), drawn with equal odds; without a generator the coning onset."""
    precessing = rng is not None and bool(rng.random() < 0.5)
    return {
        "start_tilt_deg": 0.0 if precessing else 2.0 * m,
        "ellipse_ratio": 0.5 * m if precessing else 0.0,
        "azimuth_max_deg": 45.0 * m,
        "cross_wind_share": m,
    }


def _check_magnitude(magnitude, name: str) -> float:
    if isinstance(magnitude, bool) or not isinstance(magnitude, (int, float, np.number)):
        raise ValueError(f"effects[{name!r}]: magnitude must be a number, got {magnitude!r}")
    m = float(magnitude)
    if not (0.0 <= m <= 1.0):
        raise ValueError(f"effects[{name!r}]: magnitude must be in [0, 1], got {magnitude!r}")
    return m


@dataclass(frozen=True)
class EffectSpec:
    """One truth-side effect and the map from its magnitude to physical settings.

    Attributes
    ----------
    name : str
        Identifier (``docs/effects.md``).
    summary : str
        The truth form in one line.
    quantity, unit : str
        The headline physical setting the magnitude sets, and its unit.
    range : tuple of float
        Values of ``quantity`` as the magnitude goes from 0+ to 1. Magnitude 0 itself
        switches the effect off.
    mapping : str
        Formula from the magnitude ``m`` to all settings.
    candidate : str
        The candidate augmentation the diagnosis fits; the truth form differs from it.
    in_library : bool
        False for the effects the diagnosis has no candidate for.

    Examples
    --------
    >>> spec = EFFECTS["sensor_delay"]
    >>> spec.settings(0.5)
    {'delay_s': 0.5, 'filter_time_s': 0.05}
    >>> spec.value(1.0), spec.unit
    (1.0, 's')
    """

    name: str
    summary: str
    quantity: str
    unit: str
    range: tuple
    mapping: str
    candidate: str
    in_library: bool
    make: Callable = field(repr=False, compare=False)

    def settings(self, magnitude, rng=None) -> dict:
        """Physical settings at ``magnitude``; ``rng`` draws the random signs (else +1)."""
        return self.make(_check_magnitude(magnitude, self.name), rng)

    def value(self, magnitude) -> float:
        """The headline setting ``quantity`` at ``magnitude``."""
        return self.settings(magnitude)[self.quantity]

    @property
    def setting_names(self) -> tuple:
        return tuple(self.make(1.0, None))


def _spec(name, summary, quantity, unit, mapping, candidate, make, in_library=True):
    lo = round(make(1e-12, None)[quantity], 9)  # the limit m -> 0+
    hi = round(make(1.0, None)[quantity], 12)
    return EffectSpec(name, summary, quantity, unit, (lo, hi), mapping, candidate, in_library, make)


EFFECTS: dict[str, EffectSpec] = {
    s.name: s
    for s in (
        _spec(
            "vertical_wind",
            "unmeasured W_z(t): sum of n_modes random-phase sinusoids, periods log-uniform in "
            "[20, 120] s, fixed rms; drives the physics, absent from the record",
            "rms_fps",
            "ft/s",
            "rms = 5 m ft/s (typical 1-5 ft/s)",
            "cubic-spline W_z(t), knots every 7.5 s",
            lambda m, rng: {
                "rms_fps": 5.0 * m,
                "n_modes": 4,
                "period_min_s": 20.0,
                "period_max_s": 120.0,
            },
        ),
        _spec(
            "density_altitude",
            "rho = rho_sidecar * rho_ICAO(f h) / rho_ICAO(0) along the descent (ambiance), "
            "h the recorded altitude (start 12,000-25,000 ft in make_case)",
            "density_altitude_factor",
            "-",
            "f = m (f = 1: the ICAO standard atmosphere at the recorded altitude)",
            "exponential rho(h) with an estimated scale height",
            lambda m, rng: {"density_altitude_factor": m},
        ),
        _spec(
            "riser_elasticity",
            "two particles (4 translational DOF) joined by a tension-only spring-damper riser; "
            "theta is the riser line's angle, the velocities those of the CM",
            "bounce_hz",
            "Hz",
            "f_b = 1.5 * 0.2**m Hz, damping ratio 0.2 - 0.15 m (m = 0: rigid riser)",
            "a linear bounce mode added to the rigid model",
            lambda m, rng: {"bounce_hz": 1.5 * 0.2**m, "damping_ratio": 0.2 - 0.15 * m},
        ),
        _spec(
            "capsule_drag",
            "F_L = -rho/2 (C_D S)_L |v_L| v_L at P_L (v_L the capsule's air velocity), "
            "with its moment about the CM",
            "CDS_capsule_ft2",
            "ft^2",
            "(C_D S)_L = 400 m ft^2 (typical 50-400 ft^2)",
            "a linear damping force on the capsule's air-relative velocity",
            lambda m, rng: {"CDS_capsule_ft2": 400.0 * m},
        ),
        _spec(
            "sensor_bias",
            "theta_meas = theta + b (1 + d (t/T - 1/2)): a constant offset with a slow linear "
            "drift of d (a few percent) over the record",
            "bias_deg",
            "deg",
            "|b| = 3 m deg, d = 0.04 (random signs in make_case; typical 0.5-3 deg)",
            "a constant offset",
            lambda m, rng: {"bias_deg": 3.0 * m * _sign(rng), "drift_fraction": 0.04 * _sign(rng)},
        ),
        _spec(
            "sensor_delay",
            "the slower sensor chain = first-order filter (0.05 s) of its signal at t - |D| "
            "computed on a 200 Hz grid: D > 0 the angle lags the velocity channels by "
            "D + 0.05 s, D < 0 the velocity channels lag the angle by |D| + 0.05 s",
            "delay_s",
            "s",
            "|D| = 1.0 m s (typical 0.2-1.0 s; random sign in make_case), filter time "
            "constant 0.05 s",
            "a pure delay by interpolation",
            lambda m, rng: {"delay_s": 1.0 * m * _sign(rng), "filter_time_s": 0.05},
        ),
        _spec(
            "cn_shape",
            "static C_N = alpha (alpha^2 - a^2) [g_inf + (g_0 - g_inf) sech^2(alpha/a)]: the "
            "cubic's slope at 0, a larger zero a and a shallower slope there (Fig. 5)",
            "alpha_o_ratio",
            "-",
            "a = alpha_o (1 + 0.15 m), slope at a = C_N_alpha (1 - 0.25 m)",
            "cubic + quintic correction term",
            lambda m, rng: {"alpha_o_ratio": 1.0 + 0.15 * m, "slope_ratio": 1.0 - 0.25 * m},
        ),
        _spec(
            "damping_alpha",
            "C_Nadot(alpha) = C_Nadot (1 - d exp(-(alpha/w)^2)): the unsteady term dips near "
            "alpha = 0 (Fig. 6)",
            "dip_depth",
            "-",
            "d = 0.6 m, w = alpha_o",
            "C_Nadot0 + C_Nadot2 alpha^2",
            lambda m, rng: {"dip_depth": 0.6 * m, "dip_width_ratio": 1.0},
        ),
        _spec(
            "initial_conditions",
            "drag area S(t) = S [f0 + (1 - f0) s(t/t_f)] with the smootherstep "
            "s = 6x^5 - 15x^4 + 10x^3; starts at the faster terminal speed of f0 S, with "
            "random extra swing rate and lateral velocity",
            "fill_time_s",
            "s",
            "t_f = 20 m s, f0 = 1 - 0.5 m, rate std 0.1 m rad/s, lateral std 10 m ft/s",
            "exponential approach of S with an estimated time constant, estimated initial states",
            lambda m, rng: {
                "fill_time_s": 20.0 * m,
                "initial_area_fraction": 1.0 - 0.5 * m,
                "rate_std_rad_s": 0.1 * m,
                "lateral_std_fps": 10.0 * m,
            },
        ),
        _spec(
            "aero_lag",
            "Wagner-like indicial response of the static C_N(alpha): half at once, half through "
            "the critically damped two-pole lag 1/(tau/2 s + 1)^2 (delay tau); the C_Nadot "
            "term stays instantaneous",
            "time_constant_s",
            "s",
            "tau = 3 m s (typical 0.5-3 s), lagged fraction 0.5",
            "a first-order lag of a fraction of the static C_N",
            lambda m, rng: {"time_constant_s": 3.0 * m, "lagged_fraction": 0.5},
        ),
        _spec(
            "apparent_mass",
            "added mass of the canopy, m_n along b3 and m_a along b1, reacting to the "
            "canopy's acceleration in the translational and rotational equations",
            "normal_mass_ratio",
            "-",
            "m_n = 0.6 m m_C, m_a = 0.3 m_n (typical m_n 0.1-0.6 m_C)",
            "a normal added mass at the canopy (no axial part)",
            lambda m, rng: {"normal_mass_ratio": 0.6 * m, "axial_to_normal": 0.3},
        ),
        _spec(
            "canopy_breathing",
            "drag area S (1 + a sin(2 pi f_b t + phi)), f_b between 3.3 and 3.7 times the "
            "swing's natural frequency (not a harmonic), random phase",
            "amplitude",
            "-",
            "a = 0.08 m (typical 3-8 %)",
            "none (out of the library)",
            lambda m, rng: {
                "amplitude": 0.08 * m,
                "frequency_ratio_min": 3.3,
                "frequency_ratio_max": 3.7,
            },
            in_library=False,
        ),
        _spec(
            "transverse_swing",
            "2-D pendulum: a lightly damped transverse swing phi (stable transverse C_N slope, "
            "coupled through q and C_A, driven by the cross-plane wind), the swing plane yawing "
            "linearly away from the recorded plane; the record holds the in-plane projection "
            "and |V_hor,air|",
            "transverse_swing_deg",
            "deg",
            "phi_0 = 10 m deg at random phase, yaw 40 m deg over the record, a share m of the "
            "cross-plane wind drives the transverse mode, C_N,phi slope 0.02",
            "none (out of the library)",
            lambda m, rng: {
                "transverse_swing_deg": 10.0 * m,
                "yaw_deg": 40.0 * m * _sign(rng),
                "transverse_CN_slope": 0.02,
                "cross_wind_share": m,
            },
            in_library=False,
        ),
        _spec(
            "out_of_plane",
            "the dumbbell free in 3-D (pendctl.model.spatial, axisymmetric canopy: the "
            "pendulum plane is transversely unstable, coning the attractor) from an "
            "out-of-plane start, in the recorded plane's wind plus a share of the cross-plane "
            "wind; the record holds the projection onto the recorded plane and |V_hor,air|",
            "start_tilt_deg",
            "deg",
            "coning onset (half of the cases): a swing whose plane is turned by up to 45 m "
            "deg from the recorded plane, tilted 2 m deg out of it; precessing plane (the "
            "other half): the same swing opened into an ellipse of axis ratio 0.5 m; a share "
            "m of the cross-plane wind",
            "the 3-D model through the diagnosis' integrator, in the recorded plane's wind "
            "only, started from its own fitted out-of-plane state",
            lambda m, rng: _out_of_plane_settings(m, rng),
        ),
    )
}


def resolve_effects(effects, rng=None) -> dict:
    """Physical settings of the switched-on effects.

    Parameters
    ----------
    effects : mapping or None
        Effect name to a magnitude in [0, 1], or to a dict of settings overriding those
        of ``dict["magnitude"]`` (default 1). Magnitude 0 switches an effect off.
    rng : numpy.random.Generator, optional
        Draws the random signs (bias, drift, yaw, delay); without it they are +1.

    Returns
    -------
    dict
        Name to settings, in :data:`ALL_EFFECTS` order, for the effects that are on.

    Examples
    --------
    >>> resolve_effects({"aero_lag": 0.5, "capsule_drag": 0.0})
    {'aero_lag': {'time_constant_s': 1.5, 'lagged_fraction': 0.5}}
    >>> resolve_effects({"riser_elasticity": {"bounce_hz": 4.0, "damping_ratio": 0.1}})
    {'riser_elasticity': {'bounce_hz': 4.0, 'damping_ratio': 0.1}}
    """
    if effects is None:
        return {}
    if not isinstance(effects, Mapping):
        raise ValueError(
            f"effects: expected a mapping of effect name to magnitude, got {effects!r}"
        )
    unknown = [k for k in effects if k not in EFFECTS]
    if unknown:
        raise ValueError(
            f"effects: unknown effect {unknown[0]!r}; choose from {', '.join(ALL_EFFECTS)}"
        )
    out = {}
    for name in ALL_EFFECTS:
        if name not in effects:
            continue
        spec, value = EFFECTS[name], effects[name]
        if isinstance(value, Mapping):
            given = dict(value)
            magnitude = _check_magnitude(given.pop("magnitude", 1.0), name)
            if magnitude == 0.0:
                continue
            bad = [k for k in given if k not in spec.setting_names]
            if bad:
                raise ValueError(
                    f"effects[{name!r}]: unknown setting {bad[0]!r}; "
                    f"known: {', '.join(spec.setting_names)}"
                )
            for key, v in given.items():
                if isinstance(v, bool) or not isinstance(v, (int, float, np.number)):
                    raise ValueError(f"effects[{name!r}][{key!r}]: expected a number, got {v!r}")
                if not math.isfinite(float(v)):
                    raise ValueError(f"effects[{name!r}][{key!r}]: must be finite, got {v!r}")
            settings = spec.settings(magnitude, rng)
            settings.update({k: float(v) for k, v in given.items()})
        else:
            if _check_magnitude(value, name) == 0.0:
                continue
            settings = spec.settings(value, rng)
        _check_settings(name, settings)
        out[name] = settings
    return out


def _check_settings(name: str, s: dict) -> None:
    positive = {
        "riser_elasticity": ("bounce_hz",),
        "sensor_delay": ("filter_time_s",),
        "aero_lag": ("time_constant_s", "lagged_fraction"),
        "vertical_wind": ("n_modes", "period_min_s", "period_max_s"),
        "cn_shape": ("alpha_o_ratio", "slope_ratio"),
        "damping_alpha": ("dip_width_ratio",),
        "initial_conditions": ("fill_time_s", "initial_area_fraction"),
        "canopy_breathing": ("frequency_ratio_min", "frequency_ratio_max"),
    }.get(name, ())
    for key in positive:
        if not s[key] > 0.0:
            raise ValueError(f"effects[{name!r}][{key!r}]: must be > 0, got {s[key]!r}")
    for key, value in s.items():
        # Sign-free: a bias, a drift, a yaw, the depth of a C_Nadot dip (d < 0: a bump),
        # and which sensor chain is the slower one.
        signed = ("bias_deg", "drift_fraction", "yaw_deg", "dip_depth", "delay_s")
        if key not in positive and key not in signed:
            if value < 0.0:
                raise ValueError(f"effects[{name!r}][{key!r}]: must be >= 0, got {value!r}")
    if name == "cn_shape" and s["slope_ratio"] <= _SECH2_ONE:
        raise ValueError(
            f"effects['cn_shape']['slope_ratio']: must exceed sech(1)^2 = {_SECH2_ONE:.4f} "
            "(restoring C_N at large alpha)"
        )
    if name == "aero_lag" and not 0.0 < s["lagged_fraction"] <= 1.0:
        raise ValueError("effects['aero_lag']['lagged_fraction']: must be in (0, 1]")
    if name == "initial_conditions" and s["initial_area_fraction"] > 2.0:
        # Above 1 the canopy over-inflates: its drag area overshoots, then settles.
        raise ValueError("effects['initial_conditions']['initial_area_fraction']: must be <= 2")
