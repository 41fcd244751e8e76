"""The ``pendctl`` command line (contract: docs/cli.md).

Thin over the public API: each subcommand parses, calls pendctl, and writes its outputs
only once everything has been computed, atomically, so a failure leaves no half-written
file. Exit status: 0 success, 2 bad input or usage (one line, no traceback), 1 otherwise.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import signal
import sys
import threading
import warnings
from pathlib import Path

from .core.atomicio import (
    atomic_file_set,
    atomic_write_text,
    check_destination,
    remove_stale_temps,
)
from .core.jsonsafe import dump_json, dumps
from .params import PARAM_NAMES, ParameterError, Parameters, load_toml, preset

__all__ = ["main"]


#: Exit status of a command whose result is not to be trusted (docs/cli.md).
EXIT_PARTIAL = 3


class UsageError(ValueError):
    """Bad command-line input; reported in one line with exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of usage + message
        raise UsageError(f"{self.prog}: {message}")

    def format_help(self):
        # Help built from a heavy import (the effect libraries): only when it is shown.
        for action in self._actions:
            factory = getattr(action, "help_factory", None)
            if factory is not None:
                action.help = factory()
        return super().format_help()


#: A decimal number as a user types it: no digit-group underscores (Python's float()
#: reads "2_35" as 235), no hexadecimal, no "inf" or "nan".
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def _number(text: str) -> float:
    """``float(text)`` for a plain decimal number, else ValueError."""
    if not _NUMBER.fullmatch(text.strip()):
        raise ValueError(text)
    return float(text)


def _finite_float(text: str) -> float:
    try:
        value = _number(text)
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


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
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
        number = _number(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{key}: expected a number (plain decimal), got {value!r}"
        ) from None
    if not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"{key}: expected a finite number, got {value!r}")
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
    return _with_overrides(params, args.param)


def _with_overrides(params: Parameters, overrides) -> Parameters:
    """``params`` with the ``--param`` values, labelled so that a report or JSON says so."""
    if not overrides:
        return params
    changes = dict(overrides)
    label = ", ".join(f"{key}={value:g}" for key, value in changes.items())
    return params.replace(**changes, name=f"{params.name} with {label}")


def _write_json(path: Path | None, payload: dict):
    if path is not None:
        dump_json(payload, path)


def _info(message: str):
    print(message, file=sys.stderr)


def _progress(args):
    """The ``progress`` argument of the API for a command: a tqdm bar on stderr when it is
    a terminal, none with ``--quiet`` (never on stdout)."""
    return False if args.quiet else "auto"


def _add_quiet_option(p: argparse.ArgumentParser):
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress on stderr (otherwise a progress bar when stderr is a terminal)",
    )


def _prepare_outputs(args) -> None:
    """Check every output's folder before the computation; clear killed runs' temps."""
    outputs = [("--out", getattr(args, "out", None)), ("--json", getattr(args, "json", None))]
    for option, path in outputs:
        if path is not None:
            check_destination(path, what=option)
            remove_stale_temps(path)


# --------------------------------------------------------------------------- simulate
def _cmd_simulate(args) -> int:
    from .flightdata import FlightData, write_flight
    from .flightdata.sidecar import sidecar_path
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
    summary = {
        "model": args.model,
        "preset": params.name,
        "parameters": params.to_dict(),
        "eq11_sign": args.eq11_sign,
        "duration_s": args.duration,
        "n_samples": int(run.time_s.size),
        "amplitude_rad": amplitude,
        "period_s": period,
        "out": str(args.out),
    }
    # CSV, sidecar and JSON as one set: the CSV appears last, beside its own sidecar.
    json_text = None if args.json is None else dumps(summary, indent=2, nonfinite="null") + "\n"
    targets = [sidecar_path(args.out), *([args.json] if json_text else []), args.out]
    with atomic_file_set(targets) as staged:
        write_flight(flight, staged[-1])
        if json_text is not None:
            staged[1].write_text(json_text, encoding="utf-8")
    _info(f"wrote {args.out}: amplitude {amplitude:.4f} rad, period {period:.3f} s")
    return 0


