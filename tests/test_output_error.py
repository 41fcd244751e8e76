"""Output-error estimator: external validation on NASA Twin Otter flight data (SIDPAC
Example 6.1), analytic checks of the sensitivities, and robustness (bounds, iteration
limit, non-finite model outputs, initial-state parameters).
"""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest
from scipy.signal import lfilter

from pendctl.identification import (
    OutputErrorEstimator,
    central_difference_sensitivities,
    fit_output_error,
    information_matrix,
    pseudo_inverse,
)

matplotlib.use("Agg")


# "Joint fixed point" of p and R from the data README (ML estimate with unknown diagonal
# R, computed there with independent code; 7 significant digits).
JOINT_FIXED_POINT = np.array(
    [-0.8646359, 0.9326794, 0.3802843, -0.0006369251, -0.1199508, -0.586963, 0.1905157,
     -0.228243, 0.04356558, 0.004866789, 0.08641, -0.06442039, -0.1904121, -0.003019204,
     -0.1353289, -0.01489194, -0.002903729, -0.0002959514]
)  # fmt: skip
JOINT_FIXED_POINT_R = np.array(
    [4.073741e-06, 1.674907e-05, 4.804680e-06, 2.291950e-05, 4.728282e-05]
)


# --------------------------------------------------------------------------------------
# Twin Otter lateral-directional model (README of the data set), batched over parameters
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def twin_otter(data_path):
    with np.load(data_path("sidpac-twin-otter-lateral", "twin_otter_lateral.npz")) as data:
        d = {k: data[k] for k in data.files}
    return d, _twin_otter_model(d)


def _twin_otter_model(d):
    """``P (B, 18) -> Y (B, N, 5)``: linear lateral model, midpoint (RK2) integration."""
    k1 = d["qs"] / (d["mass"] * d["vo"])
    k2 = d["qs"] / (d["mass"] * d["g"])
    qsb, b2v, ci = d["qsb"], d["b2v"], d["ci"]
    u, t = d["u"], d["t"]
    dt = t[1] - t[0]
    u_mid = 0.5 * (u[:-1] + u[1:])

    def simulate(P):
        P = np.atleast_2d(P)
        nb = P.shape[0]
        p = P.T
        A = np.zeros((nb, 4, 4))
        B = np.zeros((nb, 4, 3))
        A[:, 0, 0] = k1 * p[0]
        A[:, 0, 1] = d["sa"]
        A[:, 0, 2] = -d["ca"] + k1 * p[1] * b2v
        A[:, 0, 3] = d["dgdp"]
        A[:, 1, :3] = qsb * np.stack([p[4], p[5] * b2v, p[6] * b2v], axis=1)
        A[:, 2, :3] = qsb * np.stack([p[10], p[11] * b2v, p[12] * b2v], axis=1)
        A[:, 3, 1] = 1.0
        A[:, 3, 2] = d["tt"]
        B[:, 0, 1] = k1 * p[2]
        B[:, 1, :2] = qsb * np.stack([p[7], p[8]], axis=1)
        B[:, 2, :2] = qsb * np.stack([p[13], p[14]], axis=1)
        # Inverse inertia mixing of the roll and yaw rows; the biases are not mixed.
        roll, yaw = A[:, 1].copy(), A[:, 2].copy()
        A[:, 1], A[:, 2] = ci[2] * roll + ci[3] * yaw, ci[3] * roll + ci[8] * yaw
        roll, yaw = B[:, 1, :2].copy(), B[:, 2, :2].copy()
        B[:, 1, :2], B[:, 2, :2] = ci[2] * roll + ci[3] * yaw, ci[3] * roll + ci[8] * yaw
        B[:, :, 2] = np.stack([p[3], p[9], p[15], p[16]], axis=1)
        Bu = np.einsum("bij,kj->kbi", B, u)
        Bu_mid = np.einsum("bij,kj->kbi", B, u_mid)
        X = np.zeros((t.size, nb, 4))
        x = X[0]
        for i in range(t.size - 1):
            xd1 = np.einsum("bij,bj->bi", A, x) + Bu[i]
            xd2 = np.einsum("bij,bj->bi", A, x + 0.5 * dt * xd1) + Bu_mid[i]
            x = x + dt * xd2
            X[i + 1] = x
        a_y = k2 * (p[0] * X[:, :, 0] + p[1] * b2v * X[:, :, 2] + p[2] * u[:, 1:2])
        a_y = a_y + p[17] * u[:, 2:3]
        return np.concatenate([X, a_y[:, :, None]], axis=2).transpose(1, 0, 2)

    return simulate


