"""LaTeX of the derived Eqs. 11, 14 and 19 in the paper's notation and layout.

The display forms are unevaluated sympy expressions arranged as the paper arranges its
terms; each is checked against the derived expression where it is built, so the LaTeX
shows the derivation's result, not a typed copy of it.

Examples
--------
>>> eq11_latex(eq11_sign=False).endswith("= 0")
True
>>> sorted(eq14_latex(False))
['equation', 'linear', 'nonlinear', 'nonlinear_cubic']
"""

from __future__ import annotations

import functools

import sympy as sp

from .equations import eq11, eq14, eq19_coefficients
from .symbols import _CN_FUNC, SYM

__all__ = ["LATEX_NAMES", "eq11_latex", "eq14_latex", "eq19_coefficients_latex"]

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


def _latex(expr, **kwargs) -> str:
    # Unevaluated sums print a negative term as "+ -"; write it as a minus.
    return sp.latex(expr, symbol_names=LATEX_NAMES, **kwargs).replace("+ -", "-")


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
