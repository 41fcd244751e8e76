"""The model core: each formula once, every model a right-hand side, one integrator.

=====================  ==================================================================
module                 job
=====================  ==================================================================
``formulas``           the physical formulas (C_A, C_N, air velocities, forces, steady
                       descent), callable from compiled kernels and numpy alike
``integrator``         the fixed-step Dormand-Prince stepper and its batch driver
``planar``             the full and rotational planar models and their parameter layout
``augmented``          the full model with every candidate effect of the diagnosis
``pendulum``           the laboratory pendulum with its candidate damping terms
``outputs``            the measured channels of a flight from the full model's states
``domain``             where the planar equations hold (swing, angle of attack, C_A > 0)
``precompile``         compiles every cached kernel ahead of its first use
``spatial``            the dumbbell free in 3-D (docs/spatial.md)
=====================  ==================================================================

Every right-hand side has the signature ``rhs(t, s, p, u, aux, out)``
(:mod:`pendctl.model.integrator`).
"""

from .integrator import integrate, integrate_batch
from .outputs import measured_outputs
from .planar import (
    FULL,
    FULL_STATES,
    ROT_STATES,
    ROTATIONAL,
    PlanarModel,
    full_deriv,
    planar_aux,
    rot_deriv,
)

__all__ = [
    "integrate",
    "integrate_batch",
    "full_deriv",
    "rot_deriv",
    "PlanarModel",
    "FULL",
    "ROTATIONAL",
    "planar_aux",
    "measured_outputs",
    "FULL_STATES",
    "ROT_STATES",
]
