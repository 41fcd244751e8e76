"""Harmonic balance of the 3-D dumbbell in two circular modes: which motion is the attractor.

The link's motion is written with its **tilt vector** q = beta (cos lambda, sin lambda)
(tilt beta from the vertical, azimuth lambda about +n3), the coordinates in which the
link direction is

    b1 = (sin(beta) q / beta, cos(beta)) = (S(|q|^2) q, C(|q|^2)),

S(s) = sin(sqrt s) / sqrt s and C(s) = cos(sqrt s) being entire in s (no singularity at
the hanging position). Kane's link equations of :mod:`pendctl.model.spatial`,
b1 x d2b1/dt2 = b1 x G, become in q the exact 2-DOF form

    q_ddot = (J^T J)^-1 J^T (G - H(q, q_dot)),   J = db1/dq,   H = d2b1/dt2 at q_ddot = 0,

(:func:`tilt_vector_field`, the same formulas as the compiled model, nothing small-angle)
and the CM obeys m dV/dt = F + W n3. Written as a complex number q = q1 + i q2, a planar
swing of amplitude A is q = (A/2) e^{i w t} + (A/2) e^{-i w t} and a cone of angle beta
is q = beta e^{i Omega t}: the two circular modes of the epicyclic description of coning
(:mod:`pendctl.analysis.spatial_regimes` reads a flight in the same two modes). In
general, in the frame turning at the swing plane's precession rate Omega_p,

    q = e^{i Omega_p t} sum_k c_k e^{i k w t},   k = +/-1 (a+ = c_1, a- = c_-1), +/-3, ...

and the CM velocity is expanded in the same way (the horizontal velocity in the odd
harmonics, the vertical one in the even ones; the symmetry psi -> psi + pi, q -> -q
allows no others). Galerkin's projection of the equations of motion on each retained
harmonic, averaged over one period by the uniform rule on ``n_points`` phases (exact for
these smooth periodic integrands; the cubic C_N of the true total angle of attack, the
full sin and cos of the tilt and the dynamic pressure are kept as they are), gives the
harmonic-balance equations of :func:`balance_motion`:

* ``planar``: q real (c_-k = conj(c_k)), Omega_p = 0: amplitude and frequency of the
  planar cycle;
* ``coning``: c_1 = beta only, the CM velocity turning with it: for this motion every
  quantity is a single harmonic in the inertial frame, so the balance is exact (the
  relative equilibrium of :func:`pendctl.analysis.spatial.coning_solution`);
* ``precessing``: a+ != a-, both non-zero, Omega_p free: an elliptic swing whose plane
  turns steadily (quasi-periodic motion; the general form, of which the other two are the
  special cases, solved from a start the caller gives).

:func:`spatial_harmonic_balance` solves the planar cycle and the cone of a parameter set.

The stability of each solution comes from the variational equations about the balanced
motion, in the frame turning at Omega_p, p' = (Df(x(t)) - Omega_p K) p (K the rotation
about the vertical), integrated over one period through the same phase grid (the
classical Runge-Kutta rule on the balanced motion's Jacobians, complex-step exact): the
eigenvalues of that monodromy matrix are the balance's Floquet multipliers. Along the
planar cycle the reflection y -> -y splits them into the in-plane block
(u, w, q1, q1_dot) and the out-of-plane block (v, q2, q2_dot), one of whose multipliers
is the rotation of the plane (1): the other two give the **transverse growth** of the
planar cycle. The attractor then follows (:attr:`SpatialBalance.attractor`): the stable
one(s) of the planar cycle, the cone and the steady glide at the trim (an equilibrium,
by its eigenvalues), or, where the vertical descent is unstable and neither the cycle
nor the cone is stable, the precessing swing plane between them.

With one harmonic of the link (``link_harmonics=1``, the two circular modes alone) the
planar amplitude comes out 4-5 % low even with the CM's response resolved, and 13 % low
with one harmonic of the CM as well: the rate of the link enters the angle of attack
multiplied by R_C / V (about 4 s), so the link rate's third harmonic (10 % of its
fundamental on cdt311's cycle) moves the cubic C_N's fundamental. The default keeps the
third and fifth harmonics of each mode, where the amplitude, the period and the
multipliers have converged to a fraction of a percent; docs/spatial.md gives the
measured agreement with shooting.

Examples
--------
>>> cone = balance_motion("cdt311", "coning")
>>> round(cone.amplitude_rad, 5), round(cone.frequency_rad_s, 5), cone.stable
(0.33457, 0.49986, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..aero import unsteady_sign
from ..core.validation import require_finite, require_positive
from ..params import G_FTPS2, Parameters, parameter_set_argument
from .describing import analytic_limit_cycle
from .limit_cycle import complex_step_jacobian
from .linearization import glide_velocity
from .spatial import _still_air_canopy_force, _vehicle_terms
from .spatial_trigger import steady_descent_eigenvalues

__all__ = [
    "TILT_STATES",
    "KINDS",
    "tilt_vector_field",
    "BalancedMotion",
    "SpatialBalance",
    "balance_motion",
    "spatial_harmonic_balance",
]

#: States of :func:`tilt_vector_field`: CM velocity, tilt vector and its rate.
TILT_STATES = ("u_fps", "v_fps", "w_fps", "q1_rad", "q2_rad", "q1_dot_rad_s", "q2_dot_rad_s")
KINDS = ("planar", "coning", "precessing")
_IN_PLANE = (0, 2, 3, 5)
_OUT_OF_PLANE = (1, 4, 6)

# Taylor coefficients of S(s) = sin(sqrt s)/sqrt s and C(s) = cos(sqrt s): 13 terms are
# exact to rounding for s < 2.6 (tilts up to 1.6 rad, beyond the model's 1.2-rad domain).
_N_TERMS = 13
_S_COEFFS = tuple((-1.0) ** n / math.factorial(2 * n + 1) for n in range(_N_TERMS))
_C_COEFFS = tuple((-1.0) ** n / math.factorial(2 * n) for n in range(_N_TERMS))


def _series(coeffs, s):
    """Value and first two derivatives of sum c_n s^n (Horner; complex-step safe)."""
    value = 0.0 * s
    d1 = 0.0 * s
    d2 = 0.0 * s
    for c in reversed(coeffs):
        d2 = d2 * s + 2.0 * d1
        d1 = d1 * s + value
        value = value * s + c
    return value, d1, d2


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _tilt_kinematics(q1, q2, q1d, q2d):
    """b1, db1/dt, the columns of J = db1/dq and H = d2b1/dt2 - J q_ddot, in n."""
    s = q1 * q1 + q2 * q2
    S, S1, S2 = _series(_S_COEFFS, s)
    C, C1, C2 = _series(_C_COEFFS, s)
    qq = q1 * q1d + q2 * q2d  # (1/2) ds/dt
    vv = q1d * q1d + q2d * q2d
    b1 = (S * q1, S * q2, C)
    b1_dot = (S * q1d + 2.0 * S1 * qq * q1, S * q2d + 2.0 * S1 * qq * q2, 2.0 * C1 * qq)
    j1 = (S + 2.0 * S1 * q1 * q1, 2.0 * S1 * q1 * q2, 2.0 * C1 * q1)
    j2 = (2.0 * S1 * q2 * q1, S + 2.0 * S1 * q2 * q2, 2.0 * C1 * q2)
    radial = 4.0 * S2 * qq * qq + 2.0 * S1 * vv
    H = (
        radial * q1 + 4.0 * S1 * qq * q1d,
        radial * q2 + 4.0 * S1 * qq * q2d,
        4.0 * C2 * qq * qq + 2.0 * C1 * vv,
    )
    return b1, b1_dot, (j1, j2), H


@parameter_set_argument()
def tilt_vector_field(params: Parameters, eq11_sign: bool = False):
    """The 3-D field in still air at constant density in tilt-vector coordinates.

    Parameters
    ----------
    params : Parameters
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.

    Returns
    -------
    callable
        ``f(x)``, ``x`` of shape (7, ...) ordered as :data:`TILT_STATES` (real or complex,
        for complex-step derivatives); the same motion as
        :func:`pendctl.analysis.spatial.spatial_vector_field` in the (theta, phi) angles.

    Examples
    --------
    >>> import pendctl
    >>> p = pendctl.preset("cdt311")
    >>> x = np.array([0.0, 0.0, p.V_ss_fps, 0.0, 0.0, 0.0, 0.0])
    >>> bool(np.max(np.abs(tilt_vector_field(p)(x))) < 1e-12)
    True
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    p = params
    sign = unsteady_sign(eq11_sign)
    mass, half_nrs, rc, gravity_moment, inertia = _vehicle_terms(p)

    def f(x):
        u, v, w, q1, q2, q1d, q2d = x
        b1, b1_dot, (j1, j2), H = _tilt_kinematics(q1, q2, q1d, q2d)
        F = _still_air_canopy_force(p, sign, half_nrs, rc, (u, v, w), b1, b1_dot)
        # G - H with G = ((m_C g - W_C) n3 - F) / (m_C L), then J^T (G - H) and the
        # metric J^T J of the sphere in these coordinates.
        r = (
            -F[0] / inertia - H[0],
            -F[1] / inertia - H[1],
            (gravity_moment - F[2]) / inertia - H[2],
        )
        g1, g2 = _dot(j1, r), _dot(j2, r)
        m11, m12, m22 = _dot(j1, j1), _dot(j1, j2), _dot(j2, j2)
        det = m11 * m22 - m12 * m12
        return np.stack([
            F[0] / mass, F[1] / mass, (F[2] + p.weight_lbf) / mass, q1d, q2d,
            (m22 * g1 - m12 * g2) / det, (m11 * g2 - m12 * g1) / det,
        ])  # fmt: skip

    return f