def _estimator(d, simulate, **settings):
    return OutputErrorEstimator(
        None,
        d["p0"],
        model_batch=simulate,
        names=[str(n) for n in d["param_names"]],
        output_names=[str(n) for n in d["output_names"]],
        output_units=[str(n) for n in d["output_units"]],
        **settings,
    )


def test_twin_otter_model_reproduces_published_outputs(twin_otter):
    d, simulate = twin_otter
    y = simulate(d["p_published"])[0]
    # README: 1.1e-16 with this scheme; measured 1.7e-16 here (largest |y| 0.36).
    assert np.max(np.abs(y - d["y_published"])) < 1e-15
    # The published R is the mean squared residual at the published estimate.
    R = np.mean((d["z"] - y) ** 2, axis=0)
    np.testing.assert_allclose(R, np.diag(d["rr_published"]), rtol=1e-13)


def test_twin_otter_cramer_rao_bound_at_published_estimate(twin_otter):
    d, simulate = twin_otter
    S = central_difference_sensitivities(simulate, d["p_published"])
    M = information_matrix(S, np.diag(d["rr_published"]))
    crb, rank = pseudo_inverse(M, rcond=d["t"].size * np.finfo(float).eps)
    assert rank == 18
    # Measured: standard errors 2.5e-12, matrix 5.0e-12 (relative Frobenius).
    np.testing.assert_allclose(np.sqrt(np.diag(crb)), d["se_published"], rtol=1e-10)
    rel = np.linalg.norm(crb - d["crb_published"]) / np.linalg.norm(d["crb_published"])
    assert rel < 1e-10


@pytest.mark.slow
def test_twin_otter_sidpac_schedule_reproduces_published_estimates(twin_otter):
    d, simulate = twin_otter
    fit = _estimator(d, simulate, schedule="sidpac").fit(d["z"], time_s=d["t"])
    assert fit.converged, fit.message
    # SIDPAC's own run: 49 modified Newton-Raphson steps and 6 R updates.
    assert fit.iterations == 49
    assert fit.n_R_updates == 6
    pct = [h["R_change_pct"] for h in fit.history if "R_change_pct" in h]
    # README: 99.3, 31.0, 16.7, 9.2, 5.9, 4.0 (the 5th is 5.848, printed there as 5.9).
    np.testing.assert_allclose(pct, [99.3, 31.0, 16.7, 9.2, 5.9, 4.0], atol=0.1)
    # Measured: estimates 8.1e-12, standard errors 3.0e-12, R 2.7e-13 (relative);
    # outputs 3.1e-14 absolute. The brief's target is 1e-6.
    np.testing.assert_allclose(fit.parameters, d["p_published"], rtol=1e-8, atol=0.0)
    np.testing.assert_allclose(fit.stderr, d["se_published"], rtol=1e-8)
    np.testing.assert_allclose(fit.covariance, d["crb_published"], rtol=1e-7, atol=1e-16)
    np.testing.assert_allclose(fit.R, d["rr_published"], rtol=1e-9, atol=1e-20)
    assert np.max(np.abs(fit.y_fit - d["y_published"])) < 1e-11
    # After the final R re-estimate, J = N n_y / 2 exactly.
    assert fit.cost == pytest.approx(0.5 * d["z"].size, rel=1e-12)


