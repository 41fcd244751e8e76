"""Compile the cached kernels ahead of their first use.

A kernel compiles on its first call (20-30 s for a model's batch entry point) and is then
read from numba's cache in every later process. After a fresh install, in a container
image or before a parallel test run, compiling them once up front saves every process
that would otherwise compile the same kernel at the same time::

    python -m pendctl.model.precompile                # every kernel
    python -m pendctl.model.precompile full spatial   # some of them

Each kernel is called once with the argument types the package uses and no step (or a
state of zeros): what is compiled is exactly what the simulators load later.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from .augmented import AUGMENTED
from .pendulum import N_Q as PENDULUM_N_Q
from .pendulum import run_pendulum
from .planar import FULL, ROTATIONAL, full_deriv, planar_aux
from .spatial import SPATIAL_STATES, run_spatial, spatial_aux, spatial_deriv

__all__ = ["KERNELS", "precompile"]


def _batch(runner, n_states, n_params, n_inputs, aux):
    S0, P = np.zeros((1, n_states)), np.ones((1, n_params))
    runner(S0, P, np.zeros((1, n_inputs, 2)), aux, 0.1, 0, 1)


def _planar(model):
    return lambda: _batch(model.runner, len(model.state_names), model.n_params, 2, planar_aux())


def _augmented():
    _planar(AUGMENTED)()
    S0, P = np.zeros((1, len(AUGMENTED.state_names))), np.ones((1, AUGMENTED.n_params))
    AUGMENTED.prepare(S0, P, np.zeros((1, 2, 2)), planar_aux())


def _full_rhs():
    # Called from numpy code (the Monte Carlo touchdown interpolation).
    out = np.empty(len(FULL.state_names))
    full_deriv(0.0, np.zeros_like(out), np.ones(FULL.n_params), np.zeros((2, 2)), planar_aux(), out)


def _spatial():
    aux = spatial_aux()
    n, n_params = len(SPATIAL_STATES), FULL.n_params
    _batch(run_spatial, n, n_params, 3, aux)
    out = np.empty(n)
    try:  # a state of zeros has no flow: the value is irrelevant, the compilation is not
        spatial_deriv(0.0, np.zeros(n), np.ones(n_params), np.zeros((3, 2)), aux, out)
    except ZeroDivisionError:
        pass


def _pendulum():
    run_pendulum(np.zeros((1, 2)), np.ones((1, PENDULUM_N_Q)), np.empty((1, 0, 0)), (0.0,),
                 0.002, 0, 1)  # fmt: skip


#: Kernel name -> a call that compiles it (and, with numba's cache on, stores it).
KERNELS = {
    "full": _planar(FULL),
    "rotational": _planar(ROTATIONAL),
    "augmented": _augmented,
    "full_rhs": _full_rhs,
    "spatial": _spatial,
    "pendulum": _pendulum,
}


def precompile(names=None, *, verbose: bool = False) -> dict:
    """Compile the kernels ``names`` (default every one of :data:`KERNELS`).

    Returns
    -------
    dict
        Seconds each kernel took (a cached kernel takes well under one).
    """
    names = list(KERNELS) if names is None else list(names)
    unknown = [n for n in names if n not in KERNELS]
    if unknown:
        raise ValueError(f"kernel: unknown {unknown[0]!r}; expected one of {', '.join(KERNELS)}")
    seconds = {}
    for name in names:
        start = time.perf_counter()
        KERNELS[name]()
        seconds[name] = time.perf_counter() - start
        if verbose:
            print(f"{name}: {seconds[name]:.1f} s", file=sys.stderr)
    return seconds


if __name__ == "__main__":
    try:
        precompile(sys.argv[1:] or None, verbose=True)
    except ValueError as exc:
        sys.exit(f"pendctl.model.precompile: error: {exc}")
