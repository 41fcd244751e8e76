"""What the report computes, through the public API, each result computed once per build.

:class:`BuildContext` holds the build's settings and hands out the results the sections
need, computing each on first use. The expensive ones (identification, the diagnosis runs
and their sealed case) go through the :class:`~pendctl.report.cache.ResultCache`, keyed by
their inputs and the source of the modules that compute them; the others take seconds and
are cached with the rendered section instead.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ..params import Parameters, preset
from .cache import ResultCache
from .inputs import ReportInputs, reference_values

__all__ = ["BuildSettings", "BuildContext", "CASE_EFFECT", "CASE_MAGNITUDE", "CASE_SEED"]

#: The sealed diagnosis case shown in the report: a known unmodelled effect.
CASE_EFFECT, CASE_MAGNITUDE, CASE_SEED = "capsule_drag", 0.6, 5
#: Candidates tried in the fast build (the full build tries the whole library).
FAST_EFFECTS = ("capsule_drag", "sensor_bias")
FAST_CASE_DURATION_S = 100.0
#: The fast build diagnoses the first 150 s of each synthetic flight.
FAST_FLIGHT_WINDOW_S = 150.0


@dataclass(frozen=True)
class BuildSettings:
    """Settings that change what is computed (part of every cache key).

    Attributes
    ----------
    fast : bool
        Smaller problems for a quick check: the diagnosis tries two candidates, on the
        first 150 s of the flights and on a 100-s sealed case; the continuation uses 5
        points, the configuration comparison the rotational model only, the PNG figures
        90 dpi. Every figure and table is still produced.
    sources : ReportInputs
        The flights and the identification's start (default: the built-in stand-ins,
        started from the aerodynamic database).
    """

    fast: bool = False
    sources: ReportInputs = field(default_factory=ReportInputs)

    @property
    def start(self) -> Parameters:
        """The start parameter set as given (before the flight's sidecar)."""
        return self.sources.start_parameters()[0]

    def inputs(self) -> dict:
        return {"fast": self.fast, **self.sources.key()}

    @property
    def diagnosis_effects(self):
        return FAST_EFFECTS if self.fast else None

    @property
    def case_duration_s(self) -> float:
        return FAST_CASE_DURATION_S if self.fast else 300.0

    @property
    def figure_dpi(self) -> int:
        return 90 if self.fast else 130

    @property
    def continuation_points(self) -> int:
        return 5 if self.fast else 12

    @property
    def comparison_models(self) -> tuple:
        return ("rotational",) if self.fast else ("rotational", "full")


def _lazy(method):
    """A per-context memo: the computation runs on first access only."""
    name = method.__name__

    @functools.wraps(method)
    def getter(self):
        if name not in self._values:
            self._values[name] = method(self)
        return self._values[name]

    return property(getter)


@dataclass
class BuildContext:
    """Results for the sections, computed on demand.

    Parameters
    ----------
    settings : BuildSettings
    cache : ResultCache
    log : callable, optional
        ``log(message)`` for sub-steps (the build prints them indented on stderr).
    warn : callable, optional
        ``warn(message)`` for a dropped cache entry (printed even without progress).
    """

    settings: BuildSettings
    cache: ResultCache
    log: Callable[[str], None] = field(default=lambda message: None)
    warn: Callable[[str], None] = field(default=lambda message: None)
    _values: dict = field(default_factory=dict, repr=False)
    cached_results: dict = field(default_factory=dict)

    @property
    def demo(self) -> bool:
        """True when the report is built on the built-in stand-ins."""
        return self.settings.sources.demo

    @_lazy
    def params(self) -> Parameters:
        """The identified parameters, named ``identified``: the nonlinear analysis is of these."""
        return self.identification.parameters.replace(name="identified")

    def _cached(self, name: str, modules, compute, inputs=None):
        """``compute()`` through the result cache (name, settings, ``inputs``, sources)."""
        tag = f"{name}-fast" if self.settings.fast else name
        key = self.cache.key(tag, {**self.settings.inputs(), **(inputs or {})}, modules)
        obj = self.cache.load_result(tag, key, note=self.warn)
        if obj is not None:
            self.cached_results[name] = True
            self.log(f"{name}: cached result")
            return obj
        start = time.perf_counter()
        obj = compute()
        self.cached_results[name] = False
        stored = self.cache.store_result(tag, key, obj)
        self.log(
            f"{name}: {time.perf_counter() - start:.1f} s" + ("" if stored else " (not cached)")
        )
        return obj

    # ------------------------------------------------------------------ flights
    @_lazy
    def _records(self) -> tuple:
        return self.settings.sources.load()

    @property
    def train(self):
        """The training flight (the CDT 3-11 stand-in in the demonstration build)."""
        return self._records[0]

    @property
    def holdout(self):
        """The holdout flight, or None when none was given."""
        return self._records[1]

    @property
    def reference(self) -> dict | None:
        """The aerodynamic values the training flight's sidecar records (its truth), or None."""
        return reference_values(self.train)

    # ------------------------------------------------------------------ identification
    @_lazy
    def start(self) -> Parameters:
        """The identification's start: Table 1 from the start set with the training flight's
        sidecar over it, the five aerodynamic parameters the stated start values."""
        given = self.settings.start
        params = self.train.parameters(base=given).with_aero_vector(given.aero_vector())
        return params.replace(name=given.name)

    @property
    def start_description(self) -> str:
        return self.settings.sources.start_parameters()[1]

    @_lazy
    def identification(self):
        """Output-error identification on the training flight from :attr:`start`."""
        from ..identification.parachute import identify

        flight, start = self.train, self.start
        return self._cached(
            "identification",
            ("pendctl.identification.parachute", "pendctl.synthetic", "pendctl.report.inputs"),
            lambda: identify(flight, start),
        )

    @_lazy
    def prediction(self):
        """The estimates predicting the holdout flight (Fig. 9), or None without one."""
        from ..identification.parachute import predict

        if self.holdout is None:
            return None
        est, flight = self.identification, self.holdout
        return self._cached(
            "prediction",
            ("pendctl.identification.parachute", "pendctl.synthetic", "pendctl.report.inputs"),
            lambda: predict(flight, est),
        )

    # ------------------------------------------------------------------ analysis
    @_lazy
    def analysis(self):
        """:func:`pendctl.analysis.analyze` of the parameter set, all sections."""
        from ..analysis.overview import analyze

        start = time.perf_counter()
        out = analyze(self.params, progress=lambda m: self.log(f"analyze: {m}"))
        self.log(f"analyze: {time.perf_counter() - start:.1f} s")
        return out

    @_lazy
    def portraits(self) -> dict:
        """Rotational phase portraits of the configurations of Figs. 10, 11 and 12."""
        from ..analysis.phase_plane import phase_portrait

        return {label: phase_portrait(p, "rotational") for label, p in self.configurations}

    @property
    def configurations(self):
        """(label, parameters) of Figs. 10-12, as :func:`configuration_comparison` has them."""
        base = self.params
        return (
            ("identified", base),
            ("CN_alpha -25%", base.replace(CN_alpha=0.75 * base.CN_alpha, name="CNalpha_minus25")),
            ("stable", base.replace(alpha_o=preset("stable").alpha_o, name="stable")),
        )

    @_lazy
    def comparison(self):
        """Cycle amplitudes of the three configurations (Figs. 10-12 in numbers)."""
        from ..analysis.phase_plane import configuration_comparison

        return configuration_comparison(self.settings.comparison_models, base=self.params)

    @_lazy
    def continuation(self):
        """The cycle branch in C_Nadot down to the Hopf point (rotational model)."""
        from ..analysis.continuation import continue_limit_cycle

        return continue_limit_cycle(
            self.params, "CN_alphadot", "rotational", n_points=self.settings.continuation_points
        )

    @_lazy
    def hopf_full(self):
        """The Hopf point of the full model's origin in C_Nadot."""
        from ..analysis.continuation import hopf_point

        return hopf_point(self.params, "CN_alphadot", "full")

    # ------------------------------------------------------------------ derivation
    @_lazy
    def derivation(self) -> dict:
        """LaTeX of Eqs. 11, 14 and 19 from sympy, Eq. 19 numbers and the errata rows."""
        from .. import derivation as d

        return {
            "eq11": d.eq11_latex(False),
            "eq11_printed_sign": d.eq11_latex(True),
            "eq14": d.eq14_latex(False),
            "eq19": d.eq19_coefficients_latex(False),
            "eq19_numeric": d.eq19_coefficients_numeric(self.params, False),
            "eq19_numeric_printed_sign": d.eq19_coefficients_numeric(self.params, True),
            "errata": d.errata_table(),
        }

    # ------------------------------------------------------------------ diagnosis
    _DIAGNOSIS_MODULES = ("pendctl.diagnosis", "pendctl.diagnosis.engine", "pendctl.synthetic")

    @_lazy
    def diagnosis_flights(self):
        """The training flight against the holdout (the stand-ins: verdict expected none);
        None without a holdout."""
        from ..diagnosis import diagnose

        if self.holdout is None:
            return None
        train, holdout = self.train, self.holdout
        if self.settings.fast:
            train = train.window(0.0, FAST_FLIGHT_WINDOW_S)
            holdout = holdout.window(0.0, FAST_FLIGHT_WINDOW_S)
        effects = self.settings.diagnosis_effects
        return self._cached(
            "diagnosis_flights",
            (*self._DIAGNOSIS_MODULES, "pendctl.report.inputs"),
            lambda: diagnose(train, holdout, effects=effects, progress=self._step),
            inputs={"effects": effects},
        )

    @_lazy
    def case(self):
        """The sealed truth case (known effect) behind the second diagnosis."""
        from ..gapbench.cases import make_case

        duration = self.settings.case_duration_s
        return self._cached(
            "truth_case",
            ("pendctl.gapbench.cases",),
            lambda: make_case(
                CASE_EFFECT,
                CASE_MAGNITUDE,
                seed=CASE_SEED,
                duration_s=duration,
                holdout_duration_s=duration,
            ),
            inputs={"case": [CASE_EFFECT, CASE_MAGNITUDE, CASE_SEED, duration]},
        )

    @_lazy
    def diagnosis_case(self):
        """Diagnosis of the sealed case: its training flight against its holdout flight."""
        from ..diagnosis import diagnose

        case = self.case
        effects = self.settings.diagnosis_effects
        duration = self.settings.case_duration_s
        return self._cached(
            "diagnosis_case",
            (*self._DIAGNOSIS_MODULES, "pendctl.gapbench.cases"),
            lambda: diagnose(case.train, case.holdout, effects=effects, progress=self._step),
            inputs={
                "case": [CASE_EFFECT, CASE_MAGNITUDE, CASE_SEED, duration],
                "effects": effects,
            },
        )

    def _step(self, message: str):
        self.log(f"diagnose: {message}")
