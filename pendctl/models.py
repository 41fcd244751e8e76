"""The two models: the full planar 3-DOF dumbbell and the rotational-only model of Eq. 14.

Full model (docs/conventions.md): states ``x_ft, z_ft`` (CM position, z down), ``u_fps, w_fps``
(CM inertial velocity along n1, n3), ``theta_rad, theta_dot_rad_s``; inputs the in-plane
horizontal wind W_x (+n1) and the vertical wind W_z (+down). Eq. 1 moves the CM, Eq. 2
turns the body, and the canopy's air-relative velocity sets q, alpha and the forces.

Rotational model: Eq. 2 with V_inf held at the steady-descent value and alpha from Eq. 13.
Split as in Eq. 14 it reads

    theta_ddot + b theta_dot + k1 theta + n(theta, theta_dot) = 0,
    n(theta, theta_dot) = k (sin theta - theta) + K3 (theta + tau theta_dot)^3,

with k = (m_C g - W_C)/(m_C L), c = n_chutes q S/(m_C L), tau = R_C / V_ss,
b = -c (s C_Nadot + C_N_alpha tau / 2), k1 = k - c C_N_alpha / 2, K3 = c C_N_alpha/(2 alpha_o^2)
and s the unsteady-term sign (+1 pinned). :mod:`pendctl.derivation` derives the same
from Kane's equations; the tests hold the two against each other.

The compiled right-hand sides of :mod:`pendctl.model.planar` are the fast path; the
functions here evaluate them at one state, and the python-control adapters expose the
same equations as :class:`control.NonlinearIOSystem` objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .aero import unsteady_sign
from .core.arguments import renamed_arguments
from .model import planar as K
from .model.outputs import canopy_angle_of_attack, measured_outputs
from .params import G_FTPS2, Parameters, parameter_set_argument

__all__ = [
    "FULL_STATES",
    "ROT_STATES",
    "FULL_INPUTS",
    "FULL_OUTPUTS",
    "ROT_INPUTS",
    "ROT_OUTPUTS",
    "pack_params",
    "RotationalCoefficients",
    "rotational_coefficients",
    "full_rhs",
    "rotational_rhs",
    "air_relative",
    "full_iosys",
    "rotational_iosys",
    "steady_descent_state",
]

FULL_STATES = K.FULL_STATES
ROT_STATES = K.ROT_STATES
# Signal names of the python-control adapters (and of SimulationResult.to_control()).
FULL_INPUTS = ("wind_x_fps", "wind_z_fps")
FULL_OUTPUTS = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")
ROT_INPUTS = ("moment_rad_s2",)
ROT_OUTPUTS = ("theta_rad",)


@parameter_set_argument()
def pack_params(params: Parameters, eq11_sign: bool = False, altitude0_ft: float = 0.0):
    """The compiled models' parameter row (layout ``pendctl.model.planar.P_*``)."""
    P = np.empty(K.N_P)
    P[K.P_S] = params.S_ref_ft2
    P[K.P_L] = params.L_ft
    P[K.P_WL] = params.W_L_lbf
    P[K.P_WC] = params.W_C_lbf
    P[K.P_MC] = params.m_C_slug
    P[K.P_RC] = params.R_C_ft
    P[K.P_N] = params.n_chutes
    P[K.P_RHO] = params.rho_slug_ft3
    P[K.P_CA0] = params.CA0
    P[K.P_CAA] = params.CA_alpha
    P[K.P_AO] = params.alpha_o
    P[K.P_CNA] = params.CN_alpha
    P[K.P_CNAD] = params.CN_alphadot
    P[K.P_ML] = params.m_L_slug
    P[K.P_G] = G_FTPS2
    P[K.P_SIGN] = unsteady_sign(eq11_sign)
    P[K.P_VSS] = params.V_ss_fps
    P[K.P_H0] = altitude0_ft
    return P


