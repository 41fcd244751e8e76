"""The one fixed-step integrator: 5th-order Dormand-Prince, compiled, the model passed in.

Every model of pendctl (full, rotational, candidate-augmented, laboratory pendulum) is a
right-hand side of one signature,

    rhs(t, s, p, u, aux, out)

with ``t`` the time, ``s`` the state, ``p`` the trajectory's parameter row, ``u`` its
input tables (2-D, one row per input channel; empty for an autonomous model), ``aux``
a tuple of tables shared by the batch, and ``out`` the array that receives ds/dt. The
stepper takes the right-hand side as an argument, the way scipy's ``rk_step(fun, ...)``
serves every Runge-Kutta method, so a model differs from another only by its function.

Why a fixed step: the output-error estimator differentiates simulated outputs by central
differences, which needs outputs that are smooth in the parameters (an adaptive step
sequence is not), and the sampled wind tables have kinks at every sample that make a
step-size controller thrash. Why 5th order: on the full ``cdt311`` model over 900 s
(max |theta| difference against DOP853 at rtol 1e-13) DP5 with h = 0.1 s reaches 2e-7 rad
for the cost of RK4 at h = 0.05 s (2e-6 rad); h = 0.05 s gives 2.4e-9 rad, h = 0.2 s
1.6e-5 rad (the h^5 law within a factor). A batch runs in parallel over trajectories
(``prange``), each one sequentially. Nothing is compiled with ``fastmath``: reassociation
would let a fresh and a cached compilation round differently, and Monte Carlo results
must be bit-identical whichever process computes them.

Examples
--------
The harmonic oscillator x'' = -x over one period returns to its start:

>>> import numpy as np, numba as nb
>>> @nb.njit
... def oscillator(t, s, p, u, aux, out):
...     out[0] = s[1]
...     out[1] = -p[0] * s[0]
>>> Y = integrate_batch(oscillator, np.array([[1.0, 0.0]]), np.array([[1.0]]),
...                     np.empty((1, 0, 0)), (0.0,), 2 * np.pi / 200, 200, 200)
>>> bool(np.allclose(Y[0, -1], [1.0, 0.0], atol=1e-9))
True
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..core.numbacache import NUMBA_CACHE

__all__ = ["integrate", "integrate_batch", "run_batch", "PRANGE_ONLY"]

# Dormand-Prince 5(4) tableau, used as a fixed-step 5th-order method (6 stages; the
# embedded 4th-order weights are not needed without step-size control).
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


@nb.njit(cache=NUMBA_CACHE)
def _stage_state(s, k, stage, h, tmp):
    for m in range(s.size):
        acc = s[m]
        for r in range(stage):
            acc += h * _A[stage, r] * k[r, m]
        tmp[m] = acc


@nb.njit(cache=NUMBA_CACHE)
def _step_update(s, k, h):
    for m in range(s.size):
        acc = 0.0
        for stage in range(6):
            acc += _B[stage] * k[stage, m]
        s[m] += h * acc


# The stepper and the batch loop take the right-hand side as an argument and are inlined
# (numba IR) into each model's entry point, which names its right-hand side: there the
# model is a compile-time constant, so the entry point compiles to direct calls and can be
# cached on disk. (A function-typed argument cannot: numba keys a cache entry by argument
# types, and a function value would be a run-time pointer.)
@nb.njit(inline="always")
def integrate(rhs, s0, p, u, aux, h, nsteps, every, Y):
    """Integrate one trajectory from ``s0`` with ``nsteps`` steps of ``h`` (h < 0: backwards).

    ``Y[0]`` receives ``s0`` and ``Y[j]`` the state after ``j * every`` steps.
    """
    s = s0.copy()
    k = np.empty((6, s.size))
    tmp = np.empty(s.size)
    Y[0, :] = s
    j = 1
    for i in range(nsteps):
        t = i * h
        for stage in range(6):
            _stage_state(s, k, stage, h, tmp)
            rhs(t + _C[stage] * h, tmp, p, u, aux, k[stage])
        _step_update(s, k, h)
        if (i + 1) % every == 0:
            Y[j, :] = s
            j += 1


#: Parallel compilation that turns only ``prange`` loops into threads: the array
#: statements of the stepper stay sequential code inside each trajectory.
PRANGE_ONLY = {
    "prange": True,
    "comprehension": False,
    "setitem": False,
    "reduction": False,
    "numpy": False,
    "stencil": False,
    "fusion": False,
    "inplace_binop": False,
}


@nb.njit(parallel=PRANGE_ONLY, inline="always", nogil=True)
def run_batch(rhs, S0, P, U, aux, h, nsteps, every):
    """Integrate every row of a batch, in parallel over trajectories.

    A model's cached entry point is this call with its right-hand side fixed::

        @nb.njit(cache=NUMBA_CACHE, parallel=PRANGE_ONLY, nogil=True)
        def run_full(S0, P, U, aux, h, nsteps, every):
            return run_batch(full_deriv, S0, P, U, aux, h, nsteps, every)

    One loop, the ``prange``: numba outlines its body into a function of its own, which
    LLVM optimises better than the same loop run inline (a 900-s full-model flight takes
    40-60 % longer in a plain ``range`` loop), and a plain loop beside it would
    compile the stepper twice (40 % more compile time). ``numba.set_num_threads(1)``
    keeps a call on one thread.
    """
    Y = np.empty((S0.shape[0], nsteps // every + 1, S0.shape[1]))
    for b in nb.prange(S0.shape[0]):
        integrate(rhs, S0[b], P[b], U[b], aux, h, nsteps, every, Y[b])
    return Y


def integrate_batch(rhs, S0, P, U, aux, h, nsteps, every, *, runner=None):
    """Integrate a batch of trajectories of the model ``rhs``.

    Parameters
    ----------
    rhs : numba dispatcher
        The right-hand side ``rhs(t, s, p, u, aux, out)``.
    S0 : ndarray (B, n_states)
        Initial states.
    P : ndarray (B, n_params)
        Parameter rows.
    U : ndarray (B, n_inputs, n_samples)
        Each trajectory's input tables (``np.empty((B, 0, 0))`` for none).
    aux : tuple
        Tables shared by the batch, passed to ``rhs`` unchanged.
    h : float
        Integration step, s (negative integrates backwards in time).
    nsteps, every : int
        Number of steps, and steps per stored sample.
    runner : numba dispatcher, optional
        The model's cached entry point (see :func:`run_batch`); without it the batch is
        compiled for ``rhs`` in this process.

    Returns
    -------
    ndarray (B, nsteps // every + 1, n_states)
    """
    S0 = np.ascontiguousarray(S0, dtype=np.float64)
    P = np.ascontiguousarray(P, dtype=np.float64)
    U = np.ascontiguousarray(U, dtype=np.float64)
    if not (S0.shape[0] == P.shape[0] == U.shape[0]):
        raise ValueError(
            f"batch sizes differ: S0 {S0.shape[0]}, P {P.shape[0]}, U {U.shape[0]} rows"
        )
    args = (S0, P, U, aux, float(h), int(nsteps), int(every))
    return runner(*args) if runner is not None else run_batch(rhs, *args)
