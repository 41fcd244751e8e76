"""The footprint of each sealed effect in the baseline's residual: case against twin.

For the cases of a randomised gapbench results folder, the diagnosis' baseline is fitted
on the case's flights and on its no-effect twin (the same flights without the effect,
:mod:`pendctl.gapbench.twins`), and one line of JSON per case is appended to the output
file: the truth, the folder's verdict, and :func:`~pendctl.gapbench.twins.twin_gaps`
(the footprint SNR of the effect in the training residual, the gaps, the prior
chi-squares). Cases already in the output are skipped, so a stopped run resumes.
``--summary`` prints the table per effect: how many cases leave a footprint within the
diagnosis' reach (SNR above 4) and how many of those and of the others it named.

    python scripts/twin_gaps.py RESULTS_DIR out.jsonl --cases 96 [--no-prior]
    python scripts/twin_gaps.py RESULTS_DIR out.jsonl --summary
"""

import argparse
import json
from pathlib import Path

import numpy as np

#: A footprint below this SNR is out of the diagnosis' reach by its own rule: naming a
#: candidate of one extra parameter needs a training Delta BIC below -10, a chi-square
#: gain of 10 + ln(n) ~ 16, i.e. an SNR of about 4 (pendctl.gapbench.twins).
REACH_SNR = 4.0


def run(results_dir, out, n_cases, prior, groups):
    from pendctl.core.distributed import blas_threads, numba_threads
    from pendctl.gapbench.bench import sealed_cases
    from pendctl.gapbench.store import CaseStore
    from pendctl.gapbench.twins import twin_gaps

    cases = sealed_cases(n_cases, randomised=True)
    done = CaseStore(results_dir, cases, 300.0, {"prior": prior}).open()
    seen = {row["index"] for row in _rows(out)}
    for i in sorted(done):
        row, verdict = done[i]
        if i in seen or row["group"] not in groups:
            continue
        with numba_threads(1), blas_threads(1):  # as the benchmark ran its cases
            found = twin_gaps(cases[i], prior=prior)
        line = {"index": i, "group": row["group"], "truth": row["truth"],
                "magnitude": row["magnitude"], "verdict": row["verdict"], **found}  # fmt: skip
        with open(out, "a") as f:
            f.write(json.dumps(line) + "\n")
        print(f"[{i}] {row['truth']} -> {row['verdict']}: footprint SNR "
              f"{found['footprint_snr']:.1f}", flush=True)  # fmt: skip


def _rows(out):
    path = Path(out)
    if not path.exists():
        return []
    return [json.loads(text) for text in path.read_text().splitlines() if text.strip()]


def summary(out) -> str:
    rows = _rows(out)
    lines = [
        f"| effect | cases | footprint SNR (min-max) | SNR > {REACH_SNR:g} | named, of those "
        "| named, the others |",
        "|---|---|---|---|---|---|",
    ]
    for effect in sorted({r["truth"] for r in rows}):
        mine = [r for r in rows if r["truth"] == effect]
        snr = np.array([r["footprint_snr"] for r in mine])
        reach = snr > REACH_SNR
        named = np.array([_named(r) for r in mine])
        lines.append(
            f"| {effect} | {len(mine)} | {snr.min():.1f}-{snr.max():.1f} | {reach.sum()} | "
            f"{named[reach].sum()}/{reach.sum()} | {named[~reach].sum()}/{(~reach).sum()} |"
        )
    return "\n".join(lines)


def _named(row) -> bool:
    """The verdict the benchmark scores as right for the row's group."""
    if row["group"] == "out_of_library":
        return row["verdict"] == "unexplained"
    return row["verdict"] == row["truth"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results_dir")
    ap.add_argument("out")
    ap.add_argument("--cases", type=int, default=96, help="as given to gapbench --randomised")
    ap.add_argument("--no-prior", action="store_true", help="the folder of a --no-prior run")
    ap.add_argument("--groups", default="single,out_of_library")
    ap.add_argument("--summary", action="store_true")
    args = ap.parse_args(argv)
    if args.summary:
        print(summary(args.out))
        return
    prior = None if args.no_prior else "population"
    run(args.results_dir, args.out, args.cases, prior, set(args.groups.split(",")))


if __name__ == "__main__":
    main()
