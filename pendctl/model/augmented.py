"""Compiled right-hand side of the baseline model with every candidate augmentation.

The diagnosis fits each candidate effect (docs/effects.md) as the baseline plus a few
extra parameters; all of them live in this one kernel, each switched off by a zero parameter,
so a candidate's fit differs from the baseline's only in which extras are free. The
baseline terms are the formulas of :mod:`pendctl.model.formulas` and the wind of
:mod:`pendctl.model.planar`; the right-hand side has the planar models' signature and
``aux`` convention and runs through the one integrator. The candidate forms are
deliberately simple and are not the truth forms of :mod:`pendctl.gapbench.truth`.

Extra states: ``cn_lag`` (lagged normal-force coefficient), ``e_ft`` and ``e_dot_fps``
(riser stretch and its rate). Extra parameters (``Q_*``, after the baseline layout):

- ``Q_CL``: linear damping of the capsule's air-relative velocity, lbf/(ft/s);
- ``Q_TAU``, ``Q_LAGF``: a fraction LAGF of the static C_N responds through a first-order
  lag of time constant TAU, s, the rest at once (the one-term indicial approximation;
  TAU = 0 is quasi-steady); the C_Nadot rate term stays instantaneous;
- ``Q_MU``: normal added mass of the canopy, m_n = Q_MU m_C: the reaction
  -m_n (a_C . b3) b3 on the canopy, with a_C . b3 = a_CM . b3 + R_C theta_ddot, couples the
  CM's b3-acceleration and theta_ddot (the axial added mass is left out);
- ``Q_WB``, ``Q_ZB``: bounce frequency (rad/s) and damping ratio of a linear riser
  stretch mode driven by the axial force (0 = rigid);
- ``Q_KH``: inverse scale height of an exponential atmosphere rho0 exp(-h KH), 1/ft;
- ``Q_C5``, ``Q_C7``: quintic and septic terms of C_N, C5 (alpha^5 - alpha_o^4 alpha) /
  alpha_o^4 + C7 (alpha^7 - alpha_o^6 alpha) / alpha_o^6 (zeros kept at +/- alpha_o);
- ``Q_CNAD2``: C_Nadot(alpha) = C_Nadot (1 + CNAD2 alpha^2);
- ``Q_RINF``, ``Q_TINF``: inflation, S(t) = S (1 - RINF exp(-t / TINF)).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..core.numbacache import NUMBA_CACHE
from .formulas import (
    axial_coefficient_cubic,
    external_force,
    normal_coefficient_cubic,
    point_air_velocity,
    swing_acceleration,
    unsteady_normal_coefficient,
)
from .integrator import PRANGE_ONLY, run_batch
from .planar import (
    N_P,
    P_AO,
    P_CA0,
    P_CAA,
    P_CNA,
    P_CNAD,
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
    PlanarModel,
    canopy_flow,
)

__all__ = [
    "Q_CL", "Q_TAU", "Q_MU", "Q_WB", "Q_ZB", "Q_KH", "Q_C5", "Q_CNAD2", "Q_RINF", "Q_TINF",
    "Q_C7", "Q_LAGF", "N_Q", "N_AUG", "aug_deriv", "start_lag_states", "AUGMENTED",
]  # fmt: skip

(Q_CL, Q_TAU, Q_MU, Q_WB, Q_ZB, Q_KH, Q_C5, Q_CNAD2, Q_RINF, Q_TINF, Q_C7,
 Q_LAGF) = range(N_P, N_P + 12)  # fmt: skip
N_Q = N_P + 12
N_AUG = 9  # x, z, u, w, theta, theta_dot, cn_lag, e_ft, e_dot_fps


@nb.njit(cache=NUMBA_CACHE, inline="always")
def aug_deriv(t, s, p, u, aux, out):
    """The baseline full model plus every candidate term; writes ds/dt into ``out``."""
    th = s[4]
    thd = s[5]
    cth, sth, wx, wz, vx, vz = canopy_flow(t, s, p, u, aux)
    rc = p[P_RC]
    m = p[P_MC] + p[P_ML]
    # The canopy moves along -b1 relative to the CM as the riser stretches.
    stretch_rate = s[8] * p[P_ML] / m
    vx = vx - stretch_rate * sth
    vz = vz - stretch_rate * cth
    rho = p[P_RHO]
    if p[Q_KH] != 0.0:
        rho = rho * math.exp(-p[Q_KH] * (p[P_H0] - s[1]))
    q = 0.5 * rho * (vx * vx + vz * vz)
    alpha = th - math.atan2(vx, vz)
    ao = p[P_AO]
    a2 = alpha * alpha
    ca = axial_coefficient_cubic(alpha, p[P_CA0], p[P_CAA], ao)
    cn = normal_coefficient_cubic(alpha, p[P_CNA], ao)
    cn += p[Q_C5] * (a2 * a2 * alpha - ao**4 * alpha) / ao**4
    cn += p[Q_C7] * (a2 * a2 * a2 * alpha - ao**6 * alpha) / ao**6
    cnad = p[P_CNAD] * (1.0 + p[Q_CNAD2] * a2)
    cn_total = unsteady_normal_coefficient(cn, cnad, thd, p[P_SIGN])
    area = p[P_S]
    if p[Q_RINF] != 0.0 and p[Q_TINF] > 0.0:
        area = area * (1.0 - p[Q_RINF] * math.exp(-t / p[Q_TINF]))
    nqs = p[P_N] * q * area
    if p[Q_TAU] > 0.0:
        out[6] = (cn - s[6]) / p[Q_TAU]
        cn_used = cn_total - p[Q_LAGF] * (cn - s[6])
    else:
        out[6] = 0.0
        cn_used = cn_total
    f_axial = nqs * ca
    f_normal = -nqs * cn_used
    fx, fz = external_force(f_axial, f_normal, p[P_WC] + p[P_WL], cth, sth)
    torque = 0.0
    if p[Q_CL] != 0.0:
        # Linear damping of the capsule's air velocity (the capsule is R_L below the CM).
        rl = p[P_L] - rc
        vlx, vlz = point_air_velocity(s[2] - wx, s[3] - wz, -rl, thd, cth, sth)
        flx = -p[Q_CL] * vlx
        flz = -p[Q_CL] * vlz
        fx += flx
        fz += flz
        torque = rl * (cth * flx - sth * flz)
    out[0] = s[2]
    out[1] = s[3]
    out[4] = thd
    inertia = p[P_MC] * p[P_ML] * p[P_L] ** 2 / m
    thdd = swing_acceleration(p[P_MC] * p[P_G] - p[P_WC], sth, f_normal, p[P_MC] * p[P_L])
    thdd += torque / inertia
    if p[Q_MU] != 0.0:
        # Added-mass reaction on the canopy: (m + m_n) a3 + m_n R_C thdd = f3 and
        # m_n a3 + (m_C L + m_n R_C) thdd = m_C L thdd_rigid; a1 = f1 / m.
        m_n = p[Q_MU] * p[P_MC]
        mcl = p[P_MC] * p[P_L]
        f1 = fx * sth + fz * cth
        f3 = -fx * cth + fz * sth
        det = (m + m_n) * (mcl + m_n * rc) - m_n * m_n * rc
        a3 = (f3 * (mcl + m_n * rc) - m_n * rc * mcl * thdd) / det
        thdd = ((m + m_n) * mcl * thdd - m_n * f3) / det
        a1 = f1 / m
        out[2] = a1 * sth - a3 * cth
        out[3] = a1 * cth + a3 * sth
    else:
        out[2] = fx / m
        out[3] = fz / m
    out[5] = thdd
    if p[Q_WB] > 0.0:
        # Stretch driven by the axial force about its steady value (the weight).
        wb = p[Q_WB]
        m_red = p[P_MC] * p[P_ML] / m
        out[7] = s[8]
        out[8] = -wb * wb * s[7] - 2.0 * p[Q_ZB] * wb * s[8] + (f_axial - p[P_WC] - p[P_WL]) / m_red
    else:
        out[7] = 0.0
        out[8] = 0.0


@nb.njit(cache=NUMBA_CACHE)
def start_lag_states(S0, P, U, aux):
    """Start each lag state at its quasi-steady C_N (out[6] = (C_N - s6) / TAU with s6 = 0).

    Rows without a lag (TAU = 0) are left as given. Returns a new array.
    """
    S = S0.copy()
    tmp = np.empty(S.shape[1])
    for b in range(S.shape[0]):
        if P[b, Q_TAU] > 0.0:
            S[b, 6] = 0.0
            aug_deriv(0.0, S[b], P[b], U[b], aux, tmp)
            S[b, 6] = tmp[6] * P[b, Q_TAU]
    return S


@nb.njit(cache=NUMBA_CACHE, parallel=PRANGE_ONLY, nogil=True)
def run_augmented(S0, P, U, aux, h, nsteps, every):
    return run_batch(aug_deriv, S0, P, U, aux, h, nsteps, every)


AUGMENTED = PlanarModel(
    "augmented",
    aug_deriv,
    (
        "x_ft",
        "z_ft",
        "u_fps",
        "w_fps",
        "theta_rad",
        "theta_dot_rad_s",
        "cn_lag",
        "stretch_ft",
        "stretch_rate_fps",
    ),
    N_Q,
    run_augmented,
    takes_inputs=True,
    prepare=start_lag_states,
)
