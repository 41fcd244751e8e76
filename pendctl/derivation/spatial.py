"""Kane's method for the dumbbell free in 3-D (``sympy.physics.mechanics``).

The two particles of Fig. 2 (canopy cluster P_C, capsule P_L) on a rigid massless link,
now free in space: coordinates (x, y, z) of the mass centre B* and two tilt angles of the
link, phi about n1 and then theta about the tilted a2, so that

    b1 = sin(theta) n1 - cos(theta) sin(phi) n2 + cos(theta) cos(phi) n3

is the planar b1 of docs/conventions.md at phi = 0 (docs/spatial.md says why these
angles). Speeds (u, v, w, theta_dot, phi_dot) are the coordinates' rates. The weights act
along +n3 and the aerodynamic resultant ``(F_1, F_2, F_3)`` at the canopy; Kane's
equations with the mass-centre condition are :func:`spatial_kane_model`. The aerodynamic
closure (:func:`spatial_aerodynamic_force`) generalises the planar one: axial force
-n q S C_A(alpha_t) b1 and normal force -n q S C_N(alpha_t) e_N in the plane of the link
and the canopy's air-relative velocity (alpha_t the total angle of attack), and the
unsteady term -s n q S C_Nadot db1/dt, which is the pinned -s C_Nadot theta_dot of the
plane. :func:`spatial_model_rhs` is the closed right-hand side, :func:`spatial_rhs_function`
its lambdified form, against which the tests hold the compiled
:func:`pendctl.model.spatial.spatial_deriv`.

Examples
--------
>>> km = spatial_kane_model()
>>> km
SpatialKaneModel(q=(x, y, z, theta, phi), u=(u, v, w, theta_dot, phi_dot), particles=(P_C, P_L))
>>> km.mass_matrix_cm[4, 4]  # the link's inertia about a horizontal axis, times cos^2
L**2*W_L*m_C*cos(theta)**2/(W_L + g*m_C)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import sympy as sp
from sympy.physics.mechanics import (
    KanesMethod,
    Particle,
    Point,
    ReferenceFrame,
    dynamicsymbols,
)

from ..params import Parameters, parameter_set_argument
from .closure import _LAMBDA_ARGS, _TABLE1_RC, CA_eq5, CN_eq6, _param_values
from .kane import _mass_centre_subs
from .symbols import SYM

__all__ = [
    "SPATIAL_SYM",
    "SpatialKaneModel",
    "spatial_kane_model",
    "spatial_aerodynamic_force",
    "spatial_model_rhs",
    "spatial_rhs_function",
]

_real = {"real": True}

#: The symbols the 3-D derivation adds to :data:`~.symbols.SYM`.
SPATIAL_SYM = SimpleNamespace(
    y=sp.Symbol("y", **_real),
    v=sp.Symbol("v", **_real),
    phi=sp.Symbol("phi", **_real),
    phi_dot=sp.Symbol("phidot", **_real),
    W_y=sp.Symbol("W_y", **_real),
    F=sp.symbols("F_1 F_2 F_3", real=True),
)

#: The plain state symbols, ordered as :data:`pendctl.model.spatial.SPATIAL_STATES`.
_STATE = (
    SYM.x, SPATIAL_SYM.y, SYM.z, SYM.u, SPATIAL_SYM.v, SYM.w,
    SYM.theta, SPATIAL_SYM.phi, SYM.theta_dot, SPATIAL_SYM.phi_dot,
)  # fmt: skip
_WIND = (SYM.W_x, SPATIAL_SYM.W_y, SYM.W_z)


@dataclass(frozen=True)
class SpatialKaneModel:
    """Kane's equations of the two particles free in 3-D.

    Attributes
    ----------
    frame_N, frame_B : sympy.physics.mechanics.ReferenceFrame
        Newtonian frame (n3 down) and link frame (b1 from P_C to P_L).
    mass_matrix_cm, forcing_cm : sympy.ImmutableMatrix
        ``M(q) u_dot = f(q, u)`` for the speeds (u, v, w, theta_dot, phi_dot) with the
        mass-centre lever arms, ``m_L = W_L / g`` and the aerodynamic force ``F_1, F_2,
        F_3`` (components in n) as symbols.
    accelerations : sympy.ImmutableMatrix
        The speeds' rates solved from them, in the plain symbols.
    link_direction, link_rate : tuple of sympy.Expr
        b1 and db1/dt in n.
    kane : KanesMethod
    """

    frame_N: ReferenceFrame
    frame_B: ReferenceFrame
    mass_matrix_cm: sp.ImmutableMatrix
    forcing_cm: sp.ImmutableMatrix
    accelerations: sp.ImmutableMatrix
    link_direction: tuple
    link_rate: tuple
    kane: KanesMethod = field(repr=False)

    def __repr__(self) -> str:
        return (
            "SpatialKaneModel(q=(x, y, z, theta, phi), u=(u, v, w, theta_dot, phi_dot), "
            "particles=(P_C, P_L))"
        )


def _kinematics(coordinates, speeds):
    """Frames N, A, B and the particle points with their velocities in N."""
    xq, yq, zq, thq, phq = coordinates
    uq, vq, wq, thdq, phdq = speeds
    N = ReferenceFrame("N", indices=("1", "2", "3"))
    # Tilt phi about n1, then theta - pi/2 about the tilted a2: at phi = 0 this is the
    # planar rotation of pendctl.derivation.kane (b1 = sin(theta) n1 + cos(theta) n3).
    A = N.orientnew("A", "Axis", (phq, N.x))
    B = A.orientnew("B", "Axis", (thq - sp.pi / 2, A.y), indices=("1", "2", "3"))
    B.set_ang_vel(N, phdq * N.x + thdq * A.y)
    origin = Point("O")
    origin.set_vel(N, 0)
    cm = origin.locatenew("Bstar", xq * N.x + yq * N.y + zq * N.z)
    cm.set_vel(N, uq * N.x + vq * N.y + wq * N.z)
    P_C = cm.locatenew("P_C", -SYM.Rbar_C * B.x)
    P_C.v2pt_theory(cm, N, B)
    P_L = cm.locatenew("P_L", SYM.Rbar_L * B.x)
    P_L.v2pt_theory(cm, N, B)
    return N, B, P_C, P_L


def _loads(N, P_C, P_L) -> list:
    """Weights along +n3; the aerodynamic resultant (F_1, F_2, F_3) at the canopy."""
    F1, F2, F3 = SPATIAL_SYM.F
    return [
        (P_C, SYM.W_C * N.z + F1 * N.x + F2 * N.y + F3 * N.z),
        (P_L, SYM.W_L * N.z),
    ]


def _kanes_equations(coordinates, speeds, N, P_C, P_L) -> KanesMethod:
    """Kane's equations of the two particles, speeds = d/dt coordinates."""
    kane = KanesMethod(
        N,
        q_ind=list(coordinates),
        u_ind=list(speeds),
        kd_eqs=[q.diff() - u for q, u in zip(coordinates, speeds, strict=True)],
    )
    particles = [Particle("pC", P_C, SYM.m_C), Particle("pL", P_L, SYM.m_L)]
    kane.kanes_equations(particles, _loads(N, P_C, P_L))
    return kane


