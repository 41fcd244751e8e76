"""Exact limit cycles by shooting, with Floquet multipliers from the variational equations.

A periodic orbit x(t + T) = x(t) of an autonomous field x' = f(x) is found by Newton's
method on the initial point and the period. A Poincare section fixes one coordinate,
``x[section_index] = section_value`` (theta = 0 for the pendulum, crossed upwards), which
removes the phase freedom, so the unknowns are the other n - 1 coordinates and T and the
n equations are phi_T(x0) - x0 = 0. The flow phi and its sensitivity, the state-transition
matrix Phi' = J(x) Phi with Phi(0) = I, are integrated together with DOP853 at rtol 1e-11;
the Jacobian J is taken by complex step (exact to rounding), which is why the vector fields
below are written with complex-analytic numpy operations only. At convergence Phi(T) is
the monodromy matrix, whose eigenvalues are the Floquet multipliers: one is 1 (the flow
direction of an autonomous system), and the cycle is orbitally stable when all the others
lie inside the unit circle.

Models:

* ``"rotational"``: states (theta, theta_dot), Eq. 2 with V held at the steady descent value
  and alpha from Eq. 13 (the model of :func:`pendctl.models.rotational_rhs`).
* ``"full"``: the planar 3-DOF model of :func:`pendctl.models.full_rhs`. Its position
  states x, z are not periodic (the cluster descends and may drift) and do not enter the
  right-hand side in still air at constant density, so the shooting works on the reduced
  state (u, w, theta, theta_dot); the multipliers are those of that 4-state system. The
  mean CM velocity over a period (the drift and the mean descent rate) is reported.

Examples
--------
>>> import pendctl
>>> from pendctl.analysis.limit_cycle import find_limit_cycle
>>> lc = find_limit_cycle(pendctl.preset("cdt311"), model="rotational")
>>> round(lc.amplitude_rad, 3), round(lc.period_s, 2), lc.stable
(0.3, 14.79, True)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..aero import unsteady_sign
from ..core.plotting import control_plot, panel_axes
from ..model.formulas import (
    axial_coefficient_cubic,
    external_force,
    normal_coefficient_cubic,
    point_air_velocity,
    swing_acceleration,
    unsteady_normal_coefficient,
)
from ..params import G_FTPS2, Parameters, parameter_set_argument

__all__ = [
    "MODELS",
    "STATE_NAMES",
    "NoLimitCycleError",
    "ShootingResult",
    "Orbit",
    "LimitCycle",
    "vector_field",
    "complex_step_jacobian",
    "integrate_variational",
    "shoot_periodic_orbit",
    "find_limit_cycle",
]

MODELS = ("rotational", "full")
#: States of the vector fields used here (the full model without x and z).
STATE_NAMES = {
    "rotational": ("theta_rad", "theta_dot_rad_s"),
    "full": ("u_fps", "w_fps", "theta_rad", "theta_dot_rad_s"),
}
_THETA_INDEX = {"rotational": 0, "full": 2}
_COMPLEX_STEP = 1e-30


class NoLimitCycleError(RuntimeError):
    """No sustained oscillation to start the shooting from (e.g. a stable equilibrium)."""


# --------------------------------------------------------------------------- vector fields
def _atan2_analytic(y, x):
    """atan2(y, x) in a complex-analytic form, valid off the negative x axis.

    atan2 = 2 atan(y / (sqrt(x^2 + y^2) + x)); unlike ``np.arctan2`` it accepts complex
    arguments, so the complex-step derivative of the angle of attack is exact.
    """
    return 2.0 * np.arctan(y / (np.sqrt(x * x + y * y) + x))


@parameter_set_argument()
def vector_field(params: Parameters, model: str = "rotational", eq11_sign: bool = False):
    """The model's right-hand side as a vectorised, complex-safe function ``f(x)``.

    Parameters
    ----------
    params : Parameters
    model : {"rotational", "full"}
        ``"full"`` gives the reduced state (u, w, theta, theta_dot) in still air at
        constant density; x and z do not enter.
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term instead of the pinned one.

    Returns
    -------
    callable
        ``f(x)`` with ``x`` of shape (n, ...) (real or complex) returning the same shape.
        It reproduces :func:`pendctl.models.rotational_rhs` / ``full_rhs``.
    """
    if model not in MODELS:
        raise ValueError(f"model: must be one of {MODELS}, got {model!r}")
    s = unsteady_sign(eq11_sign)
    p = params
    inertia = p.m_C_slug * p.L_ft
    gravity_moment = p.m_C_slug * G_FTPS2 - p.W_C_lbf

    def CA(alpha):
        return axial_coefficient_cubic(alpha, p.CA0, p.CA_alpha, p.alpha_o)

    def CN(alpha):
        return normal_coefficient_cubic(alpha, p.CN_alpha, p.alpha_o)

    if model == "rotational":
        V = p.V_ss_fps
        nqs = p.n_chutes * 0.5 * p.rho_slug_ft3 * V * V * p.S_ref_ft2
        tau = p.R_C_ft / V

        def rotational(x):
            theta, theta_dot = x[0], x[1]
            cn = unsteady_normal_coefficient(
                CN(theta + tau * theta_dot), p.CN_alphadot, theta_dot, s
            )
            f_normal = -nqs * cn
            return np.stack(
                [theta_dot, swing_acceleration(gravity_moment, np.sin(theta), f_normal, inertia)]
            )

        return rotational

    mass = p.mass_slug
    half_nrs = 0.5 * p.n_chutes * p.rho_slug_ft3 * p.S_ref_ft2
    rc = p.R_C_ft

    def full(x):
        u, w, theta, theta_dot = x[0], x[1], x[2], x[3]
        cth, sth = np.cos(theta), np.sin(theta)
        vx, vz = point_air_velocity(u, w, rc, theta_dot, cth, sth)
        nqs = half_nrs * (vx * vx + vz * vz)
        alpha = theta - _atan2_analytic(vx, vz)
        f_axial = nqs * CA(alpha)
        f_normal = -nqs * unsteady_normal_coefficient(CN(alpha), p.CN_alphadot, theta_dot, s)
        fx, fz = external_force(f_axial, f_normal, p.weight_lbf, cth, sth)
        return np.stack(
            [
                fx / mass,
                fz / mass,
                theta_dot,
                swing_acceleration(gravity_moment, sth, f_normal, inertia),
            ]
        )

    return full


def complex_step_jacobian(field: Callable, x, step: float = _COMPLEX_STEP) -> np.ndarray:
    """Jacobian of a complex-analytic vectorised field by complex step (exact to rounding).

    Examples
    --------
    >>> import numpy as np
    >>> J = complex_step_jacobian(lambda x: np.stack([x[0] * x[1], np.sin(x[0])]), [0.0, 2.0])
    >>> np.allclose(J, [[2.0, 0.0], [1.0, 0.0]])
    True
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    X = x[:, None] + 1j * step * np.eye(n)
    return np.asarray(field(X)).imag / step


