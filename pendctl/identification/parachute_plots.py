"""Figures of the parachute identification: a flight beside a model, and identified curves.

:func:`plot_overlay` draws theta, V_n3,air and V_lat,air of a flight with a model's
outputs (paper Figs. 4, 8 and 9); :func:`plot_aero_curves` draws the identified C_N,
C_Nadot and C_A against alpha beside a database (Figs. 5-7). matplotlib is imported
only when a figure is drawn.
"""

from __future__ import annotations

import numpy as np

from ..flightdata import FlightData
from ..params import Parameters
from .flight_model import OUTPUTS

__all__ = ["plot_overlay", "plot_aero_curves"]


def plot_overlay(flight: FlightData, simulated: dict, fig=None, title=None, label="model"):
    """theta, V_n3,air and V_lat,air of a flight with a model's outputs overlaid."""
    import matplotlib.pyplot as plt

    fig = fig or plt.figure(figsize=(9, 7))
    axes = fig.subplots(3, 1, sharex=True)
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
    return fig


def plot_aero_curves(parameters: Parameters, database=None, fig=None):
    """C_N, C_Nadot and C_A of ``parameters`` against alpha beside a database curve.

    ``database`` defaults to :func:`pendctl.aero.example_database` (illustrative).
    """
    import matplotlib.pyplot as plt

    from ..aero import CubicAero, example_database

    database = example_database() if database is None else database
    ident = CubicAero.from_params(parameters)
    alpha = np.linspace(-0.8, 0.8, 401)
    fig = fig or plt.figure(figsize=(11, 3.4))
    axes = fig.subplots(1, 3)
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
    return fig
