"""The planar dumbbell's domain: where its equations describe a parachute in pendulum motion.

A state outside it is not an error of the integrator but of the model: the swing beyond a
quarter turn, the air reaching the canopy from behind, or the risers pushing instead of
pulling (docs/montecarlo.md, "Runs that leave the model"). :func:`pendctl.simulate` and the
Monte Carlo runner test the same limits.
"""

from __future__ import annotations

import math

import numpy as np

from .formulas import axial_coefficient_cubic
from .outputs import canopy_angle_of_attack
from .planar import P_AO, P_CA0, P_CAA

__all__ = ["THETA_LIMIT_RAD", "ALPHA_LIMIT_RAD", "VALIDITY_LIMITS", "first_exit"]

#: With |theta| beyond a quarter turn the canopies would fly below the capsule's
#: horizontal, where neither the riser geometry nor the C_N(alpha) of Eqs. 5-6 describes a
#: parachute in pendulum motion.
THETA_LIMIT_RAD = math.pi / 2

#: The limits of the model's domain, in the order they are tested at a sample (the first
#: that fails names the exit): a non-finite state, the swing beyond THETA_LIMIT_RAD, the
#: canopy's angle of attack beyond ALPHA_LIMIT_RAD, a compressive axial force (C_A <= 0:
#: the risers would push).
VALIDITY_LIMITS = ("non_finite", "swing_angle", "angle_of_attack", "axial_force")
#: Beyond a quarter turn of angle of attack the air reaches the canopy from behind (the
#: canopy inverts or collapses); the cubic C_N of Eq. 6 is extrapolated there as alpha^3.
ALPHA_LIMIT_RAD = math.pi / 2


def first_exit(states, P, wind_x_fps, wind_z_fps, R_C_ft):
    """First output sample outside the model's domain, and the limit it crosses.

    The domain: a finite state, the swing inside :data:`THETA_LIMIT_RAD`, the canopy's
    angle of attack inside :data:`ALPHA_LIMIT_RAD` (the air reaches the canopy from its
    front) and a positive axial coefficient C_A(alpha) (the risers in tension).

    Parameters
    ----------
    states : ndarray (B, T, 6)
        Full-model states at the output samples.
    P : ndarray (B, n_params)
        The runs' parameter rows (cubic aerodynamics).
    wind_x_fps, wind_z_fps : ndarray (B, T)
        Winds at the samples.
    R_C_ft : float
        Mass centre to canopy, ft.

    Returns
    -------
    first : ndarray (B,) of int
        Index of the first sample outside (T when every sample is inside).
    limit : ndarray (B,) of str
        The first of :data:`VALIDITY_LIMITS` that fails there (``""`` when none).
    """
    Y = np.asarray(states, dtype=float)
    finite = np.all(np.isfinite(Y), axis=2)
    Ys = np.where(finite[..., None], Y, 0.0)
    th = Ys[..., 4]
    alpha, _ = canopy_angle_of_attack(
        Ys[..., 2], Ys[..., 3], th, Ys[..., 5], R_C_ft, wind_x_fps, wind_z_fps
    )
    ca = axial_coefficient_cubic(alpha, P[:, P_CA0, None], P[:, P_CAA, None], P[:, P_AO, None])
    fails = np.stack(
        [
            ~finite,
            np.abs(th) >= THETA_LIMIT_RAD,
            np.abs(alpha) >= ALPHA_LIMIT_RAD,
            ca <= 0.0,
        ]
    )
    outside = fails.any(axis=0)
    B, T = outside.shape
    first = np.where(outside.any(axis=1), np.argmax(outside, axis=1), T)
    limit = np.full(B, "", dtype=object)
    hit = np.flatnonzero(first < T)
    if hit.size:
        which = np.argmax(fails[:, hit, first[hit]], axis=0)
        limit[hit] = np.asarray(VALIDITY_LIMITS, dtype=object)[which]
    return first, limit
