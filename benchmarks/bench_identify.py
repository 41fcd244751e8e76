"""Benchmark ``identify``: pendctl against the plain scipy formulation of the same fit.

Problem: the 300-s CDT 3-11 stand-in (3001 samples x 3 outputs), nine unknowns (the five
aerodynamic parameters and the initial state theta0, theta_dot0, u_air0, w_air0, as
``pendctl identify`` estimates by default), start 10-20 % off the truth in every
aerodynamic parameter. A second pendctl variant takes the initial state from the first
samples (``--no-initial-state``, five unknowns).

The plain alternative is what a user would write: ``scipy.optimize.least_squares``
(method "trf", default 2-point finite-difference Jacobian, default ftol/xtol/gtol 1e-8,
the same bounds) over ``scipy.integrate.solve_ivp`` (RK45 at the loosest tolerance that
keeps theta within 1e-6 rad of a DOP853 rtol 1e-12 solution) of the same equations
(``pendctl.models.full_rhs`` with the flight's wind interpolated linearly), the same
data and parameter vector, and the same start. Its residuals are weighted by the
output-noise covariance R of pendctl's fit, so both minimise the same cost
J = 1/2 sum v' R^-1 v, whose value at pendctl's estimate is N n_y / 2. The time at which
its cost first comes within 1e-6 (relative) of pendctl's final cost is recorded as well
as the time to its own convergence; the run is capped at ``SCIPY_BUDGET_S``.

Run with ``python benchmarks/run.py identify``.
"""

from __future__ import annotations

import time

import numpy as np
from run import median_time  # benchmarks/run.py, the section runner

from pendctl.identification.parachute import FlightModel, identify
from pendctl.models import full_rhs
from pendctl.params import preset
from pendctl.synthetic import synthetic_flight

#: Start values relative to the truth (CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot).
START_SCALE = np.array([1.1, 0.8, 0.9, 1.15, 0.85])
#: Wall-time cap of the scipy fit, s.
SCIPY_BUDGET_S = 300.0
#: Target of the model accuracy of the scipy integration, rad.
ACCURACY_RAD = 1e-6
COST_RTOL = 1e-6


class _Stop(Exception):
    """Raised inside the residual function when the time budget is spent."""


