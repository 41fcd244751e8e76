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
- predicted (training) vs realised (holdout) shrinkage of the verdict's effect.

Prior knowledge: by default the diagnosis is given the aerodynamic database the sealed
vehicles come from (:func:`population_prior`: ``cdt311``, each parameter with the standard
deviation of the uniform +/- ``VEHICLE_SPREAD`` draw of :func:`~.cases.make_case`), as a
flight-test engineer has a wind-tunnel database; ``prior=None`` runs on the flights alone.
It says nothing about the effect, its magnitude or the particular vehicle.

Magnitudes are drawn uniformly from ``magnitude_range`` (default 0.3-1.0 of each effect's
documented range: below that most effects are within the noise, which the no-effect
cases already test).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..core.progress import Progress, check_progress
from ..diagnosis.api import diagnose
from ..diagnosis.parachute import aerodynamic_prior
from ..params import preset
from .cases import VEHICLE_SPREAD, make_case
from .effects import LIBRARY_EFFECTS, OUT_OF_LIBRARY_EFFECTS, OUT_OF_PLANE_EFFECTS
from .store import CaseStore

__all__ = [
    "BenchCase",
    "ENGINES",
    "GapBenchInterrupted",
    "GapBenchResult",
    "sealed_cases",
    "population_prior",
    "run_gapbench",
]


def population_prior() -> dict:
    """The sealed vehicles' aerodynamic database: ``cdt311`` with the standard deviation
    of the uniform +/- VEHICLE_SPREAD draw (spread / sqrt(3), 5.8 %) on each parameter."""
    return aerodynamic_prior(preset("cdt311"), sd_pct=100.0 * VEHICLE_SPREAD / math.sqrt(3.0))


@dataclass(frozen=True)
class BenchCase:
    effect: str | None
    magnitude: float
    seed: int


