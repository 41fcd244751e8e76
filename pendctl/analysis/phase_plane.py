"""Phase portraits of theta and alpha (Figs. 10-12) and the configuration comparison.

Trajectories from initial conditions inside, near and outside the limit cycle are integrated
in one batch by :func:`pendctl.simulation.simulate_batch`; the exact cycle from
:func:`~pendctl.analysis.limit_cycle.find_limit_cycle` is overlaid, and the equilibria are
returned as data with their linear classification. The angle of attack is
alpha = theta + tau theta_dot in the rotational model (Eq. 13) and the canopy's air-relative
angle in the full model; alpha_dot is its derivative along the vector field, taken by
complex step, so it is exact and needs no numerical differentiation of sampled data.

In the alpha plane of the full model the glide trims alpha = +/- alpha_o appear as two more
equilibria (with theta = 0); the paper's remark that small disturbances may settle onto them
holds when they are stable (for cdt311, with the printed Eq. 11 sign; with the pinned sign
they are unstable, see :mod:`pendctl.analysis.linearize`). The rotational model has the
origin as its only equilibrium for the presets (k1 > 0 and the cubic restores beyond alpha_o).

:func:`configuration_comparison` puts numbers on the paper's two qualitative claims: a 25%
lower C_N_alpha slightly increases the cycle amplitude (Fig. 11), and the stable
configuration (alpha_o = 0.1 rad) reduces it by more than a factor of 2 (Fig. 12).

Examples
--------
>>> import pendctl
>>> from pendctl.analysis.phase_plane import phase_portrait
>>> pp = phase_portrait(pendctl.preset("cdt311"), duration_s=60.0)
>>> pp.theta_rad.shape[0], pp.equilibria[0]["kind"]
(4, 'unstable focus')
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..core.arguments import renamed_arguments
from ..core.plotting import control_plot, panel_axes
from ..models import rotational_coefficients, steady_descent_state
from ..params import Parameters, parameter_set_argument, preset
from ..simulation import simulate_batch
from .limit_cycle import (
    NoLimitCycleError,
    _atan2_analytic,
    complex_step_jacobian,
    find_limit_cycle,
    vector_field,
)
from .linearization import classify_eigenvalues, linearize

__all__ = [
    "PhasePortrait",
    "phase_portrait",
    "alpha_and_rate",
    "ConfigurationComparison",
    "configuration_comparison",
]

_DEFAULT_DURATION_S = {"rotational": 120.0, "full": 600.0}
_STEP = 1e-30


def _alpha_full(x, rc):
    """Canopy angle of attack of the reduced full state (u, w, theta, theta_dot), complex-safe."""
    u, w, theta, theta_dot = x[0], x[1], x[2], x[3]
    vx = u - rc * theta_dot * np.cos(theta)
    vz = w + rc * theta_dot * np.sin(theta)
    return theta - _atan2_analytic(vx, vz)


@parameter_set_argument()
def alpha_and_rate(params: Parameters, states, model: str = "rotational", eq11_sign: bool = False):
    """alpha and d(alpha)/dt along the flow for states of shape (..., n).

    ``states`` are (theta, theta_dot) for the rotational model and either the 6 full states
    or the reduced (u, w, theta, theta_dot) for the full model.

    Returns
    -------
    alpha_rad, alpha_dot_rad_s : ndarray
    """
    s = np.asarray(states, dtype=float)
    if model == "full" and s.shape[-1] == 6:
        s = s[..., 2:]
    x = np.moveaxis(s, -1, 0)
    f = np.asarray(vector_field(params, model, eq11_sign)(x))
    if model == "rotational":
        tau = rotational_coefficients(params, eq11_sign).tau_s
        return x[0] + tau * x[1], f[0] + tau * f[1]
    rc = params.R_C_ft
    alpha = _alpha_full(x, rc)
    # Directional derivative of alpha along f by complex step: exact to rounding.
    alpha_dot = _alpha_full(x + 1j * _STEP * f, rc).imag / _STEP
    return np.real(alpha), alpha_dot


@dataclass
class PhasePortrait:
    """Trajectories in the (theta, theta_dot) and (alpha, alpha_dot) planes.

    Attributes
    ----------
    model : str
    time_s : ndarray (T,)
    initial_conditions : ndarray (B, 2)
        (theta0, theta_dot0) of each trajectory.
    labels : list of str
        ``inside``, ``near`` or ``outside`` the cycle (or ``start`` without a cycle).
    theta_rad, theta_dot_rad_s, alpha_rad, alpha_dot_rad_s : ndarray (B, T)
    cycle : LimitCycle or None
    cycle_alpha_rad, cycle_alpha_dot_rad_s : ndarray or None
    equilibria : list of dict
        ``name, theta_rad, theta_dot_rad_s, alpha_rad, alpha_dot_rad_s, kind, stable,
        eigenvalues`` ([[re, im], ...]).
    final_amplitude_rad : ndarray (B,)
        Half peak-to-peak of theta over the last fifth of each trajectory.
    """

    model: str
    params: Parameters = field(repr=False)
    eq11_sign: bool
    time_s: np.ndarray = field(repr=False)
    initial_conditions: np.ndarray
    labels: list
    theta_rad: np.ndarray = field(repr=False)
    theta_dot_rad_s: np.ndarray = field(repr=False)
    alpha_rad: np.ndarray = field(repr=False)
    alpha_dot_rad_s: np.ndarray = field(repr=False)
    cycle: object = field(repr=False)
    cycle_alpha_rad: np.ndarray | None = field(repr=False)
    cycle_alpha_dot_rad_s: np.ndarray | None = field(repr=False)
    equilibria: list
    final_amplitude_rad: np.ndarray

    def to_pandas(self):
        """The trajectories, long format: ``trace`` (the label), time, theta, alpha and rates."""
        import pandas as pd

        n = self.time_s.size
        return pd.DataFrame({
            "trace": np.repeat(np.asarray(self.labels, dtype=object), n),
            "time_s": np.tile(self.time_s, len(self.labels)),
            "theta_rad": self.theta_rad.ravel(), "theta_dot_rad_s": self.theta_dot_rad_s.ravel(),
            "alpha_rad": self.alpha_rad.ravel(), "alpha_dot_rad_s": self.alpha_dot_rad_s.ravel(),
        })  # fmt: skip

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "initial_conditions": self.initial_conditions.tolist(),
            "labels": list(self.labels),
            "final_amplitude_rad": self.final_amplitude_rad.tolist(),
            "cycle": None if self.cycle is None else self.cycle.to_dict(),
            "equilibria": self.equilibria,
        }

    @renamed_arguments(axes="ax")
    def plot(self, ax=None):
        """Two panels: theta vs theta_dot and alpha vs alpha_dot.

        Parameters
        ----------
        ax : pair of matplotlib Axes, optional
            The two panels (a new figure if None).

        Returns
        -------
        control.ControlPlot
            ``axes`` of shape (1, 2).
        """
        axes = panel_axes(ax, (1, 2), figsize=(14, 4.8))
        ax_t, ax_a = axes.flat
        panels = (
            (ax_t, self.theta_rad, self.theta_dot_rad_s, "theta", "theta_rad", "theta_dot_rad_s"),
            (ax_a, self.alpha_rad, self.alpha_dot_rad_s, "alpha", "alpha_rad", "alpha_dot_rad_s"),
        )
        for ax, X, Y, sym, kx, ky in panels:
            for b in range(X.shape[0]):
                th0, thd0 = self.initial_conditions[b]
                ax.plot(
                    X[b],
                    Y[b],
                    lw=0.7,
                    color=f"C{b % 10}",
                    label=f"{self.labels[b]}: theta0={th0:.3g}, theta_dot0={thd0:.3g}",
                )
                ax.plot(X[b, 0], Y[b, 0], "o", ms=3, color=f"C{b % 10}")  # fmt: skip
            if self.cycle is not None:
                cx = self.cycle.theta_rad if sym == "theta" else self.cycle_alpha_rad
                cy = self.cycle.theta_dot_rad_s if sym == "theta" else self.cycle_alpha_dot_rad_s
                ax.plot(cx, cy, "k-", lw=2.2,
                        label=f"limit cycle, A = {self.cycle.amplitude_rad:.3f} rad")  # fmt: skip
            for eq in self.equilibria:
                fill = "k" if eq["stable"] else "none"
                ax.plot(eq[kx], eq[ky], "s", ms=7, mec="k", mfc=fill,
                        label=f"{eq['name']}: {eq['kind']}")  # fmt: skip
            ax.set_xlabel(f"{sym} [rad]")
            ax.set_ylabel(f"{sym}_dot [rad/s]")
            ax.grid(True, alpha=0.3)
        ax_t.set_title(f"{self.params.name}: theta phase plane ({self.model})")
        ax_a.set_title(f"{self.params.name}: alpha phase plane ({self.model})")
        handles, names = ax_a.get_legend_handles_labels()
        unique = dict(zip(names, handles, strict=True))
        ax_a.legend(unique.values(), unique.keys(), fontsize=7, loc="upper left",
                    bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)  # fmt: skip
        ax_a.figure.tight_layout()
        return control_plot(axes)


def _default_initial_conditions(cycle):
    if cycle is None:
        return np.array([[0.02, 0.0], [0.15, 0.0], [0.3, 0.0], [0.6, 0.0]]), ["start"] * 4
    A = cycle.amplitude_rad
    ics = np.array([[0.02, 0.0], [0.5 * A, 0.0], [1.05 * A, 0.0], [2.0 * A, 0.0]])
    return ics, ["inside", "inside", "near", "outside"]


def _label_for(theta0, theta_dot0, cycle):
    """inside / near / outside by the orbit's theta_dot at the same theta (upper half)."""
    if cycle is None:
        return "start"
    A = cycle.amplitude_rad
    if abs(theta0) >= A:
        return "near" if abs(theta0) <= 1.1 * A and abs(theta_dot0) < 1e-12 else "outside"
    upper = cycle.theta_dot_rad_s > 0
    order = np.argsort(cycle.theta_rad[upper])
    bound = np.interp(theta0, cycle.theta_rad[upper][order], cycle.theta_dot_rad_s[upper][order])
    r = abs(theta_dot0) / bound
    return "near" if 0.9 <= r <= 1.1 else ("inside" if r < 1 else "outside")


