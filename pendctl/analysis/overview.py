"""One entry point for the nonlinear analysis of a parameter set (``pendctl analyze``).

:func:`analyze` runs the analyses of Sec. IV of the paper and of this package side by side
and returns an :class:`AnalysisResult` whose :meth:`~AnalysisResult.to_dict` is the JSON of
``pendctl analyze`` (docs/cli.md):

* ``describing_function``: the numeric N(A, omega) of Eqs. 15-18 on the nonlinear part of
  Eq. 14 with the full sin(theta), its matched-frequency root of 1 + G N = 0 graded by Loeb's
  criterion, and the closed form with sin truncated at cubic order (``analytic``)
  (:mod:`pendctl.analysis.describing`);
* ``limit_cycle``: the exact cycles of the rotational and the full model by shooting, with
  their Floquet multipliers (:mod:`pendctl.analysis.limit_cycle`);
* ``equilibria``: the origin of both models and the glides alpha = +/- alpha_o of the full
  model, linearised (:mod:`pendctl.analysis.linearize`);
* ``lyapunov``: the verdict on Sec. IV.C and the trapping-annulus certificate
  (:mod:`pendctl.analysis.lyapunov`);
* ``harmonics``: the DFT of the full model's theta over the second half of a 900-s
  simulation, as in Fig. 15 (:mod:`pendctl.analysis.spectrum`);
* ``coefficients``: b, k1, k2, a1, a2, a3 of Eq. 19
  (:func:`pendctl.models.rotational_coefficients`);

and, beyond the contract, ``simulation`` (amplitude and period of a 900-s simulation of each
model), ``hopf`` (the Hopf point of the rotational origin in C_Nadot,
:mod:`pendctl.analysis.continuation`), ``errors`` (the DF against each exact cycle) and
``df_vs_full_gap``.

The DF-versus-full gap
----------------------
The paper attributes the 25% difference between the DF amplitude and the model's to "the
coupling of the translational and rotational dynamics as well as the inherent approximations
associated with the DF method". The two exact cycles separate the causes exactly:

    A_DF - A_full = (A_DF - A_rot) + (A_rot - A_full),

the first term the DF approximation (the DF is derived from the rotational model, whose exact
cycle is A_rot) and the second the coupling (the full model differs from the rotational one
only by the translational degrees of freedom). ``df_vs_full_gap`` reports both in rad and in
per cent of A_full, so that the two percentages add up to the total.

Failures
--------
Each section runs on its own. A section that cannot produce a result for the parameter set
(no sustained oscillation to shoot from, as with the printed Eq. 11 sign; a shooting that does
not converge; no DF solution in the search box) reports None and an explanation in ``notes``;
nothing is filled in by a fallback.

Examples
--------
>>> import pendctl
>>> an = pendctl.analyze(pendctl.preset("cdt311"), include=("describing_function", "coefficients"))
>>> round(an.describing_function.amplitude_rad, 3), an.describing_function.stable
(0.309, True)
>>> d = an.to_dict()
>>> d["limit_cycle"]["full"]["amplitude_rad"] is None      # not requested
True
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.jsonsafe import to_json
from ..core.plotting import control_plot, panel_axes
from ..models import RotationalCoefficients, rotational_coefficients
from ..params import Parameters, as_parameters, parameter_set_argument
from ..simulation import SimulationResult, simulate
from .describing import DescribingFunctionResponse, parachute_describing_function
from .limit_cycle import MODELS, LimitCycle, NoLimitCycleError, find_limit_cycle
from .linearization import EQUILIBRIUM_NAMES, Equilibrium, linearize
from .spectrum import ThetaSpectrum, theta_spectrum

__all__ = ["SECTIONS", "AnalysisResult", "analyze"]

#: Sections :func:`analyze` can run (its ``include``); the first six are docs/cli.md's blocks.
SECTIONS = (
    "describing_function",
    "limit_cycle",
    "equilibria",
    "lyapunov",
    "harmonics",
    "coefficients",
    "simulation",
    "hopf",
)
SIMULATION_DURATION_S = 900.0
SIMULATION_THETA0_RAD = 0.05
SIMULATION_DT_S = 0.1
#: Below this late amplitude a simulation shows no sustained oscillation (as the shooting seed).
SUSTAINED_AMPLITUDE_RAD = 1e-4

# What a section may raise for a parameter set it cannot handle; anything else is a bug
# and propagates. NoLimitCycleError is a RuntimeError; ArithmeticError covers the sympy and
# interval checks of the Lyapunov section; LinAlgError a singular Newton or eigen-solve.
_SECTION_ERRORS = (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError)
_LC_KEYS = ("amplitude_rad", "period_s", "omega_rad_s", "floquet_multipliers", "stable")
_LYAPUNOV_KEYS = ("paper_claim_holds", "vdot_negative_semidefinite", "counterexample",
                  "trapping_level", "periodic_orbit_certified")  # fmt: skip
_HARMONIC_KEYS = ("fundamental_hz", "second_hz", "third_hz")
_COEFFICIENT_KEYS = ("b", "k1", "k2", "a1", "a2", "a3")


def _finite(x) -> bool:
    return x is not None and isinstance(x, int | float | np.floating) and math.isfinite(x)


def _pct(value, reference):
    """100 (value - reference) / reference, or None if either is missing."""
    if not (_finite(value) and _finite(reference)) or reference == 0:
        return None
    return 100.0 * (value - reference) / reference


def _split_gap(what, unit, df, rot, full) -> dict:
    """df - full = (df - rot) + (rot - full), in ``unit`` and in per cent of ``full``."""
    ok = all(_finite(v) for v in (df, rot, full)) and full != 0
    parts = {"gap": df - full, "df_approximation": df - rot, "coupling": rot - full} if ok else {}
    out = {}
    for name in ("gap", "df_approximation", "coupling"):
        out[f"{what}_{name}_{unit}"] = parts.get(name)
        out[f"{what}_{name}_pct"] = 100.0 * parts[name] / full if ok else None
    return out


def _null_lc_block():
    return {**dict.fromkeys(_LC_KEYS), "floquet_multipliers": []}


# --------------------------------------------------------------------------- result
@dataclass(eq=False)
class AnalysisResult:
    """Nonlinear analysis of one parameter set (python-control ``*_response`` style).

    Attributes
    ----------
    params : Parameters
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term was used.
    include : tuple of str
        Sections that were run (see :data:`SECTIONS`).
    describing_function : DescribingFunctionResponse or None
        Numeric DF on the full-sin element, with the cubic-truncated closed form in
        ``.analytic``.
    limit_cycle : dict of str to LimitCycle or None
        ``"rotational"`` and ``"full"``: the exact cycles by shooting.
    equilibria : list of Equilibrium
        Origin of both models, glide+ and glide- of the full model (those that were found).
    lyapunov : LyapunovAnalysis or None
    harmonics : ThetaSpectrum or None
        Spectrum of the full model's theta after the transient (Fig. 15).
    coefficients : RotationalCoefficients or None
        Eq. 14 / Eq. 19 numbers.
    simulation : dict of str to SimulationResult or None
        The 900-s simulations (theta0 = 0.05 rad; the full model from steady descent).
    hopf : HopfPoint or None
        Hopf point of the rotational origin in C_Nadot.
    notes : list of str
        Why a section reported nothing, and caveats worth reading.
    timings_s : dict of str to float
        Wall time per section.
    """

    params: Parameters = field(repr=False)
    eq11_sign: bool
    include: tuple
    describing_function: DescribingFunctionResponse | None = None
    limit_cycle: dict[str, LimitCycle | None] = field(default_factory=lambda: dict.fromkeys(MODELS))
    equilibria: list[Equilibrium] = field(default_factory=list)
    lyapunov: Any = None
    harmonics: ThetaSpectrum | None = None
    coefficients: RotationalCoefficients | None = None
    simulation: dict[str, SimulationResult | None] = field(
        default_factory=lambda: dict.fromkeys(MODELS)
    )
    hopf: Any = None
    notes: list = field(default_factory=list)
    timings_s: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ derived numbers
    def _df_numbers(self):
        df = self.describing_function
        if df is None or not df.solutions:
            return None, None
        return df.amplitude_rad, df.period_s

    def _lc_numbers(self, model):
        lc = self.limit_cycle.get(model)
        return (None, None) if lc is None else (lc.amplitude_rad, lc.period_s)

    def _simulation_numbers(self, model):
        run = self.simulation.get(model)
        if run is None:
            return None, None, False
        amplitude, period = run.amplitude_rad, run.period_s
        sustained = _finite(amplitude) and amplitude >= SUSTAINED_AMPLITUDE_RAD
        return amplitude, period, bool(sustained and _finite(period))

    @property
    def errors(self) -> dict:
        """Relative errors in per cent, (approximation - reference) / reference.

        ``df_vs_rotational`` and ``df_vs_full``: the DF prediction against each exact cycle;
        ``analytic_vs_df``: the cubic-truncated closed form against the full-sin numeric DF;
        ``simulation_vs_shooting``: the 900-s simulation against the cycle of the same model.
        None where a number is missing.
        """
        A_df, T_df = self._df_numbers()
        out = {}
        for model in MODELS:
            A, T = self._lc_numbers(model)
            out[f"df_vs_{model}"] = {"amplitude_pct": _pct(A_df, A), "period_pct": _pct(T_df, T)}
        df = self.describing_function
        A_an = T_an = None
        if df is not None and df.analytic:
            A_an, T_an = df.analytic[0].amplitude_rad, df.analytic[0].period_s
        out["analytic_vs_df"] = {"amplitude_pct": _pct(A_an, A_df), "period_pct": _pct(T_an, T_df)}
        sim = {}
        for model in MODELS:
            A_sim, T_sim, sustained = self._simulation_numbers(model)
            A, T = self._lc_numbers(model)
            if not sustained:
                A_sim = T_sim = None
            sim[model] = {"amplitude_pct": _pct(A_sim, A), "period_pct": _pct(T_sim, T)}
        out["simulation_vs_shooting"] = sim
        return out

    @property
    def df_vs_full_gap(self) -> dict:
        """The DF amplitude against the full model's cycle, split into its two causes.

        ``gap = A_DF - A_full = df_approximation + coupling`` with
        ``df_approximation = A_DF - A_rot`` and ``coupling = A_rot - A_full`` (rad); the
        ``*_pct`` entries are the same in per cent of A_full (they add up) and the
        ``amplitude_*_share`` entries fractions of the gap. The period is split in the same
        way (its gap can be small, so no shares).
        """
        A_df, T_df = self._df_numbers()
        A_rot, T_rot = self._lc_numbers("rotational")
        A_full, T_full = self._lc_numbers("full")
        out = {
            "amplitude_df_rad": A_df,
            "amplitude_rotational_rad": A_rot,
            "amplitude_full_rad": A_full,
            "period_df_s": T_df,
            "period_rotational_s": T_rot,
            "period_full_s": T_full,
        }
        out.update(_split_gap("amplitude", "rad", A_df, A_rot, A_full))
        out.update(_split_gap("period", "s", T_df, T_rot, T_full))
        ok = all(_finite(v) for v in (A_df, A_rot, A_full)) and A_df != A_full
        out["amplitude_df_approximation_share"] = (A_df - A_rot) / (A_df - A_full) if ok else None
        out["amplitude_coupling_share"] = (A_rot - A_full) / (A_df - A_full) if ok else None
        return out

    # ------------------------------------------------------------------ JSON
    def _df_block(self) -> dict:
        df = self.describing_function
        block = {"amplitude_rad": None, "omega_rad_s": None, "period_s": None, "stable": None,
                 "analytic": {"amplitude_rad": None, "omega_rad_s": None, "period_s": None,
                              "stable": None},
                 "solutions": []}  # fmt: skip
        if df is not None:
            block.update(df.to_dict())
        return block

    def _equilibria_block(self) -> list:
        if "equilibria" not in self.include:
            return []
        found = {(e.name, e.model): e for e in self.equilibria}
        out = []
        for model, name in _EQUILIBRIUM_ORDER:
            eq = found.get((name, model))
            if eq is not None:
                out.append(eq.to_dict())
            else:
                out.append({"name": name, "model": model, "theta_rad": None, "alpha_rad": None,
                            "eigenvalues": [], "stable": None})  # fmt: skip
        return out

    def _lyapunov_block(self) -> dict:
        if self.lyapunov is None:
            return dict.fromkeys(_LYAPUNOV_KEYS)
        return self.lyapunov.to_dict()

    def _harmonics_block(self) -> dict:
        if self.harmonics is None:
            return dict.fromkeys(_HARMONIC_KEYS)
        return self.harmonics.to_dict()

    def _coefficients_block(self) -> dict:
        co = self.coefficients
        if co is None:
            return dict.fromkeys(_COEFFICIENT_KEYS)
        return {**co.as_dict(), "k": co.k_s2, "c": co.c_s2, "K3": co.K3, "tau": co.tau_s}

    def _simulation_block(self) -> dict:
        out = {}
        for model in MODELS:
            amplitude, period, sustained = self._simulation_numbers(model)
            run = self.simulation.get(model)
            out[model] = {
                "amplitude_rad": amplitude,
                "period_s": period if sustained else None,
                "sustained": sustained if run is not None else None,
                "duration_s": float(run.time_s[-1]) if run is not None else None,
                "theta0_rad": SIMULATION_THETA0_RAD if run is not None else None,
                "t_start_s": 0.5 * float(run.time_s[-1]) if run is not None else None,
            }
        return out

    def to_dict(self) -> dict:
        """The ``pendctl analyze`` JSON (docs/cli.md keys, plus extra keys), JSON-safe.

        Every docs/cli.md key is present whatever was computed; missing numbers are None (never
        NaN), a missing cycle has ``floquet_multipliers = []``.
        """
        lc = {}
        for model in MODELS:
            cycle = self.limit_cycle.get(model)
            lc[model] = _null_lc_block() if cycle is None else cycle.to_dict()
        out = {
            "preset": self.params.name,
            "parameters": self.params.to_dict(),
            "eq11_sign": bool(self.eq11_sign),
            "describing_function": self._df_block(),
            "limit_cycle": lc,
            "equilibria": self._equilibria_block(),
            "lyapunov": self._lyapunov_block(),
            "harmonics": self._harmonics_block(),
            "coefficients": self._coefficients_block(),
            "simulation": self._simulation_block(),
            "hopf": None if self.hopf is None else self.hopf.to_dict(),
            "errors": self.errors,
            "df_vs_full_gap": self.df_vs_full_gap,
            "include": list(self.include),
            "notes": list(self.notes),
            "timings_s": dict(self.timings_s),
        }
        return to_json(out, nonfinite="null")

    # ------------------------------------------------------------------ text
    def summary_lines(self) -> list[str]:
        """A short human-readable summary (what ``pendctl analyze`` prints)."""

        def num(x, fmt):
            return format(x, fmt) if _finite(x) else "n/a"

        lines = [f"{self.params.name} (eq11_sign={self.eq11_sign}):"]
        df = self.describing_function
        if "describing_function" in self.include:
            if df is not None and df.solutions:
                tag = "stable" if df.stable else "unstable"
                line = (f"  describing function: A = {df.amplitude_rad:.4f} rad, "
                        f"T = {df.period_s:.3f} s ({tag})")  # fmt: skip
                if df.analytic:
                    line += f"; cubic closed form A = {df.analytic[0].amplitude_rad:.4f} rad"
                lines.append(line)
            else:
                lines.append("  describing function: no limit-cycle prediction")
        if "limit_cycle" in self.include:
            for model in MODELS:
                lc = self.limit_cycle.get(model)
                if lc is None:
                    lines.append(f"  limit cycle ({model}): none")
                    continue
                mu = max(np.abs(lc.floquet_multipliers[1:]), default=math.nan)
                lines.append(
                    f"  limit cycle ({model}): A = {lc.amplitude_rad:.4f} rad, "
                    f"T = {lc.period_s:.3f} s, {'stable' if lc.stable else 'unstable'} "
                    f"(max |mu| = {mu:.3g})"
                )
            err = self.errors
            for model in MODELS:
                e = err[f"df_vs_{model}"]
                if e["amplitude_pct"] is not None:
                    lines.append(
                        f"  DF vs {model} cycle: amplitude {e['amplitude_pct']:+.1f}%, "
                        f"period {num(e['period_pct'], '+.1f')}%"
                    )
            gap = self.df_vs_full_gap
            if gap["amplitude_gap_pct"] is not None:
                lines.append(
                    f"  DF vs full gap {gap['amplitude_gap_pct']:+.1f}% of A_full = DF "
                    f"approximation {gap['amplitude_df_approximation_pct']:+.1f}% + coupling "
                    f"{gap['amplitude_coupling_pct']:+.1f}%"
                )
        if self.lyapunov is not None:
            ly = self.lyapunov
            lines.append(
                f"  Lyapunov: paper's claim holds: {ly.paper_claim_holds}; V_dot <= 0: "
                f"{ly.vdot_negative_semidefinite}; periodic orbit certified: "
                f"{ly.periodic_orbit_certified} (trapping level {ly.trapping_level:.4g})"
            )
        if self.harmonics is not None:
            h = self.harmonics
            lines.append(
                f"  harmonics of theta (full model): {h.fundamental_hz:.5f}, "
                f"{h.second_hz:.5f}, {h.third_hz:.5f} Hz"
            )
        lines.extend(f"  note: {n}" for n in self.notes)
        return lines

    def __repr__(self) -> str:
        body = "\n".join(self.summary_lines()[1:])
        return f"AnalysisResult(preset={self.params.name!r}, eq11_sign={self.eq11_sign},\n{body})"

    # ------------------------------------------------------------------ picture
    def plot(self, ax=None, figsize=(17.0, 5.2)):
        """Summary figure: DF Nyquist picture, phase portrait with the cycles, spectrum.

        Left: G(j omega) and the -1/N loci (Fig. 14). Middle: theta vs theta_dot of the exact
        cycles of both models, the DF cycle theta = A sin(omega t), and the second half of
        the full model's 900-s simulation. Right: DFT of that theta (Fig. 15). Panels whose
        analysis is missing say so.

        Parameters
        ----------
        ax : three matplotlib Axes, optional
            The three panels (a new figure of ``figsize`` inches if None).

        Returns
        -------
        control.ControlPlot
            ``axes`` of shape (1, 3).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            fig = plt.figure(figsize=figsize, layout="constrained")
            axes = panel_axes(None, (1, 3), fig=fig)
        else:
            axes = panel_axes(ax, (1, 3))
            fig = axes[0, 0].figure
        ax_df, ax_pp, ax_sp = axes.flat

        def unavailable(ax, what):
            ax.text(0.5, 0.5, f"{what}: not available\n(see notes)", ha="center",
                    va="center", transform=ax.transAxes)  # fmt: skip
            ax.set_axis_off()

        if self.describing_function is not None:
            self.describing_function.plot(ax=ax_df, title="describing function (Fig. 14)")
        else:
            unavailable(ax_df, "describing function")

        run = self.simulation.get("full")
        if run is not None:
            # the second half where the run settles on a cycle, else all of it (the decay)
            sustained = self._simulation_numbers("full")[2]
            shown = run.time_s >= 0.5 * run.time_s[-1] if sustained else slice(None)
            label = "second half" if sustained else f"from θ0 = {SIMULATION_THETA0_RAD} rad"
            ax_pp.plot(run.theta_rad[shown], run.theta_dot_rad_s[shown], color="0.6", lw=0.8,
                       label=f"full model, {run.time_s[-1]:g}-s simulation ({label})")  # fmt: skip
        for model, style in zip(MODELS, ("C0-", "C3-"), strict=True):
            lc = self.limit_cycle.get(model)
            if lc is not None:
                label = f"{model} cycle (shooting): A = {lc.amplitude_rad:.4f} rad"
                ax_pp.plot(lc.theta_rad, lc.theta_dot_rad_s, style, lw=1.8, label=label)
        df = self.describing_function
        if df is not None and df.solutions:
            phase = np.linspace(0.0, 2.0 * np.pi, 361)
            A, w = df.amplitude_rad, df.omega_rad_s
            ax_pp.plot(A * np.sin(phase), A * w * np.cos(phase), "k--", lw=1.2,
                       label=f"DF: θ = A sin ωt, A = {A:.4f} rad")  # fmt: skip
        ax_pp.plot([0.0], [0.0], "k+", ms=8)
        ax_pp.set_xlabel("theta [rad]")
        ax_pp.set_ylabel("theta_dot [rad/s]")
        ax_pp.set_title("phase portrait: limit cycles")
        ax_pp.grid(True, alpha=0.3)
        if ax_pp.get_legend_handles_labels()[0]:
            ax_pp.legend(fontsize=7, loc="center")

        if self.harmonics is not None:
            self.harmonics.plot(ax=ax_sp)
        else:
            unavailable(ax_sp, "spectrum of theta")
        fig.suptitle(f"{self.params.name}: nonlinear analysis (eq11_sign={self.eq11_sign})")
        return control_plot(axes)


