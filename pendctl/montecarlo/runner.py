"""Touchdown runs in batches, on Dask or in-process, streamed to resumable Parquet chunks.

A study of ``runs`` runs is cut into chunks of ``chunk_size`` consecutive run indices.
One task computes one chunk: it draws the chunk's inputs (each run from (seed, run
index) alone, :func:`~pendctl.montecarlo.dispersions.draw_runs`), integrates them
through the batch simulator and finds each touchdown. The client writes every finished
chunk to ``chunk-<k>.parquet`` in the output folder, atomically (a temporary file, then
a rename), so a file that exists is complete. A run that is started again on the same
folder skips the chunks it finds; a manifest in the folder guards against mixing
studies (a different seed, dispersion, parameter set or step). The final table is the
concatenation sorted by run index, checked to hold every run once.

Engines: ``"sequential"`` (the default: this process, the compiled batch kernel on all
cores), ``"dask-local"`` (a :class:`distributed.LocalCluster` of one single-threaded
worker process per core, no set-up) and ``"dask-distributed"`` (any ``dask.distributed``
cluster: a scheduler address, a scheduler file or the caller's client). Inside a Dask
task the kernel runs on one thread so workers do not oversubscribe the cores. Every
trajectory is integrated on its own with a fixed step, and a run's numbers depend only
on its inputs and its group (fixed by the study), so every engine, worker count and
thread count gives bit-identical results on one machine (the kernels are compiled for
the host CPU, so a cluster of different CPUs may differ in the last bits).

Descent to the ground: each run is integrated to a bound on its descent time (the
steady-descent time over 0.8, plus 10 s) with the output sampled every ``dt_s``, in two
legs (its group to 0.8 of the group's bound, then the runs still flying from their last
state to the bound); every sample is checked against the model's domain
(:func:`first_exit`); the
touchdown is where the capsule's altitude, h0 - z - R_L cos(theta), crosses zero, found
on the cubic Hermite interpolant of the states between the two samples around the
crossing (end derivatives from the model's right-hand side). A run that has not landed
by its bound is run again with twice the bound (its inputs unchanged).

Accuracy (defaults ``dt_s = 0.5``, ``max_step_s = 0.1``): the integration step 0.1 s
keeps the theta error near 2e-7 rad over 900 s (:mod:`pendctl.simulation`); the Hermite
interpolant adds about (omega dt)^4 / 384 of the swing amplitude, below 1e-5 rad.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.atomicio import atomic_open
from ..core.jsonsafe import dump_json
from ..model.domain import ALPHA_LIMIT_RAD, THETA_LIMIT_RAD, VALIDITY_LIMITS, first_exit
from ..model.planar import P_H0, P_RHO, full_deriv, planar_aux
from ..params import AERO_NAMES, Parameters, parameter_set_argument, preset
from .dispersions import DispersionError, Dispersions, RunInputs, _check_seed, draw_runs

__all__ = [
    "ENGINES",
    "capsule_velocity",
    "capsule_altitude",
    "simulate_runs",
    "Study",
    "simulate_chunk",
    "run_montecarlo",
    "load_results",
    "default_out_dir",
    "StudyInterrupted",
    "StudyFolderBusy",
    "VALIDITY_LIMITS",
    "ALPHA_LIMIT_RAD",
    "first_exit",
]

ENGINES = ("dask-local", "dask-distributed", "sequential")
#: Parent of the default results folders (one subfolder per study, see default_out_dir).
RESULTS_ROOT = "montecarlo-results"
MANIFEST = "manifest.json"
LOCK = ".lock"
RESULTS = "results.parquet"
_FORMAT = 1
#: Attempts at reaching the ground, each with twice the previous duration bound.
_ATTEMPTS = 3
_LAUNCH_LOCK = threading.Lock()


class StudyInterrupted(RuntimeError):
    """The computation stopped before every chunk was written (the scheduler or its
    workers were lost); the folder holds the finished chunks and the study resumes."""

    def __init__(self, message, out_dir, runs_present, runs):
        super().__init__(message)
        self.out_dir, self.runs_present, self.runs = out_dir, runs_present, runs


class StudyFolderBusy(ValueError):
    """Another process is writing the study folder (its lock is held)."""


# --------------------------------------------------------------------------- physics
def capsule_velocity(u_fps, w_fps, theta_rad, theta_dot_rad_s, R_L_ft):
    """Inertial (ground-relative) velocity of the capsule P_L along n1 and n3 (down).

    The capsule sits at r_L = r_CM + R_L b1 with b1 = (sin theta, cos theta), so
    v_L = v_CM + R_L theta_dot db1/dtheta = v_CM - R_L theta_dot b3, with
    b3 = (-cos theta, sin theta).

    Returns
    -------
    horizontal_fps, down_fps : ndarray
        ``u + R_L theta_dot cos(theta)`` and ``w - R_L theta_dot sin(theta)``.

    Examples
    --------
    >>> vx, vz = capsule_velocity(5.0, 33.0, 0.0, 0.1, 114.0)
    >>> float(vx), float(vz)
    (16.4, 33.0)
    """
    th = np.asarray(theta_rad, dtype=float)
    thd = np.asarray(theta_dot_rad_s, dtype=float)
    return u_fps + R_L_ft * thd * np.cos(th), w_fps - R_L_ft * thd * np.sin(th)


def capsule_altitude(altitude0_ft, z_ft, theta_rad, R_L_ft):
    """Capsule altitude h0 - z - R_L cos(theta), ft (h0: the mass centre's at t = 0)."""
    return altitude0_ft - z_ft - R_L_ft * np.cos(theta_rad)


def _hermite(y0, y1, f0, f1, dt, s):
    s2, s3 = s * s, s * s * s
    return (
        (2 * s3 - 3 * s2 + 1) * y0
        + (s3 - 2 * s2 + s) * dt * f0
        + (-2 * s3 + 3 * s2) * y1
        + (s3 - s2) * dt * f1
    )


def _launch(sim, *args):
    # The workqueue threading layer is not safe for concurrent launches from several
    # threads (a threaded Dask worker); omp and tbb are.
    import numba

    try:
        safe = numba.threading_layer() in ("omp", "tbb")
    except ValueError:  # nothing launched yet in this process
        safe = False
    if safe:
        return sim.run(*args)
    with _LAUNCH_LOCK:
        return sim.run(*args)


@parameter_set_argument()
def simulate_runs(
    runs: RunInputs,
    params: Parameters,
    dt_s: float = 0.5,
    max_step_s: float = 0.1,
    group_size: int = 64,
):
    """Integrate runs to the ground, or to where they leave the model, and classify them.

    Runs are sorted by their duration bound and integrated in groups of ``group_size``
    through :meth:`pendctl.simulation.Simulator.run`, so short descents do not pay for
    long ones, in two legs: the group to :data:`FIRST_LEG` of its longest bound, then the
    runs still flying (and within their own bound) from their last state to the
    group's longest bound. Memory is bounded by
    ``group_size x duration / dt_s x 6`` floats. Every output sample is checked against
    the model's domain (:func:`first_exit`); a run lands only if the capsule reaches
    the ground before the first sample outside it.

    Parameters
    ----------
    runs : RunInputs
    params : Parameters
        Nominal set (Table 1; the aerodynamics come from ``runs``).
    dt_s, max_step_s : float
        Output interval and longest integration step, s.

    Returns
    -------
    pandas.DataFrame
        One row per run (same order as ``runs``): ``status`` (``"landed"``,
        ``"left_validity"``: a sample left the model's domain before the ground, with the
        limit in ``validity_limit``; ``"integration_failure"``: the state became
        non-finite with no limit crossed at an earlier sample; ``"timeout"``: still
        airborne at the bound), ``validity_limit`` (one of :data:`VALIDITY_LIMITS`, or
        ``""``), ``reached_ground``, ``touchdown_time_s``, ``touchdown_theta_deg``
        (signed), ``swing_angle_deg`` (magnitude), ``swing_rate_deg_s`` (magnitude),
        ``horizontal_velocity_fps`` (signed, along n1), ``horizontal_speed_fps``,
        ``vertical_speed_fps`` (down), ``wind_plane_touchdown_fps``,
        ``max_swing_angle_deg`` (over the samples inside the domain), ``diverged_at_s``
        (time of the first sample outside the domain) and ``output_dt_s``.
    """
    import pandas as pd

    from ..simulation import Simulator, Wind, standard_density_table

    n = len(runs)
    table = runs.inputs
    h0 = table["release_altitude_ft"].to_numpy(float)
    bound = table["duration_bound_s"].to_numpy(float)
    aero = table[list(AERO_NAMES)].to_numpy(float)
    rho = (
        params.rho_slug_ft3 * table["density_scale"].to_numpy(float)
        if runs.density == "constant"
        else None
    )
    if runs.density == "standard":
        d_h, d_rho = standard_density_table()
    else:
        d_h = d_rho = np.empty(0)
    R_L = params.R_L_ft

    out = {
        "status": np.full(n, "timeout", dtype=object),
        "validity_limit": np.full(n, "", dtype=object),
        "reached_ground": np.zeros(n, dtype=bool),
        "touchdown_time_s": np.full(n, np.nan),
        "touchdown_theta_deg": np.full(n, np.nan),
        "swing_angle_deg": np.full(n, np.nan),
        "swing_rate_deg_s": np.full(n, np.nan),
        "horizontal_velocity_fps": np.full(n, np.nan),
        "horizontal_speed_fps": np.full(n, np.nan),
        "vertical_speed_fps": np.full(n, np.nan),
        "wind_plane_touchdown_fps": np.full(n, np.nan),
        "max_swing_angle_deg": np.full(n, np.nan),
        "diverged_at_s": np.full(n, np.nan),
        "output_dt_s": np.full(n, float(dt_s)),
    }
    order = np.argsort(bound, kind="stable")
    for start in range(0, n, group_size):
        group = order[start : start + group_size]
        nw = max(runs.wind_plane_fps[i].size for i in group)
        Wx = np.empty((group.size, nw))
        Wz = np.empty((group.size, nw))
        for r, i in enumerate(group):  # hold each run's last value to the common length
            wx, wz = runs.wind_plane_fps[i], runs.wind_down_fps[i]
            Wx[r, : wx.size], Wx[r, wx.size :] = wx, wx[-1]
            Wz[r, : wz.size], Wz[r, wz.size :] = wz, wz[-1]
        flight = _Flight(group, out, h0[group], bound[group], Wx, Wz, R_L, params.R_C_ft, dt_s)
        alt0 = capsule_altitude(h0[group], runs.initial_states[group, 1],
                                runs.initial_states[group, 4], R_L)  # fmt: skip
        if np.any(alt0 <= 0):
            raise DispersionError("release.altitude_ft: a run starts with the capsule below 0")
        # Two legs: most runs land within FIRST_LEG of the group's bound; the others go
        # on from their last state (the wind tables shifted by whole seconds) to the
        # bound, so the group does not carry every run to its longest bound.
        active = np.arange(group.size)
        S = runs.initial_states[group].copy()
        P = None
        for t0, duration in _legs(dt_s, float(np.max(bound[group]))):
            sim = Simulator(
                params, "full", duration, dt_s, wind=Wind(np.arange(nw, dtype=float),
                np.zeros(nw)), density=runs.density, max_step_s=max_step_s,
            )  # fmt: skip
            if P is None:
                P = sim.pack(aero[group])
                P[:, P_H0] = h0[group]
                if rho is not None:
                    P[:, P_RHO] = rho[group]
            shift = int(round(t0))
            Y = _launch(sim, P[active], S[active], _shifted(Wx[active], shift),
                        _shifted(Wz[active], shift))  # fmt: skip
            going = flight.segment(active, Y, t0 + sim.time_s, P[active], d_h, d_rho)
            S[active[going]] = Y[going, -1]
            active = active[going]
            if active.size == 0:
                break
    return pd.DataFrame(out)


#: The first leg of a group's integration, as a fraction of its longest duration bound
#: (the bound is the steady-descent time / 0.8 + 10 s, so the first leg is about that
#: time + 8 s: where most runs land).
FIRST_LEG = 0.8


def _legs(dt_s: float, duration_s: float):
    """(start, length) of the legs, s: whole seconds and output intervals, or one leg."""
    first = float(math.ceil(FIRST_LEG * duration_s))
    m = first / dt_s
    if abs(m - round(m)) > 1e-9 * m or first >= duration_s:
        return [(0.0, duration_s)]
    rest = math.ceil((duration_s - first) / dt_s - 1e-9) * dt_s
    return [(0.0, first), (first, rest)]


def _shifted(W, shift):
    """Wind tables from sample ``shift`` on (the last value held to the same length)."""
    if shift == 0:
        return W
    out = np.empty_like(W)
    k = W.shape[1] - shift
    if k > 0:
        out[:, :k] = W[:, shift:]
        out[:, k:] = W[:, -1:]
    else:
        out[:] = W[:, -1:]
    return out


class _Flight:
    """The runs of one group as they are flown segment by segment (writes ``out``)."""

    def __init__(self, group, out, h0, bound, Wx, Wz, R_L, R_C, dt_s):
        self.group, self.out, self.h0, self.bound = group, out, h0, bound
        self.Wx, self.Wz, self.R_L, self.R_C, self.dt = Wx, Wz, R_L, R_C, dt_s
        self.max_swing = np.zeros(group.size)
        self.grid = np.arange(Wx.shape[1], dtype=float)

    def segment(self, active, Y, times, P, d_h, d_rho):
        """Classify the active runs on one segment; True where a run flies on."""
        out, T = self.out, Y.shape[1]
        with np.errstate(invalid="ignore", over="ignore"):
            alt = capsule_altitude(self.h0[active][:, None], Y[:, :, 1], Y[:, :, 4], self.R_L)
        below = alt <= 0.0
        first_below = np.where(below.any(axis=1), np.argmax(below, axis=1), T)
        w_x = np.stack([np.interp(times, self.grid, w) for w in self.Wx[active]])
        w_z = np.stack([np.interp(times, self.grid, w) for w in self.Wz[active]])
        first_out, limit = first_exit(Y, P, w_x, w_z, self.R_C)
        end = np.minimum(first_below, first_out)
        inside = np.arange(T) < end[:, None]
        swing = np.where(inside, np.abs(np.where(inside, Y[:, :, 4], 0.0)), 0.0).max(axis=1)
        self.max_swing[active] = np.maximum(self.max_swing[active], swing)
        out["max_swing_angle_deg"][self.group[active]] = np.degrees(self.max_swing[active])
        landed = first_below < first_out
        left = ~landed & (first_out < T)
        g = self.group[active]
        out["status"][g[left]] = np.where(
            limit[left] == "non_finite", "integration_failure", "left_validity"
        )
        out["validity_limit"][g[left]] = limit[left]
        out["diverged_at_s"][g[left]] = times[first_out[left]]
        rows = np.flatnonzero(landed)
        if rows.size:
            self._land(active[rows], Y[rows], first_below[rows], times, P[rows], d_h, d_rho)
        return ~landed & ~left & (times[-1] < self.bound[active] - 1e-9)

    def _land(self, rows, Y, k, times, P, d_h, d_rho):
        out, i = self.out, self.group[rows]
        r = np.arange(rows.size)
        t, S = _touchdown(
            Y[r, k - 1], Y[r, k], times[k - 1], self.dt, self.h0[rows], self.R_L, P,
            self.Wx[rows], self.Wz[rows], d_h, d_rho,
        )  # fmt: skip
        # The interpolant between two samples inside the domain stays inside it but for
        # rounding; a touchdown state outside is never reported as a landing.
        bad = ~np.all(np.isfinite(S), axis=1) | (np.abs(S[:, 4]) >= THETA_LIMIT_RAD)
        if bad.any():
            out["status"][i[bad]] = "left_validity"
            out["validity_limit"][i[bad]] = "swing_angle"
            out["diverged_at_s"][i[bad]] = t[bad]
            rows, i, t, S = rows[~bad], i[~bad], t[~bad], S[~bad]
        vx, vz = capsule_velocity(S[:, 2], S[:, 3], S[:, 4], S[:, 5], self.R_L)
        out["status"][i] = "landed"
        out["reached_ground"][i] = True
        out["touchdown_time_s"][i] = t
        out["touchdown_theta_deg"][i] = np.degrees(S[:, 4])
        out["swing_angle_deg"][i] = np.abs(np.degrees(S[:, 4]))
        out["swing_rate_deg_s"][i] = np.abs(np.degrees(S[:, 5]))
        out["horizontal_velocity_fps"][i] = vx
        out["horizontal_speed_fps"][i] = np.abs(vx)
        out["vertical_speed_fps"][i] = vz
        for row, j, tj in zip(rows, i, t, strict=True):
            out["wind_plane_touchdown_fps"][j] = np.interp(tj, self.grid, self.Wx[row])


def _touchdown(S_a, S_b, t_a, dt, h0, R_L, P, Wx, Wz, d_h, d_rho):
    """(time, state) where the capsule altitude crosses zero between two output samples.

    Rows are runs: states S_a (at t_a, capsule above ground) and S_b (at t_a + dt, at or
    below). The states are cubic Hermite interpolants with end derivatives from the
    model's right-hand side; the crossing is bisected on that interpolant (the capsule
    descends monotonically within one interval).
    """
    aux = planar_aux(0.0, 1.0, (d_h, d_rho))  # the runner's wind grid: 1-s samples from 0
    F_a, F_b = np.empty_like(S_a), np.empty_like(S_b)
    for r in range(S_a.shape[0]):
        wind = np.stack([Wx[r], Wz[r]])
        for t, S, F in ((t_a[r], S_a, F_a), (t_a[r] + dt, S_b, F_b)):
            full_deriv(float(t), S[r], P[r], wind, aux, F[r])
    lo, hi = np.zeros(S_a.shape[0]), np.ones(S_a.shape[0])
    for _ in range(52):  # to the resolution of a double on [0, 1]
        mid = 0.5 * (lo + hi)
        z = _hermite(S_a[:, 1], S_b[:, 1], F_a[:, 1], F_b[:, 1], dt, mid)
        th = _hermite(S_a[:, 4], S_b[:, 4], F_a[:, 4], F_b[:, 4], dt, mid)
        above = capsule_altitude(h0, z, th, R_L) > 0.0
        lo, hi = np.where(above, mid, lo), np.where(above, hi, mid)
    s = 0.5 * (lo + hi)
    return t_a + s * dt, _hermite(S_a, S_b, F_a, F_b, dt, s[:, None])


# --------------------------------------------------------------------------- study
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
    import numba
    import pandas as pd

    previous = numba.get_num_threads()
    if numba_threads is not None:
        numba.set_num_threads(max(1, min(int(numba_threads), numba.config.NUMBA_NUM_THREADS)))
    try:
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
    finally:
        numba.set_num_threads(previous)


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


# --------------------------------------------------------------------------- storage
def _chunk_path(out_dir: Path, k: int) -> Path:
    return out_dir / f"chunk-{k:05d}.parquet"


def _chunk_complete(path: Path, expected: np.ndarray) -> bool:
    import pyarrow.parquet as pq

    if not path.exists():
        return False
    try:
        got = pq.read_table(path, columns=["run_index"]).column("run_index").to_numpy()
    except Exception:  # noqa: BLE001 - unreadable: compute the chunk again
        return False
    return got.shape == expected.shape and bool(np.all(got == expected))


def _write_parquet(frame, path: Path):
    with atomic_open(path, "wb") as handle:
        frame.to_parquet(handle, engine="pyarrow", index=False)


def _comparable(entry):
    """A manifest entry as JSON would return it, without free-text labels."""
    entry = json.loads(json.dumps(entry))
    if isinstance(entry, dict) and isinstance(entry.get("aero"), dict):
        entry["aero"].pop("source", None)
    return entry


def _prepare_out_dir(out_dir: Path, study: Study, overwrite: bool):
    out_dir.mkdir(parents=True, exist_ok=True)
    manifest = study.manifest()
    path = out_dir / MANIFEST
    if not path.exists() and not overwrite and any(out_dir.glob("chunk-*.parquet")):
        raise ValueError(f"out_dir: {out_dir} holds chunk files but no manifest; use overwrite")
    if path.exists() and not overwrite:
        try:
            old = json.loads(path.read_text())
        except ValueError:
            raise ValueError(f"{path}: unreadable manifest; remove it or pass overwrite") from None
        for key in ("format", "seed", "chunk_size", "dt_s", "max_step_s", "params", "dispersions"):
            if _comparable(old.get(key)) != _comparable(manifest[key]):
                raise ValueError(
                    f"out_dir: {out_dir} holds a study with a different {key}; "
                    "use another folder or overwrite"
                )
    # Temporary files of a writer that was killed mid-write (chunks, results, manifest);
    # the caller holds the folder's lock, so no live writer owns them.
    stale = list(out_dir.glob(".*.tmp"))
    if overwrite:
        stale += list(out_dir.glob("chunk-*.parquet")) + [out_dir / RESULTS]
    for p in stale:
        with contextlib.suppress(FileNotFoundError):
            p.unlink()
    dump_json(manifest, path)


def default_out_dir(study: Study, runs: int) -> Path:
    """The default folder of a study: ``montecarlo-results/<set>-seed<S>-runs<N>-<hash>``.

    ``<hash>`` is :meth:`Study.fingerprint` (parameters, dispersions, steps, chunk
    size), so two different studies never share a default folder and the same command
    resumes its own.
    """
    name = "".join(c if c.isalnum() or c in "-_." else "_" for c in study.params.name)
    return Path(RESULTS_ROOT) / f"{name}-seed{study.seed}-runs{runs}-{study.fingerprint()}"


@contextlib.contextmanager
def _folder_lock(out_dir: Path):
    """Hold an exclusive lock on the study folder; a second writer is refused.

    ``fcntl.flock`` on ``out_dir/.lock`` (``msvcrt.locking`` on Windows): the system
    releases it when the holder exits, killed or not, so a stale lock never blocks a
    resume.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    handle = open(out_dir / LOCK, "a+")  # noqa: SIM115 - held for the whole study
    try:
        try:
            _lock_file(handle)
        except OSError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise StudyFolderBusy(
                f"out_dir: {out_dir} is in use by a running study ({holder}); wait for it "
                "to finish or use another folder"
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"pid {os.getpid()}")
        handle.flush()
        yield
    finally:
        handle.close()


def _lock_file(handle):
    """Take an exclusive, non-blocking lock on an open file (OSError when held)."""
    try:
        import fcntl
    except ImportError:  # Windows
        import msvcrt

        handle.seek(0)
        msvcrt.locking(handle.fileno(), msvcrt.LK_NBLCK, 1)
        return
    fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)


# --------------------------------------------------------------------------- engines
def _progress(total, initial, enabled):
    from tqdm.auto import tqdm

    return tqdm(
        total=total, initial=initial, unit="run", desc="montecarlo", disable=not enabled,
        file=sys.stderr, smoothing=0.1,
    )  # fmt: skip


def _run_sequential(study, todo, runs, sink, numba_threads):
    for k in todo:
        sink(k, simulate_chunk(study, k, runs, numba_threads))


def _run_dask(client, study, todo, runs, sink):
    from distributed import as_completed

    # Keys unique to this call: a shared scheduler may run several studies at once.
    token = uuid.uuid4().hex[:12]
    futures = [
        client.submit(simulate_chunk, study, k, runs, 1, pure=False, key=f"pendctl-mc-{token}-{k}")
        for k in todo
    ]
    index = {f.key: k for f, k in zip(futures, todo, strict=True)}
    try:
        for future in as_completed(futures):
            if future.status == "error":  # a bug in a task: its own exception
                future.result()
            if future.status != "finished":  # cancelled: the scheduler or workers lost
                raise _Lost(f"chunk {index[future.key]} {future.status}")
            sink(index[future.key], future.result())
            future.release()
    finally:
        with contextlib.suppress(Exception):
            client.cancel([f for f in futures if not f.done()])


class _Lost(Exception):
    """The Dask side stopped delivering results."""


def _lost_errors():
    """Exceptions that mean the scheduler, the connection or the workers went away."""
    from distributed.client import FutureCancelledError

    errors = [_Lost, FutureCancelledError, OSError, TimeoutError]
    with contextlib.suppress(ImportError):
        from distributed.comm.core import CommClosedError

        errors.append(CommClosedError)
    with contextlib.suppress(ImportError):
        from distributed.scheduler import KilledWorker

        errors.append(KilledWorker)
    import asyncio
    import concurrent.futures

    errors += [asyncio.CancelledError, concurrent.futures.CancelledError]
    return tuple(errors)


@contextlib.contextmanager
def _dask_client(engine, scheduler, workers, client=None, scheduler_file=None, security=None):
    import logging

    from distributed import Client, LocalCluster

    if client is not None:  # the caller's: neither started nor closed here
        yield client, max(1, len(client.nthreads()))
        return
    if engine == "dask-distributed":
        kwargs = {"timeout": "30s"}
        if security is not None:
            kwargs["security"] = security
        if scheduler_file is not None:
            client = Client(scheduler_file=str(scheduler_file), **kwargs)
        else:
            client = Client(scheduler, **kwargs)
        try:
            yield client, max(1, len(client.nthreads()))
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    # The scheduler serves HTTP (health, metrics) even without a dashboard: a free
    # loopback port rather than 8787 on every interface.
    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    client = Client(cluster)
    try:
        yield client, n
    finally:
        client.close()
        cluster.close()


@parameter_set_argument(optional=True)
def run_montecarlo(
    runs: int,
    dispersions: Dispersions | None = None,
    *,
    params: Parameters | None = None,
    seed: int = 0,
    engine: str | None = None,
    scheduler: str | None = None,
    scheduler_file=None,
    client=None,
    security=None,
    workers: int | None = None,
    out_dir=None,
    chunk_size: int = 250,
    dt_s: float = 0.5,
    max_step_s: float = 0.1,
    overwrite: bool = False,
    progress: bool = False,
    max_chunks: int | None = None,
):
    """Run (or resume) a touchdown Monte Carlo study.

    Parameters
    ----------
    runs : int
        Number of runs.
    dispersions : Dispersions, optional
        Dispersed inputs and limits; default :meth:`Dispersions.default`.
    params : Parameters, optional
        Nominal parameter set; default ``cdt311``.
    seed : int
        Study seed; run i's inputs come from (seed, i) alone.
    engine : {"sequential", "dask-local", "dask-distributed"}, optional
        Default ``"dask-distributed"`` when a ``scheduler``, ``scheduler_file`` or
        ``client`` is given, else ``"sequential"`` (the fastest on one machine:
        no start-up, the batch kernel on every core; docs/montecarlo.md).
    scheduler : str, optional
        Address of a ``dask.distributed`` scheduler (e.g. ``"tcp://10.0.0.5:8786"``);
        its workers must import pendctl and, to write nothing themselves, need no
        shared file system (chunks come back to this process).
    scheduler_file : path, optional
        A scheduler file (``dask scheduler --scheduler-file``) instead of the address.
    client : distributed.Client, optional
        A client of the caller's (any cluster); used as is, not closed.
    security : distributed.Security, optional
        TLS settings passed to the client this function opens.
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    out_dir : path, optional
        Folder of the chunk files, the manifest and ``results.parquet``; an existing
        folder of the same study is resumed. Default :func:`default_out_dir`, one
        folder per study under ``montecarlo-results``.
    chunk_size : int
        Runs per task and per file.
    dt_s, max_step_s : float
        Output interval and longest integration step, s (see the module notes).
    overwrite : bool
        Discard what ``out_dir`` holds instead of resuming it.
    progress : bool
        Show a progress bar on stderr.
    max_chunks : int, optional
        Compute at most this many missing chunks, then stop and return what the folder
        holds (the table then lacks runs; a later call completes it).

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    StudyFolderBusy
        Another process holds the folder's lock.
    StudyInterrupted
        The Dask scheduler or its workers were lost; the finished chunks are kept and
        the same call resumes.

    Examples
    --------
    >>> import tempfile
    >>> from pendctl.montecarlo import Dispersions, run_montecarlo
    >>> d = Dispersions.default().replace(inputs={"release.altitude_ft": 1500.0})
    >>> mc = run_montecarlo(4, d, seed=3, engine="sequential", out_dir=tempfile.mkdtemp())
    >>> len(mc.table), mc.complete, bool(mc.table["reached_ground"].all())
    (4, True, True)
    """
    from .results import MonteCarloResult

    if isinstance(runs, bool) or not (isinstance(runs, (int, np.integer)) and runs >= 1):
        raise ValueError(f"runs: expected a positive integer, got {runs!r}")
    runs = int(runs)
    engine = _resolve_engine(engine, scheduler, scheduler_file, client, workers)
    study = Study(
        dispersions if dispersions is not None else Dispersions.default(),
        params if params is not None else preset("cdt311"),
        seed,
        chunk_size,
        float(dt_s),
        float(max_step_s),
    )
    draw_runs(study.dispersions, study.params, study.seed, [0])  # bad draws: before any file
    out_dir = Path(out_dir) if out_dir is not None else default_out_dir(study, runs)
    with _folder_lock(out_dir):
        _prepare_out_dir(out_dir, study, overwrite)
        n_chunks = math.ceil(runs / study.chunk_size)
        missing = [
            k
            for k in range(n_chunks)
            if not _chunk_complete(_chunk_path(out_dir, k), study.chunk_runs(k, runs))
        ]
        reused = n_chunks - len(missing)
        todo = missing if max_chunks is None else missing[: max(0, int(max_chunks))]
        done_runs = runs - sum(study.chunk_runs(k, runs).size for k in missing)
        bar = _progress(runs, done_runs, progress)

        def sink(k, frame):
            _write_parquet(frame, _chunk_path(out_dir, k))
            bar.update(len(frame))

        lost = _lost_errors() if engine != "sequential" else ()
        start = time.perf_counter()
        try:
            if engine == "sequential":
                workers_used = 1
                if todo:
                    _run_sequential(study, todo, runs, sink, None)
            else:
                cluster = _dask_client(engine, scheduler, workers, client, scheduler_file, security)
                with cluster as (dask_client, workers_used):
                    if todo:
                        _run_dask(dask_client, study, todo, runs, sink)
        except lost as exc:
            present = bar.n
            raise StudyInterrupted(
                f"the Dask cluster was lost after {present} of {runs} runs "
                f"({type(exc).__name__}: {exc}); the finished chunks are kept in {out_dir}",
                out_dir, present, runs,
            ) from exc  # fmt: skip
        finally:
            bar.close()
        elapsed = time.perf_counter() - start
        table, complete = _collect(out_dir, study, runs, n_chunks)
        results_path = out_dir / RESULTS
        if complete:
            _write_parquet(table, results_path)
    return MonteCarloResult(
        table=table,
        runs=runs,
        seed=study.seed,
        engine={"kind": engine, "workers": int(workers_used)},
        dispersions=study.dispersions,
        params=study.params,
        results_path=results_path if complete else None,
        out_dir=out_dir,
        complete=complete,
        chunks={"computed": len(todo), "reused": reused, "total": n_chunks},
        elapsed_s=elapsed,
        integration={"dt_s": study.dt_s, "max_step_s": study.max_step_s},
    )


def _resolve_engine(engine, scheduler, scheduler_file, client, workers) -> str:
    remote = [k for k, v in (("scheduler", scheduler), ("scheduler_file", scheduler_file),
                             ("client", client)) if v is not None]  # fmt: skip
    if len(remote) > 1:
        raise ValueError(f"{remote[1]}: give one of scheduler, scheduler_file and client")
    if engine is None:
        engine = "dask-distributed" if remote else "sequential"
    if engine not in ENGINES:
        raise ValueError(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    if engine == "dask-distributed" and not remote:
        raise ValueError(
            "scheduler: engine 'dask-distributed' needs a scheduler address, a scheduler "
            "file or a client"
        )
    if remote and engine != "dask-distributed":
        raise ValueError(f"{remote[0]}: only used by engine 'dask-distributed', not {engine!r}")
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1
    ):
        raise ValueError(f"workers: expected a positive integer, got {workers!r}")
    return engine


def _collect(out_dir: Path, study: Study, runs: int, n_chunks: int):
    """The chunk files in run order; (table, complete) with every run checked once."""
    import pandas as pd

    frames = []
    for k in range(n_chunks):
        path = _chunk_path(out_dir, k)
        if _chunk_complete(path, study.chunk_runs(k, runs)):
            frames.append(pd.read_parquet(path))
    if not frames:
        return pd.DataFrame(), False
    table = pd.concat(frames, ignore_index=True).sort_values("run_index", kind="stable")
    table = table.reset_index(drop=True)
    idx = table["run_index"].to_numpy()
    if np.unique(idx).size != idx.size:
        raise RuntimeError(f"{out_dir}: a run index appears twice among the chunk files")
    return table, bool(idx.size == runs and np.array_equal(idx, np.arange(runs)))


def load_results(out_dir):
    """Re-open a finished study from its folder (manifest and ``results.parquet``)."""
    import pandas as pd

    from .dispersions import Dispersions as _D
    from .results import MonteCarloResult

    out_dir = Path(out_dir)
    try:
        manifest = json.loads((out_dir / MANIFEST).read_text())
        table = pd.read_parquet(out_dir / RESULTS)
    except (OSError, ValueError) as exc:
        raise ValueError(f"out_dir: {out_dir} holds no finished study ({exc})") from None
    params = Parameters.from_dict(manifest["params"], name="manifest")
    return MonteCarloResult(
        table=table,
        runs=len(table),
        seed=manifest["seed"],
        engine={"kind": "loaded", "workers": 0},
        dispersions=_D.from_dict(manifest["dispersions"], where=str(out_dir / MANIFEST)),
        params=params,
        results_path=out_dir / RESULTS,
        out_dir=out_dir,
        complete=True,
        chunks={"computed": 0, "reused": math.ceil(len(table) / manifest["chunk_size"])},
        elapsed_s=0.0,
        integration={"dt_s": manifest["dt_s"], "max_step_s": manifest["max_step_s"]},
    )