# --------------------------------------------------------------------------- analyze
def _cmd_analyze(args) -> int:
    from .analysis import analyze

    params = _params_from_args(args)
    _info(f"analysing {params.name} (eq11_sign={args.eq11_sign})...")
    lines = None if args.quiet else (lambda m: _info(f"  {m}"))
    result = analyze(params, eq11_sign=args.eq11_sign, progress=lines)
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
            raise UsageError(f"pendctl {args.command}: --prior-sd-pct needs --prior")
        return None
    if args.model != "parachute":
        raise UsageError(f"pendctl {args.command}: --prior is for the parachute model only")
    from .diagnosis.parachute import aerodynamic_prior

    source = Path(args.prior)
    database = load_toml(source) if source.suffix == ".toml" else preset(args.prior)
    sd_pct = 10.0 if args.prior_sd_pct is None else args.prior_sd_pct
    return aerodynamic_prior(database, sd_pct=sd_pct)


def _noise_option(args) -> dict:
    """``--sensor-noise CHANNEL=STD,...`` as the ``sensor_noise`` keyword, absent when not
    given (diagnose-many's job keys hash the options); the engine checks the channel
    names against the fitted channels."""
    if args.sensor_noise is None:
        return {}
    out = {}
    for item in args.sensor_noise.split(","):
        name, sep, value = item.partition("=")
        try:
            sd = float(value)
        except ValueError:
            sd = None
        if not sep or not name.strip() or sd is None or not (math.isfinite(sd) and sd > 0):
            raise UsageError(
                f"pendctl {args.command}: --sensor-noise: expected CHANNEL=STD with a "
                f"positive STD, got {item!r}"
            )
        out[name.strip()] = sd
    return {"sensor_noise": out}


def _effects_from_args(args):
    """The ``--effects`` list, every name (each part of an ``a+b`` too) checked against the
    library of ``--model``; None for the whole library."""
    if args.effects is None:
        return None
    from .diagnosis.api import effect_choices

    choices = effect_choices(args.model)
    effects = [effect.strip() for effect in args.effects.split(",")]
    for name in (part.strip() for effect in effects for part in effect.split("+")):
        if name not in choices:
            raise UsageError(
                f"pendctl {args.command}: --effects: unknown effect {name!r} for --model "
                f"{args.model}; choose from {', '.join(choices)}"
            )
    return effects


def _effects_help() -> str:
    """The ``--effects`` help: the choices of every family, from their libraries."""
    from .diagnosis.api import MODEL_FAMILIES, effect_choices

    lists = "; ".join(
        f"--model {model}: {', '.join(effect_choices(model))}" for model in MODEL_FAMILIES
    )
    return f"comma-separated candidate effects (default: the library of --model); {lists}"


def _cmd_diagnose(args) -> int:
    from .diagnosis.api import diagnose
    from .flightdata import read_flight

    effects = _effects_from_args(args)
    prior = _prior_from_args(args)
    noise = _noise_option(args)
    kind = "pendulum" if args.model == "pendulum" else "parachute"
    train = [read_flight(p, kind=kind, resample_dt_s=args.resample) for p in args.train]
    holdout = [read_flight(p, kind=kind, resample_dt_s=args.resample) for p in args.holdout]
    _info(f"diagnosing {', '.join(f.name or '?' for f in train)} ({args.model} model)...")
    result = diagnose(
        train,
        holdout,
        model=args.model,
        effects=effects,
        prior=prior,
        progress=_progress(args),
        **noise,
    )
    v = result.verdict
    _info(
        f"verdict: {v['effect']} ({v['confidence']}); holdout gap {v['gap_before']:.4f} -> "
        f"{v['gap_after']:.4f} ({v['shrink_holdout_pct']:.1f} % shrink)"
    )
    _info(result.prediction_summary())
    _write_json(args.json, result.to_dict())
    return 0


