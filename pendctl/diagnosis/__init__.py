"""Sim-to-real gap diagnosis: where the model-vs-data gap lies, which unmodelled effect
causes it, and how far it shrinks once that effect is added (:mod:`.engine`), with the
parachute library of effects.md (:mod:`.parachute`) and the truth simulator that makes
sealed test flights (:mod:`.truth`)."""

from .engine import DiagnosisResult, GapDiagnosis, ModelFamily, gap, localise
from .parachute import PARACHUTE_CANDIDATES, ParachuteFamily, aerodynamic_prior

__all__ = [
    "diagnose",
    "DiagnosisResult",
    "GapDiagnosis",
    "ModelFamily",
    "ParachuteFamily",
    "PARACHUTE_CANDIDATES",
    "aerodynamic_prior",
    "gap",
    "localise",
]


def diagnose(
    train, holdout, *, model="parachute", effects=None, params=None, prior=None, progress=None,
    **options,
):  # fmt: skip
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
    prior : mapping, optional
        ``{name: (mean, sd)}`` prior knowledge of shared baseline parameters, e.g.
        :func:`~pendctl.diagnosis.parachute.aerodynamic_prior` of a wind-tunnel database.
        Effects that the re-identified baseline absorbs on a limit-cycle record (added
        mass, a C_N shape) can then be named by the parameters they reconcile with it.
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
    # The engine checks the effect names; the records' columns may then drop some.
    engine = GapDiagnosis(family, effects, prior=prior, progress=progress, **options)
    notes = []
    if hasattr(family, "require_columns"):
        needs = family.require_columns(
            engine.effects, train + holdout, explicit=effects is not None
        )
        for effect, col in needs:
            engine.effects.remove(effect)
            notes.append(f"effect {effect} skipped: the records have no {col} column")
    result = engine.fit(train, holdout)
    result.notes = notes + result.notes
    return result
