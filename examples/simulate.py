"""Simulate the pendulum limit cycle of the two-parachute system (paper Sec. II).

Run from the repository root::

    .venv/bin/python examples/simulate.py            # 900 s of the full planar model
    .venv/bin/python examples/simulate.py --quick    # 300 s
    .venv/bin/python examples/simulate.py --plot run.png

or paste the lines below ``main`` into a Python console.
"""

import argparse

import pendctl


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a shorter run")
    parser.add_argument("--plot", metavar="PNG", help="save the time history to this file")
    args = parser.parse_args(argv)

    params = pendctl.preset("cdt311")  # Table 1 + Table 2
    duration_s = 300.0 if args.quick else 900.0
    run = pendctl.simulate(params, model="full", duration_s=duration_s, theta0_rad=0.05)
    # amplitude: half the peak-to-peak of theta after the transient; period: zero crossings
    print(f"model = full, duration_s = {duration_s:g}")
    print(f"amplitude_rad = {run.amplitude_rad:.6f}")
    print(f"period_s = {run.period_s:.6f}")
    print(f"max_theta_deg = {abs(run.theta_rad).max() * 57.29577951308232:.3f}")

    # the rotational model (airspeed held at steady descent) for comparison
    rot = pendctl.simulate(params, model="rotational", duration_s=duration_s, theta0_rad=0.05)
    print(f"rotational_amplitude_rad = {rot.amplitude_rad:.6f}")
    print(f"rotational_period_s = {rot.period_s:.6f}")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        run.plot().figure.savefig(args.plot, dpi=100, bbox_inches="tight")
        print(f"figure = {args.plot}")


if __name__ == "__main__":
    main()