# ------------------------------------------------------------------------- the expansion
class _Expansion:
    """Harmonics kept, the phase grid, and the balanced motion from its coefficients."""

    def __init__(self, link_harmonics, cm_harmonics, n_points):
        self.link_k = np.arange(-link_harmonics, link_harmonics + 1, 2)
        self.cm_k = np.arange(-cm_harmonics, cm_harmonics + 1, 2)
        self.w_k = np.arange(2, cm_harmonics + 2, 2)
        self.psi = 2.0 * math.pi * np.arange(n_points) / n_points
        self._waves = {}

    def waves(self, k, psi=None):
        """e^{i k psi} (rows k) on the grid (cached) or at ``psi``."""
        if psi is not None:
            return np.exp(1j * np.multiply.outer(k, psi))
        key = tuple(k.tolist())
        if key not in self._waves:
            self._waves[key] = np.exp(1j * np.multiply.outer(k, self.psi))
        return self._waves[key]

    def motion(self, co, psi=None):
        """States and their assumed rates on the grid (or at ``psi``), turning at Omega_p.

        The coefficients may carry a leading batch axis (:func:`_stack`).
        """
        w = np.asarray(co["omega"])[..., None]
        wp = np.asarray(co["precession"])[..., None]
        rate = 1j * (self.link_k * w + wp)
        E = self.waves(self.link_k, psi)
        q, q_dot, q_ddot = co["c"] @ E, (rate * co["c"]) @ E, (rate * rate * co["c"]) @ E
        Ecm = self.waves(self.cm_k, psi)
        vh, vh_dot = co["d"] @ Ecm, (1j * (self.cm_k * w + wp) * co["d"]) @ Ecm
        Ew = self.waves(self.w_k, psi)
        vz = np.asarray(co["e0"])[..., None] + 2.0 * (co["e"] @ Ew).real
        vz_dot = 2.0 * ((1j * self.w_k * w * co["e"]) @ Ew).real
        X = np.stack([vh.real, vh.imag, vz, q.real, q.imag, q_dot.real, q_dot.imag])
        return X, (vh_dot, vz_dot, q_ddot)

    def residual(self, f, co):
        """Galerkin projections of the equations of motion on each retained harmonic."""
        X, (vh_dot, vz_dot, q_ddot) = self.motion(co)
        D = f(X)
        n = self.psi.size
        r_h = (vh_dot - (D[0] + 1j * D[1])) / G_FTPS2
        r_z = (vz_dot - D[2]) / G_FTPS2
        r_q = q_ddot - (D[5] + 1j * D[6])
        parts = [r @ self.waves(-k).T / n for r, k in ((r_q, self.link_k), (r_h, self.cm_k),
                                                      (r_z, self.w_k))]  # fmt: skip
        return np.concatenate([*(x.real for x in parts), *(x.imag for x in parts),
                               np.mean(r_z, axis=-1, keepdims=True)], axis=-1)  # fmt: skip