def sealed_cases(n_cases: int = 60, seed: int = 2026, magnitude_range=(0.3, 1.0), n_none=None,
                 n_out=None, n_out_of_plane=None) -> list:  # fmt: skip
    """The case list: in-library effects in turn, no-effect and out-of-library cases mixed in,
    then the ``out_of_plane`` group.

    With the defaults, 60 cases = 4 per library effect (44), 10 no-effect, 6 out-of-library,
    followed by 6 ``out_of_plane`` cases (``n_out_of_plane``, default a tenth of
    ``n_cases``), drawn from a stream of their own so that the first ``n_cases`` are the
    same with or without them.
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
    return cases


@dataclass
class GapBenchResult:
    cases: list
    verdicts: list
    rows: list = field(default_factory=list)
    #: What the diagnosis was told beyond the flights.
    prior_label: str = "none (the flights alone)"
    #: Where the cases ran: ``{"kind": engine, "workers": n}``.
    engine: dict = field(default_factory=lambda: {"kind": "sequential", "workers": 1})
    #: Cases loaded from a results folder, and cases diagnosed by this call.
    resumed_cases: int = 0
    computed_cases: int = 0

    def to_pandas(self):
        """One row per case: truth, magnitude, verdict, shrinkages, time."""
        import pandas as pd

        return pd.DataFrame(self.rows)

    def scores(self) -> dict:
        in_lib = [r for r in self.rows if r["truth"] in LIBRARY_EFFECTS]
        none = [r for r in self.rows if r["truth"] == "none"]
        out = [r for r in self.rows if r["truth"] in OUT_OF_LIBRARY_EFFECTS]
        pairs = [r for r in self.rows if "+" in r["truth"]]
        oop = [r for r in self.rows if r["truth"] in OUT_OF_PLANE_EFFECTS]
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
        lines = [
            f"cases: {s['n_cases']}",
            f"prior: {self.prior_label}",
            f"top-1 accuracy (in library): {_pct(s['top1_in_library'])} (target >= 90 %)",
            f"top-2 accuracy (in library): {_pct(s['top2_in_library'])}",
            f"false alarms (no-effect cases): {_pct(s['false_alarm_rate'])} (target <= 10 %)",
            "out-of-library called unexplained: "
            f"{_pct(s['out_of_library_unexplained'])} (target >= 80 %)",
            f"out_of_plane group ({s['n_out_of_plane']} cases), top-1: "
            f"{_pct(s['out_of_plane_top1'])} (target >= 80 %)",
        ]
        if s["pairs_both_named"] is not None:
            lines.append(f"pairs, both members named: {_pct(s['pairs_both_named'])}")
        lines.append("")
        truths, verdicts, table = self.confusion()
        short = [v[:10] for v in verdicts]
        lines.append("| truth \\ verdict | " + " | ".join(short) + " |")
        lines.append("|---" * (len(verdicts) + 1) + "|")
        for t in truths:
            lines.append(f"| {t} | " + " | ".join(str(table[t][v] or ".") for v in verdicts) + " |")
        lines.append("")
        lines.append(
            "| case | truth | magnitude | verdict | predicted shrink % | realised shrink % | s |"
        )
        lines.append("|---|---|---|---|---|---|---|")
        for i, r in enumerate(self.rows):
            lines.append(
                f"| {i} | {r['truth']} | {r['magnitude']:.2f} | {r['verdict']} | "
                f"{r['shrink_train_pct']:.1f} | {r['shrink_holdout_pct']:.1f} | "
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
    *, engine=None, scheduler=None, scheduler_file=None, client=None, workers=None,
    results_dir=None, **options,
):  # fmt: skip
    """Run the blind benchmark; returns a :class:`GapBenchResult` (see the module notes).

    ``prior`` is ``"population"`` (:func:`population_prior`), None (flights alone) or a
    prior mapping for :func:`~pendctl.diagnosis.diagnose`. ``progress``: a tqdm bar over
    the cases on stderr (``"auto"``, the default: when stderr is a terminal; True always;
    False or None never), or a callable called with one line per case
    (:mod:`pendctl.core.progress`). Other keywords go to the diagnosis.

    Scale-out (docs/diagnosis.md, "Blind benchmark on a cluster"): ``engine`` is
    ``"sequential"`` (the default on one machine: this process, one case after another),
    ``"dask-local"`` (a LocalCluster of ``workers`` single-threaded processes, default one
    per core) or ``"dask-distributed"`` (the default when a ``scheduler`` address, a
    ``scheduler_file`` or a ``client`` is given). Each case is one task, made and
    diagnosed on a worker from its definition; cases depend only on their seeds, so every
    engine gives the same rows (all but the wall-clock ``seconds``). With
    ``results_dir``, each finished case is written there atomically and a later call on
    the same folder computes only the missing cases (:mod:`pendctl.gapbench.store`).
    """
    from ..core.distributed import resolve_engine

    check_progress(progress)
    engine = resolve_engine(engine, scheduler, scheduler_file, client, workers,
                            engines=ENGINES, default="sequential")  # fmt: skip
    if workers is not None and engine != "dask-local":
        raise ValueError(f"workers: only used by engine 'dask-local', not {engine!r}")
    if isinstance(prior, str):
        if prior != "population":
            raise ValueError(f"prior: expected 'population', None or a mapping, got {prior!r}")
        prior = population_prior()
    options["prior"] = prior
    cases = sealed_cases(n_cases, seed) if cases is None else cases
    result = GapBenchResult(cases=cases, verdicts=[])
    if prior:
        result.prior_label = "aerodynamic database " + ", ".join(
            f"{k} {m:.4g} +/- {100 * sd / abs(m):.1f} %" for k, (m, sd) in prior.items()
        )
    store = None if results_dir is None else CaseStore(results_dir, cases, duration_s, options)
    done = {} if store is None else store.open()
    todo = [i for i in range(len(cases)) if i not in done]
    with Progress(len(cases), desc="gapbench", unit="case", progress=progress) as bar:
        for i in sorted(done):  # resumed cases count as done
            row = done[i][0]
            bar.advance(f"[{i + 1}/{len(cases)}] truth {row['truth']} -> {row['verdict']} "
                        f"(resumed from {store.directory})", short="resumed")  # fmt: skip

        def sink(i, answer):
            row, verdict = answer if store is None else store.write(i, *answer)
            done[i] = (row, verdict)
            bar.advance(
                f"[{i + 1}/{len(cases)}] truth {row['truth']} ({cases[i].magnitude:.2f}) -> "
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


def _execute(kind, cases, todo, duration_s, options, sink, bar, results_dir) -> int:
    """Diagnose the cases ``todo`` on the engine of ``kind``; returns its worker count."""
    from ..core.distributed import blas_threads, dask_client, lost_errors, run_tasks

    engine = kind["engine"]
    if engine == "sequential":
        for i in todo:
            bar.status(f"truth {cases[i].effect or 'none'} ({cases[i].magnitude:.2f})")
            with blas_threads(1):  # as in a task: BLAS's last bits depend on its threads
                answer = _run_case(cases[i], duration_s, options)
            sink(i, answer)
        return 1
    lost = lost_errors()
    computed = [0]

    def counted(i, answer):
        sink(i, answer)
        computed[0] += 1

    try:
        with dask_client(engine, kind["scheduler"], kind["workers"], kind["client"],
                         kind["scheduler_file"]) as (client, n_workers):  # fmt: skip
            if todo:
                tasks = [(i, (cases[i], duration_s, options)) for i in todo]
                run_tasks(client, _case_task, tasks, counted, prefix="pendctl-gapbench")
    except lost as exc:
        kept = f"; the finished cases are kept in {results_dir}" if results_dir else ""
        raise GapBenchInterrupted(
            f"the Dask cluster was lost after {computed[0]} of {len(todo)} cases "
            f"({type(exc).__name__}: {exc}){kept}"
        ) from exc
    return n_workers


def _case_task(case, duration_s, options):
    """One case as a Dask task: the compiled kernels and BLAS on one thread each (the
    kernels' numbers do not depend on it, BLAS's do: the sequential engine pins it too)."""
    from ..core.distributed import blas_threads, numba_threads

    with numba_threads(1), blas_threads(1):
        return _run_case(case, duration_s, options)


def _run_case(case, duration_s, options):
    """One sealed case diagnosed blind: its row of the table and the verdict."""
    t0 = time.perf_counter()
    sealed = make_case(case.effect, case.magnitude, case.seed, duration_s, duration_s)
    # Only the flights go in; the answer stays in `case`. One bar: the cases'.
    d = diagnose(sealed.train, sealed.holdout, **{"progress": False, **options})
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
        "seconds": time.perf_counter() - t0,
    }
    return row, v


def _rate(hits: list) -> float | None:
    return float(np.mean(hits)) if hits else None


def _pct(rate: float | None) -> str:
    return "n/a (no such cases)" if rate is None else f"{100 * rate:.1f} %"


def _both_named(row) -> bool:
    named = {row["verdict"], *row.get("combined_with", []), *row.get("indistinguishable", [])}
    named = {m for e in named for m in e.split("+")}
    return set(row["truth"].split("+")) <= named
