"""The parachute diagnosis on sealed truth-simulator cases, and its input checks."""

import dataclasses

import numpy as np
import pytest

from pendctl.diagnosis import ParachuteFamily, diagnose
from pendctl.gapbench.bench import population_prior
from pendctl.gapbench.cases import make_case
from pendctl.gapbench.truth import simulate_truth
from pendctl.params import preset

CONTRACT = {"baseline", "localisation", "ranking", "verdict"}


@pytest.fixture(scope="module")
def capsule_case():
    return make_case("capsule_drag", 0.7, seed=11, duration_s=150.0, holdout_duration_s=150.0)


@pytest.fixture(scope="module")
def capsule_result(capsule_case):
    return diagnose(
        capsule_case.train,
        capsule_case.holdout,
        effects=["capsule_drag", "sensor_bias", "cn_shape"],
    )


@pytest.mark.slow
def test_names_the_hidden_effect_and_shrinks_the_holdout_gap(capsule_result):
    v = capsule_result.verdict
    assert v["effect"] == "capsule_drag"
    assert v["shrink_holdout_pct"] > 20.0
    assert v["gap_after"] < v["gap_before"]
    best = capsule_result.ranking[0]
    assert best.effect == "capsule_drag" and best.supported
    assert best.delta_bic < -10.0


@pytest.mark.slow
def test_json_contract_keys(capsule_result):
    d = capsule_result.to_dict()
    assert CONTRACT <= set(d)
    assert {"gap_train", "gap_holdout"} <= set(d["baseline"])
    assert {"channels", "time_windows", "frequency", "phase_plane"} <= set(d["localisation"])
    for w in d["localisation"]["time_windows"]:
        assert {"t_start_s", "t_end_s", "share"} <= set(w)
    for f in d["localisation"]["frequency"]:
        assert {"f_hz", "share"} <= set(f)
    for r in d["ranking"]:
        assert {
            "effect",
            "delta_bic",
            "shrink_train_pct",
            "shrink_holdout_pct",
            "parameters",
        } <= set(r)
    assert {"effect", "confidence", "gap_before", "gap_after", "shrink_holdout_pct"} <= set(
        d["verdict"]
    )
    # shrink_holdout_pct = 100 (1 - gap_after / gap_before), as docs/cli.md defines it.
    v = d["verdict"]
    assert v["shrink_holdout_pct"] == pytest.approx(100 * (1 - v["gap_after"] / v["gap_before"]))


@pytest.mark.slow
def test_sensor_bias_is_recovered():
    case = make_case("sensor_bias", 0.8, seed=21, duration_s=150.0, holdout_duration_s=150.0)
    res = diagnose(case.train, case.holdout, effects=["sensor_bias", "capsule_drag"])
    assert res.verdict["effect"] == "sensor_bias"


@pytest.mark.slow
def test_different_sampling_is_rejected(capsule_case):
    slow = capsule_case.holdout.resample(0.2)
    with pytest.raises(ValueError, match="different sampling"):
        diagnose(capsule_case.train, slow, effects=["capsule_drag"])


@pytest.mark.slow
def test_short_holdout_is_rejected(capsule_case):
    short = capsule_case.holdout.window(0.0, 30.0, min_periods=1.0)
    with pytest.raises(ValueError, match="periods"):
        diagnose(capsule_case.train, short, effects=["capsule_drag"])


@pytest.mark.slow
def test_missing_column_for_a_requested_effect(capsule_case):
    no_alt = dataclasses.replace(capsule_case.train, altitude_ft=None)
    with pytest.raises(ValueError, match="altitude_ft"):
        diagnose(no_alt, capsule_case.holdout, effects=["density_altitude"])
    # With the default library the effect is dropped (diagnose notes it) instead.
    family = ParachuteFamily()
    dropped = family.require_columns(
        list(family.candidates), [no_alt, capsule_case.holdout], explicit=False
    )
    assert dropped == [("density_altitude", "altitude_ft")]


@pytest.mark.slow
def test_holdout_overlay_shows_before_and_after(capsule_result):
    ov = capsule_result.holdout_overlay
    assert ov["after"] is not None and ov["after"].shape == ov["measured"].shape
    before = np.sqrt(np.mean((ov["measured"] - ov["baseline"]) ** 2))
    after = np.sqrt(np.mean((ov["measured"] - ov["after"]) ** 2))
    assert after < before