@pytest.mark.slow
def test_twin_otter_default_schedule_reaches_joint_fixed_point(twin_otter):
    d, simulate = twin_otter
    fit = _estimator(d, simulate).fit(d["z"], time_s=d["t"])
    assert fit.converged, fit.message
    assert fit.iterations <= 15  # measured 7 (Newton on the concentrated likelihood)
    se = d["se_published"]
    # Against the README's joint fixed point (rounded to 7 digits): measured 2.2e-6
    # relative (bias_ay) and 1.3e-4 SE.
    np.testing.assert_allclose(fit.parameters, JOINT_FIXED_POINT, rtol=2e-5)
    assert np.max(np.abs(fit.parameters - JOINT_FIXED_POINT) / se) < 2e-3
    np.testing.assert_allclose(np.diag(fit.R), JOINT_FIXED_POINT_R, rtol=1e-5)
    # Against SIDPAC's published numbers, which stop the R relaxation at 5 %: measured
    # 3.6e-2 relative (bias_ay), 1.81 SE (Cldr), standard errors 3.3e-2, R 6.9e-2.
    diff_se = np.abs(fit.parameters - d["p_published"]) / se
    assert np.max(diff_se) < 2.5
    assert np.max(np.abs(fit.parameters / d["p_published"] - 1.0)) < 0.06
    np.testing.assert_allclose(fit.stderr, se, rtol=0.05)
    np.testing.assert_allclose(np.diag(fit.R), np.diag(d["rr_published"]), rtol=0.1)
    # At the joint fixed point the gradient vanishes (in SE-scaled units).
    assert np.max(np.abs(fit.gradient * fit.stderr)) < 1e-3


@pytest.mark.slow
def test_twin_otter_iteration_limit_reported(twin_otter):
    d, simulate = twin_otter
    fit = _estimator(d, simulate, max_iterations=2).fit(d["z"])
    assert not fit.converged
    assert fit.iterations == 2
    assert "iteration limit" in fit.message
    assert np.all(np.isfinite(fit.parameters)) and np.all(np.isfinite(fit.stderr))
    fit = _estimator(d, simulate, schedule="sidpac", max_iterations=10).fit(d["z"])
    assert not fit.converged and fit.iterations == 10 and "iteration limit" in fit.message


@pytest.mark.slow
def test_twin_otter_result_presentation(twin_otter):
    d, simulate = twin_otter
    est = _estimator(d, simulate, max_iterations=3)
    fit = est.fit(d["z"], time_s=d["t"])
    report = fit.report(correlation_threshold=0.9)
    for name in ("CYbeta", "bias_ay", "[[Correlations]]", "C(Cnp, Cnda)", "colored s.e."):
        assert name in report
    assert "NOT converged" in repr(fit)
    payload = json.loads(json.dumps(fit.to_dict(), allow_nan=False))
    assert set(payload["parameters"]["Clp"]) >= {"estimate", "stderr", "stderr_colored"}
    assert payload["converged"] is False
    fig = fit.plot().figure
    axes = fig.get_axes()
    assert len(axes) == 10
    assert axes[-1].get_xlabel() == "time (s)"
    assert axes[0].get_ylabel() == "beta (rad)"
    np.testing.assert_allclose(est.predict(), fit.y_fit, rtol=0, atol=0)
    assert 0.5 < est.score(d["z"]) < 1.0


# --------------------------------------------------------------------------------------
# Sensitivities
# --------------------------------------------------------------------------------------


def test_central_differences_use_half_steps():
    t = np.linspace(0.0, 1.0, 11)

    def batch(P):
        return (P[:, None, 0:1] ** 3 * t[None, :, None]) + P[:, None, 1:2] * 0.0

    p = np.array([2.0, 5e-5])
    S = central_difference_sensitivities(batch, p)
    # ((p + h)^3 - (p - h)^3) / (2 h) = 3 p^2 + h^2 with h = delta / 2 = 0.005 |p|.
    h = 0.005 * 2.0
    np.testing.assert_allclose(S[:, 0, 0], (3 * 4.0 + h**2) * t, rtol=1e-12)
    np.testing.assert_array_equal(S[:, 0, 1], 0.0)


