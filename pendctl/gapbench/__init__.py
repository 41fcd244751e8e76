"""Test data for the sim-to-real gap diagnosis and its blind benchmark.

The truth simulator (:mod:`.truth`, effects in :mod:`.effects`) makes flights with hidden
effects, :mod:`.cases` seals them into diagnosis cases with the answer kept apart, and
:mod:`.bench` hands the flights to :func:`pendctl.diagnosis.diagnose` and scores its
verdicts (``pendctl gapbench``), in this process or on Dask, resumable from the folder of
case files of :mod:`.store`. :mod:`.twins` measures what a case's effect leaves in the
baseline's residual, against the same flights without it.
"""

from .bench import (
    BenchCase,
    GapBenchInterrupted,
    GapBenchResult,
    population_prior,
    run_gapbench,
    sealed_cases,
)
from .cases import VEHICLE_SPREAD, TruthCase, make_case
from .effects import ALL_EFFECTS, EFFECTS, LIBRARY_EFFECTS, OUT_OF_LIBRARY_EFFECTS, EffectSpec
from .truth import FLIGHT_COLUMNS, TruthRun, simulate_truth
from .twins import twin_gaps

__all__ = [
    "ALL_EFFECTS",
    "BenchCase",
    "EFFECTS",
    "EffectSpec",
    "FLIGHT_COLUMNS",
    "GapBenchInterrupted",
    "GapBenchResult",
    "LIBRARY_EFFECTS",
    "OUT_OF_LIBRARY_EFFECTS",
    "TruthCase",
    "TruthRun",
    "VEHICLE_SPREAD",
    "make_case",
    "population_prior",
    "run_gapbench",
    "sealed_cases",
    "simulate_truth",
    "twin_gaps",
]
