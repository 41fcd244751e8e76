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

__all__ = [
    "BenchCase",
    "GapBenchResult",
    "sealed_cases",
    "population_prior",
    "run_gapbench",
    "shrinkage_calibration",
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
        lines.append(_calibration_line(s["shrinkage_calibration"]))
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
            lines.append(
                f"| {i} | {r['truth']} | {r['magnitude']:.2f} | {r['verdict']} | "
                f"{r['shrink_train_pct']:.1f} | {_shrink(r.get('shrink_predicted_pct'))} | "
                f"{r['shrink_holdout_pct']:.1f} | "
                f"{r['seconds']:.0f} |"
            )
        return "\n".join(lines)


def run_gapbench(
    n_cases=60, seed=2026, duration_s=300.0, progress="auto", cases=None, prior="population",
    **options,
):  # fmt: skip
    """Run the blind benchmark; returns a :class:`GapBenchResult` (see the module notes).

    ``prior`` is ``"population"`` (:func:`population_prior`), None (flights alone) or a
    prior mapping for :func:`~pendctl.diagnosis.diagnose`. ``progress``: a tqdm bar over
    the cases on stderr (``"auto"``, the default: when stderr is a terminal; True always;
    False or None never), or a callable called with one line per case
    (:mod:`pendctl.core.progress`).
    """
    check_progress(progress)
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
    with Progress(len(cases), desc="gapbench", unit="case", progress=progress) as bar:
        for i, case in enumerate(cases):
            bar.status(f"truth {case.effect or 'none'} ({case.magnitude:.2f})")
            row, verdict = _run_case(case, duration_s, options)
            result.verdicts.append(verdict)
            result.rows.append(row)
            bar.advance(
                f"[{i + 1}/{len(cases)}] truth {row['truth']} ({case.magnitude:.2f}) -> "
                f"{row['verdict']} in {row['seconds']:.0f} s",
                short=f"{row['truth']} -> {row['verdict']}",
            )
    return result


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
        # From the training flight alone (pendctl.diagnosis.prediction); None without one.
        "shrink_predicted_pct": v.get("predicted_shrink_holdout_pct"),
        "shrink_predicted_band_pct": v.get("predicted_shrink_holdout_band_pct"),
        "seconds": time.perf_counter() - t0,
    }
    return row, v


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
