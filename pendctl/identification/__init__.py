"""System identification: output-error estimation, parameter uncertainty, fit metrics.

The estimator is model-generic (:class:`OutputErrorEstimator`: a callable
``parameters -> simulated outputs``); the uncertainty tools give Cramer-Rao and
colored-residual standard errors; :mod:`.metrics` holds the rms and model-vs-data
errors; the oscillation measures come from :mod:`pendctl.core.oscillation`.

The parachute layer: :mod:`.parachute` (``identify``, ``predict``) over
:mod:`.flight_model` (the model of one flight for the estimator), :mod:`.growing_horizon`
(the stage schedule), :mod:`.parachute_result` (results, report, JSON) and
:mod:`.parachute_plots` (figures).
"""

from ..core.oscillation import (
    dominant_frequency_fft,
    fundamental_frequency,
    oscillation_amplitude,
    oscillation_period,
    upward_zero_crossings,
)
from .metrics import fit_metrics, rms
from .output_error import (
    SCHEDULES,
    OutputErrorEstimator,
    OutputErrorResult,
    central_difference_sensitivities,
    fit_output_error,
)
from .uncertainty import (
    automatic_max_lag,
    colored_residual_covariance,
    correlation_matrix,
    cost_gradient,
    information_matrix,
    pseudo_inverse,
    residual_autocorrelation,
    stderr_from_covariance,
)

__all__ = [
    "OutputErrorEstimator",
    "OutputErrorResult",
    "SCHEDULES",
    "central_difference_sensitivities",
    "fit_output_error",
    "information_matrix",
    "cost_gradient",
    "pseudo_inverse",
    "stderr_from_covariance",
    "correlation_matrix",
    "residual_autocorrelation",
    "automatic_max_lag",
    "colored_residual_covariance",
    "rms",
    "upward_zero_crossings",
    "oscillation_amplitude",
    "oscillation_period",
    "fundamental_frequency",
    "dominant_frequency_fft",
    "fit_metrics",
]
