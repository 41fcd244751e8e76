"""The predicted holdout shrinkage of a candidate, from the training records alone.

A candidate's training shrinkage ``1 - gap_train(candidate) / gap_train(baseline)`` is a
poor forecast of what it does on another flight: the baseline re-identified on the
training record absorbs part of the effect into its own parameters (an air-density
error into the aerodynamic coefficients, at that record's altitudes and winds), and on
a flight at other altitudes, winds and initial state the absorbed parameters are wrong,
so the holdout gap before the candidate is larger and the candidate closes more of it.
The training shrinkage is the within-sample figure; what transfers is an out-of-sample
one.

The prediction repeats the holdout scoring inside the training records. Each training
record is split in time at its middle into an early and a late part (a descent's two
halves differ in altitude, density and winds as two flights do, and each starts from
its own state). In each direction (early -> late, late -> early) the baseline and the
candidate are fitted on one part and scored on the other exactly as the engine scores
the holdout (:class:`~pendctl.diagnosis.engine.GapDiagnosis`: the same gap measure,
the training parameters carried, each record's initial state and per-record extras
re-fitted there). The two folds are pooled by their gaps,

    predicted = 100 (1 - sum_f gap_after_f / sum_f gap_before_f)  [%],

so a fold where the baseline is already good weighs little; the band is the range of
the two folds' own shrinkages. Each fit sees half the data the holdout's fit saw, and
the late part is extrapolated from the early one, as a holdout is: the folds are a
sample of the same kind of transfer, not of the same record length.

An effect that acts only at each record's start (a canopy still inflating,
:attr:`~pendctl.diagnosis.family.Candidate.at_record_start`) is absent from a record's
later half, so no time split can score it, while every new record carries it from its
own start. Its prediction is the training shrinkage, with the method saying so
(:func:`from_training`).

When a part holds too few swing periods to be scored as a holdout (the family's own
check of holdout records, :meth:`~pendctl.diagnosis.family.ModelFamily.check_records`)
or a fold's fit fails, there is no prediction: None, with the reason (docs/diagnosis.md,
"Predicted holdout shrinkage").
"""

from __future__ import annotations

import math

from .results import CandidateResult

__all__ = ["METHOD", "METHOD_AT_START", "predict_shrinkage", "from_training", "split_in_time"]

#: The ``prediction_method`` of the JSON.
METHOD = "time-split folds of the training records (early <-> late), gap-pooled"
#: The ``prediction_method`` of an effect confined to each record's start.
METHOD_AT_START = (
    "training shrinkage (the effect acts at each record's start, which a time split of "
    "the training records does not repeat)"
)


def split_in_time(records) -> tuple[list, list]:
    """The early and the late half of every record (split at the middle of its time span,
    the middle sample in both), in the records' order."""
    early, late = [], []
    for r in records:
        t0, t1 = float(r.time_s[0]), float(r.time_s[-1])
        mid = 0.5 * (t0 + t1)
        early.append(r.window(t0, mid, min_periods=0))
        late.append(r.window(mid, t1, min_periods=0))
    return early, late


def from_training(shrink_train_pct: float) -> dict:
    """The prediction of an effect confined to each record's start: its training
    shrinkage (module notes), with no band of folds beyond that value."""
    if not math.isfinite(shrink_train_pct):
        return _no_prediction("the training shrinkage is not finite")
    return {
        "predicted_shrink_holdout_pct": float(shrink_train_pct),
        "predicted_shrink_holdout_band_pct": [float(shrink_train_pct)] * 2,
        "prediction_method": METHOD_AT_START,
        "prediction_reason": "",
        "prediction_folds": [],
    }


def _no_prediction(reason: str) -> dict:
    """The entries of a prediction this method tried and could not make."""
    return {**CandidateResult.no_prediction(reason), "prediction_method": METHOD}


