"""Compiled right-hand side of the baseline model with every candidate augmentation.

The diagnosis fits each candidate effect (effects.md) as the baseline plus a few extra
parameters; all of them live in this one kernel, each switched off by a zero parameter,
so a candidate's fit differs from the baseline's only in which extras are free. The
baseline terms come from :mod:`pendctl._kernels` (same aerodynamics, same wind and
integrator tableau); the candidate forms are deliberately simple and are not the truth
forms of :mod:`pendctl.diagnosis.truth`.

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

from .. import _kernels as K

(Q_CL, Q_TAU, Q_MU, Q_WB, Q_ZB, Q_KH, Q_C5, Q_CNAD2, Q_RINF, Q_TINF, Q_C7,
 Q_LAGF) = range(K.N_P, K.N_P + 12)  # fmt: skip
N_Q = K.N_P + 12
N_AUG = 9  # x, z, u, w, theta, theta_dot, cn_lag, e_ft, e_dot_fps


@nb.njit(cache=True)
def aug_deriv(t, s, P, w_t0, w_dt, w_x, w_z, out):
    th = s[4]
    thd = s[5]
    cth = math.cos(th)
    sth = math.sin(th)
    wx, wz = K._wind(t, w_t0, w_dt, w_x, w_z)
    rc = P[K.P_RC]
    m = P[K.P_MC] + P[K.P_ML]
    # The canopy moves along -b1 relative to the CM as the riser stretches.
    stretch_rate = s[8] * P[K.P_ML] / m
    vx = s[2] - wx - rc * thd * cth - stretch_rate * sth
    vz = s[3] - wz + rc * thd * sth - stretch_rate * cth
    rho = P[K.P_RHO]
    if P[Q_KH] != 0.0:
        rho = rho * math.exp(-P[Q_KH] * (P[K.P_H0] - s[1]))
    q = 0.5 * rho * (vx * vx + vz * vz)
    alpha = th - math.atan2(vx, vz)
    ao = P[K.P_AO]
    a2 = alpha * alpha
    ca = P[K.P_CA0] + 0.5 * P[K.P_CAA] * ao * (a2 / (ao * ao) - 1.0)
    cn = P[K.P_CNA] / (2.0 * ao * ao) * (a2 * alpha - ao * ao * alpha)
    cn += P[Q_C5] * (a2 * a2 * alpha - ao**4 * alpha) / ao**4
    cn += P[Q_C7] * (a2 * a2 * a2 * alpha - ao**6 * alpha) / ao**6
    cnad = P[K.P_CNAD] * (1.0 + P[Q_CNAD2] * a2)
    cn_total = cn - P[K.P_SIGN] * cnad * thd
    area = P[K.P_S]
    if P[Q_RINF] != 0.0 and P[Q_TINF] > 0.0:
        area = area * (1.0 - P[Q_RINF] * math.exp(-t / P[Q_TINF]))
    nqs = P[K.P_N] * q * area
    if P[Q_TAU] > 0.0:
        out[6] = (cn - s[6]) / P[Q_TAU]
        cn_used = cn_total - P[Q_LAGF] * (cn - s[6])
    else:
        out[6] = 0.0
        cn_used = cn_total
    ax = nqs * ca
    az = -nqs * cn_used
    fx = -(ax * sth + az * cth)
    fz = P[K.P_WC] + P[K.P_WL] - ax * cth + az * sth
    torque = 0.0
    if P[Q_CL] != 0.0:
        # Capsule air velocity v_CM - W - R_L theta_dot b3; linear damping force on it.
        rl = P[K.P_L] - rc
        vlx = s[2] - wx + rl * thd * cth
        vlz = s[3] - wz - rl * thd * sth
        flx = -P[Q_CL] * vlx
        flz = -P[Q_CL] * vlz
        fx += flx
        fz += flz
        torque = rl * (cth * flx - sth * flz)
    out[0] = s[2]
    out[1] = s[3]
    out[4] = thd
    inertia = P[K.P_MC] * P[K.P_ML] * P[K.P_L] ** 2 / m
    thdd = -((P[K.P_MC] * P[K.P_G] - P[K.P_WC]) * sth - az) / (P[K.P_MC] * P[K.P_L])
    thdd += torque / inertia
    if P[Q_MU] != 0.0:
        # Added-mass reaction on the canopy: (m + m_n) a3 + m_n R_C thdd = f3 and
        # m_n a3 + (m_C L + m_n R_C) thdd = m_C L thdd_rigid; a1 = f1 / m.
        m_n = P[Q_MU] * P[K.P_MC]
        mcl = P[K.P_MC] * P[K.P_L]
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
    if P[Q_WB] > 0.0:
        # Stretch driven by the axial force about its steady value (the weight).
        wb = P[Q_WB]
        m_red = P[K.P_MC] * P[K.P_ML] / m
        out[7] = s[8]
        out[8] = -wb * wb * s[7] - 2.0 * P[Q_ZB] * wb * s[8] + (ax - P[K.P_WC] - P[K.P_WL]) / m_red
    else:
        out[7] = 0.0
        out[8] = 0.0


@nb.njit(cache=True)
def _dp5_aug(s0, P, h, nsteps, every, w_t0, w_dt, w_x, w_z, Y):
    n = s0.size
    s = s0.copy()
    k = np.empty((6, n))
    tmp = np.empty(n)
    if P[Q_TAU] > 0.0:
        # The lag state starts at the quasi-steady value: out[6] = (C_N - s6) / TAU, s6 = 0.
        s[6] = 0.0
        aug_deriv(0.0, s, P, w_t0, w_dt, w_x, w_z, tmp)
        s[6] = tmp[6] * P[Q_TAU]
    Y[0, :] = s
    j = 1
    for i in range(nsteps):
        t = i * h
        for st in range(6):
            K._stage_state(s, k, st, h, tmp)
            aug_deriv(t + K._C[st] * h, tmp, P, w_t0, w_dt, w_x, w_z, k[st])
        K._step_update(s, k, h)
        if (i + 1) % every == 0:
            Y[j, :] = s
            j += 1


@nb.njit(cache=True, parallel=True)
def integrate_aug_batch(S0, P, h, nsteps, every, w_t0, w_dt, W_x, W_z):
    """Batch integration: S0 (B, 9), P (B, N_Q), W_x/W_z (B, Nw); returns (B, T, 9)."""
    nb_ = S0.shape[0]
    nout = nsteps // every + 1
    Y = np.empty((nb_, nout, N_AUG))
    for b in nb.prange(nb_):
        _dp5_aug(S0[b], P[b], h, nsteps, every, w_t0, w_dt, W_x[b], W_z[b], Y[b])
    return Y
