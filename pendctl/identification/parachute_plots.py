"""Figures of the parachute identification: a flight beside a model, and identified curves.

:func:`plot_overlay` draws theta, V_n3,air and V_lat,air of a flight with a model's
outputs (paper Figs. 4, 8 and 9); :func:`plot_aero_curves` draws the identified C_N,
C_Nadot and C_A against alpha beside a database (Figs. 5-7). matplotlib is imported
only when a figure is drawn.
"""

from __future__ import annotations

import numpy as np

from ..core.plotting import control_plot, panel_axes
from ..flightdata import FlightData
from ..params import Parameters, parameter_set_argument
from .flight_model import OUTPUTS

__all__ = ["plot_overlay", "plot_aero_curves"]


def plot_overlay(flight: FlightData, simulated: dict, fig=None, title=None, label="model", ax=None):
    """theta, V_n3,air and V_lat,air of a flight with a model's outputs overlaid.

    ``ax``: the three panels (else drawn into ``fig``, or a new figure). Returns a
    :class:`control.ControlPlot` with ``axes`` of shape (3, 1).
    """
    grid = panel_axes(ax, (3, 1), fig=fig, figsize=(9, 7), sharex=True)
    axes, fig = grid[:, 0], grid[0, 0].figure
    t = flight.time_s
    labels = ("theta [deg]", "V_n3,air [ft/s]", "V_lat,air [ft/s]")
    for ax, key, ylabel in zip(axes, OUTPUTS, labels, strict=True):
        data, model = getattr(flight, key), simulated[key]
        if key == "theta_rad":
            data, model = np.degrees(data), np.degrees(model)
        ax.plot(t, data, color="0.45", lw=0.8, label="flight data")
        ax.plot(t, model, color="C3", lw=1.2, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    return control_plot(grid)


@parameter_set_argument("parameters")
def plot_aero_curves(parameters: Parameters, database=None, fig=None, ax=None):
    """C_N, C_Nadot and C_A of ``parameters`` against alpha beside a database curve.

    ``database`` defaults to :func:`pendctl.aero.example_database` (illustrative). ``ax``: the
    three panels (else drawn into ``fig``, or a new figure). Returns a
    :class:`control.ControlPlot` with ``axes`` of shape (1, 3).
    """
    from ..aero import CubicAero, example_database

    database = example_database() if database is None else database
    ident = CubicAero.from_params(parameters)
    alpha = np.linspace(-0.8, 0.8, 401)
    grid = panel_axes(ax, (1, 3), fig=fig, figsize=(11, 3.4))
    axes, fig = grid[0], grid[0, 0].figure
    deg = np.degrees(alpha)
    for ax, key, label in zip(
        axes, ("CN", "CNadot", "CA"), ("C_N", "C_Nadot [1/(rad/s)]", "C_A"), strict=True
    ):
        ax.plot(deg, getattr(ident, key)(alpha), label="identified model")
        ax.plot(deg, getattr(database, key)(alpha), "--", label="database (illustrative)")
        ax.set_xlabel("alpha [deg]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    return control_plot(grid)
