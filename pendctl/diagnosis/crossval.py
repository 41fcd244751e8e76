"""Leave-one-record-out cross-validation of a diagnosis' attribution.

With three or more records a single train / holdout split is one of many: the verdict
may rest on which record happened to be held out. Each record is held out in turn; the
baseline is re-identified on the others (warm-started from the whole run's optimum, its
initial states carried record by record), the verdict's candidate is fitted and scored
on the held-out record by the same rules as the run itself
(:class:`~pendctl.diagnosis.engine.GapDiagnosis`), and the fold *agrees* when the
candidate is supported there (for a verdict ``none`` or ``unexplained``: when the best
candidate of the run is not). The verdict reports the number of folds, how many agree and
each fold's holdout shrinkage (``verdict["cross_validation"]``, docs/cli.md).
"""

from __future__ import annotations

import math

__all__ = ["MIN_RECORDS", "leave_one_record_out", "cross_validation_note"]

#: Records (training and holdout together) from which the attribution is cross-validated.
MIN_RECORDS = 3


def _per_record(names, values) -> dict:
    """``{record index: {name without @i: value}}`` of a fit's per-record parameters."""
    out = {}
    for name, value in zip(names, values, strict=True):
        if "@" in name:
            base, _, idx = name.rpartition("@")
            if idx.isdigit():
                out.setdefault(int(idx), {})[base] = float(value)
    return out


def _number(x):
    """A float for the JSON, None when missing or not finite (a fold that failed)."""
    return float(x) if x is not None and math.isfinite(x) else None


def _start(shared, per_record, indices) -> dict:
    """Start values of a problem over the records ``indices`` (in that order)."""
    start = {k: v for k, v in shared.items() if k != "__effect__"}
    for pos, j in enumerate(indices):
        start.update({f"{n}@{pos}": v for n, v in per_record.get(j, {}).items()})
    return start


def leave_one_record_out(
    engine, train, holdout, base, verdict, ranking, context, bar=None
) -> dict | None:
    """Hold each record out in turn and score the verdict's candidate on it.

    Parameters
    ----------
    engine : GapDiagnosis
        The run's engine (its fits, rules and thresholds).
    train, holdout : list of FlightData
        The run's records (as prepared by the family).
    base : the run's re-identified baseline.
    verdict : dict
        The run's verdict.
    ranking : list of CandidateResult
        The run's ranking (the candidate of a verdict ``none`` / ``unexplained`` is its
        first entry).
    context : list of FlightData
        The records that set the numerical settings (all of them, as in the run).
    bar : pendctl.core.progress.Progress, optional
        The run's progress, told of each fold.

    Returns
    -------
    dict or None
        None with fewer than :data:`MIN_RECORDS` records or no candidate; else
        ``verdict`` (the run's), ``effect`` (the candidate cross-validated), ``folds``,
        ``agree``, and per fold
        ``held_out`` (record names), ``supported``, ``shrink_holdout_pct``,
        ``gap_before`` and ``gap_after`` (the held-out record's gap without and with the
        candidate; None for a fold whose fit failed, which does not agree).
    """
    records = list(train) + list(holdout)
    if len(records) < MIN_RECORDS or not ranking:
        return None
    named = verdict["effect"] not in ("none", "unexplained")
    if named:
        members = {verdict["effect"], *verdict.get("combined_with", [])}
        effect = next((c.effect for c in ranking if set(c.effect.split("+")) == members), None)
        if effect is None:
            return None
    else:
        effect = ranking[0].effect
    per_record = _per_record(base.prob.names, base.res.parameters)
    held = _per_record(base.hold_prob.names, base.hold_res.parameters)
    per_record.update({len(train) + i: v for i, v in held.items()})
    out = {"verdict": verdict["effect"], "effect": effect, "folds": len(records), "agree": 0,
           "held_out": [],
           "supported": [], "shrink_holdout_pct": [], "gap_before": [],
           "gap_after": []}  # fmt: skip
    for k, record in enumerate(records):
        if bar is not None:
            fold = f"cross-validation fold {k + 1}/{len(records)}"
            bar.status(fold, fold)
        keep = [j for j in range(len(records)) if j != k]
        fold_train = [records[j] for j in keep]
        try:
            fold_base = engine._fit_baseline(
                fold_train, [record], context,
                start=_start(base.shared, per_record, keep),
                hold_start=_start(base.shared, per_record, [k]),
            )  # fmt: skip
            cand = engine._evaluate(effect, fold_train, [record], fold_base, context)
        except (ValueError, FloatingPointError):
            cand, fold_base = None, None
        if cand is not None:
            engine._mark([cand])
        supported = bool(cand is not None and cand.supported)
        out["held_out"].append(getattr(record, "name", None) or f"record {k}")
        out["supported"].append(supported)
        out["agree"] += int(supported == named)
        out["shrink_holdout_pct"].append(_number(cand.shrink_holdout_pct if cand else None))
        out["gap_before"].append(_number(fold_base.gap_holdout if fold_base else None))
        out["gap_after"].append(_number(cand.gap_holdout if cand else None))
    return out


def cross_validation_note(cv: dict) -> str:
    """One line on the folds of :func:`leave_one_record_out`."""
    shrink = ", ".join("-" if s is None else f"{s:.0f} %" for s in cv["shrink_holdout_pct"])
    if cv["verdict"] in ("none", "unexplained"):
        what = (
            f"with the verdict {cv['verdict']} ({cv['effect']}, the best candidate, is "
            f"supported in {sum(cv['supported'])}; holdout shrinkage per fold: {shrink})"
        )
    else:
        what = f"on {cv['effect']} (holdout shrinkage per fold: {shrink})"
    return f"leave-one-record-out: {cv['agree']} of {cv['folds']} folds agree {what}"
