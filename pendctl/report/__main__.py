"""``python -m pendctl.report [FLIGHT.csv] --out reports``: build the engineering report.

Without a flight it is built on the synthetic CDT 3-11 / CDT 3-12 stand-ins (``make
reports``). Options: ``--holdout HOLDOUT.csv``, ``--params PRESET|FILE.toml|database`` (or
``--preset NAME``: the start of the identification), ``--fast`` (smaller problems, every
figure and table), ``--no-cache`` (recompute everything), ``--no-pdf``, ``--quiet`` (no
progress). Exit status 0 on success, 2 for bad usage or input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["main", "add_report_arguments", "run_report"]


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """The report's options (shared by ``python -m pendctl.report`` and ``pendctl report``)."""
    from ..params import PRESETS

    parser.add_argument(
        "flight",
        nargs="?",
        type=Path,
        metavar="FLIGHT.csv",
        help="training flight (flight-data CSV); default: the built-in CDT 3-11 stand-in",
    )
    parser.add_argument(
        "--holdout",
        type=Path,
        metavar="HOLDOUT.csv",
        help="holdout flight to predict and diagnose against (default with no FLIGHT: the "
        "CDT 3-12 stand-in; with a FLIGHT: none)",
    )
    start = parser.add_mutually_exclusive_group()
    start.add_argument(
        "--params",
        metavar="PRESET|FILE.toml|database",
        help="start of the identification: 'database' (Eqs. 5-6 fitted to the aerodynamic "
        "database, default), a preset or a parameter TOML; Table 1 from it, with the "
        "flight's sidecar over it",
    )
    start.add_argument(
        "--preset", choices=tuple(PRESETS), help="a preset as the start (same as --params NAME)"
    )
    parser.add_argument("--out", type=Path, default=Path("reports"), help="output folder")
    parser.add_argument(
        "--fast",
        action="store_true",
        help="smaller problems for a quick check (every figure and table)",
    )
    parser.add_argument("--no-cache", action="store_true", help="recompute everything")
    parser.add_argument("--no-pdf", action="store_true", help="skip the PDF")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def run_report(args) -> int:
    """Build the report from parsed :func:`add_report_arguments` options."""
    from .build import build_report

    build_report(
        args.out,
        flight=args.flight,
        holdout=args.holdout,
        start=args.preset or args.params or "database",
        fast=args.fast,
        use_cache=not args.no_cache,
        pdf=not args.no_pdf,
        progress=not args.quiet,
    )
    return 0


def main(argv=None) -> int:
    from ..flightdata import FlightDataError
    from ..params import ParameterError

    parser = argparse.ArgumentParser(
        prog="python -m pendctl.report",
        description="Build the engineering report (HTML, PDF, figures, tables) into --out.",
    )
    add_report_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run_report(args)
    except (ValueError, OSError, ParameterError, FlightDataError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"pendctl.report: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
