"""Symbolic derivation of the planar dumbbell model and the paper's errata (sympy).

Kane's method (``sympy.physics.mechanics``, as in the paper's Ref. 9) applied to the
two-particle rigid body of Fig. 2 gives Eq. 1 and Eq. 2; the aerodynamics of
``conventions.md`` close them; substituting Eqs. 4, 6 and 13 with the airspeed held at
steady descent gives Eq. 11, the Eq. 14 split and the Eq. 19 coefficients. Nothing of
Eqs. 1-25 is typed in here except where it is labelled *printed*: those are the paper's
expressions, kept to be compared with the derived ones in :func:`errata_table`.

Two lever arms (deliberately different)
---------------------------------------
* In the inertia the particles sit at ``P_C = B* - Rbar_C b1`` and ``P_L = B* + Rbar_L b1``
  about the mass centre ``B*``: ``m_C Rbar_C = m_L Rbar_L``, ``Rbar_C + Rbar_L = L``. With
  that condition (and ``W_L = m_L g``) Eq. 2 no longer contains either lever arm.
* In the kinematics of the aerodynamics (the canopy's air-relative velocity and Eq. 13)
  ``R_C = L - R_L`` with Table 1's ``R_L = 114 ft``, as pinned by the conventions. Table 1's
  ``R_L`` is not ``m_C L / (m_C + m_L) = 111.43 ft``; this is erratum E1.

Unsteady-term sign: ``C_N,total = C_N(alpha) - s C_Nadot theta_dot`` with the symbol ``s``
(+1 pinned, -1 the sign printed in Eq. 11). Functions taking ``eq11_sign`` keep ``s``
symbolic for ``None``, use +1 for ``False`` and -1 for ``True``.

Examples
--------
>>> import pendctl
>>> from pendctl import derivation as d
>>> co = d.eq19_coefficients_numeric(pendctl.preset("cdt311"))
>>> co["b"] < 0 < co["k1"]
True
>>> d.SYM.s in d.eq14().damping.free_symbols
True
"""

from __future__ import annotations

import functools
import math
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

from .aero import unsteady_sign
from .params import G_FTPS2, Parameters, preset

__all__ = [
    "SYM",
    "PARAM_SYMBOLS",
    "LATEX_NAMES",
    "KaneModel",
    "kane_model",
    "canopy_air_velocity",
    "CA_eq5",
    "CN_eq6",
    "aerodynamic_loads",
    "steady_descent",
    "full_model_rhs",
    "rotational_model_rhs",
    "eq11",
    "Eq14",
    "eq14",
    "eq19_coefficients",
    "eq19_coefficients_numeric",
    "full_rhs_function",
    "rotational_rhs_function",
    "lyapunov_rate",
    "describing_function",
    "ErratumRow",
    "errata_table",
    "render_errata_markdown",
    "eq11_latex",
    "eq14_latex",
    "eq19_coefficients_latex",
]

# --------------------------------------------------------------------------- symbols
_pos = {"positive": True}
_real = {"real": True}

#: The symbols of the derivation. Table 1 / Table 2 / environment names follow
#: :class:`~pendctl.params.Parameters`; ``Rbar_C, Rbar_L`` are the mass-consistent lever
#: arms of the inertia, ``R_C`` the aerodynamic one (``L - R_L``).
SYM = SimpleNamespace(
    # Table 1 and environment
    S_ref=sp.Symbol("S_ref", **_pos),
    L=sp.Symbol("L", **_pos),
    W_L=sp.Symbol("W_L", **_pos),
    W_C=sp.Symbol("W_C", **_pos),
    m_C=sp.Symbol("m_C", **_pos),
    R_L=sp.Symbol("R_L", **_pos),
    n=sp.Symbol("n", **_pos),
    rho=sp.Symbol("rho", **_pos),
    g=sp.Symbol("g", **_pos),
    # Table 2
    CA0=sp.Symbol("CA0", **_pos),
    CA_alpha=sp.Symbol("CA_alpha", **_real),
    alpha_o=sp.Symbol("alpha_o", **_pos),
    CN_alpha=sp.Symbol("CN_alpha", **_real),
    CN_alphadot=sp.Symbol("CN_alphadot", **_real),
    # unsteady-term sign, +1 pinned / -1 printed
    s=sp.Symbol("s", **_real),
    # derived quantities kept as symbols where the paper writes them
    m_L=sp.Symbol("m_L", **_pos),
    R_C=sp.Symbol("R_C", **_pos),
    Rbar_C=sp.Symbol("Rbar_C", **_pos),
    Rbar_L=sp.Symbol("Rbar_L", **_pos),
    q=sp.Symbol("q", **_pos),
    V=sp.Symbol("V", **_pos),
    A_x=sp.Symbol("A_x", **_real),
    A_z=sp.Symbol("A_z", **_real),
    alpha=sp.Symbol("alpha", **_real),
    # winds
    W_x=sp.Symbol("W_x", **_real),
    W_z=sp.Symbol("W_z", **_real),
    # states (plain symbols; Kane's method works with dynamicsymbols and maps to these)
    x=sp.Symbol("x", **_real),
    z=sp.Symbol("z", **_real),
    u=sp.Symbol("u", **_real),
    w=sp.Symbol("w", **_real),
    theta=sp.Symbol("theta", **_real),
    theta_dot=sp.Symbol("thetadot", **_real),
    theta_ddot=sp.Symbol("thetaddot", **_real),
    # the printed lower-case w_C of Eqs. 11 and 14
    w_C_printed=sp.Symbol("w_C", **_pos),
    # Eq. 14 / Eq. 19 coefficient symbols (for the Lyapunov and DF algebra)
    k=sp.Symbol("k", **_real),
    K3=sp.Symbol("K_3", **_real),
    tau=sp.Symbol("tau", **_pos),
    b=sp.Symbol("b", **_real),
    k1=sp.Symbol("k_1", **_real),
    k2=sp.Symbol("k_2", **_real),
    k3=sp.Symbol("k_3", **_real),
    a1=sp.Symbol("a_1", **_real),
    a2=sp.Symbol("a_2", **_real),
    a3=sp.Symbol("a_3", **_real),
    A=sp.Symbol("A", **_pos),
    omega=sp.Symbol("omega", **_pos),
)

#: Parameters field -> symbol (``g`` and ``s`` are supplied separately).
PARAM_SYMBOLS = {
    "S_ref_ft2": SYM.S_ref,
    "L_ft": SYM.L,
    "W_L_lbf": SYM.W_L,
    "W_C_lbf": SYM.W_C,
    "m_C_slug": SYM.m_C,
    "R_L_ft": SYM.R_L,
    "n_chutes": SYM.n,
    "rho_slug_ft3": SYM.rho,
    "CA0": SYM.CA0,
    "CA_alpha": SYM.CA_alpha,
    "alpha_o": SYM.alpha_o,
    "CN_alpha": SYM.CN_alpha,
    "CN_alphadot": SYM.CN_alphadot,
}
_LAMBDA_ARGS = (*PARAM_SYMBOLS.values(), SYM.g, SYM.s)

#: LaTeX spellings in the paper's notation.
LATEX_NAMES = {
    SYM.S_ref: r"S_{\mathrm{ref}}",
    SYM.CA0: r"C_{A_{o}}",
    SYM.CA_alpha: r"C_{A_{\alpha}}",
    SYM.CN_alpha: r"C_{N_{\alpha}}",
    SYM.CN_alphadot: r"C_{N_{\dot{\alpha}}}",
    SYM.q: r"q_{\infty}",
    SYM.V: r"V_{\infty}",
    SYM.Rbar_C: r"\bar{R}_{C}",
    SYM.Rbar_L: r"\bar{R}_{L}",
}

_CN_FUNC = sp.Function("C_N")


def _latex(expr, **kwargs) -> str:
    # Unevaluated sums print a negative term as "+ -"; write it as a minus.
    return sp.latex(expr, symbol_names=LATEX_NAMES, **kwargs).replace("+ -", "-")


def _sign_subs(eq11_sign: bool | None) -> dict:
    return {} if eq11_sign is None else {SYM.s: int(unsteady_sign(eq11_sign))}


def _param_values(params: Parameters, eq11_sign: bool) -> tuple:
    values = [float(getattr(params, key)) for key in PARAM_SYMBOLS]
    return (*values, G_FTPS2, unsteady_sign(eq11_sign))


# ------------------------------------------------------------------------ Kane's method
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


