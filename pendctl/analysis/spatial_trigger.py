"""What triggers pendulum motion from a steady descent in 3-D: wind shear, veer and gusts.

With the cubic C_N of Eq. 6 and alpha_o > 0 the vertical descent is itself an unstable
equilibrium (slope -CN_alpha / 2 at alpha = 0): its linearisation
(:func:`steady_descent_eigenvalues`) has a real eigenvalue lambda > 0, doubled by the
symmetry about the vertical (one in each vertical plane). In still air the exact descent
stays exact; any wind that changes along the path (a vertical gradient the cluster descends
through, a gust) forces a small tilt, which then grows as exp(lambda t). So the question
"which gradient triggers the motion" becomes: how long until the tilt exceeds a threshold,
t_onset ~ t_0 + ln(threshold / forced tilt) / lambda, with the forced tilt proportional to
the gradient while it is small, and into which mode the swing settles.

* :func:`trigger_flight`: one compiled flight from the steady descent (drifting with the
  wind at the release altitude) through a shear-and-veer profile
  (:func:`pendctl.model.spatial.shear_veer_profile`) and an optional 1-cosine gust; its
  onset time (:func:`onset_time`), the swing plane at onset against the direction in which
  the wind changes along the descent, and the regime it settles into
  (:func:`pendctl.analysis.spatial_regimes.classify_motion`).
* :func:`trigger_study`: a Monte Carlo over random profiles; the probability of onset
  within given times against the gradient magnitude.

docs/spatial.md gives the numbers for cdt311.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..core.validation import require_finite, require_positive
from ..model.spatial import run_spatial, shear_veer_profile, spatial_aux
from ..models import pack_params
from ..params import Parameters, parameter_set_argument
from .spatial import spatial_vector_field
from .spatial_regimes import classify_motion, link_projection

__all__ = [
    "steady_descent_eigenvalues",
    "onset_time",
    "WindCase",
    "TriggerResult",
    "trigger_flight",
    "TriggerStudy",
    "trigger_study",
]


@parameter_set_argument()
def steady_descent_eigenvalues(params: Parameters, eq11_sign: bool = False, step=1e-6):
    """Eigenvalues of the still-air vertical descent (reduced state), 1/s, largest real first.

    Central differences of :func:`pendctl.analysis.spatial.spatial_vector_field` at
    (u, v, w, theta, phi, theta_dot, phi_dot) = (0, 0, V_ss, 0, 0, 0, 0).

    Examples
    --------
    >>> import pendctl
    >>> lam = steady_descent_eigenvalues(pendctl.preset("cdt311"))
    >>> round(float(lam[0].real), 3), round(float(lam[1].real), 3)
    (0.506, 0.506)
    """
    f = spatial_vector_field(params, eq11_sign)
    x0 = np.array([0.0, 0.0, params.V_ss_fps, 0.0, 0.0, 0.0, 0.0])
    J = np.empty((7, 7))
    for k in range(7):
        d = np.zeros(7)
        d[k] = step
        J[:, k] = (np.asarray(f(x0 + d)) - np.asarray(f(x0 - d))) / (2.0 * step)
    lam = np.linalg.eigvals(J)
    return lam[np.argsort(-lam.real, kind="stable")]


def onset_time(time_s, tilt_rad, threshold_rad: float):
    """First time the tilt exceeds ``threshold_rad``, interpolated in log(tilt); None if never.

    Log-linear interpolation is exact for an exponential growth between two samples.
    """
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(tilt_rad, dtype=float)
    above = np.flatnonzero(a > threshold_rad)
    if above.size == 0:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    a0, a1 = a[k - 1], a[k]
    if a0 <= 0.0:
        return float(t[k])
    frac = math.log(threshold_rad / a0) / math.log(a1 / a0)
    return float(t[k - 1] + frac * (t[k] - t[k - 1]))


@dataclass
class WindCase:
    """A wind profile and gust of a trigger flight.

    ``speed_fps`` and ``direction_rad`` (from n1 towards n2) at the release altitude;
    ``shear_fps_per_ft`` and ``veer_rad_per_ft`` their changes per foot of altitude; a
    1-cosine gust of peak ``gust_fps`` towards ``gust_direction_rad`` starting at
    ``gust_start_s`` for ``gust_duration_s`` (0: none).
    """

    speed_fps: float = 0.0
    direction_rad: float = 0.0
    shear_fps_per_ft: float = 0.0
    veer_rad_per_ft: float = 0.0
    gust_fps: float = 0.0
    gust_direction_rad: float = 0.0
    gust_start_s: float = 20.0
    gust_duration_s: float = 5.0

    def gradient_per_s(self) -> float:
        """|dW/dh| at the release altitude, 1/s (shear and veer combined)."""
        return math.hypot(self.shear_fps_per_ft, self.speed_fps * self.veer_rad_per_ft)

    def gradient_direction_rad(self) -> float:
        """Direction of dW/dh at release (the wind met lower changes by -dW/dh dh)."""
        d = self.direction_rad
        gx = self.shear_fps_per_ft * math.cos(d) - self.speed_fps * self.veer_rad_per_ft * (
            math.sin(d)
        )
        gy = self.shear_fps_per_ft * math.sin(d) + self.speed_fps * self.veer_rad_per_ft * (
            math.cos(d)
        )
        return math.atan2(gy, gx)


@dataclass
class TriggerResult:
    """One trigger flight.

    Attributes
    ----------
    onset_time_s : float or None
        First time the link's tilt exceeds the threshold (None: not within the flight).
    plane_offset_rad : float or None
        Angle, in [0, pi/2], between the swing plane at onset (the link's azimuth) and the
        direction of the wind's change along the descent (of the gradient, or of the gust
        when there is no gradient).
    regime : str
        Of :func:`pendctl.analysis.spatial_regimes.classify_motion` over the last window.
    final_tilt_rad : float
        Mean tilt over that window.
    """

    onset_time_s: float | None
    plane_offset_rad: float | None
    regime: str
    final_tilt_rad: float
    time_s: np.ndarray = field(repr=False, default=None)
    tilt_rad: np.ndarray = field(repr=False, default=None)


def _gust_tables(case: WindCase, duration_s, table_dt_s=0.25):
    if case.gust_fps == 0.0:
        return np.empty((0, 0))
    t = np.arange(0.0, duration_s + 2 * table_dt_s, table_dt_s)
    tau = (t - case.gust_start_s) / case.gust_duration_s
    g = np.where((tau >= 0) & (tau <= 1), 0.5 * case.gust_fps * (1 - np.cos(2 * np.pi * tau)), 0)
    c, s = math.cos(case.gust_direction_rad), math.sin(case.gust_direction_rad)
    return np.ascontiguousarray(np.stack([g * c, g * s, 0.0 * g]))


@parameter_set_argument()
def trigger_flight(
    params: Parameters,
    case: WindCase,
    release_altitude_ft: float = 10000.0,
    duration_s: float = 300.0,
    dt_s: float = 0.1,
    sample_dt_s: float = 0.1,
    threshold_rad: float = 0.1,
    window_s: float = 100.0,
    eq11_sign: bool = False,
    keep_history: bool = False,
) -> TriggerResult:
    """A compiled flight from the steady vertical descent in the wind of ``case``.

    The CM starts at the release altitude at the wind's velocity there, descending at V_ss,
    the link vertical; the profile is sampled every 25 ft from the ground to 100 ft above
    the release.

    Returns
    -------
    TriggerResult
    """
    if not isinstance(case, WindCase):
        raise ValueError(f"case: expected a WindCase, got {type(case).__name__}")
    h0 = require_positive("release_altitude_ft", require_finite("release_altitude_ft",
                                                                release_altitude_ft))  # fmt: skip
    duration_s = require_positive("duration_s", require_finite("duration_s", duration_s))
    threshold_rad = require_positive("threshold_rad", threshold_rad)
    alt = np.arange(0.0, h0 + 100.0 + 1e-9, 25.0)
    profile = shear_veer_profile(alt, case.speed_fps, case.direction_rad, case.shear_fps_per_ft,
                                 case.veer_rad_per_ft, reference_altitude_ft=h0)  # fmt: skip
    aux = spatial_aux(0.0, 0.25, wind_profile=profile)
    U = _gust_tables(case, duration_s)[None]
    p = pack_params(params, eq11_sign=eq11_sign, altitude0_ft=h0)
    s0 = np.zeros(10)
    # Drifting with the wind at the canopy (R_C above the CM), descending at V_ss.
    h_canopy = h0 + params.R_C_ft
    s0[3] = np.interp(h_canopy, alt, profile[1])
    s0[4] = np.interp(h_canopy, alt, profile[2])
    s0[5] = params.V_ss_fps
    every = max(1, int(round(sample_dt_s / dt_s)))
    Y = run_spatial(s0[None], p[None], np.ascontiguousarray(U), aux, dt_s,
                    int(round(duration_s / dt_s)), every)[0]  # fmt: skip
    t = np.arange(Y.shape[0]) * dt_s * every
    h = link_projection(Y[:, 6], Y[:, 7])
    tilt = np.arcsin(np.clip(np.abs(h), 0.0, 1.0))
    t_on = onset_time(t, tilt, threshold_rad)
    offset = None
    if t_on is not None:
        k = int(np.searchsorted(t, t_on))
        direction = (case.gradient_direction_rad() if case.gradient_per_s() > 0.0
                     else case.gust_direction_rad)  # fmt: skip
        d = (np.angle(h[min(k, t.size - 1)]) - direction) % math.pi
        offset = float(min(d, math.pi - d))
    regime, modes = classify_motion(t, Y[:, 6], Y[:, 7], window_s)
    return TriggerResult(
        onset_time_s=t_on,
        plane_offset_rad=offset,
        regime=regime,
        final_tilt_rad=float(modes.tilt_mean_rad) if modes is not None else float("inf"),
        time_s=t if keep_history else None,
        tilt_rad=tilt if keep_history else None,
    )


@dataclass
class TriggerStudy:
    """A Monte Carlo of trigger flights over random wind profiles.

    Attributes
    ----------
    cases : list of WindCase
    results : list of TriggerResult
    gradient_per_s : ndarray
        |dW/dh| of each case, 1/s.
    has_gust : ndarray of bool
    wall_time_s : float
    duration_s, threshold_rad : float
    lam_per_s : float
        The steady descent's leading eigenvalue (real part).
    """

    cases: list
    results: list
    gradient_per_s: np.ndarray
    has_gust: np.ndarray
    wall_time_s: float
    duration_s: float
    threshold_rad: float
    lam_per_s: float

    @property
    def onset_times_s(self) -> np.ndarray:
        """Onset times, +inf where the tilt never exceeded the threshold."""
        return np.array([np.inf if r.onset_time_s is None else r.onset_time_s
                         for r in self.results])  # fmt: skip

    def onset_probability(self, bin_edges, within_s: float, gusts: bool = False):
        """P(onset within ``within_s``) per bin of the gradient, and the runs per bin.

        Runs with (``gusts=True``) or without a gust.
        """
        g, sel = self.gradient_per_s, self.has_gust == gusts
        on = self.onset_times_s <= within_s
        idx = np.digitize(g, bin_edges) - 1
        n = np.array([np.count_nonzero(sel & (idx == b)) for b in range(len(bin_edges) - 1)])
        k = np.array([np.count_nonzero(sel & on & (idx == b)) for b in range(len(bin_edges) - 1)])
        with np.errstate(invalid="ignore", divide="ignore"):
            prob = np.where(n > 0, k / np.maximum(n, 1), 0.0)
        return prob, n

    def regime_counts(self) -> dict:
        out: dict = {}
        for r in self.results:
            out[r.regime] = out.get(r.regime, 0) + 1
        return out


@parameter_set_argument()
def trigger_study(
    params: Parameters,
    n_runs: int = 400,
    seed: int = 0,
    gradient_range_per_s=(1e-9, 1e-2),
    max_speed_fps: float = 30.0,
    gust_fraction: float = 0.25,
    gust_range_fps=(1e-4, 3.0),
    duration_s: float = 300.0,
    threshold_rad: float = 0.1,
    **flight,
) -> TriggerStudy:
    """Trigger flights over random wind profiles (module docstring).

    Each case: wind speed uniform in [0, ``max_speed_fps``], direction uniform, gradient
    magnitude |dW/dh| log-uniform over ``gradient_range_per_s`` split between shear and veer
    at a uniform angle; with probability ``gust_fraction`` a 5-s 1-cosine gust of peak
    log-uniform over ``gust_range_fps`` in a uniform direction starting uniformly in
    [10, 60] s. Each flight is its own compiled call (the profile is shared by a batch).
    """
    rng = np.random.default_rng(seed)
    lo, hi = (math.log(require_positive("gradient_range_per_s", g)) for g in gradient_range_per_s)
    cases = []
    for _ in range(int(n_runs)):
        speed = rng.uniform(0.0, max_speed_fps)
        g = math.exp(rng.uniform(lo, hi))
        chi = rng.uniform(0.0, 2 * math.pi)
        # The veer part needs a wind to turn: below 1 ft/s the gradient is all shear.
        veer = g * math.sin(chi) / speed if speed > 1.0 else 0.0
        shear = g * math.cos(chi) if speed > 1.0 else g * (1 if chi < math.pi else -1)
        gust = 0.0
        if rng.uniform() < gust_fraction:
            gust = math.exp(rng.uniform(*np.log(gust_range_fps)))
        cases.append(
            WindCase(
                speed,
                rng.uniform(0, 2 * math.pi),
                shear,
                veer,
                gust,
                rng.uniform(0, 2 * math.pi),
                rng.uniform(10.0, 60.0),
                5.0,
            )
        )
    t0 = time.perf_counter()
    results = [trigger_flight(params, c, duration_s=duration_s, threshold_rad=threshold_rad,
                              **flight) for c in cases]  # fmt: skip
    wall = time.perf_counter() - t0
    return TriggerStudy(
        cases=cases,
        results=results,
        gradient_per_s=np.array([c.gradient_per_s() for c in cases]),
        has_gust=np.array([c.gust_fps > 0.0 for c in cases]),
        wall_time_s=wall,
        duration_s=duration_s,
        threshold_rad=threshold_rad,
        lam_per_s=float(steady_descent_eigenvalues(params, flight.get("eq11_sign", False))[0].real),
    )
