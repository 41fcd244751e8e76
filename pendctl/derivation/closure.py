"""Aerodynamic closure of Kane's equations: the full and the rotational model.

The aerodynamics of docs/conventions.md (Eqs. 3-6, C_N,total = C_N(alpha) - s C_Nadot
theta_dot) close the accelerations of :func:`~.kane.kane_model`. In the kinematics of the
aerodynamics (the canopy's air-relative velocity and Eq. 13) the canopy arm is
``R_C = L - R_L`` with Table 1's ``R_L``, not the mass-centre arm of the inertia
(erratum E1). :func:`full_model_rhs` and :func:`rotational_model_rhs` are the symbolic
right-hand sides, :func:`full_rhs_function` and :func:`rotational_rhs_function` their
lambdified numeric forms.

Examples
--------
>>> q_ss, V_ss = steady_descent()
>>> sp.simplify(SYM.n * q_ss * SYM.S_ref * CA_eq5(0) - (SYM.W_C + SYM.W_L))  # weight = drag
0
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp

from ..aero import unsteady_sign
from ..params import G_FTPS2, Parameters, parameter_set_argument
from .kane import kane_model
from .symbols import PARAM_SYMBOLS, SYM

__all__ = [
    "CA_eq5",
    "CN_eq6",
    "canopy_air_velocity",
    "aerodynamic_loads",
    "steady_descent",
    "full_model_rhs",
    "rotational_model_rhs",
    "full_rhs_function",
    "rotational_rhs_function",
]

#: Lambdified functions take the parameter symbols, then g and s.
_LAMBDA_ARGS = (*PARAM_SYMBOLS.values(), SYM.g, SYM.s)

#: The aerodynamic canopy arm in Table 1 symbols.
_TABLE1_RC = {SYM.R_C: SYM.L - SYM.R_L}


def _sign_subs(eq11_sign: bool | None) -> dict:
    """s kept (None), +1 (False, pinned) or -1 (True, printed)."""
    return {} if eq11_sign is None else {SYM.s: int(unsteady_sign(eq11_sign))}


def _param_values(params: Parameters, eq11_sign: bool) -> tuple:
    """Numbers for :data:`_LAMBDA_ARGS`."""
    values = [float(getattr(params, key)) for key in PARAM_SYMBOLS]
    return (*values, G_FTPS2, unsteady_sign(eq11_sign))


def CA_eq5(alpha):
    """C_A(alpha) of Eq. 5 in the Table 2 symbols."""
    a0 = SYM.alpha_o
    return SYM.CA0 + sp.Rational(1, 2) * SYM.CA_alpha * a0 * (alpha**2 / a0**2 - 1)


def CN_eq6(alpha):
    """C_N(alpha) of Eq. 6 in the Table 2 symbols."""
    a0 = SYM.alpha_o
    return SYM.CN_alpha / (2 * a0**2) * (alpha**3 - a0**2 * alpha)


def canopy_air_velocity():
    """Air-relative velocity of P_C along (n1, n3) with the aerodynamic lever arm R_C.

    It is Kane's inertial velocity of P_C with ``Rbar_C`` replaced by ``R_C = L - R_L``
    (docs/conventions.md), less the wind ``(W_x, W_z)``.
    """
    vx, vz = kane_model().canopy_velocity
    return (
        vx.subs(SYM.Rbar_C, SYM.R_C) - SYM.W_x,
        vz.subs(SYM.Rbar_C, SYM.R_C) - SYM.W_z,
    )


def aerodynamic_loads(n=None):
    """A_x, A_z, alpha and q of the full model in the state, wind and parameter symbols.

    Parameters
    ----------
    n : int or sympy.Expr, optional
        Number of canopies; the symbol ``n`` by default.

    Returns
    -------
    dict
        ``A_x``, ``A_z`` (Eqs. 3-4 with C_N,total), ``alpha`` (atan2 form), ``q``.
    """
    n = SYM.n if n is None else n
    vx, vz = canopy_air_velocity()
    q = SYM.rho * (vx**2 + vz**2) / 2
    alpha = SYM.theta - sp.atan2(vx, vz)
    CN_total = CN_eq6(alpha) - SYM.s * SYM.CN_alphadot * SYM.theta_dot
    return {
        "A_x": n * q * SYM.S_ref * CA_eq5(alpha),
        "A_z": -n * q * SYM.S_ref * CN_total,
        "alpha": alpha,
        "q": q,
    }


@functools.lru_cache(maxsize=1)
def steady_descent():
    """(q_ss, V_ss): Kane's w_dot = 0 at theta = theta_dot = 0, alpha = 0, solved for q.

    Gives ``W_C + W_L = n q S C_A(0)`` and ``V_ss = sqrt(2 q_ss / rho)``.
    """
    w_dot = kane_model().accelerations[1]
    at_rest = w_dot.subs(
        {
            SYM.A_x: SYM.n * SYM.q * SYM.S_ref * CA_eq5(0),
            SYM.A_z: 0,
            SYM.theta: 0,
        }
    )
    (q_ss,) = sp.solve(at_rest, SYM.q)
    return sp.simplify(q_ss), sp.sqrt(2 * sp.simplify(q_ss) / SYM.rho)


@functools.lru_cache(maxsize=1)
def full_model_rhs() -> sp.ImmutableMatrix:
    """d/dt of (x, z, u, w, theta, theta_dot): Kane's equations closed by the aerodynamics.

    Symbols: states and winds of :data:`SYM`, the :data:`PARAM_SYMBOLS`, ``g`` and ``s``.
    """
    acc = kane_model().accelerations
    loads = aerodynamic_loads()
    closed = acc.subs({SYM.A_x: loads["A_x"], SYM.A_z: loads["A_z"]}).subs(_TABLE1_RC)
    return sp.ImmutableMatrix([SYM.u, SYM.w, closed[0], closed[1], SYM.theta_dot, closed[2]])


@functools.lru_cache(maxsize=1)
def rotational_model_rhs() -> sp.ImmutableMatrix:
    """d/dt of (theta, theta_dot): Eq. 2 with V at steady descent and alpha from Eq. 13."""
    q_ss, V_ss = steady_descent()
    alpha = SYM.theta + SYM.R_C * SYM.theta_dot / SYM.V
    A_z = -SYM.n * SYM.q * SYM.S_ref * (CN_eq6(alpha) - SYM.s * SYM.CN_alphadot * SYM.theta_dot)
    theta_ddot = kane_model().accelerations[2].subs(SYM.A_z, A_z)
    theta_ddot = theta_ddot.subs({SYM.q: q_ss, SYM.V: V_ss}).subs(_TABLE1_RC)
    return sp.ImmutableMatrix([SYM.theta_dot, theta_ddot])


@functools.lru_cache(maxsize=1)
def _full_rhs_lambda():
    args = (SYM.x, SYM.z, SYM.u, SYM.w, SYM.theta, SYM.theta_dot, SYM.W_x, SYM.W_z)
    return sp.lambdify((*args, *_LAMBDA_ARGS), list(full_model_rhs()), "math", cse=True)


@functools.lru_cache(maxsize=1)
def _rot_rhs_lambda():
    args = (SYM.theta, SYM.theta_dot)
    return sp.lambdify((*args, *_LAMBDA_ARGS), list(rotational_model_rhs()), "math", cse=True)


@parameter_set_argument()
def full_rhs_function(params: Parameters, eq11_sign: bool = False):
    """The derived full-model right-hand side as a numeric callable.

    Returns
    -------
    callable
        ``f(t, state, wind_x_fps=0.0, wind_z_fps=0.0) -> ndarray (6,)`` with the state
        ordered as :data:`pendctl.models.FULL_STATES`.

    Examples
    --------
    >>> import pendctl
    >>> p = pendctl.preset("cdt311")
    >>> f = full_rhs_function(p)
    >>> bool(abs(f(0.0, [0, 0, 0, p.V_ss_fps, 0, 0])[3]) < 1e-12)  # steady descent
    True
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    fn = _full_rhs_lambda()
    values = _param_values(params, eq11_sign)

    def rhs(t, state, wind_x_fps=0.0, wind_z_fps=0.0):
        s = np.asarray(state, dtype=float)
        if s.shape != (6,):
            raise ValueError(f"state: expected shape (6,), got {s.shape}")
        return np.array(fn(*s, float(wind_x_fps), float(wind_z_fps), *values))

    return rhs


@parameter_set_argument()
def rotational_rhs_function(params: Parameters, eq11_sign: bool = False):
    """The derived rotational-model right-hand side as a numeric callable.

    Returns
    -------
    callable
        ``f(t, state) -> ndarray (2,)`` with ``state = (theta_rad, theta_dot_rad_s)``.
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    fn = _rot_rhs_lambda()
    values = _param_values(params, eq11_sign)

    def rhs(t, state):
        s = np.asarray(state, dtype=float)
        if s.shape != (2,):
            raise ValueError(f"state: expected shape (2,), got {s.shape}")
        return np.array(fn(*s, *values))

    return rhs
