"""Describing-function grid and ``pendctl.analyze`` wall time (``benchmarks/run.py analyze``).

N(A, omega) of the parachute nonlinearity n(theta, theta_dot) = k (sin theta - theta) +
K3 (theta + tau theta_dot)^3 on a 200 x 200 (A, omega) grid, against the loop a user would
write with python-control. :func:`control.describing_function` takes static nonlinearities
f(x) only, and n depends on theta_dot, so there is no python-control equivalent of the
rate-dependent element; the baseline is python-control on the *static part*
k (sin theta - theta) + K3 theta^3, called once per omega slice (200 calls of 200 amplitudes).
It does less work than the real element (no rate term) and is still the slower one. Both use
the same number of phase samples per period, and their results on the static part are
compared as a check that the two compute the same thing. The element's own default, 64
samples (aliasing below 1e-40 for A < 10 rad), is timed as well: that is what ``analyze`` uses.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run import median_time  # noqa: E402

import pendctl  # noqa: E402
from pendctl.analysis import NonlinearElement, describing_function, parachute_nonlinearity  # noqa: E402
from pendctl.models import rotational_coefficients  # noqa: E402

GRID = 200
NUM_POINTS = 100  # python-control's default phase samples


def run():
    import control as ct

    params = pendctl.preset("cdt311")
    co = rotational_coefficients(params)
    A = np.linspace(0.05, 1.0, GRID)
    omega = np.linspace(0.1, 1.2, GRID)
    element = parachute_nonlinearity(co)

    def ours():
        return describing_function(element, A[:, None], omega[None, :], num_points=NUM_POINTS)

    def static_part(x):
        return co.k_s2 * (np.sin(x) - x) + co.K3 * x**3

    def python_control_loop():
        return np.array([ct.describing_function(static_part, A, num_points=NUM_POINTS)
                         for _ in omega])  # fmt: skip

    def ours_default_samples():
        return describing_function(element, A[:, None], omega[None, :])

    N_grid = ours()
    N_ct = python_control_loop()
    t_ours = median_time(ours, repeat=5)
    t_default = median_time(ours_default_samples, repeat=5)
    t_ct = median_time(python_control_loop, repeat=3)
    N_static = describing_function(NonlinearElement(static_part), A, num_points=NUM_POINTS)
    agreement = float(np.max(np.abs(N_static - N_ct[0])))
    print(
        f"N(A, omega) on {GRID} x {GRID}, {NUM_POINTS} phase samples: pendctl (rate-dependent "
        f"element, whole grid) {t_ours * 1e3:.1f} ms (target < 1 s); finite: "
        f"{bool(np.all(np.isfinite(N_grid)))}"
    )
    print(f"  with the element's default {element.num_points} samples: {t_default * 1e3:.1f} ms")
    print(
        f"python-control describing_function, static part k(sin th - th) + K3 th^3 only "
        f"(no rate term), one call per omega slice: {t_ct:.2f} s"
    )
    print(f"  ratio python-control / pendctl = {t_ct / t_ours:.0f}x")
    print(f"  static part, pendctl vs python-control: max |dN| = {agreement:.1e} 1/s^2")

    pendctl.analyze(params)  # warm the compiled kernels and sympy caches outside the timing
    t_analyze = median_time(lambda: pendctl.analyze(params), repeat=3)
    print(f"pendctl.analyze(cdt311), all sections: {t_analyze:.2f} s (median of 3)")
