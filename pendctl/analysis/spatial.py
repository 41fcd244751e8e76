"""Modes of the dumbbell in 3-D: the planar cycle's transverse stability and steady coning.

In still air at constant density the 3-D model (:mod:`pendctl.model.spatial`) does not
depend on the CM position, so its modes live in the reduced state
(u, v, w, theta, phi, theta_dot, phi_dot) (:data:`REDUCED_STATES`); it is symmetric under
rotations about the vertical and under the reflection y -> -y.

* :func:`embedded_planar_cycle`: the planar full model's limit cycle is a periodic orbit
  of the 3-D model (v = phi = phi_dot = 0). Shooting in 3-D gives its 7 Floquet
  multipliers. By the reflection symmetry the monodromy matrix splits into an in-plane
  block (u, w, theta, theta_dot), whose multipliers are the planar model's, and an
  out-of-plane block (v, phi, phi_dot), one of whose multipliers is 1: the cycle rotated
  about the vertical is again a cycle. The other two decide whether the pendulum plane is
  transversely stable.
* :func:`coning_solution`: steady coning, the link at a constant cone angle rotating about
  the vertical at a constant rate Omega while the CM circles, is an equilibrium in the
  frame rotating with the link (a relative equilibrium). With the link's azimuth at zero
  at t = 0 (theta = beta, phi = 0) its unknowns are (beta, Omega, u_r, v_r, w) and its
  conditions that the inertial rates are those of a rigid rotation:
  dV/dt = Omega n3 x V, theta_ddot = -Omega^2 tan(beta), phi_ddot = 0. Its stability
  comes from the Floquet multipliers of the same motion as a periodic orbit of the
  reduced state (period 2 pi / |Omega|), found again by shooting.
* :func:`transverse_growth_from_simulation`: the independent check, a long compiled
  simulation started on the planar cycle slightly out of plane; the growth per period of
  the link's spin about the vertical, (b1 x db1/dt) . n3 (zero on every planar swing,
  whatever its plane), against the out-of-plane multiplier.

The vector field is written with the register_jitable formulas of the compiled model
(complex-analytic), so the shooting's complex-step Jacobians are exact to rounding.
docs/spatial.md gives the model and the numbers for cdt311.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..aero import unsteady_sign
from ..core.validation import require_finite, require_positive
from ..model.formulas import axial_coefficient_cubic, normal_coefficient_cubic
from ..model.spatial import (
    SPATIAL_STATES,
    canopy_force,
    link_accelerations,
    link_direction,
    link_rate,
    run_spatial,
    spatial_aux,
    total_angle_of_attack,
)
from ..models import pack_params
from ..params import G_FTPS2, Parameters, parameter_set_argument
from .limit_cycle import LimitCycle, find_limit_cycle, shoot_periodic_orbit

__all__ = [
    "REDUCED_STATES",
    "IN_PLANE",
    "OUT_OF_PLANE",
    "NoConingError",
    "spatial_vector_field",
    "EmbeddedCycle",
    "embedded_planar_cycle",
    "Coning",
    "coning_solution",
    "TransverseGrowth",
    "transverse_growth_from_simulation",
    "link_spin",
]

REDUCED_STATES = SPATIAL_STATES[3:]
#: Indices of the in-plane (u, w, theta, theta_dot) and out-of-plane (v, phi, phi_dot)
#: coordinates in :data:`REDUCED_STATES`.
IN_PLANE = (0, 2, 3, 5)
OUT_OF_PLANE = (1, 4, 6)


class NoConingError(RuntimeError):
    """No steady coning solution was found from the starting point."""


def _check_params(params):
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")


def _vehicle_terms(p: Parameters):
    """(mass, n rho S / 2, R_C, m_C g - W_C, m_C L): the constants of the 3-D equations."""
    half_nrs = 0.5 * p.n_chutes * p.rho_slug_ft3 * p.S_ref_ft2
    return p.mass_slug, half_nrs, p.R_C_ft, p.m_C_slug * G_FTPS2 - p.W_C_lbf, p.m_C_slug * p.L_ft


def _still_air_canopy_force(p: Parameters, sign, half_nrs, rc, velocity, b1, b1_dot):
    """The canopy force of the reduced 3-D fields: the cubic C_A, C_N at the canopy's
    total angle of attack in still air (the canopy R_C above the CM along -b1)."""
    u, v, w = velocity
    va = (u - rc * b1_dot[0], v - rc * b1_dot[1], w - rc * b1_dot[2])
    alpha_t, v_perp, v_perp_norm, airspeed = total_angle_of_attack(va, b1)
    nqs = half_nrs * airspeed * airspeed
    ca = axial_coefficient_cubic(alpha_t, p.CA0, p.CA_alpha, p.alpha_o)
    cn = normal_coefficient_cubic(alpha_t, p.CN_alpha, p.alpha_o)
    return canopy_force(nqs, ca, cn, p.CN_alphadot, sign, b1, v_perp, v_perp_norm, b1_dot)


@parameter_set_argument()
def spatial_vector_field(params: Parameters, eq11_sign: bool = False):
    """The reduced 3-D field in still air at constant density, vectorised and complex-safe.

    Returns
    -------
    callable
        ``f(x)``, ``x`` of shape (7, ...) ordered as :data:`REDUCED_STATES`; it equals the
        compiled :func:`pendctl.model.spatial.spatial_deriv` without wind.

    Examples
    --------
    >>> import pendctl
    >>> p = pendctl.preset("cdt311")
    >>> f = spatial_vector_field(p)
    >>> bool(np.max(np.abs(f(np.array([0, 0, p.V_ss_fps, 0, 0, 0, 0.0])))) < 1e-12)
    True
    """
    _check_params(params)
    p = params
    sign = unsteady_sign(eq11_sign)
    mass, half_nrs, rc, gravity_moment, inertia = _vehicle_terms(p)

    def f(x):
        u, v, w, th, ph, thd, phd = x
        cth, sth, cph, sph = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
        b1, e_th, e_ph = link_direction(cth, sth, cph, sph)
        b1_dot = link_rate(e_th, e_ph, cth, thd, phd)
        F = _still_air_canopy_force(p, sign, half_nrs, rc, (u, v, w), b1, b1_dot)
        thdd, phdd = link_accelerations(
            F, e_th, e_ph, gravity_moment, inertia, (cth, sth, sph), (thd, phd)
        )
        return np.stack(
            [F[0] / mass, F[1] / mass, (F[2] + p.weight_lbf) / mass, thd, phd, thdd, phdd]
        )

    return f


def link_spin(states) -> np.ndarray:
    """(b1 x db1/dt) . n3, rad/s, of states in :data:`REDUCED_STATES` order (rows).

    Zero on any swing in a vertical plane; Omega sin^2(beta) on steady coning.
    """
    s = np.atleast_2d(np.asarray(states, dtype=float))
    th, ph, thd, phd = s[:, 3], s[:, 4], s[:, 5], s[:, 6]
    b1, e_th, e_ph = link_direction(np.cos(th), np.sin(th), np.cos(ph), np.sin(ph))
    b1_dot = link_rate(e_th, e_ph, np.cos(th), thd, phd)
    return b1[0] * b1_dot[1] - b1[1] * b1_dot[0]


def _split(multipliers_of, monodromy, trivial_near=1.0):
    """Eigenvalues of a diagonal block, the one closest to ``trivial_near`` first."""
    mu = np.linalg.eigvals(monodromy[np.ix_(multipliers_of, multipliers_of)]).astype(complex)
    first = int(np.argmin(np.abs(mu - trivial_near)))
    rest = np.delete(mu, first)
    return np.concatenate([[mu[first]], rest[np.argsort(-np.abs(rest), kind="stable")]])


@dataclass
class EmbeddedCycle:
    """The planar limit cycle as a periodic orbit of the 3-D model.

    Attributes
    ----------
    period_s, amplitude_rad : float
        Of the planar cycle (shooting in 3-D refines the period).
    initial_state : ndarray (7,)
        Section point (theta = 0, upwards), :data:`REDUCED_STATES` order.
    floquet_multipliers : ndarray (7,), complex
        All multipliers, the trivial one first.
    in_plane_multipliers : ndarray (4,)
        Of the (u, w, theta, theta_dot) block, the trivial one first: the planar model's.
    out_of_plane_multipliers : ndarray (3,)
        Of the (v, phi, phi_dot) block, the rotation-symmetry one (1) first.
    transverse_multiplier : complex
        The out-of-plane multiplier of largest modulus after the symmetry one.
    transversely_stable : bool
        Both non-symmetry out-of-plane multipliers inside the unit circle.
    monodromy : ndarray (7, 7)
    residual : float
        Shooting residual max |phi_T(x0) - x0|.
    converged : bool
        Whether the shooting met its tolerance.
    planar : LimitCycle
        The planar full-model cycle it was started from.
    """

    period_s: float
    amplitude_rad: float
    initial_state: np.ndarray
    floquet_multipliers: np.ndarray
    in_plane_multipliers: np.ndarray
    out_of_plane_multipliers: np.ndarray
    transverse_multiplier: complex
    transversely_stable: bool
    monodromy: np.ndarray = field(repr=False)
    residual: float = 0.0
    converged: bool = True
    planar: LimitCycle = field(repr=False, default=None)

    def __repr__(self):
        mu = ", ".join(f"{m.real:.6g}{m.imag:+.3g}j" for m in self.out_of_plane_multipliers)
        return (
            f"EmbeddedCycle(period_s={self.period_s:.6g}, amplitude_rad="
            f"{self.amplitude_rad:.4g}, out_of_plane_multipliers=[{mu}], "
            f"transversely_stable={self.transversely_stable})"
        )

    def to_dict(self) -> dict:
        def cx(values):
            return [[float(m.real), float(m.imag)] for m in values]

        return {
            "period_s": self.period_s,
            "amplitude_rad": self.amplitude_rad,
            "in_plane_multipliers": cx(self.in_plane_multipliers),
            "out_of_plane_multipliers": cx(self.out_of_plane_multipliers),
            "transverse_multiplier_modulus": float(abs(self.transverse_multiplier)),
            "transversely_stable": self.transversely_stable,
            "residual": self.residual,
            "converged": self.converged,
        }


@parameter_set_argument()
def embedded_planar_cycle(
    params: Parameters, eq11_sign: bool = False, planar: LimitCycle | None = None
) -> EmbeddedCycle:
    """The planar full model's limit cycle in 3-D and its Floquet multipliers by shooting.

    Parameters
    ----------
    params : Parameters
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.
    planar : LimitCycle, optional
        The planar full-model cycle (``find_limit_cycle(params, "full")``) if already at hand.

    Returns
    -------
    EmbeddedCycle
    """
    _check_params(params)
    if planar is None:
        planar = find_limit_cycle(params, "full", eq11_sign=eq11_sign)
    elif planar.model != "full":
        raise ValueError(f"planar: expected a full-model cycle, got a {planar.model} one")
    u, w, th, thd = planar.initial_state
    x0 = np.array([u, 0.0, w, th, 0.0, thd, 0.0])
    res = shoot_periodic_orbit(
        spatial_vector_field(params, eq11_sign), x0, planar.period_s, section_index=3
    )
    M = res.monodromy
    out = _split(list(OUT_OF_PLANE), M)
    return EmbeddedCycle(
        period_s=res.period_s,
        amplitude_rad=planar.amplitude_rad,
        initial_state=res.initial_state,
        floquet_multipliers=res.floquet_multipliers,
        in_plane_multipliers=_split(list(IN_PLANE), M),
        out_of_plane_multipliers=out,
        transverse_multiplier=complex(out[1]),
        transversely_stable=bool(np.all(np.abs(out[1:]) < 1.0)),
        monodromy=M,
        residual=res.residual,
        converged=res.converged,
        planar=planar,
    )


# ------------------------------------------------------------------------------- coning
@dataclass
class Coning:
    """Steady coning: the link at a constant cone angle rotating about the vertical.

    Attributes
    ----------
    cone_angle_rad : float
        Angle between the link and the vertical.
    rotation_rate_rad_s : float
        Omega, the link's rate about +n3 (down): positive is clockwise seen from above.
        Both senses are solutions (the mirror image); the solve returns the one nearest
        its start.
    period_s : float
        2 pi / |Omega|.
    cm_velocity_rotating_fps : tuple
        (u_r, v_r, w): the CM velocity in the rotating frame whose first axis is the link's
        horizontal direction (from the canopy towards the capsule).
    cm_circle_radius_ft : float
        Radius of the CM's horizontal circle, |V_h| / |Omega|.
    total_angle_of_attack_rad : float
    floquet_multipliers : ndarray (7,), complex
        Of the motion as a periodic orbit of the reduced state, the trivial one first.
    stable : bool
        All non-trivial multipliers inside the unit circle.
    residual : float
        Max |residual| of the relative-equilibrium conditions, the accelerations in g and
        the angular ones in rad/s^2.
    converged : bool
        Whether the shooting of the periodic orbit (which gives the multipliers) met its
        tolerance.
    initial_state : ndarray (7,)
        The reduced state at azimuth zero.
    """

    cone_angle_rad: float
    rotation_rate_rad_s: float
    period_s: float
    cm_velocity_rotating_fps: tuple
    cm_circle_radius_ft: float
    total_angle_of_attack_rad: float
    floquet_multipliers: np.ndarray
    stable: bool
    residual: float
    converged: bool
    initial_state: np.ndarray = field(repr=False)

    def __repr__(self):
        return (
            f"Coning(cone_angle_rad={self.cone_angle_rad:.6g}, rotation_rate_rad_s="
            f"{self.rotation_rate_rad_s:.6g}, period_s={self.period_s:.6g}, "
            f"stable={self.stable})"
        )

    def to_dict(self) -> dict:
        return {
            "cone_angle_rad": self.cone_angle_rad,
            "rotation_rate_rad_s": self.rotation_rate_rad_s,
            "period_s": self.period_s,
            "cm_velocity_rotating_fps": list(self.cm_velocity_rotating_fps),
            "cm_circle_radius_ft": self.cm_circle_radius_ft,
            "total_angle_of_attack_rad": self.total_angle_of_attack_rad,
            "floquet_multipliers": [
                [float(m.real), float(m.imag)] for m in self.floquet_multipliers
            ],
            "stable": self.stable,
            "residual": self.residual,
            "converged": self.converged,
        }


def _coning_state(z):
    """Reduced state at azimuth zero from (beta, Omega, u_r, v_r, w)."""
    beta, omega, u_r, v_r, w = z
    # db1/dt = Omega n3 x b1 = Omega sin(beta) n2 = phi_dot cos(beta) e_phi, e_phi = -n2.
    return np.array([u_r, v_r, w, beta, 0.0, 0.0, -omega * math.tan(beta)])


def _coning_residual(f, z, scale):
    beta, omega, u_r, v_r, w = z
    d = np.asarray(f(_coning_state(z))).real
    return np.array([
        d[0] + omega * v_r,  # dV/dt = Omega n3 x V
        d[1] - omega * u_r,
        d[2],
        d[5] + omega * omega * math.tan(beta),
        d[6],
    ]) / scale  # fmt: skip


def _coning_seed(params, eq11_sign, duration_s=900.0):
    """(beta, Omega, u_r, v_r, w) at the end of a compiled flight from a conical start."""
    p = pack_params(params, eq11_sign=eq11_sign)
    s0 = np.zeros(10)
    s0[5] = params.V_ss_fps
    s0[6] = 0.25
    s0[9] = -0.1
    h = 0.05
    Y = run_spatial(s0[None], p[None], np.empty((1, 0, 0)), spatial_aux(), h,
                    int(duration_s / h), 20)[0]  # fmt: skip
    s = Y[-1, 3:]
    b1, _, _ = link_direction(math.cos(s[3]), math.sin(s[3]), math.cos(s[4]), math.sin(s[4]))
    beta = math.acos(min(1.0, b1[2]))
    if beta < 1e-3:
        raise NoConingError("the flight from a conical start settled to the vertical descent")
    omega = float(link_spin(s)[0]) / math.sin(beta) ** 2
    psi = math.atan2(b1[1], b1[0])
    u_r = math.cos(psi) * s[0] + math.sin(psi) * s[1]
    v_r = -math.sin(psi) * s[0] + math.cos(psi) * s[1]
    return np.array([beta, omega, u_r, v_r, s[2]])


@parameter_set_argument()
def coning_solution(
    params: Parameters, eq11_sign: bool = False, guess=None, tol: float = 1e-11
) -> Coning:
    """Steady coning as a relative equilibrium, and its stability.

    Parameters
    ----------
    params : Parameters
    eq11_sign : bool
    guess : array_like (5,), optional
        (cone angle rad, Omega rad/s, u_r, v_r, w ft/s). Default: the end of a 900-s
        compiled flight started from a conical motion (theta 0.25 rad, phi_dot -0.1 rad/s).
    tol : float
        Tolerance of the least-squares solve (scaled residual).

    Returns
    -------
    Coning

    Raises
    ------
    NoConingError
        When the solve does not converge to a cone of non-zero angle and rate.
    """
    _check_params(params)
    f = spatial_vector_field(params, eq11_sign)
    z0 = _coning_seed(params, eq11_sign) if guess is None else np.array(guess, dtype=float)
    if z0.shape != (5,) or not np.all(np.isfinite(z0)):
        raise ValueError("guess: expected five finite numbers (beta, Omega, u_r, v_r, w)")
    scale = np.array([G_FTPS2, G_FTPS2, G_FTPS2, 1.0, 1.0])
    sol = least_squares(lambda z: _coning_residual(f, z, scale), z0, xtol=tol, ftol=tol,
                        gtol=tol)  # fmt: skip
    z = sol.x
    residual = float(np.max(np.abs(_coning_residual(f, z, scale))))
    beta, omega = float(z[0]), float(z[1])
    if residual > 1e-8 or abs(beta) < 1e-4 or abs(omega) < 1e-6:
        raise NoConingError(
            f"no steady coning for {params.name!r}: the solve ended at cone angle {beta:.3g} "
            f"rad, Omega {omega:.3g} rad/s, residual {residual:.2g}"
        )
    if beta < 0:  # the same cone seen from the opposite azimuth
        z = np.array([-beta, omega, -z[2], -z[3], z[4]])
        beta = -beta
    x0 = _coning_state(z)
    period = 2.0 * math.pi / abs(omega)
    orbit = shoot_periodic_orbit(f, x0, period, section_index=4)
    va = _air_velocity(params, x0)
    b1, _, _ = link_direction(math.cos(beta), math.sin(beta), 1.0, 0.0)
    alpha_t = total_angle_of_attack(va, b1)[0]
    return Coning(
        cone_angle_rad=beta,
        rotation_rate_rad_s=omega,
        period_s=orbit.period_s,
        cm_velocity_rotating_fps=(float(z[2]), float(z[3]), float(z[4])),
        cm_circle_radius_ft=float(math.hypot(z[2], z[3]) / abs(omega)),
        total_angle_of_attack_rad=float(alpha_t),
        floquet_multipliers=orbit.floquet_multipliers,
        stable=orbit.stable,
        residual=residual,
        converged=orbit.converged,
        initial_state=x0,
    )


def _air_velocity(params, x):
    """The canopy's air-relative velocity (still air) of a reduced state."""
    u, v, w, th, ph, thd, phd = x
    b1, e_th, e_ph = link_direction(math.cos(th), math.sin(th), math.cos(ph), math.sin(ph))
    b1_dot = link_rate(e_th, e_ph, math.cos(th), thd, phd)
    rc = params.R_C_ft
    return (u - rc * b1_dot[0], v - rc * b1_dot[1], w - rc * b1_dot[2])


