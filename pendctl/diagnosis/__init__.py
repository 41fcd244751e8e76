"""Sim-to-real gap diagnosis: where the model-vs-data gap lies, which unmodelled effect
causes it, and how far it shrinks once that effect is added (:mod:`.engine`), with the
parachute library of effects.md (:mod:`.parachute`) and the truth simulator that makes
sealed test flights (:mod:`.truth`)."""

from .engine import DiagnosisResult, GapDiagnosis, ModelFamily, gap, localise
from .parachute import PARACHUTE_CANDIDATES, ParachuteFamily

__all__ = [
    "diagnose",
    "DiagnosisResult",
    "GapDiagnosis",
    "ModelFamily",
    "ParachuteFamily",
    "PARACHUTE_CANDIDATES",
    "gap",
    "localise",
]


def diagnose(
    train, holdout, *, model="parachute", effects=None, params=None, progress=None, **options
):
    """Diagnose the gap between a model family and measured records.

    Parameters
    ----------
    train, holdout : FlightData or sequence of FlightData
        Training records (the baseline and every candidate are fitted on them) and holdout
        records (scored by free run with the training parameters, own initial state).
    model : {"parachute", "pendulum"}
        The model family and its effect library.
    effects : sequence of str, optional
        Candidates to try (default the whole library; an effect whose data columns are
        missing is then skipped with a note, or an error when asked for by name).
    params : Parameters, optional
        Parachute Table 1 values and start values.
    **options
        Passed to :class:`GapDiagnosis` (bic_threshold, min_shrink_pct, ...).

    Returns
    -------
    DiagnosisResult
    """
    train = [train] if hasattr(train, "time_s") else list(train)
    holdout = [holdout] if hasattr(holdout, "time_s") else list(holdout)
    if model == "parachute":
        family = ParachuteFamily(params)
    elif model == "pendulum":
        from .pendulum import PendulumFamily

        family = PendulumFamily()
    else:
        raise ValueError(f"model: unknown model family {model!r}; choose parachute or pendulum")
    requested = effects is not None
    effects = list(family.candidates) if effects is None else list(effects)
    notes = []
    if hasattr(family, "require_columns"):
        for effect, col in family.require_columns(effects, train + holdout, explicit=requested):
            effects.remove(effect)
            notes.append(f"effect {effect} skipped: the records have no {col} column")
    engine = GapDiagnosis(family, effects, progress=progress, **options)
    result = engine.fit(train, holdout)
    result.notes = notes + result.notes
    return result
