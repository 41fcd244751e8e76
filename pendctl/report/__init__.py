"""The engineering report: figures, tables and the HTML document built by ``make reports``."""

from .document import Report

__all__ = ["Report"]
