"""The ``pendctl`` command line (contract: docs/cli.md).

Thin over the public API: each subcommand parses, calls pendctl, and writes its outputs
only once everything has been computed, atomically, so a failure leaves no half-written
file. Exit status: 0 success, 2 bad input or usage (one line, no traceback), 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .core.atomicio import atomic_write_text
from .core.jsonsafe import dump_json
from .params import PARAM_NAMES, ParameterError, Parameters, load_toml, preset

__all__ = ["main"]


class UsageError(ValueError):
    """Bad command-line input; reported in one line with exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of usage + message
        raise UsageError(f"{self.prog}: {message}")


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _positive_float(text: str) -> float:
    value = _finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def _param_assignment(text: str):
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    if key not in PARAM_NAMES:
        raise argparse.ArgumentTypeError(
            f"unknown parameter {key!r}; known: {', '.join(PARAM_NAMES)}"
        )
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{key}: expected a number, got {value!r}") from None
    return key, int(number) if key == "n_chutes" and number.is_integer() else number


def _add_params_options(p: argparse.ArgumentParser):
    p.add_argument("--preset", default="cdt311", help="parameter preset (default cdt311)")
    p.add_argument("--params-file", type=Path, help="TOML parameter file (overrides the preset)")
    p.add_argument(
        "--param",
        action="append",
        type=_param_assignment,
        default=[],
        metavar="KEY=VALUE",
        help="override one parameter (repeatable), e.g. --param CN_alpha=0.3",
    )
    p.add_argument("--json", type=Path, help="write the machine-readable result here")


def _params_from_args(args) -> Parameters:
    params = load_toml(args.params_file) if args.params_file else preset(args.preset)
    if args.param:
        params = params.replace(**dict(args.param))
    return params


def _write_json(path: Path | None, payload: dict):
    if path is not None:
        dump_json(payload, path)


def _info(message: str):
    print(message, file=sys.stderr)


# --------------------------------------------------------------------------- simulate
def _cmd_simulate(args) -> int:
    from .flightdata import FlightData, write_flight
    from .simulation import Wind, simulate

    params = _params_from_args(args)
    wind = Wind.from_csv(args.wind_csv) if args.wind_csv else None
    if args.model == "rotational" and wind is not None:
        raise UsageError("pendctl simulate: --wind-csv needs --model full")
    _info(f"simulating {params.name} ({args.model} model, {args.duration:g} s)...")
    run = simulate(
        params,
        model=args.model,
        duration_s=args.duration,
        theta0_rad=args.theta0,
        theta_dot0_rad_s=args.theta_dot0,
        dt_s=args.dt,
        wind=wind,
        eq11_sign=args.eq11_sign,
        noise_seed=args.noise_seed,
    )
    cols = run.flight_columns()
    flight = FlightData(
        time_s=cols["time_s"],
        theta_rad=cols["theta_rad"],
        v_down_air_fps=cols["v_down_air_fps"],
        v_lat_air_fps=cols["v_lat_air_fps"],
        wind_plane_fps=cols["wind_plane_fps"],
        wind_down_fps=cols["wind_down_fps"],
        name=args.out.stem,
        n_chutes=params.n_chutes,
        rho_slug_ft3=params.rho_slug_ft3,
        params=params.to_dict(),
    )
    amplitude, period = run.amplitude_rad, run.period_s
    write_flight(flight, args.out)
    _info(f"wrote {args.out}: amplitude {amplitude:.4f} rad, period {period:.3f} s")
    _write_json(
        args.json,
        {
            "model": args.model,
            "preset": params.name,
            "parameters": params.to_dict(),
            "eq11_sign": args.eq11_sign,
            "duration_s": args.duration,
            "n_samples": int(run.time_s.size),
            "amplitude_rad": amplitude,
            "period_s": period,
            "out": str(args.out),
        },
    )
    return 0


# --------------------------------------------------------------------------- analyze
def _cmd_analyze(args) -> int:
    from .analysis import analyze

    params = _params_from_args(args)
    _info(f"analysing {params.name} (eq11_sign={args.eq11_sign})...")
    result = analyze(params, eq11_sign=args.eq11_sign, progress=lambda m: _info(f"  {m}"))
    for line in result.summary_lines():
        _info(line)
    _write_json(args.json, result.to_dict())
    if args.json is not None:
        _info(f"wrote {args.json}")
    return 0


