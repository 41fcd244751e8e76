"""Output-error identification of the parachute model from flight data (paper Sec. III).

:func:`identify` estimates the free aerodynamic parameters of Eq. 7 (and, by default, the
initial state) from one flight; :func:`predict` runs a flight with given parameters,
fitting only its own initial state (the cross-flight check of Figs. 8-9), and
:func:`prediction_parameters` builds the parameter set it uses. The pieces live beside
this module:

:mod:`~pendctl.identification.flight_model`
    :class:`FlightModel`, the model of one flight as "parameters -> outputs" for the
    estimator (:data:`OUTPUTS`, :data:`INITIAL_STATE_NAMES`, sensitivities);
:mod:`~pendctl.identification.growing_horizon`
    the growing-horizon schedule (:func:`horizon_ends_s`): the cost is multimodal along
    the parameters that set the swing's amplitude and frequency, so the fit covers two
    periods first and doubles up to the whole record;
:mod:`~pendctl.identification.parachute_result`
    :class:`IdentificationResult` and :class:`PredictionResult` (report, docs/cli.md
    JSON, the ``fit`` block after :func:`transient_end_s`);
:mod:`~pendctl.identification.parachute_plots`
    their figures (:func:`plot_overlay`).

Every name of those modules listed in ``__all__`` below is importable from here.

Examples
--------
>>> import pendctl
>>> from pendctl.synthetic import synthetic_flight
>>> est = identify(synthetic_flight("cdt311"))
>>> est.converged
True
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..core.progress import check_progress
from ..flightdata import FlightData, check_against_parameters, read_flight
from ..flightdata.decimation import for_model
from ..params import AERO_NAMES, DEFAULT_BOUNDS, Parameters, as_parameters, preset
from .flight_model import INITIAL_STATE_NAMES, OUTPUTS, FlightModel
from .flight_model import OUTPUT_UNITS as OUTPUT_UNITS  # re-exported
from .growing_horizon import STAGE_MAX_ITERATIONS as STAGE_MAX_ITERATIONS  # re-exported
from .growing_horizon import fit_growing_horizon, horizon_ends_s
from .output_error import OutputErrorResult
from .parachute_plots import plot_overlay as plot_overlay  # re-exported
from .parachute_result import (
    IdentificationResult,
    PredictionResult,
    fit_block,
    outputs_dict,
    plausibility_checks,
    transient_end_s,
)
from .spatial_flight_model import SpatialFlightModel

__all__ = [
    "MODELS",
    "flight_model_class",
    "OUTPUTS",
    "INITIAL_STATE_NAMES",
    "DEFAULT_BOUNDS",
    "FlightModel",
    "IdentificationResult",
    "PredictionResult",
    "identify",
    "predict",
    "prediction_parameters",
    "horizon_ends_s",
    "transient_end_s",
]


#: The models ``identify`` and ``predict`` fit: the planar full model and the 3-D dumbbell.
MODELS = ("planar", "spatial")


def flight_model_class(flight: FlightData, model: str | None = None) -> type:
    """The flight model for ``flight``: planar, or spatial for a record with ``phi_rad``.

    Parameters
    ----------
    flight : FlightData
    model : {"planar", "spatial"} or None
        None chooses the spatial model when the record carries the out-of-plane angle
        ``phi_rad`` (docs/flight-data.md, "Out-of-plane channels"), the planar otherwise.

    Examples
    --------
    >>> from pendctl.synthetic import synthetic_flight
    >>> flight_model_class(synthetic_flight("cdt311", duration_s=60.0)).model_name
    'planar'
    """
    if model is None:
        model = "spatial" if flight.phi_rad is not None else "planar"
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)} or None, got {model!r}")
    if model == "spatial" and flight.phi_rad is None:
        raise ValueError(
            f"model: the spatial model needs the out-of-plane channel phi_rad, which "
            f"{flight.name or 'the flight'} does not have (docs/flight-data.md)"
        )
    return SpatialFlightModel if model == "spatial" else FlightModel


def _resolve_params(flight, params):
    """The start parameter set of ``identify``: as given, a preset name, or the sidecar's."""
    if params is None:
        return flight.parameters()
    if isinstance(params, str) and not params.endswith(".toml"):
        return flight.parameters(base=preset(params))
    return as_parameters(params)


