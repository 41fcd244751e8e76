"""Eq. 11, Eq. 14 and Eq. 19 derived from Kane's theta equation.

Eq. 4 with C_N,total substituted into the derived Eq. 2 gives Eq. 11 (:func:`eq11`, with
``C_N(alpha)`` undefined as in the paper). Substituting Eq. 6 and Eq. 13 (alpha = theta +
R_C theta_dot / V, V held at steady descent) gives Eq. 14, split into its linear part and
``k (sin theta - theta) + K3 alpha^3`` (:func:`eq14`); Eq. 19's coefficients are read off
the split (:func:`eq19_coefficients`). Functions taking ``eq11_sign`` keep the
unsteady-term sign ``s`` symbolic for ``None``, use +1 for ``False`` and -1 for ``True``.

Examples
--------
>>> SYM.s in eq14().damping.free_symbols
True
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp

from ..params import Parameters, parameter_set_argument
from .closure import _LAMBDA_ARGS, _TABLE1_RC, CN_eq6, _param_values, _sign_subs, steady_descent
from .kane import kane_model
from .symbols import _CN_FUNC, SYM

__all__ = [
    "eq11",
    "Eq14",
    "eq14",
    "eq19_coefficients",
    "eq19_coefficients_numeric",
]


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


@parameter_set_argument()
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