def integrate_variational(
    field: Callable,
    x0,
    period_s: float,
    rtol: float = 1e-11,
    atol: float = 1e-12,
    dense_output: bool = False,
    escape_factor: float = 50.0,
):
    """Integrate x' = f(x) with the state-transition matrix Phi' = J(x) Phi over [0, T].

    The integration is abandoned (RuntimeError) when the state leaves the box
    |x - x0| <= escape_factor (1 + max |x0|): a diverging Newton trial then costs little.

    Returns
    -------
    x_end : ndarray (n,)
    monodromy : ndarray (n, n)
        Phi(T) with Phi(0) = I.
    solution : OdeResult
        The ``solve_ivp`` result (with ``sol`` when ``dense_output``).
    """
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    eye = np.eye(n)

    def rhs(_t, y):
        X = y[:n, None] + 1j * _COMPLEX_STEP * eye
        F = np.asarray(field(X))
        J = F.imag / _COMPLEX_STEP
        Phi = y[n:].reshape(n, n)
        return np.concatenate([F.real[:, 0], (J @ Phi).ravel()])

    bound = escape_factor * (1.0 + np.max(np.abs(x0)))

    def escaped(_t, y):
        return bound - np.max(np.abs(y[:n] - x0))

    escaped.terminal = True
    y0 = np.concatenate([x0, eye.ravel()])
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        sol = solve_ivp(
            rhs, (0.0, float(period_s)), y0, method="DOP853", rtol=rtol, atol=atol,
            dense_output=dense_output, events=escaped,
        )  # fmt: skip
    if not sol.success or sol.status == 1 or not np.all(np.isfinite(sol.y[:, -1])):
        raise RuntimeError(f"variational integration failed or escaped: {sol.message}")
    y_end = sol.y[:, -1]
    return y_end[:n], y_end[n:].reshape(n, n), sol


