"""The plotting convention of every ``.plot()``: ``ax=`` in, :class:`control.ControlPlot` out.

As python-control's plotting functions do, a pendctl ``.plot()`` draws into the axes it is
given (``ax=``: one Axes, or an array of them for a figure with several panels) or into a
new figure, and returns a :class:`control.ControlPlot`: ``.figure``, ``.axes`` (a 2-D array
of Axes, the layout of the panels), ``.lines`` (per panel, the list of its Line2D) and
``.legend``.

matplotlib and python-control are imported on first use only.
"""

from __future__ import annotations

import numpy as np

__all__ = ["panel_axes", "control_plot"]


def panel_axes(ax=None, shape=(1, 1), *, fig=None, figsize=None, **subplots):
    """The Axes of a plot with ``shape`` panels, as a 2-D array of that shape.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or array_like of Axes, optional
        Where to draw: as many Axes as panels (any nesting; taken in row-major order).
    shape : (int, int)
        Rows and columns of panels.
    fig : matplotlib.figure.Figure, optional
        With ``ax`` None: the figure to draw the panels into (a new one if None).
    figsize : (float, float), optional
        Size of a new figure, inches.
    **subplots
        Passed to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ...).

    Raises
    ------
    ValueError
        If ``ax`` holds a different number of Axes than there are panels, or both
        ``ax`` and ``fig`` are given.
    """
    rows, cols = shape
    if ax is not None:
        if fig is not None:
            raise ValueError("ax and fig: give one of them, not both")
        axes = np.array(ax, dtype=object).reshape(-1)
        if axes.size != rows * cols:
            raise ValueError(
                f"ax: this plot has {rows * cols} panel(s) ({rows} x {cols}), got {axes.size} Axes"
            )
        return axes.reshape(rows, cols)
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=figsize)
    return np.asarray(fig.subplots(rows, cols, squeeze=False, **subplots), dtype=object)


def control_plot(axes, legend=None):
    """A :class:`control.ControlPlot` of the drawn ``axes`` (2-D array, or one Axes).

    ``lines`` holds, per panel, the list of its Line2D; ``legend`` is the given legend, else
    the one legend of the panels (an array of them, None where a panel has none, if several
    panels have one).
    """
    import control as ct

    axes = np.array(axes, dtype=object)
    axes = axes.reshape(1, 1) if axes.ndim == 0 else np.atleast_2d(axes)
    lines = np.empty(axes.shape, dtype=object)
    legends = np.empty(axes.shape, dtype=object)
    for index, panel in np.ndenumerate(axes):
        lines[index] = list(panel.get_lines())
        legends[index] = panel.get_legend()
    if legend is None:
        present = [leg for leg in legends.flat if leg is not None]
        legend = present[0] if len(present) == 1 else (legends if present else None)
    return ct.ControlPlot(lines, axes, axes[0, 0].figure, legend)