def test_central_differences_respect_bounds_and_fall_back_one_sided():
    t = np.linspace(0.0, 1.0, 11)
    seen = []

    def batch(P):
        seen.append(P.copy())
        out = (P[:, None, 0:1] ** 2 * t[None, :, None]).copy()
        out[P[:, 1] < 1.0] = np.nan  # undefined below 1.0 in the second parameter
        return out + P[:, None, 1:2]

    p = np.array([3.0, 1.0])
    y0 = batch(p[None])[0]
    S = central_difference_sensitivities(batch, p, lower=[3.0, -np.inf], y_nominal=y0)
    # First parameter at its lower bound: forward difference with step h = 0.015:
    # ((p + h)^2 - p^2) / h = 2 p + h.
    np.testing.assert_allclose(S[:, 0, 0], (6.0 + 0.015) * t, rtol=1e-12)
    # Second parameter: the lower side is NaN, forward difference of a linear term.
    np.testing.assert_allclose(S[:, 0, 1], 1.0, rtol=1e-12)
    assert seen[-1][:, 0].min() >= 3.0


# --------------------------------------------------------------------------------------
# Robustness and generic behaviour on small analytic problems
# --------------------------------------------------------------------------------------

TIME_S = np.linspace(0.0, 5.0, 501)


def _decay(p):
    return (p[0] * np.exp(-p[1] * TIME_S))[:, None]


def _decay_data(seed=0, sigma=0.01):
    noise = np.random.default_rng(seed).normal(0.0, sigma, (TIME_S.size, 1))
    return _decay([2.0, 0.7]) + noise


def test_linear_model_matches_least_squares():
    # For a model linear in p with one output, the estimate is ordinary least squares
    # and the Cramer-Rao covariance is sigma^2 (X'X)^-1 with sigma^2 = mean residual^2.
    t = TIME_S
    X = np.stack([np.ones_like(t), t, np.sin(3 * t)], axis=1)
    z = X @ [0.5, -1.0, 0.2] + np.random.default_rng(3).normal(0.0, 0.05, t.size)
    fit = fit_output_error(lambda p: X @ p, z, [0.0, 0.0, 0.0], names=["c", "slope", "amp"])
    assert fit.converged, fit.message
    beta, *_ = np.linalg.lstsq(X, z, rcond=None)
    np.testing.assert_allclose(fit.parameters, beta, rtol=1e-9)
    sigma2 = np.mean((z - X @ beta) ** 2)
    np.testing.assert_allclose(fit.covariance, sigma2 * np.linalg.inv(X.T @ X), rtol=1e-6)


def test_gaussian_prior_gives_the_linear_map_estimate():
    # Linear model, fixed noise variance: the MAP estimate and posterior covariance have
    # the closed form (X'X / s2 + W)^-1 (X'z / s2 + W mu) and (X'X / s2 + W)^-1.
    t = TIME_S
    X = np.stack([np.ones_like(t), t, np.sin(3 * t)], axis=1)
    s2 = 0.05**2
    z = X @ [0.5, -1.0, 0.2] + np.random.default_rng(3).normal(0.0, 0.05, t.size)
    prior = {"c": (0.8, 0.004), "amp": (0.0, 0.01)}
    fit = OutputErrorEstimator(
        lambda p: (X @ p)[:, None], [0.0, 0.0, 0.0], names=["c", "slope", "amp"],
        noise_covariance=[s2], prior=prior,
    ).fit(z[:, None])  # fmt: skip
    assert fit.converged, fit.message
    W = np.diag([0.004**-2, 0.0, 0.01**-2])
    mu = np.array([0.8, 0.0, 0.0])
    A = X.T @ X / s2 + W
    p_map = np.linalg.solve(A, X.T @ z / s2 + W @ mu)
    np.testing.assert_allclose(fit.parameters, p_map, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(fit.covariance, np.linalg.inv(A), rtol=1e-6)
    chi2 = ((p_map[0] - 0.8) / 0.004) ** 2 + (p_map[2] / 0.01) ** 2
    assert fit.prior_chi2 == pytest.approx(chi2, rel=1e-6)
    # The prior pulls c from its data-only value (0.5 +/- ~0.003) part of the way to 0.8.
    beta, *_ = np.linalg.lstsq(X, z, rcond=None)
    assert beta[0] < fit.parameters[0] < 0.8
    assert "prior chi-square" in fit.report()


def test_prior_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="prior: unknown parameter name 'k'"):
        OutputErrorEstimator(_decay, [1.0, 1.0], names=["a", "b"], prior={"k": (1.0, 0.1)})
    with pytest.raises(ValueError, match=r"prior\['a'\]: needs a finite mean and a positive sd"):
        OutputErrorEstimator(_decay, [1.0, 1.0], names=["a", "b"], prior={"a": (1.0, 0.0)})
    with pytest.raises(ValueError, match=r"prior\['a'\]: expected \(mean, sd\)"):
        OutputErrorEstimator(_decay, [1.0, 1.0], names=["a", "b"], prior={"a": 1.0})
    with pytest.raises(ValueError, match="only the 'default' schedule"):
        OutputErrorEstimator(
            _decay, [1.0, 1.0], names=["a", "b"], prior={"a": (1.0, 0.1)}, schedule="sidpac"
        )


