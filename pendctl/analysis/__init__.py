"""Nonlinear analysis of the pendulum mode: describing function, limit cycles, continuation,
equilibria, phase plane, spectrum and Lyapunov (paper Sec. IV), and :func:`analyze`, which
runs them together (``pendctl analyze``).

The Lyapunov names load on first use: they bring in sympy and mpmath, which
``import pendctl`` should not pay for.

Examples
--------
>>> import pendctl
>>> from pendctl.analysis import find_limit_cycle
>>> round(find_limit_cycle(pendctl.preset("cdt311"), "rotational").period_s, 2)
14.79
"""

from __future__ import annotations

import importlib

from .continuation import ContinuationResult, HopfPoint, continue_limit_cycle, hopf_point
from .describing import (
    DescribingFunctionLoop,
    DescribingFunctionResponse,
    LimitCyclePrediction,
    NonlinearElement,
    analytic_limit_cycle,
    cubic_describing_function,
    describing_function,
    describing_function_loop,
    describing_function_response,
    parachute_describing_function,
    parachute_linear_part,
    parachute_nonlinearity,
    transfer_function,
)
from .limit_cycle import (
    LimitCycle,
    NoLimitCycleError,
    ShootingResult,
    find_limit_cycle,
    shoot_periodic_orbit,
    vector_field,
)
from .linearization import Equilibrium, equilibria, equilibrium_state, linearize
from .overview import SECTIONS, AnalysisResult, analyze
from .phase_plane import (
    ConfigurationComparison,
    PhasePortrait,
    configuration_comparison,
    phase_portrait,
)
from .spectrum import ThetaSpectrum, theta_spectrum

_LAZY = {
    name: "lyapunov"
    for name in (
        "LyapunovAnalysis",
        "SignVerdict",
        "AnnulusCertificate",
        "lyapunov_analysis",
        "lie_derivative",
        "check_sign",
        "check_negative_semidefinite",
        "check_positive_definite",
        "certify_annulus",
        "certify_global_asymptotic_stability",
    )
}

__all__ = [
    "analyze",
    "AnalysisResult",
    "SECTIONS",
    "describing_function",
    "describing_function_response",
    "DescribingFunctionResponse",
    "parachute_describing_function",
    "parachute_nonlinearity",
    "parachute_linear_part",
    "transfer_function",
    "describing_function_loop",
    "DescribingFunctionLoop",
    "analytic_limit_cycle",
    "cubic_describing_function",
    "NonlinearElement",
    "LimitCyclePrediction",
    "find_limit_cycle",
    "LimitCycle",
    "NoLimitCycleError",
    "shoot_periodic_orbit",
    "ShootingResult",
    "vector_field",
    "hopf_point",
    "HopfPoint",
    "continue_limit_cycle",
    "ContinuationResult",
    "linearize",
    "equilibria",
    "equilibrium_state",
    "Equilibrium",
    "phase_portrait",
    "PhasePortrait",
    "configuration_comparison",
    "ConfigurationComparison",
    "theta_spectrum",
    "ThetaSpectrum",
    *_LAZY,
]


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