def _stack(cos):
    """One batch of coefficients (leading axis) from a list of them."""
    return {key: np.array([co[key] for co in cos]) for key in cos[0]}


def _complex_pairs(z, n):
    return z[:n] + 1j * z[n : 2 * n], z[2 * n :]


def _unpack(kind, z, ex):
    """Coefficients of the general expansion from the unknowns of ``kind``."""
    nl, nc, nw = ex.link_k.size, ex.cm_k.size, ex.w_k.size
    co = {"c": np.zeros(nl, complex), "d": np.zeros(nc, complex), "e": np.zeros(nw, complex)}
    co["omega"] = z[0]
    if kind == "coning":
        co["precession"] = 0.0
        co["c"][ex.link_k == 1] = z[1]
        co["d"][ex.cm_k == 1] = z[2] + 1j * z[3]
        co["e0"] = z[4]
        return co
    if kind == "planar":
        co["precession"] = 0.0
        pos_l, pos_c = ex.link_k[ex.link_k > 1], ex.cm_k[ex.cm_k > 0]
        c_high, rest = _complex_pairs(z[2:], pos_l.size)
        d, rest = _complex_pairs(rest, pos_c.size)
        # A real tilt vector (the plane n1-n3): c_-k = conj(c_k), c_1 = c_-1 = A / 2.
        for k, value in ((1, z[1] / 2.0 + 0j), *zip(pos_l, c_high, strict=True)):
            co["c"][ex.link_k == k], co["c"][ex.link_k == -k] = value, np.conj(value)
        for k, value in zip(pos_c, d, strict=True):
            co["d"][ex.cm_k == k], co["d"][ex.cm_k == -k] = value, np.conj(value)
    else:
        co["precession"] = z[1]
        co["c"][ex.link_k == 1], co["c"][ex.link_k == -1] = z[2], z[3]
        others = np.abs(ex.link_k) > 1
        c_high, rest = _complex_pairs(z[4:], int(np.count_nonzero(others)))
        co["c"][others] = c_high
        co["d"], rest = _complex_pairs(rest, nc)
    co["e0"] = rest[0]
    co["e"] = rest[1 : 1 + nw] + 1j * rest[1 + nw :]
    return co


