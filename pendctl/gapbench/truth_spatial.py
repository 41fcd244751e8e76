"""The ``out_of_plane`` truth flights: the dumbbell free in 3-D, seen in the recorded plane.

The flight is the 3-D model of :mod:`pendctl.model.spatial` (docs/spatial.md) with the
cubic aerodynamics of the truth vehicle: an axisymmetric canopy, whose pendulum plane is
transversely unstable (cdt311: 6.9-fold per period) and whose attractor is a steady
cone. It starts from the case's planar start turned into a swing plane at an azimuth
chi from the recorded plane, either tilted slightly out of that plane (coning onset) or
opened into an elliptic swing (a precessing plane), and flies through the recorded
plane's wind plus a share of the cross-plane wind. It is integrated by the compiled
model at a fifth of the diagnosis' step (0.01 s), and the record holds what a sensor in
the recorded plane sees, written here from the vectors and not with the diagnosis'
projection: the angle of the link's projection onto the recorded (n1, n3) plane, the
CM's air-relative velocity down and the magnitude of its horizontal air-relative velocity
(docs/effects_truth.md).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.integrator import integrate_batch
from ..model.spatial import run_spatial, spatial_aux, spatial_deriv
from ..models import pack_params
from ..params import G_FTPS2, Parameters, parameter_set_argument

__all__ = ["realise_out_of_plane", "spatial_truth"]

#: Integration steps per 0.1-s sample (0.01 s: 5 times finer than the diagnosis' 0.05 s).
_STEP_S = 0.01


def realise_out_of_plane(settings: dict, rng) -> dict:
    """One flight's draws: the swing plane's azimuth from the recorded plane, the side the
    tilt leans to and the sense of the ellipse."""
    chi = math.radians(settings["azimuth_max_deg"]) * rng.uniform(-1.0, 1.0)
    return {
        "azimuth_rad": chi,
        "tilt_sign": float(rng.choice((-1.0, 1.0))),
        "ellipse_sign": float(rng.choice((-1.0, 1.0))),
    }


def _start(params: Parameters, settings, realisation, planar_start, wind0):
    """The 3-D start: the planar start's swing turned to azimuth chi, tilted or opened."""
    x, z, u, w, th, thd = planar_start
    chi = realisation["azimuth_rad"]
    d = np.array([math.cos(chi), math.sin(chi)])  # swing direction (n1, n2)
    e = np.array([-math.sin(chi), math.cos(chi)])  # across the swing plane
    tilt = math.radians(settings["start_tilt_deg"]) * realisation["tilt_sign"]
    # An ellipse of axis ratio r: the transverse rate r * omega * amplitude at the start,
    # omega the gravity pendulum's frequency of the link.
    omega = math.sqrt(
        (params.m_C_slug * G_FTPS2 - params.W_C_lbf) / (params.m_C_slug * params.L_ft)
    )
    rate_e = settings["ellipse_ratio"] * realisation["ellipse_sign"] * omega * abs(th)
    h = math.sin(th) * d + math.sin(tilt) * e  # the link's horizontal projection
    hd = math.cos(th) * thd * d + rate_e * e
    b1 = np.array([h[0], h[1], math.sqrt(1.0 - h @ h)])
    b1_dot = np.array([hd[0], hd[1], -(h @ hd) / b1[2]])
    theta, phi = math.asin(b1[0]), math.atan2(-b1[1], b1[2])
    e_theta = np.array([math.cos(theta), math.sin(theta) * math.sin(phi),
                        -math.sin(theta) * math.cos(phi)])  # fmt: skip
    e_phi = np.array([0.0, -math.cos(phi), -math.sin(phi)])
    air = (u - wind0[0]) * d  # the planar start's air-relative drift, along the swing
    return np.array([
        x, 0.0, z, wind0[0] + air[0], wind0[1] + air[1], w, theta, phi,
        b1_dot @ e_theta, (b1_dot @ e_phi) / math.cos(theta),
    ])  # fmt: skip


@parameter_set_argument()
def spatial_truth(params, settings, realisation, wind, wind_perp, planar_start, time_s):
    """The clean record and the true motion of one ``out_of_plane`` flight.

    Parameters
    ----------
    params : Parameters
    settings, realisation : dict
        The effect's settings and this flight's draws (:func:`realise_out_of_plane`).
    wind : pendctl.simulation.Wind
        The recorded plane's winds (W_x, and W_z, known) on a uniform grid.
    wind_perp : ndarray or None
        The wind across the recorded plane on ``wind.time_s``; a share
        ``cross_wind_share`` of it blows.
    planar_start : array_like of 6
        The case's planar start ``x, z, u, w, theta, theta_dot`` (in the swing plane).
    time_s : ndarray
        The record's uniform sample times from 0.

    Returns
    -------
    clean : dict of the three channels; states : (N, 6) rigid-equivalent states in the
    recorded plane; truth : dict of the 3-D angles.
    """
    wt = wind.time_s
    perp = np.zeros_like(wt) if wind_perp is None else np.asarray(wind_perp, dtype=float)
    wy = settings["cross_wind_share"] * perp
    wind_dt = float(wt[1] - wt[0]) if wt.size > 1 else 1.0
    U = np.stack([wind.wind_plane_fps, wy, wind.wind_down_fps])[None]
    dt_s = float(time_s[1] - time_s[0])
    every = max(1, math.ceil(dt_s / _STEP_S - 1e-9))
    s0 = _start(params, settings, realisation, planar_start,
                (float(np.interp(0.0, wt, U[0, 0])), float(np.interp(0.0, wt, wy))))  # fmt: skip
    Y = integrate_batch(
        spatial_deriv, s0[None], pack_params(params)[None], U,
        spatial_aux(float(wt[0]), wind_dt), dt_s / every, (time_s.size - 1) * every, every,
        runner=run_spatial,
    )[0]  # fmt: skip
    if not np.all(np.isfinite(Y)):
        raise FloatingPointError("out_of_plane: the 3-D truth flight left the model's domain")
    theta, phi = Y[:, 6], Y[:, 7]
    b1 = np.stack([np.sin(theta), -np.cos(theta) * np.sin(phi), np.cos(theta) * np.cos(phi)])
    seen = np.arctan2(b1[0], b1[2])  # the link projected onto the recorded (n1, n3) plane
    wx_t = np.interp(time_s, wt, wind.wind_plane_fps)
    wy_t = np.interp(time_s, wt, wy)
    wz_t = np.interp(time_s, wt, wind.wind_down_fps)
    air_h = np.stack([Y[:, 3] - wx_t, Y[:, 4] - wy_t])
    clean = {
        "theta_rad": seen,
        "v_down_air_fps": Y[:, 5] - wz_t,
        "v_lat_air_fps": np.sqrt(np.sum(air_h**2, axis=0)),
    }
    states = np.column_stack([Y[:, 0], Y[:, 2], Y[:, 3], Y[:, 5], seen,
                              np.gradient(seen, time_s)])  # fmt: skip
    tilt = np.arccos(np.clip(b1[2], -1.0, 1.0))
    truth = {
        "theta_true_rad": seen,
        "phi_rad": phi,
        "tilt_rad": tilt,
        "swing_azimuth_rad": np.arctan2(b1[1], b1[0]),
        "v_out_air_fps": Y[:, 4] - wy_t,
        "wind_down_true_fps": wz_t,
        "rho_slug_ft3": np.full(time_s.size, params.rho_slug_ft3),
    }
    return clean, states, truth
