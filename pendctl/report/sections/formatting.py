"""Formatting shared by the report sections: numbers, eigenvalues, formulas and figures."""

from __future__ import annotations

import math

import numpy as np

from ...core.jsonsafe import to_json
from ..document import Report

__all__ = [
    "json_safe",
    "add_figure",
    "figure_of",
    "percent_text",
    "number_text",
    "eigenvalues_text",
    "display_tex",
]


def json_safe(obj):
    """Plain JSON types: numpy to Python, NaN/inf to None, complex to [re, im], tuples to lists.

    :func:`pendctl.core.jsonsafe.to_json` with ``nonfinite="null"``.
    """
    return to_json(obj, nonfinite="null")


def figure_of(obj):
    """The matplotlib Figure behind what a ``.plot()`` returned (Figure, Axes, array, ...)."""
    from matplotlib.figure import Figure

    if isinstance(obj, Figure):
        return obj
    if isinstance(obj, np.ndarray):
        return obj.flat[0].figure
    if isinstance(obj, list | tuple):
        return figure_of(obj[0])
    return obj.figure


def add_figure(rep: Report, plotted, name: str, caption: str):
    """Add the figure behind ``plotted`` to ``rep`` as ``name`` and close it."""
    import matplotlib.pyplot as plt

    fig = figure_of(plotted)
    rep.figure(fig, name, caption)
    plt.close(fig)


def percent_text(x) -> str:
    """A signed percentage, ``+1.2 %``, or ``n/a`` for None and non-finite values."""
    return "n/a" if x is None or not math.isfinite(x) else f"{x:+.1f} %"


def number_text(x, fmt=".4g") -> str:
    """``x`` in format ``fmt``, or ``n/a`` for None and non-finite values."""
    return "n/a" if x is None or not math.isfinite(float(x)) else format(float(x), fmt)


def eigenvalues_text(eigenvalues) -> str:
    """Eigenvalues as text, complex pairs as a ± bj."""
    out, seen = [], []
    for lam in eigenvalues:
        lam = complex(lam)
        if abs(lam.imag) <= 1e-12:
            out.append(f"{lam.real:.4g}")
            continue
        if any(abs(lam.conjugate() - s) < 1e-9 * max(1.0, abs(lam)) for s in seen):
            continue  # the partner of a pair already written
        seen.append(lam)
        out.append(f"{lam.real:.4g} ± {abs(lam.imag):.4g}j")
    return ", ".join(out)


def display_tex(tex: str) -> str:
    """sympy's names of the rate symbols (``theta_dot``) as dotted symbols."""
    return tex.replace(r"\theta_{dot}", r"\dot{\theta}")