# --------------------------------------------------------------------------- generic shooting
@dataclass
class ShootingResult:
    """A periodic orbit of x' = f(x) found by :func:`shoot_periodic_orbit`.

    Attributes
    ----------
    initial_state : ndarray (n,)
        Point of the orbit on the section.
    period_s : float
    monodromy : ndarray (n, n)
        State-transition matrix over one period.
    floquet_multipliers : ndarray (n,), complex
        Eigenvalues of the monodromy matrix, the trivial one (closest to 1) first, then by
        decreasing modulus.
    converged : bool
    residual : float
        max |phi_T(x0) - x0| at the returned point.
    iterations : int
        Accepted Newton steps.
    solution : OdeResult
        Dense solution over one period (states and variational part).
    """

    initial_state: np.ndarray
    period_s: float
    monodromy: np.ndarray
    floquet_multipliers: np.ndarray
    converged: bool
    residual: float
    iterations: int
    solution: object = field(repr=False)

    @property
    def nontrivial_multipliers(self) -> np.ndarray:
        """The multipliers other than the trivial one."""
        return self.floquet_multipliers[1:]

    @property
    def stable(self) -> bool:
        """Orbitally stable: all non-trivial multipliers strictly inside the unit circle."""
        return bool(np.all(np.abs(self.nontrivial_multipliers) < 1.0))


def _sort_multipliers(mu: np.ndarray) -> np.ndarray:
    trivial = int(np.argmin(np.abs(mu - 1.0)))
    rest = np.delete(mu, trivial)
    rest = rest[np.argsort(-np.abs(rest), kind="stable")]
    return np.concatenate([[mu[trivial]], rest])


def shoot_periodic_orbit(
    field: Callable,
    x0,
    period_guess_s: float,
    section_index: int = 0,
    tol: float = 1e-10,
    max_iter: int = 25,
    rtol: float = 1e-11,
    atol: float = 1e-12,
) -> ShootingResult:
    """Newton shooting for a periodic orbit on the section ``x[section_index] = x0[section_index]``.

    Parameters
    ----------
    field : callable
        Vectorised, complex-analytic right-hand side ``f(x)`` (see :func:`vector_field`).
    x0 : array_like (n,)
        Starting point; its ``section_index`` coordinate defines the section and stays fixed.
    period_guess_s : float
        Starting period.
    section_index : int
        Coordinate held fixed (the phase condition).
    tol : float
        Convergence when max |phi_T(x0) - x0| <= tol * (1 + max |x0|).
    max_iter : int
        Newton iterations at most; the search also stops after four iterations in a row
        that fail to halve the residual (outside the quadratic basin).
    rtol, atol : float
        DOP853 tolerances of the flow and variational integration.

    Returns
    -------
    ShootingResult

    Examples
    --------
    The planar system r' = r (1 - r^2), phi' = 1 has the unit circle as a stable cycle of
    period 2 pi and non-trivial multiplier exp(-4 pi):

    >>> import numpy as np
    >>> def f(x):
    ...     r2 = x[0] ** 2 + x[1] ** 2
    ...     return np.stack([x[0] - x[1] - x[0] * r2, x[0] + x[1] - x[1] * r2])
    >>> orb = shoot_periodic_orbit(f, [0.0, 1.3], 6.0)
    >>> round(orb.period_s, 6), bool(np.isclose(orb.floquet_multipliers[1], np.exp(-4 * np.pi)))
    (6.283185, True)
    """
    x = np.array(x0, dtype=float)
    n = x.size
    if x.ndim != 1 or n < 2:
        raise ValueError("x0: must be a 1-D state of at least two coordinates")
    if not (0 <= section_index < n):
        raise ValueError(f"section_index: must be in [0, {n}), got {section_index!r}")
    if not (period_guess_s > 0 and math.isfinite(period_guess_s)):
        raise ValueError(f"period_guess_s: must be a positive number, got {period_guess_s!r}")
    free = [i for i in range(n) if i != section_index]
    period = float(period_guess_s)

    def residual_at(xs, T):
        x_end, M, sol = integrate_variational(field, xs, T, rtol, atol)
        return x_end - xs, x_end, M, sol

    def small(norm_, xs, factor=1.0):
        return norm_ <= factor * tol * (1.0 + np.max(np.abs(xs)))

    r, x_end, M, sol = residual_at(x, period)
    norm = np.max(np.abs(r))
    steps = slow_steps = 0
    while not small(norm, x) and steps < max_iter and slow_steps < 4:
        # d/d(x_free, T) of phi_T(x0) - x0: (M - I) restricted to the free columns, and f(x_T).
        jac = np.empty((n, n))
        jac[:, :-1] = (M - np.eye(n))[:, free]
        jac[:, -1] = np.asarray(field(x_end[:, None])).real[:, 0]
        step = np.linalg.lstsq(jac, -r, rcond=None)[0]
        # Damped Newton: halve the step until the residual decreases.
        accepted = None
        lam = 1.0
        for _ in range(8):
            x_try = x.copy()
            x_try[free] += lam * step[:-1]
            T_try = period + lam * step[-1]
            if T_try > 0:
                try:
                    trial = residual_at(x_try, T_try)
                except RuntimeError:  # the trial orbit escaped or the integrator failed
                    trial = None
                if trial is not None and np.max(np.abs(trial[0])) < norm:
                    accepted = trial
                    break
            lam *= 0.5
        if accepted is None:
            break  # no descent left: at the integration noise floor, or lost
        x, period = x_try, T_try
        r, x_end, M, sol = accepted
        new_norm = np.max(np.abs(r))
        # Four steps in a row that fail to halve the residual: outside the quadratic basin.
        slow_steps = slow_steps + 1 if new_norm > 0.5 * norm else 0
        norm = new_norm
        steps += 1
    # At the noise floor the last decrease may stall just above tol: allow a factor 10.
    converged = small(norm, x, 10.0)
    # One last pass for the dense solution at the accepted point.
    x_end, M, sol = integrate_variational(field, x, period, rtol, atol, dense_output=True)
    mu = _sort_multipliers(np.linalg.eigvals(M).astype(complex))
    return ShootingResult(
        initial_state=x,
        period_s=float(period),
        monodromy=M,
        floquet_multipliers=mu,
        converged=bool(converged),
        residual=float(np.max(np.abs(x_end - x))),
        iterations=steps,
        solution=sol,
    )


