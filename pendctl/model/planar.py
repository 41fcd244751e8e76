"""The compiled right-hand sides of the planar dumbbell: the full model and the rotational one.

Full model (Eqs. 1-2, docs/conventions.md): states ``x, z, u, w, theta, theta_dot`` (CM
position and inertial velocity in (n1, n3), z down; swing angle and rate); inputs the
horizontal and vertical winds. Rotational model (Eq. 11 with the pinned sign): V held at
the steady descent, alpha from Eq. 13. Both take the integrator's signature
``rhs(t, s, p, u, aux, out)`` (:mod:`pendctl.model.integrator`) with

- ``p`` the parameter row of layout ``P_*`` below (:func:`pendctl.models.pack_params` builds it);
- ``u`` the wind tables, row 0 the horizontal wind W_x (+n1), row 1 the vertical wind W_z
  (+down), ft/s, sampled every ``aux[1]`` s from ``aux[0]`` (empty: still air);
- ``aux = (wind_t0_s, wind_dt_s, density_altitude_ft, density_slug_ft3, alpha_table,
  CN_table, CA_table, CNadot_table)``: an empty density table means constant
  ``p[P_RHO]``, empty aerodynamic tables the cubic of Eqs. 5-6.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..core.numbacache import NUMBA_CACHE
from .formulas import (
    axial_coefficient_cubic,
    external_force,
    normal_coefficient_cubic,
    point_air_velocity,
    swing_acceleration,
    table_value,
    uniform_table_value,
    unsteady_normal_coefficient,
)
from .integrator import PRANGE_ONLY, run_batch

__all__ = [
    "P_S", "P_L", "P_WL", "P_WC", "P_MC", "P_RC", "P_N", "P_RHO", "P_CA0", "P_CAA", "P_AO",
    "P_CNA", "P_CNAD", "P_ML", "P_G", "P_SIGN", "P_VSS", "P_H0", "N_P",
    "FULL_STATES", "ROT_STATES", "full_deriv", "rot_deriv", "planar_aux", "PlanarModel",
    "FULL", "ROTATIONAL",
    "aerodynamic_coefficients", "wind_at", "canopy_flow",
]  # fmt: skip

# Parameter row layout (one row per trajectory in batch mode).
P_S, P_L, P_WL, P_WC, P_MC, P_RC, P_N, P_RHO = 0, 1, 2, 3, 4, 5, 6, 7
P_CA0, P_CAA, P_AO, P_CNA, P_CNAD = 8, 9, 10, 11, 12
P_ML, P_G, P_SIGN, P_VSS, P_H0 = 13, 14, 15, 16, 17
N_P = 18

FULL_STATES = ("x_ft", "z_ft", "u_fps", "w_fps", "theta_rad", "theta_dot_rad_s")
ROT_STATES = ("theta_rad", "theta_dot_rad_s")


@nb.njit(cache=NUMBA_CACHE, inline="always")
def aerodynamic_coefficients(alpha, p, tab_a, tab_cn, tab_ca, tab_cnad):
    """(C_A, C_N, C_Nadot) at alpha: the cubic of Eqs. 5-6, or the tables when given."""
    if tab_a.size == 0:
        ao = p[P_AO]
        ca = axial_coefficient_cubic(alpha, p[P_CA0], p[P_CAA], ao)
        cn = normal_coefficient_cubic(alpha, p[P_CNA], ao)
        return ca, cn, p[P_CNAD]
    ca = table_value(alpha, tab_a, tab_ca)
    cn = table_value(alpha, tab_a, tab_cn)
    cnad = table_value(alpha, tab_a, tab_cnad)
    return ca, cn, cnad


@nb.njit(cache=NUMBA_CACHE, inline="always")
def wind_at(t, u, aux):
    """(W_x, W_z) at time t from the trajectory's wind tables ``u``; zero when absent."""
    if u.shape[0] == 0:
        return 0.0, 0.0
    return uniform_table_value(t, aux[0], aux[1], u[0]), uniform_table_value(
        t, aux[0], aux[1], u[1]
    )


@nb.njit(cache=NUMBA_CACHE, inline="always")
def canopy_flow(t, s, p, u, aux):
    """(cos theta, sin theta, W_x, W_z, v_x, v_z): the canopy's air-relative velocity.

    From a planar state (x, z, u, w, theta, theta_dot, ...) and the trajectory's winds.
    """
    cth = math.cos(s[4])
    sth = math.sin(s[4])
    wx, wz = wind_at(t, u, aux)
    vx, vz = point_air_velocity(s[2] - wx, s[3] - wz, p[P_RC], s[5], cth, sth)
    return cth, sth, wx, wz, vx, vz


