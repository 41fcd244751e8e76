"""Kane's method for the two-particle body of Fig. 2 (``sympy.physics.mechanics``).

The dumbbell is the canopy cluster P_C and the load P_L, a rigid massless rod of length L
between them, moving in the vertical plane: coordinates (x, z, theta) of the mass centre
B* and the rod, speeds (u, w, theta_dot). The weights act along +n3, the aerodynamic
resultant (``A_x``, ``A_z``, symbols here; closed in :mod:`.closure`) at the canopy.

In the inertia the particles sit at ``P_C = B* - Rbar_C b1`` and ``P_L = B* + Rbar_L b1``;
with the mass-centre condition ``m_C Rbar_C = m_L Rbar_L``, ``Rbar_C + Rbar_L = L`` and
``W_L = m_L g`` Kane's equations are Eq. 1 and Eq. 2, and Eq. 2 contains neither arm.

Examples
--------
>>> km = kane_model()
>>> km
KaneModel(q=(x, z, theta), u=(u, w, theta_dot), particles=(P_C, P_L))
>>> km.accelerations.shape
(3, 1)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import sympy as sp
from sympy.physics.mechanics import (
    KanesMethod,
    Particle,
    Point,
    ReferenceFrame,
    dynamicsymbols,
)

from .symbols import SYM

__all__ = ["KaneModel", "kane_model"]


@dataclass(frozen=True)
class KaneModel:
    """Kane's equations of the two-particle body (Fig. 2) and their reduction.

    Attributes
    ----------
    frame_N, frame_B : sympy.physics.mechanics.ReferenceFrame
        Newtonian frame (n1 horizontal, n3 down) and body frame (b1 from P_C to P_L).
    mass_matrix, forcing : sympy.ImmutableMatrix
        ``M(q) u_dot = f(q, u)`` for the speeds (u, w, theta_dot), with general lever arms
        ``Rbar_C, Rbar_L`` and the aerodynamic resultant (``A_x``, ``A_z``) as symbols.
    mass_matrix_cm, forcing_cm : sympy.ImmutableMatrix
        The same with the mass-centre condition ``m_C Rbar_C = m_L Rbar_L`` and
        ``m_L = W_L / g``.
    accelerations : sympy.ImmutableMatrix
        ``(u_dot, w_dot, theta_ddot)`` in the plain state symbols of :data:`SYM`
        (Eq. 1 and Eq. 2 solved for the accelerations).
    canopy_velocity : tuple of sympy.Expr
        Inertial velocity of P_C along (n1, n3), lever arm ``Rbar_C``.
    kane : sympy.physics.mechanics.KanesMethod
        The underlying object.
    """

    frame_N: ReferenceFrame
    frame_B: ReferenceFrame
    mass_matrix: sp.ImmutableMatrix
    forcing: sp.ImmutableMatrix
    mass_matrix_cm: sp.ImmutableMatrix
    forcing_cm: sp.ImmutableMatrix
    accelerations: sp.ImmutableMatrix
    canopy_velocity: tuple
    kane: KanesMethod = field(repr=False)

    def __repr__(self) -> str:
        return "KaneModel(q=(x, z, theta), u=(u, w, theta_dot), particles=(P_C, P_L))"


def _mass_centre_subs() -> dict:
    """Rbar_C, Rbar_L from m_C Rbar_C = m_L Rbar_L and Rbar_C + Rbar_L = L, with m_L = W_L/g."""
    (solution,) = sp.solve(
        [SYM.m_C * SYM.Rbar_C - SYM.m_L * SYM.Rbar_L, SYM.Rbar_C + SYM.Rbar_L - SYM.L],
        [SYM.Rbar_C, SYM.Rbar_L],
        dict=True,
    )
    return {key: value.subs(SYM.m_L, SYM.W_L / SYM.g) for key, value in solution.items()}


def _kinematics(coordinates, speeds):
    """Frames N, B and the particle points P_C, P_L with their velocities in N."""
    xq, zq, thq = coordinates
    uq, wq, thdq = speeds
    N = ReferenceFrame("N", indices=("1", "2", "3"))
    # A rotation by theta - pi/2 about n2 takes (n1, n3) to (b1, b3) with
    # b1 = sin(theta) n1 + cos(theta) n3 and b3 = -cos(theta) n1 + sin(theta) n3 (Fig. 2).
    B = N.orientnew("B", "Axis", (thq - sp.pi / 2, N.y), indices=("1", "2", "3"))
    B.set_ang_vel(N, thdq * N.y)
    origin = Point("O")
    origin.set_vel(N, 0)
    cm = origin.locatenew("Bstar", xq * N.x + zq * N.z)
    cm.set_vel(N, uq * N.x + wq * N.z)
    P_C = cm.locatenew("P_C", -SYM.Rbar_C * B.x)
    P_C.v2pt_theory(cm, N, B)
    P_L = cm.locatenew("P_L", SYM.Rbar_L * B.x)
    P_L.v2pt_theory(cm, N, B)
    return N, B, P_C, P_L


def _loads(N, B, P_C, P_L) -> list:
    """Weights along +n3; the aerodynamic resultant at the canopy.

    C_A acts along -b1 and C_N along -b3, i.e. ``-A_x b1 + A_z b3`` with
    ``A_z = -n q S C_N,total`` (Eq. 4).
    """
    return [
        (P_C, SYM.W_C * N.z - SYM.A_x * B.x + SYM.A_z * B.z),
        (P_L, SYM.W_L * N.z),
    ]


def _kanes_equations(coordinates, speeds, N, B, P_C, P_L) -> KanesMethod:
    """Kane's equations of the two particles, speeds (u, w, theta_dot) = d/dt (x, z, theta)."""
    kane = KanesMethod(
        N,
        q_ind=list(coordinates),
        u_ind=list(speeds),
        kd_eqs=[q.diff() - u for q, u in zip(coordinates, speeds, strict=True)],
    )
    particles = [Particle("pC", P_C, SYM.m_C), Particle("pL", P_L, SYM.m_L)]
    kane.kanes_equations(particles, _loads(N, B, P_C, P_L))
    return kane


