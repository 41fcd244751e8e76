"""Touchdown runs: a batch of dispersed descents integrated to the ground.

Descent to the ground: each run is integrated to a bound on its descent time (the
steady-descent time over 0.8, plus 10 s) with the output sampled every ``dt_s``, in two
legs (its group to 0.8 of the group's bound, then the runs still flying from their last
state to the bound); every sample is checked against the model's domain
(:func:`~pendctl.model.domain.first_exit`); the touchdown is where the capsule's
altitude, h0 - z - R_L cos(theta), crosses zero, found on the cubic Hermite interpolant
of the states between the two samples around the crossing (end derivatives from the
model's right-hand side). A run that has not landed by its bound is run again with twice
the bound (its inputs unchanged).

Accuracy (defaults ``dt_s = 0.5``, ``max_step_s = 0.1``): the integration step 0.1 s
keeps the theta error near 2e-7 rad over 900 s (:mod:`pendctl.simulation`); the Hermite
interpolant adds about (omega dt)^4 / 384 of the swing amplitude, below 1e-5 rad.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from ..model.domain import THETA_LIMIT_RAD, first_exit
from ..model.planar import P_H0, P_RHO, full_deriv, planar_aux
from ..params import AERO_NAMES, Parameters, parameter_set_argument
from .dispersions import DispersionError, RunInputs

__all__ = ["capsule_velocity", "capsule_altitude", "simulate_runs"]

_LAUNCH_LOCK = threading.Lock()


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
    # threads (the threads engine, a threaded Dask worker); omp and tbb are.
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
