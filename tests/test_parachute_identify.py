"""Output-error identification of the parachute model on the synthetic stand-ins.

The stand-ins are simulated from the ``cdt311`` preset, so the truth is known: the five
aerodynamic parameters of the preset and the initial state of the recipe (steady descent
drifting with the wind: zero lateral air speed, V_ss down, 15 deg swing, zero rate). Every
fit starts away from the truth (``START``), not from the flight's sidecar values.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from pendctl.identification.parachute import (
    AERO_NAMES,
    FlightModel,
    horizon_ends_s,
    identify,
    predict,
    prediction_parameters,
)
from pendctl.params import preset
from pendctl.simulation import Wind, simulate
from pendctl.synthetic import RECIPES, synthetic_flight

sys.path.insert(0, str(Path(__file__).parent))
import reference_model as ref  # noqa: E402

TRUTH = preset("cdt311")
TRUTH_AERO = TRUTH.aero_vector()
#: Start values 10-20 % off the truth in every parameter.
START = TRUTH.with_aero_vector(TRUTH_AERO * np.array([1.1, 0.8, 0.9, 1.15, 0.85]))


def _z_scores(est):
    e, s, sc = (np.array([est.estimates[k][i] for k in AERO_NAMES]) for i in range(3))
    return (e - TRUTH_AERO) / sc, (e - TRUTH_AERO) / s


@pytest.fixture(scope="module")
def cdt311(cdt311_flight):
    return cdt311_flight


@pytest.fixture(scope="module")
def est311(cdt311):
    return identify(cdt311, START)


def test_truth_recovery_within_three_colored_standard_errors(est311):
    assert est311.converged, est311.result.message
    z_colored, _ = _z_scores(est311)
    assert np.all(np.abs(z_colored) < 3.0), dict(zip(AERO_NAMES, z_colored, strict=True))
    # Newton on the concentrated likelihood: a handful of steps per stage.
    assert est311.iterations <= 6
    assert all(s["iterations"] <= 12 for s in est311.stages)
    assert est311.stages[-1]["t_end_s"] == pytest.approx(300.0)


def test_initial_state_recovered(est311):
    recipe = RECIPES["cdt311"]
    truth_ic = np.array([math.radians(recipe.theta0_deg), 0.0, 0.0, TRUTH.V_ss_fps])
    r = est311.result
    mask = r.initial_state_mask
    z = (r.parameters[mask] - truth_ic) / r.stderr_colored[mask]
    assert np.all(np.abs(z) < 3.0), z


def test_horizon_stages_double_from_two_periods(cdt311):
    ends = horizon_ends_s(cdt311, 2.0)
    # The period of the noise-free swing by the reference zero-crossing code.
    _, period_s = ref.amplitude_and_period(
        cdt311.time_s, cdt311.extras["theta_true_rad"], t_start_s=0.0
    )
    assert ends[0] == pytest.approx(2 * period_s, rel=0.01)
    assert np.allclose(np.diff(ends[:-1]) / ends[:-2], 1.0, rtol=1e-9)
    assert ends[-1] == 300.0
    assert horizon_ends_s(cdt311, None) == [300.0]


@pytest.mark.slow
def test_coverage_on_short_flights():
    # Eight noise seeds of 150-s stand-ins, 40 z-scores in all. The colored-residual
    # standard errors are about twice the Cramer-Rao ones. Measured (12 seeds, 150 s):
    # rms z 1.4 (colored) vs 2.7 (Cramer-Rao), 95 % coverage 87 % vs 52 %. The full
    # study (scripts/coverage_study.py, 50 seeds of 300 s) gives std z 1.04-1.12 colored
    # and 2.0-2.4 Cramer-Rao, coverage 92-96 % vs 58-66 %. Bounds are loose on purpose.
    z_colored, z_cr = [], []
    for seed in range(100, 108):
        est = identify(synthetic_flight("cdt311", seed=seed, duration_s=150.0), START)
        assert est.converged, (seed, est.result.message)
        zc, zr = _z_scores(est)
        z_colored.append(zc)
        z_cr.append(zr)
    z_colored, z_cr = np.concatenate(z_colored), np.concatenate(z_cr)
    rms_colored = math.sqrt(np.mean(z_colored**2))
    rms_cr = math.sqrt(np.mean(z_cr**2))
    assert 0.6 < rms_colored < 2.0
    assert rms_cr > 2.0  # the Cramer-Rao intervals are too narrow for these residuals
    cover_colored = np.mean(np.abs(z_colored) < 1.96)
    cover_cr = np.mean(np.abs(z_cr) < 1.96)
    assert cover_colored > 0.7
    assert cover_cr < 0.75
    assert cover_cr < cover_colored - 0.15


@pytest.mark.slow
def test_cross_flight_prediction(est311, cdt312_flight):
    holdout = cdt312_flight
    pred = predict(holdout, est311)
    th = pred.fit["theta_rad"]
    # Measured: amplitude -1.3 %, frequency -0.01 %. The stand-ins share the truth, so
    # the truth itself scores the same (the amplitude of the noisy data is raised by
    # the noise peaks); the estimate must do as well as the truth within 0.5 %.
    assert abs(th["amplitude_error_pct"]) < 3.0
    assert abs(th["frequency_error_pct"]) < 0.2
    at_truth = predict(holdout, TRUTH).fit["theta_rad"]
    assert abs(th["amplitude_error_pct"] - at_truth["amplitude_error_pct"]) < 0.5
    assert abs(th["frequency_error_pct"] - at_truth["frequency_error_pct"]) < 0.05
    # The theta residual is the measurement noise: std of white + colored components.
    recipe = RECIPES["cdt312"]
    noise = math.hypot(recipe.noise_std["theta_rad"], recipe.colored_std["theta_rad"])
    assert th["rms"] == pytest.approx(noise, rel=0.15)
    assert pred.result.converged


def test_prediction_parameters_keep_holdout_table1(est311, cdt312_flight):
    holdout = cdt312_flight
    holdout.rho_slug_ft3 = 0.002
    params = prediction_parameters(holdout, est311.to_dict())
    assert params.rho_slug_ft3 == 0.002
    for k in AERO_NAMES:  # the holdout sidecar's (truth) values do not leak in
        assert getattr(params, k) == est311.estimates[k][0]
    with pytest.raises(ValueError, match=r"missing parameter CN_alpha \(key 'parameters.CN"):
        data = est311.to_dict()
        del data["parameters"]["CN_alpha"]
        prediction_parameters(holdout, data)


@pytest.mark.slow
def test_no_initial_state_fits_worse_or_equal(cdt311, est311):
    fixed = identify(cdt311, START, estimate_initial_state=False)
    assert fixed.converged, fixed.result.message
    assert not fixed.result.initial_state_mask.any()
    # Nested models: the fixed initial state is one point of the estimated one's search
    # space, so the maximised likelihood (sum of log mean squared residuals) is no better.
    log_r_fixed = np.sum(np.log(np.diag(fixed.result.R)))
    log_r_free = np.sum(np.log(np.diag(est311.result.R)))
    assert log_r_free <= log_r_fixed + 1e-9
    assert est311.fit["theta_rad"]["rms"] <= fixed.fit["theta_rad"]["rms"] * (1 + 1e-9)


def test_iteration_limit_reports_non_convergence(cdt311):
    est = identify(cdt311, START, max_iterations=1, horizon_periods=None)
    assert est.converged is False
    assert est.iterations == 1
    assert "iteration limit (1)" in est.result.message
    assert est.to_dict()["converged"] is False


def test_diverging_start_is_a_one_line_value_error(cdt311):
    bad = TRUTH.with_aero_vector(TRUTH_AERO * np.array([0.5, 1.5, 1.5, 0.5, 1.5]))
    with pytest.raises(ValueError, match="params: the model diverges on cdt311") as info:
        identify(cdt311, bad)
    assert "\n" not in str(info.value)


# --------------------------------------------------------------------- model checks
@pytest.fixture(scope="module")
def short_flight():
    return synthetic_flight("cdt311", duration_s=60.0)


IC = np.array([0.2, 0.05, 3.0, 33.0])  # theta0, theta_dot0, u_air0, w_air0


def _reference_outputs(flight, params, ic, signed=False):
    """tests/reference_model.py integrated with scipy DOP853 (rtol 1e-11)."""
    t_w, wind_x = flight.time_s, flight.wind_plane_fps
    s0 = [0.0, 0.0, wind_x[0] + ic[2], ic[3], ic[0], ic[1]]
    _, S = ref.integrate(
        ref.full_derivative,
        s0,
        flight.duration_s,
        flight.dt_s,
        p=params,
        wind=lambda t: (float(np.interp(t, t_w, wind_x)), 0.0),
    )
    lateral = S[:, 2] - wind_x
    return np.column_stack([S[:, 4], S[:, 3], lateral if signed else np.abs(lateral)])


def test_flight_model_equals_simulate_and_reference(short_flight):
    f = short_flight
    model = FlightModel(f, TRUTH, free=AERO_NAMES, initial_state=IC)
    y = model.simulate(TRUTH_AERO)
    s0 = [0.0, 0.0, f.wind_plane_fps[0] + IC[2], IC[3], IC[0], IC[1]]
    wind = Wind(f.time_s, f.wind_plane_fps, np.zeros(f.n_samples))
    run = simulate(TRUTH, "full", duration_s=60.0, dt_s=0.1, wind=wind, initial_state=s0)
    for k, key in enumerate(("theta_rad", "v_down_air_fps", "v_lat_air_fps")):
        np.testing.assert_allclose(y[:, k], run.outputs[key], rtol=0, atol=1e-12)
    y_ref = _reference_outputs(f, TRUTH, IC)
    assert np.max(np.abs(y[:, 0] - y_ref[:, 0])) < 1e-6  # rad
    assert np.max(np.abs(y[:, 1:] - y_ref[:, 1:])) < 1e-5  # ft/s


@pytest.mark.slow
def test_best_start_never_picks_a_diverging_start(short_flight, monkeypatch):
    # V_lat,air is unsigned, so best_start compares u_air0 against -u_air0. A start whose
    # trajectory diverges (NaN outputs) must lose, even against a poor finite one.
    model = FlightModel(short_flight, TRUTH, free=("CN_alpha", "u_air0_fps"), initial_state=IC)
    p0 = np.array([TRUTH.CN_alpha, IC[2]])
    finite = model.simulate_batch(p0[None, :])[0]

    def batch(P):
        return np.stack([np.full_like(finite, np.nan), finite + 1.0])

    monkeypatch.setattr(model, "simulate_batch", batch)
    np.testing.assert_array_equal(model.best_start(p0), [TRUTH.CN_alpha, -IC[2]])


def test_sensitivities_match_reference_formulation(short_flight):
    # The estimator's sensitivities (fixed-step DP5, 1e-4 central differences, signed
    # lateral channel) against 1e-3 central differences of the independent formulation;
    # the lateral channel is d|x|/dp = sign(x) dx/dp on the nominal run.
    free = ("CN_alpha", "CN_alphadot", "u_air0_fps", "theta_dot0_rad_s")
    model = FlightModel(short_flight, TRUTH, free=free, initial_state=IC)
    p0 = np.array([TRUTH.CN_alpha, TRUTH.CN_alphadot, IC[2], IC[1]])
    S = model.estimator(p0).sensitivities(p0)

    def reference(q):
        params = TRUTH.replace(CN_alpha=q[0], CN_alphadot=q[1])
        return _reference_outputs(short_flight, params, [IC[0], q[3], q[2], IC[3]], signed=True)

    sign = np.sign(reference(p0)[:, 2])
    for j, name in enumerate(free):
        step = np.zeros(4)
        step[j] = 1e-3 * abs(p0[j])
        S_ref = (reference(p0 + step) - reference(p0 - step)) / (2 * step[j])
        S_ref[:, 2] *= sign
        scale = np.max(np.abs(S_ref), axis=0)
        err = np.max(np.abs(S[:, :, j] - S_ref), axis=0)
        assert np.all(err < 1e-3 * scale), (name, err / scale)  # measured <= 5e-5
