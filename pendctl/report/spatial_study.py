"""The 3-D results behind the report's section "Beyond the plane", in one cached object.

:func:`spatial_study` computes, for one parameter set, through the public API of
:mod:`pendctl.analysis.spatial`, :mod:`pendctl.analysis.spatial_regimes` and
:mod:`pendctl.analysis.spatial_trigger`:

* the planar limit cycle embedded in 3-D with its in-plane and out-of-plane Floquet
  multipliers (:func:`~pendctl.analysis.spatial.embedded_planar_cycle`);
* steady coning, its cone angle, rotation period and multipliers
  (:func:`~pendctl.analysis.spatial.coning_solution`), or why it was not found;
* two 3-D flights: the planar cycle started slightly out of its plane, and one start of
  the regime map's spread;
* a coarse regime map over C_N_alpha, alpha_o and C_N_alphadot, scaled from the parameter
  set (:func:`~pendctl.analysis.spatial_regimes.regime_map`);
* a small trigger study from the steady descent
  (:func:`~pendctl.analysis.spatial_trigger.trigger_study`).

The sizes are those of :class:`SpatialSettings` (:data:`FULL` for ``make reports``,
:data:`FAST` for ``--fast``); the result is a plain, picklable :class:`SpatialStudy`, which
the build keeps in its verified result cache keyed by the parameter set and the settings
(docs/report.md).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from ..analysis.limit_cycle import NoLimitCycleError
from ..analysis.spatial import NoConingError, coning_solution, embedded_planar_cycle
from ..analysis.spatial_regimes import initial_state_spread, regime_map, simulate_spatial
from ..analysis.spatial_trigger import trigger_study
from ..models import pack_params
from ..params import Parameters
from ..simulation import SimulationError

__all__ = ["SpatialSettings", "FULL", "FAST", "SpatialStudy", "spatial_study", "MAP_FIELDS"]

#: The parameters the regime map varies, in the order of its axes.
MAP_FIELDS = ("CN_alpha", "alpha_o", "CN_alphadot")


@dataclass(frozen=True)
class SpatialSettings:
    """Sizes of the report's 3-D studies (part of the result's cache key).

    Attributes
    ----------
    cn_alpha_factors, alpha_o_factors, cn_alphadot_factors : tuple of float
        The regime map's grid: these multiples of the parameter set's C_N_alpha, alpha_o
        and C_N_alphadot.
    n_initial : int
        Flights per grid point (:func:`~pendctl.analysis.spatial_regimes.initial_state_spread`).
    map_duration_s, map_window_s, dt_s : float
        Flight length, classification window and integration step of the map, s.
    trigger_runs : int
        Flights of the trigger study.
    trigger_duration_s : float
        Their length, s (long enough for the onset at the weakest gradient).
    trajectory_duration_s : float
        Length of the two flights of the trajectory figure, s.
    out_of_plane_rate_rad_s : float
        phi_dot added to the planar cycle's section point for the first of them.
    seed : int
    """

    cn_alpha_factors: tuple = (0.5, 1.0, 2.0)
    alpha_o_factors: tuple = (0.5, 1.0, 1.5)
    cn_alphadot_factors: tuple = (0.0, 0.5, 1.0, 2.0)
    n_initial: int = 8
    map_duration_s: float = 600.0
    map_window_s: float = 200.0
    dt_s: float = 0.1
    trigger_runs: int = 100
    trigger_duration_s: float = 90.0
    trajectory_duration_s: float = 400.0
    out_of_plane_rate_rad_s: float = 1e-4
    seed: int = 0

    @property
    def n_map_points(self) -> int:
        return (
            len(self.cn_alpha_factors) * len(self.alpha_o_factors) * len(self.cn_alphadot_factors)
        )

    @property
    def n_simulations(self) -> int:
        """Spatial flights of the section: the map's, the trigger study's and the two shown."""
        return self.n_map_points * self.n_initial + self.trigger_runs + 2

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


#: ``make reports``: 36 grid points x 8 starts, 100 trigger flights (390 flights in all).
FULL = SpatialSettings()
#: ``--fast`` (what the test suite builds): 12 grid points x 4 starts, 30 trigger flights.
FAST = SpatialSettings(
    cn_alpha_factors=(0.5, 1.0),
    alpha_o_factors=(1.0, 1.5),
    cn_alphadot_factors=(0.0, 1.0, 2.0),
    n_initial=4,
    trigger_runs=30,
    trajectory_duration_s=300.0,
)


@dataclass
class SpatialStudy:
    """What the section shows, as plain data (picklable, so the result cache keeps it).

    Attributes
    ----------
    settings : SpatialSettings
    cycle : dict or None
        :meth:`EmbeddedCycle.to_dict` plus ``floquet_multipliers`` (all 7, complex); None
        without a planar cycle.
    cycle_note : str
        Why there is no cycle ("" when there is).
    coning : dict or None
        :meth:`Coning.to_dict` (``floquet_multipliers`` as [re, im] pairs); None when the
        solve found none.
    coning_note : str
    trajectories : list of dict
        ``{"label", "time_s", "theta_rad", "phi_rad"}`` of the two flights shown.
    regime_map : RegimeMap
    trigger : dict
        ``gradient_per_s``, ``has_gust``, ``onset_time_s`` (inf: no onset), ``wall_time_s``,
        ``lam_per_s``, ``threshold_rad``, ``duration_s``, ``n_runs``, ``regimes``.
    timings_s : dict
        Wall time of each part, s.
    """

    settings: SpatialSettings
    cycle: dict | None
    cycle_note: str
    coning: dict | None
    coning_note: str
    trajectories: list
    regime_map: object
    trigger: dict
    timings_s: dict = field(default_factory=dict)


def _cycle(params, planar):
    """The embedded planar cycle as a dict, or (None, reason)."""
    try:
        if planar is None:
            cyc = embedded_planar_cycle(params)
        else:
            cyc = embedded_planar_cycle(params, planar=planar)
    except (NoLimitCycleError, SimulationError, RuntimeError) as exc:
        return None, None, f"no planar limit cycle ({exc})"
    out = cyc.to_dict()
    out["floquet_multipliers"] = [[float(m.real), float(m.imag)] for m in cyc.floquet_multipliers]
    return out, cyc.initial_state, ""


def _coning(params):
    try:
        return coning_solution(params).to_dict(), ""
    except NoConingError as exc:
        return None, str(exc)


def _trajectories(params, settings, cycle_start):
    """The planar cycle nudged out of its plane, and the regime map's first start."""
    first = np.zeros(10)
    if cycle_start is not None:
        first[3:] = cycle_start
        label = "planar cycle, nudged out of plane"
    else:
        first[5], first[6] = params.V_ss_fps, 0.05
        label = "planar swing from 0.05 rad, nudged out of plane"
    first[9] += settings.out_of_plane_rate_rad_s
    spread = initial_state_spread(params, 1, settings.seed)[0]
    S0 = np.stack([first, spread])
    Y, sample = simulate_spatial(S0, pack_params(params), settings.trajectory_duration_s,
                                 settings.dt_s, sample_dt_s=0.2)  # fmt: skip
    t = np.arange(Y.shape[1]) * sample
    start = (
        f"a start of the map's spread (θ = {spread[6]:.3f} rad, θ̇ = {spread[8]:+.3f}, "
        f"φ̇ = {spread[9]:+.3f} rad/s)"
    )
    return [
        {"label": lab, "time_s": t, "theta_rad": y[:, 6].copy(), "phi_rad": y[:, 7].copy()}
        for lab, y in zip((label, start), Y, strict=True)
    ]