def _rotational_equilibria(params, eq11_sign, theta_max):
    field_ = vector_field(params, "rotational", eq11_sign)

    def accel(theta):
        return float(field_(np.array([[theta], [0.0]]))[1, 0])

    grid = np.linspace(-theta_max, theta_max, 2001)
    vals = np.array([accel(g) for g in grid])
    roots = [0.0]
    for k in np.flatnonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0):
        r = brentq(accel, grid[k], grid[k + 1], xtol=1e-14)
        if abs(r) > 1e-8:
            roots.append(r)
    out = []
    for r in sorted(roots):
        if r == 0.0:
            eq = linearize(params, "origin", "rotational", eq11_sign)
            lam = eq.eigenvalues
            name = "origin"
        else:
            lam = np.linalg.eigvals(complex_step_jacobian(field_, [r, 0.0]))
            name = f"theta={r:.4g}"
        out.append(_eq_dict(name, r, r, lam))
    return out


def _eq_dict(name, theta, alpha, lam):
    lam = np.asarray(lam, dtype=complex)
    return {
        "name": name,
        "theta_rad": float(theta),
        "theta_dot_rad_s": 0.0,
        "alpha_rad": float(alpha),
        "alpha_dot_rad_s": 0.0,
        "kind": classify_eigenvalues(lam),
        "stable": bool(np.all(lam.real < 0)),
        "eigenvalues": [[float(v.real), float(v.imag)] for v in lam],
    }


