"""The engineering report built by ``make reports`` (``python -m pendctl.report``).

:func:`build_report` identifies a flight (the user's, or the built-in CDT 3-11 stand-in)
from a stated start, predicts its holdout, analyses the identified parameters and
diagnoses the flight, computing every figure and table through the public API; it writes
a self-contained HTML page, a PDF, the figures (PNG, SVG), the tables (CSV) and the numbers
(JSON), caching results by their inputs in a verified cache. :class:`Report` is the
document they are written into, usable on its own.
"""

from .build import FIGURES, TABLES, BuildResult, build_report
from .document import Report

__all__ = ["Report", "build_report", "BuildResult", "FIGURES", "TABLES"]
