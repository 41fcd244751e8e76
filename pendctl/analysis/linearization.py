"""Equilibria of the rotational and full models and their linearisations (python-control).

Equilibria (still air, constant density, theta = theta_dot = 0):

* ``origin``, rotational model: theta = 0. The linearisation is exactly
  theta_ddot + b theta_dot + k1 theta = 0 (Eq. 14's linear part), A = [[0, 1], [-k1, -b]].
* ``origin``, full model: the steady vertical descent, u = 0, w = V_ss, alpha = 0, where
  W_C + W_L = n q S C_A(0).
* ``glide+`` / ``glide-``, full model: the two stable trims of C_N (Fig. 1), alpha = +/- alpha_o.
  There C_N(alpha_o) = 0, so A_z = 0 and the moment of Eq. 2 vanishes at theta = 0; Eq. 1
  leaves no lateral force and the vertical balance W_C + W_L = A_x = n q S C_A(alpha_o) with
  C_A(alpha_o) = CA0 (Eq. 5). Hence V_glide = sqrt(2 W / (rho n S CA0)) and, from
  alpha = -atan2(u, w) = +/- alpha_o, u = -/+ V_glide sin(alpha_o), w = V_glide cos(alpha_o):
  a steady descent with a lateral glide. The equilibrium is solved numerically from the
  force balance (the closed form is its check).

Jacobians are central differences of :func:`pendctl.models.rotational_rhs` and
:func:`pendctl.models.full_rhs`. The full model's x and z columns are identically zero
(position enters neither the forces nor, at constant density, the air data), so x and z are
neutral integrators that only add two zero eigenvalues; the state-space model is formed on
(u, w, theta, theta_dot), and :attr:`Equilibrium.neutral_states` says so.

Examples
--------
>>> import pendctl
>>> from pendctl.analysis.linearization import linearize
>>> eq = linearize(pendctl.preset("cdt311"), "origin", model="rotational")
>>> eq.stable, eq.kind
(False, 'unstable focus')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..model.formulas import airspeed_from_pressure, steady_descent_pressure
from ..models import full_rhs, rotational_rhs
from ..params import Parameters, parameter_set_argument

__all__ = [
    "EQUILIBRIUM_NAMES",
    "Equilibrium",
    "central_jacobian",
    "classify_eigenvalues",
    "glide_velocity",
    "equilibrium_state",
    "linearize",
    "equilibria",
]

EQUILIBRIUM_NAMES = ("origin", "glide+", "glide-")
_REDUCED = slice(2, 6)  # u, w, theta, theta_dot of the full state
_FULL_LIN_STATES = ("u_fps", "w_fps", "theta_rad", "theta_dot_rad_s")
_ROT_STATES = ("theta_rad", "theta_dot_rad_s")


def central_jacobian(fun, x0, rel_step: float = 1e-6, abs_step: float = 1e-7) -> np.ndarray:
    """Jacobian of ``fun`` at ``x0`` by central differences (error O(h^2)).

    The step of coordinate j is ``rel_step * |x0_j| + abs_step``.

    Examples
    --------
    >>> import numpy as np
    >>> J = central_jacobian(lambda x: np.array([x[0] ** 2, x[0] * x[1]]), [3.0, 2.0])
    >>> np.allclose(J, [[6, 0], [2, 3]])
    True
    """
    x0 = np.asarray(x0, dtype=float)
    f0 = np.asarray(fun(x0), dtype=float)
    J = np.empty((f0.size, x0.size))
    for j in range(x0.size):
        h = rel_step * abs(x0[j]) + abs_step
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (np.asarray(fun(xp)) - np.asarray(fun(xm))) / (2.0 * h)
    return J


def classify_eigenvalues(eigenvalues, tol: float = 1e-9) -> str:
    """Name an equilibrium from its eigenvalues: e.g. ``"unstable focus"``, ``"saddle"``.

    In the plane: node (real, same sign), saddle (real, opposite signs), focus (complex
    pair), center (imaginary pair). In higher dimension, a complex pair with real parts of
    mixed signs elsewhere gives ``"saddle-focus"``; the prefix is ``stable``/``unstable``
    (saddles are unstable by definition).
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    re = lam.real
    scale = max(1.0, float(np.max(np.abs(lam)))) * tol
    complex_pair = bool(np.any(np.abs(lam.imag) > scale))
    if np.all(np.abs(re) <= scale) and complex_pair:
        return "center"
    pos, neg = bool(np.any(re > scale)), bool(np.any(re < -scale))
    if pos and neg:
        return "saddle-focus" if complex_pair else "saddle"
    shape = "focus" if complex_pair else "node"
    if not pos and not neg:
        return f"non-hyperbolic {shape}"
    if np.any(np.abs(re) <= scale):
        return f"non-hyperbolic {shape}"
    return f"{'unstable' if pos else 'stable'} {shape}"