def _half_peak_to_peak(theta, fraction=0.2):
    tail = theta[:, int((1.0 - fraction) * theta.shape[1]) :]
    return 0.5 * (tail.max(axis=1) - tail.min(axis=1))


@renamed_arguments(duration="duration_s", dt="dt_s")
@parameter_set_argument()
def phase_portrait(
    params: Parameters,
    model: str = "rotational",
    initial_conditions=None,
    duration_s: float | None = None,
    dt_s: float = 0.05,
    eq11_sign: bool = False,
) -> PhasePortrait:
    """Phase portraits of theta and alpha with the limit cycle and the equilibria.

    Parameters
    ----------
    params : Parameters
    model : {"rotational", "full"}
    initial_conditions : array_like (B, 2), optional
        (theta0 [rad], theta_dot0 [rad/s]) pairs; the full model starts from steady descent
        at V_ss with these angles. Default: four starts on theta_dot = 0 at 0.02 rad, half the
        cycle amplitude (inside), 1.05 times it (near) and twice it (outside).
    duration_s : float, optional
        Seconds per trajectory (default 120 rotational, 600 full).
    dt_s : float
        Output sample interval, s.
    eq11_sign : bool

    Returns
    -------
    PhasePortrait
    """
    if model not in ("rotational", "full"):
        raise ValueError(f"model: must be 'rotational' or 'full', got {model!r}")
    duration_s = _DEFAULT_DURATION_S[model] if duration_s is None else float(duration_s)
    try:
        cycle = find_limit_cycle(params, model, eq11_sign)
    except NoLimitCycleError:
        cycle = None
    if initial_conditions is None:
        ics, labels = _default_initial_conditions(cycle)
    else:
        ics = np.atleast_2d(np.asarray(initial_conditions, dtype=float))
        if ics.ndim != 2 or ics.shape[1] != 2 or not np.all(np.isfinite(ics)):
            raise ValueError("initial_conditions: expected finite (theta0, theta_dot0) pairs")
        labels = [_label_for(a, b, cycle) for a, b in ics]
    if model == "rotational":
        S0 = ics
    else:
        S0 = np.array([steady_descent_state(params, a, b) for a, b in ics])
    batch = simulate_batch(
        params, S0, model=model, duration_s=duration_s, dt_s=dt_s, eq11_sign=eq11_sign
    )
    states = batch.states
    theta = batch.channel("theta_rad")
    theta_dot = batch.channel("theta_dot_rad_s")
    alpha, alpha_dot = alpha_and_rate(params, states, model, eq11_sign)
    cyc_alpha = cyc_alpha_dot = None
    if cycle is not None:
        cyc_alpha, cyc_alpha_dot = alpha_and_rate(params, cycle.orbit.states, model, eq11_sign)
    if model == "rotational":
        theta_max = max(1.2 * float(np.max(np.abs(theta))), 0.5)
        equilibria = _rotational_equilibria(params, eq11_sign, theta_max)
    else:
        equilibria = []
        for name in ("origin", "glide+", "glide-"):
            eq = linearize(params, name, "full", eq11_sign)
            equilibria.append(_eq_dict(name, eq.theta_rad, eq.alpha_rad, eq.eigenvalues))
    return PhasePortrait(
        model=model,
        params=params,
        eq11_sign=bool(eq11_sign),
        time_s=batch.time_s,
        initial_conditions=ics,
        labels=labels,
        theta_rad=theta,
        theta_dot_rad_s=theta_dot,
        alpha_rad=alpha,
        alpha_dot_rad_s=alpha_dot,
        cycle=cycle,
        cycle_alpha_rad=cyc_alpha,
        cycle_alpha_dot_rad_s=cyc_alpha_dot,
        equilibria=equilibria,
        final_amplitude_rad=_half_peak_to_peak(theta),
    )


