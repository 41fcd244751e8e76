"""Identify the aerodynamic parameters from a flight by output error (paper Sec. III).

The CDT 3-11 flight record is export-controlled; ``pendctl.synthetic_flight`` makes a
seeded stand-in from the full model at the Table 2 values, so the truth is known.

    .venv/bin/python examples/identify.py            # the 300-s CDT 3-11 stand-in
    .venv/bin/python examples/identify.py --quick    # its first 120 s
    .venv/bin/python examples/identify.py --plot fit.png

A flight of your own: ``flight = pendctl.read_flight("my_flight.csv")`` (flight-data format).
"""

import argparse

import pendctl


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a shorter record")
    parser.add_argument("--plot", metavar="PNG", help="save the model-vs-flight overlay (Fig. 4)")
    args = parser.parse_args(argv)

    changes = {"duration_s": 120.0} if args.quick else {}
    flight = pendctl.synthetic_flight("cdt311", **changes)
    est = pendctl.identify(flight)  # five aerodynamic parameters + the initial state
    print(f"flight = {flight.name}, duration_s = {flight.duration_s:g}")
    print(f"converged = {est.converged}, iterations = {est.iterations}")
    truth = pendctl.preset("cdt311")  # the synthetic flight's truth (Table 2)
    for name, (estimate, stderr, stderr_colored) in est.estimates.items():
        print(
            f"{name} = {estimate:.6f} +/- {stderr_colored:.6f} "
            f"(Cramer-Rao {stderr:.6f}; truth {getattr(truth, name):g})"
        )
    th = est.fit["theta_rad"]
    print(f"amplitude_error_pct = {th['amplitude_error_pct']:+.3f}")
    print(f"frequency_error_pct = {th['frequency_error_pct']:+.3f}")

    # the CDT 3-12 stand-in predicted with these estimates (Fig. 9)
    other = pendctl.synthetic_flight("cdt312", **changes)
    pred = pendctl.predict(other, est)
    print(f"prediction_amplitude_error_pct = {pred.fit['theta_rad']['amplitude_error_pct']:+.3f}")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        est.plot(title="identified model vs flight").figure.savefig(args.plot, dpi=100)
        print(f"figure = {args.plot}")


if __name__ == "__main__":
    main()
