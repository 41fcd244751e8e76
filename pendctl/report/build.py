"""Build the engineering report: ``make reports`` = ``python -m pendctl.report --out reports``.

:func:`build_report` writes, under the output folder,

* ``pendulum_report.html``: self-contained (figures embedded as PNG, equations as SVG
  drawn by matplotlib's mathtext; it opens offline);
* ``pendulum_report.pdf``: the same document typeset with matplotlib, figures as vectors;
* ``figures/*.png``, ``figures/*.svg`` and ``figures/*.pdf``, ``tables/*.csv``;
* ``pendulum_report.json``: every number the report shows, by section;
* ``.cache/``: results and rendered sections keyed by their inputs (see
  :mod:`pendctl.report.cache`), so that a re-run with unchanged inputs recomputes nothing.

Progress goes to stderr, one line per step (``[3/10] describing function ... 12.3 s`` or
``(cached)``), with the sub-steps of long computations indented below.

Examples
--------
The fast build (smaller problems, every figure and table) into a temporary folder; it
takes about a minute, so it is not run as a doctest::

    >>> from pendctl.report import build_report
    >>> result = build_report("/tmp/report", fast=True)          # doctest: +SKIP
    >>> sorted(result.figures)[:2]                               # doctest: +SKIP
    ['continuation_hopf', 'diagnosis_case_localisation']
"""

from __future__ import annotations

import contextlib
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..core.atomicio import atomic_write_text
from ..core.jsonsafe import dumps
from ..core.progress import is_terminal, tqdm_bar
from .cache import ResultCache, _versions
from .context import BuildContext, BuildSettings
from .document import Report
from .inputs import ReportInputs
from .mathtex import disk_cache
from .sections import SECTIONS, json_safe
from .sections.spatial import spatial_summary

__all__ = ["BuildResult", "build_report", "REPORT_NAME", "FIGURES", "TABLES"]

REPORT_NAME = "pendulum_report"
TITLE = "Nonlinear analysis of a two-parachute system in pendulum motion: engineering report"

#: Every figure the report has (``figures/<name>.png`` and ``.svg``), in reading order.
FIGURES = (
    "fig01_cn_ca_stable_unstable",
    "fig03_winds_cdt311",
    "fig04_fit_cdt311",
    "fig05_cn_vs_database",
    "fig06_cnadot_vs_database",
    "fig07_ca_vs_database",
    "fig08_winds_cdt312",
    "fig09_prediction_cdt312",
    "fig10_phase_cdt311",
    "fig11_phase_cnalpha_minus25",
    "fig12_phase_stable",
    "fig14_describing_function",
    "fig15_dft",
    "limit_cycle_three_ways",
    "continuation_hopf",
    "lyapunov_annulus",
    "linearisation_eigenvalues",
    "spatial_trajectories",
    "spatial_regime_map",
    "spatial_trigger_probability",
    "diagnosis_flights_localisation",
    "diagnosis_flights_shrinkage",
    "diagnosis_case_localisation",
    "diagnosis_case_shrinkage",
)
#: Every table (``tables/<name>.csv``), in reading order.
TABLES = (
    "table1_system_parameters",
    "identification_start",
    "identification_convergence",
    "table2_estimates",
    "fit_metrics",
    "configurations_figs10_12",
    "describing_function",
    "harmonics_fig15",
    "limit_cycle_three_ways",
    "hopf",
    "eq19_coefficients",
    "lyapunov",
    "lyapunov_certificate",
    "equilibria",
    "spatial_modes",
    "spatial_floquet",
    "errata",
    "diagnosis_flights_ranking",
    "diagnosis_case_ranking",
    "diagnosis_verdicts",
    "versions",
    "build_timings",
)


@dataclass
class BuildResult:
    """What a build wrote and how long it took.

    Attributes
    ----------
    html_path, pdf_path, json_path : Path or None
    figures, tables : dict of str to Path
        PNG of each figure, CSV of each table.
    numbers : dict
        The numbers the report shows, by section (the content of ``json_path``).
    timings_s : dict of str to float
        Wall time of each step.
    cached : dict of str to bool
        Whether each section came from the cache.
    wall_time_s : float
    """

    html_path: Path
    pdf_path: Path | None
    json_path: Path
    figures: dict
    tables: dict
    numbers: dict = field(repr=False)
    timings_s: dict = field(repr=False)
    cached: dict
    wall_time_s: float

    def __repr__(self):
        n_cached = sum(self.cached.values())
        return (
            f"BuildResult({self.html_path}, {len(self.figures)} figures, {len(self.tables)} "
            f"tables, {n_cached}/{len(self.cached)} sections cached, {self.wall_time_s:.1f} s)"
        )