def _at_mass_centre(matrix, to_plain) -> sp.ImmutableMatrix:
    """``matrix`` in the plain symbols with the mass-centre arms and ``m_L = W_L / g``."""
    plain = matrix.subs(to_plain).subs(_mass_centre_subs()).subs({SYM.m_L: SYM.W_L / SYM.g})
    return sp.ImmutableMatrix(plain.applyfunc(_tidy))


def _tidy(expr) -> sp.Expr:
    """A readable form at a fraction of ``simplify``'s cost: products of sines, factored."""
    return sp.factor(sp.cancel(sp.expand_trig(expr)))


def _in_frame(vector, frame, to_plain) -> tuple:
    return tuple(vector.dot(e).subs(to_plain) for e in (frame.x, frame.y, frame.z))


@functools.lru_cache(maxsize=1)
def spatial_kane_model() -> SpatialKaneModel:
    """Kane's equations of the dumbbell free in 3-D (cached; about a second on first call)."""
    coordinates = dynamicsymbols("x y z theta phi")
    speeds = dynamicsymbols("u v w thetadot phidot")
    N, B, P_C, P_L = _kinematics(coordinates, speeds)
    kane = _kanes_equations(coordinates, speeds, N, P_C, P_L)
    # Rates first: the speeds' derivatives are dynamicsymbols too.
    to_plain = dict(zip((*coordinates, *speeds), (*_STATE[:3], *_STATE[6:8], *_STATE[3:6],
                                                  *_STATE[8:]), strict=True))  # fmt: skip
    M = _at_mass_centre(kane.mass_matrix, to_plain)
    f = _at_mass_centre(kane.forcing, to_plain)
    accelerations = sp.ImmutableMatrix(M.LUsolve(f).applyfunc(_tidy))
    b1 = _in_frame(B.x, N, to_plain)
    b1_dot = _in_frame(B.x.dt(N).subs(dict(zip([q.diff() for q in coordinates], speeds,
                                               strict=True))), N, to_plain)  # fmt: skip
    return SpatialKaneModel(N, B, M, f, accelerations, b1, b1_dot, kane)


