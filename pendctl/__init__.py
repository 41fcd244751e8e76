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

from .analysis import analyze, describing_function_loop, transfer_function
from .diagnosis.api import diagnose
from .flightdata import FlightData, FlightDataError, read_flight, write_flight
from .identification.parachute import identify, predict
from .params import ParameterError, Parameters, load_toml, preset, save_toml
from .simulation import Wind, simulate, simulate_batch
from .synthetic import synthetic_flight

__version__ = "0.1.0"
__all__ = [
    "Parameters",
    "ParameterError",
    "preset",
    "load_toml",
    "save_toml",
    "simulate",
    "simulate_batch",
    "Wind",
    "FlightData",
    "FlightDataError",
    "read_flight",
    "write_flight",
    "synthetic_flight",
    "identify",
    "predict",
    "analyze",
    "transfer_function",
    "describing_function_loop",
    "diagnose",
    "__version__",
]
