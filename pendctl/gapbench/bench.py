"""The blind benchmark of the gap diagnosis (``pendctl gapbench``, ``make gapbench``).

Sealed cases come from the truth simulator (:mod:`pendctl.gapbench.truth`): one hidden
effect each at a randomised magnitude, winds and seeds, plus no-effect cases, cases
with effects outside the candidate library and the ``out_of_plane`` group (flights of
the 3-D model, coning onset and precessing plane, seen in the recorded plane).
:func:`run_gapbench` hands only the flights to :func:`pendctl.diagnosis.diagnose` and
keeps the answers to score it afterwards:

- confusion matrix (true effect x verdict), top-1 and top-2 accuracy on in-library cases
  (top-2: the true effect is the verdict, in its indistinguishable set, or second);
- false-alarm rate: no-effect cases given any verdict other than ``none``;
- the share of out-of-library cases called ``unexplained``;
- top-1 on the ``out_of_plane`` group, reported apart from the planar in-library cases;
- predicted vs realised (holdout) shrinkage of the verdict's effect: the training
  shrinkage and the prediction from the training flight alone
  (:mod:`pendctl.diagnosis.prediction`), with the calibration of the latter
  (``shrinkage_calibration``: over the cases whose verdict is an in-library effect).

Prior knowledge: by default the diagnosis is given the aerodynamic database the sealed
vehicles come from (:func:`population_prior`: ``cdt311``, each parameter with the standard
deviation of the uniform +/- ``VEHICLE_SPREAD`` draw of :func:`~.cases.make_case`), as a
flight-test engineer has a wind-tunnel database; ``prior=None`` runs on the flights alone.
It says nothing about the effect, its magnitude or the particular vehicle.

Magnitudes are drawn uniformly from ``magnitude_range`` (default 0.3-1.0 of each effect's
documented range: below that most effects are within the noise, which the no-effect
cases already test).

Randomised cases (``sealed_cases(randomised=True)``, ``pendctl gapbench --randomised``)
draw per case every free choice a real flight makes (:func:`~.design.random_design`):
vehicle (``cdt311`` or ``three_chute``) with its parameters within +/- 20 %, sampling
10-50 Hz, record lengths 120-900 s, noise spectrum and correlation time, gust spectrum;
the list adds a group of pairs (two library effects at once). The diagnosis is then
told what a user knows: the vehicle's masses and lengths (``params``), and with the
database prior that vehicle's database at the design's spread. The scores are reported
per group and, for the single in-library and no-effect cases, per design choice.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..core.progress import Progress, check_progress
from ..diagnosis.api import diagnose
from ..diagnosis.parachute import aerodynamic_prior
from ..params import preset
from .cases import VEHICLE_SPREAD, make_case
from .design import CaseDesign, random_design
from .effects import LIBRARY_EFFECTS, OUT_OF_LIBRARY_EFFECTS, OUT_OF_PLANE_EFFECTS
from .store import CaseStore

__all__ = [
    "BenchCase",
    "ENGINES",
    "GapBenchInterrupted",
    "GapBenchResult",
    "case_options",
    "sealed_cases",
    "population_prior",
    "run_gapbench",
    "shrinkage_calibration",
]


def population_prior(vehicle: str = "cdt311", spread: float = VEHICLE_SPREAD) -> dict:
    """The sealed vehicles' aerodynamic database: the preset ``vehicle`` with the standard
    deviation of the uniform +/- ``spread`` draw (spread / sqrt(3), 5.8 % by default) on
    each parameter."""
    return aerodynamic_prior(preset(vehicle), sd_pct=100.0 * spread / math.sqrt(3.0))


@dataclass(frozen=True)
class BenchCase:
    """One sealed case of the list: the answer (effect and magnitude, a pair of each for
    two effects at once), the seed everything else follows from, and the design (None:
    the default ``cdt311`` case at 10 Hz)."""

    effect: str | None
    magnitude: float | tuple
    seed: int
    design: CaseDesign | None = None

    @property
    def group(self) -> str:
        """``single``, ``pair``, ``none``, ``out_of_library`` or ``out_of_plane``."""
        if self.effect is None or self.effect == "none":
            return "none"
        if "+" in self.effect:
            return "pair"
        if self.effect in OUT_OF_LIBRARY_EFFECTS:
            return "out_of_library"
        if self.effect in OUT_OF_PLANE_EFFECTS:
            return "out_of_plane"
        return "single"


def sealed_cases(n_cases: int = 60, seed: int = 2026, magnitude_range=(0.3, 1.0), n_none=None,
                 n_out=None, n_out_of_plane=None, n_pairs=None,
                 randomised: bool = False) -> list:  # fmt: skip
    """The case list: in-library effects in turn, no-effect and out-of-library cases mixed in,
    then the ``out_of_plane`` group, then (randomised lists) the pairs.

    With the defaults, 60 cases = 4 per library effect (44), 10 no-effect, 6 out-of-library,
    followed by 6 ``out_of_plane`` cases (``n_out_of_plane``, default a tenth of
    ``n_cases``), drawn from a stream of their own so that the first ``n_cases`` are the
    same with or without them.

    With ``randomised``, every case carries a :func:`~.design.random_design` (a stream of
    its own), and ``n_pairs`` (default a sixth of ``n_cases``; 0 otherwise) cases of two
    distinct library effects at once follow, from another stream.
    """
    rng = np.random.default_rng(seed)
    n_none = max(1, round(n_cases / 6)) if n_none is None else n_none
    n_out = max(1, round(n_cases / 10)) if n_out is None else n_out
    n_in = n_cases - n_none - n_out
    effects = [LIBRARY_EFFECTS[i % len(LIBRARY_EFFECTS)] for i in range(n_in)]
    effects += [None] * n_none
    effects += [OUT_OF_LIBRARY_EFFECTS[i % len(OUT_OF_LIBRARY_EFFECTS)] for i in range(n_out)]
    seeds = rng.integers(1, 2**31 - 1, len(effects))
    mags = rng.uniform(*magnitude_range, len(effects))
    order = rng.permutation(len(effects))
    cases = [
        BenchCase(effects[i], 0.0 if effects[i] is None else float(mags[i]), int(seeds[i]))
        for i in order
    ]
    n_oop = max(1, round(n_cases / 10)) if n_out_of_plane is None else n_out_of_plane
    rng_oop = np.random.default_rng([seed, 1])
    oop_seeds = rng_oop.integers(1, 2**31 - 1, n_oop)
    oop_mags = rng_oop.uniform(*magnitude_range, n_oop)
    cases += [
        BenchCase(OUT_OF_PLANE_EFFECTS[i % len(OUT_OF_PLANE_EFFECTS)], float(m), int(s))
        for i, (m, s) in enumerate(zip(oop_mags, oop_seeds, strict=True))
    ]
    n_pairs = (round(n_cases / 6) if randomised else 0) if n_pairs is None else n_pairs
    rng_pairs = np.random.default_rng([seed, 3])
    for _ in range(n_pairs):
        a, b = rng_pairs.choice(len(LIBRARY_EFFECTS), 2, replace=False)
        mags = tuple(float(m) for m in rng_pairs.uniform(*magnitude_range, 2))
        pair = f"{LIBRARY_EFFECTS[a]}+{LIBRARY_EFFECTS[b]}"
        cases.append(BenchCase(pair, mags, int(rng_pairs.integers(1, 2**31 - 1))))
    if randomised:
        rng_design = np.random.default_rng([seed, 2])
        cases = [replace(c, design=random_design(rng_design)) for c in cases]
    return cases


#: Scoring groups of the cases (:attr:`BenchCase.group`).
GROUPS = ("single", "pair", "none", "out_of_library", "out_of_plane")
#: Design choices the scores are broken down by (:meth:`~.design.CaseDesign.summary`).
_DESIGN_AXES = ("vehicle", "sample_rate_hz", "noise_spectrum", "gust_spectrum")
_NO_PRIOR = "none (the flights alone)"


@dataclass
class GapBenchResult:
    cases: list
    verdicts: list
    rows: list = field(default_factory=list)
    #: What the diagnosis was told beyond the flights.
    prior_label: str = _NO_PRIOR
    #: Whether each case's sensor noise figures were told (``sensor_noise=True``).
    noise_figures: bool = False
    #: Where the cases ran: ``{"kind": engine, "workers": n}``.
    engine: dict = field(default_factory=lambda: {"kind": "sequential", "workers": 1})
    #: Cases loaded from a results folder, and cases diagnosed by this call.
    resumed_cases: int = 0
    computed_cases: int = 0
    #: With ``finished_only``: the indices of the cases in ``rows`` (None: every case, in
    #: order), and how many cases of the list are not finished yet.
    case_indices: list | None = None
    missing_cases: int = 0

    def to_pandas(self):
        """One row per case: truth, magnitude, verdict, shrinkages, time."""
        import pandas as pd

        return pd.DataFrame(self.rows)

    def scores(self) -> dict:
        """The scores per group (module notes); a group without cases scores None."""
        group = {g: [r for r in self.rows if case_group(r["truth"]) == g] for g in GROUPS}
        in_lib, none, out = group["single"], group["none"], group["out_of_library"]
        pairs, oop = group["pair"], group["out_of_plane"]
        # A class with no cases has no rate: None (null in the JSON), not NaN.
        return {
            "n_cases": len(self.rows),
            "top1_in_library": _rate([r["verdict"] == r["truth"] for r in in_lib]),
            "top2_in_library": _rate([r["truth"] in r["top2"] for r in in_lib]),
            "false_alarm_rate": _rate([r["verdict"] != "none" for r in none]),
            "out_of_library_unexplained": _rate([r["verdict"] == "unexplained" for r in out]),
            # Both members named: verdict + combined_with, or within the indistinguishable set.
            "pairs_both_named": _rate([_both_named(r) for r in pairs]),
            "out_of_plane_top1": _rate([r["verdict"] == r["truth"] for r in oop]),
            "n_out_of_plane": len(oop),
            "n_per_group": {g: len(rows) for g, rows in group.items()},
            "by_design": _by_design(in_lib, none),
            "shrinkage_calibration": shrinkage_calibration(self.rows),
        }

    def confusion(self):
        truths = sorted({r["truth"] for r in self.rows})
        verdicts = sorted({r["verdict"] for r in self.rows} | set(truths))
        table = {t: dict.fromkeys(verdicts, 0) for t in truths}
        for r in self.rows:
            table[r["truth"]][r["verdict"]] += 1
        return truths, verdicts, table

    def markdown(self) -> str:
        s = self.scores()
        n = s["n_per_group"]
        top1_target = ">= 95 % with the database" if self.prior_label != _NO_PRIOR else ">= 90 %"
        lines = [
            f"cases: {s['n_cases']}"
            + (f" finished, {self.missing_cases} still to diagnose" if self.missing_cases else ""),
            f"prior: {self.prior_label}",
        ]
        if self.noise_figures:
            lines.append("sensor noise figures: each case's, told to the diagnosis")
        lines += [
            f"top-1 accuracy (single in-library effect, {n['single']} cases): "
            f"{_pct(s['top1_in_library'])} (target {top1_target})",
            f"top-2 accuracy (single in-library effect): {_pct(s['top2_in_library'])}",
            f"false alarms (no-effect cases, {n['none']}): {_pct(s['false_alarm_rate'])} "
            "(target <= 5 %)",
            f"out-of-library called unexplained ({n['out_of_library']} cases): "
            f"{_pct(s['out_of_library_unexplained'])} (target >= 90 %)",
            f"out_of_plane group ({s['n_out_of_plane']} cases), top-1: "
            f"{_pct(s['out_of_plane_top1'])} (target >= 80 %)",
        ]
        if s["pairs_both_named"] is not None:
            lines.append(
                f"pairs, both members named ({n['pair']} cases): {_pct(s['pairs_both_named'])} "
                "(target >= 70 %)"
            )
        lines.append(_calibration_line(s["shrinkage_calibration"]))
        lines += _design_lines(s["by_design"])
        lines.append("")
        truths, verdicts, table = self.confusion()
        short = [v[:10] for v in verdicts]
        lines.append("| truth \\ verdict | " + " | ".join(short) + " |")
        lines.append("|---" * (len(verdicts) + 1) + "|")
        for t in truths:
            lines.append(f"| {t} | " + " | ".join(str(table[t][v] or ".") for v in verdicts) + " |")
        lines.append("")
        lines.append(
            "| case | truth | magnitude | verdict | training shrink % | predicted shrink % "
            "| realised shrink % | s |"
        )
        lines.append("|---|---|---|---|---|---|---|---|")
        for i, r in enumerate(self.rows):
            index = i if self.case_indices is None else self.case_indices[i]
            lines.append(
                f"| {index} | {r['truth']} | {_magnitude_text(r['magnitude'])} | {r['verdict']} | "
                f"{r['shrink_train_pct']:.1f} | {_shrink(r.get('shrink_predicted_pct'))} | "
                f"{r['shrink_holdout_pct']:.1f} | "
                f"{r['seconds']:.0f} |"
            )
        return "\n".join(lines)


#: Engines of :func:`run_gapbench` (docs/diagnosis.md, "Blind benchmark on a cluster").
ENGINES = ("sequential", "dask-local", "dask-distributed")


class GapBenchInterrupted(RuntimeError):
    """The Dask scheduler or its workers were lost before every case was diagnosed; with
    a ``results_dir`` the finished cases are kept there and the same call resumes."""


def run_gapbench(
    n_cases=60, seed=2026, duration_s=300.0, progress="auto", cases=None, prior="population",
    randomised=False, *, engine=None, scheduler=None, scheduler_file=None, client=None,
    workers=None, results_dir=None, finished_only=False, **options,
):  # fmt: skip
    """Run the blind benchmark; returns a :class:`GapBenchResult` (see the module notes).

    ``prior`` is ``"population"`` (:func:`population_prior`), None (flights alone) or a
    prior mapping for :func:`~pendctl.diagnosis.diagnose`. ``progress``: a tqdm bar over
    the cases on stderr (``"auto"``, the default: when stderr is a terminal; True always;
    False or None never), or a callable called with one line per case
    (:mod:`pendctl.core.progress`). ``randomised``: the case list of
    ``sealed_cases(randomised=True)`` (ignored with ``cases``). Other keywords go to the
    diagnosis; ``sensor_noise=True`` gives each case its sensors' noise figures.

    Scale-out (docs/diagnosis.md, "Blind benchmark on a cluster"): ``engine`` is
    ``"sequential"`` (the default on one machine: this process, one case after another),
    ``"dask-local"`` (a LocalCluster of ``workers`` single-threaded processes, default one
    per core) or ``"dask-distributed"`` (the default when a ``scheduler`` address, a
    ``scheduler_file`` or a ``client`` is given). Each case is one task, made and
    diagnosed on a worker from its definition; cases depend only on their seeds, so every
    engine gives the same rows (all but the wall-clock ``seconds``). With
    ``results_dir``, each finished case is written there atomically and a later call on
    the same folder computes only the missing cases (:mod:`pendctl.gapbench.store`).
    ``finished_only`` diagnoses nothing: the result scores the cases finished in
    ``results_dir`` so far (``case_indices``, ``missing_cases``), the state of a long run.
    """
    from ..core.distributed import resolve_engine

    check_progress(progress)
    engine = resolve_engine(engine, scheduler, scheduler_file, client, workers,
                            engines=ENGINES, default="sequential")  # fmt: skip
    if workers is not None and engine != "dask-local":
        raise ValueError(f"workers: only used by engine 'dask-local', not {engine!r}")
    if isinstance(prior, str) and prior != "population":
        raise ValueError(f"prior: expected 'population', None or a mapping, got {prior!r}")
    options["prior"] = prior
    cases = sealed_cases(n_cases, seed, randomised=randomised) if cases is None else cases
    result = GapBenchResult(
        cases=cases, verdicts=[], noise_figures=options.get("sensor_noise") is True
    )
    if prior == "population" and any(c.design is not None for c in cases):
        result.prior_label = (
            "aerodynamic database of each case's vehicle, at its design's spread / sqrt(3)"
        )
    elif prior:
        shown = population_prior() if prior == "population" else prior
        result.prior_label = "aerodynamic database " + ", ".join(
            f"{k} {m:.4g} +/- {100 * sd / abs(m):.1f} %" for k, (m, sd) in shown.items()
        )
    store = None if results_dir is None else CaseStore(results_dir, cases, duration_s, options)
    if finished_only and store is None:
        raise ValueError("finished_only: needs the results_dir of a run to report on")
    done = {} if store is None else store.open()
    if finished_only:
        result.case_indices = sorted(done)
        result.rows = [done[i][0] for i in result.case_indices]
        result.verdicts = [done[i][1] for i in result.case_indices]
        result.engine = {"kind": "none", "workers": 0}
        result.resumed_cases, result.missing_cases = len(done), len(cases) - len(done)
        return result
    todo = _spread_over_groups([i for i in range(len(cases)) if i not in done], cases)
    with Progress(len(cases), desc="gapbench", unit="case", progress=progress) as bar:
        for i in sorted(done):  # resumed cases count as done
            row = done[i][0]
            bar.advance(f"[{i + 1}/{len(cases)}] truth {row['truth']} -> {row['verdict']} "
                        f"(resumed from {store.directory})", short="resumed")  # fmt: skip

        def sink(i, answer):
            row, verdict = answer if store is None else store.write(i, *answer)
            done[i] = (row, verdict)
            bar.advance(
                f"[{i + 1}/{len(cases)}] truth {row['truth']} "
                f"({_magnitude_text(cases[i].magnitude)}) -> "
                f"{row['verdict']} in {row['seconds']:.0f} s",
                short=f"{row['truth']} -> {row['verdict']}",
            )

        kind = dict(engine=engine, scheduler=scheduler, scheduler_file=scheduler_file,
                    client=client, workers=workers)  # fmt: skip
        n_workers = _execute(kind, cases, todo, duration_s, options, sink, bar, results_dir)
    result.rows = [done[i][0] for i in range(len(cases))]
    result.verdicts = [done[i][1] for i in range(len(cases))]
    result.engine = {"kind": engine, "workers": int(n_workers)}
    result.resumed_cases, result.computed_cases = len(cases) - len(todo), len(todo)
    return result


def _spread_over_groups(todo: list, cases: list) -> list:
    """The order the cases run in: the groups interleaved in proportion to their sizes,
    so that a run stopped part way (its folder resumes it) holds a share of every group."""
    members = {}
    for i in todo:
        members.setdefault(cases[i].group, []).append(i)
    place = {i: (k + 0.5) / len(m) for m in members.values() for k, i in enumerate(m)}
    return sorted(todo, key=lambda i: (place[i], i))


def _execute(kind, cases, todo, duration_s, options, sink, bar, results_dir) -> int:
    """Diagnose the cases ``todo`` on the engine of ``kind``; returns its worker count."""
    from ..core.distributed import ClusterLost, execute_tasks

    def status(i):
        bar.status(f"truth {cases[i].effect or 'none'} ({_magnitude_text(cases[i].magnitude)})")

    tasks = [(i, (cases[i], duration_s, options)) for i in todo]
    try:
        return execute_tasks(kind, tasks, sink, local=_run_case, remote=_case_task,
                             prefix="pendctl-gapbench", status=status)  # fmt: skip
    except ClusterLost as exc:
        kept = f"; the finished cases are kept in {results_dir}" if results_dir else ""
        raise GapBenchInterrupted(
            f"the Dask cluster was lost after {exc.computed} of {len(todo)} cases ({exc}){kept}"
        ) from exc.__cause__


def _case_task(case, duration_s, options):
    """One case as a Dask task: the compiled kernels and BLAS on one thread each (the
    kernels' numbers do not depend on it, BLAS's do: the sequential engine pins it too)."""
    from ..core.distributed import blas_threads, numba_threads

    with numba_threads(1), blas_threads(1):
        return _run_case(case, duration_s, options)


def case_options(case, sealed, options) -> dict:
    """The diagnosis keywords of one sealed case: ``prior="population"`` becomes the
    database of the case's own vehicle, ``sensor_noise=True`` the noise figures of its
    sensors (:attr:`TruthCase.sensor_noise`), and with a design the user's knowledge of
    the vehicle (its masses and lengths, :attr:`TruthCase.known_params`) goes in as
    ``params``.
    """
    options = {"progress": False, **options}
    if options.get("sensor_noise") is True:
        options["sensor_noise"] = sealed.sensor_noise
    design = case.design
    if options.get("prior") == "population":
        options["prior"] = (
            population_prior()
            if design is None
            else population_prior(design.vehicle, design.aero_spread)
        )
    if design is not None:
        options.setdefault("params", sealed.known_params)
    return options


def _run_case(case, duration_s, options):
    """One sealed case diagnosed blind: its row of the table and the verdict."""
    t0 = time.perf_counter()
    sealed = make_case(
        case.effect, case.magnitude, case.seed, duration_s, duration_s, design=case.design
    )
    # Only the flights go in; the answer stays in `case`. One bar: the cases'.
    d = diagnose(sealed.train, sealed.holdout, **case_options(case, sealed, options))
    v = d.verdict
    top = [c.effect for c in d.ranking if c.supported][:2]
    top2 = set(top) | set(v.get("indistinguishable_from", [])) | {v["effect"]}
    top2 |= set(v.get("indistinguishable", []))
    best = next((c for c in d.ranking if c.effect == v["effect"]), None)
    row = {
        "truth": case.effect or "none",
        "magnitude": case.magnitude,
        "verdict": v["effect"],
        "combined_with": list(v.get("combined_with", [])),
        "indistinguishable": list(v.get("indistinguishable", [])),
        "top2": sorted(top2),
        "shrink_train_pct": best.shrink_train_pct if best else 0.0,
        "shrink_holdout_pct": v["shrink_holdout_pct"],
        # From the training flight alone (pendctl.diagnosis.prediction); None without one.
        "shrink_predicted_pct": v.get("predicted_shrink_holdout_pct"),
        "shrink_predicted_band_pct": v.get("predicted_shrink_holdout_band_pct"),
        "seconds": time.perf_counter() - t0,
        "group": case.group,
        "design": None if case.design is None else sealed.design.summary(),
    }
    return row, v


def case_group(truth: str) -> str:
    """The scoring group of a case's true effect (:attr:`BenchCase.group`)."""
    return BenchCase(truth, 0.0, 0).group