@pytest.mark.slow
def test_normal_force_lag_candidate_reduces_to_the_baseline():
    """Lag fraction 0 is the baseline exactly; the lag state starts quasi-steady."""
    case = make_case("none", 0.0, seed=4, duration_s=60.0, holdout_duration_s=45.0)
    family = ParachuteFamily()
    base = family.problem([case.train])
    lag = family.problem([case.train], effect="aero_lag")
    p_base = dict(zip(base.names, base.p0, strict=True))
    row = np.array([p_base.get(n, 0.0) for n in lag.names])
    i_tau = lag.names.index("normal_force_lag_s")
    i_frac = lag.names.index("normal_force_lag_fraction")
    row[i_tau], row[i_frac] = 2.0, 0.0
    y0 = base.model_batch(base.p0[None, :])[0]
    np.testing.assert_allclose(lag.model_batch(row[None, :])[0], y0, rtol=0, atol=1e-12)
    # A short lag of the whole static C_N departs from quasi-steady in proportion to tau
    # (first order), and without a jump at the start (the lag state starts at C_N,qs).
    row[i_frac] = 1.0
    diffs, starts = [], []
    for tau in (0.2, 0.1):
        row[i_tau] = tau
        d = np.abs(lag.model_batch(row[None, :])[0][:, 0] - y0[:, 0])
        diffs.append(np.max(d[:100]))  # first 10 s, before the phase drift builds up
        starts.append(np.max(d[:5]))
    assert diffs[1] / diffs[0] == pytest.approx(0.5, abs=0.1)
    assert max(starts) < 0.02 * diffs[0]


@pytest.mark.slow
def test_added_mass_candidate_matches_the_truth_simulator():
    """The candidate's normal added mass against the truth simulator's (an independent
    formulation: complex-number kinematics, integrated by DOP853) with its axial added
    mass switched off: the same record to round-off, and far from the rigid model."""
    p = preset("cdt311")
    start = np.array([0.0, 0.0, 0.0, p.V_ss_fps, np.radians(20.0), 0.0])
    family = ParachuteFamily()

    def candidate(flight, mu):
        prob = family.problem([flight], effect="apparent_mass")
        row = dict(zip(prob.names, prob.p0, strict=True))
        row.update({"theta0_rad@0": start[4], "theta_dot0_rad_s@0": 0.0, "u_air0_fps@0": 0.0,
                    "w_air0_fps@0": p.V_ss_fps, "normal_added_mass_ratio": mu})  # fmt: skip
        return prob.model_batch(np.array([[row[n] for n in prob.names]]))[0]

    settings = {"apparent_mass": {"normal_mass_ratio": 0.4, "axial_to_normal": 0.0}}
    run = simulate_truth(p, settings, initial_state=start, duration_s=60.0)
    flight = run.to_flight("added_mass")
    y = candidate(flight, 0.4)
    assert np.max(np.abs(y[:, 0] - run.theta_rad)) < 1e-7
    assert np.max(np.abs(y[:, 1] - run.v_down_air_fps)) < 1e-5
    assert np.max(np.abs(y[:, 2] - run.v_lat_air_fps)) < 1e-5
    assert np.max(np.abs(candidate(flight, 0.0)[:, 0] - run.theta_rad)) > 0.1


@pytest.mark.slow
def test_a_two_pole_normal_force_lag_is_named_aero_lag():
    """The truth's Wagner-like lag (half at once, half through two poles) against the
    candidates it was confused with: a flexible vertical wind and damping(alpha)."""
    case = make_case("aero_lag", 0.6, seed=23, duration_s=150.0, holdout_duration_s=150.0)
    res = diagnose(case.train, case.holdout, effects=["aero_lag", "vertical_wind", "damping_alpha"])
    assert res.verdict["effect"] == "aero_lag"
    assert res.verdict["shrink_holdout_pct"] > 30.0


@pytest.mark.slow
def test_a_periodic_forcing_outside_the_library_is_unexplained():
    """Canopy breathing: a narrow V_n3,air line no candidate makes."""
    case = make_case("canopy_breathing", 0.7, seed=31, duration_s=150.0, holdout_duration_s=150.0)
    res = diagnose(case.train, case.holdout, effects=["riser_elasticity", "sensor_bias"])
    assert res.verdict["effect"] == "unexplained"
    assert any("narrow line" in note and "v_down_air_fps" in note for note in res.notes)


@pytest.mark.slow
def test_a_candidate_that_leaves_a_foreign_line_does_not_get_the_verdict():
    """Capsule drag and canopy breathing at once: the drag candidate closes most of the
    gap (supported), but the breathing line stays in V_n3,air, so the verdict does not
    name the drag as the cause."""
    p = preset("cdt311")
    flights = []
    for seed, theta0 in ((1, 0.25), (2, -0.2)):
        run = simulate_truth(
            p, {"capsule_drag": 0.9, "canopy_breathing": 0.7},
            initial_state=[0.0, 0.0, 0.0, p.V_ss_fps, theta0, 0.0], duration_s=150.0, seed=seed,
        )  # fmt: skip
        flights.append(run.to_flight(f"drag_and_breathing_{seed}"))
    res = diagnose(flights[0], flights[1], effects=["capsule_drag", "sensor_bias"])
    drag = next(c for c in res.ranking if c.effect == "capsule_drag")
    assert drag.supported and drag.shrink_holdout_pct > 30.0
    assert res.verdict["effect"] == "unexplained"
    assert any(note.startswith("capsule_drag closes") and "v_down_air_fps" in note
               for note in res.notes)  # fmt: skip