# --------------------------------------------------------------------------- diagnose-many
def _cmd_diagnose_many(args) -> int:
    from .diagnosis.batch import DiagnosisBatchInterrupted, diagnose_many

    jobs = _read_jobs_file(args.jobs)
    effects = _effects_from_args(args)
    prior = _prior_from_args(args)
    noise = _noise_option(args)
    remote = args.scheduler or args.scheduler_file
    engine = args.engine or ("dask-distributed" if remote else _local_engine(len(jobs)))
    _info(f"diagnose-many: {len(jobs)} jobs of {args.jobs} ({args.model} model), engine {engine}")
    try:
        batch = diagnose_many(
            jobs, engine=engine, scheduler=args.scheduler, scheduler_file=args.scheduler_file,
            workers=args.workers, results_dir=args.results_dir, progress=_progress(args),
            resample_dt_s=args.resample, model=args.model, effects=effects, prior=prior,
            **noise,
        )  # fmt: skip
    except DiagnosisBatchInterrupted as exc:
        return _interrupted("diagnose-many", exc, args.results_dir)
    if batch.resumed_jobs:
        _info(f"diagnose-many: {batch.resumed_jobs} jobs resumed from {args.results_dir}")
    print(_jobs_table(batch.rows()))
    _write_json(args.json, batch.to_dict())
    return 0


#: The columns of a jobs file (docs/cli.md, "diagnose-many").
_JOB_COLUMNS = ("name", "train", "holdout")


def _read_jobs_file(path: Path) -> list:
    """The jobs of a jobs CSV (``name,train,holdout``; several records of a side joined
    by ``;``; paths relative to the file's folder), each record checked to exist. Bad
    input: one line naming the file and line."""
    import csv

    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UsageError(f"{path}: jobs file not found") from None
    except UnicodeDecodeError:
        raise UsageError(f"{path}: not a UTF-8 text file") from None
    rows = [(n, r) for n, r in enumerate(csv.reader(text.splitlines()), start=1)
            if r and not r[0].lstrip().startswith("#") and any(c.strip() for c in r)]  # fmt: skip
    if not rows or tuple(c.strip() for c in rows[0][1]) != _JOB_COLUMNS:
        line = rows[0][0] if rows else 1
        raise UsageError(f"{path}: line {line}: expected the header {','.join(_JOB_COLUMNS)}")
    jobs, names = [], {}
    for line, row in rows[1:]:
        where = f"{path}: line {line}"
        if len(row) != len(_JOB_COLUMNS):
            raise UsageError(f"{where}: expected {len(_JOB_COLUMNS)} fields, got {len(row)}")
        job = dict(zip(_JOB_COLUMNS, (c.strip() for c in row), strict=True))
        if not job["name"]:
            raise UsageError(f"{where}: empty name")
        if job["name"] in names:
            raise UsageError(f"{where}: name {job['name']!r} already on line {names[job['name']]}")
        names[job["name"]] = line
        for side in ("train", "holdout"):
            files = [f.strip() for f in job[side].split(";") if f.strip()]
            if not files:
                raise UsageError(f"{where}: no {side} file")
            files = [path.parent / f for f in files]
            for f in files:
                if not f.is_file():
                    raise UsageError(f"{where}: {side} file {f} not found")
            job[side] = files
        jobs.append(job)
    if not jobs:
        raise UsageError(f"{path}: no job (a line name,train,holdout after the header)")
    return jobs