@dataclass(frozen=True)
class RotationalCoefficients:
    """Numbers of the Eq. 14 split and of Eq. 19 for one parameter set (see module doc).

    Attributes
    ----------
    k_s2 : float
        Gravity stiffness (m_C g - W_C)/(m_C L), 1/s^2.
    c_s2 : float
        Aerodynamic scale n q S / (m_C L), 1/s^2.
    tau_s : float
        R_C / V_ss, s (alpha = theta + tau theta_dot).
    b, k1, K3 : float
        Linear damping (1/s), linear stiffness (1/s^2), coefficient of alpha^3 (1/s^2).
    k2, a1, a2, a3 : float
        Eq. 19: k2 = K3 - k/6 (sin truncated at cubic order), k2 a1 = 3 tau K3,
        k2 a2 = 3 tau^2 K3, k2 a3 = tau^3 K3.
    """

    k_s2: float
    c_s2: float
    tau_s: float
    V_ss_fps: float
    b: float
    k1: float
    K3: float
    k2: float
    a1: float
    a2: float
    a3: float

    def nonlinear(self, theta, theta_dot):
        """n(theta, theta_dot) of Eq. 14 with the full sin(theta)."""
        theta = np.asarray(theta, dtype=float)
        alpha = theta + self.tau_s * np.asarray(theta_dot, dtype=float)
        return self.k_s2 * (np.sin(theta) - theta) + self.K3 * alpha**3

    def nonlinear_cubic(self, theta, theta_dot):
        """n(theta, theta_dot) with sin truncated at cubic order (Eq. 12), as Eq. 19 uses it."""
        theta = np.asarray(theta, dtype=float)
        alpha = theta + self.tau_s * np.asarray(theta_dot, dtype=float)
        return -self.k_s2 * theta**3 / 6.0 + self.K3 * alpha**3

    def as_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in ("b", "k1", "k2", "a1", "a2", "a3")}


@parameter_set_argument()
def rotational_coefficients(params: Parameters, eq11_sign: bool = False) -> RotationalCoefficients:
    """Coefficients of the Eq. 14 split and Eq. 19 for ``params`` (pinned sign by default).

    Examples
    --------
    >>> import pendctl
    >>> co = rotational_coefficients(pendctl.preset("cdt311"))
    >>> co.b < 0 < co.k1       # unstable focus at the origin, restoring linear stiffness
    True
    """
    s = unsteady_sign(eq11_sign)
    mL = params.m_C_slug * params.L_ft
    k = (params.m_C_slug * G_FTPS2 - params.W_C_lbf) / mL
    c = params.n_chutes * params.q_ss_psf * params.S_ref_ft2 / mL
    tau = params.R_C_ft / params.V_ss_fps
    b = -c * (s * params.CN_alphadot + params.CN_alpha * tau / 2.0)
    k1 = k - c * params.CN_alpha / 2.0
    K3 = c * params.CN_alpha / (2.0 * params.alpha_o**2)
    k2 = K3 - k / 6.0
    return RotationalCoefficients(
        k_s2=k,
        c_s2=c,
        tau_s=tau,
        V_ss_fps=params.V_ss_fps,
        b=b,
        k1=k1,
        K3=K3,
        k2=k2,
        a1=3.0 * tau * K3 / k2,
        a2=3.0 * tau**2 * K3 / k2,
        a3=tau**3 * K3 / k2,
    )


@parameter_set_argument()
def full_rhs(t, state, params: Parameters, wind_x_fps=0.0, wind_z_fps=0.0, eq11_sign=False):
    """ds/dt of the full model at one state (the compiled right-hand side, called once)."""
    out = np.empty(6)
    wind = np.array([[float(wind_x_fps)], [float(wind_z_fps)]])
    K.full_deriv(
        float(t), np.asarray(state, dtype=float), pack_params(params, eq11_sign), wind,
        K.planar_aux(), out,
    )  # fmt: skip
    return out


@parameter_set_argument()
def rotational_rhs(t, state, params: Parameters, eq11_sign=False):
    """d(theta, theta_dot)/dt of the rotational model at one state."""
    out = np.empty(2)
    K.rot_deriv(
        float(t), np.asarray(state, dtype=float), pack_params(params, eq11_sign),
        np.empty((0, 0)), K.planar_aux(), out,
    )  # fmt: skip
    return out


