"""Verdict rules on given candidate scores (docs/diagnosis.md, "Steps"): ties the holdout
cannot order go to the training evidence; a none verdict names what it leaves unnamed."""

from types import SimpleNamespace

from pendctl.diagnosis.api import make_family
from pendctl.diagnosis.engine import GapDiagnosis, _sort
from pendctl.diagnosis.results import CandidateResult


def candidate(effect, holdout_score, delta_bic, supported=True, shrink=10.0, bic_hold=-20.0):
    return CandidateResult(
        effect=effect, parameters={}, delta_bic=delta_bic, gap_train=0.1,
        gap_holdout=holdout_score, shrink_train_pct=shrink, shrink_holdout_pct=shrink,
        channel_gaps_holdout=[], converged=True, supported=supported,
        holdout_score=holdout_score, delta_bic_holdout=bic_hold,
    )  # fmt: skip


def test_ties_are_ordered_by_training_evidence_the_rest_by_holdout_score():
    # 0.1288 and 0.12886 are 0.05 % apart (a randomised benchmark's inflation against a
    # wind spline); 0.14 is 9 % worse and keeps its place whatever its evidence.
    ranking = [
        candidate("not_supported", 0.05, -5000.0, supported=False),
        candidate("wind", 0.12880, -375.4),
        candidate("far", 0.14, -9000.0),
        candidate("inflation", 0.12886, -401.0),
    ]
    _sort(ranking, tie_tolerance=0.02)
    assert [c.effect for c in ranking] == ["inflation", "wind", "far", "not_supported"]
    _sort(ranking, tie_tolerance=0.0)  # no ties: the holdout score alone
    assert [c.effect for c in ranking] == ["wind", "inflation", "far", "not_supported"]


def test_the_verdict_names_the_tie_with_the_better_evidence_and_reports_the_other():
    engine = GapDiagnosis(make_family("parachute"), ["vertical_wind", "initial_conditions"])
    ranking = [candidate("vertical_wind", 0.12880, -375.4),
               candidate("initial_conditions", 0.12886, -401.0)]  # fmt: skip
    _sort(ranking, engine.tie_tolerance)
    base = SimpleNamespace(gap_holdout=0.1425, prior_z={})
    verdict, _ = engine._supported_verdict(ranking, ranking, base)
    assert verdict["effect"] == "initial_conditions"
    assert verdict["indistinguishable_from"] == ["vertical_wind"]
    assert verdict["confidence"] == "low"
    assert verdict["gap_after"] == 0.12886


def test_a_none_verdict_names_the_backed_candidates_too_small_to_be_named():
    # A stiff riser (randomised benchmark case): strong evidence on both flights, 0.95 % of
    # the holdout gap, below the 5 % a verdict needs. An unbacked candidate is not listed.
    engine = GapDiagnosis(make_family("parachute"), ["riser_elasticity", "cn_shape"])
    ranking = [candidate("riser_elasticity", 0.1129, -36.2, False, shrink=0.95, bic_hold=-51.8),
               candidate("cn_shape", 0.114, -4.0, False, shrink=0.1, bic_hold=-1.0)]  # fmt: skip
    loc = {"significant": False, "channels": {"v_lat_air_fps": {"share": 1.0, "nrms": 0.15}}}
    verdict, notes = engine._verdict(ranking, SimpleNamespace(gap_holdout=0.114), loc, [])
    assert verdict["effect"] == "none"
    backed = [n for n in notes if n.startswith("backed by the evidence on both sides")]
    assert backed == [
        "backed by the evidence on both sides but closing no more than 5 % of the holdout "
        "gap, so not named: riser_elasticity (training Delta BIC -36.2, holdout -51.8, "
        "0.95 % of the gap)"
    ]
    assert "the largest baseline residual is in v_lat_air_fps: its rms is 15 %" in notes[1]