@functools.lru_cache(maxsize=1)
def kane_model() -> KaneModel:
    """Kane's equations of the dumbbell (cached; about 1 s on first call).

    Examples
    --------
    >>> km = kane_model()
    >>> km.mass_matrix_cm[0, 2]
    0
    """
    xq, zq, thq = dynamicsymbols("x z theta")
    uq, wq, thdq = dynamicsymbols("u w thetadot")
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
    # Weights along +n3; the aerodynamic resultant at the canopy: C_A along -b1 and
    # C_N along -b3, i.e. -A_x b1 + A_z b3 with A_z = -n q S C_N,total (Eq. 4).
    loads = [
        (P_C, SYM.W_C * N.z - SYM.A_x * B.x + SYM.A_z * B.z),
        (P_L, SYM.W_L * N.z),
    ]
    kane = KanesMethod(
        N,
        q_ind=[xq, zq, thq],
        u_ind=[uq, wq, thdq],
        kd_eqs=[xq.diff() - uq, zq.diff() - wq, thq.diff() - thdq],
    )
    kane.kanes_equations([Particle("pC", P_C, SYM.m_C), Particle("pL", P_L, SYM.m_L)], loads)
    to_plain = {
        xq: SYM.x,
        zq: SYM.z,
        thq: SYM.theta,
        uq: SYM.u,
        wq: SYM.w,
        thdq: SYM.theta_dot,
    }
    M = sp.ImmutableMatrix(sp.simplify(kane.mass_matrix.subs(to_plain)))
    f = sp.ImmutableMatrix(sp.simplify(kane.forcing.subs(to_plain)))
    cm_subs = _mass_centre_subs()
    to_weight = {SYM.m_L: SYM.W_L / SYM.g}
    M_cm = sp.ImmutableMatrix(sp.simplify(M.subs(cm_subs).subs(to_weight)))
    f_cm = sp.ImmutableMatrix(sp.simplify(f.subs(cm_subs).subs(to_weight)))
    acc = sp.ImmutableMatrix(sp.simplify(M_cm.LUsolve(f_cm)))
    v_C = P_C.vel(N)
    canopy_velocity = tuple(sp.simplify(v_C.dot(e).subs(to_plain)) for e in (N.x, N.z))
    return KaneModel(N, B, M, f, M_cm, f_cm, acc, canopy_velocity, kane)


# ------------------------------------------------------------------------ aerodynamics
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
    (conventions.md), less the wind ``(W_x, W_z)``.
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


# ----------------------------------------------------------------------- model RHS
_TABLE1_RC = {SYM.R_C: SYM.L - SYM.R_L}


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


# ---------------------------------------------------------------- Eq. 11 and Eq. 14
@functools.lru_cache(maxsize=4)
def eq11(eq11_sign: bool | None = None) -> sp.Expr:
    """Left-hand side of Eq. 11 (``... = 0``), derived from Kane's theta equation.

    Eq. 4 with C_N,total = C_N(alpha) - s C_Nadot theta_dot substituted into Eq. 2;
    ``C_N(alpha)`` stays an undefined function as in the paper, q and V are ``q``, ``V``.
    """
    theta_ddot = kane_model().accelerations[2]
    CN_total = _CN_FUNC(SYM.alpha) - SYM.s * SYM.CN_alphadot * SYM.theta_dot
    A_z = -SYM.n * SYM.q * SYM.S_ref * CN_total
    lhs = sp.expand(SYM.theta_ddot - theta_ddot.subs(SYM.A_z, A_z))
    return lhs.subs(_sign_subs(eq11_sign))


@dataclass(frozen=True)
class Eq14:
    """Eq. 14 derived: ``linear + nonlinear = 0`` and the coefficients read off it.

    Attributes
    ----------
    lhs : sympy.Expr
        The whole left-hand side (full sin theta).
    linear, nonlinear : sympy.Expr
        Terms of total degree one in (theta, theta_dot, theta_ddot) after expanding sin,
        and the rest with the full sin kept, ``k (sin theta - theta) + K3 alpha^3``.
    nonlinear_cubic : sympy.Expr
        The nonlinear part with sin truncated at cubic order (Eq. 12), as Eq. 19 uses it.
    damping, stiffness : sympy.Expr
        Coefficients of theta_dot and theta in ``linear`` (Eq. 19's b and k1).
    gravity_stiffness, aero_scale, cubic_coefficient, tau : sympy.Expr
        k = (m_C g - W_C)/(m_C L), c = n q S/(m_C L), K3 = c C_N_alpha/(2 alpha_o^2),
        tau = R_C / V (alpha = theta + tau theta_dot).
    """

    lhs: sp.Expr
    linear: sp.Expr
    nonlinear: sp.Expr
    nonlinear_cubic: sp.Expr
    damping: sp.Expr
    stiffness: sp.Expr
    gravity_stiffness: sp.Expr
    aero_scale: sp.Expr
    cubic_coefficient: sp.Expr
    tau: sp.Expr

    def __repr__(self) -> str:
        return f"Eq14(damping={self.damping}, stiffness={self.stiffness})"


def _degree_part(expr, variables, degree):
    """Part of total degree ``degree`` in ``variables`` (Taylor coefficient in a scale eps)."""
    eps = sp.Dummy("eps")
    scaled = expr.subs({v: eps * v for v in variables}, simultaneous=True)
    return sp.expand(sp.diff(scaled, eps, degree).subs(eps, 0) / sp.factorial(degree))


@functools.lru_cache(maxsize=4)
def eq14(eq11_sign: bool | None = None) -> Eq14:
    """Eq. 14: Eqs. 6 and 13 substituted into the derived Eq. 11 and split (see :class:`Eq14`).

    Examples
    --------
    >>> e = eq14(eq11_sign=False)
    >>> sp.simplify(e.stiffness - (e.gravity_stiffness - e.aero_scale * SYM.CN_alpha / 2))
    0
    """
    lhs11 = eq11(eq11_sign)
    alpha13 = SYM.theta + SYM.R_C * SYM.theta_dot / SYM.V
    lhs = sp.expand(lhs11.subs(_CN_FUNC(SYM.alpha), CN_eq6(SYM.alpha)).subs(SYM.alpha, alpha13))
    states = (SYM.theta, SYM.theta_dot, SYM.theta_ddot)
    linear = _degree_part(lhs, states, 1)
    nonlinear = sp.expand(lhs - linear)
    if sp.expand(linear.coeff(SYM.theta_ddot) - 1) != 0:
        raise RuntimeError("Eq. 14 derivation: the theta_ddot coefficient is not 1")
    damping = sp.factor(linear.coeff(SYM.theta_dot))
    stiffness = sp.factor(linear.coeff(SYM.theta))
    k = sp.factor(lhs.coeff(sp.sin(SYM.theta)))
    c = sp.factor(lhs11.coeff(_CN_FUNC(SYM.alpha)))
    cubic_of_CN = sp.Poly(CN_eq6(SYM.alpha), SYM.alpha).coeff_monomial(SYM.alpha**3)
    K3 = sp.factor(c * cubic_of_CN)
    tau = sp.expand(alpha13 - SYM.theta).coeff(SYM.theta_dot)
    structured = k * (sp.sin(SYM.theta) - SYM.theta) + K3 * (SYM.theta + tau * SYM.theta_dot) ** 3
    if sp.expand(nonlinear - structured) != 0:
        raise RuntimeError("Eq. 14 derivation: nonlinear part is not k(sin - theta) + K3 alpha^3")
    cubic = _degree_part(nonlinear, states, 3)
    return Eq14(lhs, linear, structured, cubic, damping, stiffness, k, c, K3, tau)


def eq19_coefficients(eq11_sign: bool | None = None, table_symbols: bool = False) -> dict:
    """Eq. 19's b, k1, k2, a1, a2, a3 (and k, c, K3, tau) as sympy expressions.

    They are read off the derived Eq. 14: b, k1 from the linear part; the cubic-order
    nonlinear part ``k2 theta^3 + k2 a1 theta^2 theta_dot + k2 a2 theta theta_dot^2 +
    k2 a3 theta_dot^3`` defines k2 and the a_i (so k2 = K3 - k/6 merges the sin series
    and the C_N cubic).

    Parameters
    ----------
    eq11_sign : bool or None
        None keeps ``s``; False the pinned sign (+1); True the printed sign (-1).
    table_symbols : bool
        Replace q and V by the steady-descent values and R_C by L - R_L, so the result
        is in Table 1/2 symbols, ``n``, ``rho``, ``g`` (and ``s``).
    """
    return dict(_eq19_coefficients(eq11_sign, table_symbols))


