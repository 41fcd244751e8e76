"""System identification: output-error estimation, parameter uncertainty, fit metrics.

The estimator is model-generic (:class:`OutputErrorEstimator`: a callable
``parameters -> simulated outputs``); the uncertainty tools give Cramer-Rao and
colored-residual standard errors; :mod:`.metrics` holds the rms, amplitude and
frequency measures used across pendctl.
"""

from .metrics import (
    dominant_frequency_fft,
    fit_metrics,
    fundamental_frequency,
    oscillation_amplitude,
    oscillation_period,
    rms,
    upward_zero_crossings,
)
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
