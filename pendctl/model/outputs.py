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

__all__ = [
    "measured_outputs",
    "projected_outputs",
    "spatial_measured_outputs",
    "canopy_angle_of_attack",
]


def measured_outputs(u_fps, w_fps, theta_rad, wind_x_fps=0.0, wind_z_fps=0.0):
    """(theta_rad, v_down_air_fps, v_lat_air_fps) of a record from CM velocities.

    ``v_down_air_fps = w - W_z`` and ``v_lat_air_fps = |u - W_x|`` (the record's lateral
    channel is a speed: its sign is not measured).
    """
    return theta_rad, w_fps - wind_z_fps, np.abs(u_fps - wind_x_fps)


def projected_outputs(u_fps, v_fps, w_fps, theta_rad, phi_rad, wind_x_fps=0.0, wind_y_fps=0.0,
                      wind_z_fps=0.0):  # fmt: skip
    """(theta_rad, v_down_air_fps, v_lat_air_fps) of a record from the 3-D model's states.

    The record's plane is the (n1, n3) plane of :mod:`pendctl.model.spatial` (n1 along the
    plane azimuth, docs/flight-data.md). Its swing angle is the angle of the link's
    projection onto that plane from the vertical, positive towards +n1:
    ``atan2(b1 . n1, b1 . n3) = atan2(sin(theta), cos(theta) cos(phi))``;
    ``v_down_air_fps = w - W_z`` and ``v_lat_air_fps = |(u - W_x, v - W_y)|``, the
    magnitude of the horizontal air-relative velocity (docs/spatial.md, "The planar
    projection"). At phi = v = W_y = 0 these are :func:`measured_outputs` exactly.
    """
    theta = np.arctan2(np.sin(theta_rad), np.cos(theta_rad) * np.cos(phi_rad))
    return theta, w_fps - wind_z_fps, np.hypot(u_fps - wind_x_fps, v_fps - wind_y_fps)


def spatial_measured_outputs(u_fps, v_fps, w_fps, theta_rad, phi_rad, wind_x_fps=0.0,
                             wind_y_fps=0.0, wind_z_fps=0.0):  # fmt: skip
    """(theta, v_down_air, v_lat_air, phi, v_out_air) of a record from the 3-D model's states.

    The planar channels are :func:`projected_outputs` (what the recorded plane shows);
    the out-of-plane ones are the link's angle in the (n2, n3) plane,
    ``phi = atan2(-b1 . n2, b1 . n3)``, which is the spatial model's phi, and the signed
    ``v_out_air_fps = v - W_y`` (docs/flight-data.md, "Out-of-plane channels").
    """
    theta, v_down, v_lat = projected_outputs(
        u_fps, v_fps, w_fps, theta_rad, phi_rad, wind_x_fps, wind_y_fps, wind_z_fps
    )
    return theta, v_down, v_lat, phi_rad, v_fps - wind_y_fps


def canopy_angle_of_attack(u_fps, w_fps, theta_rad, theta_dot_rad_s, R_C_ft, wind_x_fps=0.0,
                           wind_z_fps=0.0):  # fmt: skip
    """(alpha_rad, V_inf_fps): the canopy's angle of attack and airspeed (vectorised)."""
    vx, vz = point_air_velocity(
        u_fps - wind_x_fps, w_fps - wind_z_fps, R_C_ft, theta_dot_rad_s,
        np.cos(theta_rad), np.sin(theta_rad),
    )  # fmt: skip
    return theta_rad - np.arctan2(vx, vz), np.hypot(vx, vz)
