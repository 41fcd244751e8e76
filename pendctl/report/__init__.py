"""The engineering report built by ``make reports`` (``python -m pendctl.report``).

:func:`build_report` computes every figure and table through the public API and writes a
self-contained HTML page, a PDF, the figures (PNG, SVG), the tables (CSV) and the numbers
(JSON), caching results by their inputs. :class:`Report` is the document they are written
into, usable on its own.
"""

from .build import FIGURES, TABLES, BuildResult, build_report
from .document import Report

__all__ = ["Report", "build_report", "BuildResult", "FIGURES", "TABLES"]
