"""Which motion the 3-D dumbbell settles into: a criterion, a regime map, the coning branch.

The motion is read off the link's horizontal projection, the complex number

    h(t) = b1 . n1 + i b1 . n2,   |h| = sin(tilt of the link from the vertical),

(arg h is the link's azimuth, positive from n1 towards n2, i.e. about +n3, the sense of
:class:`pendctl.analysis.spatial.Coning`'s rotation rate). Over the last ``window_s`` of a
flight, after its mean h_0 is removed, h - h_0 is written as the sum of two circular modes
(the epicyclic description of coning motion of projectiles)::

    h - h_0 ~ A exp(i w_A t) + B exp(-i w_B t),   w_A, w_B > 0.

A planar swing of amplitude a at frequency w whose plane turns at Omega_p is
(a/2) exp(i (w + Omega_p) t) + (a/2) exp(-i (w - Omega_p) t): |A| = |B| and
Omega_p = (w_A - w_B) / 2. A cone has one mode only. :func:`classify_motion` names

* ``tumble``: a non-finite state or a tilt above ``tilt_limit_rad`` anywhere in the flight
  (it left the model's domain);
* ``steady``: rms |h - h_0| below ``steady_tol``: a steady descent, vertical or at a
  tilted trim (a glide, |h_0| > 0);
* ``coning``: the weaker mode below ``cone_ratio`` of the stronger (|B| / |A|): a nearly
  constant tilt turning about the vertical;
* ``planar``: the two modes within ``planar_ratio`` of each other and the plane's rate
  |Omega_p| below ``precession_tol_rad_s``;
* ``precessing``: any other swing (an elliptic or turning swing plane, quasi-periodic).

The mode frequencies are the peaks of the Hann-windowed, zero-padded FFT of h - h_0
(h_0 the window-weighted mean) above 4 pi / window_s in magnitude (outside the main lobe
of the mean), refined by a parabola through the log-magnitudes (the exact peak of a
Gaussian, close for Hann's main lobe). docs/spatial.md states the defaults and the checks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..core.validation import require_finite, require_positive
from ..model.integrator import integrate_batch
from ..model.spatial import run_spatial, spatial_aux, spatial_deriv
from ..models import pack_params
from ..params import Parameters, parameter_set_argument
from ..simulation import SimulationError
from .limit_cycle import NoLimitCycleError
from .spatial import NoConingError, coning_solution, embedded_planar_cycle

__all__ = [
    "REGIMES",
    "SwingModes",
    "swing_modes",
    "link_projection",
    "classify_motion",
    "classify_batch",
    "initial_state_spread",
    "simulate_spatial",
    "RegimeMap",
    "regime_map",
    "ConingBranchPoint",
    "coning_branch",
    "stability_crossings",
]

#: The regimes of :func:`classify_motion`, in the order of the map's counts.
REGIMES = ("steady", "planar", "precessing", "coning", "tumble")


def link_projection(theta_rad, phi_rad) -> np.ndarray:
    """h = b1 . n1 + i b1 . n2 of the link angles (docs/spatial.md), complex array."""
    th = np.asarray(theta_rad, dtype=float)
    ph = np.asarray(phi_rad, dtype=float)
    return np.sin(th) - 1j * np.cos(th) * np.sin(ph)


@dataclass
class SwingModes:
    """The two circular modes of a swing over a window (module docstring).

    Attributes
    ----------
    mean_projection : complex
        h_0; |h_0| is the sine of the mean tilt of a steady glide.
    rms_swing : float
        rms |h - h_0|.
    amplitude_a, amplitude_b : float
        |A| (the mode turning about +n3) and |B| (about -n3).
    frequency_a_rad_s, frequency_b_rad_s : float
        w_A and w_B (positive).
    mode_ratio : float
        min(|A|, |B|) / max(|A|, |B|): 1 for a planar swing, 0 for a cone.
    precession_rate_rad_s : float
        Omega_p = (w_A - w_B) / 2, the rate of the swing plane about +n3.
    tilt_mean_rad, tilt_std_rad : float
        Of the link's tilt from the vertical over the window.
    swing_trend : float
        rms |h - h_0| over the window's second half divided by that over its first half:
        1 for a settled motion, below 1 for a decaying one (not yet settled).
    """

    mean_projection: complex
    rms_swing: float
    amplitude_a: float
    amplitude_b: float
    frequency_a_rad_s: float
    frequency_b_rad_s: float
    mode_ratio: float
    precession_rate_rad_s: float
    tilt_mean_rad: float
    tilt_std_rad: float
    swing_trend: float = 1.0


def _peak(spec, freqs, band):
    """Frequency and amplitude of the largest |spec| in ``band``, parabola-refined."""
    idx = np.flatnonzero(band)
    k = idx[int(np.argmax(np.abs(spec[idx])))]
    if 0 < k < spec.size - 1:
        y0, y1, y2 = np.log(np.abs(spec[k - 1 : k + 2]) + 1e-300)
        den = y0 - 2.0 * y1 + y2
        d = 0.5 * (y0 - y2) / den if den < 0.0 else 0.0
        d = min(max(d, -0.5), 0.5)
        df = freqs[1] - freqs[0]
        return freqs[k] + d * df, float(np.exp(y1 - 0.25 * (y0 - y2) * d))
    return freqs[k], float(np.abs(spec[k]))


def swing_modes(time_s, h, zero_pad: int = 8) -> SwingModes:
    """The two circular modes of the link projection ``h`` sampled at uniform ``time_s``.

    Parameters
    ----------
    time_s : array_like (n,)
        Uniform sample times, s.
    h : array_like (n,), complex
        :func:`link_projection` over the window.
    zero_pad : int
        FFT length as a multiple of n (frequency grid of the peak search).

    Returns
    -------
    SwingModes

    Examples
    --------
    A planar swing whose plane turns at 0.02 rad/s:

    >>> t = np.arange(0.0, 200.0, 0.25)
    >>> h = 0.3 * np.cos(0.45 * t) * np.exp(0.02j * t)
    >>> m = swing_modes(t, h)
    >>> round(m.mode_ratio, 3), round(m.precession_rate_rad_s, 4)
    (1.0, 0.02)
    """
    t = np.asarray(time_s, dtype=float)
    h = np.asarray(h, dtype=complex)
    if t.ndim != 1 or t.shape != h.shape or t.size < 16:
        raise ValueError("time_s, h: expected two 1-D arrays of one length >= 16")
    dt = (t[-1] - t[0]) / (t.size - 1)
    win = np.hanning(t.size)
    # The window-weighted mean: the windowed spectrum of h - h_0 is zero at w = 0.
    h0 = complex(np.sum(h * win) / np.sum(win))
    x = h - h0
    nfft = int(zero_pad) * t.size
    # numpy's FFT puts exp(+i w t) at +w.
    spec = np.fft.fft(x * win, nfft) / np.sum(win)
    freqs = 2.0 * math.pi * np.fft.fftfreq(nfft, dt)
    # The two modes: one peak at positive, one at negative frequency, outside the main
    # lobe of w = 0 (|w| < 4 pi / window, where the mean's leakage is).
    w_min = 4.0 * math.pi / (t[-1] - t[0])
    w_a, a = _peak(spec, freqs, freqs > w_min)
    w_b, b = _peak(spec, freqs, freqs < -w_min)
    w_b = -w_b
    tilt = np.arcsin(np.clip(np.abs(h), 0.0, 1.0))
    strong = max(a, b)
    half = t.size // 2
    rms1 = np.sqrt(np.mean(np.abs(x[:half]) ** 2))
    trend = float(np.sqrt(np.mean(np.abs(x[half:]) ** 2)) / rms1) if rms1 > 0.0 else 1.0
    return SwingModes(
        mean_projection=h0,
        rms_swing=float(np.sqrt(np.mean(np.abs(x) ** 2))),
        amplitude_a=a,
        amplitude_b=b,
        frequency_a_rad_s=float(w_a),
        frequency_b_rad_s=float(w_b),
        mode_ratio=float(min(a, b) / strong) if strong > 0.0 else 0.0,
        precession_rate_rad_s=float(0.5 * (w_a - w_b)),
        tilt_mean_rad=float(np.mean(tilt)),
        tilt_std_rad=float(np.std(tilt)),
        swing_trend=trend,
    )


def classify_motion(
    time_s,
    theta_rad,
    phi_rad,
    window_s: float = 200.0,
    *,
    steady_tol: float = 0.01,
    cone_ratio: float = 0.1,
    planar_ratio: float = 0.9,
    precession_tol_rad_s: float = 0.005,
    tilt_limit_rad: float = 1.2,
) -> tuple[str, SwingModes | None]:
    """The regime of a flight (module docstring) from its link angles.

    Parameters
    ----------
    time_s, theta_rad, phi_rad : array_like (n,)
        Uniformly sampled flight; the criterion reads the last ``window_s`` seconds.
    window_s : float
        Length of the window, s (several swing periods: 200 s is about 15 of cdt311's).
    steady_tol : float
        rms |h - h_0| below which the flight is a steady descent (0.01: about 0.6 deg).
    cone_ratio, planar_ratio : float
        Mode-ratio bounds of coning (<=) and of a planar swing (>=).
    precession_tol_rad_s : float
        Largest swing-plane rate of a planar swing, rad/s (0.005: 1 deg per 3.5 s).
    tilt_limit_rad : float
        Largest tilt of the model's domain (the angles are singular at pi/2).

    Returns
    -------
    regime : str
        One of :data:`REGIMES`.
    modes : SwingModes or None
        None for ``tumble``.

    Examples
    --------
    >>> t = np.arange(0.0, 300.0, 0.5)
    >>> classify_motion(t, 0.3 * np.cos(0.5 * t), 0.0 * t)[0]
    'planar'
    """
    window_s = require_positive("window_s", require_finite("window_s", window_s))
    t = np.asarray(time_s, dtype=float)
    th = np.asarray(theta_rad, dtype=float)
    ph = np.asarray(phi_rad, dtype=float)
    if not (t.shape == th.shape == ph.shape and t.ndim == 1):
        raise ValueError("time_s, theta_rad, phi_rad: expected 1-D arrays of one length")
    if not (np.all(np.isfinite(th)) and np.all(np.isfinite(ph))):
        return "tumble", None
    h = link_projection(th, ph)
    if np.max(np.abs(h)) > math.sin(tilt_limit_rad):
        return "tumble", None
    use = t >= t[-1] - window_s
    modes = swing_modes(t[use], h[use])
    if modes.rms_swing < steady_tol:
        return "steady", modes
    if modes.mode_ratio <= cone_ratio:
        return "coning", modes
    if modes.mode_ratio >= planar_ratio and abs(modes.precession_rate_rad_s) <= (
        precession_tol_rad_s
    ):
        return "planar", modes
    return "precessing", modes


def classify_batch(Y, dt_s: float, window_s: float = 200.0, **criteria):
    """Regime and modes of each flight of a batch ``Y`` (B, n, 10) sampled every ``dt_s``."""
    t = np.arange(Y.shape[1]) * dt_s
    return [classify_motion(t, y[:, 6], y[:, 7], window_s, **criteria) for y in Y]


@parameter_set_argument()
def initial_state_spread(params: Parameters, n: int, seed: int = 0, max_tilt_rad=0.6):
    """``n`` initial 3-D states about the steady descent, from planar swings to cones.

    Tilt theta uniform in (0.01, ``max_tilt_rad``) rad, phi = 0 (the model is symmetric
    about the vertical in still air), theta_dot and phi_dot uniform in +/- 0.3 rad/s, the
    CM descending at V_ss. Rows in :data:`pendctl.model.spatial.SPATIAL_STATES` order.
    """
    rng = np.random.default_rng(seed)
    S0 = np.zeros((int(n), 10))
    S0[:, 5] = params.V_ss_fps
    S0[:, 6] = rng.uniform(0.01, max_tilt_rad, n)
    S0[:, 8] = rng.uniform(-0.3, 0.3, n)
    S0[:, 9] = rng.uniform(-0.3, 0.3, n)
    return S0


def simulate_spatial(S0, P, duration_s, dt_s=0.1, sample_dt_s=0.5, aux=None, U=None,
                     chunk: int = 1000):  # fmt: skip
    """Compiled 3-D flights of a batch, in chunks of ``chunk`` (bounded memory).

    Returns the states sampled every ``sample_dt_s`` (a multiple of ``dt_s``), shape
    (B, n, 10), from :func:`pendctl.model.spatial.run_spatial` (threads over the batch).
    """
    duration_s = require_positive("duration_s", require_finite("duration_s", duration_s))
    dt_s = require_positive("dt_s", require_finite("dt_s", dt_s))
    sample_dt_s = require_positive("sample_dt_s", require_finite("sample_dt_s", sample_dt_s))
    S0 = np.ascontiguousarray(S0, dtype=float)
    if S0.ndim != 2 or S0.shape[1] != 10 or not np.all(np.isfinite(S0)):
        raise ValueError("S0: expected finite rows of the 10 states of SPATIAL_STATES")
    P = np.ascontiguousarray(np.broadcast_to(P, (S0.shape[0], np.shape(P)[-1])), dtype=float)
    aux = spatial_aux() if aux is None else aux
    every = max(1, int(round(sample_dt_s / dt_s)))
    nsteps = int(round(duration_s / dt_s))
    out = []
    for i in range(0, S0.shape[0], chunk):
        Ui = np.empty((min(chunk, S0.shape[0] - i), 0, 0)) if U is None else U[i : i + chunk]
        out.append(integrate_batch(spatial_deriv, S0[i : i + chunk], P[i : i + chunk], Ui,
                                   aux, dt_s, nsteps, every, runner=run_spatial))  # fmt: skip
    return np.concatenate(out), dt_s * every


@dataclass
class RegimeMap:
    """Regime counts over a grid of aerodynamic coefficients.

    Attributes
    ----------
    names : tuple of str
        The varied :class:`pendctl.params.Parameters` fields (grid axes).
    values : tuple of ndarray
        Their values.
    counts : ndarray (*grid, len(REGIMES))
        Flights of each regime at each grid point.
    cone_angle_rad : ndarray (*grid)
        Mean tilt of the coning flights (0 where none coned).
    unsettled : ndarray (*grid)
        Flights whose swing still changed by more than 5 % over the window
        (:attr:`SwingModes.swing_trend`).
    n_simulations : int
    wall_time_s : float
        Of the simulations and the classification.
    duration_s, dt_s : float
    """

    names: tuple
    values: tuple
    counts: np.ndarray
    cone_angle_rad: np.ndarray
    unsettled: np.ndarray
    n_simulations: int
    wall_time_s: float
    duration_s: float
    dt_s: float
    regimes: tuple = REGIMES

    def dominant(self) -> np.ndarray:
        """The most frequent regime at each grid point (str array)."""
        return np.array(self.regimes, dtype=object)[np.argmax(self.counts, axis=-1)]

    def to_dict(self) -> dict:
        return {
            "names": list(self.names),
            "values": [v.tolist() for v in self.values],
            "regimes": list(self.regimes),
            "counts": self.counts.tolist(),
            "cone_angle_rad": self.cone_angle_rad.tolist(),
            "unsettled": self.unsettled.tolist(),
            "n_simulations": self.n_simulations,
            "wall_time_s": self.wall_time_s,
            "duration_s": self.duration_s,
            "dt_s": self.dt_s,
        }


@parameter_set_argument()
def regime_map(
    params: Parameters,
    grid: dict,
    n_initial: int = 20,
    duration_s: float = 600.0,
    dt_s: float = 0.1,
    window_s: float = 200.0,
    seed: int = 0,
    eq11_sign: bool = False,
    refine_tumbles: bool = True,
    **criteria,
) -> RegimeMap:
    """Which motion the cluster settles into over a grid of parameters, in still air.

    Parameters
    ----------
    params : Parameters
        The base set (e.g. ``preset("cdt311")`` or ``preset("three_chute")``).
    grid : dict
        ``{field: values}`` of :class:`pendctl.params.Parameters` fields, e.g.
        ``{"CN_alpha": [...], "alpha_o": [...], "CN_alphadot": [...]}``; the map is over
        their Cartesian product.
    n_initial : int
        Flights per grid point, from :func:`initial_state_spread` (the same spread at
        every point).
    duration_s, dt_s, window_s : float
        Flight length, integration step and the classification window, s.
    refine_tumbles : bool
        Fly the flights classified ``tumble`` again at ``dt_s / 5`` and keep that verdict
        (a fixed step can diverge where the motion does not).
    criteria
        Thresholds of :func:`classify_motion`.

    Returns
    -------
    RegimeMap
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    if int(n_initial) < 1:
        raise ValueError(f"n_initial: must be >= 1, got {n_initial!r}")
    names = tuple(grid)
    values = tuple(np.atleast_1d(np.asarray(grid[k], dtype=float)) for k in names)
    shape = tuple(v.size for v in values)
    points = list(np.ndindex(*shape))
    rows, starts = [], []
    for idx in points:
        p = params.replace(**{k: float(v[i]) for k, v, i in zip(names, values, idx, strict=True)})
        rows.append(np.tile(pack_params(p, eq11_sign=eq11_sign), (n_initial, 1)))
        starts.append(initial_state_spread(p, n_initial, seed))
    t0 = time.perf_counter()
    Y, sample_dt = simulate_spatial(np.concatenate(starts), np.concatenate(rows), duration_s,
                                    dt_s)  # fmt: skip
    labels = classify_batch(Y, sample_dt, window_s, **criteria)
    # A tumble may be the fixed step's own divergence (the cubic C_N stiffens as
    # CN_alpha / alpha_o^2): such flights are flown again at a fifth of the step.
    redo = [j for j, (r, _) in enumerate(labels) if r == "tumble"]
    if redo and refine_tumbles:
        S0, P0 = np.concatenate(starts)[redo], np.concatenate(rows)[redo]
        Y2, dt2 = simulate_spatial(S0, P0, duration_s, dt_s / 5, sample_dt)
        for j, lab in zip(redo, classify_batch(Y2, dt2, window_s, **criteria), strict=True):
            labels[j] = lab
    wall = time.perf_counter() - t0
    counts = np.zeros((*shape, len(REGIMES)), dtype=int)
    cone = np.zeros(shape)
    unsettled = np.zeros(shape, dtype=int)
    for j, idx in enumerate(points):
        mine = labels[j * n_initial : (j + 1) * n_initial]
        unsettled[idx] = sum(m is not None and abs(m.swing_trend - 1.0) > 0.05 for _, m in mine)
        for regime, _ in mine:
            counts[idx][REGIMES.index(regime)] += 1
        tilts = [m.tilt_mean_rad for r, m in mine if r == "coning"]
        cone[idx] = float(np.mean(tilts)) if tilts else 0.0
    return RegimeMap(names, values, counts, cone, unsettled, len(labels), wall, duration_s,
                     dt_s)  # fmt: skip


# ---------------------------------------------------------------------- continuation
@dataclass
class ConingBranchPoint:
    """One point of the coning branch and of the planar cycle at the same parameter.

    ``coning_multiplier`` and ``transverse_multiplier`` are the largest non-trivial
    Floquet multiplier moduli (None where the solution was not found).
    """

    value: float
    cone_angle_rad: float | None
    period_s: float | None
    coning_multiplier: float | None
    coning_stable: bool | None
    cycle_amplitude_rad: float | None
    transverse_multiplier: float | None
    planar_transversely_stable: bool | None
    extra: dict = field(default_factory=dict)


@parameter_set_argument()
def coning_branch(params: Parameters, name: str, values, eq11_sign: bool = False,
                  with_planar: bool = True):  # fmt: skip
    """Natural continuation of steady coning (and the planar cycle) over one parameter.

    Each coning solve (:func:`pendctl.analysis.spatial.coning_solution`) starts from the
    previous point's solution; the first from a compiled flight. The planar cycle is shot
    afresh at each value (:func:`pendctl.analysis.spatial.embedded_planar_cycle`).

    Returns
    -------
    list of ConingBranchPoint
        In the order of ``values``.
    """
    points, guess = [], None
    for v in np.asarray(values, dtype=float):
        p = params.replace(**{name: float(v)})
        cone = period = mu_c = stable_c = None
        try:
            co = coning_solution(p, eq11_sign, guess=guess)
            guess = [co.cone_angle_rad, co.rotation_rate_rad_s, *co.cm_velocity_rotating_fps]
            cone, period, stable_c = co.cone_angle_rad, co.period_s, co.stable
            mu_c = float(np.max(np.abs(co.floquet_multipliers[1:])))
        except NoConingError:
            guess = None
        amp = mu_t = stable_t = None
        if with_planar:
            try:
                cyc = embedded_planar_cycle(p, eq11_sign)
                amp, stable_t = cyc.amplitude_rad, cyc.transversely_stable
                mu_t = float(abs(cyc.transverse_multiplier))
            except (NoLimitCycleError, SimulationError):  # none, or the swing tumbles
                pass
        points.append(ConingBranchPoint(float(v), cone, period, mu_c, stable_c, amp, mu_t,
                                        stable_t))  # fmt: skip
    return points


def stability_crossings(points) -> dict:
    """Where the coning and the planar cycle cross the unit circle along a branch.

    Linear interpolation of the largest multiplier modulus between consecutive points of
    :func:`coning_branch` (in the order given) that both have the solution.

    Returns
    -------
    dict
        ``{"coning": [values], "planar": [values]}``: the parameter values where
        ``coning_multiplier`` and ``transverse_multiplier`` pass through 1.

    Examples
    --------
    >>> pts = [ConingBranchPoint(v, 0.3, 12.0, mu, mu < 1, 0.4, 2.0 - v, v > 1)
    ...        for v, mu in ((0.5, 0.8), (1.0, 0.9), (1.5, 1.1))]
    >>> {k: [round(v, 9) for v in vals] for k, vals in stability_crossings(pts).items()}
    {'coning': [1.25], 'planar': [1.0]}
    """
    out: dict = {"coning": [], "planar": []}
    for key, attr in (("coning", "coning_multiplier"), ("planar", "transverse_multiplier")):
        for a, b in zip(points[:-1], points[1:], strict=True):
            ma, mb = getattr(a, attr), getattr(b, attr)
            # A point exactly on the circle counts once, as the start of its interval.
            if ma is None or mb is None or not ((ma - 1.0) * (mb - 1.0) < 0.0 or ma == 1.0):
                continue
            out[key].append(float(a.value + (1.0 - ma) / (mb - ma) * (b.value - a.value)))
    return out