def identify(
    flight: FlightData | str | Path,
    params: Parameters | str | None = None,
    *,
    estimate_initial_state: bool = True,
    free_aero=AERO_NAMES,
    horizon_periods: float | None = 2.0,
    max_step_s: float = 0.05,
    progress="auto",
    model: str | None = None,
    **settings,
) -> IdentificationResult:
    """Identify Theta = [CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot] from one flight.

    Parameters
    ----------
    flight : FlightData or path
        The pendulum portion of a flight (use ``flight.window`` to select it), or a
        flight-data CSV (docs/flight-data.md) to read. Its mean descent speed must be
        near the steady descent of ``params``
        (:func:`~pendctl.flightdata.check_against_parameters`); a high-rate record is
        decimated to the rate the model needs (:func:`~pendctl.flightdata.decimation.for_model`).
    params : Parameters, preset name or TOML path, optional
        Table 1 values and start values; default the flight's sidecar over ``cdt311``.
    estimate_initial_state : bool
        Estimate (theta0, theta_dot0, u_air0, w_air0) with the parameters (default), or
        take them from the first samples.
    free_aero : sequence of str
        The aerodynamic parameters to estimate (default all five).
    horizon_periods : float or None
        Fit a growing horizon: first the leading ``horizon_periods`` swing periods,
        then twice that, and so on up to the whole record, each stage starting from
        the previous estimate
        (:func:`~pendctl.identification.growing_horizon.fit_growing_horizon`). None fits
        the whole record at once, which needs start values close enough to keep the
        simulated swing in phase with the data over the entire record.
    max_step_s : float
        Longest integration step, s.
    progress : "auto", bool, None or callable
        A tqdm bar over the stages on stderr: ``"auto"`` (default) when stderr is a
        terminal, True always, False or None never; or a callable, called with a
        one-line message after each stage (and the decimation note) instead of a bar
        (:mod:`pendctl.core.progress`).
    model : {"planar", "spatial"} or None
        The model fitted (:func:`flight_model_class`): by default the spatial one for a
        record with ``phi_rad``, whose out-of-plane channels then join the output-error
        cost and whose initial state adds (phi0, phi_dot0, v_air0) (docs/spatial.md);
        ``"planar"`` fits the planar channels alone with the planar model.
    **settings
        Passed to :class:`~pendctl.identification.OutputErrorEstimator` (for the last
        stage; earlier stages are capped at :data:`STAGE_MAX_ITERATIONS` iterations).

    Returns
    -------
    IdentificationResult
        ``converged``, ``iterations`` and the uncertainties are those of the fit to the
        whole record; ``stages`` lists every stage.

    Examples
    --------
    >>> from pendctl.params import preset
    >>> from pendctl.synthetic import synthetic_flight
    >>> flight = synthetic_flight("cdt311", duration_s=150.0)
    >>> start = preset("cdt311").replace(CN_alpha=0.46, alpha_o=0.27)  # truth 0.40, 0.30
    >>> est = identify(flight, start)
    >>> est.converged, [round(s["t_end_s"]) for s in est.stages]
    (True, [28, 55, 111, 150])
    >>> abs(est.estimates["CN_alpha"][0] - 0.40) < 3 * est.estimates["CN_alpha"][2]
    True
    """
    check_progress(progress)
    if isinstance(flight, (str, Path)):
        flight = read_flight(flight)
    params = _resolve_params(flight, params)
    check_against_parameters(flight, params)
    model_flight = for_model(flight)  # a high-rate record at the rate the model needs
    if model_flight is not flight and callable(progress):  # a bar: the note is in .notes
        progress(model_flight.notes[-1])
    flight = model_flight
    model_class = flight_model_class(flight, model)
    free = tuple(free_aero) + (model_class.initial_state_names if estimate_initial_state else ())
    model, result, stages = fit_growing_horizon(
        flight, params, free, horizon_periods, max_step_s, settings, progress, model_class
    )
    full = model.full_vectors(result.parameters)[0]
    identified = params.with_aero_vector(full[:5])
    y = result.y_fit
    fit = fit_block(model, y)
    return IdentificationResult(
        parameters=identified,
        estimates=_aero_estimates(result),
        result=result,
        fit=fit,
        simulated=outputs_dict(y, model.output_names),
        flight=flight,
        model=model,
        stages=stages,
        checks=plausibility_checks(model, result, fit),
    )


def _aero_estimates(result: OutputErrorResult) -> dict:
    """``name -> (estimate, stderr, stderr_colored)`` of the free aerodynamic parameters.

    The errors of a parameter the data do not determine are NaN (``null`` in the JSON):
    the pseudo-inverse's zero along a null direction is not a standard error.
    """
    return {
        n: (
            float(p),
            *((math.nan, math.nan) if n in result.not_identifiable else (float(s), float(sc))),
        )
        for n, p, s, sc in zip(
            result.names, result.parameters, result.stderr, result.stderr_colored, strict=True
        )
        if n in AERO_NAMES
    }