def spatial_aerodynamic_force(n=None) -> tuple:
    """The aerodynamic force on the canopy (components in n) in state and wind symbols.

    The canopy's air-relative velocity is ``V_cm - R_C db1/dt - W`` with the aerodynamic
    arm ``R_C = L - R_L`` (docs/conventions.md), ``alpha_t = atan2(|v_perp|, v . b1)``
    the total angle of attack and ``v_perp`` the flow normal to the link.

    Parameters
    ----------
    n : int or sympy.Expr, optional
        Number of canopies; the symbol ``n`` by default.

    Returns
    -------
    tuple of sympy.Expr
        ``(F_1, F_2, F_3)``.
    """
    n = SYM.n if n is None else n
    km = spatial_kane_model()
    b1 = sp.Matrix(km.link_direction)
    b1_dot = sp.Matrix(km.link_rate)
    V = sp.Matrix([SYM.u, SPATIAL_SYM.v, SYM.w])
    v = V - SYM.R_C * b1_dot - sp.Matrix(_WIND)
    v_par = v.dot(b1)
    v_perp = v - v_par * b1
    v_perp_norm = sp.sqrt(v_perp.dot(v_perp))
    q = SYM.rho * v.dot(v) / 2
    alpha_t = sp.atan2(v_perp_norm, v_par)
    nqs = n * q * SYM.S_ref
    F = (
        -nqs * CA_eq5(alpha_t) * b1
        - nqs * CN_eq6(alpha_t) * v_perp / v_perp_norm
        - SYM.s * nqs * SYM.CN_alphadot * b1_dot
    )
    return tuple(F)


@functools.lru_cache(maxsize=1)
def spatial_model_rhs() -> sp.ImmutableMatrix:
    """d/dt of the ten states: Kane's equations closed by the aerodynamics.

    Symbols: the states and winds, the :data:`~.symbols.PARAM_SYMBOLS`, ``g`` and ``s``.
    """
    acc = spatial_kane_model().accelerations
    force = dict(zip(SPATIAL_SYM.F, spatial_aerodynamic_force(), strict=True))
    closed = acc.subs(force).subs(_TABLE1_RC)
    return sp.ImmutableMatrix([SYM.u, SPATIAL_SYM.v, SYM.w, *closed[:3], SYM.theta_dot,
                               SPATIAL_SYM.phi_dot, *closed[3:]])  # fmt: skip


@functools.lru_cache(maxsize=1)
def _spatial_rhs_lambda():
    args = (*_STATE, *_WIND, *_LAMBDA_ARGS)
    return sp.lambdify(args, list(spatial_model_rhs()), "math", cse=True)


@parameter_set_argument()
def spatial_rhs_function(params: Parameters, eq11_sign: bool = False):
    """The derived 3-D right-hand side as a numeric callable.

    Returns
    -------
    callable
        ``f(t, state, wind_fps=(0, 0, 0)) -> ndarray (10,)``, the state ordered as
        :data:`pendctl.model.spatial.SPATIAL_STATES`, the wind (W_x, W_y, W_z) at the
        canopy in ft/s (W_z down positive).
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    fn = _spatial_rhs_lambda()
    values = _param_values(params, eq11_sign)

    def rhs(t, state, wind_fps=(0.0, 0.0, 0.0)):
        s = np.asarray(state, dtype=float)
        if s.shape != (10,):
            raise ValueError(f"state: expected shape (10,), got {s.shape}")
        wind = np.asarray(wind_fps, dtype=float)
        if wind.shape != (3,):
            raise ValueError(f"wind_fps: expected shape (3,), got {wind.shape}")
        return np.array(fn(*s, *wind, *values))

    return rhs
