"""The sympy symbols of the dumbbell derivation.

Table 1, Table 2 and environment names follow :class:`~pendctl.params.Parameters`
(:data:`PARAM_SYMBOLS` maps the fields to the symbols). Two lever arms appear:
``Rbar_C, Rbar_L`` are the mass-consistent arms of the inertia, ``R_C`` the aerodynamic
one (``L - R_L``, docs/conventions.md). ``s`` is the unsteady-term sign (+1 pinned, -1 the
sign printed in Eq. 11).

Examples
--------
>>> SYM.theta_dot
thetadot
>>> PARAM_SYMBOLS["L_ft"] is SYM.L
True
"""

from __future__ import annotations

from types import SimpleNamespace

import sympy as sp

__all__ = ["SYM", "PARAM_SYMBOLS"]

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

#: The paper's C_N(alpha), kept undefined in Eq. 11.
_CN_FUNC = sp.Function("C_N")