# ---------------------------------------------------------------------- simulation check
@dataclass
class TransverseGrowth:
    """Growth of an out-of-plane disturbance of the planar cycle in a compiled flight.

    Attributes
    ----------
    growth_per_period : float
        exp(slope T) of a straight-line fit of log |spin| per period (the largest |spin|
        of each period) while the disturbance is small.
    periods_fitted : int
    time_s, spin_rad_s : ndarray
        The flight's link spin about the vertical.
    final_cone_angle_rad, final_spin_rad_s : float
        Where the flight ends (a planar swing has zero spin).
    """

    growth_per_period: float
    periods_fitted: int
    time_s: np.ndarray = field(repr=False)
    spin_rad_s: np.ndarray = field(repr=False)
    final_cone_angle_rad: float = 0.0
    final_spin_rad_s: float = 0.0


@parameter_set_argument()
def transverse_growth_from_simulation(
    params: Parameters,
    cycle: EmbeddedCycle,
    phi_dot0_rad_s: float = 1e-7,
    duration_s: float = 1200.0,
    dt_s: float = 0.05,
    eq11_sign: bool = False,
    small_rad_s: float = 1e-4,
) -> TransverseGrowth:
    """A compiled flight from the cycle's section point with phi_dot = ``phi_dot0_rad_s``.

    The growth of the spin's per-period maximum is fitted over the periods where it stays
    below ``small_rad_s`` (the linear regime), skipping the first two (the transient of the
    other modes).
    """
    _check_params(params)
    if not isinstance(cycle, EmbeddedCycle):
        raise ValueError(f"cycle: expected an EmbeddedCycle, got {type(cycle).__name__}")
    phi_dot0_rad_s = require_positive(
        "phi_dot0_rad_s", require_finite("phi_dot0_rad_s", phi_dot0_rad_s)
    )
    duration_s = require_positive("duration_s", require_finite("duration_s", duration_s))
    dt_s = require_positive("dt_s", require_finite("dt_s", dt_s))
    small_rad_s = require_positive("small_rad_s", require_finite("small_rad_s", small_rad_s))
    p = pack_params(params, eq11_sign=eq11_sign)
    s0 = np.zeros(10)
    s0[3:] = cycle.initial_state
    s0[9] = phi_dot0_rad_s
    every = 1
    Y = run_spatial(s0[None], p[None], np.empty((1, 0, 0)), spatial_aux(), dt_s,
                    int(round(duration_s / dt_s)), every)[0]  # fmt: skip
    t = np.arange(Y.shape[0]) * dt_s * every
    spin = link_spin(Y[:, 3:])
    T = cycle.period_s
    n_periods = int(t[-1] // T)
    peaks = np.array([np.max(np.abs(spin[(t >= k * T) & (t < (k + 1) * T)]))
                      for k in range(n_periods)])  # fmt: skip
    k = np.arange(n_periods)
    use = (k >= 2) & (peaks < small_rad_s)
    if np.count_nonzero(use) < 3:
        raise RuntimeError("too few periods in the linear regime: lower phi_dot0_rad_s")
    slope = np.polyfit(k[use], np.log(peaks[use]), 1)[0]
    b1z = np.cos(Y[-1, 6]) * np.cos(Y[-1, 7])
    return TransverseGrowth(
        growth_per_period=float(np.exp(slope)),
        periods_fitted=int(np.count_nonzero(use)),
        time_s=t,
        spin_rad_s=spin,
        final_cone_angle_rad=float(math.acos(min(1.0, b1z))),
        final_spin_rad_s=float(spin[-1]),
    )
