"""Compiled right-hand sides and the fixed-step integrator behind :mod:`pendctl.simulation`.

The integrator is the 5th-order Dormand-Prince formula used with a fixed step, compiled
with numba. Why fixed: the output-error estimator differentiates simulated outputs with
respect to parameters by central differences, which needs outputs that depend smoothly on
the parameters (an adaptive step sequence would not), and the sampled wind tables have
kinks at every sample that make a step-size controller thrash. Why 5th order: measured on
the full ``cdt311`` model over 900 s (max |theta| difference against DOP853 at rtol 1e-13),
DP5 with h = 0.1 s reaches 2e-7 rad for the cost of RK4 with h = 0.05 s (2e-6 rad); DP5
with h = 0.05 s gives 2.4e-9 rad, and 0.2 s gives 1.6e-5 rad (the h^5 law within a
factor). A batch runs in parallel over trajectories (``prange``), each one sequentially.
The kernels are compiled without ``fastmath``: reassociation would let two compilations of
the same code (a fresh one and a cached one, in different processes) round differently,
and Monte Carlo results must be bit-identical whichever process computes them.

The parameter vector layout is ``P_*`` below; :func:`pendctl.models.pack_params`
builds it from a :class:`~pendctl.params.Parameters`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Parameter vector layout (one row per trajectory in batch mode).
P_S, P_L, P_WL, P_WC, P_MC, P_RC, P_N, P_RHO = 0, 1, 2, 3, 4, 5, 6, 7
P_CA0, P_CAA, P_AO, P_CNA, P_CNAD = 8, 9, 10, 11, 12
P_ML, P_G, P_SIGN, P_VSS, P_H0 = 13, 14, 15, 16, 17
N_P = 18

N_FULL = 6  # x, z, u, w, theta, theta_dot
N_ROT = 2  # theta, theta_dot


@nb.njit(cache=True, inline="always")
def _aero(alpha, P, tab_a, tab_cn, tab_ca, tab_cnad):
    """(C_A, C_N, C_Nadot) at alpha: the cubic of Eqs. 5-6, or the table when given."""
    if tab_a.size == 0:
        ao = P[P_AO]
        ca = P[P_CA0] + 0.5 * P[P_CAA] * ao * (alpha * alpha / (ao * ao) - 1.0)
        cn = P[P_CNA] / (2.0 * ao * ao) * (alpha * alpha * alpha - ao * ao * alpha)
        return ca, cn, P[P_CNAD]
    ca = np.interp(alpha, tab_a, tab_ca)
    cn = np.interp(alpha, tab_a, tab_cn)
    cnad = np.interp(alpha, tab_a, tab_cnad)
    return ca, cn, cnad


@nb.njit(cache=True, inline="always")
def _wind(t, w_t0, w_dt, w_x, w_z):
    """Linear interpolation of the uniformly sampled wind tables; zero when absent."""
    nw = w_x.size
    if nw == 0:
        return 0.0, 0.0
    if nw == 1:
        return w_x[0], w_z[0]
    r = (t - w_t0) / w_dt
    if r <= 0.0:
        return w_x[0], w_z[0]
    i = int(r)
    if i >= nw - 1:
        return w_x[nw - 1], w_z[nw - 1]
    f = r - i
    return w_x[i] + f * (w_x[i + 1] - w_x[i]), w_z[i] + f * (w_z[i + 1] - w_z[i])


@nb.njit(cache=True)
def full_deriv(t, s, P, w_t0, w_dt, w_x, w_z, d_h, d_rho, tab_a, tab_cn, tab_ca, tab_cnad, out):
    """Eqs. 1-2 with the aerodynamics of conventions.md; writes ds/dt into ``out``."""
    th = s[4]
    thd = s[5]
    cth = math.cos(th)
    sth = math.sin(th)
    wx, wz = _wind(t, w_t0, w_dt, w_x, w_z)
    rc = P[P_RC]
    # Air-relative velocity of the canopy: CM velocity - wind + R_C theta_dot b3.
    vx = s[2] - wx - rc * thd * cth
    vz = s[3] - wz + rc * thd * sth
    if d_h.size == 0:
        rho = P[P_RHO]
    else:
        rho = np.interp(P[P_H0] - s[1], d_h, d_rho)
    q = 0.5 * rho * (vx * vx + vz * vz)
    alpha = th - math.atan2(vx, vz)
    ca, cn, cnad = _aero(alpha, P, tab_a, tab_cn, tab_ca, tab_cnad)
    nqs = P[P_N] * q * P[P_S]
    ax = nqs * ca
    az = -nqs * (cn - P[P_SIGN] * cnad * thd)
    m = P[P_MC] + P[P_ML]
    out[0] = s[2]
    out[1] = s[3]
    out[2] = -(ax * sth + az * cth) / m
    out[3] = (P[P_WC] + P[P_WL] - ax * cth + az * sth) / m
    out[4] = thd
    out[5] = -((P[P_MC] * P[P_G] - P[P_WC]) * sth - az) / (P[P_MC] * P[P_L])


@nb.njit(cache=True)
def rot_deriv(t, s, P, tab_a, tab_cn, tab_ca, tab_cnad, out):
    """Eq. 11 with the pinned sign: V held at steady descent, alpha from Eq. 13."""
    th = s[0]
    thd = s[1]
    vss = P[P_VSS]
    alpha = th + P[P_RC] * thd / vss
    ca, cn, cnad = _aero(alpha, P, tab_a, tab_cn, tab_ca, tab_cnad)
    nqs = P[P_N] * 0.5 * P[P_RHO] * vss * vss * P[P_S]
    az = -nqs * (cn - P[P_SIGN] * cnad * thd)
    out[0] = thd
    out[1] = -((P[P_MC] * P[P_G] - P[P_WC]) * math.sin(th) - az) / (P[P_MC] * P[P_L])


# Dormand-Prince 5(4) tableau, used here as a fixed-step 5th-order method (6 stages).
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])


@nb.njit(cache=True)
def _stage_state(s, k, st, h, tmp):
    for m in range(s.size):
        acc = s[m]
        for r in range(st):
            acc += h * _A[st, r] * k[r, m]
        tmp[m] = acc


@nb.njit(cache=True)
def _step_update(s, k, h):
    for m in range(s.size):
        acc = 0.0
        for st in range(6):
            acc += _B[st] * k[st, m]
        s[m] += h * acc


@nb.njit(cache=True)
def _dp5_full(s0, P, h, nsteps, every, w_t0, w_dt, w_x, w_z, d_h, d_rho, ta, tcn, tca, tcnad, Y):
    n = s0.size
    s = s0.copy()
    k = np.empty((6, n))
    tmp = np.empty(n)
    Y[0, :] = s
    j = 1
    for i in range(nsteps):
        t = i * h
        for st in range(6):
            _stage_state(s, k, st, h, tmp)
            full_deriv(
                t + _C[st] * h, tmp, P, w_t0, w_dt, w_x, w_z, d_h, d_rho, ta, tcn, tca, tcnad, k[st]
            )
        _step_update(s, k, h)
        if (i + 1) % every == 0:
            Y[j, :] = s
            j += 1


@nb.njit(cache=True)
def _dp5_rot(s0, P, h, nsteps, every, ta, tcn, tca, tcnad, Y):
    s = s0.copy()
    k = np.empty((6, 2))
    tmp = np.empty(2)
    Y[0, :] = s
    j = 1
    for i in range(nsteps):
        t = i * h
        for st in range(6):
            _stage_state(s, k, st, h, tmp)
            rot_deriv(t + _C[st] * h, tmp, P, ta, tcn, tca, tcnad, k[st])
        _step_update(s, k, h)
        if (i + 1) % every == 0:
            Y[j, :] = s
            j += 1


@nb.njit(cache=True, parallel=True)
def integrate_full_batch(
    S0, P, h, nsteps, every, w_t0, w_dt, W_x, W_z, d_h, d_rho, ta, tcn, tca, tcnad
):
    """Fixed-step DP5 over a batch.

    S0 (B, 6), P (B, N_P), W_x/W_z (B, Nw) or (B, 0); returns states (B, T, 6).
    """
    nb_ = S0.shape[0]
    nout = nsteps // every + 1
    Y = np.empty((nb_, nout, N_FULL))
    for b in nb.prange(nb_):
        _dp5_full(
            S0[b], P[b], h, nsteps, every, w_t0, w_dt, W_x[b], W_z[b], d_h, d_rho,
            ta, tcn, tca, tcnad, Y[b],
        )  # fmt: skip
    return Y


@nb.njit(cache=True, parallel=True)
def integrate_rot_batch(S0, P, h, nsteps, every, ta, tcn, tca, tcnad):
    """Fixed-step DP5 of the rotational model: S0 (B, 2), P (B, N_P); returns (B, T, 2)."""
    nb_ = S0.shape[0]
    nout = nsteps // every + 1
    Y = np.empty((nb_, nout, N_ROT))
    for b in nb.prange(nb_):
        _dp5_rot(S0[b], P[b], h, nsteps, every, ta, tcn, tca, tcnad, Y[b])
    return Y
