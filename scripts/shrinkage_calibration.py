"""Predicted vs realised holdout shrinkage of the diagnosis on sealed gapbench cases.

For each (effect, seed) a sealed case (:func:`pendctl.gapbench.cases.make_case`) is
diagnosed with the aerodynamic database prior, and one line of JSON is appended to the
output file: the verdict, its training shrinkage (the old predictor), the predicted
holdout shrinkage of :mod:`pendctl.diagnosis.prediction` with its band, the realised
holdout shrinkage and the wall time. ``--summary`` prints the table and the median
|predicted - realised| of both predictors over the cases whose verdict is the true effect
or another in-library effect (docs/diagnosis.md, "Predicted holdout shrinkage").

    python scripts/shrinkage_calibration.py out.jsonl density_altitude:1 capsule_drag:2
    python scripts/shrinkage_calibration.py out.jsonl --summary
"""

import json
import sys
import time

import numpy as np


def run(out, specs, duration_s=300.0, magnitude=0.7):
    import pendctl.diagnosis.engine as engine
    from pendctl.diagnosis import diagnose
    from pendctl.gapbench.bench import population_prior
    from pendctl.gapbench.cases import make_case

    spent = []
    predict = engine.predict_shrinkage

    def timed(*args, **kwargs):  # the prediction's share of the wall time
        t = time.perf_counter()
        try:
            return predict(*args, **kwargs)
        finally:
            spent.append(time.perf_counter() - t)

    engine.predict_shrinkage = timed
    for spec in specs:
        spent.clear()
        effect, seed = spec.split(":")
        case = make_case(effect, magnitude, int(seed), duration_s, duration_s)
        t0 = time.perf_counter()
        d = diagnose(case.train, case.holdout, prior=population_prior(), progress=False)
        v = d.verdict
        best = next((c for c in d.ranking if c.effect == v["effect"]), None)
        row = {
            "effect": effect,
            "seed": int(seed),
            "verdict": v["effect"],
            "train": best.shrink_train_pct if best else None,
            "predicted": v.get("predicted_shrink_holdout_pct"),
            "band": v.get("predicted_shrink_holdout_band_pct"),
            "realised": v["shrink_holdout_pct"],
            "reason": v.get("prediction_reason", ""),
            "seconds": time.perf_counter() - t0,
            "prediction_seconds": sum(spent),
        }
        with open(out, "a") as f:
            f.write(json.dumps(row) + "\n")
        print(row, flush=True)


def summary(out):
    from pendctl.gapbench.effects import LIBRARY_EFFECTS

    rows = [json.loads(line) for line in open(out)]
    print("| effect | seed | verdict | train % | predicted % | band % | realised % |")
    print("|---|---|---|---|---|---|---|")
    err_old, err_new, err_mix, inside, share = [], [], [], [], []
    for r in rows:
        band = "-" if r["band"] is None else f"{r['band'][0]:.1f} .. {r['band'][1]:.1f}"
        pred = "-" if r["predicted"] is None else f"{r['predicted']:.1f}"
        train = "-" if r["train"] is None else f"{r['train']:.1f}"
        print(
            f"| {r['effect']} | {r['seed']} | {r['verdict']} | {train} | {pred} | {band} | "
            f"{r['realised']:.1f} |"
        )
        if r["verdict"] in LIBRARY_EFFECTS and r["predicted"] is not None:
            err_old.append(abs(r["train"] - r["realised"]))
            err_new.append(abs(r["predicted"] - r["realised"]))
            # A combination: the mean of the two.
            err_mix.append(abs(0.5 * (r["train"] + r["predicted"]) - r["realised"]))
            inside.append(r["band"][0] <= r["realised"] <= r["band"][1])
            share.append(r["prediction_seconds"] / r["seconds"])
    print(
        f"\n{len(err_new)} cases with an in-library verdict: median |train - realised| "
        f"{np.median(err_old):.1f} points, median |predicted - realised| "
        f"{np.median(err_new):.1f} points, median |mean of both - realised| "
        f"{np.median(err_mix):.1f} points; realised within the band {np.mean(inside):.0%}; "
        f"prediction {100 * np.median(share):.0f} % of the wall time (median; "
        f"{100 * min(share):.0f}-{100 * max(share):.0f} %)"
    )


if __name__ == "__main__":
    if "--summary" in sys.argv:
        summary(sys.argv[1])
    else:
        run(sys.argv[1], sys.argv[2:])
