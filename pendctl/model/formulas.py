"""Each physical formula of the planar dumbbell, written once.

The functions are :func:`numba.extending.register_jitable`: compiled into the kernels
when called from them, plain Python when called from numpy code (scalars, arrays, and
complex arrays for complex-step derivatives), so the compiled right-hand sides, the
vectorised analysis fields and the numpy helpers all evaluate the same expressions.
Conventions (axes, signs, the unsteady term) are those of docs/conventions.md.

Examples
--------
>>> round(axial_coefficient_cubic(0.0, 0.8, -0.2, 0.3), 12)  # CA0 - CA_alpha alpha_o / 2
0.83
>>> normal_coefficient_cubic(0.3, 0.4, 0.3)  # a trim: C_N(alpha_o) = 0
0.0
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

__all__ = [
    "axial_coefficient_cubic",
    "normal_coefficient_cubic",
    "axial_coefficient_at_zero",
    "unsteady_normal_coefficient",
    "point_air_velocity",
    "steady_descent_pressure",
    "airspeed_from_pressure",
    "external_force",
    "swing_acceleration",
    "uniform_table_value",
    "table_value",
]


@register_jitable(inline="always")
def axial_coefficient_cubic(alpha, CA0, CA_alpha, alpha_o):
    """C_A of Eq. 5: CA0 + CA_alpha alpha_o / 2 (alpha^2 / alpha_o^2 - 1)."""
    return CA0 + 0.5 * CA_alpha * alpha_o * (alpha * alpha / (alpha_o * alpha_o) - 1.0)


@register_jitable(inline="always")
def normal_coefficient_cubic(alpha, CN_alpha, alpha_o):
    """Static C_N of Eq. 6: CN_alpha / (2 alpha_o^2) (alpha^3 - alpha_o^2 alpha).

    Its slope is -CN_alpha / 2 at alpha = 0 (the unstable trim) and +CN_alpha at
    alpha = +/- alpha_o (the two stable trims of Fig. 1).
    """
    ao2 = alpha_o * alpha_o
    return CN_alpha / (2.0 * ao2) * (alpha * alpha * alpha - ao2 * alpha)


@register_jitable(inline="always")
def axial_coefficient_at_zero(CA0, CA_alpha, alpha_o):
    """C_A(alpha = 0) = CA0 - CA_alpha alpha_o / 2, which sets the steady descent."""
    return CA0 - 0.5 * CA_alpha * alpha_o


@register_jitable(inline="always")
def unsteady_normal_coefficient(CN, CN_alphadot, theta_dot, sign):
    """C_N,total = C_N - s C_Nadot theta_dot (s = +1 pinned, -1 as printed in Eq. 11)."""
    return CN - sign * CN_alphadot * theta_dot


@register_jitable(inline="always")
def point_air_velocity(u_air, w_air, r_above_cm, theta_dot, cos_theta, sin_theta):
    """Air-relative velocity (n1, n3) of a point ``r_above_cm`` above the CM along -b1.

    The CM moves at (u_air, w_air) relative to the air; the point adds
    r theta_dot b3, with b3 = (-cos theta, sin theta) in (n1, n3). The canopy is at
    r = R_C, the capsule at r = -R_L.
    """
    return u_air - r_above_cm * theta_dot * cos_theta, w_air + r_above_cm * theta_dot * sin_theta


@register_jitable(inline="always")
def steady_descent_pressure(weight, n_chutes, S_ref, CA_zero):
    """Dynamic pressure q of the steady descent, from weight = n q S C_A(0)."""
    return weight / (n_chutes * S_ref * CA_zero)


@register_jitable(inline="always")
def airspeed_from_pressure(q, rho):
    """V = sqrt(2 q / rho) (scalars or arrays)."""
    return np.sqrt(2.0 * q / rho)


@register_jitable(inline="always")
def external_force(f_axial, f_normal, weight, cos_theta, sin_theta):
    """Eq. 1's force on the system in (n1, n3): the canopy force plus the weight.

    ``f_axial`` acts along -b1 and ``f_normal`` along b3 (the body axes of
    docs/conventions.md); the weight acts along +n3.
    """
    fx = -(f_axial * sin_theta + f_normal * cos_theta)
    fz = weight - f_axial * cos_theta + f_normal * sin_theta
    return fx, fz


@register_jitable(inline="always")
def swing_acceleration(gravity_moment, sin_theta, f_normal, inertia):
    """Eq. 2: theta_ddot = -((m_C g - W_C) sin theta - F_N) / (m_C L)."""
    return -(gravity_moment * sin_theta - f_normal) / inertia


@register_jitable(inline="always")
def uniform_table_value(t, t0, dt, values):
    """Linear interpolation in a table sampled every ``dt`` from ``t0``; ends held.

    An empty table is zero (no input) and a one-sample table is constant.
    """
    n = values.size
    if n == 0:
        return 0.0
    if n == 1:
        return values[0]
    r = (t - t0) / dt
    if r <= 0.0:
        return values[0]
    i = int(r)
    if i >= n - 1:
        return values[n - 1]
    return values[i] + (r - i) * (values[i + 1] - values[i])


@register_jitable  # a loop: an inlined copy trips numba's SSA pass
def table_value(x, xs, ys):
    """``np.interp(x, xs, ys)`` for a scalar, to the last bit, without allocating.

    Linear interpolation in a table of increasing ``xs`` with the ends held (NaN stays
    NaN). numba's ``np.interp`` builds arrays on every call, which in a right-hand side
    evaluated millions of times costs more than the model itself; this is numpy's own
    algorithm (``arr_interp``: bisection, then ``slope * (x - xs[j]) + ys[j]``).

    Examples
    --------
    >>> import numpy as np
    >>> xs, ys = np.array([0.0, 1.0, 3.0]), np.array([1.0, 3.0, -1.0])
    >>> [float(table_value(x, xs, ys)) for x in (-1.0, 0.5, 2.0, 5.0)]
    [1.0, 2.0, 1.0, -1.0]
    """
    n = xs.size
    if x != x:
        return x
    if x < xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    lo, hi = 0, n - 1  # xs[lo] <= x < xs[hi]
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    if xs[lo] == x:
        return ys[lo]
    slope = (ys[lo + 1] - ys[lo]) / (xs[lo + 1] - xs[lo])
    value = slope * (x - xs[lo]) + ys[lo]
    if value != value:  # an infinite slope: try from the other end, as numpy does
        value = slope * (x - xs[lo + 1]) + ys[lo + 1]
        if value != value and ys[lo] == ys[lo + 1]:
            value = ys[lo]
    return value