@nb.njit(cache=NUMBA_CACHE, inline="always")
def full_deriv(t, s, p, u, aux, out):
    """Eqs. 1-2 with the aerodynamics of docs/conventions.md; writes ds/dt into ``out``."""
    th = s[4]
    thd = s[5]
    cth, sth, _, _, vx, vz = canopy_flow(t, s, p, u, aux)
    d_h = aux[2]
    rho = p[P_RHO] if d_h.size == 0 else table_value(p[P_H0] - s[1], d_h, aux[3])
    q = 0.5 * rho * (vx * vx + vz * vz)
    alpha = th - math.atan2(vx, vz)
    ca, cn, cnad = aerodynamic_coefficients(alpha, p, aux[4], aux[5], aux[6], aux[7])
    nqs = p[P_N] * q * p[P_S]
    f_axial = nqs * ca
    f_normal = -nqs * unsteady_normal_coefficient(cn, cnad, thd, p[P_SIGN])
    fx, fz = external_force(f_axial, f_normal, p[P_WC] + p[P_WL], cth, sth)
    m = p[P_MC] + p[P_ML]
    out[0] = s[2]
    out[1] = s[3]
    out[2] = fx / m
    out[3] = fz / m
    out[4] = thd
    out[5] = swing_acceleration(p[P_MC] * p[P_G] - p[P_WC], sth, f_normal, p[P_MC] * p[P_L])


@nb.njit(cache=NUMBA_CACHE, inline="always")
def rot_deriv(t, s, p, u, aux, out):
    """Eq. 11 with the pinned sign: V held at steady descent, alpha from Eq. 13."""
    th = s[0]
    thd = s[1]
    vss = p[P_VSS]
    alpha = th + p[P_RC] * thd / vss
    _, cn, cnad = aerodynamic_coefficients(alpha, p, aux[4], aux[5], aux[6], aux[7])
    nqs = p[P_N] * 0.5 * p[P_RHO] * vss * vss * p[P_S]
    f_normal = -nqs * unsteady_normal_coefficient(cn, cnad, thd, p[P_SIGN])
    out[0] = thd
    out[1] = swing_acceleration(
        p[P_MC] * p[P_G] - p[P_WC], math.sin(th), f_normal, p[P_MC] * p[P_L]
    )


_EMPTY = np.empty(0)


def planar_aux(wind_t0_s=0.0, wind_dt_s=1.0, density=None, aero_tables=None):
    """The shared ``aux`` tuple of the planar models (see the module docstring).

    ``density`` is ``(altitude_ft, rho_slug_ft3)`` or None (constant ``P_RHO``);
    ``aero_tables`` is ``(alpha, CN, CA, CNadot)`` or None (the cubic).
    """
    d_h, d_rho = density if density is not None else (_EMPTY, _EMPTY)
    ta, tcn, tca, tcnad = aero_tables if aero_tables is not None else (_EMPTY,) * 4
    arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in (d_h, d_rho, ta, tcn, tca, tcnad)]
    return (float(wind_t0_s), float(wind_dt_s), *arrays)


@dataclass(frozen=True)
class PlanarModel:
    """A compiled planar model as the simulator runs it.

    Attributes
    ----------
    name : str
    rhs : numba dispatcher
        The right-hand side ``rhs(t, s, p, u, aux, out)``.
    state_names : tuple of str
    n_params : int
        Width of a parameter row.
    runner : numba dispatcher
        The cached batch entry point (:func:`pendctl.model.integrator.run_batch` with
        ``rhs`` fixed).
    takes_inputs : bool
        Whether the model reads the wind tables and the density profile.
    prepare : callable or None
        ``prepare(S0, P, U, aux) -> S0``: initial values of internal states the caller
        does not set (e.g. a lag state at its quasi-steady value).
    """

    name: str
    rhs: Callable
    state_names: tuple
    n_params: int
    runner: Callable
    takes_inputs: bool
    prepare: Callable | None = None


@nb.njit(cache=NUMBA_CACHE, parallel=PRANGE_ONLY, nogil=True)
def run_full(S0, P, U, aux, h, nsteps, every):
    return run_batch(full_deriv, S0, P, U, aux, h, nsteps, every)


@nb.njit(cache=NUMBA_CACHE, parallel=PRANGE_ONLY, nogil=True)
def run_rotational(S0, P, U, aux, h, nsteps, every):
    return run_batch(rot_deriv, S0, P, U, aux, h, nsteps, every)


FULL = PlanarModel("full", full_deriv, FULL_STATES, N_P, run_full, takes_inputs=True)
ROTATIONAL = PlanarModel(
    "rotational", rot_deriv, ROT_STATES, N_P, run_rotational, takes_inputs=False
)