def _pack(kind, co, ex):
    """The unknowns of ``kind`` from general coefficients (the inverse of :func:`_unpack`)."""
    c = dict(zip(ex.link_k.tolist(), co["c"], strict=True))
    d = dict(zip(ex.cm_k.tolist(), co["d"], strict=True))
    e = np.concatenate([[co["e0"]], co["e"].real, co["e"].imag])
    if kind == "coning":
        return np.array([co["omega"], c[1].real, d[1].real, d[1].imag, co["e0"]])
    if kind == "planar":
        hi = np.array([c[k] for k in ex.link_k if k > 1], complex)
        dd = np.array([d[k] for k in ex.cm_k if k > 0], complex)
        return np.concatenate([[co["omega"], 2.0 * c[1].real], hi.real, hi.imag, dd.real,
                               dd.imag, e])  # fmt: skip
    hi = np.array([c[k] for k in ex.link_k if abs(k) > 1], complex)
    return np.concatenate([[co["omega"], co["precession"], c[1].real, c[-1].real], hi.real,
                           hi.imag, co["d"].real, co["d"].imag, e])  # fmt: skip


def _empty_coefficients(ex, omega, e0):
    return {
        "omega": float(omega), "precession": 0.0, "e0": float(e0),
        "c": np.zeros(ex.link_k.size, complex), "d": np.zeros(ex.cm_k.size, complex),
        "e": np.zeros(ex.w_k.size, complex),
    }  # fmt: skip


# ------------------------------------------------------------------------------ stability
def _rotation_generator():
    """K x: the rate of the state under a rotation about +n3 (pairs (u, v), (q1, q2), ...)."""
    K = np.zeros((7, 7))
    for a, b in ((0, 1), (3, 4), (5, 6)):
        K[a, b], K[b, a] = -1.0, 1.0
    return K


def _monodromy(f, ex, co, n_steps):
    """Monodromy matrix of p' = (Df(x(t)) - Omega_p K) p along the balanced motion.

    ``n_steps`` classical Runge-Kutta steps over one period 2 pi / |w|, with the Jacobians
    at the steps and half-steps (complex step on the motion sampled at psi = w t).
    """
    omega = co["omega"]
    period = 2.0 * math.pi / abs(omega)
    psi = omega * period * np.arange(2 * n_steps + 1) / (2 * n_steps)
    X, _ = ex.motion(co, psi)
    step = 1e-30
    Xc = X[:, None, :] + 1j * step * np.eye(7)[:, :, None]
    A = np.asarray(f(Xc)).imag / step  # A[i, j, n] = df_i / dx_j at psi_n
    A = np.moveaxis(A, -1, 0) - co["precession"] * _rotation_generator()
    h = period / n_steps
    Phi = np.eye(7)
    for j in range(n_steps):
        a0, am, a1 = A[2 * j], A[2 * j + 1], A[2 * j + 2]
        k1 = a0 @ Phi
        k2 = am @ (Phi + 0.5 * h * k1)
        k3 = am @ (Phi + 0.5 * h * k2)
        k4 = a1 @ (Phi + h * k3)
        Phi = Phi + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return Phi, period


def _split_trivial(multipliers, n_trivial):
    """The ``n_trivial`` multipliers closest to 1 (symmetries), and the rest."""
    order = np.argsort(np.abs(multipliers - 1.0), kind="stable")
    return multipliers[order[:n_trivial]], multipliers[order[n_trivial:]]