# --------------------------------------------------------------------------- pendulum cycles
@dataclass
class Orbit:
    """One period of a periodic orbit sampled uniformly (``states`` has shape (N, n))."""

    time_s: np.ndarray
    states: np.ndarray
    state_names: tuple

    def __getattr__(self, name):
        if name in ("time_s", "states", "state_names"):
            raise AttributeError(name)
        if name in self.state_names:
            return self.states[:, self.state_names.index(name)]
        raise AttributeError(f"Orbit has no attribute {name!r}")

    def __repr__(self):
        return f"Orbit(n={self.time_s.size}, states={self.state_names})"


@dataclass
class LimitCycle:
    """A pendulum limit cycle of the rotational or the full model.

    Attributes
    ----------
    model : str
        ``"rotational"`` or ``"full"`` (reduced state u, w, theta, theta_dot).
    params : Parameters
    eq11_sign : bool
    amplitude_rad : float
        Half of (max theta - min theta) over the orbit; the extrema are located on the
        dense solution by root-finding theta_dot = 0.
    period_s, omega_rad_s : float
        Period and angular frequency 2 pi / T.
    floquet_multipliers : ndarray, complex
        Trivial multiplier first, then by decreasing modulus.
    stable : bool
        All non-trivial multipliers inside the unit circle.
    orbit : Orbit
        One period sampled uniformly, starting on the section theta = 0 (upwards).
    initial_state : ndarray
        The section point.
    state_names : tuple
    mean_velocity_fps : tuple or None
        Full model: period means of (u, w) (lateral drift and mean descent rate).
    converged : bool
    residual : float
        max |phi_T(x0) - x0| of the shooting.
    iterations : int
    monodromy : ndarray
    """

    model: str
    params: Parameters = field(repr=False)
    eq11_sign: bool
    amplitude_rad: float
    period_s: float
    omega_rad_s: float
    floquet_multipliers: np.ndarray
    stable: bool
    orbit: Orbit = field(repr=False)
    initial_state: np.ndarray = field(repr=False)
    state_names: tuple = field(repr=False)
    mean_velocity_fps: tuple | None
    converged: bool
    residual: float
    iterations: int = field(repr=False)
    monodromy: np.ndarray = field(repr=False)

    def __repr__(self):
        mu = ", ".join(f"{m.real:.6g}{m.imag:+.3g}j" for m in self.floquet_multipliers)
        return (
            f"LimitCycle(model={self.model!r}, preset={self.params.name!r}, "
            f"amplitude_rad={self.amplitude_rad:.6g}, period_s={self.period_s:.6g}, "
            f"floquet_multipliers=[{mu}], stable={self.stable}, converged={self.converged}, "
            f"residual={self.residual:.2g})"
        )

    @property
    def frequency_hz(self) -> float:
        return 1.0 / self.period_s

    @property
    def theta_rad(self) -> np.ndarray:
        return self.orbit.states[:, _THETA_INDEX[self.model]]

    @property
    def theta_dot_rad_s(self) -> np.ndarray:
        return self.orbit.states[:, _THETA_INDEX[self.model] + 1]

    def fourier_amplitudes(self, n_harmonics: int = 5) -> np.ndarray:
        """Amplitudes of the harmonics 1..n of theta over the orbit, rad.

        The orbit is sampled uniformly over exactly one period, so the DFT gives the Fourier
        coefficients with no leakage (spectral accuracy).
        """
        theta = self.theta_rad[:-1]  # drop the duplicated end point
        coeff = np.fft.rfft(theta) / theta.size
        return 2.0 * np.abs(coeff[1 : n_harmonics + 1])

    def to_dict(self) -> dict:
        """JSON-ready summary (the ``limit_cycle.<model>`` block of ``pendctl analyze``)."""
        out = {
            "amplitude_rad": float(self.amplitude_rad),
            "period_s": float(self.period_s),
            "omega_rad_s": float(self.omega_rad_s),
            "floquet_multipliers": [
                [float(m.real), float(m.imag)] for m in self.floquet_multipliers
            ],
            "stable": bool(self.stable),
            "converged": bool(self.converged),
            "residual": float(self.residual),
            "model": self.model,
            "eq11_sign": bool(self.eq11_sign),
        }
        if self.mean_velocity_fps is not None:
            out["mean_u_fps"], out["mean_w_fps"] = map(float, self.mean_velocity_fps)
        return out

    def to_pandas(self):
        """One period of the orbit: time and every state."""
        import pandas as pd

        data = {"time_s": self.orbit.time_s}
        data.update({k: self.orbit.states[:, i] for i, k in enumerate(self.orbit.state_names)})
        return pd.DataFrame(data)

    def plot(self, ax=None):
        """Phase portrait theta vs theta_dot of the orbit; returns a control.ControlPlot."""
        (ax,) = panel_axes(ax, figsize=(5, 4.5)).flat
        label = (
            f"{self.model} cycle: A = {self.amplitude_rad:.4f} rad, T = {self.period_s:.3f} s"
            f" ({'stable' if self.stable else 'unstable'})"
        )
        ax.plot(self.theta_rad, self.theta_dot_rad_s, lw=1.8, label=label)
        ax.plot([0.0], [0.0], "k+", ms=8, label="origin")
        ax.set_xlabel("theta [rad]")
        ax.set_ylabel("theta_dot [rad/s]")
        ax.set_title(f"{self.params.name}: limit cycle ({self.model} model)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center", fontsize=8)
        return control_plot(ax)