def _plain_scipy_fit(flight, params, q0, bounds, R, target_cost, diff_step=None):
    """least_squares over solve_ivp; returns a dict of what happened."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import least_squares

    t, wind_x = flight.time_s - flight.time_s[0], flight.wind_plane_fps
    z = np.column_stack([flight.theta_rad, flight.v_down_air_fps, flight.v_lat_air_fps])
    weight = 1.0 / np.sqrt(R)

    def rhs(tt, s, p):
        return full_rhs(tt, s, p, float(np.interp(tt, t, wind_x)), 0.0)

    def simulate(q, rtol):
        p = params.with_aero_vector(q[:5])
        s0 = [0.0, 0.0, wind_x[0] + q[7], q[8], q[5], q[6]]
        sol = solve_ivp(
            rhs, (0.0, t[-1]), s0, t_eval=t, method="RK45", rtol=rtol, atol=rtol * 1e-2,
            args=(p,),
        )  # fmt: skip
        if sol.status < 0 or sol.y.shape[1] != t.size:
            return None
        u, w, theta = sol.y[2], sol.y[3], sol.y[4]
        return np.column_stack([theta, w, np.abs(u - wind_x)])

    # The loosest RK45 tolerance that keeps theta within ACCURACY_RAD of DOP853 1e-12.
    p_start = params.with_aero_vector(q0[:5])
    s0 = [0.0, 0.0, wind_x[0] + q0[7], q0[8], q0[5], q0[6]]
    ref = solve_ivp(
        rhs, (0.0, t[-1]), s0, t_eval=t, method="DOP853", rtol=1e-12, atol=1e-12,
        args=(p_start,),
    ).y[4]  # fmt: skip
    for rtol in (1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9):
        err = np.max(np.abs(simulate(q0, rtol)[:, 0] - ref))
        if err <= ACCURACY_RAD:
            break

    log = {"nfev": 0, "best_cost": np.inf, "t_target": None, "best_q": q0}
    t0 = time.perf_counter()

    def residuals(q):
        if time.perf_counter() - t0 > SCIPY_BUDGET_S:
            raise _Stop
        y = simulate(q, rtol)
        log["nfev"] += 1
        if y is None:
            return np.full(z.size, 1e3)
        r = ((z - y) * weight).ravel()
        cost = 0.5 * float(r @ r)
        if cost < log["best_cost"]:
            log["best_cost"], log["best_q"] = cost, q.copy()
        if log["t_target"] is None and cost <= target_cost * (1.0 + COST_RTOL):
            log["t_target"] = time.perf_counter() - t0
        return r

    try:
        sol = least_squares(residuals, q0, method="trf", bounds=bounds, diff_step=diff_step)
        log.update(status=sol.status, message=sol.message, njev=sol.njev, q=sol.x)
        log["cost"] = float(sol.cost)
    except _Stop:
        log.update(status=None, message=f"stopped at the {SCIPY_BUDGET_S:g}-s budget", njev=None)
        log.update(q=log["best_q"], cost=log["best_cost"])
    log.update(elapsed=time.perf_counter() - t0, rtol=rtol, accuracy_rad=err)
    return log


def _report_scipy(flight, start, q0, bounds, est, t_pendctl, diff_step):
    jac = "default step" if diff_step is None else f"diff_step={diff_step:g}"
    log = _plain_scipy_fit(
        flight, start, q0, bounds, np.diag(est.result.R), est.cost, diff_step=diff_step
    )
    gap_se = np.max(np.abs(log["q"] - est.result.parameters) / est.result.stderr_colored)
    print(
        f"scipy least_squares(trf, 2-point jac, {jac}) over solve_ivp(RK45, "
        f"rtol={log['rtol']:g}: "
        f"{log['accuracy_rad']:.1e} rad), same 9 unknowns, start and bounds, residuals "
        "weighted by pendctl's R:"
    )
    print(
        f"  {log['elapsed']:.1f} s (one run), {log['nfev']} trajectory evaluations "
        f"({log['njev']} Jacobians), status {log['status']}: {log['message']}"
    )
    rel_gap = (log["cost"] - est.cost) / est.cost
    print(
        f"  final cost J = {log['cost']:.6f} (relative to pendctl's {rel_gap:+.2e}); "
        f"largest parameter difference {gap_se:.2g} colored s.e."
    )
    if log["t_target"] is not None:
        print(
            f"  cost within {COST_RTOL:g} of pendctl's after {log['t_target']:.1f} s: "
            f"ratio scipy / pendctl = {log['t_target'] / t_pendctl:.0f}x (target >= 10x)"
        )
    else:
        print(
            f"  never within {COST_RTOL:g} of pendctl's cost in {log['elapsed']:.0f} s; "
            f"ratio of wall times {log['elapsed'] / t_pendctl:.0f}x, pendctl reaching the "
            "better optimum (target >= 10x)"
        )


def _compare(flight, start, label, diff_steps=(None,)):
    """pendctl (median of 3) and the plain scipy fit (one run each) from the same start."""
    est = identify(flight, start)
    t_pendctl = median_time(lambda: identify(flight, start), repeat=3)
    total_iterations = sum(s["iterations"] for s in est.stages)
    total_evals = sum(s["model_evaluations"] for s in est.stages)
    print(f"-- start {label}")
    print(
        f"pendctl identify, 9 unknowns (5 aerodynamic + 4 initial state, the default), "
        f"growing horizon of {len(est.stages)} stages:"
    )
    print(
        f"  {t_pendctl:.2f} s (median of 3), converged={est.converged}, "
        f"{est.iterations} iterations on the whole record, {total_iterations} in all "
        f"stages, {total_evals} trajectory evaluations; cost J = {est.cost:.6f} "
        f"(target <= 5 s: {'met' if t_pendctl <= 5.0 else 'NOT met'})"
    )

    # The plain alternative on the same cost: R fixed at pendctl's final R.
    model = FlightModel(flight, start)
    q0 = model.best_start()
    for diff_step in diff_steps:
        _report_scipy(flight, start, q0, model.bounds(), est, t_pendctl, diff_step)
    return est


def run():
    truth = preset("cdt311")
    flight = synthetic_flight("cdt311")
    identify(flight, truth, horizon_periods=None, max_iterations=1)  # compile, warm caches
    start = truth.with_aero_vector(truth.aero_vector() * START_SCALE)
    _compare(flight, start, "10-20 % off the truth")
    _compare(flight, truth, "at the truth (initial state from the first samples)", (None, 1e-4))
    t_fixed = median_time(lambda: identify(flight, start, estimate_initial_state=False), 3)
    fixed = identify(flight, start, estimate_initial_state=False)
    print(
        f"-- pendctl identify --no-initial-state (5 unknowns), start 10-20 % off: "
        f"{t_fixed:.2f} s (median of 3), converged={fixed.converged}, "
        f"{sum(s['iterations'] for s in fixed.stages)} iterations in all stages"
    )


if __name__ == "__main__":
    run()
