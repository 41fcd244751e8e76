"""Diagnose the MultiArm single-pendulum record and print the results as Markdown tables.

Training records: identification_1-4; holdout: validation_1-2 (the authors' split). The
tables give the baseline gap with the published and with refitted parameters, where the
gap lies (pieces, amplitude bands, decay law), which effect the engine names (ranking
with Delta BIC and shrinkage) and the holdout gap once it is added.

Usage::

    python scripts/multiarm_table.py [--data DIR] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from pendctl.diagnosis import diagnose
from pendctl.diagnosis.pendulum import PendulumFamily, loss_per_cycle_from_rest, simulate_pendulum
from pendctl.flightdata import read_flight

DEFAULT_DATA = (
    Path(__file__).resolve().parents[1].parent / "shared" / "data" / "multiarm-single-pendulum"
)
TRAIN = [f"identification_{i}" for i in range(1, 5)]
HOLDOUT = ["validation_1", "validation_2"]


def _fmt(x, spec=".4f"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return format(x, spec)


def _rms(v):
    return float(np.sqrt(np.mean(np.square(v))))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="MultiArm data folder")
    parser.add_argument("--json", type=Path, help="also write the diagnosis JSON here")
    args = parser.parse_args(argv)

    train = [read_flight(args.data / f"{n}.csv", kind="pendulum") for n in TRAIN]
    holdout = [read_flight(args.data / f"{n}.csv", kind="pendulum") for n in HOLDOUT]
    derived = json.loads((args.data / "published_parameters.json").read_text())["derived"]
    published = {
        "omega0_rad_s": derived["omega0_rad_per_s"],
        "c_per_s": derived["c_viscous_per_s"],
    }

    t0 = time.perf_counter()
    result = diagnose(
        train, holdout, model="pendulum", progress=lambda m: print(f"  {m}", file=sys.stderr)
    )
    elapsed = time.perf_counter() - t0
    if args.json:
        args.json.write_text(json.dumps(result.to_dict(), indent=2) + "\n")

    fam = PendulumFamily()
    fam.check_records(train, holdout)
    context = train + holdout  # both sides simulated with the same numerical settings
    num = fam.numerics(context)
    pub_train, pprob_t, pfit_t = fam.score_fixed(train, published, context=context)
    pub_hold, pprob_h, pfit_h = fam.score_fixed(holdout, published, context=context)
    base = result.baseline
    refit = base["parameters"]
    verdict = result.verdict
    best = result.ranking[0] if result.ranking and result.ranking[0].supported else None

    # The verdict model, refitted on the training pieces (its omega0 and c included).
    after = {}
    if best is not None:
        prob = fam.problem(train, effect=best.effect, context=context)
        fit = prob.fit(**fam.estimator_settings)
        model_params = prob.decode(fit.parameters)
        gap_after_hold, hprob, hfit = fam.score_fixed(
            holdout, model_params, effect=best.effect, context=context
        )
        for side, p, f in (("train", prob, fit), ("holdout", hprob, hfit)):
            for sl, rec in zip(p.slices, train if side == "train" else holdout, strict=True):
                after[rec.name] = _rms(f.residuals[sl, 0])
    else:
        model_params = {}

    env = result.localisation["decay_envelope"]
    pieces = {p["record"]: p for p in env["pieces"]}
    published_pieces = {}
    for recs, p, f in ((train, pprob_t, pfit_t), (holdout, pprob_h, pfit_h)):
        for sl, rec in zip(p.slices, recs, strict=True):
            theta, _ = simulate_pendulum(
                rec.time_s, rec.theta_rad[0], rec.extras["theta_dot_rad_s"][0],
                published["omega0_rad_s"], published["c_per_s"],
            )  # fmt: skip
            published_pieces[rec.name] = (_rms(theta - rec.theta_rad), _rms(f.residuals[sl, 0]))

    out = []
    w = out.append
    w("## MultiArm single pendulum: gap diagnosis (train identification_1-4, holdout "
      "validation_1-2)\n")  # fmt: skip
    w(f"Diagnosis time {elapsed:.1f} s. Gap = root-mean normalised squared output error of "
      f"{' and '.join(num.output_names)} (engine notes); each piece's initial state is "
      "estimated.\n")  # fmt: skip
    w("### Baseline gap\n")
    w("| parameters | omega0 (rad/s) | c (1/s) | gap train | gap holdout |")
    w("|---|---|---|---|---|")
    w(f"| published | {published['omega0_rad_s']:.5f} | {published['c_per_s']:.5f} | "
      f"{pub_train:.4f} | {pub_hold:.4f} |")  # fmt: skip
    w(f"| refitted (viscous baseline) | {refit['omega0_rad_s']:.5f} | {refit['c_per_s']:.5f} | "
      f"{base['gap_train']:.4f} | {base['gap_holdout']:.4f} |")  # fmt: skip
    if best is not None:
        extras = ", ".join(f"{k} {v:.4g}" for k, v in best.parameters.items())
        w2, c2 = model_params["omega0_rad_s"], model_params["c_per_s"]
        w(f"| refitted with {best.effect} ({extras}) | {w2:.5f} | {c2:.5f} | "
          f"{best.gap_train:.4f} | {best.gap_holdout:.4f} |")  # fmt: skip
    w("")

    w("### Where: theta rms residual by piece (rad)\n")
    w("| piece | side | A first -> last (rad) | published, first row | published, IC fitted "
      "| refitted baseline | with the verdict | decay law (p +- se) |")  # fmt: skip
    w("|---|---|---|---|---|---|---|---|")
    for rec in train + holdout:
        p = pieces[rec.name]
        first_row, ic_fit = published_pieces[rec.name]
        law = f"{p.get('law')} ({_fmt(p.get('p'), '.2f')} +- {_fmt(p.get('p_stderr'), '.2f')})"
        w(f"| {rec.name} | {p.get('side')} | {_fmt(p.get('amplitude_first_rad'))} -> "
          f"{_fmt(p.get('amplitude_last_rad'))} | {first_row:.4f} | {ic_fit:.4f} | "
          f"{_fmt(p.get('theta_residual_rms_rad'))} | {_fmt(after.get(rec.name))} | "
          f"{law} |")  # fmt: skip
    w("")

    w("### Where: decay envelope by amplitude band\n")
    w("| A band (rad) | cycles | loss/cycle measured (rad) | refitted baseline | published "
      "| with the verdict | log-dec measured "
      "| baseline theta rms train / holdout (rad) |")  # fmt: skip
    w("|---|---|---|---|---|---|---|---|")
    for b in env["bands"]:
        if not b["cycles"]:
            continue
        a = b["mean_amplitude_rad"]
        pub_loss = loss_per_cycle_from_rest([a], published)[0][0]
        v_loss = (
            loss_per_cycle_from_rest([a], model_params, coulomb_eps_rad_s=num.coulomb_eps_rad_s)[0][
                0
            ]
            if model_params
            else math.nan
        )
        lo, hi = b["band_rad"]
        w(f"| {lo:.2f}-{hi:.2f} | {b['cycles']} | {b['loss_per_cycle_rad']:.4f} +- "
          f"{b['loss_sd_rad']:.4f} | {b['model_loss_per_cycle_rad']:.4f} | {pub_loss:.4f} | "
          f"{_fmt(v_loss)} | {b['log_decrement']:.4f} | "
          f"{_fmt(b.get('theta_residual_rms_rad_train'))} / "
          f"{_fmt(b.get('theta_residual_rms_rad_holdout'))} |")  # fmt: skip
    w("")
    w("Decay law by amplitude regime (exponent p of loss = a A^p; pure-law references on "
      "the nonlinear pendulum):\n")  # fmt: skip
    w("| regime | A (rad) | cycles | p +- se | p Coulomb / viscous / quadratic | law |")
    w("|---|---|---|---|---|---|")
    for key, reg in env["regimes"].items():
        lo, hi = reg["amplitude_range_rad"]
        ref = reg["p_reference"]
        w(f"| {key} | {lo:.2f}-{min(hi, math.pi):.2f} | {reg['cycles']} | {reg['p']:.2f} +- "
          f"{reg['p_stderr']:.2f} | {ref['coulomb']:.2f} / {ref['viscous']:.2f} / "
          f"{ref['quadratic']:.2f} | {reg['law']} |")  # fmt: skip
    w(f"\nPeriod law T(A) = 4 K(sin^2(A/2)) / omega0: omega0 = {env['omega0_rad_s']:.5f} "
      f"rad/s, rms {1e3 * env['period_law_rms_s']:.2f} ms; equilibrium "
      f"{env['equilibrium_rad']:+.5f} rad.\n")  # fmt: skip

    w("### Which: ranking\n")
    w("| effect | Delta BIC | shrink train % | shrink holdout % | parameters | supported |")
    w("|---|---|---|---|---|---|")
    for c in result.ranking:
        params = ", ".join(f"{k} {v:.4g}" for k, v in c.parameters.items())
        yes = "yes" if c.supported else "no"
        w(f"| {c.effect} | {c.delta_bic:.1f} | {c.shrink_train_pct:.1f} | "
          f"{c.shrink_holdout_pct:.1f} | {params} | {yes} |")  # fmt: skip
    w("")
    w("### Verdict\n")
    combined = verdict.get("combined_with")
    w(f"- effect: **{verdict['effect']}**"
      + (f" combined with {', '.join(combined)}" if combined else "")
      + f" (confidence {verdict['confidence']}; indistinguishable from: "
      f"{', '.join(verdict['indistinguishable_from']) or 'none'})")  # fmt: skip
    w(
        f"- holdout gap {verdict['gap_before']:.4f} -> {verdict['gap_after']:.4f} "
        f"({verdict['shrink_holdout_pct']:.1f} % shrink); Delta BIC {verdict['delta_bic']:.1f}"
    )
    if best is not None:
        w(
            f"- against the published parameters on the holdout: {pub_hold:.4f} -> "
            f"{gap_after_hold:.4f} ({100 * (1 - gap_after_hold / pub_hold):.1f} % shrink)"
        )
    for note in result.notes:
        w(f"- note: {note}")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
