"""The spatial model of one flight for the output-error estimator (docs/spatial.md).

A flight that carries the out-of-plane channels (docs/flight-data.md, "Out-of-plane
channels") is fitted with the dumbbell free in 3-D (:mod:`pendctl.model.spatial`),
integrated on the flight's grid by the same integrator as the planar model
(:meth:`pendctl.simulation.Simulator.run_spatial`). Its outputs are the planar channels
theta, V_n3,air, V_lat,air plus ``phi_rad`` and, when the record has it,
``v_out_air_fps``. The initial state adds the out-of-plane part,
:data:`OUT_OF_PLANE_STATE_NAMES`:

``phi0_rad, phi_dot0_rad_s``
    the link's tilt about n1 and its rate at the first sample;
``v_air0_fps``
    the CM's velocity along n2 relative to the air.

The wind along n2 is the record's north/east wind resolved with its plane azimuth
(:func:`~pendctl.flightdata.resolve_wind_to_plane`) when it has both, else zero; a steady
crosswind does not matter to the air-relative channels, a gust across the plane does.
"""

from __future__ import annotations

import numpy as np

from ..flightdata import FlightData, resolve_wind_to_plane
from ..flightdata.units import PHI, V_OUT
from ..params import Parameters, parameter_set_argument
from .flight_model import INITIAL_STATE_NAMES, OUTPUT_UNITS, OUTPUTS, FlightModel, _initial_rate

__all__ = ["OUT_OF_PLANE_STATE_NAMES", "OUT_OF_PLANE_BOUNDS", "SpatialFlightModel"]

#: The out-of-plane initial-state entries (after the planar ones).
OUT_OF_PLANE_STATE_NAMES = ("phi0_rad", "phi_dot0_rad_s", "v_air0_fps")
#: Their bounds, with the reasons of the planar ones (:data:`~pendctl.params.DEFAULT_BOUNDS`).
OUT_OF_PLANE_BOUNDS = {
    # the capsule hangs below the canopies (|phi| < 86 deg)
    "phi0_rad": (-1.5, 1.5),
    # well above any swing rate of a ~0.5 rad/s pendulum
    "phi_dot0_rad_s": (-1.5, 1.5),
    # horizontal CM speed relative to the air: below the descent speed scale
    "v_air0_fps": (-150.0, 150.0),
}
_UNITS = {PHI: "rad", V_OUT: "ft/s"}


class SpatialFlightModel(FlightModel):
    """The 3-D dumbbell on one flight with out-of-plane channels, as "parameters -> outputs".

    Parameters
    ----------
    flight : FlightData
        With ``phi_rad`` (and optionally ``v_out_air_fps``).
    params, free, initial_state, max_step_s
        As :class:`~pendctl.identification.flight_model.FlightModel`; ``free`` and
        ``initial_state`` may hold the out-of-plane entries too.
    """

    model_name = "spatial"
    initial_state_names = INITIAL_STATE_NAMES + OUT_OF_PLANE_STATE_NAMES
    extra_bounds = OUT_OF_PLANE_BOUNDS

    @parameter_set_argument(optional=True)
    def __init__(
        self,
        flight: FlightData,
        params: Parameters | None = None,
        free=None,
        initial_state=None,
        max_step_s: float = 0.05,
    ):
        if flight.phi_rad is None:
            raise ValueError(
                f"{flight.name or 'flight'}: the spatial model needs the out-of-plane "
                "channel phi_rad (docs/flight-data.md)"
            )
        extra = tuple(c for c in (PHI, V_OUT) if getattr(flight, c) is not None)
        self.output_names = OUTPUTS + extra
        self.output_units = OUTPUT_UNITS + tuple(_UNITS[c] for c in extra)
        self._wind_y = _crosswind(flight)
        super().__init__(flight, params, free, initial_state, max_step_s)

    def initial_state_guess(self) -> np.ndarray:
        """The planar guess, then (phi0, phi_dot0, v_air0) read off the first samples."""
        f = self.flight
        phi_dot0, phi0 = _initial_rate(f.time_s, f.phi_rad)
        v_air0 = 0.0 if f.v_out_air_fps is None else float(f.v_out_air_fps[0])
        return np.concatenate([super().initial_state_guess(), [phi0, phi_dot0, v_air0]])

    def states0(self, F) -> np.ndarray:
        """Spatial start states (B, 10) of full rows ``F``: air-relative values plus wind."""
        return self.sim.spatial_initial_state(
            super().states0(F),
            v_air_fps=F[:, 11],
            phi_rad=F[:, 9],
            phi_dot_rad_s=F[:, 10],
            wind_y0_fps=float(self._wind_y[0]),
        )

    def simulate_states(self, P) -> np.ndarray:
        """Simulated spatial states (B, N, 10) for free-parameter rows ``P``."""
        F = self.full_vectors(P)
        return self.sim.run_spatial(self.sim.pack(F[:, :5]), self.states0(F), self._wind_y)

    def _channels(self, F, signed_lateral: bool) -> dict:
        states = self.sim.run_spatial(self.sim.pack(F[:, :5]), self.states0(F), self._wind_y)
        ys = self.sim.spatial_outputs(states, self._wind_y)
        # ``signed_lateral`` changes nothing here: out of the plane V_lat,air =
        # |(u - W_x, v - W_y)| has no kink where u - W_x changes sign (only where both
        # parts vanish), so its own central differences are its sensitivities.
        return ys


def _crosswind(flight: FlightData) -> np.ndarray:
    """The wind along n2 on the flight's samples, ft/s (zero without north/east winds)."""
    north, east = flight.extras.get("wind_north_fps"), flight.extras.get("wind_east_fps")
    if north is None or east is None or flight.plane_azimuth_deg is None:
        return np.zeros(flight.n_samples)
    return resolve_wind_to_plane(north, east, flight.plane_azimuth_deg)[1]
