"""A Monte Carlo study: what fixes its numbers, and one chunk of its runs with retries.

A study of ``runs`` runs is cut into chunks of ``chunk_size`` consecutive run indices; one
task computes one chunk (:func:`simulate_chunk`): it draws the chunk's inputs (each run
from (seed, run index) alone), integrates them (:func:`~.flights.simulate_runs`) and
retries the runs that did not land.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from ..core.distributed import numba_threads as _kernel_threads
from ..params import Parameters
from .dispersions import Dispersions, _check_seed, draw_runs
from .flights import simulate_runs

__all__ = ["Study", "simulate_chunk"]

_FORMAT = 1
#: Attempts at reaching the ground, each with twice the previous duration bound.
_ATTEMPTS = 3


@dataclass(frozen=True)
class Study:
    """Everything that fixes a study's numbers (kept in the output folder's manifest).

    Attributes
    ----------
    dispersions : Dispersions
    params : Parameters
    seed : int
    chunk_size : int
        Runs per task and per Parquet file.
    dt_s, max_step_s : float
        Output interval and longest integration step, s.
    """

    dispersions: Dispersions
    params: Parameters
    seed: int
    chunk_size: int = 250
    dt_s: float = 0.5
    max_step_s: float = 0.1

    def __post_init__(self):
        _check_seed(self.seed)
        if isinstance(self.chunk_size, bool) or not (
            isinstance(self.chunk_size, (int, np.integer)) and self.chunk_size >= 1
        ):
            raise ValueError(f"chunk_size: expected a positive integer, got {self.chunk_size!r}")
        for key in ("dt_s", "max_step_s"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{key}: must be a positive number of seconds, got {value!r}")

    def manifest(self) -> dict:
        from .. import __version__

        return {
            "format": _FORMAT,
            "pendctl_version": __version__,
            "seed": int(self.seed),
            "chunk_size": int(self.chunk_size),
            "dt_s": float(self.dt_s),
            "max_step_s": float(self.max_step_s),
            "params": self.params.to_dict(),
            "dispersions": self.dispersions.to_dict(),
        }

    def fingerprint(self) -> str:
        """Eight hex digits of SHA-256 over what fixes the numbers but the seed."""
        import hashlib

        m = self.manifest()
        keys = ("format", "chunk_size", "dt_s", "max_step_s", "params", "dispersions")
        text = json.dumps({k: _comparable(m[k]) for k in keys}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:8]

    def chunk_runs(self, k: int, runs: int) -> np.ndarray:
        return np.arange(k * self.chunk_size, min((k + 1) * self.chunk_size, runs))


def simulate_chunk(study: Study, k: int, runs: int, numba_threads: int | None = None):
    """Inputs and touchdown results of chunk ``k`` of a ``runs``-run study (one task).

    Retries (each run's depend on its own outcome only): a run still airborne at its
    bound gets twice the bound. A run that left the domain (or became non-finite) is
    integrated again with a quarter of the step and the output on every step, until two
    successive attempts leave the domain at the same limit and time (within two output
    intervals): a numerical instability of a too-coarse step also throws the state out
    of the domain, but not at the same place at two steps. After the last attempt, a run
    whose last two exits agree in time is ``left_validity`` (a non-finite state then is
    the finite-time blow-up of the model's equations, limit ``non_finite``); otherwise
    it is an ``integration_failure``.

    Parameters
    ----------
    numba_threads : int, optional
        Threads of the compiled batch kernel in this call (1 inside Dask workers).

    Returns
    -------
    pandas.DataFrame
        Inputs (:class:`~pendctl.montecarlo.dispersions.RunInputs` columns) beside the
        touchdown columns of :func:`simulate_runs`, plus ``attempts`` and the
        ``max_step_s`` of the attempt that is kept.
    """
    import pandas as pd

    with _kernel_threads(numba_threads):
        idx = study.chunk_runs(k, runs)
        runs_in = draw_runs(study.dispersions, study.params, study.seed, idx)
        inputs = runs_in.inputs.copy()
        result = simulate_runs(runs_in, study.params, study.dt_s, study.max_step_s)
        inputs["attempts"] = np.ones(idx.size, dtype=np.int64)
        inputs["max_step_s"] = np.full(idx.size, study.max_step_s)
        factor = np.ones(idx.size)
        step = np.full(idx.size, study.max_step_s)
        # Exit time, limit and output interval of the attempt before.
        exit_before = np.full(idx.size, np.nan)
        limit_before = np.full(idx.size, "", dtype=object)
        dt_before = np.zeros(idx.size)
        for attempt in range(2, _ATTEMPTS + 1):
            status = result["status"].to_numpy()
            out = (status == "left_validity") | (status == "integration_failure")
            agreed = out & _same_exit(result, exit_before, limit_before, dt_before)
            retry = np.flatnonzero((status == "timeout") | (out & ~agreed))
            if retry.size == 0:
                break
            factor[status == "timeout"] *= 2.0
            refine = out & ~agreed
            dt_before[refine] = result["output_dt_s"].to_numpy(float)[refine]
            step[refine] /= 4.0
            exit_before[refine] = result["diverged_at_s"].to_numpy(float)[refine]
            limit_before[refine] = result["validity_limit"].to_numpy()[refine]
            for f, h in sorted({(factor[r], step[r]) for r in retry}):
                sel = retry[(factor[retry] == f) & (step[retry] == h)]
                again = draw_runs(
                    study.dispersions, study.params, study.seed, idx[sel], duration_factor=f
                )
                dt = study.dt_s if h == study.max_step_s else _output_interval(study.dt_s, h)
                redo = simulate_runs(again, study.params, dt, float(h))
                for col in result.columns:
                    result.loc[sel, col] = redo[col].to_numpy()
                inputs.loc[sel, "duration_bound_s"] = again.inputs["duration_bound_s"].to_numpy()
                inputs.loc[sel, "attempts"] = attempt
                inputs.loc[sel, "max_step_s"] = h
        status = result["status"].to_numpy()
        out = (status == "left_validity") | (status == "integration_failure")
        same_time = _same_exit(result, exit_before, None, dt_before)
        result.loc[out & same_time, "status"] = "left_validity"
        result.loc[out & ~same_time, "status"] = "integration_failure"
        result["reached_ground"] = result["reached_ground"].astype(bool)
        return pd.concat([inputs.reset_index(drop=True), result], axis=1)


def _same_exit(result, exit_before, limit_before, dt_before):
    """Runs whose exit matches the attempt before: time within two of that attempt's
    output intervals, and the same limit unless ``limit_before`` is None."""
    t = result["diverged_at_s"].to_numpy(float)
    same = np.abs(t - exit_before) <= 2.0 * dt_before  # False where there was none before
    if limit_before is not None:
        same &= result["validity_limit"].to_numpy() == limit_before
    return same


def _output_interval(dt_s: float, step_s: float) -> float:
    """An output interval near ``step_s`` that divides ``dt_s`` (retries watch every step)."""
    return dt_s / max(1, math.ceil(dt_s / step_s - 1e-9))


def _comparable(entry):
    """A manifest entry as JSON would return it, without free-text labels."""
    entry = json.loads(json.dumps(entry))
    if isinstance(entry, dict) and isinstance(entry.get("aero"), dict):
        entry["aero"].pop("source", None)
    return entry