# ------------------------------------------------------------------------------- results
@dataclass
class BalancedMotion:
    """One harmonic-balance solution: a planar cycle, a cone or a precessing swing.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    amplitude_rad : float
        Largest tilt of the link over the motion: the planar swing's amplitude
        (max theta), the cone angle, the precessing swing's largest tilt.
    mode_amplitudes_rad : tuple of float
        (a+, a-): the fundamental circular modes of the tilt vector, counter-clockwise and
        clockwise about +n3 (planar: a+ = a- = half the fundamental; coning: (beta, 0)).
    frequency_rad_s : float
        w, the swing's frequency in the frame turning with its plane (coning: Omega,
        positive about +n3).
    precession_rate_rad_s : float
        Omega_p, the rate at which the swing plane turns (0 for the planar cycle and the
        cone).
    period_s : float
        2 pi / w.
    mean_descent_fps : float
        The CM's mean vertical velocity.
    cm_speed_fps : float
        The CM's horizontal speed in its fundamental harmonic (coning: on its circle).
    floquet_exponents : ndarray, complex
        log(mu) / T (1/s), in the order of the multipliers.
    floquet_multipliers : ndarray, complex
        The balance's multipliers (7), the trivial one(s) first (the phase; and the
        rotation about the vertical for the planar cycle and the precessing swing), then by
        decreasing modulus.
    in_plane_multiplier, transverse_multiplier : complex or None
        Planar cycle: the in-plane and the out-of-plane multiplier of largest modulus after
        the trivial ones (the phase, the rotation of the plane); None for the others.
    stable : bool
        Every non-trivial exponent with a negative real part.
    residual : float
        Max |residual| of the balance (rad/s^2, and g for the CM equations).
    coefficients : dict
        The harmonics: ``c`` (tilt vector, complex, order ``link_orders``), ``d`` (CM
        horizontal velocity u + i v, order ``cm_orders``), ``e0``, ``e`` (vertical), in
        the frame turning at Omega_p.
    """

    kind: str
    amplitude_rad: float
    mode_amplitudes_rad: tuple
    frequency_rad_s: float
    precession_rate_rad_s: float
    period_s: float
    mean_descent_fps: float
    cm_speed_fps: float
    floquet_exponents: np.ndarray
    floquet_multipliers: np.ndarray
    in_plane_multiplier: complex | None
    transverse_multiplier: complex | None
    stable: bool
    residual: float
    coefficients: dict = field(repr=False)

    def __repr__(self):
        a, b = self.mode_amplitudes_rad
        return (
            f"BalancedMotion(kind={self.kind!r}, amplitude_rad={self.amplitude_rad:.5g}, "
            f"modes=({a:.4g}, {b:.4g}), frequency_rad_s={self.frequency_rad_s:.5g}, "
            f"precession_rate_rad_s={self.precession_rate_rad_s:.3g}, stable={self.stable})"
        )

    @property
    def leading_multiplier(self) -> float:
        """Largest modulus of the non-trivial multipliers."""
        n = 2 if self.kind in ("planar", "precessing") else 1
        return float(np.max(np.abs(self.floquet_multipliers[n:])))

    def to_dict(self) -> dict:
        def cx(values):
            return [[float(v.real), float(v.imag)] for v in values]

        tm, im = self.transverse_multiplier, self.in_plane_multiplier
        return {
            "kind": self.kind,
            "amplitude_rad": self.amplitude_rad,
            "mode_amplitudes_rad": list(self.mode_amplitudes_rad),
            "frequency_rad_s": self.frequency_rad_s,
            "precession_rate_rad_s": self.precession_rate_rad_s,
            "period_s": self.period_s,
            "mean_descent_fps": self.mean_descent_fps,
            "cm_speed_fps": self.cm_speed_fps,
            "floquet_exponents": cx(self.floquet_exponents),
            "floquet_multipliers": cx(self.floquet_multipliers),
            "in_plane_multiplier": None if im is None else [float(im.real), float(im.imag)],
            "transverse_multiplier": None if tm is None else [float(tm.real), float(tm.imag)],
            "leading_multiplier": self.leading_multiplier,
            "stable": self.stable,
            "residual": self.residual,
        }


@dataclass
class SpatialBalance:
    """The harmonic-balance picture of the 3-D dumbbell: its modes and the attractor.

    Attributes
    ----------
    planar, coning : BalancedMotion or None
        The solutions found (None where the balance has none from its seed).
    descent_exponents : ndarray, complex
        Eigenvalues of the vertical steady descent (1/s), by decreasing real part.
    glide_exponents : ndarray, complex
        Eigenvalues of the steady glide at the trim alpha_o (link vertical, the CM
        drifting at V_glide sin(alpha_o); :func:`pendctl.analysis.linearization.glide_velocity`),
        the neutral one (the glide's direction) first, then by decreasing real part.
    attractor : str
        ``"coning"``, ``"planar"`` or ``"glide"`` when exactly one of them is stable,
        ``"multiple"`` when several are; with none stable, ``"steady"`` where the vertical
        descent is stable, ``"precessing"`` where both the planar cycle and the cone exist
        (the motion has nowhere to settle but between them: a precessing swing plane) and
        ``"none"`` otherwise (no bounded motion the balance knows of: the regime map's
        tumble).
    attractors : tuple of str
        The stable ones among the planar cycle, the cone and the glide.
    params_name : str
    link_harmonics, cm_harmonics : int
    """

    planar: BalancedMotion | None
    coning: BalancedMotion | None
    descent_exponents: np.ndarray
    glide_exponents: np.ndarray
    attractor: str
    attractors: tuple
    params_name: str
    link_harmonics: int
    cm_harmonics: int

    def __repr__(self):
        parts = "".join(f", {m.kind}={m!r}" for m in self.motions())
        return f"SpatialBalance({self.params_name!r}, attractor={self.attractor!r}{parts})"

    def motions(self) -> list:
        """The planar cycle and the cone, where found."""
        return [m for m in (self.planar, self.coning) if m is not None]

    def to_pandas(self):
        """One row per solution: amplitude, modes, frequency, precession, stability."""
        import pandas as pd

        rows = []
        for m in self.motions():
            tm = m.transverse_multiplier
            rows.append({
                "kind": m.kind,
                "amplitude_rad": m.amplitude_rad,
                "a_plus_rad": m.mode_amplitudes_rad[0],
                "a_minus_rad": m.mode_amplitudes_rad[1],
                "frequency_rad_s": m.frequency_rad_s,
                "precession_rate_rad_s": m.precession_rate_rad_s,
                "period_s": m.period_s,
                "mean_descent_fps": m.mean_descent_fps,
                "leading_multiplier": m.leading_multiplier,
                "transverse_multiplier": None if tm is None else abs(tm),
                "stable": m.stable,
            })  # fmt: skip
        columns = ["kind", "amplitude_rad", "a_plus_rad", "a_minus_rad", "frequency_rad_s",
                   "precession_rate_rad_s", "period_s", "mean_descent_fps",
                   "leading_multiplier", "transverse_multiplier", "stable"]  # fmt: skip
        return pd.DataFrame(rows, columns=columns).set_index("kind")

    def to_dict(self) -> dict:
        return {
            "params": self.params_name,
            "attractor": self.attractor,
            "attractors": list(self.attractors),
            "planar": None if self.planar is None else self.planar.to_dict(),
            "coning": None if self.coning is None else self.coning.to_dict(),
            "descent_exponents": [[float(v.real), float(v.imag)] for v in self.descent_exponents],
            "glide_exponents": [[float(v.real), float(v.imag)] for v in self.glide_exponents],
            "link_harmonics": self.link_harmonics,
            "cm_harmonics": self.cm_harmonics,
        }


