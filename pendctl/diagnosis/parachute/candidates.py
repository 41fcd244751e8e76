"""The parachute's candidate library (``docs/effects.md``) and the start values, bounds and
augmented-kernel slots of the candidates' extra parameters."""

from __future__ import annotations

from ...model import augmented as A
from ..family import Candidate

__all__ = ["PARACHUTE_CANDIDATES", "EXTRA_PARAMETERS", "KNOT_SPACING_S"]

# Vertical-wind knots: 7.5 s resolves gusts of periods down to about 15 s (the swing period;
# the swing-synchronous V_n3,air structure is at twice the swing frequency, finer still).
KNOT_SPACING_S = 7.5

PARACHUTE_CANDIDATES = {
    c.name: c
    for c in (
        Candidate("vertical_wind", "cubic-spline vertical wind, knots every 7.5 s",
                  per_record=("wz_knots",)),
        Candidate("density_altitude", "exponential density along the recorded altitude",
                  shared=("rho_lapse_per_kft",), requires=("altitude_ft",)),
        Candidate("riser_elasticity", "linear riser-stretch mode driven by the axial force",
                  shared=("bounce_omega_rad_s", "bounce_zeta")),
        Candidate("capsule_drag", "linear damping of the capsule's air-relative velocity",
                  shared=("capsule_damping_lbf_per_fps",)),
        Candidate("sensor_bias", "constant theta offset", per_record=("theta_bias_rad",)),
        Candidate("sensor_delay", "theta channel delayed relative to the velocities",
                  shared=("theta_delay_s",)),
        Candidate("cn_shape", "quintic and septic terms in C_N(alpha)",
                  shared=("CN_quintic", "CN_septic")),
        Candidate("damping_alpha", "C_Nadot(alpha) = C_Nadot (1 + c2 alpha^2)",
                  shared=("CNadot_alpha2_per_rad2",)),
        Candidate("initial_conditions", "drag area still growing at the record start",
                  shared=("inflation_ratio", "inflation_tau_s")),
        Candidate("aero_lag", "first-order lag of a fraction of the static normal force",
                  shared=("normal_force_lag_s", "normal_force_lag_fraction"),
                  # The lag's gradient vanishes at zero lag time: try lags of the order
                  # of the canopy's convective time and of the swing.
                  start_grid=tuple({"normal_force_lag_s": tau} for tau in (0.5, 1.5, 4.0))),
        Candidate("apparent_mass", "normal added mass of the canopy",
                  shared=("normal_added_mass_ratio",)),
    )
}  # fmt: skip


#: Extra parameter -> (start value, lower, upper, kernel slot, scale); slot None: the
#: parameter acts outside the kernel. Every bound carries its physical reason
#: (docs/effects.md, "Bounds and their reasons"): sign-free where the physics does not fix
#: the sign, one-sided where it does (dissipation, a positive-definite added mass, a causal
#: lag), and wide enough that no physically plausible value sits on a bound.
EXTRA_PARAMETERS = {
    # Start values sit at (or next to) the "off" value: candidates start at the baseline.
    # The density relative to the sidecar's datum value: +0.033 / kft in the standard
    # atmosphere; a sidecar density wrong by a constant factor shows as either sign.
    "rho_lapse_per_kft": (0.002, -0.2, 0.2, A.Q_KH, 1e-3),
    "bounce_omega_rad_s": (4.0, 0.5, 15.0, A.Q_WB, 1.0),
    # A passive riser dissipates: zeta > 0.
    "bounce_zeta": (0.3, 0.005, 1.5, A.Q_ZB, 1.0),
    # Drag opposes the capsule's air velocity: a dissipative force, >= 0.
    "capsule_damping_lbf_per_fps": (0.5, 0.0, 300.0, A.Q_CL, 1.0),
    # Either channel may lag (whichever sensor chain is slower); |tau| below a quarter of
    # the swing period, beyond which a delay aliases into a phase error of the other sign.
    "theta_delay_s": (0.02, -3.0, 3.0, None, 1.0),
    "CN_quintic": (0.0, -2.0, 2.0, A.Q_C5, 1.0),
    "CN_septic": (0.0, -2.0, 2.0, A.Q_C7, 1.0),
    "CNadot_alpha2_per_rad2": (0.0, -20.0, 20.0, A.Q_CNAD2, 1.0),
    # r > 0: the canopy still filling; r < 0: over-inflation (the canopy overshoots its
    # steady drag area at the end of the opening, then settles).
    "inflation_ratio": (0.05, -0.5, 0.95, A.Q_RINF, 1.0),
    "inflation_tau_s": (5.0, 0.3, 60.0, A.Q_TINF, 1.0),
    # Causal lag, tau > 0. Lower bound: the explicit integrator (step <= 0.05 s) stays
    # stable for lags >= 0.1 s.
    "normal_force_lag_s": (0.2, 0.1, 10.0, A.Q_TAU, 1.0),
    # The lagged part of a monotone indicial response (Wagner, Kuessner): 0..1.
    "normal_force_lag_fraction": (0.5, 0.0, 1.0, A.Q_LAGF, 1.0),
    # The kinetic energy of the entrained air is positive: an added mass is >= 0.
    "normal_added_mass_ratio": (0.0, 0.0, 3.0, A.Q_MU, 1.0),
}
