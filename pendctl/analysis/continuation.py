"""Continuation of the pendulum limit cycle in one aerodynamic parameter, and its Hopf point.

The rotational model is theta_ddot + b theta_dot + k1 theta + n(theta, theta_dot) = 0 with
b = -c (s C_Nadot + C_N_alpha tau / 2) (:func:`pendctl.models.rotational_coefficients`).
Its origin loses stability where b(p) = 0: a Hopf bifurcation in which the pendulum limit
cycle is born. For p = C_Nadot or C_N_alpha, b is linear in p (tau and c depend on C_A
only), so the Hopf point is p_H = -C_N_alpha tau / (2 s) or -2 s C_Nadot / tau; for alpha_o
(which moves V_ss through C_A(0)) it is a root of b(alpha_o), if any.

Criticality: the odd symmetry (theta, theta_dot) -> -(theta, theta_dot) removes the
quadratic terms, and averaging the cubic terms over x = A cos(omega t) gives the amplitude
equation

    dA/dt = mu A + a A^3,  mu = -b / 2,  a = -(3/8) K3 tau (1 + tau^2 omega_0^2),

where only the alpha^3 term of C_N dissipates (sin theta - theta just detunes). K3 > 0
makes a < 0: the bifurcation is supercritical and the cycle grows as
A ~ sqrt(-mu / a) ~ sqrt(p - p_H). :func:`first_lyapunov_coefficient` computes the same
from any vector field with Kuznetsov's formula (multilinear forms by Cauchy-integral
differentiation), the independent check used for both models.

:func:`continue_limit_cycle` follows the cycle by natural-parameter continuation with a
secant predictor and the shooting of :mod:`pendctl.analysis.limit_cycle` as corrector. Towards
a Hopf point the parameter values are spaced evenly in sqrt(p - p_H), so that the amplitude
steps evenly; a least-squares fit of A^2 = c1 (p - p0) + c2 (p - p0)^2 to the points closest
to the Hopf point recovers it numerically. When the corrector fails (a fold of cycles, where
a multiplier reaches +1, as the full model's branch does near C_Nadot ~ 0.03 for cdt311),
the step is halved a few times and the branch ends there.

Examples
--------
>>> import pendctl
>>> from pendctl.analysis.continuation import hopf_point
>>> h = hopf_point(pendctl.preset("cdt311"), "CN_alphadot")
>>> round(h.value, 4), h.criticality
(-0.7355, 'supercritical')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..core.plotting import control_plot, panel_axes
from ..models import rotational_coefficients
from ..params import Parameters, parameter_set_argument
from .limit_cycle import complex_step_jacobian, find_limit_cycle, vector_field
from .linearization import equilibrium_state, linearize

__all__ = [
    "CONTINUATION_PARAMETERS",
    "HopfPoint",
    "ContinuationResult",
    "first_lyapunov_coefficient",
    "hopf_point",
    "continue_limit_cycle",
]

CONTINUATION_PARAMETERS = ("CN_alphadot", "CN_alpha", "alpha_o")
_THETA = {"rotational": 0, "full": 2}


def _check(parameter, model):
    if parameter not in CONTINUATION_PARAMETERS:
        raise ValueError(f"parameter: must be one of {CONTINUATION_PARAMETERS}, got {parameter!r}")
    if model not in ("rotational", "full"):
        raise ValueError(f"model: must be 'rotational' or 'full', got {model!r}")


# ------------------------------------------------------------------ Lyapunov coefficient
def _taylor_derivative(field, x0, v, order, radius=0.02, n_nodes=32):
    """D^order f(x0)[v, ..., v] of an analytic field by the Cauchy integral on a circle.

    g(t) = f(x0 + t v) is sampled at t = r exp(2 pi i k / N); its Taylor coefficient of
    order m is the m-th DFT coefficient / r^m, accurate to rounding for entire functions.
    """
    k = np.arange(n_nodes)
    t = radius * np.exp(2j * np.pi * k / n_nodes)
    X = np.asarray(x0, dtype=complex)[:, None] + np.asarray(v, dtype=complex)[:, None] * t
    G = np.asarray(field(X), dtype=complex)
    coeff = (G @ np.exp(-2j * np.pi * k * order / n_nodes)) / n_nodes / radius**order
    return math.factorial(order) * coeff


def first_lyapunov_coefficient(field, x_eq, jacobian=None, radius=0.02):
    """First Lyapunov coefficient l1 at an equilibrium with a pair of eigenvalues +/- i omega_0.

    Kuznetsov's invariant formula (Elements of Applied Bifurcation Theory, Eq. 3.20):

        l1 = Re[<p, C(q,q,q*)> - 2 <p, B(q, A^-1 B(q,q*))> + <p, B(q*, (2 i w0 - A)^-1 B(q,q))>]
             / (2 w0),

    with A q = i w0 q, A^T p = -i w0 p, <q, q> = 1, <p, q> = 1; B and C are the second and
    third derivatives of ``field`` (by Cauchy-integral differentiation and polarisation).
    The field must accept complex states (see :func:`~pendctl.analysis.limit_cycle.vector_field`).
    The pair is the one of smallest |Re lambda|.

    Returns
    -------
    l1 : float
        Negative: supercritical (a stable cycle on the unstable side of the equilibrium).
    omega0 : float
    q : ndarray
        The normalised critical eigenvector (x ~ 2 Re(z q), |z| the Hopf normal-form radius).
    """
    x_eq = np.asarray(x_eq, dtype=float)
    A = complex_step_jacobian(field, x_eq) if jacobian is None else np.asarray(jacobian, float)
    lam, vecs = np.linalg.eig(A)
    cand = np.flatnonzero(lam.imag > 1e-12)
    if cand.size == 0:
        raise ValueError("jacobian: no complex eigenvalue pair at the equilibrium")
    i = cand[np.argmin(np.abs(lam.real[cand]))]
    omega0 = float(lam[i].imag)
    q = vecs[:, i] / np.linalg.norm(vecs[:, i])
    lam_t, vecs_t = np.linalg.eig(A.T)
    p = vecs_t[:, np.argmin(np.abs(lam_t - np.conj(lam[i])))]
    p = p / np.conj(np.vdot(p, q))  # <p, q> = conj(p) . q = 1

    def Q(v):
        return _taylor_derivative(field, x_eq, v, 2, radius)

    def T(v):
        return _taylor_derivative(field, x_eq, v, 3, radius)

    def B(u, v):
        return 0.25 * (Q(u + v) - Q(u - v))

    qc = np.conj(q)
    C_qqqc = (T(2 * q + qc) - T(2 * q) - 2 * T(q + qc) + 2 * T(q) + T(qc)) / 6.0
    n = x_eq.size
    term_b1 = B(q, np.linalg.solve(A, B(q, qc)))
    term_b2 = B(qc, np.linalg.solve(2j * omega0 * np.eye(n) - A, Q(q)))
    value = np.vdot(p, C_qqqc) - 2.0 * np.vdot(p, term_b1) + np.vdot(p, term_b2)
    return float(value.real / (2.0 * omega0)), omega0, q


# ------------------------------------------------------------------ Hopf point
@dataclass
class HopfPoint:
    """A Hopf point of the origin in one parameter.

    Attributes
    ----------
    parameter : str
    value : float
        The Hopf point: the root of b(p) (rotational model) or the crossing of the complex
        pair of the complex-step Jacobian of the vector field (full model).
    value_numeric : float
        The same crossing found independently: brentq on the complex pair of
        :func:`pendctl.analysis.linearization.linearize` (central differences of the compiled
        right-hand side of :mod:`pendctl.models`).
    model : str
    omega_rad_s : float
        Imaginary part of the critical pair at the Hopf point.
    dmu_dp : float
        Transversality d Re(lambda)/dp.
    first_lyapunov_coefficient : float
        Kuznetsov's l1 (numeric); < 0 supercritical.
    amplitude_coefficient : float
        a of dA/dt = mu A + a A^3 for the theta amplitude A (a = omega0 l1 / (4 |q_theta|^2)).
    amplitude_coefficient_analytic : float or None
        Rotational model: -(3/8) K3 tau (1 + tau^2 omega0^2).
    amplitude_slope : float
        A^2 ~ amplitude_slope * (p - value) near the Hopf point (= -dmu_dp / a).
    criticality : str
        ``supercritical``, ``subcritical`` or ``degenerate``.
    cycle_side : str
        ``above`` or ``below``: the side of ``value`` on which the small cycle exists.
    other_unstable_eigenvalues : int
        Eigenvalues with Re > 0 besides the critical pair (full model: the static lateral
        divergence), i.e. the number of unstable directions of the cycle that is born.
    """

    parameter: str
    value: float
    value_numeric: float
    model: str
    omega_rad_s: float
    dmu_dp: float
    first_lyapunov_coefficient: float
    amplitude_coefficient: float
    amplitude_coefficient_analytic: float | None
    amplitude_slope: float
    criticality: str
    cycle_side: str
    other_unstable_eigenvalues: int
    eq11_sign: bool = False

    def to_dict(self) -> dict:
        return {k: (float(v) if isinstance(v, (float, np.floating)) else v)
                for k, v in self.__dict__.items()}  # fmt: skip


def _rotational_b(params, parameter, value, eq11_sign):
    return rotational_coefficients(params.replace(**{parameter: value}), eq11_sign).b


def _origin_jacobian(params, model, eq11_sign):
    f = vector_field(params, model, eq11_sign)
    x_eq = np.zeros(2) if model == "rotational" else equilibrium_state(params, "origin")[2:]
    return f, x_eq, complex_step_jacobian(f, x_eq)


def _critical_real_part(params, parameter, value, model, eq11_sign):
    """Real part of the complex eigenvalue pair of the origin (the one nearest the axis)."""
    _, _, A = _origin_jacobian(params.replace(**{parameter: value}), model, eq11_sign)
    lam = np.linalg.eigvals(A)
    pair = lam[lam.imag > 1e-9]
    if pair.size == 0:
        return float("nan")
    return float(pair.real[np.argmin(np.abs(pair.real))])


def _search_grid(params, parameter, search):
    if search is not None:
        lo, hi = map(float, search)
        if not lo < hi:
            raise ValueError(f"search: expected (low, high) with low < high, got {search!r}")
    elif parameter == "alpha_o":
        lo, hi = 1e-3, 1.5
    else:
        p0 = getattr(params, parameter)
        span = 10.0 * max(abs(p0), 1.0)
        lo, hi = p0 - span, p0 + span
    return np.linspace(lo, hi, 401)


def _nearest_root(fun, grid, p0):
    """Root of fun on grid (sign change, then brentq) nearest p0; None if none."""
    vals = []
    for g in grid:
        try:
            vals.append(fun(g))
        except ValueError:  # an invalid parameter value (e.g. C_A(0) <= 0)
            vals.append(np.nan)
    vals = np.asarray(vals)
    idx = np.flatnonzero(np.isfinite(vals[:-1]) & np.isfinite(vals[1:])
                         & (np.sign(vals[:-1]) != np.sign(vals[1:])))  # fmt: skip
    if idx.size == 0:
        return None
    k = idx[np.argmin(np.abs(grid[idx] - p0))]
    return brentq(fun, grid[k], grid[k + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)


@parameter_set_argument()
def hopf_point(
    params: Parameters,
    parameter: str = "CN_alphadot",
    model: str = "rotational",
    eq11_sign: bool = False,
    search=None,
) -> HopfPoint | None:
    """Locate the Hopf point of the origin in ``parameter`` and its criticality.

    Parameters
    ----------
    params : Parameters
    parameter : {"CN_alphadot", "CN_alpha", "alpha_o"}
    model : {"rotational", "full"}
        ``full``: the origin is the steady vertical descent.
    eq11_sign : bool
    search : (low, high), optional
        Parameter interval to search (default: +/- 10 max(|p|, 1) about the present value;
        (0.001, 1.5) rad for alpha_o). The root nearest the present value is returned.

    Returns
    -------
    HopfPoint or None
        None when the origin does not change stability in the interval.
    """
    _check(parameter, model)
    p0 = getattr(params, parameter)
    grid = _search_grid(params, parameter, search)

    def re_pair(v):
        return _critical_real_part(params, parameter, v, model, eq11_sign)

    def re_pair_linearize(v):
        # The independent path: central differences of pendctl.models' compiled RHS.
        eq = linearize(params.replace(**{parameter: v}), "origin", model, eq11_sign)
        pair = eq.eigenvalues[eq.eigenvalues.imag > 1e-9]
        if pair.size == 0:
            raise ValueError(
                f"no complex eigenvalue pair at the origin for {parameter} = {v:.6g} (the "
                "origin is a node or a saddle there: no oscillation to lose its stability)"
            )
        return float(pair.real[np.argmin(np.abs(pair.real))])

    if model == "rotational":
        value = _nearest_root(lambda v: _rotational_b(params, parameter, v, eq11_sign), grid, p0)
    else:
        value = _nearest_root(re_pair, grid, p0)
    if value is None:
        return None
    span = 1e-3 * max(abs(value), 1.0)
    value_numeric = brentq(re_pair_linearize, value - span, value + span, xtol=1e-14)
    p_h = params.replace(**{parameter: value})
    f, x_eq, A = _origin_jacobian(p_h, model, eq11_sign)
    l1, omega0, q = first_lyapunov_coefficient(f, x_eq, A)
    h = 1e-6 * max(abs(value), 1.0)
    dmu = (re_pair(value + h) - re_pair(value - h)) / (2.0 * h)
    a = omega0 * l1 / (4.0 * abs(q[_THETA[model]]) ** 2)
    a_analytic = None
    if model == "rotational":
        co = rotational_coefficients(p_h, eq11_sign)
        a_analytic = -0.375 * co.K3 * co.tau_s * (1.0 + co.tau_s**2 * omega0**2)
    lam = np.linalg.eigvals(A)
    others = int(np.sum((lam.real > 1e-9) & (np.abs(lam.imag) < 1e-9)))
    scale = abs(a_analytic) if a_analytic else 1.0
    if abs(a) < 1e-9 * scale:
        crit = "degenerate"
    else:
        crit = "supercritical" if a < 0 else "subcritical"
    slope = -dmu / a
    return HopfPoint(
        parameter=parameter,
        value=float(value),
        value_numeric=float(value_numeric),
        model=model,
        omega_rad_s=omega0,
        dmu_dp=float(dmu),
        first_lyapunov_coefficient=l1,
        amplitude_coefficient=float(a),
        amplitude_coefficient_analytic=None if a_analytic is None else float(a_analytic),
        amplitude_slope=float(slope),
        criticality=crit,
        cycle_side="above" if slope > 0 else "below",
        other_unstable_eigenvalues=others,
        eq11_sign=bool(eq11_sign),
    )


# ------------------------------------------------------------------ branch
@dataclass
class ContinuationResult:
    """A branch of limit cycles against one parameter.

    Attributes
    ----------
    parameter, model : str
    values : ndarray
        Parameter values of the converged cycles, in continuation order.
    amplitudes_rad, periods_s : ndarray
    stable : ndarray of bool
    multipliers : list of ndarray
        Floquet multipliers of each cycle (trivial first).
    cycles : list of LimitCycle
    hopf : HopfPoint or None
    hopf_fit : float or None
        Zero of the quadratic fit of A^2 against p over the points nearest the Hopf point.
    amplitude_slope_fit : float or None
        d(A^2)/dp of that fit at ``hopf_fit`` (compare ``hopf.amplitude_slope``).
    amplitude_exponent : float or None
        Slope of log A against log |p - p_H| over the same points (0.5 at a Hopf point).
    terminated : str
        Why the branch ended: ``"completed"`` or ``"corrector failed"`` (with the leading
        non-trivial multiplier of the last cycle telling a fold, |mu| -> 1).
    """

    parameter: str
    model: str
    values: np.ndarray
    amplitudes_rad: np.ndarray
    periods_s: np.ndarray
    stable: np.ndarray
    multipliers: list = field(repr=False)
    cycles: list = field(repr=False)
    hopf: HopfPoint | None
    hopf_fit: float | None
    amplitude_slope_fit: float | None
    amplitude_exponent: float | None
    terminated: str
    params: Parameters = field(repr=False, default=None)
    eq11_sign: bool = False

    def to_pandas(self):
        """The branch: parameter value, amplitude, period and stability of each cycle."""
        import pandas as pd

        return pd.DataFrame(
            {
                self.parameter: self.values,
                "amplitude_rad": self.amplitudes_rad,
                "period_s": self.periods_s,
                "stable": np.asarray(self.stable, bool),
            }
        )

    def to_dict(self) -> dict:
        return {
            "parameter": self.parameter,
            "model": self.model,
            "values": self.values.tolist(),
            "amplitudes_rad": self.amplitudes_rad.tolist(),
            "periods_s": self.periods_s.tolist(),
            "stable": [bool(s) for s in self.stable],
            "hopf": None if self.hopf is None else self.hopf.to_dict(),
            "hopf_fit": self.hopf_fit,
            "amplitude_slope_fit": self.amplitude_slope_fit,
            "amplitude_exponent": self.amplitude_exponent,
            "terminated": self.terminated,
        }

    def __repr__(self):
        hopf = "None" if self.hopf is None else f"{self.hopf.value:.6g} ({self.hopf.criticality})"
        return (
            f"ContinuationResult(parameter={self.parameter!r}, model={self.model!r}, "
            f"n={self.values.size}, range=[{self.values.min():.4g}, {self.values.max():.4g}], "
            f"amplitude_rad=[{self.amplitudes_rad.min():.4g}, {self.amplitudes_rad.max():.4g}], "
            f"hopf={hopf}, hopf_fit={self.hopf_fit}, terminated={self.terminated!r})"
        )

    def plot(self, ax=None):
        """Bifurcation diagram: cycle amplitude against the parameter, origin stability."""
        (ax,) = panel_axes(ax, figsize=(7, 4.5)).flat
        v, A, st = self.values, self.amplitudes_rad, np.asarray(self.stable, bool)
        order = np.argsort(v)
        ax.plot(v[order], A[order], "-", color="C0", lw=1.2)
        ax.plot(v[st], A[st], "o", color="C0", label="stable cycle")
        if np.any(~st):
            ax.plot(v[~st], A[~st], "o", mfc="none", color="C0", label="unstable cycle")
        lo, hi = ax.get_xlim()
        if self.hopf is not None:
            h = self.hopf
            # The side where the critical pair is stable: Re(lambda) < 0.
            left_stable = h.dmu_dp > 0
            stable_side = (lo, h.value) if left_stable else (h.value, hi)
            unstable_side = (h.value, hi) if left_stable else (lo, h.value)
            if h.other_unstable_eigenvalues:
                # A real unstable eigenvalue besides the pair: unstable on both sides.
                ax.plot((lo, hi), [0, 0], "k--", lw=1.5, label="origin unstable")
            else:
                ax.plot(stable_side, [0, 0], "k-", lw=2.5, label="origin stable")
                ax.plot(unstable_side, [0, 0], "k--", lw=1.5, label="origin unstable")
            ax.plot([h.value], [0], "r*", ms=12, label=f"Hopf ({h.criticality}), {h.value:.5g}")
            far = v.max() if h.cycle_side == "above" else v.min()
            if (far - h.value) * (1.0 if h.cycle_side == "above" else -1.0) <= 0:
                far = hi if h.cycle_side == "above" else lo
            grid = np.linspace(h.value, far, 200)
            stable_birth = h.criticality == "supercritical" and not h.other_unstable_eigenvalues
            born = "stable" if stable_birth else "unstable"
            with np.errstate(invalid="ignore"):
                ax.plot(grid, np.sqrt(h.amplitude_slope * (grid - h.value)), ":", color="C3",
                        label=f"Hopf normal form ({born} cycle)")  # fmt: skip
        ax.set_xlim(lo, hi)
        ax.set_xlabel(f"{self.parameter} [{_UNITS[self.parameter]}]")
        ax.set_ylabel("cycle amplitude of theta [rad]")
        ax.set_title(f"limit-cycle branch ({self.model} model)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        return control_plot(ax)


_UNITS = {"CN_alphadot": "1/(rad/s)", "CN_alpha": "1/rad", "alpha_o": "rad"}


def _branch_values(p0, p_hopf, stop, n_points, closest_fraction):
    if stop is not None:
        return np.linspace(p0, float(stop), n_points)
    # Even in sqrt(p - p_H): amplitude steps of about equal size down to the Hopf point.
    s = np.linspace(1.0, math.sqrt(closest_fraction), n_points)
    return p_hopf + (p0 - p_hopf) * s**2


@parameter_set_argument()
def continue_limit_cycle(
    params: Parameters,
    parameter: str = "CN_alphadot",
    model: str = "rotational",
    stop: float | None = None,
    n_points: int = 12,
    eq11_sign: bool = False,
    closest_fraction: float = 0.0025,
    n_fit: int = 4,
    max_halvings: int = 4,
) -> ContinuationResult:
    """Follow the limit cycle from the present parameter value.

    Parameters
    ----------
    params : Parameters
        Start point; its cycle is found from a forward simulation.
    parameter : {"CN_alphadot", "CN_alpha", "alpha_o"}
    model : {"rotational", "full"}
    stop : float, optional
        Last parameter value (points evenly spaced). Default: towards the Hopf point of the
        model's origin, stopping at ``closest_fraction`` of the initial distance, spaced
        evenly in sqrt(p - p_H). Required when there is no Hopf point.
    n_points : int
        Number of parameter values (including the start).
    eq11_sign : bool
    closest_fraction : float
        Distance of the last default point to the Hopf point, as a fraction of the first.
    n_fit : int
        Points nearest the Hopf point used for ``hopf_fit`` and ``amplitude_exponent``
        (fitted only when the branch comes within 2 ``closest_fraction`` of it).
    max_halvings : int
        Failed corrections tolerated between two planned values (each one halves the step
        towards the failed value) before the branch is ended; the last cycle then lies
        within (step / 2^max_halvings) of where the branch ends (e.g. a fold).

    Returns
    -------
    ContinuationResult
    """
    _check(parameter, model)
    if n_points < 2:
        raise ValueError(f"n_points: must be >= 2, got {n_points!r}")
    if not 0.0 < closest_fraction < 1.0:
        raise ValueError(f"closest_fraction: must be in (0, 1), got {closest_fraction!r}")
    p0 = getattr(params, parameter)
    hopf = hopf_point(params, parameter, model, eq11_sign)
    if stop is None and hopf is None:
        raise ValueError(f"stop: no Hopf point in {parameter} near {p0:g}; give a stop value")
    values = _branch_values(p0, None if hopf is None else hopf.value, stop, n_points,
                            closest_fraction)  # fmt: skip

    cycles, done = [], []
    pending = list(map(float, values))
    planned = list(pending)
    terminated = "completed"
    halvings = 0
    while pending:
        v = pending[0]
        guess = None
        if len(cycles) >= 2:
            # Secant predictor in the parameter for the section point and the period.
            c1, c2 = cycles[-2], cycles[-1]
            w = (v - done[-1]) / (done[-1] - done[-2])
            state = c2.initial_state + w * (c2.initial_state - c1.initial_state)
            guess = (state, c2.period_s + w * (c2.period_s - c1.period_s))
        elif cycles:
            guess = cycles[-1]
        try:
            lc = find_limit_cycle(params.replace(**{parameter: v}), model, eq11_sign, guess=guess)
            ok = lc.converged and lc.amplitude_rad > 1e-8
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            ok = False
        if ok:
            cycles.append(lc)
            done.append(v)
            pending.pop(0)
            if planned and v == planned[0]:
                planned.pop(0)
                halvings = 0  # a planned value reached: the step budget is renewed
            continue
        if not cycles or halvings >= max_halvings:
            terminated = "corrector failed"
            break
        # Halve the step towards the failed value and retry from there.
        pending.insert(0, 0.5 * (done[-1] + v))
        halvings += 1
    if not cycles:
        raise RuntimeError(f"continuation: no cycle at {parameter} = {p0:g}")

    vals = np.array(done)
    amps = np.array([c.amplitude_rad for c in cycles])
    hopf_fit = slope_fit = exponent = None
    reach = 2.0 * closest_fraction * abs(p0 - hopf.value) if hopf is not None else 0.0
    if hopf is not None and len(cycles) >= 3 and np.min(np.abs(vals - hopf.value)) <= reach:
        near = np.argsort(np.abs(vals - hopf.value))[: max(3, n_fit)]
        # A^2 = c0 + c1 p + c2 p^2 about the nearest points; its zero next to p_H.
        x = vals[near] - hopf.value
        coef = np.polyfit(x, amps[near] ** 2, 2)
        roots = np.roots(coef)
        roots = roots[np.isreal(roots)].real
        if roots.size:
            r = roots[np.argmin(np.abs(roots))]
            hopf_fit = float(hopf.value + r)
            slope_fit = float(np.polyval(np.polyder(coef), r))
        d = np.abs(x)
        if np.all(d > 0):
            exponent = float(np.polyfit(np.log(d), np.log(amps[near]), 1)[0])
    return ContinuationResult(
        parameter=parameter,
        model=model,
        values=vals,
        amplitudes_rad=amps,
        periods_s=np.array([c.period_s for c in cycles]),
        stable=np.array([c.stable for c in cycles]),
        multipliers=[c.floquet_multipliers for c in cycles],
        cycles=cycles,
        hopf=hopf,
        hopf_fit=hopf_fit,
        amplitude_slope_fit=slope_fit,
        amplitude_exponent=exponent,
        terminated=terminated,
        params=params,
        eq11_sign=bool(eq11_sign),
    )
