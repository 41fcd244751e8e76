"""The growing-horizon schedule of the parachute fit: two swing periods first, then doubled.

The output-error cost of a self-excited oscillation is multimodal along the parameters
that set the swing's amplitude and frequency (a simulated swing that drifts a period
against the data fits as badly as one far off). :func:`fit_growing_horizon` therefore
fits leading windows of the flight that end at :func:`horizon_ends_s`, each stage
starting from the previous estimate, the last on the whole record.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.oscillation import oscillation_periods
from ..core.progress import AUTO, Progress
from ..flightdata import FlightData
from ..params import AERO_NAMES, Parameters, parameter_set_argument
from .flight_model import FlightModel

__all__ = ["STAGE_MAX_ITERATIONS", "horizon_ends_s", "fit_growing_horizon"]

#: Iteration cap of the growing-horizon stages before the last (they only need to bring
#: the estimate close enough that the next, longer horizon stays in phase).
STAGE_MAX_ITERATIONS = 20


def horizon_ends_s(flight: FlightData, horizon_periods: float | None) -> list[float]:
    """End times of the growing-horizon stages: ``horizon_periods`` swing periods, doubled.

    The last entry is the end of the record. Without a detectable period, or with
    ``horizon_periods`` None, it is the only entry.

    Examples
    --------
    >>> from pendctl.synthetic import synthetic_flight
    >>> [round(t) for t in horizon_ends_s(synthetic_flight("cdt311"), 2.0)]
    [28, 55, 111, 221, 300]
    """
    t_first, t_last = float(flight.time_s[0]), float(flight.time_s[-1])
    if horizon_periods is None:
        return [t_last]
    if not (math.isfinite(horizon_periods) and horizon_periods > 0):
        raise ValueError(f"horizon_periods: expected a positive number, got {horizon_periods!r}")
    period_s = oscillation_periods(flight.time_s, flight.theta_rad).period_s
    if not math.isfinite(period_s):
        return [t_last]
    ends, span = [], horizon_periods * period_s
    while t_first + span < t_last:
        ends.append(t_first + span)
        span *= 2.0
    return [*ends, t_last]


@parameter_set_argument()
def fit_growing_horizon(
    flight, params, free, horizon_periods, max_step_s, settings, progress=AUTO,
    model_class=FlightModel,
):  # fmt: skip
    """Output-error fits on growing leading windows of ``flight``; the last on all of it.

    Free-run output error of a self-excited oscillation is multimodal in the
    parameters that set the swing amplitude and frequency: over a 300-s record (22
    periods) a start some percent off drifts the simulated swing against the data
    by a good part of a period, and Gauss-Newton settles in a phase-slipped optimum.
    Measured on the cdt311 stand-in from a start 10-20 % off the truth (CA0 +10 %,
    CA_alpha -20 %, alpha_o -10 %, CN_alpha +15 %, CN_alphadot -15 %), fitting the
    whole record at once: 14 of 50 noise seeds do not converge and most of the rest
    converge far from the truth (8-24 % coverage of the colored 95 % intervals).
    Over the first two periods the drift is too small to slip; each doubling of the
    horizon then starts within a fraction of a period. With the growing horizon all
    50 fits reach the estimate of a start at the truth, and so do all fits from
    four starts up to 30 % off (16 seeds each) and from alpha_o 67 % low (8 seeds).
    The initial-state entries refer to the first sample in every stage.

    Parameters
    ----------
    flight : FlightData
    params : Parameters
        Table 1 values and the start values of the aerodynamic parameters.
    free : sequence of str
        The estimated entries (:class:`~pendctl.identification.flight_model.FlightModel`).
    horizon_periods : float or None
        Length of the first stage in swing periods (:func:`horizon_ends_s`).
    max_step_s : float
        Longest integration step, s.
    settings : dict
        :class:`~pendctl.identification.OutputErrorEstimator` settings of the last stage;
        earlier stages are capped at :data:`STAGE_MAX_ITERATIONS` iterations.
    progress : "auto", bool, None or callable
        A bar over the stages on stderr (``"auto"``: when stderr is a terminal), or a
        callable called with a one-line message after each stage
        (:mod:`pendctl.core.progress`).
    model_class : type
        :class:`~pendctl.identification.flight_model.FlightModel` (the planar model) or
        :class:`~pendctl.identification.spatial_flight_model.SpatialFlightModel`.

    Returns
    -------
    model : FlightModel
        The model of the whole record.
    result : OutputErrorResult
        The fit of the last stage (the whole record).
    stages : list of dict
        ``t_end_s``, ``iterations``, ``model_evaluations``, ``converged``, ``message`` of
        each stage.
    """
    ends = horizon_ends_s(flight, horizon_periods)
    with Progress(len(ends), desc="identify", unit="stage", progress=progress) as bar:
        return _fit_stages(flight, params, free, ends, max_step_s, settings, bar, model_class)


def _fit_stages(flight, params, free, ends, max_step_s, settings, bar, model_class):
    """The stages of :func:`fit_growing_horizon`, one per end time in ``ends``."""
    p, stages = None, []
    for k, t_end in enumerate(ends):
        bar.status(f"{flight.time_s[0]:g}-{t_end:g} s")
        last = k == len(ends) - 1
        piece = flight if last else flight.window(None, t_end, min_periods=0)
        model = model_class(piece, params, free=free, max_step_s=max_step_s)
        start = _checked_start(model, flight, params) if p is None else p
        estimator = model.estimator(start, **_stage_settings(settings, last))
        try:
            result = estimator.fit(model.z, time_s=model.time_s)
        except ValueError as exc:
            if p is None or "non-finite outputs at the start" not in str(exc):
                raise
            raise ValueError(
                f"identify: the model diverges on {flight.name or 'the flight'} over "
                f"{model.time_s[0]:g}-{model.time_s[-1]:g} s from the estimate of the first "
                f"{stages[-1]['t_end_s']:g} s; the record does not behave like this model "
                "(check the column names and units, and Table 1)"
            ) from None
        p = result.parameters
        params = params.with_aero_vector(model.full_vectors(p)[0, :5])
        stages.append(_stage_record(model, result))
        bar.advance(_stage_message(k, len(ends), model, result))
    return model, result, stages


def _stage_settings(settings: dict, last: bool) -> dict:
    """Estimator settings of one stage: as given for the last, iterations capped before."""
    stage_settings = dict(settings)
    if not last:
        stage_settings["max_iterations"] = min(
            STAGE_MAX_ITERATIONS, settings.get("max_iterations", STAGE_MAX_ITERATIONS)
        )
    return stage_settings


def _checked_start(model: FlightModel, flight: FlightData, params: Parameters) -> np.ndarray:
    """The first stage's start vector; ValueError when the model diverges from it."""
    start = model.best_start()
    if not np.all(np.isfinite(model.simulate(start))):
        raise ValueError(
            f"params: the model diverges on {flight.name or 'the flight'} from the "
            "start values "
            + ", ".join(f"{n}={getattr(params, n):.4g}" for n in AERO_NAMES)
            + "; choose start values closer to the flight"
        )
    return start


def _stage_record(model: FlightModel, result) -> dict:
    """The ``stages`` entry of one stage (JSON-ready)."""
    return {
        "t_end_s": float(model.time_s[-1]),
        "iterations": int(result.iterations),
        "model_evaluations": int(result.n_model_evaluations),
        "converged": bool(result.converged),
        "message": result.message,
    }


def _stage_message(k: int, n_stages: int, model: FlightModel, result) -> str:
    """The one-line progress message after stage ``k`` (from 0)."""
    return (
        f"stage {k + 1}/{n_stages}: {model.time_s[0]:g}-{model.time_s[-1]:g} s, "
        f"{result.iterations} iterations" + ("" if result.converged else " (not converged)")
    )