def _jobs_table(rows: list) -> str:
    """The short table of ``diagnose-many`` on stdout: one line per job."""
    lines = ["| job | verdict | confidence | training shrink % | holdout shrink % "
             "| predicted shrink % |", "|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        pred = r["predicted_shrink_holdout_pct"]
        lines.append(
            f"| {r['name']} | {r['verdict']} | {r['confidence']} | {r['shrink_train_pct']:.1f} "
            f"| {r['shrink_holdout_pct']:.1f} | {'-' if pred is None else f'{pred:.1f}'} |"
        )
    return "\n".join(lines)


# --------------------------------------------------------------------------- montecarlo
def _cmd_montecarlo(args) -> int:
    from .montecarlo import (
        Dispersions,
        Study,
        StudyInterrupted,
        default_out_dir,
        load_dispersions,
        run_montecarlo,
    )

    params = _params_from_args(args)
    dispersions = load_dispersions(args.dispersions) if args.dispersions else Dispersions()
    _check_montecarlo_params(dict(args.param), dispersions)
    remote = args.scheduler or args.scheduler_file
    engine = args.engine or ("dask-distributed" if remote else "threads")
    out_dir = args.out_dir
    if out_dir is None:
        study = Study(dispersions, params, args.seed, args.chunk_size)
        out_dir = default_out_dir(study, args.runs)
        _info(f"montecarlo: results folder {out_dir} (derived from the study; --out-dir to choose)")
    _info(f"montecarlo: {args.runs} runs of {params.name}, seed {args.seed}, engine {engine}...")
    try:
        result = run_montecarlo(
            args.runs, dispersions, params=params, seed=args.seed, engine=engine,
            scheduler=args.scheduler, scheduler_file=args.scheduler_file, workers=args.workers,
            out_dir=out_dir, chunk_size=args.chunk_size, overwrite=args.overwrite,
            progress=_progress(args),
        )  # fmt: skip
    except StudyInterrupted as exc:
        resume = _resume_command(args, out_dir)
        _info(f"pendctl: error: study incomplete: {exc}; resume with: {resume}")
        return 1
    _report_montecarlo(result)
    if not result.complete:
        _info(
            f"pendctl: error: study incomplete: {len(result.table)} of {result.runs} runs in "
            f"{result.out_dir}; resume with: {_resume_command(args, out_dir)}"
        )
        return 1
    _write_json(args.json, result.to_dict())
    return 0


def _check_montecarlo_params(given: dict, dispersions) -> None:
    """Refuse a ``--param`` the study would not use (it would be ignored silently)."""
    from .params import AERO_NAMES

    if "rho_slug_ft3" in given and dispersions.density == "standard":
        raise UsageError(
            "--param rho_slug_ft3: not used by montecarlo with the standard atmosphere "
            "(dispersion atmosphere.density = 'standard'); set atmosphere.density = "
            "'constant' in a dispersion file to use it"
        )
    if dispersions.aero.mean is not None:
        ignored = [k for k in AERO_NAMES if k in given]
        if ignored:
            raise UsageError(
                f"--param {ignored[0]}: not used by montecarlo: the dispersion file gives "
                "the aerodynamic mean (aero.mean or aero.covariance_from)"
            )


def _resume_command(args, out_dir) -> str:
    """The command that resumes this study (same inputs and folder, no --overwrite)."""
    import shlex

    argv = ["montecarlo", "--runs", str(args.runs), "--seed", str(args.seed)]
    if args.params_file:
        argv += ["--params-file", str(args.params_file)]
    elif args.preset != "cdt311":
        argv += ["--preset", args.preset]
    for key, value in args.param:
        argv += ["--param", f"{key}={value!r}"]
    for option in ("dispersions", "engine", "scheduler", "scheduler_file", "workers"):
        value = getattr(args, option)
        if value is not None:
            argv += ["--" + option.replace("_", "-"), str(value)]
    if args.chunk_size != 250:
        argv += ["--chunk-size", str(args.chunk_size)]
    argv += ["--out-dir", str(out_dir)]
    if args.json:
        argv += ["--json", str(args.json)]
    return "pendctl " + shlex.join(argv)


def _report_montecarlo(result) -> None:
    classes = result.run_classes()
    landed = classes["landed"]["count"]
    others = ", ".join(f"{v['count']} {k}" for k, v in classes.items() if k != "landed")
    _info(f"  {len(result.table)} runs: {landed} landed, {others}")
    block = classes.get("left_validity", {})
    if block.get("count"):
        limits = ", ".join(f"{n} {k}" for k, n in block["limits"].items())
        tails = sorted(block["inputs"].items(), key=lambda kv: -abs(kv[1]["percentile"] - 50))
        where = "; ".join(
            f"{k} {v['min']:.3g}..{v['max']:.3g} (mean percentile {v['percentile']:.0f})"
            for k, v in tails[:2]
        )
        _info(f"  left the model's validity: {limits}; from {where}")
    if landed == 0:
        _info("  no run landed: no touchdown statistic; every limit counts as exceeded")
    for name, block in result.exceedance().items():
        bound = block["counting_not_landed"]
        lo_c, hi_c = bound["ci95"]
        text = f"  P({name} > {block['limit']:g})"
        if block["probability"] is not None:
            lo, hi = block["ci95"]
            text += f" = {block['probability']:.4f} [{lo:.4f}, {hi:.4f}] over {landed} landed"
        if len(result.not_landed) and bound["probability"] is not None:
            text += f"; counting not landed: {bound['probability']:.4f} [{lo_c:.4f}, {hi_c:.4f}]"
        _info(text + " (illustrative limit)")
    where = result.results_path if result.results_path is not None else result.out_dir
    _info(f"wrote {where} ({result.elapsed_s:.1f} s)")


# --------------------------------------------------------------------------- gapbench
def _cmd_gapbench(args) -> int:
    from .gapbench.bench import GapBenchInterrupted, run_gapbench

    remote = args.scheduler or args.scheduler_file
    engine = args.engine or ("dask-distributed" if remote else _local_engine(args.cases))
    _info(
        f"gapbench: {args.cases} sealed cases, seed {args.seed}, "
        + ("randomised designs" if args.randomised else f"{args.duration:g}-s flights")
        + ("" if args.finished_only else f", engine {engine}")
    )
    try:
        result = run_gapbench(
            n_cases=args.cases, seed=args.seed, duration_s=args.duration,
            progress=_progress(args), prior=None if args.no_prior else "population",
            randomised=args.randomised, engine=engine, scheduler=args.scheduler,
            scheduler_file=args.scheduler_file, workers=args.workers,
            results_dir=args.results_dir, finished_only=args.finished_only,
            # Absent unless asked: a results folder's manifest holds the options.
            **({"sensor_noise": True} if args.noise_figures else {}),
        )  # fmt: skip
    except GapBenchInterrupted as exc:
        return _interrupted("gapbench", exc, args.results_dir)
    if args.finished_only:
        _info(
            f"gapbench: {result.resumed_cases} cases finished in {args.results_dir}, "
            f"{result.missing_cases} still to diagnose"
        )
    elif result.resumed_cases:
        _info(f"gapbench: {result.resumed_cases} cases resumed from {args.results_dir}")
    text = result.markdown()
    print(text)
    if args.out is not None:
        atomic_write_text(args.out, text + "\n")
    payload = {"scores": result.scores(), "cases": result.rows, "engine": result.engine,
               "noise_figures": result.noise_figures}  # fmt: skip
    payload.update(resumed_cases=result.resumed_cases, computed_cases=result.computed_cases)
    if args.finished_only:
        payload.update(case_indices=result.case_indices, missing_cases=result.missing_cases)
    _write_json(args.json, payload)
    return 0


def _interrupted(command: str, exc, results_dir) -> int:
    """A study cut short by a lost cluster: one line, exit status 1 (the finished tasks
    stay in ``results_dir``, from which the same command resumes)."""
    again = "; the same command resumes" if results_dir else ""
    _info(f"pendctl: error: {command} incomplete: {exc}{again}")
    return 1


def _add_diagnosis_options(p) -> None:
    """The options of a diagnosis: model family, resampling, candidates and prior."""
    p.add_argument("--model", choices=("parachute", "pendulum"), default="parachute")
    _add_resample_option(p)
    effects = p.add_argument(
        "--effects", metavar="NAME[,NAME...]", help="comma-separated candidate effects"
    )
    effects.help_factory = _effects_help
    p.add_argument(
        "--prior",
        metavar="PRESET|FILE.toml",
        help="aerodynamic database as prior knowledge of the five aerodynamic parameters "
        "(a preset name or a parameter TOML; default: none, the flights alone)",
    )
    p.add_argument(
        "--prior-sd-pct", type=_positive_float, help="prior standard deviation, %% (default 10)"
    )
    p.add_argument(
        "--sensor-noise",
        metavar="CHANNEL=STD[,...]",
        help="the sensors' noise figures, standard deviations in the channels' units (e.g. "
        "theta_rad=0.003,v_lat_air_fps=0.5): the baseline residual's level is tested "
        "against them (default: not tested)",
    )


def _local_engine(n_tasks: int) -> str:
    """The fastest engine on this machine for ``n_tasks`` diagnoses (gapbench's cases,
    diagnose-many's jobs): spread over one process per core once there are a few of them
    (docs/diagnosis.md, "Blind benchmark on a cluster")."""
    return "dask-local" if (os.cpu_count() or 1) > 1 and n_tasks >= 4 else "sequential"


def _add_engine_options(p, engines, default: str) -> None:
    """The executor options of the commands that run many independent tasks."""
    p.add_argument("--scheduler", help="dask.distributed scheduler address (default: local)")
    p.add_argument(
        "--scheduler-file", type=Path, help="dask.distributed scheduler file (instead of ADDRESS)"
    )
    workers = "threads or local worker processes" if "threads" in engines else "local workers"
    p.add_argument("--workers", type=_count, help=f"{workers} (default: cores)")
    p.add_argument(
        "--engine",
        choices=engines,
        help=f"executor (default {default}, or dask-distributed with a scheduler)",
    )


# --------------------------------------------------------------------------- identify
def _flight_from_args(args):
    """The flight of ``args.flight``, strictly read, cut to ``--t-start``/``--t-end``."""
    from .flightdata import read_flight

    flight = read_flight(
        args.flight, plane_azimuth_deg=args.plane_azimuth, resample_dt_s=args.resample
    )
    for note in flight.notes:  # conversions and clock repairs, as recorded by the reader
        _info(f"{args.flight}: {note}")
    if args.t_start is not None or args.t_end is not None:
        flight = flight.window(args.t_start, args.t_end)
    return flight


def _cmd_identify(args) -> int:
    """``pendctl identify``: fit report to stderr, the docs/cli.md JSON to ``--json``.

    Exit status 0 only when the estimate can be trusted (``"status": "converged"``).
    Otherwise the JSON still says what was found (``status``, ``warnings``), one warning
    line goes to stderr and the exit status is 3, or 0 with ``--allow-partial``.
    """
    from .identification.parachute import identify

    flight = _flight_from_args(args)
    # Start values and Table 1: preset (or --params-file), then the flight's sidecar,
    # then --param on top.
    base = load_toml(args.params_file) if args.params_file else preset(args.preset)
    params = _with_overrides(flight.parameters(base=base), args.param)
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
        progress=_progress(args),
        model=None if args.model == "auto" else args.model,
        **settings,
    )
    for note in est.flight.notes[len(flight.notes) :]:  # the decimation to the model's rate
        _info(f"{args.flight}: {note}")
    _info(est.report())
    _write_json(args.json, est.to_dict())
    if args.json is not None:
        _info(f"wrote {args.json}")
    if est.status != "converged":
        _info(f"pendctl identify: warning: status {est.status}: " + "; ".join(est.warnings))
        return 0 if args.allow_partial else EXIT_PARTIAL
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
    _add_resample_option(p)