class _Progress:
    """Progress of the build on stderr.

    On a terminal a tqdm bar over the steps, with the sub-steps written above it; otherwise
    (a log, a pipe) one line per step, ``[i/n] step: time``, and the sub-steps indented.
    ``enabled=False`` prints nothing.
    """

    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.total, self.enabled = total, enabled
        self.stream = stream or sys.stderr
        self.index = 0
        self.title = ""
        self._bar = None
        if enabled and is_terminal(self.stream):
            self._bar = tqdm_bar(total, desc="report", unit="step", stream=self.stream)

    def _print(self, text: str):
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def start(self, title: str) -> float:
        self.index += 1
        self.title = title
        if self._bar is not None:
            self._bar.set_description_str(title)
        else:
            self._print(f"[{self.index}/{self.total}] {title} ...")
        return time.perf_counter()

    def done(self, start: float, cached: bool = False):
        dt = time.perf_counter() - start
        tag = "(cached)" if cached else f"{dt:.1f} s"
        if self._bar is not None:
            self._bar.write(f"{self.title}: {tag}", file=self.stream)
            self._bar.update(1)
        else:
            self._print(f"[{self.index}/{self.total}] {self.title}: {tag}")
        return dt

    def detail(self, message: str):
        self._print(f"        {message}")

    def warn(self, message: str):
        """A one-line note that is printed even without progress (a dropped cache entry)."""
        if self._bar is not None:
            self._bar.write(message, file=self.stream)
        else:
            print(message, file=self.stream, flush=True)

    def close(self):
        if self._bar is not None:
            self._bar.close()


def _report_sources() -> list[Path]:
    """The report package's own files (``sections/`` included): they shape every section, so
    every key has them."""
    return sorted(Path(__file__).resolve().parent.rglob("*.py"))


def _summary(rep: Report, numbers: dict, ctx: BuildContext) -> list[dict]:
    """Blocks of the opening summary (the key numbers of the sections)."""
    scratch = Report(rep.out_dir, rep.title)
    ident = numbers["identification"]
    dfn = numbers["describing_function"]["describing_function"]
    rows = {
        r["method"] + "/" + r["model"]: r
        for r in numbers["describing_function"]["limit_cycle"]["rows"]
    }
    full = rows["shooting/full"]
    rot = rows["shooting/rotational"]
    gap = numbers["describing_function"]["limit_cycle"]["df_vs_full_gap"]
    ly = numbers["lyapunov"]["lyapunov"]
    dg = numbers["diagnosis"]["diagnosis"]
    scratch.section(
        "Summary",
        "This report reproduces the figures and tables of Nonlinear Analysis of a "
        "Two-Parachute System Undergoing Pendulum Motion (NASA) with pendctl, computes "
        "every number it shows, and adds what the paper leaves out: the exact limit cycles, "
        "the Hopf point, a Lyapunov certificate that holds, the equilibria, the errata and a "
        "diagnosis of model-vs-data gaps. "
        + (
            "The paper's aerodynamic values are placeholders, and so are the results here: "
            "the flight records are synthetic stand-ins."
            if ctx.demo
            else f"It is built on the flight {ident['flights']['train']}"
            + (
                f" with the holdout {ident['flights']['holdout']}."
                if ident["flights"]["holdout"]
                else " (no holdout flight)."
            )
        ),
    )
    coupling_dominates = abs(gap["amplitude_coupling_pct"]) > abs(
        gap["amplitude_df_approximation_pct"]
    )
    cv = dg["case"]["verdict"]
    claim = "holds" if ly["paper_claim_holds"] else "does not hold"
    witness = ly["counterexample"]
    witness_text = (
        f" (V̇ > 0 at θ = {witness[0]:g} rad, θ̇ = {witness[1]:g} rad/s)" if witness else ""
    )
    flights = dg["flights"]
    diagnosis = (
        f"the flights give {flights['verdict']['effect']}"
        + (" (expected none)" if ctx.demo else "")
        if flights is not None
        else "no holdout flight, so the flight is not diagnosed"
    )
    scratch.bullets(
        [
            _identification_summary(ident),
            f"Limit cycle: describing function A = {dfn['amplitude_rad']:.4f} rad, T = "
            f"{dfn['period_s']:.3f} s; exact cycles A = {rot['amplitude [rad]']:.4f} rad "
            f"(rotational) and {full['amplitude [rad]']:.4f} rad (full model). Of the DF's "
            f"{gap['amplitude_gap_pct']:+.1f} % against the full model, "
            f"{gap['amplitude_coupling_pct']:+.1f} % is the translational coupling and "
            f"{gap['amplitude_df_approximation_pct']:+.1f} % the DF approximation"
            + (": the coupling dominates." if coupling_dominates else "."),
            f"Lyapunov: the paper's claim {claim}{witness_text}; the trapping annulus "
            + (
                "certifies the periodic orbit."
                if ly["periodic_orbit_certified"]
                else "is not certified."
            ),
            spatial_summary(numbers["spatial"]),
            f"Errata: {numbers['errata']['errata']['count']} rows, "
            f"{numbers['errata']['errata']['by_status'].get('erratum', 0)} of them errors in "
            "print (among them the sign of Eq. 11's C_Nα̇ term and of Eq. 14's linear stiffness).",
            f"Diagnosis: {diagnosis}; the sealed {dg['case_answer'][0]} case gives "
            f"{cv['effect']}, holdout gap {cv['gap_before']:.3f} → {cv['gap_after']:.3f}.",
        ]
    )
    if ctx.settings.fast:
        scratch.paragraph(
            "Fast build: the diagnosis tries two candidates on shorter records, the "
            "continuation has 5 points, the configuration comparison the rotational model "
            "only, and the figures are at lower resolution. make reports builds the full "
            "report."
        )
    return scratch.blocks