@pytest.mark.slow
def test_a_prior_names_an_absorbed_added_mass():
    """On a limit-cycle record the baseline absorbs a canopy added mass (m_n = 0.48 m_C)
    into C_N_alpha and C_N_alphadot (-30 %): from the flights alone the verdict is none.
    With the vehicles' aerodynamic database as prior, the added-mass candidate moves them
    back (the data are indifferent along that direction) and is named; a no-effect
    flight stays none with the same prior."""
    case = make_case("apparent_mass", 0.8, seed=5, duration_s=150.0, holdout_duration_s=150.0)
    effects = ["apparent_mass", "cn_shape", "capsule_drag"]
    alone = diagnose(case.train, case.holdout, effects=effects)
    assert alone.verdict["effect"] == "none"
    # A none verdict says what it takes for sensor noise: the channel the baseline explains
    # least, its residual rms against the channel's std (the baseline's own channel gaps).
    gaps = alone.baseline["channel_gaps_train"]
    worst = int(np.argmax(gaps))
    note = next(n for n in alone.notes if n.startswith("the largest baseline residual"))
    names = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")
    assert f"in {names[worst]}: its rms is {100 * gaps[worst]:.0f} % of" in note
    res = diagnose(case.train, case.holdout, effects=effects, prior=population_prior())
    assert res.verdict["effect"] == "apparent_mass"
    assert res.baseline["prior_z"]["CN_alpha"] < -4.0  # the absorbed shift, in prior sd
    best = res.ranking[0]
    assert best.delta_chi2_prior < -30.0
    assert 0.25 < best.parameters["normal_added_mass_ratio"] < 0.7  # truth 0.48
    for name in ("CN_alpha", "CN_alphadot"):  # most of the way back to the database
        assert abs(best.prior_z[name]) < 0.5 * abs(res.baseline["prior_z"][name])
    assert any(n.startswith("apparent_mass reconciles") for n in res.notes)
    quiet = make_case("none", 0.0, seed=12, duration_s=120.0, holdout_duration_s=120.0)
    assert diagnose(quiet.train, quiet.holdout, effects=effects, prior=population_prior())\
        .verdict["effect"] == "none"  # fmt: skip


@pytest.mark.slow
def test_predicted_holdout_shrinkage_is_near_the_realised(capsule_result):
    # Measured apart on this case: 61.4 % predicted from the training flight alone, 60.8 %
    # realised on the holdout; the stated tolerance is the gapbench target, 5 points.
    v = capsule_result.verdict
    pred, (lo, hi) = v["predicted_shrink_holdout_pct"], v["predicted_shrink_holdout_band_pct"]
    assert v["prediction_reason"] == ""
    assert abs(pred - v["shrink_holdout_pct"]) < 5.0
    assert lo <= pred <= hi
    # Gap-pooled over the two folds (docs/diagnosis.md, "Predicted holdout shrinkage").
    folds = v["prediction_folds"]
    assert [f["fit_on"] for f in folds] == ["early", "late"]
    pooled = 100 * (1 - sum(f["gap_after"] for f in folds) / sum(f["gap_before"] for f in folds))
    assert pred == pytest.approx(pooled, rel=1e-12)
    best = capsule_result.ranking[0]
    assert best.predicted_shrink_holdout_pct == pred
    assert all(c.predicted_shrink_holdout_pct is None and c.prediction_reason
               for c in capsule_result.ranking[1:])  # fmt: skip
    assert "realised" in capsule_result.prediction_summary()


@pytest.mark.slow
def test_predicted_shrinkage_does_not_use_the_holdout(capsule_case, capsule_result):
    # The same training flight with another holdout: another realised shrinkage, the
    # same prediction to the last bit.
    other = diagnose(
        capsule_case.train, capsule_case.holdout.window(0.0, 50.0), effects=["capsule_drag"]
    )
    a, b = capsule_result.verdict, other.verdict
    assert b["effect"] == "capsule_drag"
    assert abs(a["shrink_holdout_pct"] - b["shrink_holdout_pct"]) > 0.1
    assert b["predicted_shrink_holdout_pct"] == a["predicted_shrink_holdout_pct"]
    assert b["predicted_shrink_holdout_band_pct"] == a["predicted_shrink_holdout_band_pct"]
