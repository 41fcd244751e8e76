"""The parachute's candidate library (``docs/effects.md``) and the start values, bounds and
augmented-kernel slots of the candidates' extra parameters."""

from __future__ import annotations

from ...model import augmented as A
from ..family import Candidate

__all__ = [
    "PARACHUTE_CANDIDATES",
    "EXTRA_PARAMETERS",
    "KNOT_SPACING_S",
    "OUT_OF_PLANE_STATE",
    "OUT_OF_PLANE_GRID",
]

# Vertical-wind knots: 7.5 s resolves gusts of periods down to about 15 s (the swing period;
# the swing-synchronous V_n3,air structure is at twice the swing frequency, finer still).
KNOT_SPACING_S = 7.5

#: The in-plane start of the out-of-plane candidate, for up to 64 records (names of
#: records a problem does not have are ignored).
_IN_PLANE = {f"{name}@{i}": 0.0 for i in range(64) for name in ("phi0_rad", "phi_dot0_rad_s")}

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
                  shared=("inflation_ratio", "inflation_tau_s"), at_record_start=True),
        Candidate("aero_lag", "first-order lag of a fraction of the static normal force",
                  shared=("normal_force_lag_s", "normal_force_lag_fraction"),
                  # The lag's gradient vanishes at zero lag time: try lags of the order
                  # of the canopy's convective time and of the swing.
                  start_grid=tuple({"normal_force_lag_s": tau} for tau in (0.5, 1.5, 4.0))),
        Candidate("apparent_mass", "normal added mass of the canopy",
                  shared=("normal_added_mass_ratio",)),
        Candidate("out_of_plane", "the dumbbell free in 3-D, seen in the recorded plane: "
                  "coning or a precessing swing plane from an out-of-plane start",
                  per_record=("out_of_plane_state",), model="spatial",
                  # The family's start leaves the plane (the best of a grid); the
                  # alternative is the plane itself, for every record, where the fit
                  # stays (docs/effects.md). Each grows its horizon: a cone's phase over
                  # a whole record from a rough start slips.
                  start_grid=(_IN_PLANE,)),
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


#: The out-of-plane start of each record (``<name>@<i>``): name -> (lower, upper). The 3-D
#: model's phi, its rate and the CM's air-relative velocity along n2 at the first sample
#: (docs/spatial.md); the record's planar initial state is the baseline's. Sign-free: the
#: model and the projection are symmetric under the reflection n2 -> -n2, which turns a
#: start (phi, phi_dot, v) into its negative, and which side of the recorded plane a swing
#: leaves to is not fixed by any law. 0.8 rad exceeds the cone angles (0.11-0.36 rad) and
#: the planar cycle amplitudes (0.15-0.45 rad) of the presets, below the model's 1.2-rad
#: domain limit; 0.5 rad/s is 2.5 times the swing's peak rate (0.2 rad/s) and the
#: coning's phi rate (0.17 rad/s); 30 ft/s is 7 times the coning CM's speed on its circle
#: (4.1 ft/s) and twice the in-plane air-velocity spread of a start (docs/effects.md).
OUT_OF_PLANE_STATE = {
    "phi0_rad": (-0.8, 0.8),
    "phi_dot0_rad_s": (-0.5, 0.5),
    "v_air0_fps": (-30.0, 30.0),
}

#: The (phi0, phi_dot0) start grid of the out-of-plane candidate: the projection is even
#: in the out-of-plane start, so a fit started in the plane cannot leave it (its
#: sensitivity vanishes there); each record starts at the grid point that simulates it
#: best, and the plane is the candidate's alternative start. phi0 >= 0 by the
#: reflection symmetry.
OUT_OF_PLANE_GRID = tuple(
    (phi, rate)
    for phi in (0.0, 0.03, 0.1, 0.2, 0.3)
    for rate in (-0.15, -0.05, 0.0, 0.05, 0.15)
    if phi > 0.0 or rate > 0.0
)