def _identification_summary(ident: dict) -> str:
    """The summary's identification line: start, estimates, convergence, the truth if known."""
    t2, start, ref = ident["table2"], ident["start"], ident["reference"]
    fit = ident["identification"]
    parts = []
    for name, unit in (("CN_alphadot", "1/(rad/s)"), ("alpha_o", "rad")):
        text = (
            f"{name} = {t2[name]['estimate']:.4g} ± {t2[name]['stderr_colored']:.2g} {unit} "
            f"from {start[name]:.4g}"
        )
        if ref and name in ref:
            text += f" (sidecar {ref[name]:g})"
        parts.append(text)
    total = sum(s["iterations"] for s in fit["stages"])
    status = (
        f"converged ({total} iterations over {len(fit['stages'])} stages, "
        f"{fit['iterations']} on the whole record)"
        if fit["converged"]
        else f"did not converge ({fit['iterations']} iterations)"
    )
    held = ident["flights"]["holdout"]
    return (
        f"Identification ({ident['flights']['train']}, start: {ident['start_source']}): "
        + "; ".join(parts)
        + f"; {status}"
        + (f"; {held} is predicted." if held else "; no holdout flight.")
    )


def _reproduce(rep: Report, settings: BuildSettings, timings: dict, cached: dict):
    versions = _versions()
    rep.section(
        "How to reproduce",
        "On a machine with Python 3.11 and pip, from a checkout of the repository:",
    )
    src = settings.sources
    this = " ".join(
        [".venv/bin/python -m pendctl.report"]
        + ([src.flight] if src.flight else [])
        + (["--holdout", src.holdout] if src.holdout else [])
        + (["--params", src.start] if src.start != "database" else [])
        + (["--fast"] if settings.fast else [])
        + ["--out reports"]
    )
    make = (
        "make reports     # creates .venv, installs pendctl, builds this report in reports/\n"
        if src.demo
        else "make reports FLIGHT=... HOLDOUT=... PARAMS=...   # this report, from a fresh clone\n"
    )
    rep.code(
        make + "make test        # style checks and the test suite\n\n"
        "# this build by hand, the default one, a quick one, or from scratch:\n"
        + this
        + "\n.venv/bin/python -m pendctl.report --out reports\n"
        ".venv/bin/python -m pendctl.report --out /tmp/quick --fast\n"
        ".venv/bin/python -m pendctl.report --out reports --no-cache\n\n"
        "# the console examples (each runs in seconds)\n"
        ".venv/bin/python examples/simulate.py\n"
        ".venv/bin/python examples/identify.py\n"
        ".venv/bin/python examples/analyze.py\n"
        ".venv/bin/python examples/diagnose.py"
    )
    rep.paragraph(
        "Results are cached in reports/.cache, keyed by the parameters, the build options, "
        "the package versions below and the source of every pendctl module each result "
        "depends on; a re-run with unchanged inputs reuses them (delete the folder or pass "
        "--no-cache to recompute). The synthetic flights and the sealed diagnosis case are "
        "seeded, so a rebuild gives the same numbers."
    )
    rep.table(
        [{"package": k, "version": v or "not installed"} for k, v in versions.items()],
        "versions",
        "Versions of this build.",
    )
    rows = [{"step": k, "cached": cached.get(k), "wall time [s]": v} for k, v in timings.items()]
    rep.table(
        rows,
        "build_timings",
        f"Build steps of this run ({'fast' if settings.fast else 'full'} build).",
        "{:.1f}",
    )


