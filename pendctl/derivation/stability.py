"""Sec. IV algebra on Eq. 19 and Eq. 14: the Lyapunov rate and the describing function.

Both work in the coefficient symbols of :data:`~.symbols.SYM` (b, k1, k2, a_i, k3; k, K3,
tau), so they state the paper's algebra independently of the coefficient values; the
values come from :func:`~.equations.eq19_coefficients`.

Examples
--------
>>> SYM.tau in describing_function().free_symbols
True
"""

from __future__ import annotations

import functools

import sympy as sp

from .symbols import SYM

__all__ = ["lyapunov_rate", "describing_function"]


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
