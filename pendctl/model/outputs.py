"""The measured channels of a flight record, from the full or the spatial model's states.

A flight file carries theta, the CM's air-relative velocity along n3 and the magnitude of
its in-plane horizontal air-relative velocity (docs/flight-data.md); the winds are the
best estimate the record carries. A record of the 3-D motion adds the link's second angle
phi and the CM's air-relative velocity along n2 (docs/flight-data.md, "Out-of-plane
channels").
"""

from __future__ import annotations

import numpy as np

from .formulas import point_air_velocity

__all__ = ["measured_outputs", "spatial_measured_outputs", "canopy_angle_of_attack"]


def measured_outputs(u_fps, w_fps, theta_rad, wind_x_fps=0.0, wind_z_fps=0.0):
    """(theta_rad, v_down_air_fps, v_lat_air_fps) of a record from CM velocities.

    ``v_down_air_fps = w - W_z`` and ``v_lat_air_fps = |u - W_x|`` (the record's lateral
    channel is a speed: its sign is not measured).
    """
    return theta_rad, w_fps - wind_z_fps, np.abs(u_fps - wind_x_fps)


def spatial_measured_outputs(u_fps, v_fps, w_fps, theta_rad, phi_rad, wind_x_fps=0.0,
                             wind_y_fps=0.0, wind_z_fps=0.0):  # fmt: skip
    """(theta, v_down_air, v_lat_air, phi, v_out_air) of a record from the spatial states.

    The planar channels are :func:`measured_outputs` of the in-plane components (theta
    and phi are the spatial model's angles, :mod:`pendctl.model.spatial`); the
    out-of-plane ones are ``phi`` and the signed ``v_out_air_fps = v - W_y``.
    """
    theta, v_down, v_lat = measured_outputs(u_fps, w_fps, theta_rad, wind_x_fps, wind_z_fps)
    return theta, v_down, v_lat, phi_rad, v_fps - wind_y_fps


def canopy_angle_of_attack(u_fps, w_fps, theta_rad, theta_dot_rad_s, R_C_ft, wind_x_fps=0.0,
                           wind_z_fps=0.0):  # fmt: skip
    """(alpha_rad, V_inf_fps): the canopy's angle of attack and airspeed (vectorised)."""
    vx, vz = point_air_velocity(
        u_fps - wind_x_fps, w_fps - wind_z_fps, R_C_ft, theta_dot_rad_s,
        np.cos(theta_rad), np.sin(theta_rad),
    )  # fmt: skip
    return theta_rad - np.arctan2(vx, vz), np.hypot(vx, vz)
