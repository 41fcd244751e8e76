"""pendctl benchmarks, measured side by side in one run (``make bench``).

The machine is shared and noisy, so every figure is the median of several repetitions
and comparisons are printed as ratios of medians measured in the same run.

Sections
--------
simulate : full model, 900 s, at matched accuracy (max |theta| difference <= 1e-6 rad
    against DOP853 at rtol 1e-13), pendctl vs python-control's input_output_response on
    the same equations; a batch of 1,000 trajectories of 900 s.

Other sections live in ``benchmarks/bench_<name>.py`` (a ``run()`` function each) and use
:func:`median_time` from here. Run one section with ``python benchmarks/run.py simulate``.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

import pendctl
from pendctl.models import full_iosys, full_rhs, steady_descent_state
from pendctl.simulation import Simulator

ACCURACY_RAD = 1e-6


def median_time(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_simulate():
    import control as ct
    from scipy.integrate import solve_ivp

    p = pendctl.preset("cdt311")
    duration, dt = 900.0, 0.1
    t = np.arange(int(duration / dt) + 1) * dt
    x0 = steady_descent_state(p, theta0_rad=0.05)
    ref = solve_ivp(
        lambda tt, s: full_rhs(tt, s, p), (0, duration), x0, t_eval=t, method="DOP853",
        rtol=1e-13, atol=1e-13,
    ).y[4]  # fmt: skip

    # pendctl: the longest internal step that meets the accuracy.
    for max_step in (0.25, 0.2, 0.125, 0.1, 0.05):
        sim = Simulator(p, "full", duration, dt, max_step_s=max_step)
        err = np.max(np.abs(sim.run(S0=x0[None])[0, :, 4] - ref))
        if err <= ACCURACY_RAD:
            break
    t_pendctl = median_time(lambda: sim.run(S0=x0[None]), repeat=7)
    print(f"pendctl DP5 fixed step h={sim.h:g} s: max|dtheta| = {err:.2e} rad")

    # python-control: the loosest tolerance that meets the accuracy.
    sys_ = full_iosys(p)
    for rtol in (1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9):
        kw = {"rtol": rtol, "atol": rtol * 1e-2}
        resp = ct.input_output_response(sys_, t, 0.0, x0, solve_ivp_kwargs=kw)
        err_ct = np.max(np.abs(resp.states[4] - ref))
        if err_ct <= ACCURACY_RAD:
            break
    t_ct = median_time(
        lambda: ct.input_output_response(sys_, t, 0.0, x0, solve_ivp_kwargs=kw), repeat=3
    )
    print(f"python-control RK45 rtol={rtol:g}: max|dtheta| = {err_ct:.2e} rad")
    print(f"full model, 900 s: pendctl {t_pendctl * 1e3:.1f} ms, python-control {t_ct:.2f} s")
    print(f"  ratio python-control / pendctl = {t_ct / t_pendctl:.0f}x (target >= 50x)")

    n = 1000
    S0 = np.tile(x0, (n, 1))
    S0[:, 4] = np.linspace(0.01, 0.5, n)
    sim.run(S0=S0[:2])  # compile outside the timing
    t_batch = median_time(lambda: sim.run(S0=S0), repeat=3)
    print(
        f"batch of {n} x 900 s (h={sim.h:g} s, 2 cores): {t_batch:.2f} s "
        f"({n / t_batch:.0f} trajectories/s; target <= 5 s)"
    )


def _sections():
    """The ``simulate`` section and every ``benchmarks/bench_<name>.py`` (its ``run()``)."""
    import importlib.util
    from pathlib import Path

    sections = {"simulate": bench_simulate}
    for path in sorted(Path(__file__).parent.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sections[path.stem.removeprefix("bench_")] = module.run
    return sections


def main(argv):
    sections = _sections()
    for name in argv or list(sections):
        if name not in sections:
            raise SystemExit(f"unknown section {name!r}; choose from {', '.join(sections)}")
        print(f"== {name} ==", flush=True)
        sections[name]()


if __name__ == "__main__":
    main(sys.argv[1:])
