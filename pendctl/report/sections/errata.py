"""The report's errata section: the table of :mod:`pendctl.derivation.errata`."""

from __future__ import annotations

from ..context import BuildContext
from ..document import Report

__all__ = ["errata_section"]


def errata_section(rep: Report, ctx: BuildContext) -> dict:
    """The errata table of pendctl.derivation (printed vs derived, sympy difference)."""
    rows = ctx.derivation["errata"]
    rep.section(
        "Errata of the paper",
        "Every place where the printed paper and the derivation disagree, or a printed value "
        "contradicts another. Printed is typed from the paper; derived is computed by "
        "pendctl.derivation (Kane's method in sympy); the difference is their sympy "
        "difference. Numbers are for Tables 1 and 2.",
    )
    table = [
        {
            "ID": r.id,
            "location": r.location,
            "printed": r.printed,
            "derived": r.derived,
            "printed − derived": r.difference,
            "status": r.status,
            "verified": r.verified,
            "note": r.note,
        }
        for r in rows
    ]
    rep.table(
        table,
        "errata",
        "Errata (also docs/errata.md).",
        math_columns=("printed", "derived", "printed − derived"),
        layout="records",
    )
    counts = {}
    for r in rows:
        counts[r.status] = counts.get(r.status, 0) + 1
    return {
        "errata": {
            "count": len(rows),
            "by_status": counts,
            "all_verified": all(r.verified for r in rows),
        }
    }