def predict(
    flight: FlightData,
    estimates,
    *,
    estimate_initial_state: bool = True,
    horizon_periods: float | None = 2.0,
    max_step_s: float = 0.05,
    model: str | None = None,
) -> PredictionResult:
    """Predict ``flight`` with identified parameters (cross-flight check, Figs. 8-9).

    Parameters
    ----------
    flight : FlightData
    estimates : IdentificationResult, Parameters, preset name, TOML path or dict
        The parameters to predict with; a dict may be the ``identify`` JSON or
        ``{name: value}``.
    estimate_initial_state : bool
        Fit only the flight's own initial state (default, as docs/effects.md scores holdouts),
        or take it from the first samples.
    horizon_periods : float or None
        Growing-horizon fit of the initial state, as in :func:`identify`.
    max_step_s : float
        Longest integration step, s.
    model : {"planar", "spatial"} or None
        As :func:`identify`.

    Returns
    -------
    PredictionResult
        Its ``fit`` is the docs/cli.md ``fit`` block for this flight.
    """
    params = prediction_parameters(flight, estimates)
    check_against_parameters(flight, params)
    model_class = flight_model_class(flight, model)
    names = model_class.initial_state_names
    if estimate_initial_state:
        fitted, result, _ = fit_growing_horizon(
            flight, params, names, horizon_periods, max_step_s, {}, None, model_class
        )
        y, p_ic = result.y_fit, result.parameters
    else:
        fitted = model_class(flight, params, free=(), max_step_s=max_step_s)
        result, y, p_ic = None, fitted.simulate(np.empty(0)), fitted.fixed_initial_state
    return PredictionResult(
        parameters=params,
        fit=fit_block(fitted, y),
        simulated=outputs_dict(y, fitted.output_names),
        flight=flight,
        initial_state=np.asarray(p_ic, dtype=float),
        result=result,
        initial_state_names=names,
        model_name=fitted.model_name,
    )


def prediction_parameters(flight: FlightData, estimates) -> Parameters:
    """The parameter set :func:`predict` uses for ``flight``.

    The aerodynamic parameters come from ``estimates``; Table 1 from the flight's
    sidecar over the training flight's Table 1 (``table1`` of the JSON), so a holdout
    with its own weights or density keeps them. A :class:`Parameters` is used as given.

    Parameters
    ----------
    flight : FlightData
    estimates : IdentificationResult, Parameters, preset name, TOML path or dict
        A dict is the ``identify`` JSON (``{"parameters": {name: {"estimate": ...}}}``)
        or a plain ``{name: value}``.

    Raises
    ------
    ValueError
        One line naming the missing or invalid key.

    Examples
    --------
    >>> from pendctl.synthetic import synthetic_flight
    >>> est = {"parameters": {"CA0": {"estimate": 0.8}, "CA_alpha": {"estimate": -0.2}}}
    >>> prediction_parameters(synthetic_flight("cdt312"), est)
    Traceback (most recent call last):
    ...
    ValueError: estimates: missing parameter alpha_o (key 'parameters.alpha_o')
    """
    if isinstance(estimates, Parameters):
        return estimates
    if isinstance(estimates, str | os.PathLike):  # a preset name or a TOML file
        return as_parameters(estimates, "estimates")
    if isinstance(estimates, IdentificationResult):
        base = estimates.parameters
        aero = {k: float(getattr(base, k)) for k in AERO_NAMES}
    elif isinstance(estimates, dict):
        aero = _aero_from_json(estimates)
        base = _table1_from_json(estimates)
    else:
        raise TypeError(
            "estimates: expected an IdentificationResult, Parameters, preset, TOML file or dict"
        )
    return flight.parameters(base=base).replace(**aero)


def _aero_from_json(estimates: dict) -> dict:
    """``{name: value}`` of the aerodynamic parameters of an ``identify`` JSON or plain dict."""
    values = estimates.get("parameters", estimates)
    prefix = "parameters." if "parameters" in estimates else ""
    if not isinstance(values, dict):
        raise ValueError("estimates: key 'parameters' must map names to estimates")
    aero = {}
    for k in AERO_NAMES:
        if k not in values:
            raise ValueError(f"estimates: missing parameter {k} (key '{prefix}{k}')")
        v = values[k]
        if isinstance(v, dict):
            if "estimate" not in v:
                raise ValueError(f"estimates: missing key '{prefix}{k}.estimate'")
            v = v["estimate"]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ValueError(
                f"estimates: parameter {k} (key '{prefix}{k}'): expected a finite number, got {v!r}"
            )
        aero[k] = float(v)
    return aero


def _table1_from_json(estimates: dict) -> Parameters:
    """The training flight's Table 1 (``table1`` of the JSON) over ``cdt311``."""
    table1 = estimates.get("table1")
    if table1 is not None and not isinstance(table1, dict):
        raise ValueError("estimates: key 'table1' must map names to values")
    base = preset("cdt311")
    if table1:
        base = Parameters.from_dict(
            {k: v for k, v in table1.items() if k not in AERO_NAMES}, name=base.name
        )
    return base