def _trigger(params, settings):
    st = trigger_study(params, n_runs=settings.trigger_runs, seed=settings.seed,
                       duration_s=settings.trigger_duration_s,
                       window_s=0.5 * settings.trigger_duration_s)  # fmt: skip
    return {
        "gradient_per_s": st.gradient_per_s,
        "has_gust": st.has_gust,
        "onset_time_s": st.onset_times_s,
        "wall_time_s": st.wall_time_s,
        "lam_per_s": st.lam_per_s,
        "threshold_rad": st.threshold_rad,
        "duration_s": st.duration_s,
        "n_runs": len(st.results),
        "regimes": [r.regime for r in st.results],
    }


def spatial_study(
    params: Parameters, settings: SpatialSettings = FULL, planar=None, log=None
) -> SpatialStudy:
    """Compute the section's 3-D results for ``params`` (module docstring).

    Parameters
    ----------
    params : Parameters
    settings : SpatialSettings
    planar : LimitCycle, optional
        The planar full-model cycle of ``params`` if already at hand (saves its search).
    log : callable, optional
        ``log(message)`` after each part.
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    log = log or (lambda message: None)
    timings = {}

    def timed(name, compute):
        t0 = time.perf_counter()
        out = compute()
        timings[name] = time.perf_counter() - t0
        log(f"spatial {name}: {timings[name]:.1f} s")
        return out

    cycle, cycle_start, cycle_note = timed("planar cycle in 3-D", lambda: _cycle(params, planar))
    coning, coning_note = timed("coning", lambda: _coning(params))
    trajectories = timed("trajectories", lambda: _trajectories(params, settings, cycle_start))
    grid = {
        "CN_alpha": [f * params.CN_alpha for f in settings.cn_alpha_factors],
        "alpha_o": [f * params.alpha_o for f in settings.alpha_o_factors],
        "CN_alphadot": [f * params.CN_alphadot for f in settings.cn_alphadot_factors],
    }
    rmap = timed("regime map", lambda: regime_map(
        params, grid, n_initial=settings.n_initial, duration_s=settings.map_duration_s,
        dt_s=settings.dt_s, window_s=settings.map_window_s, seed=settings.seed))  # fmt: skip
    trigger = timed("trigger study", lambda: _trigger(params, settings))
    return SpatialStudy(settings, cycle, cycle_note, coning, coning_note, trajectories, rmap,
                        trigger, timings)  # fmt: skip
