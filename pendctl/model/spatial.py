"""The compiled right-hand side of the dumbbell free in 3-D (docs/spatial.md).

The canopy cluster P_C and the capsule P_L are the two particles of the planar model on a
rigid massless link, now free in space: the mass centre moves in 3-D and the link direction
b1 (from P_C to P_L) has two angles,

    b1 = sin(theta) n1 - cos(theta) sin(phi) n2 + cos(theta) cos(phi) n3,

a tilt phi about the horizontal n1, then a tilt theta about the tilted horizontal axis
a2 = cos(phi) n2 + sin(phi) n3. At phi = 0 this is the planar b1 of docs/conventions.md
and theta is the planar swing angle, so the planar model is the invariant subspace
y = v = phi = phi_dot = 0. The angles are singular only where the link is horizontal
(theta = +/- pi/2), far outside the model's domain; spherical angles (polar, azimuth)
would be singular at the hanging position itself.

States (:data:`SPATIAL_STATES`): CM position ``x, y, z`` (z down) and inertial velocity
``u, v, w`` in (n1, n2, n3), ``theta, phi`` and their rates. Equations (derived in
:mod:`pendctl.derivation.spatial`)::

    m dV/dt = F + (W_C + W_L) n3
    b1 x d2b1/dt2 = b1 x G,   G = ((m_C g - W_C) n3 - F) / (m_C L)

with F the canopy's aerodynamic force: the axial force -n q S C_A(alpha_t) b1 and the
normal force -n q S C_N(alpha_t) e_N in the plane of the link and the canopy's
air-relative velocity (e_N the unit component of that velocity normal to b1, alpha_t the
total angle of attack), and the unsteady term -s n q S C_Nadot db1/dt, which reduces to
the pinned -s C_Nadot theta_dot of the planar model.

Signature ``rhs(t, s, p, u, aux, out)`` (:mod:`pendctl.model.integrator`) with

- ``p`` the planar parameter row (:mod:`pendctl.model.planar`, ``P_*``);
- ``u`` the wind's time tables, rows W_x, W_y, W_z (ft/s, W_z down positive), sampled
  every ``aux[1]`` s from ``aux[0]`` (empty: none);
- ``aux`` = the eight planar entries (:func:`pendctl.model.planar.planar_aux`) followed by
  the wind profile ``(altitude_ft, W_x, W_y, W_z)`` against altitude (empty: none). The
  wind is the sum of the profile at the canopy's altitude and the time tables; the density
  is taken at the CM's altitude, as in the planar model.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba.extending import register_jitable

from ..core.numbacache import NUMBA_CACHE
from ..core.validation import require_finite, require_finite_array
from .formulas import swing_acceleration, table_value, uniform_table_value
from .integrator import PRANGE_ONLY, run_batch
from .planar import (
    P_G,
    P_H0,
    P_L,
    P_MC,
    P_ML,
    P_N,
    P_RC,
    P_RHO,
    P_S,
    P_SIGN,
    P_WC,
    P_WL,
    aerodynamic_coefficients,
    planar_aux,
)

__all__ = [
    "SPATIAL_STATES",
    "link_direction",
    "link_rate",
    "total_angle_of_attack",
    "canopy_force",
    "link_accelerations",
    "spatial_deriv",
    "spatial_aux",
    "shear_veer_profile",
    "wind_profile_at",
    "run_spatial",
]

SPATIAL_STATES = (
    "x_ft", "y_ft", "z_ft", "u_fps", "v_fps", "w_fps",
    "theta_rad", "phi_rad", "theta_dot_rad_s", "phi_dot_rad_s",
)  # fmt: skip

# Added to |v_perp| before dividing: zero stays zero (no normal force without a normal
# flow, where C_N(0) = 0 anyway) and any representable |v_perp| > 1e-290 is unchanged.
_TINY = 1e-300


# The formulas below are written with arithmetic, np.sqrt and np.arctan only, so that
# they compile into the kernel and also evaluate on numpy arrays, complex ones included
# (the complex-step Jacobians of pendctl.analysis.spatial). They are not marked
# inline="always": the right-hand side is inlined into its parallel entry point, and the
# parallel compiler's array analysis mistakes their (nested) tuples of floats for array
# shapes once they are inlined too.
@register_jitable
def link_direction(cos_theta, sin_theta, cos_phi, sin_phi):
    """b1 in (n1, n2, n3) and the unit tangents e_theta = db1/dtheta, e_phi.

    ``db1/dphi = cos(theta) e_phi``; (b1, e_theta, e_phi) is orthonormal.
    """
    b1 = (sin_theta, -cos_theta * sin_phi, cos_theta * cos_phi)
    e_theta = (cos_theta, sin_theta * sin_phi, -sin_theta * cos_phi)
    e_phi = (0.0 * sin_phi, -cos_phi, -sin_phi)
    return b1, e_theta, e_phi


@register_jitable
def link_rate(e_theta, e_phi, cos_theta, theta_dot, phi_dot):
    """db1/dt = theta_dot e_theta + phi_dot cos(theta) e_phi (components in n)."""
    r = phi_dot * cos_theta
    return (
        theta_dot * e_theta[0] + r * e_phi[0],
        theta_dot * e_theta[1] + r * e_phi[1],
        theta_dot * e_theta[2] + r * e_phi[2],
    )


@register_jitable
def total_angle_of_attack(v, b1):
    """Total angle of attack and the flow normal to the link.

    Parameters
    ----------
    v : tuple of 3
        The canopy's air-relative velocity in n, ft/s.
    b1 : tuple of 3
        The link direction.

    Returns
    -------
    alpha_t : angle between b1 and v, rad, in [0, pi)
    v_perp : tuple of 3, the component of v normal to b1, ft/s
    v_perp_norm : |v_perp|, ft/s
    airspeed : |v|, ft/s

    In the plane, v = V (cos(alpha) b1 + sin(alpha) b3), so alpha_t = |alpha| and
    v_perp = V sin(alpha) b3. The half-angle form of atan2(|v_perp|, v . b1) keeps it
    complex-analytic.
    """
    v_par = v[0] * b1[0] + v[1] * b1[1] + v[2] * b1[2]
    v_perp = (v[0] - v_par * b1[0], v[1] - v_par * b1[1], v[2] - v_par * b1[2])
    v_perp_norm = np.sqrt(v_perp[0] * v_perp[0] + v_perp[1] * v_perp[1] + v_perp[2] * v_perp[2])
    airspeed = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    alpha_t = 2.0 * np.arctan(v_perp_norm / (airspeed + v_par))
    return alpha_t, v_perp, v_perp_norm, airspeed


@register_jitable
def canopy_force(nqs, ca, cn, cnad, sign, b1, v_perp, v_perp_norm, b1_dot):
    """Aerodynamic force on the canopy cluster in n, lbf.

    ``-nqS C_A b1`` (axial), ``-nqS C_N(alpha_t) v_perp / |v_perp|`` (normal, in the plane
    of the link and the flow) and ``-s nqS C_Nadot db1/dt`` (unsteady; in the plane
    db1/dt = -theta_dot b3, so this is the pinned ``-s C_Nadot theta_dot`` of C_N,total
    along b3).
    """
    k_n = -nqs * cn / (v_perp_norm + _TINY)
    k_u = -sign * nqs * cnad
    return (
        -nqs * ca * b1[0] + k_n * v_perp[0] + k_u * b1_dot[0],
        -nqs * ca * b1[1] + k_n * v_perp[1] + k_u * b1_dot[1],
        -nqs * ca * b1[2] + k_n * v_perp[2] + k_u * b1_dot[2],
    )


@register_jitable
def link_accelerations(force, e_theta, e_phi, gravity_moment, inertia, theta, phi_rates):
    """(theta_ddot, phi_ddot) from b1 x d2b1/dt2 = b1 x G, G = ((m_C g - W_C) n3 - F)/(m_C L).

    ``theta = (cos theta, sin theta, sin phi)``, ``phi_rates = (theta_dot, phi_dot)``.
    Projecting d2b1/dt2 on e_theta and e_phi gives
    theta_ddot = G . e_theta - sin cos phi_dot^2 and
    cos(theta) phi_ddot = G . e_phi + 2 sin(theta) theta_dot phi_dot; each G term is
    Eq. 2's form with the moment arm of gravity and the normal force along the tangent.
    """
    cth, sth, sph = theta
    thd, phd = phi_rates
    f_theta = -(force[0] * e_theta[0] + force[1] * e_theta[1] + force[2] * e_theta[2])
    f_phi = -(force[0] * e_phi[0] + force[1] * e_phi[1] + force[2] * e_phi[2])
    # n3 . e_theta = -sin(theta) cos(phi) and n3 . e_phi = -sin(phi).
    theta_ddot = swing_acceleration(gravity_moment, -e_theta[2], f_theta, inertia)
    theta_ddot -= sth * cth * phd * phd
    phi_ddot = swing_acceleration(gravity_moment, sph, f_phi, inertia)
    phi_ddot = (phi_ddot + 2.0 * sth * thd * phd) / cth
    return theta_ddot, phi_ddot


@nb.njit(cache=NUMBA_CACHE, inline="always")
def wind_profile_at(altitude_ft, aux):
    """(W_x, W_y, W_z) of the wind profile in ``aux`` at an altitude; zero when absent."""
    alt = aux[8]
    if alt.size == 0:
        return 0.0, 0.0, 0.0
    return (
        table_value(altitude_ft, alt, aux[9]),
        table_value(altitude_ft, alt, aux[10]),
        table_value(altitude_ft, alt, aux[11]),
    )


@nb.njit(cache=NUMBA_CACHE, inline="always")
def _wind(t, altitude_ft, u, aux):
    wx, wy, wz = wind_profile_at(altitude_ft, aux)
    if u.shape[0] == 0:
        return wx, wy, wz
    t0, dt = aux[0], aux[1]
    return (
        wx + uniform_table_value(t, t0, dt, u[0]),
        wy + uniform_table_value(t, t0, dt, u[1]),
        wz + uniform_table_value(t, t0, dt, u[2]),
    )


@nb.njit(cache=NUMBA_CACHE, inline="always")
def spatial_deriv(t, s, p, u, aux, out):
    """ds/dt of the 3-D dumbbell (module docstring); writes into ``out``."""
    cth, sth = math.cos(s[6]), math.sin(s[6])
    cph, sph = math.cos(s[7]), math.sin(s[7])
    thd, phd = s[8], s[9]
    b1, e_th, e_ph = link_direction(cth, sth, cph, sph)
    b1_dot = link_rate(e_th, e_ph, cth, thd, phd)
    rc = p[P_RC]
    wx, wy, wz = _wind(t, p[P_H0] - (s[2] - rc * b1[2]), u, aux)
    # The canopy sits R_C above the CM along -b1 and moves at V - R_C db1/dt.
    v = (s[3] - rc * b1_dot[0] - wx, s[4] - rc * b1_dot[1] - wy, s[5] - rc * b1_dot[2] - wz)
    alpha_t, v_perp, v_perp_norm, airspeed = total_angle_of_attack(v, b1)
    d_h = aux[2]
    rho = p[P_RHO] if d_h.size == 0 else table_value(p[P_H0] - s[2], d_h, aux[3])
    nqs = p[P_N] * 0.5 * rho * airspeed * airspeed * p[P_S]
    ca, cn, cnad = aerodynamic_coefficients(alpha_t, p, aux[4], aux[5], aux[6], aux[7])
    F = canopy_force(nqs, ca, cn, cnad, p[P_SIGN], b1, v_perp, v_perp_norm, b1_dot)
    m = p[P_MC] + p[P_ML]
    out[0] = s[3]
    out[1] = s[4]
    out[2] = s[5]
    out[3] = F[0] / m
    out[4] = F[1] / m
    out[5] = (F[2] + p[P_WC] + p[P_WL]) / m
    out[6] = thd
    out[7] = phd
    out[8], out[9] = link_accelerations(
        F, e_th, e_ph, p[P_MC] * p[P_G] - p[P_WC], p[P_MC] * p[P_L], (cth, sth, sph), (thd, phd)
    )


_EMPTY = np.empty(0)


def spatial_aux(wind_t0_s=0.0, wind_dt_s=1.0, density=None, aero_tables=None, wind_profile=None):
    """The ``aux`` tuple of :func:`spatial_deriv`.

    Parameters
    ----------
    wind_t0_s, wind_dt_s, density, aero_tables
        As :func:`pendctl.model.planar.planar_aux`.
    wind_profile : tuple of 4 arrays, optional
        ``(altitude_ft, W_x_fps, W_y_fps, W_z_fps)``, altitude increasing; interpolated
        linearly, held constant outside. None: no altitude-dependent wind.
    """
    base = planar_aux(wind_t0_s, wind_dt_s, density, aero_tables)
    if wind_profile is None:
        return (*base, _EMPTY, _EMPTY, _EMPTY, _EMPTY)
    arrays = tuple(
        np.ascontiguousarray(require_finite_array("wind_profile", a), dtype=np.float64)
        for a in wind_profile
    )
    if len(arrays) != 4 or len({a.shape for a in arrays}) != 1 or arrays[0].ndim != 1:
        raise ValueError("wind_profile: expected four 1-D arrays of one length")
    if arrays[0].size > 1 and np.any(np.diff(arrays[0]) <= 0.0):
        raise ValueError("wind_profile: altitude_ft must increase strictly")
    return (*base, *arrays)


def shear_veer_profile(
    altitude_ft,
    speed_fps,
    direction_rad,
    shear_fps_per_ft=0.0,
    veer_rad_per_ft=0.0,
    reference_altitude_ft=0.0,
    vertical_fps=0.0,
):
    """A wind profile whose speed and direction change linearly with altitude.

    Speed ``speed_fps + shear_fps_per_ft (h - h_ref)`` (shear) towards the direction
    ``direction_rad + veer_rad_per_ft (h - h_ref)`` (veer), measured from n1 towards n2:
    W_x = speed cos(direction), W_y = speed sin(direction); W_z = ``vertical_fps`` (down).

    Returns
    -------
    tuple of 4 ndarray
        ``(altitude_ft, W_x_fps, W_y_fps, W_z_fps)`` for :func:`spatial_aux`.

    Examples
    --------
    >>> alt, wx, wy, wz = shear_veer_profile([0.0, 1000.0], 10.0, 0.0, 0.01, np.pi / 2000)
    >>> np.round(wx, 9).tolist(), np.round(wy, 9).tolist()
    ([10.0, 0.0], [0.0, 20.0])
    """
    alt = require_finite_array("altitude_ft", altitude_ft).ravel()
    if alt.size > 1 and np.any(np.diff(alt) <= 0.0):
        raise ValueError("altitude_ft: must increase strictly")
    dh = alt - require_finite("reference_altitude_ft", reference_altitude_ft)
    speed = (
        require_finite("speed_fps", speed_fps)
        + require_finite("shear_fps_per_ft", shear_fps_per_ft) * dh
    )
    direction = (
        require_finite("direction_rad", direction_rad)
        + require_finite("veer_rad_per_ft", veer_rad_per_ft) * dh
    )
    wz = np.full_like(alt, require_finite("vertical_fps", vertical_fps))
    return alt, speed * np.cos(direction), speed * np.sin(direction), wz


@nb.njit(cache=NUMBA_CACHE, parallel=PRANGE_ONLY, nogil=True)
def run_spatial(S0, P, U, aux, h, nsteps, every):
    """The cached batch entry point of :func:`spatial_deriv`."""
    return run_batch(spatial_deriv, S0, P, U, aux, h, nsteps, every)