def _by_design(in_lib: list, none: list) -> dict:
    """Top-1 of the single in-library cases and the false-alarm rate of the no-effect
    cases, per value of each design choice (randomised cases only)."""
    out = {}
    for axis in _DESIGN_AXES:
        values = sorted({str(r["design"][axis]) for r in in_lib + none if r.get("design")})
        out[axis] = {
            v: {
                "n_single": len(hits := [r for r in in_lib if _axis(r, axis) == v]),
                "top1": _rate([r["verdict"] == r["truth"] for r in hits]),
                "n_none": len(quiet := [r for r in none if _axis(r, axis) == v]),
                "false_alarm_rate": _rate([r["verdict"] != "none" for r in quiet]),
            }
            for v in values
        }
    return out


def _axis(row, axis):
    return str(row["design"][axis]) if row.get("design") else None


def _design_lines(by_design: dict) -> list:
    lines = []
    for axis, values in by_design.items():
        if values:
            parts = [
                f"{v}: top-1 {_pct(b['top1'])} of {b['n_single']}, "
                f"false alarms {_pct(b['false_alarm_rate'])} of {b['n_none']}"
                for v, b in values.items()
            ]
            lines.append(f"by {axis}: " + "; ".join(parts))
    return lines


def _magnitude_text(magnitude) -> str:
    """A case's magnitude, or a pair's two joined by +, to two decimals."""
    return "+".join(f"{m:.2f}" for m in np.atleast_1d(magnitude))


