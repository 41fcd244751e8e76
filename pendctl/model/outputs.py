"""The measured channels of a flight record, from the full model's states.

A flight file carries theta, the CM's air-relative velocity along n3 and the magnitude of
its in-plane horizontal air-relative velocity (docs/flight-data.md); the winds are the
best estimate the record carries.
"""

from __future__ import annotations

import numpy as np

from .formulas import point_air_velocity

__all__ = ["measured_outputs", "canopy_angle_of_attack"]


def measured_outputs(u_fps, w_fps, theta_rad, wind_x_fps=0.0, wind_z_fps=0.0):
    """(theta_rad, v_down_air_fps, v_lat_air_fps) of a record from CM velocities.

    ``v_down_air_fps = w - W_z`` and ``v_lat_air_fps = |u - W_x|`` (the record's lateral
    channel is a speed: its sign is not measured).
    """
    return theta_rad, w_fps - wind_z_fps, np.abs(u_fps - wind_x_fps)


def canopy_angle_of_attack(u_fps, w_fps, theta_rad, theta_dot_rad_s, R_C_ft, wind_x_fps=0.0,
                           wind_z_fps=0.0):  # fmt: skip
    """(alpha_rad, V_inf_fps): the canopy's angle of attack and airspeed (vectorised)."""
    vx, vz = point_air_velocity(
        u_fps - wind_x_fps, w_fps - wind_z_fps, R_C_ft, theta_dot_rad_s,
        np.cos(theta_rad), np.sin(theta_rad),
    )  # fmt: skip
    return theta_rad - np.arctan2(vx, vz), np.hypot(vx, vz)