@dataclass
class Equilibrium:
    """An equilibrium and its linearisation.

    Attributes
    ----------
    name : str
        ``origin``, ``glide+`` or ``glide-``.
    model : str
        ``rotational`` or ``full``.
    theta_rad, alpha_rad : float
        Swing angle and canopy angle of attack at the equilibrium.
    state : ndarray
        Equilibrium state of the model (6 states for the full model, x = z = 0).
    state_names : tuple
        States of the linear model (the full model's x, z are left out, see module doc).
    eigenvalues : ndarray, complex
        Eigenvalues of A, sorted by decreasing real part.
    natural_frequency_rad_s, damping_ratio : ndarray
        |lambda| and -Re(lambda)/|lambda| of each eigenvalue.
    stable : bool
        All Re(lambda) < 0.
    kind : str
        See :func:`classify_eigenvalues`.
    sys : control.StateSpace
        Inputs ``moment_rad_s2`` (rotational) or ``wind_x_fps, wind_z_fps`` (full); outputs
        ``theta_rad`` (rotational) or ``theta_rad, v_down_air_fps, v_lat_air_signed_fps``
        (u - W_x: the flight channel |u - W_x| is not differentiable at u = W_x).
    neutral_states : tuple
        States left out because their Jacobian columns vanish (``("x_ft", "z_ft")``).
    airspeed_fps : float
        Canopy airspeed at the equilibrium.
    """

    name: str
    model: str
    theta_rad: float
    alpha_rad: float
    state: np.ndarray
    state_names: tuple
    eigenvalues: np.ndarray
    natural_frequency_rad_s: np.ndarray
    damping_ratio: np.ndarray
    stable: bool
    kind: str
    sys: object = field(repr=False)
    neutral_states: tuple = ()
    airspeed_fps: float = float("nan")
    params: Parameters = field(default=None, repr=False)
    eq11_sign: bool = False

    @property
    def A(self) -> np.ndarray:
        return np.asarray(self.sys.A)

    def to_dict(self) -> dict:
        """JSON-ready entry of the ``equilibria`` list of ``pendctl analyze``."""
        return {
            "name": self.name,
            "model": self.model,
            "theta_rad": float(self.theta_rad),
            "alpha_rad": float(self.alpha_rad),
            "eigenvalues": [[float(v.real), float(v.imag)] for v in self.eigenvalues],
            "stable": bool(self.stable),
            "kind": self.kind,
            "state": [float(v) for v in self.state],
            "natural_frequency_rad_s": [float(v) for v in self.natural_frequency_rad_s],
            "damping_ratio": [float(v) for v in self.damping_ratio],
        }

    def __repr__(self):
        lam = ", ".join(f"{v.real:.5g}{v.imag:+.5g}j" for v in self.eigenvalues)
        return (
            f"Equilibrium(name={self.name!r}, model={self.model!r}, theta_rad={self.theta_rad:.4g},"
            f" alpha_rad={self.alpha_rad:.4g}, kind={self.kind!r}, eigenvalues=[{lam}])"
        )


@parameter_set_argument()
def glide_velocity(params: Parameters, sign: int = +1) -> tuple[float, float]:
    """Closed-form CM velocity (u, w) of the glide equilibrium alpha = sign * alpha_o, ft/s."""
    if sign not in (+1, -1):
        raise ValueError(f"sign: must be +1 or -1, got {sign!r}")
    # At alpha = +/- alpha_o, C_A = CA0 (Eq. 5) carries the weight.
    q = steady_descent_pressure(params.weight_lbf, params.n_chutes, params.S_ref_ft2, params.CA0)
    V = float(airspeed_from_pressure(q, params.rho_slug_ft3))
    return -sign * V * math.sin(params.alpha_o), V * math.cos(params.alpha_o)