# ------------------------------------------------------------------ Figs. 10-12 in numbers
@dataclass
class ConfigurationComparison:
    """Limit-cycle amplitude of cdt311, cdt311 with 25% lower C_N_alpha, and ``stable``.

    Attributes
    ----------
    rows : list of dict
        ``configuration, model, amplitude_rad, period_s, stable, ratio_to_cdt311``.
    """

    rows: list

    def amplitude(self, configuration: str, model: str = "rotational") -> float:
        for row in self.rows:
            if row["configuration"] == configuration and row["model"] == model:
                return row["amplitude_rad"]
        raise KeyError(f"no row for configuration {configuration!r}, model {model!r}")

    def ratio(self, configuration: str, model: str = "rotational") -> float:
        """Amplitude relative to cdt311 for the same model."""
        return self.amplitude(configuration, model) / self.amplitude("cdt311", model)

    def to_dict(self) -> dict:
        return {"rows": self.rows}

    def __repr__(self):
        lines = ["ConfigurationComparison("]
        for r in self.rows:
            lines.append(
                f"  {r['configuration']:<22} {r['model']:<10} A = {r['amplitude_rad']:.4f} rad"
                f"  T = {r['period_s']:.3f} s  A/A_cdt311 = {r['ratio_to_cdt311']:.3f}"
            )
        return "\n".join(lines) + "\n)"

    def to_pandas(self):
        """One row per (configuration, model)."""
        import pandas as pd

        return pd.DataFrame(self.rows)

    def plot(self, ax=None):
        """Bar chart of the amplitudes; returns a control.ControlPlot."""
        (ax,) = panel_axes(ax, figsize=(7, 4)).flat
        configs = list(dict.fromkeys(r["configuration"] for r in self.rows))
        models = list(dict.fromkeys(r["model"] for r in self.rows))
        width = 0.8 / len(models)
        for j, model in enumerate(models):
            amps = [self.amplitude(c, model) for c in configs]
            ax.bar(np.arange(len(configs)) + j * width, amps, width, label=f"{model} model")
        ax.set_xticks(np.arange(len(configs)) + 0.4 - width / 2, configs)
        ax.set_ylabel("limit-cycle amplitude of theta [rad]")
        ax.set_title("configurations of Figs. 10-12")
        ax.legend()
        ax.grid(True, axis="y", alpha=0.3)
        return control_plot(ax)