def _at_mass_centre(matrix) -> sp.ImmutableMatrix:
    """``matrix`` with the mass-centre lever arms and ``m_L = W_L / g``."""
    to_weight = {SYM.m_L: SYM.W_L / SYM.g}
    return sp.ImmutableMatrix(sp.simplify(matrix.subs(_mass_centre_subs()).subs(to_weight)))


@functools.lru_cache(maxsize=1)
def kane_model() -> KaneModel:
    """Kane's equations of the dumbbell (cached; about 1 s on first call).

    Examples
    --------
    >>> km = kane_model()
    >>> km.mass_matrix_cm[0, 2]
    0
    """
    coordinates = dynamicsymbols("x z theta")
    speeds = dynamicsymbols("u w thetadot")
    N, B, P_C, P_L = _kinematics(coordinates, speeds)
    kane = _kanes_equations(coordinates, speeds, N, B, P_C, P_L)
    plain = (SYM.x, SYM.z, SYM.theta, SYM.u, SYM.w, SYM.theta_dot)
    to_plain = dict(zip((*coordinates, *speeds), plain, strict=True))
    M = sp.ImmutableMatrix(sp.simplify(kane.mass_matrix.subs(to_plain)))
    f = sp.ImmutableMatrix(sp.simplify(kane.forcing.subs(to_plain)))
    M_cm, f_cm = _at_mass_centre(M), _at_mass_centre(f)
    accelerations = sp.ImmutableMatrix(sp.simplify(M_cm.LUsolve(f_cm)))
    v_C = P_C.vel(N)
    canopy_velocity = tuple(sp.simplify(v_C.dot(e).subs(to_plain)) for e in (N.x, N.z))
    return KaneModel(N, B, M, f, M_cm, f_cm, accelerations, canopy_velocity, kane)
