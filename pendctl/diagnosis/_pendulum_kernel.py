"""Compiled batch integrator of the laboratory pendulum and its candidate augmentations.

One right-hand side covers the baseline and every dynamic candidate of
:mod:`pendctl.diagnosis.pendulum` (an inactive term has a zero coefficient):

    theta_ddot = -(omega0^2 sin(theta) + k3 theta^3)
                 - c theta_dot - mu tanh(theta_dot / eps) - q theta_dot |theta_dot|

The step is the fixed-step Dormand-Prince formula of :mod:`pendctl._kernels` (whose
tableau and stage helpers are reused): a fixed step sequence keeps the outputs smooth in
the parameters, which the central-difference sensitivities of the output-error estimator
need. A batch of at least ``PARALLEL_MIN_BATCH`` rows runs in parallel over the rows
(``prange``), a smaller one on one thread.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._kernels import _stage_state, _step_update

# Parameter row layout.
Q_OMEGA0, Q_C, Q_MU, Q_Q, Q_K3, Q_EPS = 0, 1, 2, 3, 4, 5
N_Q = 6


@nb.njit(cache=True)
def pendulum_deriv(s, Q, out):
    """d(theta, theta_dot)/dt for the parameter row ``Q``; writes into ``out``."""
    th = s[0]
    w = s[1]
    w0 = Q[Q_OMEGA0]
    out[0] = w
    out[1] = (
        -(w0 * w0 * math.sin(th) + Q[Q_K3] * th * th * th)
        - Q[Q_C] * w
        - Q[Q_MU] * math.tanh(w / Q[Q_EPS])
        - Q[Q_Q] * w * abs(w)
    )


@nb.njit(cache=True)
def _dp5_run(s0, Q, h, n_sub, n_out, Y, row0, direction):
    """Integrate from ``s0``; store every ``n_sub``-th state at rows row0 +/- j of ``Y``."""
    s = s0.copy()
    k = np.empty((6, 2))
    tmp = np.empty(2)
    hs = direction * h
    for j in range(1, n_out):
        for _ in range(n_sub):
            for st in range(6):
                _stage_state(s, k, st, hs, tmp)
                pendulum_deriv(tmp, Q, k[st])
            _step_update(s, k, hs)
        Y[row0 + direction * j, 0] = s[0]
        Y[row0 + direction * j, 1] = s[1]


@nb.njit(cache=True)
def _one_row(S0, Q, h, n_sub, n_forward, n_back, Y, b):
    """Row ``b``: forward from the start, then backward over ``n_back`` grid points."""
    Y[b, n_back, 0] = S0[b, 0]
    Y[b, n_back, 1] = S0[b, 1]
    _dp5_run(S0[b], Q[b], h, n_sub, n_forward, Y[b], n_back, 1)
    if n_back > 0:
        _dp5_run(S0[b], Q[b], h, n_sub, n_back + 1, Y[b], n_back, -1)


#: Batches smaller than this run on one thread (thread start-up costs more than the work).
PARALLEL_MIN_BATCH = 8


@nb.njit(cache=True, parallel=True)
def _simulate_parallel(S0, Q, h, n_sub, n_forward, n_back):
    Y = np.empty((S0.shape[0], n_back + n_forward, 2))
    for b in nb.prange(S0.shape[0]):
        _one_row(S0, Q, h, n_sub, n_forward, n_back, Y, b)
    return Y


@nb.njit(cache=True)
def _simulate_serial(S0, Q, h, n_sub, n_forward, n_back):
    Y = np.empty((S0.shape[0], n_back + n_forward, 2))
    for b in range(S0.shape[0]):
        _one_row(S0, Q, h, n_sub, n_forward, n_back, Y, b)
    return Y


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
    Q = np.ascontiguousarray(Q, dtype=np.float64)
    run = _simulate_parallel if S0.shape[0] >= PARALLEL_MIN_BATCH else _simulate_serial
    return run(S0, Q, float(h), int(n_sub), int(n_forward), int(n_back))
