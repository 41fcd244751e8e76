"""An independent, deliberately plain formulation of the pinned conventions, for tests only.

Written from docs/conventions.md with frame vectors (b1, b3) and force vectors rather than the
scalar expressions of pendctl's kernels, integrated with scipy's DOP853.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

G = 32.174


def full_derivative(t, s, p, wind=lambda t: (0.0, 0.0), sign=1.0):
    x, z, u, w, th, thd = s
    b1 = np.array([math.sin(th), math.cos(th)])  # (n1, n3) components
    b3 = np.array([-math.cos(th), math.sin(th)])
    wx, wz = wind(t)
    R_C = p.L_ft - p.R_L_ft
    v_c = np.array([u - wx, w - wz]) + R_C * thd * b3
    V = float(np.linalg.norm(v_c))
    q = 0.5 * p.rho_slug_ft3 * V**2
    alpha = th - math.atan2(v_c[0], v_c[1])
    ao = p.alpha_o
    C_A = p.CA0 + 0.5 * p.CA_alpha * ao * (alpha**2 / ao**2 - 1)
    C_N = p.CN_alpha / (2 * ao**2) * (alpha**3 - ao**2 * alpha) - sign * p.CN_alphadot * thd
    n = p.n_chutes
    A_x = n * q * p.S_ref_ft2 * C_A
    A_z = -n * q * p.S_ref_ft2 * C_N
    m_L = p.W_L_lbf / G
    force = -A_x * b1 + A_z * b3 + np.array([0.0, p.W_C_lbf + p.W_L_lbf])
    acc = force / (p.m_C_slug + m_L)
    thdd = -((p.m_C_slug * G - p.W_C_lbf) * math.sin(th) - A_z) / (p.m_C_slug * p.L_ft)
    return [u, w, acc[0], acc[1], thd, thdd]


def steady_speed(p):
    ca0 = p.CA0 - 0.5 * p.CA_alpha * p.alpha_o
    q = (p.W_C_lbf + p.W_L_lbf) / (p.n_chutes * p.S_ref_ft2 * ca0)
    return math.sqrt(2 * q / p.rho_slug_ft3), q


def rotational_derivative(t, s, p, sign=1.0):
    th, thd = s
    V, q = steady_speed(p)
    alpha = th + (p.L_ft - p.R_L_ft) * thd / V
    ao = p.alpha_o
    C_N = p.CN_alpha / (2 * ao**2) * (alpha**3 - ao**2 * alpha) - sign * p.CN_alphadot * thd
    A_z = -p.n_chutes * q * p.S_ref_ft2 * C_N
    thdd = -((p.m_C_slug * G - p.W_C_lbf) * math.sin(th) - A_z) / (p.m_C_slug * p.L_ft)
    return [thd, thdd]


def integrate(fun, s0, duration, dt, rtol=1e-11, atol=1e-12, **kw):
    t = np.arange(int(round(duration / dt)) + 1) * dt
    r = solve_ivp(
        lambda tt, ss: fun(tt, ss, **kw), (0, t[-1]), s0, t_eval=t, rtol=rtol, atol=atol,
        method="DOP853",
    )  # fmt: skip
    return t, r.y.T


def amplitude_and_period(t, theta, t_start_s):
    """docs/cli.md: half peak-to-peak over whole periods; period from upward zero crossings."""
    m = t >= t_start_s
    tt, y = t[m], theta[m]
    i = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    tc = tt[i] - y[i] * (tt[i + 1] - tt[i]) / (y[i + 1] - y[i])
    whole = (tt >= tc[0]) & (tt <= tc[-1])
    return 0.5 * np.ptp(y[whole]), float(np.mean(np.diff(tc)))