def test_bounds_are_respected_and_reported():
    calls = []

    def model(p):
        calls.append(p.copy())
        return _decay(p)

    z = _decay_data()
    est = OutputErrorEstimator(model, [1.0, 1.0], names=["gain", "rate"], bounds={"gain": (0, 1.5)})
    fit = est.fit(z)
    assert fit.converged, fit.message
    assert fit.parameters[0] == 1.5
    assert fit.at_bound.tolist() == [True, False]
    assert max(c[0] for c in calls) <= 1.5
    # With gain held at 1.5 the rate is the 1-D least-squares optimum: a finer check
    # by brute force on a grid around the estimate.
    rates = fit.parameters[1] + np.linspace(-1e-3, 1e-3, 201)
    costs = [np.sum((z - _decay([1.5, r])) ** 2) for r in rates]
    assert abs(rates[int(np.argmin(costs))] - fit.parameters[1]) <= 1.5e-5
    assert "(at bound)" in fit.report()


def test_non_finite_model_outputs_are_rejected_steps():
    bad_calls = []

    def model(p):
        if p[1] < 0.5:  # the "simulator" fails here
            bad_calls.append(p.copy())
            return np.full((TIME_S.size, 1), np.nan)
        return _decay(p)

    z = _decay_data()
    fit = OutputErrorEstimator(model, [1.0, 3.0]).fit(z)
    assert bad_calls, "the first Gauss-Newton step should overshoot into the failing region"
    assert fit.converged, fit.message
    reference = OutputErrorEstimator(_decay, [2.0, 0.7]).fit(z)
    np.testing.assert_allclose(fit.parameters, reference.parameters, rtol=1e-6)
    # SIDPAC's schedule accepts every step and reports the failure instead.
    fit = OutputErrorEstimator(model, [1.0, 3.0], schedule="sidpac").fit(z)
    assert not fit.converged and "raised the cost" in fit.message


def test_optimum_in_failing_region_is_not_reported_as_converged():
    def model(p):
        if p[1] < 0.8:  # the optimum (0.7) lies where the model cannot run
            return np.full((TIME_S.size, 1), np.nan)
        return _decay(p)

    fit = OutputErrorEstimator(model, [1.0, 2.0], max_iterations=40).fit(_decay_data())
    assert not fit.converged
    assert fit.message
    assert np.all(np.isfinite(fit.parameters)) and fit.parameters[1] >= 0.8


def test_success_is_an_alias_of_converged():
    z = _decay_data()
    done = OutputErrorEstimator(_decay, [1.0, 1.0]).fit(z)
    stopped = OutputErrorEstimator(_decay, [1.0, 1.0], max_iterations=1).fit(z)
    assert done.success is done.converged is True
    assert np.all(np.abs(done.parameters - [2.0, 0.7]) < 4.0 * done.stderr)
    assert stopped.success is stopped.converged is False
    assert "iteration limit" in stopped.message
    # The JSON summary keeps its key: "converged", no "success".
    assert done.to_dict()["converged"] is True and "success" not in done.to_dict()