@parameter_set_argument()
def air_relative(states, params: Parameters, wind_x_fps=0.0, wind_z_fps=0.0):
    """Measured outputs and aerodynamic angles from full-model states (vectorised).

    Returns a dict with ``v_down_air_fps`` (w - W_z), ``v_lat_air_fps`` (|u - W_x|),
    ``alpha_rad`` and ``V_inf_fps`` (canopy airspeed).
    """
    s = np.asarray(states, dtype=float)
    u, w, th, thd = s[..., 2], s[..., 3], s[..., 4], s[..., 5]
    _, v_down, v_lat = measured_outputs(u, w, th, wind_x_fps, wind_z_fps)
    alpha, airspeed = canopy_angle_of_attack(u, w, th, thd, params.R_C_ft, wind_x_fps, wind_z_fps)
    return {
        "v_down_air_fps": v_down,
        "v_lat_air_fps": v_lat,
        "alpha_rad": alpha,
        "V_inf_fps": airspeed,
    }


@renamed_arguments(theta0="theta0_rad", theta_dot0="theta_dot0_rad_s")
@parameter_set_argument()
def steady_descent_state(
    params: Parameters, theta0_rad=0.0, theta_dot0_rad_s=0.0, wind_x_fps=0.0
) -> np.ndarray:
    """Full-model state of the steady vertical descent at V_ss, drifting with the wind."""
    return np.array([0.0, 0.0, wind_x_fps, params.V_ss_fps, theta0_rad, theta_dot0_rad_s])


@parameter_set_argument()
def full_iosys(params: Parameters, eq11_sign: bool = False, name: str = "pendulum_full"):
    """The full model as a :class:`control.NonlinearIOSystem`.

    Inputs ``wind_x_fps, wind_z_fps``; states :data:`FULL_STATES`; outputs
    ``theta_rad, v_down_air_fps, v_lat_air_fps``.

    Examples
    --------
    >>> import control as ct, numpy as np, pendctl
    >>> p = pendctl.preset("cdt311")
    >>> sys = full_iosys(p)
    >>> t = np.linspace(0, 10, 11)
    >>> r = ct.input_output_response(sys, t, 0, steady_descent_state(p, 0.05))
    >>> r.outputs.shape
    (3, 11)
    """
    import control as ct

    P = pack_params(params, eq11_sign)
    aux = K.planar_aux()

    def updfcn(t, x, u, _params):
        out = np.empty(6)
        wind = np.array([[float(u[0])], [float(u[1])]])
        K.full_deriv(float(t), np.asarray(x, dtype=float), P, wind, aux, out)
        return out

    def outfcn(t, x, u, _params):
        return np.array(measured_outputs(x[2], x[3], x[4], u[0], u[1]))

    return ct.nlsys(
        updfcn,
        outfcn,
        inputs=list(FULL_INPUTS),
        states=list(FULL_STATES),
        outputs=list(FULL_OUTPUTS),
        name=name,
    )


@parameter_set_argument()
def rotational_iosys(params: Parameters, eq11_sign: bool = False, name="pendulum_rotational"):
    """The rotational model as a :class:`control.NonlinearIOSystem`.

    One input, ``moment_rad_s2``: an angular acceleration added to theta_ddot (zero for the
    free pendulum; the describing-function loop closes through it). Output ``theta_rad``.
    """
    import control as ct

    P = pack_params(params, eq11_sign)
    aux = K.planar_aux()
    no_input = np.empty((0, 0))

    def updfcn(t, x, u, _params):
        out = np.empty(2)
        K.rot_deriv(float(t), np.asarray(x, dtype=float), P, no_input, aux, out)
        out[1] += float(u[0])
        return out

    return ct.nlsys(
        updfcn,
        lambda t, x, u, _p: np.array([x[0]]),
        inputs=list(ROT_INPUTS),
        states=list(ROT_STATES),
        outputs=list(ROT_OUTPUTS),
        name=name,
    )


@parameter_set_argument()
def natural_frequency_rad_s(params: Parameters) -> float:
    """Small-amplitude frequency sqrt(k1) of the rotational model, rad/s (NaN if k1 <= 0)."""
    k1 = rotational_coefficients(params).k1
    return math.sqrt(k1) if k1 > 0 else float("nan")