def _seed_from_simulation(params, model, eq11_sign, theta0=0.3, duration=None):
    """Section point and period estimate from the end of a forward simulation."""
    from ..simulation import simulate

    duration = duration if duration is not None else (300.0 if model == "rotational" else 900.0)
    run = simulate(params, model=model, duration_s=duration, theta0_rad=theta0, dt_s=0.05,
                   eq11_sign=eq11_sign)  # fmt: skip
    t, theta = run.time_s, run.theta_rad
    up = np.flatnonzero((theta[:-1] < 0.0) & (theta[1:] >= 0.0))
    late = up[t[up] > 0.5 * duration]
    tail = np.abs(theta[t > 0.75 * duration])
    if late.size < 3 or tail.max() < 1e-4:
        raise NoLimitCycleError(
            f"no sustained oscillation of the {model} model for {params.name!r} "
            f"(eq11_sign={eq11_sign}): |theta| at the end of a {duration:g}-s run is "
            f"{tail.max():.2e} rad; pass guess= to shoot from a chosen point"
        )
    i = late[-1]
    frac = -theta[i] / (theta[i + 1] - theta[i])
    states = run.states if model == "rotational" else run.states[:, 2:]
    x0 = states[i] + frac * (states[i + 1] - states[i])
    x0[_THETA_INDEX[model]] = 0.0
    crossings = t[late] + (-theta[late] / (theta[late + 1] - theta[late])) * (t[1] - t[0])
    return x0, float(np.mean(np.diff(crossings[-4:])))