@functools.lru_cache(maxsize=8)
def _eq19_coefficients(eq11_sign: bool | None, table_symbols: bool) -> dict:
    e = eq14(eq11_sign)
    th, thd = SYM.theta, SYM.theta_dot
    poly = sp.Poly(e.nonlinear_cubic, th, thd)
    k2 = sp.factor(poly.coeff_monomial(th**3))
    out = {
        "b": e.damping,
        "k1": e.stiffness,
        "k2": k2,
        "a1": sp.factor(poly.coeff_monomial(th**2 * thd) / k2),
        "a2": sp.factor(poly.coeff_monomial(th * thd**2) / k2),
        "a3": sp.factor(poly.coeff_monomial(thd**3) / k2),
        "k": e.gravity_stiffness,
        "c": e.aero_scale,
        "K3": e.cubic_coefficient,
        "tau": e.tau,
    }
    if table_symbols:
        q_ss, V_ss = steady_descent()
        subs = {SYM.q: q_ss, SYM.V: V_ss, **_TABLE1_RC}
        out = {key: value.subs(subs) for key, value in out.items()}
    return out


@functools.lru_cache(maxsize=2)
def _eq19_lambda(eq11_sign: bool):
    coeffs = eq19_coefficients(eq11_sign, table_symbols=True)
    q_ss, V_ss = steady_descent()
    names = list(coeffs) + ["V_ss", "q_ss"]
    exprs = list(coeffs.values()) + [V_ss, q_ss]
    return names, sp.lambdify(_LAMBDA_ARGS, exprs, "math", cse=True)


