"""pendctl: nonlinear dynamics, identification and analysis of parachute clusters in pendulum motion."""

from .params import Parameters, ParameterError, load_toml, preset, save_toml

__version__ = "0.1.0"
__all__ = ["Parameters", "ParameterError", "preset", "load_toml", "save_toml", "__version__"]