@parameter_set_argument()
def equilibrium_state(params: Parameters, name: str = "origin", model: str = "full",
                      eq11_sign: bool = False) -> np.ndarray:  # fmt: skip
    """Equilibrium state of the model, solved numerically from the force balance.

    The full model's (u, w) is found by ``scipy.optimize.least_squares`` on (u_dot, w_dot)
    at theta = theta_dot = 0, started 10% away from the equilibrium's alpha and speed, so
    that the result is a genuine check of the closed form (:func:`glide_velocity`).
    """
    if name not in EQUILIBRIUM_NAMES:
        raise ValueError(f"name: must be one of {EQUILIBRIUM_NAMES}, got {name!r}")
    if model == "rotational":
        if name != "origin":
            raise ValueError(f"name: the rotational model has no {name!r} equilibrium")
        return np.zeros(2)
    if model != "full":
        raise ValueError(f"model: must be 'rotational' or 'full', got {model!r}")
    alpha_target = {"origin": 0.0, "glide+": params.alpha_o, "glide-": -params.alpha_o}[name]
    V0 = params.V_ss_fps

    def accelerations(uw):
        d = full_rhs(0.0, [0.0, 0.0, uw[0], uw[1], 0.0, 0.0], params, eq11_sign=eq11_sign)
        return d[2:4]

    # u_dot = w_dot = 0 at theta = 0 has isolated roots (C_N(alpha) = 0 sets the direction,
    # the vertical balance the speed); start on the chosen branch, 10% off in alpha and speed.
    alpha0, speed0 = 0.9 * alpha_target, 0.9 * V0
    start = [-speed0 * math.sin(alpha0), speed0 * math.cos(alpha0)]
    sol = least_squares(accelerations, start, x_scale=V0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    alpha = -math.atan2(sol.x[0], sol.x[1])
    if abs(alpha - alpha_target) > 1e-6 * max(1.0, abs(alpha_target)):
        raise RuntimeError(f"equilibrium {name!r}: the solve left the branch (alpha = {alpha:.6g})")
    state = np.array([0.0, 0.0, sol.x[0], sol.x[1], 0.0, 0.0])
    # x_dot = u and z_dot = w need not vanish (the cluster descends): check the rest.
    resid = np.abs(full_rhs(0.0, state, params, eq11_sign=eq11_sign)[_REDUCED])
    if np.max(resid) > 1e-9:
        raise RuntimeError(
            f"equilibrium {name!r}: force balance not solved (|f| = {resid.max():.2e})"
        )
    return state


def _pack(name, model, state, A, B, C, D, state_names, inputs, outputs, params, eq11_sign,
          theta, alpha, airspeed, neutral=()):  # fmt: skip
    import control as ct

    sys = ct.ss(A, B, C, D, states=list(state_names), inputs=list(inputs),
                outputs=list(outputs), name=f"{model}_{name}")  # fmt: skip
    lam = np.linalg.eigvals(A).astype(complex)
    lam = lam[np.lexsort((-lam.imag, -lam.real))]
    wn = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(wn > 0, -lam.real / wn, -1.0)
    return Equilibrium(
        name=name,
        model=model,
        theta_rad=float(theta),
        alpha_rad=float(alpha),
        state=np.asarray(state, dtype=float),
        state_names=tuple(state_names),
        eigenvalues=lam,
        natural_frequency_rad_s=wn,
        damping_ratio=zeta,
        stable=bool(np.all(lam.real < 0.0)),
        kind=classify_eigenvalues(lam),
        sys=sys,
        neutral_states=tuple(neutral),
        airspeed_fps=float(airspeed),
        params=params,
        eq11_sign=bool(eq11_sign),
    )


@parameter_set_argument()
def linearize(params: Parameters, name: str = "origin", model: str = "rotational",
              eq11_sign: bool = False) -> Equilibrium:  # fmt: skip
    """Linearise the rotational or full model about one of its equilibria.

    Parameters
    ----------
    params : Parameters
    name : {"origin", "glide+", "glide-"}
        The glides exist in the full model only.
    model : {"rotational", "full"}
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.

    Returns
    -------
    Equilibrium
    """
    state = equilibrium_state(params, name, model, eq11_sign)
    if model == "rotational":

        def f(x):
            return rotational_rhs(0.0, x, params, eq11_sign=eq11_sign)

        A = central_jacobian(f, state)
        # The input is an angular acceleration added to theta_ddot (as rotational_iosys).
        B = np.array([[0.0], [1.0]])
        C = np.array([[1.0, 0.0]])
        D = np.zeros((1, 1))
        return _pack(name, model, state, A, B, C, D, _ROT_STATES, ["moment_rad_s2"],
                     ["theta_rad"], params, eq11_sign, 0.0, 0.0, params.V_ss_fps)  # fmt: skip

    def f_full(x):
        return full_rhs(0.0, x, params, eq11_sign=eq11_sign)

    A6 = central_jacobian(f_full, state)
    if np.max(np.abs(A6[:, :2])) > 1e-12:
        raise RuntimeError("linearize: the x, z columns of the full Jacobian are not zero")
    A = A6[_REDUCED, _REDUCED]

    def f_wind(wind):
        return full_rhs(0.0, state, params, wind[0], wind[1], eq11_sign=eq11_sign)[_REDUCED]

    B = central_jacobian(f_wind, np.zeros(2))
    # theta; V_n3,air = w - W_z; signed lateral air speed u - W_x.
    C = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    D = np.array([[0.0, 0.0], [0.0, -1.0], [-1.0, 0.0]])
    u, w = state[2], state[3]
    return _pack(name, model, state, A, B, C, D, _FULL_LIN_STATES, ["wind_x_fps", "wind_z_fps"],
                 ["theta_rad", "v_down_air_fps", "v_lat_air_signed_fps"], params, eq11_sign,
                 0.0, -math.atan2(u, w), math.hypot(u, w), neutral=("x_ft", "z_ft"))  # fmt: skip


@parameter_set_argument()
def equilibria(params: Parameters, eq11_sign: bool = False,
               models=("rotational", "full")) -> list[Equilibrium]:  # fmt: skip
    """All equilibria of the ``equilibria`` block of ``pendctl analyze``.

    ``origin`` of each model in ``models``, then ``glide+`` and ``glide-`` of the full model.
    """
    out = []
    for model in models:
        names = ("origin",) if model == "rotational" else EQUILIBRIUM_NAMES
        out.extend(linearize(params, name, model, eq11_sign) for name in names)
    return out