def shrinkage_calibration(rows) -> dict:
    """Predicted against realised holdout shrinkage over the rows whose verdict is an
    in-library effect and that carry a prediction (``shrink_predicted_pct``).

    Returns ``n``, ``median_abs_error_pts`` (median |predicted - realised|, percentage
    points), ``within_band_share`` (share of realised values inside the predicted band),
    ``bias_pts`` (mean predicted - realised), ``cases`` (the row indices included) and
    ``included`` (which rows count); the numbers are None with no such row.

    >>> rows = [{"verdict": "capsule_drag", "shrink_predicted_pct": p,
    ...          "shrink_predicted_band_pct": [p - 2, p + 2], "shrink_holdout_pct": r}
    ...         for p, r in ((50.0, 53.0), (80.0, 79.0), (20.0, 30.0))]
    >>> s = shrinkage_calibration(rows)
    >>> s["n"], s["median_abs_error_pts"], s["bias_pts"], round(s["within_band_share"], 3)
    (3, 3.0, -4.0, 0.333)
    """
    cases = [
        i for i, r in enumerate(rows)
        if r["verdict"] in LIBRARY_EFFECTS and r.get("shrink_predicted_pct") is not None
    ]  # fmt: skip
    err = np.array([rows[i]["shrink_predicted_pct"] - rows[i]["shrink_holdout_pct"] for i in cases])
    inside = []
    for i in cases:
        band = rows[i].get("shrink_predicted_band_pct")
        inside.append(band is not None and band[0] <= rows[i]["shrink_holdout_pct"] <= band[1])
    return {
        "n": len(cases),
        "median_abs_error_pts": float(np.median(np.abs(err))) if cases else None,
        "within_band_share": _rate(inside),
        "bias_pts": float(np.mean(err)) if cases else None,
        "cases": cases,
        "included": "cases whose verdict is an in-library effect and that carry a prediction",
    }


def _calibration_line(cal) -> str:
    """The markdown line of :func:`shrinkage_calibration`."""
    if not cal["n"]:
        return "shrinkage calibration: n/a (no in-library verdict with a prediction)"
    return (
        f"shrinkage calibration ({cal['n']} cases with an in-library verdict): median "
        f"|predicted - realised| {cal['median_abs_error_pts']:.1f} points (target <= 5 points), "
        f"bias {cal['bias_pts']:+.1f} points, realised within the band "
        f"{_pct(cal['within_band_share'])}"
    )


def _shrink(x) -> str:
    return "-" if x is None else f"{x:.1f}"


def _rate(hits: list) -> float | None:
    return float(np.mean(hits)) if hits else None


def _pct(rate: float | None) -> str:
    return "n/a (no such cases)" if rate is None else f"{100 * rate:.1f} %"


def _both_named(row) -> bool:
    named = {row["verdict"], *row.get("combined_with", []), *row.get("indistinguishable", [])}
    named = {m for e in named for m in e.split("+")}
    return set(row["truth"].split("+")) <= named
