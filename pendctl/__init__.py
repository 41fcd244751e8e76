"""pendctl: nonlinear dynamics, identification and analysis of parachute clusters in pendulum
motion (planar dumbbell model, output-error identification, describing function, limit
cycles, Lyapunov, sim-to-real gap diagnosis).

The console entry points (docs/cli.md):

>>> import pendctl
>>> params = pendctl.preset("cdt311")
>>> run = pendctl.simulate(params, model="rotational", duration_s=300.0, theta0_rad=0.05)
>>> round(run.amplitude_rad, 3)
0.3
"""

import importlib
import importlib.util

__version__ = "0.1.0"

# Public name -> defining module. Names and subpackages load on first use (PEP 562), so
# that `import pendctl` and the command line load only what a command needs (numba, scipy
# and python-control take seconds to import).
_EXPORTS = {
    "Parameters": ".params",
    "ParameterError": ".params",
    "preset": ".params",
    "load_toml": ".params",
    "save_toml": ".params",
    "simulate": ".simulation",
    "simulate_batch": ".simulation",
    "Wind": ".simulation",
    "FlightData": ".flightdata",
    "FlightDataError": ".flightdata",
    "read_flight": ".flightdata",
    "write_flight": ".flightdata",
    "synthetic_flight": ".synthetic",
    "identify": ".identification.parachute",
    "predict": ".identification.parachute",
    "analyze": ".analysis",
    "transfer_function": ".analysis",
    "describing_function_loop": ".analysis",
    "diagnose": ".diagnosis.api",
    "diagnose_many": ".diagnosis.batch",
}
__all__ = [*_EXPORTS, "__version__"]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    elif not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}"):
        value = importlib.import_module(f".{name}", __name__)  # a subpackage, e.g. pendctl.analysis
    else:
        raise AttributeError(f"module 'pendctl' has no attribute {name!r}")
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted({*globals(), *_EXPORTS})