# -------------------------------------------------------------------------------- solving
def _reexpand(co, small, big):
    """Coefficients of one expansion carried over to a larger one (new harmonics zero)."""
    out = _empty_coefficients(big, co["omega"], co["e0"])
    out["precession"] = co["precession"]
    for key, ks_small, ks_big in (("c", small.link_k, big.link_k), ("d", small.cm_k, big.cm_k),
                                  ("e", small.w_k, big.w_k)):  # fmt: skip
        for k, value in zip(ks_small, co[key], strict=True):
            out[key][ks_big == k] = value
    return out


def _solve(f, kind, co, ex, tol):
    """Least-squares harmonic balance of ``kind`` from the coefficients ``co``."""

    def residual(z):
        return ex.residual(f, _unpack(kind, z, ex))

    def jacobian(z):
        # Forward differences, all columns in one evaluation of the field.
        h = 1.5e-8 * np.maximum(1.0, np.abs(z))
        Z = z + np.diag(h)
        R = ex.residual(f, _stack([_unpack(kind, zz, ex) for zz in (z, *Z)]))
        return ((R[1:] - R[0]) / h[:, None]).T

    z0 = _pack(kind, co, ex)
    with np.errstate(all="ignore"):
        sol = least_squares(residual, z0, jac=jacobian, method="lm", xtol=tol, ftol=tol,
                            gtol=tol, x_scale="jac")  # fmt: skip
    return _unpack(kind, sol.x, ex), float(np.max(np.abs(sol.fun)))


_PRECESSING_KEYS = ("a_plus_rad", "a_minus_rad", "frequency_rad_s", "precession_rate_rad_s")


def _seed(params, kind, eq11_sign, guess):
    """Coefficients of one harmonic to start ``kind`` from (a dict of scalars, or a guess)."""
    ex = _Expansion(1, 1, 64)
    if guess is None:
        roots = analytic_limit_cycle(params, eq11_sign)
        # The rotational model's closed-form describing function, or the trim angle.
        amp, omega = roots[0] if roots else (params.alpha_o, 0.45)
        guess = {
            "planar": {"amplitude_rad": amp, "frequency_rad_s": omega},
            "coning": {"amplitude_rad": 1.1 * params.alpha_o, "frequency_rad_s": omega},
        }.get(kind)
        if guess is None:
            raise ValueError("guess: a precessing swing needs a start (a_plus_rad, ...)")
    keys = {"planar": ("amplitude_rad", "frequency_rad_s"),
            "coning": ("amplitude_rad", "frequency_rad_s")}.get(kind, _PRECESSING_KEYS)  # fmt: skip
    if not isinstance(guess, dict) or not set(keys) <= set(guess):
        raise ValueError(f"guess: expected a dict with {', '.join(keys)}, got {guess!r}")
    for key in keys:
        require_finite(f"guess[{key!r}]", guess[key])
    co = _empty_coefficients(ex, guess["frequency_rad_s"], params.V_ss_fps)
    if kind == "planar":
        co["c"][:] = guess["amplitude_rad"] / 2.0
    elif kind == "coning":
        co["c"][ex.link_k == 1] = guess["amplitude_rad"]
    else:
        co["c"][ex.link_k == 1] = guess["a_plus_rad"]
        co["c"][ex.link_k == -1] = guess["a_minus_rad"]
        co["precession"] = guess["precession_rate_rad_s"]
    return co, ex