@parameter_set_argument("base", optional=True)
def configuration_comparison(
    models=("rotational", "full"), eq11_sign: bool = False, base: Parameters | None = None
) -> ConfigurationComparison:
    """Cycle amplitudes of the configurations of Figs. 10, 11 and 12.

    Parameters
    ----------
    models : sequence of {"rotational", "full"}
    eq11_sign : bool
    base : Parameters, optional
        Baseline (default ``preset("cdt311")``); the stable configuration is the baseline
        with alpha_o = 0.1 rad, as the ``stable`` preset.

    Returns
    -------
    ConfigurationComparison
    """
    base = preset("cdt311") if base is None else base
    configs = (
        ("cdt311", base),
        ("CN_alpha -25%", base.replace(CN_alpha=0.75 * base.CN_alpha, name="cdt311_CNalpha75")),
        ("stable", base.replace(alpha_o=preset("stable").alpha_o, name="stable")),
    )
    rows = []
    for model in models:
        baseline = None
        for label, p in configs:
            lc = find_limit_cycle(p, model, eq11_sign)
            baseline = lc.amplitude_rad if baseline is None else baseline
            rows.append({
                "configuration": label,
                "model": model,
                "amplitude_rad": lc.amplitude_rad,
                "period_s": lc.period_s,
                "stable": lc.stable,
                "ratio_to_cdt311": lc.amplitude_rad / baseline,
            })  # fmt: skip
    return ConfigurationComparison(rows)
