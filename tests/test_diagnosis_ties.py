"""Ties the holdout cannot order go to the training evidence (docs/diagnosis.md, "Steps")."""

from types import SimpleNamespace

from pendctl.diagnosis.api import make_family
from pendctl.diagnosis.engine import GapDiagnosis, _sort
from pendctl.diagnosis.results import CandidateResult


def candidate(effect, holdout_score, delta_bic, supported=True):
    return CandidateResult(
        effect=effect, parameters={}, delta_bic=delta_bic, gap_train=0.1,
        gap_holdout=holdout_score, shrink_train_pct=10.0, shrink_holdout_pct=10.0,
        channel_gaps_holdout=[], converged=True, supported=supported,
        holdout_score=holdout_score,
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