def _stability(f, kind, ex, co, n_steps):
    """Multipliers (trivial first), exponents, the transverse multiplier and stability."""
    M, period = _monodromy(f, ex, co, n_steps)
    if kind == "planar":
        blocks = [(_IN_PLANE, 1), (_OUT_OF_PLANE, 1)]
    else:
        blocks = [(range(7), 2 if kind == "precessing" else 1)]
    trivial, rest = [], []
    for idx, n_trivial in blocks:
        mu = np.linalg.eigvals(M[np.ix_(list(idx), list(idx))]).astype(complex)
        t, r = _split_trivial(mu, n_trivial)
        trivial.append(t)
        rest.append(r)
    in_plane = transverse = None
    if kind == "planar":
        in_plane, transverse = (complex(r[np.argmax(np.abs(r))]) for r in rest)
    rest = np.concatenate(rest)
    mus = np.concatenate([*trivial, rest[np.argsort(-np.abs(rest), kind="stable")]])
    with np.errstate(divide="ignore"):
        exps = np.log(mus) / period
    return exps, mus, (in_plane, transverse), bool(np.all(np.abs(rest) < 1.0))


@parameter_set_argument()
def balance_motion(
    params: Parameters,
    kind: str,
    guess: dict | None = None,
    eq11_sign: bool = False,
    link_harmonics: int = 5,
    cm_harmonics: int = 7,
    n_steps: int = 128,
    n_points: int = 128,
    tol: float = 1e-10,
) -> BalancedMotion | None:
    """One harmonic-balance solution of the 3-D dumbbell in still air, and its stability.

    Parameters
    ----------
    params : Parameters
    kind : {"planar", "coning", "precessing"}
    guess : dict, optional
        Start: ``amplitude_rad`` and ``frequency_rad_s`` (planar, coning); ``a_plus_rad``,
        ``a_minus_rad``, ``frequency_rad_s`` and ``precession_rate_rad_s`` (precessing,
        required). Default: the rotational model's closed-form describing-function cycle
        (:func:`pendctl.analysis.describing.analytic_limit_cycle`) for the amplitude and
        frequency of the planar cycle, 1.1 alpha_o and that frequency for the cone.
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.
    link_harmonics : int
        Highest (odd) harmonic of the tilt vector: 1 keeps the two circular modes alone,
        5 (default) their third and fifth harmonics too.
    cm_harmonics : int
        Highest odd harmonic of the CM's horizontal velocity (the vertical one takes the
        even harmonics up to ``cm_harmonics + 1``).
    n_steps : int
        Runge-Kutta steps of the variational equations over one period (the multipliers).
    n_points : int
        Phases of the averaging rule (uniform; at least 4 ``cm_harmonics`` + 8, so that no
        retained harmonic aliases).
    tol : float
        Tolerance of the least-squares balance.

    Returns
    -------
    BalancedMotion or None
        None when the balance does not converge to a solution of that kind (residual
        above 1e-8, a vanishing amplitude, or a precessing swing that collapses onto the
        planar cycle or the cone).

    Examples
    --------
    >>> planar = balance_motion("cdt311", "planar")
    >>> round(planar.amplitude_rad, 3), round(planar.period_s, 2), planar.stable
    (0.454, 13.84, False)
    """
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a Parameters object, got {type(params).__name__}")
    if kind not in KINDS:
        raise ValueError(f"kind: must be one of {KINDS}, got {kind!r}")
    for name, value in (("link_harmonics", link_harmonics), ("cm_harmonics", cm_harmonics)):
        if not (isinstance(value, int) and value >= 1 and value % 2 == 1):
            raise ValueError(f"{name}: expected an odd integer >= 1, got {value!r}")
    if not (isinstance(n_points, int) and n_points >= 4 * cm_harmonics + 8):
        raise ValueError(f"n_points: expected an integer >= 4 cm_harmonics + 8, got {n_points!r}")
    if not (isinstance(n_steps, int) and n_steps >= 8):
        raise ValueError(f"n_steps: expected an integer >= 8, got {n_steps!r}")
    tol = require_positive("tol", tol)
    f = tilt_vector_field(params, eq11_sign)
    co, small = _seed(params, kind, eq11_sign, guess)
    # One harmonic first (cheap and robust), then the full expansion from it.
    co, residual = _solve(f, kind, co, small, tol)
    if not residual < 1e-6:  # no motion of this kind near the start
        return None
    ex = _Expansion(int(link_harmonics), int(cm_harmonics), int(n_points))
    co, residual = _solve(f, kind, _reexpand(co, small, ex), ex, tol)
    return _motion(f, kind, co, ex, residual, n_steps)