def _add_resample_option(p: argparse.ArgumentParser):
    p.add_argument(
        "--resample",
        type=_positive_float,
        metavar="DT",
        help="resample the record linearly onto a DT-s step (sorting reversed and merging "
        "duplicated stamps, interpolating across gaps); see docs/flight-data.md",
    )


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pendctl", description=__doc__.splitlines()[0])
    from . import __version__

    parser.add_argument("--version", action="version", version=f"pendctl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def command(name, help, **kwargs):  # every subcommand's -h opens with what it does
        kwargs.setdefault("description", help[:1].upper() + help[1:] + ".")
        return sub.add_parser(name, help=help, **kwargs)

    p = command("simulate", help="simulate a model and write a flight-data CSV")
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

    p = command("diagnose", help="where the model-vs-data gap lies and which effect closes it")
    p.add_argument("train", nargs="+", type=Path, help="training record(s) (flight-data CSV)")
    p.add_argument("--holdout", nargs="+", type=Path, required=True, help="holdout record(s)")
    _add_diagnosis_options(p)
    p.add_argument("--json", type=Path, help="write the machine-readable result here")
    _add_quiet_option(p)
    p.set_defaults(func=_cmd_diagnose)

    p = command(
        "diagnose-many",
        help="diagnose many flights, in this process or on dask.distributed, resumable",
    )
    p.add_argument(
        "jobs",
        type=Path,
        metavar="JOBS.csv",
        help="jobs file: a header name,train,holdout and one job per line (several records "
        "of a side joined by ';', paths relative to the jobs file)",
    )
    _add_diagnosis_options(p)
    _add_engine_options(
        p, ("sequential", "dask-local", "dask-distributed"),
        "dask-local with 4 jobs or more on several cores, else sequential",
    )  # fmt: skip
    p.add_argument(
        "--results-dir",
        type=Path,
        help="folder of one file per finished job; the same command on it resumes",
    )
    p.add_argument("--json", type=Path, help="write one entry per job here")
    _add_quiet_option(p)
    p.set_defaults(func=_cmd_diagnose_many)

    p = command("gapbench", help="blind benchmark of diagnose on sealed truth cases")
    p.add_argument("--cases", type=_count, default=60, help="number of sealed cases (default 60)")
    p.add_argument("--seed", type=int, default=2026, help="seed of the case list")
    p.add_argument("--duration", type=_positive_float, default=300.0, help="flight length, s")
    p.add_argument(
        "--randomised",
        action="store_true",
        help="randomise every free choice of each case: vehicle, sampling, record lengths "
        "(then --duration is not used), noise and gust spectra; adds two-effect cases",
    )
    p.add_argument(
        "--no-prior",
        action="store_true",
        help="diagnose from the flights alone (default: with the vehicles' aerodynamic database)",
    )
    p.add_argument(
        "--noise-figures",
        action="store_true",
        help="tell the diagnosis each case's sensor noise figures (the noise standard "
        "deviation of each channel), as a user's sensor datasheets do",
    )
    _add_engine_options(
        p, ("sequential", "dask-local", "dask-distributed"),
        "dask-local with 4 cases or more on several cores, else sequential",
    )  # fmt: skip
    p.add_argument(
        "--results-dir",
        type=Path,
        help="folder of one file per finished case; the same command on it resumes",
    )
    p.add_argument(
        "--finished-only",
        action="store_true",
        help="diagnose nothing: the table of the cases finished in --results-dir so far",
    )
    p.add_argument("--out", type=Path, help="write the Markdown table here")
    p.add_argument("--json", type=Path, help="write the machine-readable result here")
    _add_quiet_option(p)
    p.set_defaults(func=_cmd_gapbench)

    p = command(
        "analyze", help="describing function, limit cycles, equilibria, Lyapunov, harmonics"
    )
    _add_params_options(p)
    p.add_argument(
        "--eq11-sign", action="store_true", help="use the C_Nadot sign printed in Eq. 11"
    )
    _add_quiet_option(p)
    p.set_defaults(func=_cmd_analyze)

    p = command("montecarlo", help="touchdown risk by Monte Carlo (Dask or in-process)")
    _add_params_options(p)
    p.add_argument("--runs", type=_count, required=True, help="number of runs")
    p.add_argument("--dispersions", type=Path, help="dispersion TOML (default: built-in)")
    p.add_argument("--seed", type=int, default=0, help="study seed (default 0)")
    _add_engine_options(p, ("threads", "sequential", "dask-local", "dask-distributed"), "threads")
    p.add_argument("--chunk-size", type=_count, default=250, help="runs per task and file")
    p.add_argument(
        "--out-dir",
        type=Path,
        help="results folder (default: montecarlo-results/<set>-seed<S>-runs<N>-<hash>)",
    )
    p.add_argument("--overwrite", action="store_true", help="discard the folder, do not resume")
    _add_quiet_option(p)
    p.set_defaults(func=_cmd_montecarlo)

    p = command(
        "identify",
        help="output-error estimate of the aerodynamic parameters from a flight",
        description="Estimate CA0, CA_alpha, alpha_o, CN_alpha, CN_alphadot (and the "
        "initial state) by output error. Exit status 3 when the estimate is not to be "
        "trusted (not converged, not identifiable, at a bound or implausible; the JSON says "
        "which in 'status' and a warning goes to stderr), unless --allow-partial.",
    )
    _add_flight_options(p)
    _add_params_options(p)
    p.add_argument(
        "--max-iterations", type=_count, help="Gauss-Newton iteration limit (default 100)"
    )
    p.add_argument(
        "--allow-partial",
        action="store_true",
        help="exit 0 also when the status is not 'converged' (the JSON says which)",
    )
    p.add_argument(
        "--model",
        choices=("auto", "planar", "spatial"),
        default="auto",
        help="model fitted: auto (default) takes the spatial model for a flight with the "
        "out-of-plane channel phi_rad, the planar one otherwise",
    )
    _add_quiet_option(p)
    p.set_defaults(func=_cmd_identify)

    p = command("predict", help="fit metrics of identified parameters on another flight")
    _add_flight_options(p)
    p.add_argument(
        "--estimates", type=Path, required=True, help="the JSON written by pendctl identify"
    )
    p.add_argument("--json", type=Path, help="write the machine-readable result here")
    p.set_defaults(func=_cmd_predict)

    from .report.__main__ import add_report_arguments

    p = command(
        "report",
        help="the engineering report (HTML, PDF, figures, tables) for a flight",
        description="Identify the flight from a stated start, predict the holdout, analyse "
        "the identified parameters and diagnose the flight; without a flight, the built-in "
        "CDT 3-11 / CDT 3-12 stand-ins (docs/report.md).",
    )
    add_report_arguments(p)
    p.set_defaults(func=_cmd_report)
    return parser


def _one_line_warnings(category) -> None:
    """Show warnings of ``category`` as ``pendctl: warning: ...`` lines (others unchanged)."""
    shown = warnings.showwarning

    def show(message, cls, filename, lineno, file=None, line=None):
        if issubclass(cls, category):
            print(f"pendctl: warning: {message}", file=sys.stderr)
        else:
            shown(message, cls, filename, lineno, file, line)

    warnings.showwarning = show
    warnings.simplefilter("always", category)


class _Terminated(BaseException):
    """SIGTERM, raised in the main thread so that temporary files are removed on the way out."""


def _raise_terminated(signum, frame):
    raise _Terminated


@contextlib.contextmanager
def _terminate_as_exception():
    """SIGTERM unwinds the stack (``finally`` blocks run) instead of ending the process."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv=None) -> int:
    """Entry point of the ``pendctl`` console script."""
    from .flightdata import FlightDataError, FlightDataWarning

    try:
        with _terminate_as_exception():
            args = _build_parser().parse_args(argv)
            _prepare_outputs(args)
            with warnings.catch_warnings():
                _one_line_warnings(FlightDataWarning)
                return args.func(args)
    except _Terminated:
        print("pendctl: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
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