def eq19_coefficients_numeric(params: Parameters, eq11_sign: bool = False) -> dict:
    """Numbers of :func:`eq19_coefficients` for ``params`` (lambdified sympy).

    Keys ``b, k1, k2, a1, a2, a3, k, c, K3, tau, V_ss, q_ss``; units 1/s (b),
    1/s^2 (k1, k, c, K3, k2), s (tau), ft/s (V_ss), lbf/ft^2 (q_ss); a1 s, a2 s^2, a3 s^3.
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    names, fn = _eq19_lambda(bool(eq11_sign))
    values = fn(*_param_values(params, bool(eq11_sign)))
    return {name: float(v) for name, v in zip(names, values, strict=True)}


# ------------------------------------------------------------------ Lyapunov (Sec. IV.C)
def _eq19_theta_ddot():
    """theta_ddot from Eq. 19 in the coefficient symbols."""
    S = SYM
    th, thd = S.theta, S.theta_dot
    return -(
        S.b * thd
        + S.k1 * th
        + S.k2 * th**3
        + S.k2 * S.a1 * th**2 * thd
        + S.k2 * S.a2 * thd**2 * th
        + S.k2 * S.a3 * thd**3
    )


def _eq22_V(k3):
    th, thd = SYM.theta, SYM.theta_dot
    return thd**2 / 2 + (SYM.k1 + k3) * th**2 / 2 + SYM.k2 * th**4 / 4


def lyapunov_rate(form: str = "state") -> sp.Expr:
    """dV/dt of the paper's V (Eq. 22) along Eq. 19, in the coefficient symbols of :data:`SYM`.

    Parameters
    ----------
    form : {"state", "frozen", "no_k3"}
        ``"state"``: k3 = k2 a2 theta_dot^2 as the paper defines it, a function of the state;
        ``"frozen"``: k3 held constant while differentiating (this reproduces Eq. 25);
        ``"no_k3"``: V of Eq. 22 with k3 = 0.

    Examples
    --------
    >>> S = SYM
    >>> sp.expand(lyapunov_rate("no_k3") + S.b * S.theta_dot**2 + S.k2 * S.a1 * S.theta**2
    ...           * S.theta_dot**2 + S.k2 * S.a3 * S.theta_dot**4)
    -a_2*k_2*theta*thetadot**3
    """
    th, thd = SYM.theta, SYM.theta_dot
    k3_state = SYM.k2 * SYM.a2 * thd**2
    if form == "state":
        V = _eq22_V(k3_state)
        theta_ddot = _eq19_theta_ddot()
    elif form == "frozen":
        V = _eq22_V(SYM.k3)
        # Eq. 20 is Eq. 19 with k2 a2 theta_dot^2 theta written as k3 theta.
        theta_ddot = sp.expand(_eq19_theta_ddot() + k3_state * th - SYM.k3 * th)
    elif form == "no_k3":
        V = _eq22_V(0)
        theta_ddot = _eq19_theta_ddot()
    else:
        raise ValueError(f"form: expected 'state', 'frozen' or 'no_k3', got {form!r}")
    return sp.expand(sp.diff(V, th) * thd + sp.diff(V, thd) * theta_ddot)


# ----------------------------------------------------------- describing function (IV.B)
@functools.lru_cache(maxsize=2)
def describing_function(truncate_sin: bool = False) -> sp.Expr:
    """N(A, omega) of Eq. 14's nonlinear part, ``k (sin theta - theta) + K3 alpha^3``.

    Input theta = A sin(omega t) (Eq. 8), so theta_dot = A omega cos(omega t) and
    alpha = theta + tau theta_dot. With a1, b1 of Eqs. 15-16, N = (b1 + j a1)/A (the
    phase of Eq. 18 is atan2(a1, b1)). The cubic part is integrated by sympy; the sin
    part uses the Jacobi-Anger series, (1/pi) int sin(A sin phi) sin phi dphi = 2 J1(A).
    ``truncate_sin`` uses -k theta^3/6 instead (Eq. 19), which gives -k A^2/8.

    Returns
    -------
    sympy.Expr
        In ``SYM.A``, ``SYM.omega``, ``SYM.k``, ``SYM.K3``, ``SYM.tau``.
    """
    phi = sp.Symbol("phi", real=True)
    A, om, k, K3, tau = SYM.A, SYM.omega, SYM.k, SYM.K3, SYM.tau
    cubic = sp.expand(K3 * (A * sp.sin(phi) + tau * A * om * sp.cos(phi)) ** 3)
    if truncate_sin:
        cubic += sp.expand(-k * (A * sp.sin(phi)) ** 3 / 6)

    def fourier(weight):
        return sp.integrate(sp.expand(cubic * weight), (phi, -sp.pi, sp.pi)) / sp.pi

    b1 = fourier(sp.sin(phi))
    a1 = fourier(sp.cos(phi))
    if not truncate_sin:
        b1 += k * (2 * sp.besselj(1, A) - A)
    return sp.simplify(b1 / A) + sp.I * sp.simplify(a1 / A)


# ------------------------------------------------------------------------ LaTeX helpers
def _frac(num, den):
    return sp.Mul(num, sp.Pow(den, -1, evaluate=False), evaluate=False)


def _prod(*factors):
    return sp.Mul(*factors, evaluate=False)


@functools.lru_cache(maxsize=4)
def _display_forms(eq11_sign: bool | None) -> dict:
    """Eq. 11/14/19 coefficients in the paper's layout (unevaluated sympy).

    Each form is checked against the derived expression, so the LaTeX shows the
    derivation's result, only arranged as the paper arranges it.
    """
    S = SYM
    m_C_L = _prod(S.m_C, S.L)
    grav = sp.Add(_prod(S.m_C, S.g), -S.W_C, evaluate=False)
    k = _frac(grav, m_C_L)
    c = _frac(_prod(S.n, S.q, S.S_ref), m_C_L)
    induced = _frac(_prod(S.CN_alpha, S.R_C), _prod(2, S.V))
    if eq11_sign is None:
        b = _prod(-1, c, sp.Add(_prod(S.s, S.CN_alphadot), induced, evaluate=False))
        unsteady = _prod(-1, S.s, _frac(_prod(S.n, S.q, S.S_ref, S.CN_alphadot), m_C_L))
    elif eq11_sign:
        b = _prod(c, sp.Add(S.CN_alphadot, _prod(-1, induced), evaluate=False))
        unsteady = _frac(_prod(S.n, S.q, S.S_ref, S.CN_alphadot), m_C_L)
    else:
        b = _prod(-1, c, sp.Add(S.CN_alphadot, induced, evaluate=False))
        unsteady = _prod(-1, _frac(_prod(S.n, S.q, S.S_ref, S.CN_alphadot), m_C_L))
    k1 = sp.Add(k, _prod(-1, _frac(_prod(S.n, S.q, S.S_ref, S.CN_alpha), _prod(2, m_C_L))),
                evaluate=False)  # fmt: skip
    K3 = _frac(_prod(S.n, S.q, S.S_ref, S.CN_alpha), _prod(2, S.m_C, S.L, S.alpha_o**2))
    k2 = sp.Add(K3, _prod(-1, _frac(grav, _prod(6, S.m_C, S.L))), evaluate=False)
    tau = _frac(S.R_C, S.V)
    a = {
        "a1": _frac(_prod(3, S.R_C, S.K3), _prod(S.V, S.k2)),
        "a2": _frac(_prod(3, S.R_C**2, S.K3), _prod(S.V**2, S.k2)),
        "a3": _frac(_prod(S.R_C**3, S.K3), _prod(S.V**3, S.k2)),
    }
    forms = {"k": k, "c": c, "b": b, "k1": k1, "k2": k2, "K3": K3, "tau": tau, **a}
    forms["unsteady"] = unsteady
    derived = dict(eq19_coefficients(eq11_sign))
    derived["unsteady"] = eq11(eq11_sign).coeff(S.theta_dot)
    back = {S.K3: derived["K3"], S.k2: derived["k2"]}
    for key, form in forms.items():
        if sp.simplify(form.doit().subs(back) - derived[key]) != 0:
            raise RuntimeError(f"display form of {key} differs from the derivation")
    return forms


def _ordered_sum(*terms) -> sp.Expr:
    return sp.Add(*terms, evaluate=False)


def eq11_latex(eq11_sign: bool | None = None) -> str:
    """LaTeX of the derived Eq. 11 (``... = 0``), terms in the paper's order.

    Examples
    --------
    >>> r"- \\frac{n q_{\\infty}" in eq11_latex(eq11_sign=False)
    True
    """
    f = _display_forms(eq11_sign)
    th = SYM.theta
    lhs = eq11(eq11_sign)
    shown = SYM.theta_ddot + f["unsteady"].doit() * SYM.theta_dot + f["k"].doit() * sp.sin(th)
    shown += f["c"].doit() * _CN_FUNC(SYM.alpha)
    if sp.simplify(lhs - shown) != 0:
        raise RuntimeError("Eq. 11 has terms beyond the paper's four")
    expr = _ordered_sum(
        SYM.theta_ddot,
        _prod(f["unsteady"], SYM.theta_dot),
        _prod(f["k"], sp.sin(th)),
        _prod(f["c"], _CN_FUNC(SYM.alpha)),
    )
    return _latex(expr, order="none") + " = 0"


def eq14_latex(eq11_sign: bool | None = None) -> dict:
    """LaTeX of the derived Eq. 14.

    Returns
    -------
    dict
        ``linear`` (theta_ddot + b theta_dot + k1 theta with b, k1 written out),
        ``nonlinear`` (k (sin theta - theta) + K3 (theta + R_C theta_dot / V)^3),
        ``nonlinear_cubic`` (sin at cubic order, Eq. 14's printed form) and ``equation``.
    """
    f = _display_forms(eq11_sign)
    th, thd = SYM.theta, SYM.theta_dot
    alpha13 = sp.Add(th, _frac(_prod(SYM.R_C, thd), SYM.V), evaluate=False)
    linear = _ordered_sum(SYM.theta_ddot, _prod(f["b"], thd), _prod(f["k1"], th))
    nonlinear = _ordered_sum(
        _prod(f["k"], sp.Add(sp.sin(th), -th, evaluate=False)),
        _prod(f["K3"], sp.Pow(alpha13, 3, evaluate=False)),
    )
    cubic = _ordered_sum(
        _prod(-1, _frac(f["k"].args[0], _prod(6, SYM.m_C, SYM.L)), th**3),
        _prod(f["K3"], sp.Pow(alpha13, 3, evaluate=False)),
    )
    e = eq14(eq11_sign)
    for form, expr in ((linear, e.linear), (nonlinear, e.nonlinear), (cubic, e.nonlinear_cubic)):
        if sp.simplify(form.doit() - expr) != 0:
            raise RuntimeError("Eq. 14 display form differs from the derivation")
    lin, nonlin = _latex(linear, order="none"), _latex(nonlinear, order="none")
    return {
        "linear": lin,
        "nonlinear": nonlin,
        "nonlinear_cubic": _latex(cubic, order="none"),
        "equation": rf"\underbrace{{{lin}}}_{{\text{{linear}}}} + "
        rf"\underbrace{{{nonlin}}}_{{\text{{nonlinear}}}} = 0",
    }


def eq19_coefficients_latex(eq11_sign: bool | None = None) -> dict:
    """LaTeX ``name = expression`` of Eq. 19's coefficients (q, V and R_C kept as symbols).

    Keys ``b, k1, k2, a1, a2, a3`` and the building blocks ``k, K3`` used by a_i.
    """
    f = _display_forms(eq11_sign)
    names = {
        "b": "b",
        "k1": "k_{1}",
        "k2": "k_{2}",
        "a1": "a_{1}",
        "a2": "a_{2}",
        "a3": "a_{3}",
        "k": "k",
        "K3": "K_{3}",
    }
    return {key: f"{tex} = {_latex(f[key], order='none')}" for key, tex in names.items()}


# ---------------------------------------------------------------------------- errata
@dataclass(frozen=True)
class ErratumRow:
    """One row of the errata table.

    Attributes
    ----------
    id, location : str
        Identifier (E1, E2, ...) and where in the paper.
    printed : str
        The paper's expression or statement (Markdown with inline LaTeX), typed from it.
    derived : str
        What :mod:`pendctl.derivation` computes for the same quantity.
    difference : str
        Printed minus derived (a sympy difference; n = 2 where the paper writes 2).
    status : str
        ``agrees``, ``erratum``, ``inconsistent``, ``notation``, ``definition`` or ``note``.
    note : str
        What follows from it and what pendctl does.
    verified : bool
        Whether the sympy check of the row's claim holds.
    printed_expr, derived_expr, difference_expr : sympy objects or None
        The expressions behind the strings (not compared, not shown in repr).
    """

    id: str
    location: str
    printed: str
    derived: str
    difference: str
    status: str
    note: str
    verified: bool
    printed_expr: object = field(default=None, compare=False, repr=False)
    derived_expr: object = field(default=None, compare=False, repr=False)
    difference_expr: object = field(default=None, compare=False, repr=False)

    def __repr__(self) -> str:
        return (
            f"ErratumRow({self.id}, {self.location!r}, status={self.status!r}, "
            f"verified={self.verified})"
        )


def _m(expr, **kwargs) -> str:
    """Inline math for a Markdown table cell."""
    text = expr if isinstance(expr, str) else _latex(expr, **kwargs)
    return f"${text}$"


def _is_zero(expr) -> bool:
    return sp.simplify(sp.expand(expr)) == 0


#: The paper's equations as printed (its LaTeX), for the "printed" column.
_PRINTED_TEX = {
    "eq1": r"{}^{N}\mathbf{a}^{B^{\star}}=\frac{1}{m_{C}+m_{L}}\left\{-\left[A_{x} \sin \theta"
    r"+A_{z} \cos \theta\right] \hat{\mathbf{n}}_{1}+\left[W_{C}+W_{L}-A_{x} \cos \theta"
    r"+A_{z} \sin \theta\right] \hat{\mathbf{n}}_{3}\right\}",
    "eq2": r"\ddot{\theta}+\frac{1}{m_{C} L}\left[\left(m_{C} g-W_{C}\right) \sin \theta"
    r"-A_{z}\right]=0",
    "eq9": r"G(j, \omega) N(A, \omega)+1=0",
    "eq11_unsteady": r"+\frac{2 q_{\infty} S_{\mathrm{ref}} C_{N_{\dot{\alpha}}}}{m_{C} L}"
    r" \dot{\theta}",
    "eq13": r"\alpha=\theta+\frac{R_{C} \dot{\theta}}{V_{\infty}}",
    "eq14_damping": r"\frac{2 q_{\infty} S_{\mathrm{ref}}}{m_{C} L}\left[C_{N_{\dot{\alpha}}}"
    r"-\frac{C_{N_{\alpha}} R_{C}}{2 V_{\infty}}\right]",
    "eq14_stiffness": r"\frac{m_{C} g-w_{C}}{m_{C} L}+\frac{q_{\infty} S_{\mathrm{ref}}}{m_{C} L}"
    r" C_{N_{\alpha}}",
    "eq14_nonlinear": r"-\frac{m_{C} g-w_{C}}{6 m_{C} L} \theta^{3}+\frac{q_{\infty} "
    r"S_{\mathrm{ref}} C_{N_{\alpha}}}{m_{C} L \alpha_{o}^{2}}\left(\theta+\frac{R_{C} "
    r"\dot{\theta}}{V_{\infty}}\right)^{3}",
    "eq18": r"\phi(N)=\tan ^{-1}\left(\frac{a_{1}}{b_{1}}\right)",
    "eq19": r"k_{2} \theta^{3}+k_{2} a_{1} \theta^{2} \dot{\theta}+k_{2} a_{2} \dot{\theta}^{2}"
    r" \theta+k_{2} a_{3} \dot{\theta}^{3}",
    "eq25": r"\dot{V}(\theta, \dot{\theta})=-b \dot{\theta}^{2}-k_{2} a_{1} \theta^{2} "
    r"\dot{\theta}^{2}-k_{2} a_{3} \dot{\theta}^{4}",
}


def _printed_eq1_eq2():
    """Eq. 1 and Eq. 2 as printed, solved for (u_dot, w_dot, theta_ddot)."""
    S = SYM
    m = S.m_C + S.m_L
    sin, cos = sp.sin(S.theta), sp.cos(S.theta)
    return (
        -(S.A_x * sin + S.A_z * cos) / m,
        (S.W_C + S.W_L - S.A_x * cos + S.A_z * sin) / m,
        -((S.m_C * S.g - S.W_C) * sin - S.A_z) / (S.m_C * S.L),
    )


def _printed_eq11_lhs():
    """Eq. 11 as printed (lower-case w_C kept)."""
    S = SYM
    mL = S.m_C * S.L
    return (
        S.theta_ddot
        + 2 * S.q * S.S_ref * S.CN_alphadot / mL * S.theta_dot
        + (S.m_C * S.g - S.w_C_printed) / mL * sp.sin(S.theta)
        + 2 * S.q * S.S_ref / mL * _CN_FUNC(S.alpha)
    )


def _printed_eq14():
    """Eq. 14 as printed: (damping, stiffness, nonlinear part), lower-case w_C kept."""
    S = SYM
    mL = S.m_C * S.L
    damping = 2 * S.q * S.S_ref / mL * (S.CN_alphadot - S.CN_alpha * S.R_C / (2 * S.V))
    stiffness = (S.m_C * S.g - S.w_C_printed) / mL + S.q * S.S_ref / mL * S.CN_alpha
    nonlinear = (
        -(S.m_C * S.g - S.w_C_printed) / (6 * mL) * S.theta**3
        + S.q
        * S.S_ref
        * (S.CN_alpha)
        / (mL * S.alpha_o**2)
        * (S.theta + S.R_C * S.theta_dot / S.V) ** 3
    )
    return damping, stiffness, nonlinear


def _fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def _row_R_L(p: Parameters) -> ErratumRow:
    S = SYM
    cm = _mass_centre_subs()
    values = {S.m_C: p.m_C_slug, S.L: p.L_ft, S.W_L: p.W_L_lbf, S.g: G_FTPS2}
    RL_cm = cm[S.Rbar_L]
    RL_cm_num = float(RL_cm.subs(values))
    RC_cm_num = float(cm[S.Rbar_C].subs(values))
    printed = sp.Float(114)
    diff_num = float(printed) - RL_cm_num
    # Use Table 1's arms in the inertia: the point B* is then not the mass centre and
    # Kane's mass matrix couples theta_ddot to the CM accelerations.
    M = kane_model().mass_matrix
    table_arms = {S.Rbar_L: p.R_L_ft, S.Rbar_C: p.L_ft - p.R_L_ft, S.m_L: p.m_L_slug}
    coupling = float((M[0, 2] / sp.cos(S.theta)).subs(table_arms).subs(values))
    verified = abs(diff_num) > 1.0 and abs(coupling) > 1.0 and p.R_L_ft == 114.0
    return ErratumRow(
        id="E1",
        location="Table 1, R_L",
        printed=_m(r"R_L = 114\ \mathrm{ft}"),
        derived=_m(
            rf"R_L = {_latex(RL_cm.subs(S.W_L / S.g, S.m_L))} = {RL_cm_num:.2f}\ \mathrm{{ft}}"
        ),
        difference=_m(rf"{diff_num:.2f}\ \mathrm{{ft}}"),
        status="inconsistent",
        note=(
            "Table 1's R_L does not follow from its masses (m_L = W_L/g). Kept as printed: "
            f"R_C = L - R_L = {p.L_ft - p.R_L_ft:.0f} ft is the canopy lever arm in v_C and "
            f"Eq. 13; the inertia uses the mass centre (R̄_C = {RC_cm_num:.2f} ft), which "
            "Eq. 2 no longer contains. With Table 1's arms in the inertia the first moment "
            f"m_L R_L - m_C R_C = {coupling:.0f} slug ft would couple Eq. 1 and Eq. 2."
        ),
        verified=verified,
        printed_expr=printed,
        derived_expr=RL_cm,
        difference_expr=sp.Float(diff_num),
    )


def _row_eq1() -> ErratumRow:
    printed = _printed_eq1_eq2()[:2]
    derived = tuple(kane_model().accelerations[:2])
    to_mass = {SYM.W_L: SYM.m_L * SYM.g}
    diffs = [sp.simplify((pr - de).subs(to_mass)) for pr, de in zip(printed, derived, strict=True)]
    shown = [sp.factor(sp.simplify(d.subs(to_mass))) for d in derived]
    return ErratumRow(
        id="E2",
        location="Eq. 1",
        printed=_m(_PRINTED_TEX["eq1"]),
        derived=_m(rf"\dot u = {_latex(shown[0])},\ \dot w = {_latex(shown[1])}"),
        difference=_m(_latex(sp.Matrix(diffs).T)),
        status="agrees",
        note=(
            "Kane's equations for the speeds u, w (mass-centre condition m_C R̄_C = m_L R̄_L, "
            "W_L = m_L g) are Eq. 1 term by term."
        ),
        verified=all(d == 0 for d in diffs),
        printed_expr=printed,
        derived_expr=derived,
        difference_expr=diffs,
    )


def _row_eq2() -> ErratumRow:
    printed = _printed_eq1_eq2()[2]
    derived = kane_model().accelerations[2]
    diff = sp.simplify(printed - derived)
    # Without the mass-centre condition theta_ddot couples to u_dot, w_dot.
    M = kane_model().mass_matrix
    coupled = sp.simplify(M[0, 2]) != 0
    return ErratumRow(
        id="E3",
        location="Eq. 2",
        printed=_m(_PRINTED_TEX["eq2"]),
        derived=_m(rf"\ddot\theta = {_latex(derived)}"),
        difference=_m(diff),
        status="agrees",
        note=(
            "Kane's theta_dot equation. Exact once the lever arms satisfy the mass-centre "
            "condition and W_L = m_L g; then neither arm "
            "appears. Without it the mass matrix has off-diagonal terms "
            f"{_m(sp.factor(M[0, 2]))} and Eq. 2 would not decouple."
        ),
        verified=diff == 0 and coupled,
        printed_expr=printed,
        derived_expr=derived,
        difference_expr=diff,
    )


def _row_weight_vs_mass(p: Parameters) -> ErratumRow:
    S = SYM
    theta_ddot = kane_model().accelerations[2]
    k = eq14(False).gravity_stiffness
    heavy = sp.simplify(theta_ddot.subs(S.W_C, S.m_C * S.g))
    verified = sp.diff(heavy, S.g) == 0 and sp.diff(heavy, S.theta) == 0
    k_num = float(k.subs({S.m_C: p.m_C_slug, S.g: G_FTPS2, S.W_C: p.W_C_lbf, S.L: p.L_ft}))
    return ErratumRow(
        id="E4",
        location="Eqs. 1-2, Table 1",
        printed=_m(r"W_C + W_L \text{ (gravity)},\ m_C + m_L \text{ (inertia)}"),
        derived=_m(
            rf"k = {_latex(_display_forms(False)['k'], order='none')};\ "
            rf"W_C = m_C g \Rightarrow \ddot\theta = {_latex(heavy)}"
        ),
        difference="(modelling note)",
        status="note",
        note=(
            "Not an error: m_C includes entrapped air, which is weightless (buoyant). The whole "
            "gravity restoring moment comes from that air: with W_C = m_C g, Kane's theta "
            f"equation has no gravity term at all. For Table 1, k = {_fmt(k_num)} 1/s^2."
        ),
        verified=verified,
        derived_expr=k,
    )


def _row_eq5_eq6() -> ErratumRow:
    S = SYM
    a = S.alpha
    CN, CA = CN_eq6(a), CA_eq5(a)
    slope0 = sp.diff(CN, a).subs(a, 0)
    slope_o = sp.simplify(sp.diff(CN, a).subs(a, S.alpha_o))
    CA0_at_o = sp.simplify(CA.subs(a, S.alpha_o))
    CA_slope_o = sp.simplify(sp.diff(CA, a).subs(a, S.alpha_o))
    CN_min = sp.simplify(CN.subs(a, S.alpha_o / sp.sqrt(3)))
    verified = (
        sp.simplify(slope0 + S.CN_alpha / 2) == 0
        and S.alpha_o not in slope0.free_symbols
        and sp.simplify(slope_o - S.CN_alpha) == 0
        and sp.simplify(CA0_at_o - S.CA0) == 0
        and sp.simplify(CA_slope_o - S.CA_alpha) == 0
    )
    return ErratumRow(
        id="E5",
        location="Eqs. 5-6, Fig. 1, Table 2",
        printed="C_Ao, C_Aα, C_Nα named as values/slopes; the stable configuration has "
        "C_N slope close to zero at α = 0 (Sec. I)",
        derived=_m(
            rf"C_A(\alpha_o) = {_latex(CA0_at_o)},\ C_A'(\alpha_o) = {_latex(CA_slope_o)},\ "
            rf"C_N'(\alpha_o) = {_latex(slope_o)},\ C_N'(0) = {_latex(slope0)},\ "
            rf"\min C_N = {_latex(CN_min)}"
        ),
        difference="(modelling note)",
        status="note",
        note=(
            "C_Ao and C_Aα, C_Nα are the value and slopes at α = ±α_o, not at 0 "
            "(C_A(0) = C_Ao - C_Aα α_o/2). The slope at 0 is -C_Nα/2 whatever α_o, so the "
            "`stable` preset (α_o = 0.1 rad) shrinks the unstable well (depth ∝ α_o) but keeps "
            "the slope at 0."
        ),
        verified=verified,
    )


def _row_eq9() -> ErratumRow:
    e = eq14(False)
    s_lap = sp.Symbol("s_L")
    Theta = sp.Symbol("Theta")
    lin = e.linear.subs(
        {SYM.theta_ddot: s_lap**2 * Theta, SYM.theta_dot: s_lap * Theta, SYM.theta: Theta},
        simultaneous=True,
    )
    G = sp.simplify(Theta / lin)
    G_std = 1 / (s_lap**2 + e.damping * s_lap + e.stiffness)
    verified = sp.simplify(G - G_std) == 0
    jw = sp.I * SYM.omega
    return ErratumRow(
        id="E6",
        location="Eqs. 9-10",
        printed=_m(_PRINTED_TEX["eq9"]),
        derived=_m(
            r"G(j\omega) = " + _latex(1 / (jw**2 + SYM.b * jw + SYM.k1), imaginary_unit="j")
        ),
        difference="(notation)",
        status="notation",
        note=(
            "G is the frequency response of Eq. 14's linear part, G(s) = 1/(s^2 + b s + k1) "
            "evaluated at s = jω; Fig. 14 writes G(jω)."
        ),
        verified=verified,
        derived_expr=G_std,
    )


def _row_eq11_sign(p: Parameters) -> ErratumRow:
    S = SYM
    printed = _printed_eq11_lhs().subs(S.w_C_printed, S.W_C)
    pinned = eq11(False).subs(S.n, 2)
    printed_sign = eq11(True).subs(S.n, 2)
    term_p = sp.expand(printed).coeff(S.theta_dot) * S.theta_dot
    term_d = sp.expand(pinned).coeff(S.theta_dot) * S.theta_dot
    diff = sp.simplify(printed - pinned)
    diff_printed_sign = sp.simplify(printed - printed_sign)
    b_pin = eq19_coefficients_numeric(p, False)["b"]
    b_pr = eq19_coefficients_numeric(p, True)["b"]
    verified = diff_printed_sign == 0 and diff != 0 and b_pin < 0 < b_pr
    return ErratumRow(
        id="E7",
        location="Eq. 11 vs Table 2 and Sec. III text",
        printed=_m(_PRINTED_TEX["eq11_unsteady"]),
        derived=_m(_latex(_prod(_display_forms(False)["unsteady"], S.theta_dot), order="none"))
        + " (pinned s = +1; s = -1 gives the printed term)",
        difference=_m(diff),
        status="erratum",
        note=(
            "Printed: C_N,total = C_N + C_Nα̇ θ̇, so a positive C_Nα̇ damps; the text and "
            "Table 2 call the positive value destabilising. Pinned: C_N,total = C_N - C_Nα̇ θ̇. "
            f"Table 2 gives b = {_fmt(b_pin)} 1/s (pinned, unstable origin) and "
            f"b = {_fmt(b_pr)} 1/s (printed sign). `eq11_sign=True` reproduces the print."
        ),
        verified=verified,
        printed_expr=term_p,
        derived_expr=term_d,
        difference_expr=diff,
    )


def _row_CNadot_rate() -> ErratumRow:
    S = SYM
    loads = aerodynamic_loads()
    # The unsteady term multiplies theta_dot; Eq. 13 makes alpha_dot differ from it.
    alpha13 = S.theta + S.R_C * S.theta_dot / S.V
    alpha_dot = sp.diff(alpha13, S.theta) * S.theta_dot + sp.diff(alpha13, S.theta_dot) * (
        S.theta_ddot
    )
    unsteady = sp.diff(loads["A_z"], S.CN_alphadot)
    verified = (
        sp.simplify(unsteady - S.n * loads["q"] * S.S_ref * S.s * S.theta_dot) == 0
        and sp.simplify(alpha_dot - S.theta_dot) != 0
    )
    return ErratumRow(
        id="E8",
        location="Eq. 7, Eq. 11 (C_Nα̇)",
        printed=_m(r"C_{N_{\dot{\alpha}}}\ (\mathrm{rad/s})^{-1} \text{ times } \dot\theta"),
        derived=_m(rf"\dot\alpha = {_latex(alpha_dot)} \neq \dot\theta"),
        difference="(notation)",
        status="notation",
        note=(
            "The 'α̇ derivative' multiplies the swing rate θ̇, not α̇, and is dimensional "
            "(no c/2V). pendctl follows the paper: C_N,total = C_N(α) - s C_Nα̇ θ̇."
        ),
        verified=verified,
    )


def _row_w_C() -> ErratumRow:
    S = SYM
    printed = _printed_eq11_lhs()
    derived = eq11(True).subs(S.n, 2)
    diff = sp.factor(sp.expand(printed - derived))
    verified = diff != 0 and sp.simplify(diff.subs(S.w_C_printed, S.W_C)) == 0
    return ErratumRow(
        id="E9",
        location="Eqs. 11 and 14",
        printed=_m(r"m_C g - w_C"),
        derived=_m(r"m_C g - W_C"),
        difference=_m(diff),
        status="notation",
        note=(
            "Lower-case w_C is Table 1's dry canopy weight W_C "
            "(the difference vanishes for w_C = W_C)."
        ),
        verified=verified,
        difference_expr=diff,
    )


def _row_eq13(p: Parameters) -> ErratumRow:
    S = SYM
    vx, vz = canopy_air_velocity()
    still = {S.u: 0, S.w: S.V, S.W_x: 0, S.W_z: 0}
    vx, vz = vx.subs(still), vz.subs(still)
    # For vz > 0, atan2(vx, vz) = atan(vx/vz).
    alpha_exact = S.theta - sp.atan(vx / vz)
    first_order = sp.simplify(_degree_part(alpha_exact, (S.theta_dot,), 1)) + S.theta
    printed = S.theta + S.R_C * S.theta_dot / S.V
    diff = sp.simplify(printed - first_order)
    tau = p.R_C_ft / p.V_ss_fps
    verified = sp.simplify(diff - S.R_C * S.theta_dot * (1 - sp.cos(S.theta)) / S.V) == 0
    return ErratumRow(
        id="E10",
        location="Eq. 13",
        printed=_m(_PRINTED_TEX["eq13"]),
        derived=_m(rf"\alpha = {_latex(alpha_exact)} = {_latex(first_order)} + O(\dot\theta^2)"),
        difference=_m(diff) + " at first order in θ̇",
        status="note",
        note=(
            "Eq. 13 linearises the canopy angle of attack for a CM descending vertically in "
            "still air (also cos θ ≈ 1). The full model uses the atan2 form; the rotational "
            f"model keeps Eq. 13 as pinned. The induced angle is not small: R_C/V_ss = {tau:.3g} s."
        ),
        verified=verified,
        derived_expr=alpha_exact,
        difference_expr=diff,
    )


def _row_eq14_stiffness(p: Parameters) -> ErratumRow:
    S = SYM
    printed = _printed_eq14()[1].subs(S.w_C_printed, S.W_C)
    derived = eq14(None).stiffness
    diff = sp.factor(printed - derived.subs(S.n, 2))
    co = eq19_coefficients_numeric(p, False)
    k1_printed = co["k"] + co["c"] * p.CN_alpha / 2
    verified = sp.simplify(diff - 2 * S.q * S.S_ref * S.CN_alpha / (S.m_C * S.L)) == 0
    return ErratumRow(
        id="E11",
        location="Eq. 14, linear stiffness",
        printed=_m(_PRINTED_TEX["eq14_stiffness"]),
        derived=_m(_latex(_display_forms(None)["k1"], order="none")),
        difference=_m(diff),
        status="erratum",
        note=(
            "Sign of the aerodynamic stiffness: Eq. 6's slope at α = 0 is -C_Nα/2, so the "
            "unstable C_N weakens the restoring moment. Table 1/2: k1 = "
            f"{_fmt(co['k1'])} 1/s^2 derived ({_fmt(math.sqrt(co['k1']))} rad/s), "
            f"{_fmt(k1_printed)} 1/s^2 printed ({_fmt(math.sqrt(k1_printed))} rad/s)."
        ),
        verified=verified,
        printed_expr=printed,
        derived_expr=derived,
        difference_expr=diff,
    )


def _row_eq14_damping() -> ErratumRow:
    S = SYM
    printed = _printed_eq14()[0]
    pinned = eq14(False).damping.subs(S.n, 2)
    printed_sign = eq14(True).damping.subs(S.n, 2)
    diff = sp.factor(printed - pinned)
    diff_printed_sign = sp.simplify(printed - printed_sign)
    c = 2 * S.q * S.S_ref / (S.m_C * S.L)
    # Split each damping into its C_Nadot part and its C_N_alpha R_C/(2V) part.
    unsteady_agrees = (
        sp.simplify(sp.diff(printed, S.CN_alphadot) - sp.diff(printed_sign, S.CN_alphadot)) == 0
        and sp.simplify(sp.diff(printed, S.CN_alphadot) + sp.diff(pinned, S.CN_alphadot)) == 0
    )
    induced_agrees = all(
        sp.simplify(sp.diff(printed, S.CN_alpha) - sp.diff(d, S.CN_alpha)) == 0
        for d in (pinned, printed_sign)
    )
    verified = (
        diff_printed_sign == 0
        and sp.simplify(diff - 2 * c * S.CN_alphadot) == 0
        and unsteady_agrees
        and induced_agrees
    )
    # The display forms are checked against eq14(...).damping where they are built.
    pinned_form = _display_forms(False)["b"]
    printed_sign_form = _display_forms(True)["b"]
    return ErratumRow(
        id="E12",
        location="Eq. 14, linear damping",
        printed=_m(_PRINTED_TEX["eq14_damping"]),
        derived=_m(_latex(pinned_form, order="none"))
        + " (pinned); with s = -1: "
        + _m(_latex(printed_sign_form, order="none")),
        difference=_m(diff) + " (pinned); 0 with s = -1",
        status="erratum",
        note=(
            "The induced part -(nqS/(m_C L)) C_Nα R_C/(2V) (Eq. 6's slope -C_Nα/2 times "
            "Eq. 13's R_C θ̇/V) agrees under either sign; the C_Nα̇ part agrees only with the "
            "printed Eq. 11 sign (E7). The printed damping thus uses the slope -C_Nα/2 that the "
            "printed stiffness (E11) contradicts: Eq. 14 is not self-consistent as printed."
        ),
        verified=verified,
        printed_expr=printed,
        derived_expr=pinned,
        difference_expr=diff,
    )


def _row_eq14_nonlinear() -> ErratumRow:
    S = SYM
    printed = _printed_eq14()[2].subs(S.w_C_printed, S.W_C)
    derived = eq14(None).nonlinear_cubic
    diff = sp.simplify(sp.expand(printed - derived.subs(S.n, 2)))
    full = eq14(None).nonlinear
    return ErratumRow(
        id="E13",
        location="Eq. 14, nonlinear part",
        printed=_m(_PRINTED_TEX["eq14_nonlinear"]),
        derived=_m(eq14_latex(None)["nonlinear"]),
        difference=_m(diff) + " (sin at cubic order)",
        status="agrees",
        note=(
            "Agrees with sin θ truncated at θ^3 (Eq. 12). pendctl's rotational model keeps the "
            "full sin: the nonlinear part is k(sin θ - θ) + K3 α^3."
        ),
        verified=diff == 0
        and sp.simplify(_degree_part(full, (S.theta, S.theta_dot), 3) - derived) == 0,
        printed_expr=printed,
        derived_expr=full,
        difference_expr=diff,
    )


def _row_three_chutes() -> ErratumRow:
    S = SYM
    co = eq19_coefficients(None)
    scale = {
        S.n: sp.Rational(3, 2) * S.n,
        S.m_C: sp.Rational(3, 2) * S.m_C,
        S.W_C: sp.Rational(3, 2) * S.W_C,
    }
    c_ratio = sp.simplify(co["c"].subs(scale, simultaneous=True) / co["c"])
    k_ratio = sp.simplify(co["k"].subs(scale, simultaneous=True) / co["k"])
    p2, p3 = preset("cdt311"), preset("three_chute")
    n2, n3 = eq19_coefficients_numeric(p2), eq19_coefficients_numeric(p3)
    q_ratio = n3["q_ss"] / n2["q_ss"]
    tau_ratio = n3["tau"] / n2["tau"]
    verified = c_ratio == 1 and k_ratio == 1 and abs(n3["c"] / n2["c"] - q_ratio) < 1e-12
    return ErratumRow(
        id="E14",
        location="Sec. III (three parachutes)",
        printed="a coefficient of 3 replaces 2 in Eqs. 3 and 4; W_C, m_C of three canopies",
        derived=_m(
            rf"c = {_latex(_display_forms(None)['c'], order='none')},\ "
            rf"k = {_latex(_display_forms(None)['k'], order='none')}"
        )
        + ": unchanged by n, W_C, m_C × 3/2 at fixed q",
        difference="(modelling note)",
        status="note",
        note=(
            "The 2 of Eqs. 11 and 14 is n as well. At fixed q the aerodynamic forces scale by "
            "3/2, but so does the canopy inertia, so the rotational model changes only through "
            f"q_ss (× {q_ratio:.4f}) and τ = R_C/V_ss (× {tau_ratio:.4f}). `three_chute`: "
            f"b = {_fmt(n3['b'])} 1/s, k1 = {_fmt(n3['k1'])} 1/s^2 (cdt311: {_fmt(n2['b'])}, "
            f"{_fmt(n2['k1'])}); the model does not explain the three-chute stability, as the "
            "paper says."
        ),
        verified=verified,
    )


def _row_eq18() -> ErratumRow:
    a1, b1, wt = sp.symbols("a_1 b_1 omega_t", real=True)
    printed = sp.atan(a1 / b1)
    derived = sp.atan2(a1, b1)
    # The fundamental a1 cos + b1 sin equals |N| A sin(omega t + phi) for phi = atan2(a1, b1).
    amplitude = sp.sqrt(a1**2 + b1**2)
    identity = sp.simplify(
        sp.expand_trig(amplitude * sp.sin(wt + derived)) - a1 * sp.cos(wt) - b1 * sp.sin(wt)
    )
    at = {a1: 1, b1: -1}
    diff_at = sp.simplify((printed - derived).subs(at))
    # The in-phase coefficient b1 = A Re N of Eq. 14's nonlinearity for Table 2.
    co = eq19_coefficients_numeric(preset("cdt311"))
    re_N = sp.lambdify(
        (SYM.A, SYM.omega),
        sp.re(describing_function()).subs({SYM.k: co["k"], SYM.K3: co["K3"], SYM.tau: co["tau"]}),
        "scipy",
    )
    amp, freq = np.meshgrid(np.linspace(0.02, 1.5, 40), np.linspace(0.02, 2.0, 40))
    b1_positive = bool(np.all(re_N(amp, freq) > 0))
    verified = identity == 0 and diff_at == -sp.pi and b1_positive
    return ErratumRow(
        id="E15",
        location="Eq. 18",
        printed=_m(_PRINTED_TEX["eq18"]),
        derived=_m(r"\phi(N) = " + _latex(derived)),
        difference=_m(diff_at) + " at (a1, b1) = (1, -1)",
        status="erratum",
        note=(
            "tan⁻¹(a1/b1) loses the quadrant when b1 < 0 (off by π); N = (b1 + j a1)/A. "
            "For Eq. 14's nonlinearity `describing_function()` gives b1 > 0 for Table 2 "
            "(checked for A ≤ 1.5 rad, ω ≤ 2 rad/s), so the printed form does no harm there."
        ),
        verified=verified,
        printed_expr=printed,
        derived_expr=derived,
        difference_expr=diff_at,
    )


def _row_eq19(p: Parameters) -> ErratumRow:
    S = SYM
    co = eq19_coefficients(None)
    th, thd = S.theta, S.theta_dot
    eq19_cubic = (
        co["k2"] * th**3
        + co["k2"] * co["a1"] * th**2 * thd
        + co["k2"] * co["a2"] * th * thd**2
        + co["k2"] * co["a3"] * thd**3
    )
    diff = sp.simplify(sp.expand(eq19_cubic - eq14(None).nonlinear_cubic))
    k2_def = sp.simplify(co["k2"] - (co["K3"] - co["k"] / 6))
    a_defs = [
        sp.simplify(co["k2"] * co["a1"] - 3 * co["tau"] * co["K3"]),
        sp.simplify(co["k2"] * co["a2"] - 3 * co["tau"] ** 2 * co["K3"]),
        sp.simplify(co["k2"] * co["a3"] - co["tau"] ** 3 * co["K3"]),
    ]
    num = eq19_coefficients_numeric(p)
    printed = S.k2 * (th**3 + S.a1 * th**2 * thd + S.a2 * thd**2 * th + S.a3 * thd**3)
    return ErratumRow(
        id="E16",
        location="Eq. 19",
        printed=_m(_PRINTED_TEX["eq19"]),
        derived=_m(
            r"k_2 = K_3 - \frac{k}{6},\ k_2 a_1 = 3\tau K_3,\ k_2 a_2 = 3\tau^2 K_3,\ "
            r"k_2 a_3 = \tau^3 K_3"
        ),
        difference=_m(diff) + " (cubic part, with these definitions)",
        status="definition",
        note=(
            "One k2 for all cubic terms is a definition: k2 merges sin's -k/6 with "
            "K3 = nqS C_Nα/(2 m_C L α_o^2), so the a_i depend on gravity too and are undefined "
            "if K3 = k/6; θ^5 and higher terms of sin are dropped. Table 1/2: "
            f"k2 = {_fmt(num['k2'])} 1/s^2, a1 = {_fmt(num['a1'])} s, a2 = {_fmt(num['a2'])} s^2, "
            f"a3 = {_fmt(num['a3'])} s^3."
        ),
        verified=diff == 0 and k2_def == 0 and all(a == 0 for a in a_defs),
        printed_expr=printed,
        derived_expr=eq19_cubic,
        difference_expr=diff,
    )


def _row_lyapunov(p: Parameters) -> ErratumRow:
    S = SYM
    th, thd = S.theta, S.theta_dot
    printed = -S.b * thd**2 - S.k2 * S.a1 * th**2 * thd**2 - S.k2 * S.a3 * thd**4
    frozen = lyapunov_rate("frozen")
    state = lyapunov_rate("state")
    no_k3 = lyapunov_rate("no_k3")
    theta_ddot = S.theta_ddot
    compact = printed + S.k2 * S.a2 * th**2 * thd * theta_ddot
    diff = sp.expand(printed - compact)
    shown = _ordered_sum(
        _prod(-1, S.b, thd**2),
        _prod(-1, S.k2, S.a1, th**2, thd**2),
        _prod(-1, S.k2, S.a3, thd**4),
        _prod(S.k2, S.a2, th**2, thd, theta_ddot),
    )
    checks = [
        sp.expand(frozen - printed) == 0,
        sp.expand(compact.subs(theta_ddot, _eq19_theta_ddot()) - state) == 0,
        sp.expand(no_k3 - printed + S.k2 * S.a2 * th * thd**3) == 0,
    ]
    # A point near the origin where the paper's V grows, with the printed sign (b > 0):
    # along theta_dot = -delta, V_dot ~ -b delta^2 + k1 k2 a2 theta^3 delta.
    num = eq19_coefficients_numeric(p, eq11_sign=True)
    vals = {
        S.b: num["b"],
        S.k1: num["k1"],
        S.k2: num["k2"],
        S.a1: num["a1"],
        S.a2: num["a2"],
        S.a3: num["a3"],
    }
    theta0 = 0.05
    delta = 0.5 * num["k1"] * num["k2"] * num["a2"] * theta0**3 / num["b"]
    V_dot_at = float(state.subs(vals).subs({th: theta0, thd: -delta}))
    checks.append(V_dot_at > 0)
    return ErratumRow(
        id="E17",
        location="Eqs. 20-25",
        printed=_m(_PRINTED_TEX["eq25"]),
        derived=_m(r"\dot V = " + _latex(shown, order="none")) + ", θ̈ from Eq. 19",
        difference=_m(diff),
        status="erratum",
        note=(
            "Eq. 25 holds only with k3 = k2 a2 θ̇² frozen while differentiating (dk3/dt dropped). "
            "With V of Eq. 22 as a function of the state the extra term contains "
            "-k1 k2 a2 θ³ θ̇, odd in θ̇, so V̇ takes both signs arbitrarily near the origin "
            f"whatever b: with the printed sign, V̇ = {V_dot_at:.2g} > 0 at "
            f"(θ, θ̇) = ({theta0}, {-delta:.3g}). With V free of k3, V̇ = Eq. 25 - k2 a2 θ θ̇³."
        ),
        verified=all(checks),
        printed_expr=printed,
        derived_expr=state,
        difference_expr=diff,
    )


def _row_b_sign(p: Parameters) -> ErratumRow:
    S = SYM
    b_expr = eq19_coefficients(False)["b"]
    b_pin = eq19_coefficients_numeric(p, False)["b"]
    b_pr = eq19_coefficients_numeric(p, True)["b"]
    V25_on_axis = (-S.b * S.theta_dot**2 - S.k2 * S.a3 * S.theta_dot**4).subs(
        {S.theta_dot: sp.Rational(1, 100)}
    )
    num = eq19_coefficients_numeric(p, False)
    value = float(V25_on_axis.subs({S.b: num["b"], S.k2: num["k2"], S.a3: num["a3"]}))
    verified = b_pin < 0 < b_pr and value > 0
    return ErratumRow(
        id="E18",
        location="Sec. IV.C, conclusion after Eq. 25",
        printed="V̇ negative semi-definite; global stability of the pendulum limit cycle",
        derived=_m(rf"b = {_latex(_display_forms(False)['b'], order='none')}")
        + f" = {_fmt(b_pin)} 1/s",
        difference=f"Eq. 25 at (0, 0.01): V̇ = {value:.2g} > 0",
        status="erratum",
        note=(
            "With the pinned sign b < 0, so V̇ ≈ -b θ̇² > 0 near the origin (the unstable focus "
            f"that feeds the limit cycle). With the printed sign b = {_fmt(b_pr)} 1/s > 0 and "
            "Eq. 25 would make the origin globally attractive, leaving no limit cycle. Either "
            "way V̇ ≤ 0 would prove stability of the origin, not of a limit cycle."
        ),
        verified=verified,
        derived_expr=b_expr,
    )


@functools.lru_cache(maxsize=1)
def _errata_rows() -> tuple:
    p = preset("cdt311")
    return (
        _row_R_L(p),
        _row_eq1(),
        _row_eq2(),
        _row_weight_vs_mass(p),
        _row_eq5_eq6(),
        _row_eq9(),
        _row_eq11_sign(p),
        _row_CNadot_rate(),
        _row_w_C(),
        _row_eq13(p),
        _row_eq14_stiffness(p),
        _row_eq14_damping(),
        _row_eq14_nonlinear(),
        _row_three_chutes(),
        _row_eq18(),
        _row_eq19(p),
        _row_lyapunov(p),
        _row_b_sign(p),
    )


def errata_table() -> list[ErratumRow]:
    """The errata of the paper, each row checked with sympy (numbers for ``cdt311``).

    Examples
    --------
    >>> rows = errata_table()
    >>> rows[0].id, rows[0].status
    ('E1', 'inconsistent')
    >>> all(r.verified for r in rows)
    True
    """
    return list(_errata_rows())


_HEADER = """# Errata of the paper

Generated by `pendctl.derivation.render_errata_markdown()`; do not edit by hand
(`python -m pendctl.derivation > docs/errata.md` rewrites it, and a test checks it is current).

*Printed* is typed from the paper. *Derived* is computed by `pendctl.derivation`
(Kane's method with `sympy.physics.mechanics`, then Eqs. 4, 6 and 13 substituted).
*Printed − derived* is their sympy difference, with n = 2 where the paper writes 2.
*Verified* says whether the module's sympy check of the row's claim holds.
Numbers are for the `cdt311` preset (Tables 1 and 2, placeholder values). pendctl follows
`conventions.md`: C_N,total = C_N(α) − s C_Nα̇ θ̇ with s = +1 (s = −1, `eq11_sign=True`,
reproduces the printed Eq. 11); R_C = L − R_L with Table 1's R_L in the aerodynamics.

Status: *erratum* (the print is wrong), *inconsistent* (printed values contradict each
other), *notation*, *definition* (a choice the paper leaves implicit), *note* (modelling
remark), *agrees*.
"""


def _cell(text: str) -> str:
    return text.replace("|", r"\vert ").replace("\n", " ")


def render_errata_markdown() -> str:
    """The errata table as Markdown (the content of ``docs/errata.md``)."""
    head = "| ID | Location | Printed | Derived | Printed − derived | Status | Verified | Note |"
    lines = [_HEADER, head, "|" + "---|" * 8]
    for r in errata_table():
        cells = [r.id, r.location, r.printed, r.derived, r.difference, r.status,
                 "yes" if r.verified else "**no**", r.note]  # fmt: skip
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover - regeneration entry point
    print(render_errata_markdown(), end="")