# --------------------------------------------------------------------------- diagnose
def _prior_from_args(args):
    """The aerodynamic prior of ``--prior PRESET|FILE.toml`` and ``--prior-sd-pct``."""
    if args.prior is None:
        if args.prior_sd_pct is not None:
            raise UsageError("pendctl diagnose: --prior-sd-pct needs --prior")
        return None
    if args.model != "parachute":
        raise UsageError("pendctl diagnose: --prior is for the parachute model only")
    from .diagnosis.parachute import aerodynamic_prior

    source = Path(args.prior)
    database = load_toml(source) if source.suffix == ".toml" else preset(args.prior)
    sd_pct = 10.0 if args.prior_sd_pct is None else args.prior_sd_pct
    return aerodynamic_prior(database, sd_pct=sd_pct)


def _cmd_diagnose(args) -> int:
    from .diagnosis.api import diagnose
    from .flightdata import read_flight

    kind = "pendulum" if args.model == "pendulum" else "parachute"
    train = [read_flight(p, kind=kind) for p in args.train]
    holdout = [read_flight(p, kind=kind) for p in args.holdout]
    effects = args.effects.split(",") if args.effects else None
    prior = _prior_from_args(args)
    _info(f"diagnosing {', '.join(f.name or '?' for f in train)} ({args.model} model)...")
    result = diagnose(
        train,
        holdout,
        model=args.model,
        effects=effects,
        prior=prior,
        progress=lambda m: _info(f"  {m}"),
    )
    v = result.verdict
    _info(
        f"verdict: {v['effect']} ({v['confidence']}); holdout gap {v['gap_before']:.4f} -> "
        f"{v['gap_after']:.4f} ({v['shrink_holdout_pct']:.1f} % shrink)"
    )
    _write_json(args.json, result.to_dict())
    return 0


# --------------------------------------------------------------------------- montecarlo
def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return value


def _cmd_montecarlo(args) -> int:
    from .montecarlo import Dispersions, load_dispersions, run_montecarlo

    params = _params_from_args(args)
    dispersions = load_dispersions(args.dispersions) if args.dispersions else Dispersions()
    engine = args.engine or ("dask-distributed" if args.scheduler else "dask-local")
    _info(f"montecarlo: {args.runs} runs of {params.name}, seed {args.seed}, engine {engine}...")
    result = run_montecarlo(
        args.runs,
        dispersions,
        params=params,
        seed=args.seed,
        engine=engine,
        scheduler=args.scheduler,
        workers=args.workers,
        out_dir=args.out_dir,
        chunk_size=args.chunk_size,
        overwrite=args.overwrite,
        progress=True,
    )
    for name, block in result.exceedance().items():
        lo, hi = block["ci95"]
        _info(
            f"  P({name} > {block['limit']:g}) = {block['probability']:.4f} "
            f"[{lo:.4f}, {hi:.4f}] (illustrative limit)"
        )
    if len(result.not_landed):
        _info(
            f"  {len(result.not_landed)} run(s) did not land (state left the model's domain); "
            "see exceedance.*.counting_not_landed"
        )
    _info(f"wrote {result.results_path} ({result.elapsed_s:.1f} s)")
    _write_json(args.json, result.to_dict())
    return 0


# --------------------------------------------------------------------------- gapbench
def _cmd_gapbench(args) -> int:
    from .gapbench.bench import run_gapbench

    _info(f"gapbench: {args.cases} sealed cases, seed {args.seed}, {args.duration:g}-s flights")
    result = run_gapbench(
        n_cases=args.cases,
        seed=args.seed,
        duration_s=args.duration,
        progress=_info,
        prior=None if args.no_prior else "population",
    )
    text = result.markdown()
    print(text)
    if args.out is not None:
        atomic_write_text(args.out, text + "\n")
    _write_json(args.json, {"scores": result.scores(), "cases": result.rows})
    return 0


# --------------------------------------------------------------------------- identify
def _flight_from_args(args):
    """The flight of ``args.flight``, strictly read, cut to ``--t-start``/``--t-end``."""
    from .flightdata import read_flight

    flight = read_flight(args.flight, plane_azimuth_deg=args.plane_azimuth)
    if args.t_start is not None or args.t_end is not None:
        flight = flight.window(args.t_start, args.t_end)
    return flight