def _fold(engine, effect, fit_on, score_on, context, start) -> tuple[float, float]:
    """(gap before, gap after) of ``effect`` fitted on ``fit_on`` and scored on
    ``score_on`` by the engine's own baseline and candidate steps.

    A free run scored with fixed parameters has local optima in the record's initial
    state (a baseline that cannot match every channel at once may lock onto the phase
    of one channel or of the others): the baseline is scored from the engine's own
    start and from the candidate's initial states there, and keeps the smaller gap, so
    that the gap before is the baseline's, not a poor start's.
    """
    members = effect.split("+")
    base = engine._fit_baseline(fit_on, score_on, context, start=start)
    cprob, cres = engine._candidate_fit(effect, members, fit_on, base, context)
    shared = cprob.decode(cres.parameters)
    shared["__effect__"] = effect
    hprob, hres, after = engine._candidate_holdout(effect, members, shared, score_on, base, context)
    own = set(base.hold_prob.names)
    states = {n: v for n, v in zip(hprob.names, hres.parameters, strict=True) if n in own}
    before = base.gap_holdout
    try:
        _, _, again = engine._score_holdout(
            score_on, base.shared, context, start={**base.warm_holdout, **states}
        )
        before = min(before, again)
    except (ValueError, FloatingPointError):
        pass  # the engine's own start stands
    return before, after


def predict_shrinkage(engine, effect: str, train, base, context) -> dict:
    """The predicted holdout shrinkage of ``effect`` (module notes).

    Parameters
    ----------
    engine : GapDiagnosis
        The run's engine (its fits and settings).
    effect : str
        A candidate or a pair ``a+b``.
    train : list of FlightData
        The run's training records (as prepared by the family); no holdout enters.
    base : the run's baseline (its shared parameters start every fold's fit).
    context : list of FlightData
        The records that set the numerical settings of the run.

    Returns
    -------
    dict
        ``predicted_shrink_holdout_pct`` (%, or None), ``predicted_shrink_holdout_band_pct``
        ([lo, hi] of the folds' shrinkages, %, or None), ``prediction_method``,
        ``prediction_reason`` ("" when predicted), ``prediction_folds`` (per fold:
        ``fit_on``, ``gap_before``, ``gap_after``, ``shrink_pct``).
    """
    try:
        early, late = split_in_time(train)
        # Each part must be scorable as a holdout record, as the family requires.
        engine.family.check_records(early, late)
        engine.family.check_records(late, early)
    except ValueError as exc:
        return _no_prediction(f"training records too short to split in time: {exc}")
    shared = {k: v for k, v in base.shared.items() if k != "__effect__"}
    folds = []
    for label, fit_on, score_on in (("early", early, late), ("late", late, early)):
        try:
            # The early parts begin where the records do: the run's baseline optimum is
            # their start; the late parts grow their horizon from its shared parameters.
            start = (base.warm_train if label == "early"
                     else engine._warm_start(fit_on, context, start=shared))  # fmt: skip
            before, after = _fold(engine, effect, fit_on, score_on, context, start)
        except (ValueError, FloatingPointError) as exc:
            return _no_prediction(f"the {label}-half fold failed: {exc}")
        if not (math.isfinite(before) and math.isfinite(after) and before > 0):
            return _no_prediction(f"the {label}-half fold gave no finite gap")
        folds.append(
            {"fit_on": label, "gap_before": before, "gap_after": after,
             "shrink_pct": 100.0 * (1.0 - after / before)}
        )  # fmt: skip
    pooled = 100.0 * (
        1.0 - sum(f["gap_after"] for f in folds) / sum(f["gap_before"] for f in folds)
    )
    shrinks = [f["shrink_pct"] for f in folds]
    return {
        "predicted_shrink_holdout_pct": pooled,
        "predicted_shrink_holdout_band_pct": [min(shrinks), max(shrinks)],
        "prediction_method": METHOD,
        "prediction_reason": "",
        "prediction_folds": folds,
    }
