"""The predicted holdout shrinkage: its fallback on records too short to split, and its
calibration score in gapbench (analytic medians of hand-made rows)."""

import json

import pytest

from pendctl.diagnosis import CandidateResult, GapDiagnosis, ParachuteFamily
from pendctl.diagnosis.prediction import predict_shrinkage, split_in_time
from pendctl.gapbench.bench import GapBenchResult, shrinkage_calibration
from pendctl.gapbench.cases import make_case


@pytest.fixture(scope="module")
def short_case():
    # About four swing periods (~14 s each): each half holds fewer than the three periods
    # a holdout record needs.
    return make_case("capsule_drag", 0.7, seed=11, duration_s=56.0, holdout_duration_s=56.0)


def test_split_in_time_halves_each_record(short_case):
    early, late = split_in_time([short_case.train])
    t = short_case.train.time_s
    assert early[0].time_s[0] == t[0] and late[0].time_s[-1] == t[-1]
    assert early[0].time_s[-1] == pytest.approx(0.5 * (t[0] + t[-1]), abs=0.051)
    assert early[0].n_samples + late[0].n_samples in (t.size, t.size + 1)


def test_too_short_training_record_has_no_prediction_and_says_why(short_case):
    engine = GapDiagnosis(ParachuteFamily(), ["capsule_drag"], progress=False)
    # The split is refused before any fit: no baseline is needed to say so.
    found = predict_shrinkage(engine, "capsule_drag", [short_case.train], None, None)
    assert found["predicted_shrink_holdout_pct"] is None
    assert found["predicted_shrink_holdout_band_pct"] is None
    assert "too short to split" in found["prediction_reason"]
    assert "at least 3 are needed" in found["prediction_reason"]
    c = CandidateResult("capsule_drag", {}, -20.0, 0.1, 0.1, 50.0, 50.0, [0.1], True)
    c.set_prediction(found)
    d = json.loads(json.dumps(c.to_dict(), allow_nan=False))
    assert d["predicted_shrink_holdout_pct"] is None
    assert d["prediction_reason"] == found["prediction_reason"]


def _row(verdict, predicted, realised, band=None):
    return {"truth": verdict, "magnitude": 0.5, "verdict": verdict, "combined_with": [],
            "indistinguishable": [], "top2": [verdict], "shrink_train_pct": 0.0,
            "shrink_holdout_pct": realised, "shrink_predicted_pct": predicted,
            "shrink_predicted_band_pct": band, "seconds": 1.0}  # fmt: skip


def test_calibration_score_of_hand_made_rows():
    rows = [
        _row("density_altitude", 80.0, 88.0, [78.0, 90.0]),  # error -8, inside
        _row("capsule_drag", 61.0, 60.0, [62.0, 66.0]),  # +1, outside
        _row("sensor_delay", 56.0, 57.0, [55.0, 57.0]),  # -1, inside (edge)
        _row("vertical_wind", 82.0, 78.0, [79.0, 83.0]),  # +4, outside
        _row("none", None, 0.0),  # not an in-library verdict
        _row("unexplained", 30.0, 10.0),  # not an in-library verdict
        _row("cn_shape", None, 3.0),  # in library, no prediction
    ]
    s = shrinkage_calibration(rows)
    assert s["n"] == 4 and s["cases"] == [0, 1, 2, 3]
    # |errors| 8, 1, 1, 4: median (1 + 4) / 2; signed -8, 1, -1, 4: mean -1.
    assert s["median_abs_error_pts"] == pytest.approx(2.5, abs=1e-12)
    assert s["bias_pts"] == pytest.approx(-1.0, abs=1e-12)
    assert s["within_band_share"] == pytest.approx(0.5, abs=1e-12)
    bench = GapBenchResult(cases=[], verdicts=[], rows=rows)
    assert bench.scores()["shrinkage_calibration"]["n"] == 4
    md = bench.markdown()
    assert "median |predicted - realised| 2.5 points (target <= 5 points)" in md
    assert "| 61.0 | 60.0 |" in md and "| - | 0.0 |" in md


def test_calibration_score_without_cases_is_null():
    s = shrinkage_calibration([_row("none", None, 0.0)])
    assert s["n"] == 0 and s["median_abs_error_pts"] is None and s["bias_pts"] is None
    assert "n/a" in GapBenchResult(cases=[], verdicts=[], rows=[_row("none", None, 0.0)]).markdown()


def test_an_effect_at_the_record_start_is_predicted_by_its_training_shrinkage():
    # A canopy still inflating lives in each record's first seconds: a time split cannot
    # score it, every new record shows it. No fit runs: the prediction is the training value.
    from pendctl.diagnosis.prediction import METHOD, METHOD_AT_START, from_training

    engine = GapDiagnosis(ParachuteFamily(), ["initial_conditions", "capsule_drag"])
    ranking = [
        CandidateResult("initial_conditions", {}, -40.0, 1.0, 1.3, 41.4, 35.2, [], True),
        CandidateResult("capsule_drag", {}, -5.0, 1.5, 1.9, 12.0, 10.0, [], False),
    ]
    verdict = {"effect": "initial_conditions", "shrink_holdout_pct": 35.2}
    engine._predict(ranking, verdict, train=[], base=None)
    assert verdict["predicted_shrink_holdout_pct"] == 41.4
    assert verdict["predicted_shrink_holdout_band_pct"] == [41.4, 41.4]
    assert verdict["prediction_method"] == METHOD_AT_START != METHOD
    assert ranking[1].predicted_shrink_holdout_pct is None
    assert "only the verdict" in ranking[1].prediction_reason
    assert from_training(float("nan"))["predicted_shrink_holdout_pct"] is None