def _cmd_identify(args) -> int:
    """``pendctl identify``: fit report to stderr, the docs/cli.md JSON to ``--json``.

    Exit status 0 also when the fit does not converge: the JSON then says
    ``"converged": false`` and a warning goes to stderr (non-convergence is a result
    about the data and the model, not bad input).
    """
    from .identification.parachute import identify

    flight = _flight_from_args(args)
    # Start values and Table 1: preset (or --params-file), then the flight's sidecar,
    # then --param on top.
    base = load_toml(args.params_file) if args.params_file else preset(args.preset)
    params = flight.parameters(base=base)
    if args.param:
        params = params.replace(**dict(args.param))
    settings = {} if args.max_iterations is None else {"max_iterations": args.max_iterations}
    _info(
        f"identifying {flight.name}: {flight.n_samples} samples, "
        f"t = {flight.time_s[0]:g}..{flight.time_s[-1]:g} s, initial state "
        + ("from the first samples" if args.no_initial_state else "estimated")
        + "..."
    )
    est = identify(
        flight,
        params,
        estimate_initial_state=not args.no_initial_state,
        progress=lambda message: _info(f"  {message}"),
        **settings,
    )
    _info(est.report())
    if not est.converged:
        _info(f"pendctl identify: warning: the fit did not converge ({est.result.message})")
    _write_json(args.json, est.to_dict())
    if args.json is not None:
        _info(f"wrote {args.json}")
    return 0


def _read_estimates(path: Path) -> dict:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise UsageError(f"{path}: estimates file not found") from None
    except OSError as exc:
        raise UsageError(f"{path}: cannot read the estimates file ({exc.strerror})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UsageError(
            f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
        ) from None
    if not isinstance(data, dict):
        raise UsageError(f"{path}: expected a JSON object with key 'parameters'")
    return data


def _cmd_predict(args) -> int:
    from .identification.parachute import predict, prediction_parameters

    estimates = _read_estimates(args.estimates)
    flight = _flight_from_args(args)
    try:
        params = prediction_parameters(flight, estimates)
    except ValueError as exc:
        raise UsageError(f"{args.estimates}: {exc}") from None
    _info(f"predicting {flight.name} with the estimates of {args.estimates}...")
    result = predict(flight, params, estimate_initial_state=not args.no_initial_state)
    th = result.fit["theta_rad"]
    _info(
        f"  theta rms {th['rms']:.4g} rad, amplitude error {th['amplitude_error_pct']:+.2f} %, "
        f"frequency error {th['frequency_error_pct']:+.2f} %"
    )
    for key in ("v_down_air_fps", "v_lat_air_fps"):
        _info(f"  {key} rms {result.fit[key]['rms']:.4g}")
    _write_json(args.json, result.to_dict())
    if args.json is not None:
        _info(f"wrote {args.json}")
    return 0


def _cmd_report(args) -> int:
    """``pendctl report``: the engineering report (docs/report.md)."""
    from .report.__main__ import run_report

    return run_report(args)


