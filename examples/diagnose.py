"""Diagnose a sim-to-real gap: where the model misses the data, and which effect closes it.

A sealed test case: two flights of one vehicle made by the truth simulator with a drag
force on the capsule that the baseline model leaves out. The diagnosis sees only the two
records; the answer is revealed at the end.

    .venv/bin/python examples/diagnose.py            # 300-s flights, every candidate (~1.5 min)
    .venv/bin/python examples/diagnose.py --quick    # 100-s flights, three candidates
    .venv/bin/python examples/diagnose.py --plot gap.png

Your own flights: ``pendctl.diagnosis.diagnose(pendctl.read_flight("a.csv"),
pendctl.read_flight("b.csv"))``.
"""

import argparse

from pendctl.diagnosis import diagnose
from pendctl.gapbench.cases import make_case


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short flights, three candidates")
    parser.add_argument("--plot", metavar="PNG", help="save the diagnosis summary figure")
    args = parser.parse_args(argv)

    duration_s = 100.0 if args.quick else 300.0
    case = make_case(
        "capsule_drag", 0.6, seed=5, duration_s=duration_s, holdout_duration_s=duration_s
    )
    effects = ("capsule_drag", "sensor_bias", "vertical_wind") if args.quick else None
    result = diagnose(case.train, case.holdout, effects=effects)
    print(result)
    for c in result.ranking:
        print(
            f"  {c.effect:<20} delta_bic = {c.delta_bic:10.1f}  "
            f"holdout shrinkage = {c.shrink_holdout_pct:6.1f} %  supported = {c.supported}"
        )
    v = result.verdict
    print(f"verdict = {v['effect']}")
    print(f"gap_before = {v['gap_before']:.6f}, gap_after = {v['gap_after']:.6f}")
    print(f"answer = {case.effect}")  # the sealed answer, for checking

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        result.plot().figure.savefig(args.plot, dpi=100, bbox_inches="tight")
        print(f"figure = {args.plot}")


if __name__ == "__main__":
    main()
