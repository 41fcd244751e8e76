"""Harmonic balance of a loop with one nonlinear element (paper Sec. IV.B, Eqs. 8-10).

The loop of Fig. 13: a linear part G(s) with the nonlinear element n in its negative
feedback path, x = G(s) (-q), q = n(x, x_dot). A limit cycle x = A sin(omega t) (Eq. 8)
solves the harmonic-balance equation 1 + G(j omega) N(A, omega) = 0 (Eq. 9). When the
element depends on x_dot, N depends on omega and only the intersection of G(j omega) with
-1/N(A, omega) *at the same omega* is a prediction (Eq. 10).

This module holds the loop residual 1 + G N, the root search over an (A, omega) box,
Loeb's stability determinant and the graded solution, :class:`LimitCyclePrediction`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .fourier import describing_function, fourier_coefficients

__all__ = ["loeb_determinant", "LimitCyclePrediction"]

# Orders of the neglected harmonics graded at each solution.
_HARMONIC_ORDERS = (2, 3, 4, 5)


def _frequency_response(H, omega):
    omega = np.asarray(omega, dtype=float)
    values = H(1j * omega.ravel()) if omega.ndim else H(1j * omega[None])
    return np.asarray(values, dtype=complex).reshape(omega.shape)


def _check_siso(H):
    if getattr(H, "ninputs", 1) != 1 or getattr(H, "noutputs", 1) != 1:
        raise ValueError("H: the linear part must be SISO")


def _loop_residual(H, element, num_points, settle):
    """1 + G(j w) N(A, w) at broadcast arrays (A, w); non-finite values become NaN."""

    def residual(A, w):
        A, w = np.broadcast_arrays(np.asarray(A, dtype=float), np.asarray(w, dtype=float))
        r = np.full(A.shape, np.nan, dtype=complex)
        ok = np.isfinite(A) & np.isfinite(w) & (A > 0) & (w > 0)
        if np.any(ok):
            with np.errstate(all="ignore"):
                N = describing_function(element, A[ok], w[ok], num_points=num_points, **settle)
                r[ok] = 1.0 + _frequency_response(H, w[ok]) * N
        return np.where(np.isfinite(r), r, np.nan)

    return residual


def loeb_determinant(residual, A, omega, rel_step=1e-4):
    """Loeb's limit-cycle stability determinant dU/dA dV/dw - dU/dw dV/dA.

    ``residual(A, omega)`` is U + jV = 1 + G(j omega) N(A, omega) (any nonzero analytic
    multiple, such as 1/G + N, has the same sign at a root). Perturb the cycle to
    s = sigma + j omega: dsigma/dA = -(U_A V_w - U_w V_A)/|dH/ds|^2 by the Cauchy-Riemann
    relations, so the cycle is stable (an amplitude excess decays) iff the determinant is
    positive. Central differences with relative steps ``rel_step``.

    Returns
    -------
    float
        The determinant in units of residual^2 / (amplitude rad/s).
    """
    hA, hw = rel_step * A, rel_step * omega
    pts_A = np.array([A + hA, A - hA, A, A])
    pts_w = np.array([omega, omega, omega + hw, omega - hw])
    r = residual(pts_A, pts_w)
    dA = (r[0] - r[1]) / (2.0 * hA)
    dw = (r[2] - r[3]) / (2.0 * hw)
    return float(dA.real * dw.imag - dw.real * dA.imag)


@dataclass(frozen=True)
class LimitCyclePrediction:
    """One matched-frequency solution of 1 + G(j omega) N(A, omega) = 0.

    Attributes
    ----------
    amplitude_rad, omega_rad_s, period_s : float
        A, omega and 2 pi / omega of the predicted cycle x = A sin(omega t).
    stable : bool
        Loeb's criterion (:func:`loeb_determinant` > 0).
    loeb_determinant : float
        The determinant itself.
    residual : float
        |1 + G N| at the solution.
    N : complex
        Describing function at the solution; G(j omega) = -1/N there.
    harmonic_orders : tuple of int
        Orders k of the neglected harmonics (2, 3, 4, 5).
    harmonic_ratio : ndarray
        |q_k| / |q_1| of the element output at the solution.
    filter_attenuation : ndarray
        |G(j k omega)| / |G(j omega)|: how much more the linear part attenuates harmonic k.
    """

    amplitude_rad: float
    omega_rad_s: float
    period_s: float
    stable: bool
    loeb_determinant: float
    residual: float
    N: complex
    harmonic_orders: tuple = _HARMONIC_ORDERS
    harmonic_ratio: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    filter_attenuation: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))

    @property
    def output_harmonic_ratio(self) -> np.ndarray:
        """Estimated |x_k| / |x_1| in the loop: harmonic_ratio * filter_attenuation."""
        return self.harmonic_ratio * self.filter_attenuation

    def to_dict(self) -> dict:
        return {
            "amplitude_rad": self.amplitude_rad,
            "omega_rad_s": self.omega_rad_s,
            "period_s": self.period_s,
            "stable": self.stable,
            "loeb_determinant": self.loeb_determinant,
            "residual": self.residual,
            "harmonics": {
                str(k): {"q_ratio": float(h), "filter_attenuation": float(f)}
                for k, h, f in zip(
                    self.harmonic_orders, self.harmonic_ratio, self.filter_attenuation, strict=True
                )
            },
        }

    def __repr__(self) -> str:
        tag = "stable" if self.stable else "unstable"
        return (
            f"LimitCyclePrediction(A={self.amplitude_rad:.6g} rad, omega={self.omega_rad_s:.6g}"
            f" rad/s, T={self.period_s:.6g} s, {tag}, |q3/q1|={self.harmonic_ratio[1]:.3g},"
            f" |G3/G1|={self.filter_attenuation[1]:.3g})"
        )


def _prediction(H, residual, harmonics, A, w, rel_step=1e-4) -> LimitCyclePrediction:
    det = loeb_determinant(residual, A, w, rel_step)
    r = residual(np.array([A]), np.array([w]))[0]
    N = (-1.0 / _frequency_response(H, np.array([w]))[0]) * (1.0 - r)  # N from 1 + G N = r
    coef = harmonics(A, w)
    G = _frequency_response(H, np.array(_HARMONIC_ORDERS, dtype=float) * w)
    G1 = abs(_frequency_response(H, np.array([w]))[0])
    with np.errstate(all="ignore"):
        return LimitCyclePrediction(
            amplitude_rad=float(A),
            omega_rad_s=float(w),
            period_s=2.0 * math.pi / w,
            stable=bool(det > 0.0),
            loeb_determinant=det,
            residual=float(abs(r)),
            N=complex(N),
            harmonic_ratio=np.abs(coef[1:]) / abs(coef[0]),
            filter_attenuation=np.abs(G) / G1,
        )


def _grade(H, element, points, num_points, settle, loeb_step=1e-4):
    """LimitCyclePrediction (Loeb, harmonics) at each (A, omega) of ``points``."""
    residual = _loop_residual(H, element, num_points, settle)
    orders = (1,) + _HARMONIC_ORDERS
    m = num_points or element.num_points
    m = None if m is None else max(m, 4 * max(orders) + 1)  # None: adaptive quadrature
    numeric = {key: value for key, value in settle.items() if key != "try_method"}

    def harmonics(a, w):
        return fourier_coefficients(element, a, w, orders, num_points=m, **numeric)

    return [_prediction(H, residual, harmonics, a, w, loeb_step) for a, w in points]


def _seeds(residual, lo, hi, seed_grid):
    """Log-spaced seed grid over the box and its local minima of |residual|, best first.

    Returns the cell centres (log A, log omega) of the grid and the (i, j) indices of the
    minima; cell centres, so no seed sits on the box edge.
    """
    nA, nw = seed_grid
    uA = lo[0] + (hi[0] - lo[0]) * (np.arange(nA) + 0.5) / nA
    uw = lo[1] + (hi[1] - lo[1]) * (np.arange(nw) + 0.5) / nw
    mag = np.abs(residual(np.exp(uA)[:, None], np.exp(uw)[None, :]))
    mag = np.where(np.isfinite(mag), mag, np.inf)
    padded = np.pad(mag, 1, constant_values=np.inf)
    neighbours = np.stack(
        [
            padded[1 + di : 1 + di + nA, 1 + dj : 1 + dj + nw]
            for di in (-1, 0, 1)
            for dj in (-1, 0, 1)
        ]
    )
    is_min = np.isfinite(mag) & (mag <= neighbours.min(axis=0))
    order = np.argsort(mag[is_min])
    return uA, uw, np.argwhere(is_min)[order]


def _log_space_equations(residual, lo, hi):
    """Re and Im of the residual in z = (log A, log omega), with their Jacobian."""
    # Iterates wandering far outside the box (a factor e^4) get a large residual, not an
    # overflow, so the solver backs off or fails there.
    far_lo, far_hi = lo - 4.0, hi + 4.0

    def wandered(z):
        return not (np.all(np.isfinite(z)) and np.all(far_lo <= z) and np.all(z <= far_hi))

    def equations(z):
        if wandered(z):
            return np.array([1e6, 1e6])
        r = residual(np.exp(z[:1]), np.exp(z[1:]))[0]
        return np.array([r.real, r.imag]) if np.isfinite(r) else np.array([1e6, 1e6])

    def jacobian(z, h=1e-6):
        if wandered(z):
            return np.eye(2)
        # central differences in log space, the four stencil points in one vectorised call
        zA = z[0] + np.array([h, -h, 0.0, 0.0])
        zw = z[1] + np.array([0.0, 0.0, h, -h])
        r = residual(np.exp(zA), np.exp(zw))
        if not np.all(np.isfinite(r)):
            return np.eye(2)
        dA, dw = (r[0] - r[1]) / (2 * h), (r[2] - r[3]) / (2 * h)
        return np.array([[dA.real, dw.real], [dA.imag, dw.imag]])

    return equations, jacobian


def _find_roots(residual, A_range, omega_range, seed_grid, residual_tol, dedup_rtol):
    """All roots of residual(A, w) = 0 in the box, from seeds at local minima of |residual|."""
    from scipy.optimize import root

    lo = np.log([A_range[0], omega_range[0]])
    hi = np.log([A_range[1], omega_range[1]])
    uA, uw, seeds = _seeds(residual, lo, hi, seed_grid)
    equations, jacobian = _log_space_equations(residual, lo, hi)

    found: list[tuple[float, float]] = []
    for i, j in seeds:
        sol = root(equations, [uA[i], uw[j]], jac=jacobian, method="hybr", options={"xtol": 1e-14})
        if not np.all(np.isfinite(sol.x)):
            continue
        A, w = np.exp(sol.x)
        r = residual(np.array([A]), np.array([w]))[0]
        if not (np.isfinite(r) and abs(r) <= residual_tol):
            continue
        slack = 1e-9
        if not (
            A_range[0] * (1 - slack) <= A <= A_range[1] * (1 + slack)
            and omega_range[0] * (1 - slack) <= w <= omega_range[1] * (1 + slack)
        ):
            continue
        if any(abs(A - a) <= dedup_rtol * a and abs(w - v) <= dedup_rtol * v for a, v in found):
            continue
        found.append((float(A), float(w)))
    return sorted(found)


def _check_range(name, rng):
    try:
        lo, hi = (float(v) for v in rng)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a (low, high) pair") from None
    if not (0.0 < lo < hi < math.inf):
        raise ValueError(f"{name}: need 0 < low < high, got ({lo:g}, {hi:g})")
    return lo, hi
