"""The entry point of the gap diagnosis: :func:`diagnose` picks the family by name, drops
the candidates the records lack columns for, and runs the engine."""

from __future__ import annotations

from ..params import parameter_set_argument
from .engine import GapDiagnosis
from .family import ModelFamily
from .parachute import ParachuteFamily
from .pendulum import PendulumFamily

__all__ = ["diagnose", "make_family", "effect_choices", "MODEL_FAMILIES"]

#: Model families by the name ``diagnose(model=...)`` takes.
MODEL_FAMILIES = ("parachute", "pendulum")

_FAMILY_CLASSES = {"parachute": ParachuteFamily, "pendulum": PendulumFamily}


def effect_choices(model: str = "parachute") -> tuple[str, ...]:
    """The candidate effects of the family ``model``, in library order (docs/effects.md).

    >>> effect_choices("pendulum")[:2]
    ('coulomb_friction', 'quadratic_drag')
    """
    if model not in _FAMILY_CLASSES:
        raise ValueError(f"model: unknown model family {model!r}; choose parachute or pendulum")
    return tuple(_FAMILY_CLASSES[model].candidates)


@parameter_set_argument(optional=True)
def make_family(model: str = "parachute", params=None) -> ModelFamily:
    """The family named ``model`` (``params``: the parachute's Table 1 and start values)."""
    if model == "parachute":
        return ParachuteFamily(params)
    if model == "pendulum":
        return PendulumFamily()
    raise ValueError(f"model: unknown model family {model!r}; choose parachute or pendulum")


@parameter_set_argument(optional=True)
def diagnose(
    train, holdout, *, model="parachute", effects=None, params=None, prior=None, progress="auto",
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
        missing is then skipped with a note, or an error when asked for by name). A pair
        ``"a+b"`` is fitted jointly, exactly that pair (``["a+b"]`` fits nothing else).
    params : Parameters, optional
        Parachute Table 1 values and start values.
    prior : mapping, optional
        ``{name: (mean, sd)}`` prior knowledge of shared baseline parameters, e.g.
        :func:`~pendctl.diagnosis.parachute.aerodynamic_prior` of a wind-tunnel database.
        Effects that the re-identified baseline absorbs on a limit-cycle record (added
        mass, a C_N shape) can then be named by the parameters they reconcile with it.
    progress : "auto", bool, None or callable
        A tqdm bar over the candidates on stderr: ``"auto"`` (default) when stderr is a
        terminal, True always, False or None never; or a callable, called with one line
        per step instead (:mod:`pendctl.core.progress`).
    **options
        Passed to :class:`~pendctl.diagnosis.engine.GapDiagnosis` (bic_threshold,
        min_shrink_pct, ...; ``sensor_noise={channel: std}``, the sensors' noise figures,
        also tests the baseline residual's level against them).

    Returns
    -------
    DiagnosisResult
    """
    train = [train] if getattr(train, "time_s", None) is not None else list(train)
    holdout = [holdout] if getattr(holdout, "time_s", None) is not None else list(holdout)
    family = make_family(model, params)
    # The engine checks the effect names; the records' columns may then drop some.
    engine = GapDiagnosis(family, effects, prior=prior, progress=progress, **options)
    notes = []
    # Columns are the members' business: a pair a+b needs what a and b need.
    members = list(dict.fromkeys(m for e in engine.effects for m in e.split("+")))
    needs = dict(family.require_columns(members, train + holdout, explicit=effects is not None))
    for effect in list(engine.effects):
        col = next((needs[m] for m in effect.split("+") if m in needs), None)
        if col is not None:
            engine.effects.remove(effect)
            notes.append(f"effect {effect} skipped: the records have no {col} column")
    result = engine.fit(train, holdout)
    result.notes = notes + result.notes
    return result
