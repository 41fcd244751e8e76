"""Nonlinear analysis of the limit cycle: describing function, shooting, Lyapunov (Sec. IV).

.venv/bin/python examples/analyze.py            # every analysis (about 15 s)
.venv/bin/python examples/analyze.py --quick    # describing function and limit cycles
.venv/bin/python examples/analyze.py --plot df.png
"""

import argparse

import pendctl


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the fast sections only")
    parser.add_argument("--plot", metavar="PNG", help="save the summary figure")
    args = parser.parse_args(argv)

    params = pendctl.preset("cdt311")
    include = ("coefficients", "describing_function", "limit_cycle") if args.quick else None
    an = pendctl.analyze(params, **({"include": include} if include else {}))
    print(an)  # a readable summary of every section that ran

    df = an.describing_function
    rot, full = an.limit_cycle["rotational"], an.limit_cycle["full"]
    print(f"df_amplitude_rad = {df.amplitude_rad:.6f}")
    print(f"df_period_s = {df.period_s:.6f}")
    print(f"rotational_amplitude_rad = {rot.amplitude_rad:.6f}")
    print(f"full_amplitude_rad = {full.amplitude_rad:.6f}")
    co = an.coefficients
    print(f"b = {co.b:.6f}, k1 = {co.k1:.6f}")  # Eq. 19: b < 0, the origin repels
    if an.lyapunov is not None:
        print(f"paper_claim_holds = {an.lyapunov.paper_claim_holds}")
        print(f"periodic_orbit_certified = {an.lyapunov.periodic_orbit_certified}")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        an.plot().figure.savefig(args.plot, dpi=100, bbox_inches="tight")
        print(f"figure = {args.plot}")


if __name__ == "__main__":
    main()
