"""The pendulum's candidate library and the start values and bounds of the extras."""

from __future__ import annotations

from ..family import Candidate

__all__ = ["RATE", "AMPLITUDE_BANDS_RAD", "REGIME_PERIOD_RATIOS", "PENDULUM_CANDIDATES"]

RATE = "theta_dot_rad_s"

#: Amplitude bands (rad) of the band breakdowns; amplitudes outside them fall into an
#: open band below the first edge or above the last.
AMPLITUDE_BANDS_RAD = (
    (1.40, 1.70),
    (1.20, 1.40),
    (1.00, 1.20),
    (0.80, 1.00),
    (0.60, 0.80),
    (0.45, 0.60),
    (0.35, 0.45),
    (0.24, 0.35),
)

#: Amplitude regimes by the lengthening of the period over the small-swing T0: small up
#: to 2 % (A < 0.56 rad), large beyond 7 % (A > 1.03 rad).
REGIME_PERIOD_RATIOS = (1.02, 1.07)

PENDULUM_CANDIDATES = {
    c.name: c
    for c in (
        Candidate("coulomb_friction", "dry friction mu tanh(theta_dot / eps)",
                  shared=("mu_rad_s2",)),
        Candidate("quadratic_drag", "quadratic drag q theta_dot |theta_dot|",
                  shared=("q_per_rad",)),
        Candidate("sensor_bias", "constant theta offset (shared by all records)",
                  shared=("theta_bias_rad",)),
        Candidate("sensor_delay", "theta channel delayed relative to theta_dot",
                  shared=("theta_delay_s",), requires=(RATE,)),
        Candidate("cubic_stiffness", "k3 theta^3 added to the restoring term",
                  shared=("k3_per_rad2_s2",)),
    )
}  # fmt: skip

_SHARED_BASE = ("omega0_rad_s", "c_per_s")

# start value, lower, upper (omega-relative bounds are set per problem)
_EXTRA = {
    "mu_rad_s2": (0.0, 0.0, None),
    "q_per_rad": (0.0, 0.0, 5.0),
    "theta_bias_rad": (0.0, -0.2, 0.2),
    "theta_delay_s": (0.0, None, None),
    "k3_per_rad2_s2": (0.0, None, None),
}