def test_non_finite_start_and_bad_input_raise():
    with pytest.raises(ValueError, match="p0"):
        OutputErrorEstimator(lambda p: np.full((TIME_S.size, 1), np.nan), [1.0, 1.0]).fit(
            _decay_data()
        )
    with pytest.raises(ValueError, match="shape"):
        OutputErrorEstimator(_decay, [1.0, 1.0]).fit(np.zeros((10, 1)))
    with pytest.raises(ValueError, match="names"):
        OutputErrorEstimator(_decay, [1.0, 1.0], names=["a"])
    with pytest.raises(ValueError, match="bounds"):
        OutputErrorEstimator(_decay, [1.0, 1.0], bounds=([0, 0], [2, 2]), schedule="sidpac")
    with pytest.raises(ValueError, match="p0"):
        OutputErrorEstimator(_decay, [3.0, 1.0], bounds=([0, 0], [2, 2]))
    with pytest.raises(ValueError, match="schedule"):
        OutputErrorEstimator(_decay, [1.0, 1.0], schedule="fast")
    with pytest.raises(ValueError, match="p"):
        OutputErrorEstimator(_decay, [1.0, 1.0]).predict()


def test_initial_state_parameters_and_fixed_noise():
    # Damped oscillator x'' + 2 zeta w x' + w^2 x = 0; x(0) and x'(0) are parameters.
    t = np.linspace(0.0, 20.0, 1001)

    def oscillator(p):
        w, zeta, x0, v0 = p
        wd = w * np.sqrt(1.0 - zeta**2)
        s = zeta * w
        x = np.exp(-s * t) * (x0 * np.cos(wd * t) + (v0 + s * x0) / wd * np.sin(wd * t))
        return x[:, None]

    truth = np.array([1.3, 0.05, 0.2, -0.1])
    sigma = 0.005
    z = oscillator(truth) + np.random.default_rng(5).normal(0.0, sigma, (t.size, 1))
    est = OutputErrorEstimator(
        oscillator,
        [1.25, 0.1, 0.15, 0.0],
        names=["w_rad_s", "zeta", "x0", "v0"],
        initial_state=["x0", "v0"],
        noise_covariance=[sigma**2],
    )
    fit = est.fit(z, time_s=t)
    assert fit.converged, fit.message
    assert fit.n_R_updates == 0
    np.testing.assert_allclose(np.diag(fit.R), [sigma**2])
    assert np.all(np.abs(fit.parameters - truth) < 4.0 * fit.stderr)
    assert list(fit.initial_state) == ["x0", "v0"]
    assert list(fit.model_parameters) == ["w_rad_s", "zeta"]
    report = fit.report()
    assert report.index("[[Initial state]]") < report.index("    x0 ")
    assert fit.to_dict()["parameters"]["v0"]["initial_state"] is True


def test_batched_and_single_models_agree():
    dt, n = 0.05, 800
    u = np.repeat(np.random.default_rng(9).choice([-1.0, 1.0], n // 10), 10)

    def lag(p):
        a, b = p
        phi = np.exp(-a * dt)
        return lfilter([0.0, b * (1.0 - phi) / a], [1.0, -phi], u)[:, None]

    def lag_batch(P):
        return np.stack([lag(p) for p in P])

    z = lag([1.5, 2.0]) + np.random.default_rng(1).normal(0.0, 0.05, (n, 1))
    single = OutputErrorEstimator(lag, [1.0, 1.0]).fit(z)
    batched = OutputErrorEstimator(None, [1.0, 1.0], model_batch=lag_batch).fit(z)
    assert single.converged and batched.converged
    np.testing.assert_allclose(single.parameters, batched.parameters, rtol=1e-13)
    np.testing.assert_allclose(single.stderr_colored, batched.stderr_colored, rtol=1e-10)
