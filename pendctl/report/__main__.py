"""``python -m pendctl.report --out reports``: build the engineering report (``make reports``).

Options: ``--fast`` (smaller problems, every figure and table), ``--no-cache`` (recompute
everything), ``--no-pdf``, ``--quiet`` (no progress lines). Exit status 0 on success, 2 for
bad usage.
"""

from __future__ import annotations

import argparse
import sys

from .build import build_report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m pendctl.report",
        description="Build the engineering report (HTML, PDF, figures, tables) into --out.",
    )
    parser.add_argument("--out", default="reports", help="output folder (default: reports)")
    parser.add_argument(
        "--fast",
        action="store_true",
        help="smaller problems for a quick check (every figure and table)",
    )
    parser.add_argument("--no-cache", action="store_true", help="recompute everything")
    parser.add_argument("--no-pdf", action="store_true", help="skip the PDF")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    args = parser.parse_args(argv)
    try:
        build_report(
            args.out,
            fast=args.fast,
            use_cache=not args.no_cache,
            pdf=not args.no_pdf,
            progress=not args.quiet,
        )
    except (ValueError, OSError) as exc:
        print(f"pendctl.report: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