def _add_flight_options(p: argparse.ArgumentParser):
    p.add_argument("flight", type=Path, metavar="FLIGHT.csv", help="flight-data CSV")
    p.add_argument(
        "--no-initial-state",
        action="store_true",
        help="take the initial state from the first samples instead of estimating it",
    )
    p.add_argument(
        "--t-start", type=_finite_float, metavar="S", help="first time of the window used, s"
    )
    p.add_argument(
        "--t-end", type=_finite_float, metavar="S", help="last time of the window used, s"
    )
    p.add_argument(
        "--plane-azimuth",
        type=_finite_float,
        metavar="DEG",
        help="azimuth of n1 for north/east wind columns (overrides the sidecar)",
    )


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pendctl", description=__doc__.splitlines()[0])
    from . import __version__

    parser.add_argument("--version", action="version", version=f"pendctl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("simulate", help="simulate a model and write a flight-data CSV")
    _add_params_options(p)
    p.add_argument("--model", choices=("full", "rotational"), default="full")
    p.add_argument("--duration", type=_positive_float, default=900.0, help="length, s")
    p.add_argument("--dt", type=_positive_float, default=0.1, help="output sample interval, s")
    p.add_argument("--theta0", type=_finite_float, default=0.05, help="initial swing angle, rad")
    p.add_argument(
        "--theta-dot0", type=_finite_float, default=0.0, help="initial swing rate, rad/s"
    )
    p.add_argument("--wind-csv", type=Path, help="CSV with time_s,wind_plane_fps[,wind_down_fps]")
    p.add_argument("--noise-seed", type=int, help="add seeded measurement noise to the outputs")
    p.add_argument(
        "--eq11-sign", action="store_true", help="use the C_Nadot sign printed in Eq. 11"
    )
    p.add_argument("--out", type=Path, required=True, help="flight-data CSV to write")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser(
        "diagnose", help="where the model-vs-data gap lies and which effect closes it"
    )
    p.add_argument("train", nargs="+", type=Path, help="training record(s) (flight-data CSV)")
    p.add_argument("--holdout", nargs="+", type=Path, required=True, help="holdout record(s)")
    p.add_argument("--model", choices=("parachute", "pendulum"), default="parachute")
    p.add_argument("--effects", help="comma-separated candidate effects (default: the library)")
    p.add_argument(
        "--prior",
        metavar="PRESET|FILE.toml",
        help="aerodynamic database as prior knowledge of the five aerodynamic parameters "
        "(a preset name or a parameter TOML; default: none, the flights alone)",
    )
    p.add_argument(
        "--prior-sd-pct", type=_positive_float, help="prior standard deviation, %% (default 10)"
    )
    p.add_argument("--json", type=Path, help="write the machine-readable result here")
    p.set_defaults(func=_cmd_diagnose)

    p = sub.add_parser("gapbench", help="blind benchmark of diagnose on sealed truth cases")
    p.add_argument("--cases", type=int, default=60, help="number of sealed cases (default 60)")
    p.add_argument("--seed", type=int, default=2026, help="seed of the case list")
    p.add_argument("--duration", type=_positive_float, default=300.0, help="flight length, s")
    p.add_argument(
        "--no-prior",
        action="store_true",
        help="diagnose from the flights alone (default: with the vehicles' aerodynamic database)",
    )
    p.add_argument("--out", type=Path, help="write the Markdown table here")
    p.add_argument("--json", type=Path, help="write the machine-readable result here")
    p.set_defaults(func=_cmd_gapbench)

    p = sub.add_parser(
        "analyze", help="describing function, limit cycles, equilibria, Lyapunov, harmonics"
    )
    _add_params_options(p)
    p.add_argument(
        "--eq11-sign", action="store_true", help="use the C_Nadot sign printed in Eq. 11"
    )
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("montecarlo", help="touchdown risk by Monte Carlo (Dask or in-process)")
    _add_params_options(p)
    p.add_argument("--runs", type=_count, required=True, help="number of runs")
    p.add_argument("--dispersions", type=Path, help="dispersion TOML (default: built-in)")
    p.add_argument("--seed", type=int, default=0, help="study seed (default 0)")
    p.add_argument("--scheduler", help="dask.distributed scheduler address (default: local)")
    p.add_argument("--workers", type=_count, help="local worker processes (default: cores)")
    p.add_argument(
        "--engine", choices=("dask-local", "dask-distributed", "sequential"), help="executor"
    )
    p.add_argument("--chunk-size", type=_count, default=250, help="runs per task and file")
    p.add_argument(
        "--out-dir", type=Path, default=Path("montecarlo-results"), help="results folder"
    )
    p.add_argument("--overwrite", action="store_true", help="discard the folder, do not resume")
    p.set_defaults(func=_cmd_montecarlo)

    p = sub.add_parser(
        "identify",
        help="output-error estimate of the aerodynamic parameters from a flight",
        description="Estimate CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot (and the "
        "initial state) by output error. Exit status 0 also when the fit does not "
        'converge; the JSON then has "converged": false and a warning goes to stderr.',
    )
    _add_flight_options(p)
    _add_params_options(p)
    p.add_argument(
        "--max-iterations", type=_count, help="Gauss-Newton iteration limit (default 100)"
    )
    p.set_defaults(func=_cmd_identify)

    p = sub.add_parser("predict", help="fit metrics of identified parameters on another flight")
    _add_flight_options(p)
    p.add_argument(
        "--estimates", type=Path, required=True, help="the JSON written by pendctl identify"
    )
    p.add_argument("--json", type=Path, help="write the machine-readable result here")
    p.set_defaults(func=_cmd_predict)

    from .report.__main__ import add_report_arguments

    p = sub.add_parser(
        "report",
        help="the engineering report (HTML, PDF, figures, tables) for a flight",
        description="Identify the flight from a stated start, predict the holdout, analyse "
        "the identified parameters and diagnose the flight; without a flight, the built-in "
        "CDT 3-11 / CDT 3-12 stand-ins (docs/report.md).",
    )
    add_report_arguments(p)
    p.set_defaults(func=_cmd_report)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``pendctl`` console script."""
    from .flightdata import FlightDataError

    try:
        args = _build_parser().parse_args(argv)
        return args.func(args)
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except (UsageError, ParameterError, FlightDataError, ValueError, OSError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"pendctl: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pendctl: interrupted", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - the contract asks for status 1, one line
        print(f"pendctl: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
