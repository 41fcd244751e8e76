"""The iteration schedules of the output-error estimator.

Each schedule is a function ``run(estimator, z, p, y) -> dict`` that iterates from the
start values ``p`` (with outputs ``y``) and returns the last iterate, its outputs, the
noise covariance ``R`` and the convergence record; the estimator
(:class:`~pendctl.identification.output_error.OutputErrorEstimator`) supplies the
model evaluations, the sensitivities, the cost, the information matrix and the prior,
and turns the returned state into the result. The two schedules are described in
:mod:`pendctl.identification.output_error`:

``"default"`` (:func:`run_default`)
    Damped Newton on the concentrated likelihood (Gauss-Newton on ``J`` for a fixed
    ``R``), with step halving, Levenberg-Marquardt damping and bound projection.
``"sidpac"`` (:func:`run_sidpac`)
    The recipe of SIDPAC's ``oe.m`` (Morelli): every step accepted, decision-point
    convergence tests and ``R`` relaxation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .uncertainty import pseudo_inverse

__all__ = ["SCHEDULES", "run_default", "run_sidpac"]

SCHEDULES = ("default", "sidpac")

# SIDPAC oe.m decision-point tests and schedule.
_SIDPAC_DP_TOL = 1e-4
_SIDPAC_GRAD_TOL = 0.05
_SIDPAC_COST_RTOL = 1e-3
_SIDPAC_R_PCT = 5.0
_SIDPAC_DIVERGE = 1.01
_SIDPAC_STEPS_AFTER_R = 5
_SIDPAC_STEPS_NOT_CONVERGED = 2

# A step is accepted if it does not raise the cost by more than the round-off of a
# sum of N * n_y terms.
_ACCEPT_RTOL = 1e-12


def _final_state(p, y, R, n_steps, n_R, converged, message, history) -> dict:
    return dict(
        p=p,
        y=y,
        R=R,
        iterations=n_steps,
        n_R=n_R,
        converged=converged,
        message=message,
        history=history,
    )


# --------------------------------------------------------------------------------------
# SIDPAC oe.m
# --------------------------------------------------------------------------------------


def run_sidpac(est, z, p, y) -> dict:
    """SIDPAC oe.m schedule: every step accepted, decision points, R relaxation."""
    R = est._fixed_R(z.shape[1])
    estimate_R = R is None
    if estimate_R:
        R = est._estimate_R(z, y)
    pct_R = np.full(z.shape[1], 100.0)  # "not settled" before the first update
    steps_to_decision, n_steps, n_R = 1, 0, 0
    converged, message, history = False, "", []
    while steps_to_decision > 0 and n_steps < est.max_iterations:
        steps_to_decision -= 1
        S = est._sensitivities(p, y)
        if not np.all(np.isfinite(S)):
            message = f"non-finite sensitivities at step {n_steps + 1}"
            break
        v = z - y
        M, g = est._info_and_gradient(S, v, R)
        J = est._cost(z, y, R)
        M_inv, _ = pseudo_inverse(M, est._rcond)
        dp = M_inv @ g
        p_new = p + dp
        y_new = est._simulate(p_new)
        J_new = est._cost(z, y_new, R)
        history.append({"iteration": n_steps + 1, "cost": J, "cost_new": J_new})
        if not math.isfinite(J_new) or abs(J_new) > _SIDPAC_DIVERGE * abs(J):
            message = (
                f"modified Newton-Raphson step {n_steps + 1} raised the cost from {J:.6g} to "
                f"{J_new:.6g} (SIDPAC would switch to a simplex search, not done here)"
            )
            break
        if steps_to_decision <= 0:
            R_settled = bool(np.all(np.abs(pct_R) <= _SIDPAC_R_PCT))
            step_ok = (
                np.all(np.abs(dp) < _SIDPAC_DP_TOL)
                and np.all(np.abs(g) < _SIDPAC_GRAD_TOL)
                and abs((J_new - J) / J) < _SIDPAC_COST_RTOL
            )
            if step_ok and (R_settled or not estimate_R):
                converged = True
                steps_to_decision = 0
            elif step_ok:
                R_new = est._estimate_R(z, y_new)
                pct_R = 100.0 * (R_new - R) / R
                R = R_new
                n_R += 1
                history[-1]["R_change_pct"] = float(np.max(np.abs(pct_R)))
                steps_to_decision = _SIDPAC_STEPS_AFTER_R
            else:
                steps_to_decision = _SIDPAC_STEPS_NOT_CONVERGED
        p, y = p_new, y_new
        n_steps += 1
    if converged:
        message = (
            f"SIDPAC decision-point criteria met after {n_steps} steps "
            f"(|dp| < {_SIDPAC_DP_TOL:g}, |g| < {_SIDPAC_GRAD_TOL:g}, "
            f"|dJ|/J < {_SIDPAC_COST_RTOL:g}, last R update <= {_SIDPAC_R_PCT:g} %)"
        )
    elif not message:
        message = f"iteration limit ({est.max_iterations}) reached before convergence"
    if estimate_R:
        R = est._estimate_R(z, y)
    return _final_state(p, y, R, n_steps, n_R, converged, message, history)


# --------------------------------------------------------------------------------------
# Default: damped Newton on the concentrated likelihood
# --------------------------------------------------------------------------------------


def _damped_step(est, M, g, lam, p):
    """Levenberg-Marquardt step, projected on the bounds (active-set freeze)."""
    n_params = p.size
    at_lower = p <= est.lower
    at_upper = p >= est.upper
    fixed = (at_lower & (g < 0.0)) | (at_upper & (g > 0.0))
    dp = np.zeros(n_params)
    for _ in range(n_params + 1):
        free = ~fixed
        dp[:] = 0.0
        if free.any():
            Mf = M[np.ix_(free, free)]
            if lam > 0.0:
                Mf = Mf + lam * np.diag(np.diag(Mf))
            Mf_inv, _ = pseudo_inverse(Mf, est._rcond)
            dp[free] = Mf_inv @ g[free]
        outward = free & ((at_lower & (dp < 0.0)) | (at_upper & (dp > 0.0)))
        if not outward.any():
            break
        fixed |= outward
    return np.clip(p + dp, est.lower, est.upper)


def _objective(est, z, y, R, estimate_R: bool, p) -> float:
    """Cost at fixed R, or the concentrated negative log-likelihood if R is estimated,
    plus half the prior's chi-square.

    With ``R = diag(mean v^2)`` the likelihood maximised over R is, up to a constant,
    ``(N/2) sum_k log(mean v_k^2)``; a decrease of it is the acceptance test.
    """
    if not np.all(np.isfinite(y)):
        return math.inf
    prior = 0.5 * est.prior_chi2(p)
    if not estimate_R:
        return est._cost(z, y, R) + prior
    return float(0.5 * z.shape[0] * np.sum(np.log(est._estimate_R(z, y)))) + prior


@dataclass
class _NewtonStep:
    """The undamped step of one iteration and what step control and the tests need."""

    J: float  # cost (plus half the prior's chi-square) at the current iterate
    cost_scale: float  # J, or 1 where J is not positive
    g: np.ndarray
    curvature: np.ndarray
    curvature_kind: str  # "likelihood" or "gauss-newton"
    dp_full: np.ndarray  # undamped step, projected on the bounds
    full_step_se: float  # its largest entry in standard errors
    predicted: float  # predicted relative cost decrease


def _newton_step(est, z, p, y, S, R, estimate_R: bool) -> _NewtonStep:
    """Information, gradient, curvature and the undamped step at ``p``."""
    n_samples = z.shape[0]
    v = z - y
    M, g = est._info_and_gradient(S, v, R)
    M, g = est._add_prior(M, g, p)
    J = est._cost(z, y, R) + 0.5 * est.prior_chi2(p)
    cost_scale = J if J > 0.0 else 1.0
    M_inv, _ = pseudo_inverse(M, est._rcond)
    se = np.sqrt(np.maximum(np.diag(M_inv), 0.0))
    scale = np.where(se > 0.0, se, np.maximum(np.abs(p), est.abs_step))
    curvature, curvature_kind = M, "gauss-newton"
    if estimate_R:
        # Hessian of the concentrated likelihood: M - (2/N) sum_k h_k h_k', with
        # h_k the share of output k in g. Dropping the second term (plain
        # Gauss-Newton with R relaxed between steps) converges only linearly.
        h = np.einsum("kia,ki->ia", S, v) / R[:, None]
        H = M - (2.0 / n_samples) * (h.T @ h)
        eig = np.linalg.eigvalsh(H)
        if eig[0] > est._rcond * eig[-1]:
            curvature, curvature_kind = H, "likelihood"
    # The undamped step measures convergence: a step shortened by damping or
    # halving is small without the iterate being close to the optimum.
    dp_full = _damped_step(est, curvature, g, 0.0, p) - p
    return _NewtonStep(
        J=J,
        cost_scale=cost_scale,
        g=g,
        curvature=curvature,
        curvature_kind=curvature_kind,
        dp_full=dp_full,
        full_step_se=float(np.max(np.abs(dp_full) / scale)),
        predicted=0.5 * float(g @ dp_full) / cost_scale,
    )


def _step_control(est, z, p, step: _NewtonStep, lam, R, estimate_R: bool, objective):
    """Trial steps until the objective does not rise: halving, then more damping.

    Returns ``(accepted, fraction, lam, p_try, y_try, objective_try)`` of the last trial.
    """
    accepted, fraction = False, 1.0
    for _attempt in range(est.max_step_rejections + 1):
        if lam == 0.0:
            target = p + step.dp_full
        else:
            target = _damped_step(est, step.curvature, step.g, lam, p)
        p_try = p + fraction * (target - p)
        y_try = est._simulate(p_try)
        objective_try = _objective(est, z, y_try, R, estimate_R, p_try)
        if objective_try <= objective + _ACCEPT_RTOL * step.cost_scale:
            accepted = True
            break
        # Halve along the same direction first (it keeps a good Gauss-Newton
        # direction that merely overshoots), then increase the damping.
        if fraction > 0.125:
            fraction *= 0.5
        else:
            fraction = 1.0
            lam = 1e-3 if lam == 0.0 else 10.0 * lam
    return accepted, fraction, lam, p_try, y_try, objective_try


def _non_finite_message(est, S, n_steps: int) -> str:
    bad = [est.names[j] for j in np.flatnonzero(~np.all(np.isfinite(S), axis=(0, 1)))]
    return (
        f"non-finite model outputs on both sides of the sensitivity runs for "
        f"{', '.join(bad)} at iteration {n_steps + 1}"
    )


def _no_decrease(est, step: _NewtonStep, R_change: float, n_steps: int) -> tuple[bool, str]:
    """``(converged, message)`` when no trial step lowered the objective.

    That is convergence (stationary to round-off) only if the undamped step is itself
    negligible.
    """
    if (
        step.predicted <= est.cost_rtol
        and step.full_step_se < est.step_tol
        and R_change < est.R_rtol
    ):
        return True, (
            f"converged after {n_steps} iterations (no further decrease at "
            f"round-off level; R change {R_change:.2g})"
        )
    return False, (
        f"step control failed at iteration {n_steps + 1}: no trial step "
        f"reduced the cost {step.J:.6g} ({est.max_step_rejections} step halvings "
        f"and damping increases)"
    )


def _iteration_limit_message(est, history: list[dict]) -> str:
    last = history[-1] if history else {}
    return (
        f"iteration limit ({est.max_iterations}) reached before convergence "
        f"(last step {last.get('max_step_se', math.nan):.2g} SE, "
        f"R change {last.get('R_change', math.nan):.2g})"
    )


def run_default(est, z, p, y) -> dict:
    """Damped Newton on the concentrated likelihood (or J for a fixed R)."""
    R = est._fixed_R(z.shape[1])
    estimate_R = R is None
    if estimate_R:
        R = est._estimate_R(z, y)
    lam, n_steps, n_R = 0.0, 0, 0
    converged, message, history = False, "", []
    R_change = math.inf if estimate_R else 0.0
    objective = _objective(est, z, y, R, estimate_R, p)
    for _ in range(est.max_iterations):
        S = est._sensitivities(p, y)
        if not np.all(np.isfinite(S)):
            message = _non_finite_message(est, S, n_steps)
            break
        step = _newton_step(est, z, p, y, S, R, estimate_R)
        accepted, fraction, lam, p_try, y_try, objective_try = _step_control(
            est, z, p, step, lam, R, estimate_R, objective
        )
        if not accepted:
            converged, message = _no_decrease(est, step, R_change, n_steps)
            break
        n_steps += 1
        cost_change = abs(objective - objective_try) / step.cost_scale
        p, y, objective = p_try, y_try, objective_try
        lam = 0.0 if lam < 1e-6 else 0.1 * lam
        if estimate_R:
            R_new = est._estimate_R(z, y)
            R_change = float(np.max(np.abs(R_new / R - 1.0)))
            R = R_new
            n_R += 1
        history.append(
            {
                "iteration": n_steps,
                "cost": step.J,
                "relative_cost_change": cost_change,
                "max_step_se": step.full_step_se,
                "step_fraction": fraction,
                "R_change": R_change,
                "damping": lam,
                "curvature": step.curvature_kind,
            }
        )
        if (
            cost_change < est.cost_rtol
            and step.full_step_se < est.step_tol
            and R_change < est.R_rtol
        ):
            converged = True
            message = (
                f"converged after {n_steps} iterations: relative cost change "
                f"{cost_change:.2g} < {est.cost_rtol:g}, max step {step.full_step_se:.2g} SE < "
                f"{est.step_tol:g}, max R change {R_change:.2g} < {est.R_rtol:g}"
            )
            break
    else:
        message = _iteration_limit_message(est, history)
    return _final_state(p, y, R, n_steps, n_R, converged, message, history)
