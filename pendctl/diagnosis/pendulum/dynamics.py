"""Pendulum dynamics: the free run of the baseline with the candidate terms, the loss per
cycle from rest and the rigid-pendulum period law (integration rule in the notes of
:mod:`pendctl.diagnosis.pendulum.family`)."""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ellipk

from ...model import pendulum as PK

__all__ = ["simulate_pendulum", "loss_per_cycle_from_rest", "period_law"]


def _steps_per_sample(dt_s, omega0, eps, amplitude_max):
    """Integration steps per sample interval (module notes); ``eps`` None: no friction."""
    h_max = 0.08 / omega0
    if eps is not None and amplitude_max > 0:
        h_max = min(h_max, 3.0 * eps / (omega0**2 * amplitude_max))
    return max(1, int(math.ceil(dt_s / h_max - 1e-9)))


def _param_row(omega0, c=0.0, mu=0.0, q=0.0, k3=0.0, eps=1.0):
    row = np.zeros(PK.N_Q)
    row[PK.Q_OMEGA0] = omega0
    row[PK.Q_C] = c
    row[PK.Q_MU] = mu
    row[PK.Q_Q] = q
    row[PK.Q_K3] = k3
    row[PK.Q_EPS] = eps
    return row


def simulate_pendulum(
    time_s,
    theta0_rad: float,
    theta_dot0_rad_s: float,
    omega0_rad_s: float,
    c_per_s: float = 0.0,
    *,
    mu_rad_s2: float = 0.0,
    q_per_rad: float = 0.0,
    k3_per_rad2_s2: float = 0.0,
    coulomb_eps_rad_s: float | None = None,
    steps_per_sample: int | None = None,
):
    """Free run of the pendulum with the baseline and candidate terms (module notes).

    Parameters
    ----------
    time_s : array_like
        Uniform output grid; the initial state holds at ``time_s[0]``.
    theta0_rad, theta_dot0_rad_s : float
        Initial state.
    omega0_rad_s, c_per_s, mu_rad_s2, q_per_rad, k3_per_rad2_s2 : float
        Small-swing frequency, viscous, Coulomb, quadratic and cubic coefficients.
    coulomb_eps_rad_s : float, optional
        Smoothing rate of the Coulomb term (default 5 % of ``omega0 |theta0|``, at least
        1e-3 rad/s).
    steps_per_sample : int, optional
        Integration steps per sample interval (default by the module-notes rule).

    Returns
    -------
    theta_rad, theta_dot_rad_s : ndarray

    Examples
    --------
    Small undamped swing: theta = 0.01 cos(omega0 t) to within the sin nonlinearity.

    >>> import numpy as np
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> theta, _ = simulate_pendulum(t, 0.01, 0.0, 8.0)
    >>> bool(np.max(np.abs(theta - 0.01 * np.cos(8.0 * t))) < 1e-5)
    True
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("time_s: expected at least 2 samples")
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ValueError("time_s: expected a uniform grid")
    if not omega0_rad_s > 0:
        raise ValueError(f"omega0_rad_s: must be > 0, got {omega0_rad_s}")
    amp = max(abs(theta0_rad), abs(theta_dot0_rad_s) / omega0_rad_s, 1e-6)
    eps = coulomb_eps_rad_s or max(0.05 * omega0_rad_s * amp, 1e-3)
    n_sub = steps_per_sample or _steps_per_sample(dt, omega0_rad_s, eps if mu_rad_s2 else None, amp)
    row = _param_row(omega0_rad_s, c_per_s, mu_rad_s2, q_per_rad, k3_per_rad2_s2, eps)
    Y = PK.simulate_batch(
        np.array([[theta0_rad, theta_dot0_rad_s]]), row[None, :], dt / n_sub, n_sub, t.size, 0
    )
    return Y[0, :, 0].copy(), Y[0, :, 1].copy()


def loss_per_cycle_from_rest(amplitude_rad, parameters: dict, *, coulomb_eps_rad_s=None):
    """Amplitude lost over one full cycle started from rest, and that cycle's period.

    The model of ``parameters`` (keys ``omega0_rad_s``, ``c_per_s`` and optionally
    ``mu_rad_s2``, ``q_per_rad``, ``k3_per_rad2_s2``) is released from rest at each
    amplitude and simulated until it next comes to rest on the same side.

    Returns
    -------
    loss_rad, log_decrement, period_s : ndarray
        ``A - A_next``, ``ln(A / A_next)`` and the time to ``A_next``.

    Examples
    --------
    Small viscous swing: the loss is ``(1 - exp(-c T / 2)) A``.

    >>> import numpy as np
    >>> loss, logdec, period = loss_per_cycle_from_rest(
    ...     [0.01], {"omega0_rad_s": 8.0, "c_per_s": 0.1})
    >>> T = 2 * np.pi / np.sqrt(64.0 - 0.0025)
    >>> bool(abs(logdec[0] - 0.05 * T) < 1e-5), bool(abs(period[0] - T) < 1e-5)
    (True, True)
    """
    A = np.atleast_1d(np.asarray(amplitude_rad, dtype=float))
    w0 = float(parameters["omega0_rad_s"])
    k3 = float(parameters.get("k3_per_rad2_s2", 0.0))
    n_per = 2000
    # Long enough for the slowest of the amplitudes (period of the rigid pendulum, plus
    # a margin for the cubic term and damping).
    T_max = float(np.max(4.0 * ellipk(np.sin(np.minimum(A, 3.0) / 2.0) ** 2))) / w0
    T_max *= 1.3 * (1.0 + max(0.0, -k3) / w0**2)
    dt_f = 2.0 * math.pi / w0 / n_per
    n_out = int(math.ceil(T_max / dt_f)) + 3
    eps = (
        np.full(A.size, coulomb_eps_rad_s) if coulomb_eps_rad_s else np.maximum(0.01 * w0 * A, 1e-6)
    )
    Q = np.array(
        [
            _param_row(
                w0, parameters.get("c_per_s", 0.0), parameters.get("mu_rad_s2", 0.0),
                parameters.get("q_per_rad", 0.0), k3, e,
            )
            for e in eps
        ]
    )  # fmt: skip
    n_sub = max(1, int(math.ceil(dt_f / np.min(eps / (w0**2 * A)) / 2.0)))
    n_sub = min(n_sub, 20)
    S0 = np.column_stack([A, np.zeros_like(A)])
    Y = PK.simulate_batch(S0, Q, dt_f / n_sub, n_sub, n_out, 0)
    loss = np.full(A.size, np.nan)
    period = np.full(A.size, np.nan)
    for b in range(A.size):
        th, w = Y[b, :, 0], Y[b, :, 1]
        # First rest on the far side (w - -> +), then back on the start side (w + -> -).
        up = np.flatnonzero((w[1:-1] < 0) & (w[2:] >= 0)) + 1
        if up.size == 0:
            continue
        down = np.flatnonzero((w[up[0] : -1] > 0) & (w[up[0] + 1 :] <= 0)) + up[0]
        if down.size == 0:
            continue
        i = int(down[0])
        i = min(max(i, 2), th.size - 3)
        u = np.arange(-2, 3) * dt_f
        c2, c1, c0 = np.polyfit(u, th[i - 2 : i + 3], 2)
        u0 = -c1 / (2.0 * c2)
        loss[b] = A[b] - (c0 - c1 * c1 / (4.0 * c2))
        period[b] = i * dt_f + u0
    with np.errstate(invalid="ignore", divide="ignore"):
        logdec = np.log(A / (A - loss))
    return loss, logdec, period


def period_law(amplitude_rad, period_s):
    """Least-squares omega0 of the rigid-pendulum law T(A) = 4 K(sin^2(A/2)) / omega0.

    Returns
    -------
    omega0_rad_s, rms_residual_s : float

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.special import ellipk
    >>> A = np.array([0.3, 0.8, 1.5])
    >>> w0, rms = period_law(A, 4 * ellipk(np.sin(A / 2) ** 2) / 8.0)
    >>> round(w0, 9), rms < 1e-12
    (8.0, True)
    """
    A = np.asarray(amplitude_rad, dtype=float)
    T = np.asarray(period_s, dtype=float)
    ok = np.isfinite(A) & np.isfinite(T)
    if not np.any(ok):
        return math.nan, math.nan
    k = 4.0 * ellipk(np.sin(A[ok] / 2.0) ** 2)
    inv_w0 = float(np.sum(k * T[ok]) / np.sum(k * k))
    rms = float(np.sqrt(np.mean((T[ok] - k * inv_w0) ** 2)))
    return 1.0 / inv_w0, rms


def _hermite_delay(traj, delays, dt, margin, n):
    """theta(t_k - tau) by cubic Hermite interpolation of the simulated (theta, rate)."""
    k = np.arange(n)
    out = np.empty((traj.shape[0], n))
    for b in range(traj.shape[0]):
        s = k + margin - delays[b] / dt
        j = np.clip(np.floor(s).astype(int), 0, traj.shape[1] - 2)
        u = s - j
        th0, th1 = traj[b, j, 0], traj[b, j + 1, 0]
        w0, w1 = traj[b, j, 1] * dt, traj[b, j + 1, 1] * dt
        u2, u3 = u * u, u * u * u
        out[b] = (
            (2 * u3 - 3 * u2 + 1) * th0
            + (u3 - 2 * u2 + u) * w0
            + (-2 * u3 + 3 * u2) * th1
            + (u3 - u2) * w1
        )
    return out
