"""Touchdown risk by Monte Carlo: dispersions, the batched Dask runner, results.

Typical use (10,000 runs in this process, the batch kernel on every core)::

    from pendctl.montecarlo import Dispersions, run_montecarlo
    mc = run_montecarlo(10_000, Dispersions.default(), seed=1)
    mc.exceedance()["swing_angle_deg"]       # {limit, probability, ci95, ...}
    mc.plot()

A script that starts a local Dask cluster (``engine="dask-local"``) must guard its entry
point with ``if __name__ == "__main__":`` (the worker processes are spawned and import it).
See ``docs/montecarlo.md`` for the dispersion file, the engines and the results.

Modules: :mod:`.dispersions` (the dispersed inputs and their draws), :mod:`.flights` (a
batch of runs integrated to the ground, the touchdown), :mod:`.study` (what fixes a
study's numbers, one chunk with its retries), :mod:`.storage` (the results folder:
manifest, lock, chunks), :mod:`.runner` (the engines and :func:`run_montecarlo`),
:mod:`.results` (statistics, exceedance, run classes).

>>> from pendctl.montecarlo import Dispersions
>>> Dispersions.default().limits   # illustrative: no public Orion limit is known
{'swing_angle_deg': 35.0, 'horizontal_speed_fps': 45.0, 'vertical_speed_fps': 50.0}
"""

from .dispersions import (
    DEFAULT_LIMITS,
    SCALAR_INPUTS,
    TABLE2_STDERR,
    TOUCHDOWN_METRICS,
    AeroDispersion,
    Constant,
    DispersionError,
    Dispersions,
    Normal,
    RunInputs,
    Uniform,
    draw_runs,
    load_dispersions,
    save_dispersions,
)
from .results import (
    RUN_CLASSES,
    MonteCarloResult,
    clopper_pearson_interval,
    logistic_sensitivity,
    proportion_interval,
    wilson_interval,
)
from .runner import (
    ALPHA_LIMIT_RAD,
    ENGINES,
    VALIDITY_LIMITS,
    Study,
    StudyFolderBusy,
    StudyInterrupted,
    capsule_altitude,
    capsule_velocity,
    default_out_dir,
    first_exit,
    load_results,
    run_montecarlo,
    simulate_chunk,
    simulate_runs,
)

__all__ = [
    "AeroDispersion",
    "Constant",
    "Normal",
    "Uniform",
    "Dispersions",
    "DispersionError",
    "RunInputs",
    "SCALAR_INPUTS",
    "TOUCHDOWN_METRICS",
    "TABLE2_STDERR",
    "DEFAULT_LIMITS",
    "draw_runs",
    "load_dispersions",
    "save_dispersions",
    "ENGINES",
    "VALIDITY_LIMITS",
    "ALPHA_LIMIT_RAD",
    "RUN_CLASSES",
    "Study",
    "StudyFolderBusy",
    "StudyInterrupted",
    "default_out_dir",
    "first_exit",
    "proportion_interval",
    "capsule_velocity",
    "capsule_altitude",
    "simulate_runs",
    "simulate_chunk",
    "run_montecarlo",
    "load_results",
    "MonteCarloResult",
    "wilson_interval",
    "clopper_pearson_interval",
    "logistic_sensitivity",
]