def build_report(
    out_dir="reports",
    *,
    flight=None,
    holdout=None,
    start: str = "database",
    fast: bool = False,
    use_cache: bool = True,
    pdf: bool = True,
    progress: bool = True,
) -> BuildResult:
    """Compute everything and write the report (HTML, PDF, figures, tables, JSON).

    Parameters
    ----------
    out_dir : path
        Output folder (created); ``figures/`` and ``tables/`` in it are rewritten.
    flight, holdout : path, optional
        Training and holdout flight CSVs (docs/flight-data.md); without ``flight`` the
        report is built on the synthetic CDT 3-11 and CDT 3-12 stand-ins. Without
        ``holdout`` the prediction and the diagnosis of the flight say so.
    start : str
        Start of the identification: ``"database"`` (Eqs. 5-6 fitted to the aerodynamic
        database, the default), a preset name or a parameter TOML
        (:mod:`pendctl.report.inputs`).
    fast : bool
        Smaller problems (see :class:`~pendctl.report.context.BuildSettings`); every
        figure and table is still written.
    use_cache : bool
        Read cached results (they are written either way).
    pdf : bool
        Also write the PDF.
    progress : bool
        Progress bars (tqdm) on stderr when it is a terminal, progress lines otherwise.

    Returns
    -------
    BuildResult

    Raises
    ------
    ValueError
        A missing or unreadable flight, a bad start (before anything is computed).
    """
    sources = ReportInputs(
        flight=None if flight is None else str(flight),
        holdout=None if holdout is None else str(holdout),
        start=str(start),
    )
    settings = BuildSettings(fast=bool(fast), sources=sources)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    math_cache = disk_cache(out / ".cache" / "math") if use_cache else contextlib.nullcontext()
    with math_cache:
        return _build(out, settings, use_cache=use_cache, pdf=pdf, progress=progress)


def _build(out: Path, settings: BuildSettings, *, use_cache, pdf, progress) -> BuildResult:
    wall0 = time.perf_counter()
    fast = settings.fast
    cache = ResultCache(out / ".cache", enabled=use_cache)
    steps = len(SECTIONS) + (4 if pdf else 3)
    bar = _Progress(steps, enabled=progress)
    ctx = BuildContext(settings, cache, log=bar.detail, warn=bar.warn)
    numbers, timings, cached = {}, {}, {}
    start = bar.start("flights and identification")
    # Every section shows or analyses the identified parameters: they enter every key.
    identified = ctx.params.to_dict()
    timings["identification"] = bar.done(start, ctx.cached_results.get("identification", False))
    for sub in ("figures", "tables"):  # exactly this build's files, nothing left from before
        shutil.rmtree(out / sub, ignore_errors=True)
    rep = Report(
        out,
        TITLE,
        "Reproduction of the paper's figures and tables with pendctl, "
        "with the diagnosis and the errata" + (" (fast build)" if fast else ""),
    )
    rep.figure_dpi = settings.figure_dpi
    report_files = _report_sources()
    inputs = {**settings.inputs(), "identified": identified}
    for section in SECTIONS:
        start = bar.start(section.title)
        tag = f"{section.name}-fast" if fast else section.name
        key = cache.key(f"section-{tag}", inputs, section.modules, files=report_files)
        entry = cache.load_section(tag, key, out, note=bar.warn)
        if entry is not None:
            rep.extend(entry["blocks"])
            numbers[section.name] = entry["numbers"]
            cached[section.name] = True
        else:
            first = len(rep.blocks)
            numbers[section.name] = json_safe(section.write(rep, ctx))
            cache.store_section(tag, key, rep.blocks[first:], numbers[section.name], out)
            cached[section.name] = False
        timings[section.name] = bar.done(start, cached[section.name])

    start = bar.start("summary, reproduction notes, HTML")
    rep.blocks[0:0] = _summary(rep, numbers, ctx)
    _reproduce(rep, settings, dict(timings), cached)
    html_path = rep.write(REPORT_NAME)
    timings["html"] = bar.done(start)
    pdf_path = None
    if pdf:
        start = bar.start("PDF")
        pdf_path = rep.write_pdf(REPORT_NAME)
        timings["pdf"] = bar.done(start)
    json_path = out / f"{REPORT_NAME}.json"
    start = bar.start("numbers (JSON)")
    wall = time.perf_counter() - wall0
    summary = {
        "settings": {
            "fast": settings.fast,
            "preset": settings.start.name,
            "start": settings.sources.start,
            "flight": settings.sources.flight,
            "holdout": settings.sources.holdout,
        },
        "versions": _versions(),
        "sections": numbers,
        "cached": cached,
        "timings_s": timings,
        "wall_time_s": wall,
    }
    atomic_write_text(json_path, dumps(summary, indent=1, nonfinite="null"))
    bar.done(start)
    bar.close()
    if progress:
        print(f"report: {html_path} ({wall:.1f} s)", file=sys.stderr, flush=True)
    return BuildResult(
        html_path=html_path,
        pdf_path=pdf_path,
        json_path=json_path,
        figures=dict(rep.figures),
        tables=dict(rep.tables),
        numbers=numbers,
        timings_s=timings,
        cached=cached,
        wall_time_s=wall,
    )