_EQUILIBRIUM_ORDER = (("rotational", "origin"),) + tuple(("full", n) for n in EQUILIBRIUM_NAMES)


# --------------------------------------------------------------------------- sections
def _describing_section(result: AnalysisResult):
    params, sign = result.params, result.eq11_sign
    df = parachute_describing_function(params, eq11_sign=sign)
    result.describing_function = df
    if not df.solutions:
        co = rotational_coefficients(params, sign)
        (a0, a1), (w0, w1) = df.A_range, df.omega_range
        why = (f"; the linear damping b = {co.b:+.4g} 1/s >= 0 leaves the origin stable"
               if co.b >= 0 else "")  # fmt: skip
        result.notes.append(
            f"describing function: no matched-frequency root of 1 + G N = 0 in A "
            f"[{a0:g}, {a1:g}] rad, omega [{w0:.4g}, {w1:.4g}] rad/s{why}"
        )
    elif len(df.solutions) > 1:
        result.notes.append(
            f"describing function: {len(df.solutions)} roots of 1 + G N = 0; the primary is "
            "the smallest-amplitude stable one"
        )
    if df.solutions and not df.stable:
        result.notes.append("describing function: the predicted cycle fails Loeb's criterion")


@contextlib.contextmanager
def _quiet_divergence():
    """Silence numpy's warnings on a trajectory that diverged to NaN; a note reports it."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "invalid value encountered", RuntimeWarning)
        warnings.filterwarnings("ignore", "overflow encountered", RuntimeWarning)
        yield


def _limit_cycle_section(result: AnalysisResult):
    for model in MODELS:
        try:
            with _quiet_divergence():
                lc = find_limit_cycle(result.params, model, result.eq11_sign)
        except NoLimitCycleError as exc:
            result.notes.append(f"limit cycle ({model}): {exc}")
            continue
        except _SECTION_ERRORS as exc:
            result.notes.append(f"limit cycle ({model}): shooting failed: {exc}")
            continue
        if not lc.converged:
            result.notes.append(
                f"limit cycle ({model}): shooting did not converge (residual "
                f"{lc.residual:.2g}); not reported"
            )
            continue
        if not lc.stable:
            result.notes.append(f"limit cycle ({model}): the cycle found is unstable")
        result.limit_cycle[model] = lc


def _equilibria_section(result: AnalysisResult):
    for model, name in _EQUILIBRIUM_ORDER:
        try:
            eq = linearize(result.params, name, model, result.eq11_sign)
        except _SECTION_ERRORS as exc:
            result.notes.append(f"equilibrium {name} ({model}): {exc}")
            continue
        result.equilibria.append(eq)


def _lyapunov_section(result: AnalysisResult):
    from .lyapunov import lyapunov_analysis  # sympy is loaded only when this section runs

    result.lyapunov = lyapunov_analysis(result.params, eq11_sign=result.eq11_sign)


def _simulation_section(result: AnalysisResult, models):
    for model in models:
        with _quiet_divergence():
            run = simulate(
                result.params, model=model, duration_s=SIMULATION_DURATION_S,
                theta0_rad=SIMULATION_THETA0_RAD, dt_s=SIMULATION_DT_S, eq11_sign=result.eq11_sign,
            )  # fmt: skip
        result.simulation[model] = run
        bad = np.flatnonzero(~np.all(np.isfinite(run.states), axis=1))
        if bad.size:
            result.notes.append(
                f"simulation ({model}): the state diverged (non-finite) at t = "
                f"{run.time_s[bad[0]]:g} s"
            )
        _, _, sustained = result._simulation_numbers(model)
        if not sustained and not bad.size:
            result.notes.append(
                f"simulation ({model}): no sustained oscillation over the second half of the "
                f"{SIMULATION_DURATION_S:g}-s run from theta0 = {SIMULATION_THETA0_RAD} rad"
            )


def _harmonics_section(result: AnalysisResult):
    if result.simulation.get("full") is None:
        _simulation_section(result, ("full",))
    _, _, sustained = result._simulation_numbers("full")
    if not sustained:
        result.notes.append(
            "harmonics: not computed, the full model's simulation shows no sustained oscillation"
        )
        return
    run = result.simulation["full"]
    result.harmonics = theta_spectrum(run.time_s, run.theta_rad, t_start_s=0.5 * run.time_s[-1])


def _hopf_section(result: AnalysisResult):
    from .continuation import hopf_point

    result.hopf = hopf_point(result.params, "CN_alphadot", "rotational", result.eq11_sign)
    if result.hopf is None:
        result.notes.append("hopf: the rotational origin does not change stability in C_Nadot")


def _coefficients_section(result: AnalysisResult):
    result.coefficients = rotational_coefficients(result.params, result.eq11_sign)


_RUNNERS = {
    "coefficients": ("coefficients", _coefficients_section),
    "describing_function": ("describing function", _describing_section),
    "limit_cycle": ("limit cycles (shooting)", _limit_cycle_section),
    "equilibria": ("equilibria", _equilibria_section),
    "simulation": ("simulations (900 s)", lambda r: _simulation_section(r, MODELS)),
    "harmonics": ("harmonics (DFT of theta)", _harmonics_section),
    "hopf": ("Hopf point", _hopf_section),
    "lyapunov": ("Lyapunov", _lyapunov_section),
}


@parameter_set_argument()
def analyze(
    params: Parameters,
    *,
    eq11_sign: bool = False,
    include=SECTIONS,
    progress: Callable[[str], Any] | None = None,
) -> AnalysisResult:
    """Describing function, limit cycles, equilibria, Lyapunov and harmonics of a parameter set.

    Parameters
    ----------
    params : Parameters, str or path
        Parameter set, e.g. ``pendctl.preset("cdt311")``, a preset name or a TOML file.
    eq11_sign : bool
        Use the unsteady-term sign printed in Eq. 11 (Table 2 is then stable: no cycle).
    include : sequence of str
        Sections to run, from :data:`SECTIONS` (default all). Those left out report None.
    progress : callable, optional
        Called with a short message (e.g. ``"describing function..."``) as each section
        starts; the CLI passes a printer to stderr.

    Returns
    -------
    AnalysisResult

    Raises
    ------
    ValueError
        For a bad argument (not a Parameters object, unknown section, progress not callable).
        A section that fails for the parameter set does not raise: it reports None and a note.

    Examples
    --------
    >>> import pendctl
    >>> an = pendctl.analyze(pendctl.preset("cdt311"), include=("limit_cycle",))
    >>> round(an.limit_cycle["rotational"].amplitude_rad, 3)
    0.3
    """
    params = as_parameters(params)
    if isinstance(include, str):
        include = (include,)
    include = tuple(include)
    unknown = [s for s in include if s not in SECTIONS]
    if unknown:
        raise ValueError(
            f"include: unknown section {unknown[0]!r}; choose from {', '.join(SECTIONS)}"
        )
    if progress is not None and not callable(progress):
        raise ValueError("progress: must be callable (e.g. print) or None")
    result = AnalysisResult(params=params, eq11_sign=bool(eq11_sign), include=include)
    for section, (label, run) in _RUNNERS.items():  # fixed order: cheap sections first
        if section not in include:
            continue
        if progress is not None:
            progress(f"{label}...")
        start = time.perf_counter()
        try:
            run(result)
        except _SECTION_ERRORS as exc:
            message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            result.notes.append(f"{section}: failed: {message}")
        result.timings_s[section] = time.perf_counter() - start
    return result