def _motion(f, kind, co, ex, residual, n_steps):
    """The :class:`BalancedMotion` of converged coefficients, or None."""
    omega, precession = float(co["omega"]), float(co["precession"])
    a_plus = float(abs(co["c"][ex.link_k == 1][0]))
    a_minus = float(abs(co["c"][ex.link_k == -1][0]))
    if kind == "coning" and omega < 0.0:  # turning clockwise about +n3: the a- mode
        a_plus, a_minus = 0.0, a_plus
    fine = np.linspace(0.0, 2.0 * math.pi, 4097)[:-1]
    q = co["c"] @ np.exp(1j * np.multiply.outer(ex.link_k, fine))
    vh = co["d"] @ np.exp(1j * np.multiply.outer(ex.cm_k, fine))
    amplitude = float(np.max(np.abs(q)))
    degenerate = kind == "precessing" and min(a_plus, a_minus) < 1e-3 * max(a_plus, a_minus)
    planar_like = kind == "precessing" and abs(a_plus - a_minus) < 1e-4 * (a_plus + a_minus)
    if not (residual < 1e-8 and amplitude > 1e-4 and omega != 0.0) or degenerate or planar_like:
        return None
    exps, mus, transverse, stable = _stability(f, kind, ex, co, n_steps)
    return BalancedMotion(
        kind=kind,
        amplitude_rad=amplitude,
        mode_amplitudes_rad=(a_plus, a_minus),
        frequency_rad_s=omega if kind == "coning" else abs(omega),
        precession_rate_rad_s=precession,
        period_s=2.0 * math.pi / abs(omega),
        mean_descent_fps=float(co["e0"]),
        cm_speed_fps=float(np.max(np.abs(vh))),
        floquet_exponents=exps,
        floquet_multipliers=mus,
        in_plane_multiplier=transverse[0],
        transverse_multiplier=transverse[1],
        stable=stable,
        residual=residual,
        coefficients={
            "link_orders": ex.link_k.copy(),
            "cm_orders": ex.cm_k.copy(),
            "vertical_orders": ex.w_k.copy(),
            **co,
        },  # fmt: skip
    )


def _glide_exponents(f, params):
    """Eigenvalues of the glide at the trim, the neutral one (its direction) first."""
    u, w = glide_velocity(params)
    lam = np.linalg.eigvals(complex_step_jacobian(f, np.array([u, 0.0, w, 0.0, 0.0, 0.0, 0.0])))
    first = int(np.argmin(np.abs(lam)))
    rest = np.delete(lam, first)
    return np.concatenate([[lam[first]], rest[np.argsort(-rest.real, kind="stable")]])


def _attractor(motions, descent_exponents, glide_exponents):
    stable = tuple(m.kind for m in motions if m is not None and m.stable)
    if np.all(glide_exponents[1:].real < 0.0):
        stable = (*stable, "glide")
    if len(stable) == 1:
        return stable[0], stable
    if stable:
        return "multiple", stable
    if descent_exponents[0].real < 0.0:
        return "steady", stable
    kinds = {m.kind for m in motions if m is not None}
    return ("precessing" if {"planar", "coning"} <= kinds else "none"), stable


@parameter_set_argument()
def spatial_harmonic_balance(
    params: Parameters,
    eq11_sign: bool = False,
    link_harmonics: int = 5,
    cm_harmonics: int = 7,
    n_steps: int = 128,
    n_points: int = 128,
) -> SpatialBalance:
    """The planar cycle, the cone and their stability by harmonic balance; the attractor.

    Parameters
    ----------
    params : Parameters
        Parameter set (cubic aerodynamics, still air, constant density).
    eq11_sign : bool
        The printed Eq. 11 sign of the unsteady term.
    link_harmonics, cm_harmonics, n_points, n_steps
        As :func:`balance_motion`.

    Returns
    -------
    SpatialBalance

    Examples
    --------
    >>> hb = spatial_harmonic_balance("cdt311")
    >>> hb.planar.stable, round(abs(hb.planar.transverse_multiplier), 1), hb.coning.stable
    (False, 6.9, True)
    """
    options = dict(eq11_sign=eq11_sign, link_harmonics=link_harmonics,
                   cm_harmonics=cm_harmonics, n_steps=n_steps,
                   n_points=n_points)  # fmt: skip
    planar = balance_motion(params, "planar", **options)
    coning = balance_motion(params, "coning", **options)
    descent = steady_descent_eigenvalues(params, eq11_sign)
    glide = _glide_exponents(tilt_vector_field(params, eq11_sign), params)
    attractor, stable = _attractor((planar, coning), descent, glide)
    return SpatialBalance(
        planar=planar,
        coning=coning,
        descent_exponents=descent,
        glide_exponents=glide,
        attractor=attractor,
        attractors=stable,
        params_name=params.name,
        link_harmonics=int(link_harmonics),
        cm_harmonics=int(cm_harmonics),
    )