def _extrema_theta(sol, period, i_theta, n_samples=2001):
    """Max and min of theta on the dense solution: sign changes of theta_dot, then brentq."""
    t = np.linspace(0.0, period, n_samples)
    y = sol.sol(t)
    thd = y[i_theta + 1]
    values = [y[i_theta, 0], y[i_theta, -1]]
    for k in np.flatnonzero(np.sign(thd[:-1]) != np.sign(thd[1:])):
        tk = brentq(lambda s: sol.sol(s)[i_theta + 1], t[k], t[k + 1], xtol=1e-14, rtol=1e-15)
        values.append(sol.sol(tk)[i_theta])
    return max(values), min(values)


@parameter_set_argument()
def find_limit_cycle(
    params: Parameters,
    model: str = "rotational",
    eq11_sign: bool = False,
    guess=None,
    n_orbit_samples: int = 1001,
    tol: float = 1e-10,
    rtol: float = 1e-11,
) -> LimitCycle:
    """Find the pendulum limit cycle of the rotational or full model by shooting.

    Parameters
    ----------
    params : Parameters
    model : {"rotational", "full"}
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.
    guess : LimitCycle or (state, period_s), optional
        Starting point: a previous cycle (continuation) or a state of the model's shooting
        coordinates (theta, theta_dot) or (u, w, theta, theta_dot) — a 6-state full-model
        vector is also accepted, x and z are dropped — and a period. The section is
        theta = 0, so theta of the guess is set to 0. Default: the end of a forward
        simulation from theta = 0.3 rad (300 s rotational, 900 s full).
    n_orbit_samples : int
        Samples of the stored orbit over one period.
    tol, rtol : float
        Newton tolerance (see :func:`shoot_periodic_orbit`) and DOP853 rtol.

    Returns
    -------
    LimitCycle

    Raises
    ------
    NoLimitCycleError
        Without ``guess``, when the forward simulation shows no sustained oscillation; and
        when the shooting lands on an equilibrium instead of a cycle.
    """
    if model not in MODELS:
        raise ValueError(f"model: must be one of {MODELS}, got {model!r}")
    n_states = len(STATE_NAMES[model])
    i_theta = _THETA_INDEX[model]
    if guess is None:
        x0, period0 = _seed_from_simulation(params, model, eq11_sign)
    elif isinstance(guess, LimitCycle):
        if guess.model != model:
            raise ValueError(f"guess: a {guess.model} cycle cannot seed the {model} model")
        x0, period0 = guess.initial_state.copy(), guess.period_s
    else:
        try:
            state, period0 = guess
            x0 = np.array(state, dtype=float).ravel()
            period0 = float(period0)
        except (TypeError, ValueError):
            raise ValueError("guess: expected a LimitCycle or a (state, period_s) pair") from None
        if model == "full" and x0.size == 6:
            x0 = x0[2:]
        if x0.size != n_states or not np.all(np.isfinite(x0)):
            raise ValueError(
                f"guess: state must hold {n_states} finite values {STATE_NAMES[model]}"
            )
        x0[i_theta] = 0.0
    field_ = vector_field(params, model, eq11_sign)
    res = shoot_periodic_orbit(field_, x0, period0, section_index=i_theta, tol=tol, rtol=rtol)
    T = res.period_s
    t = np.linspace(0.0, T, n_orbit_samples)
    states = res.solution.sol(t)[:n_states].T
    theta_max, theta_min = _extrema_theta(res.solution, T, i_theta)
    if theta_max - theta_min < 2e-8:
        # A constant state is "periodic" with any period: Newton found the equilibrium.
        raise NoLimitCycleError(
            f"shooting for the {model} model of {params.name!r} converged to an equilibrium "
            f"(theta range {theta_max - theta_min:.1e} rad), not a cycle"
        )
    mean_velocity = None
    if model == "full":
        mean_velocity = tuple(float(np.trapezoid(states[:, k], t) / T) for k in (0, 1))
    return LimitCycle(
        model=model,
        params=params,
        eq11_sign=bool(eq11_sign),
        amplitude_rad=float(0.5 * (theta_max - theta_min)),
        period_s=float(T),
        omega_rad_s=2.0 * math.pi / T,
        floquet_multipliers=res.floquet_multipliers,
        stable=res.stable,
        orbit=Orbit(t, states, STATE_NAMES[model]),
        initial_state=res.initial_state,
        state_names=STATE_NAMES[model],
        mean_velocity_fps=mean_velocity,
        converged=res.converged,
        residual=res.residual,
        iterations=res.iterations,
        monodromy=res.monodromy,
    )
