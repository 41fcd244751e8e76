"""The laboratory pendulum and its candidate terms, as a model of the one integrator.

One right-hand side covers the baseline and every dynamic candidate of the pendulum
family of the diagnosis (an inactive term has a zero coefficient):

    theta_ddot = -(omega0^2 sin(theta) + k3 theta^3)
                 - c theta_dot - mu tanh(theta_dot / eps) - q theta_dot |theta_dot|

It runs through :func:`pendctl.model.integrator.integrate_batch`: a fixed step sequence
keeps the outputs smooth in the parameters, which the central-difference sensitivities of
the output-error estimator need.

Examples
--------
A small undamped swing is the linear pendulum's cosine (to the 2.5e-6 rad that the
amplitude-dependent period, omega0 (1 - A^2 / 16), moves it by over 5 s):

>>> import numpy as np
>>> Y = simulate_batch(np.array([[0.01, 0.0]]), np.array([[8.0, 0, 0, 0, 0, 0.01]]),
...                    0.001, 10, 501, 0)
>>> t = np.arange(501) * 0.01
>>> bool(np.max(np.abs(Y[0, :, 0] - 0.01 * np.cos(8.0 * t))) < 1e-5)
True
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..core.numbacache import NUMBA_CACHE
from .integrator import PRANGE_ONLY, integrate_batch, run_batch

__all__ = ["Q_OMEGA0", "Q_C", "Q_MU", "Q_Q", "Q_K3", "Q_EPS", "N_Q", "pendulum_deriv",
           "simulate_batch"]  # fmt: skip

# Parameter row layout.
Q_OMEGA0, Q_C, Q_MU, Q_Q, Q_K3, Q_EPS = 0, 1, 2, 3, 4, 5
N_Q = 6


@nb.njit(cache=NUMBA_CACHE, inline="always")
def pendulum_deriv(t, s, q, u, aux, out):
    """d(theta, theta_dot)/dt for the parameter row ``q``; writes into ``out``."""
    th = s[0]
    w = s[1]
    w0 = q[Q_OMEGA0]
    out[0] = w
    out[1] = (
        -(w0 * w0 * math.sin(th) + q[Q_K3] * th * th * th)
        - q[Q_C] * w
        - q[Q_MU] * math.tanh(w / q[Q_EPS])
        - q[Q_Q] * w * abs(w)
    )


@nb.njit(cache=NUMBA_CACHE, parallel=PRANGE_ONLY, nogil=True)
def run_pendulum(S0, P, U, aux, h, nsteps, every):
    return run_batch(pendulum_deriv, S0, P, U, aux, h, nsteps, every)


def simulate_batch(S0, Q, h, n_sub, n_forward, n_back):
    """States on a uniform grid for a batch of initial states and parameter rows.

    Parameters
    ----------
    S0 : ndarray (B, 2)
        (theta, theta_dot) at the grid point ``n_back``.
    Q : ndarray (B, N_Q)
        Parameter rows.
    h : float
        Integration step; the grid spacing is ``n_sub * h``.
    n_sub : int
        Integration steps per grid interval.
    n_forward : int
        Grid points from the start on (the start included).
    n_back : int
        Extra grid points before the start, integrated backwards (for a delayed channel).

    Returns
    -------
    ndarray (B, n_back + n_forward, 2)
    """
    S0 = np.ascontiguousarray(S0, dtype=np.float64)
    B = S0.shape[0]
    U = np.empty((B, 0, 0))
    n_sub, n_forward, n_back = int(n_sub), int(n_forward), int(n_back)
    Y = np.empty((B, n_back + n_forward, 2))
    aux = (0.0,)  # the pendulum reads no shared tables

    def run(step, nsteps):
        return integrate_batch(
            pendulum_deriv, S0, Q, U, aux, step, nsteps, n_sub, runner=run_pendulum
        )

    Y[:, n_back:] = run(h, (n_forward - 1) * n_sub)
    if n_back > 0:
        Y[:, : n_back + 1] = run(-h, n_back * n_sub)[:, ::-1]
    return Y
