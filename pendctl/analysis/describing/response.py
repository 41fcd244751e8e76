"""The describing-function analysis of a loop, python-control's ``*_response`` pattern.

:func:`describing_function_response` searches an (A, omega) box for the harmonic-balance
solutions of :mod:`.harmonic_balance`, grades them and returns a
:class:`DescribingFunctionResponse`, which iterates as python-control's
(``A0, w0 = response[0]``) and draws the Nyquist picture of Fig. 14 with ``.plot()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...core.plotting import control_plot, panel_axes
from .elements import as_element
from .fourier import describing_function
from .harmonic_balance import (
    LimitCyclePrediction,
    _check_range,
    _check_siso,
    _find_roots,
    _frequency_response,
    _grade,
    _loop_residual,
)

__all__ = ["DescribingFunctionResponse", "describing_function_response"]


@dataclass(eq=False)
class DescribingFunctionResponse:
    """Result of a describing-function analysis (python-control's ``*_response`` pattern).

    Iterating gives the intersections as ``(amplitude, omega)`` pairs, as in
    :class:`control.DescribingFunctionResponse`: ``A0, w0 = response[0]``.

    Attributes
    ----------
    G : control.LTI
        The linear part.
    element : NonlinearElement or DynamicElement
        The nonlinear element.
    A : ndarray
        Amplitudes of the plotted -1/N loci.
    omega : ndarray
        Frequencies (rad/s) of the G(j omega) curve and of the loci.
    N : ndarray of complex, shape (len(A), len(omega))
        Describing function on that grid.
    G_vals : ndarray of complex
        G(j omega).
    solutions : list of LimitCyclePrediction
        Matched-frequency roots of 1 + G N = 0 in the search box, by increasing amplitude.
    A_range, omega_range : tuple of float
        The search box.
    analytic : list of LimitCyclePrediction
        Closed-form predictions, if a closed form exists (the cubic-truncated parachute).
    amplitude_rad, omega_rad_s, period_s, stable : float, float, float, bool
        The primary solution: the smallest-amplitude stable one, else the smallest; NaN and
        None if there is no solution.
    """

    G: Any
    element: Any
    A: np.ndarray
    omega: np.ndarray
    N: np.ndarray
    G_vals: np.ndarray
    solutions: list
    A_range: tuple
    omega_range: tuple
    analytic: list = field(default_factory=list)

    @property
    def intersections(self) -> list:
        return [(s.amplitude_rad, s.omega_rad_s) for s in self.solutions]

    @property
    def positions(self) -> list:
        """G(j omega0) at each intersection."""
        return [complex(_frequency_response(self.G, s.omega_rad_s)) for s in self.solutions]

    @property
    def primary(self) -> LimitCyclePrediction | None:
        stable = [s for s in self.solutions if s.stable]
        return (stable or self.solutions or [None])[0]

    @property
    def amplitude_rad(self) -> float:
        return self.primary.amplitude_rad if self.primary else math.nan

    @property
    def omega_rad_s(self) -> float:
        return self.primary.omega_rad_s if self.primary else math.nan

    @property
    def period_s(self) -> float:
        return self.primary.period_s if self.primary else math.nan

    @property
    def stable(self) -> bool | None:
        return self.primary.stable if self.primary else None

    @property
    def minus_inverse_N(self) -> np.ndarray:
        with np.errstate(all="ignore"):
            return -1.0 / self.N

    def __iter__(self):
        return iter(self.intersections)

    def __getitem__(self, index):
        return self.intersections[index]

    def __len__(self):
        return len(self.solutions)

    def to_dict(self) -> dict:
        """The ``describing_function`` block of the ``pendctl analyze`` JSON (docs/cli.md)."""
        out = {
            "amplitude_rad": self.amplitude_rad,
            "omega_rad_s": self.omega_rad_s,
            "period_s": self.period_s,
            "stable": self.stable,
            "solutions": [s.to_dict() for s in self.solutions],
        }
        if self.analytic:
            a = self.analytic[0]
            out["analytic"] = {
                "amplitude_rad": a.amplitude_rad,
                "omega_rad_s": a.omega_rad_s,
                "period_s": a.period_s,
                "stable": a.stable,
            }
        return out

    def __repr__(self) -> str:
        (a0, a1), (w0, w1) = self.A_range, self.omega_range
        head = f"DescribingFunctionResponse({len(self.solutions)} solution(s)"
        head += f" in A [{a0:.4g}, {a1:.4g}], omega [{w0:.4g}, {w1:.4g}] rad/s"
        body = "".join(f"\n  {s!r}" for s in self.solutions)
        if self.analytic:
            body += "".join(f"\n  analytic: {s!r}" for s in self.analytic)
        return head + body + ")"

    def to_pandas(self):
        """The harmonic-balance solutions, one row each, by increasing amplitude."""
        import pandas as pd

        columns = (
            "amplitude_rad",
            "omega_rad_s",
            "period_s",
            "stable",
            "loeb_determinant",
            "residual",
        )
        return pd.DataFrame(
            [{k: getattr(s, k) for k in columns} for s in self.solutions], columns=list(columns)
        )

    def plot(self, ax=None, fixed_omega=None, n_frequency_marks=6, title=None):
        """Nyquist picture of Fig. 14: G(j omega) and the -1/N(A, omega) loci.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (a new figure if None).
        fixed_omega : array_like, optional
            Frequencies of the fixed-omega loci -1/N(A, omega_i) over A (default: five
            frequencies around the solution). Each is drawn with a marker at G(j omega_i) in
            the same colour: the matched-frequency intersection is where a fixed-omega locus
            passes through its own G point.
        n_frequency_marks : int
            Labelled frequency marks along G(j omega).
        title : str, optional

        Returns
        -------
        control.ControlPlot
        """
        (ax,) = panel_axes(ax, figsize=(7.5, 6.5)).flat
        _draw_linear_part(ax, self.G_vals, self.omega, n_frequency_marks)
        _draw_fixed_amplitude_loci(ax, self.A, self.minus_inverse_N)
        if fixed_omega is None:
            centre = self.omega_rad_s if self.solutions else float(np.median(self.omega))
            fixed_omega = centre * np.array([0.8, 0.9, 1.0, 1.1, 1.25])
        _draw_fixed_frequency_loci(ax, self.G, self.element, self.A, fixed_omega)
        _, points = _draw_solutions(ax, self.G, self.solutions)
        _frame(ax, [self.G_vals] + points, title or f"Describing function: {self.element.name}")
        return control_plot(ax, ax.legend(fontsize=7, loc="best"))


def _draw_linear_part(ax, G, omega, n_frequency_marks):
    """G(j omega) with labelled frequency marks equally spaced in arc length."""
    lines = ax.plot(G.real, G.imag, "k-", lw=2.2, label="G(jω)")
    # frequency marks equally spaced in arc length, where the eye reads them
    finite = np.isfinite(G)
    arc = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(np.where(finite, G, 0.0))))])
    targets = np.linspace(0.0, arc[-1], n_frequency_marks)
    marks = np.unique(np.searchsorted(arc, targets).clip(0, len(G) - 1))
    ax.plot(G[marks].real, G[marks].imag, "ko", ms=4)
    for i in marks:
        ax.annotate(
            f"ω={omega[i]:.3g}",
            (G[i].real, G[i].imag),
            textcoords="offset points",
            xytext=(5, 4),
            fontsize=8,
        )
    return lines


def _draw_fixed_amplitude_loci(ax, A, minus_inverse_N):
    """-1/N(A_i, omega) over omega for each plotted amplitude, shaded by A (with a colour bar)."""
    import matplotlib.pyplot as plt

    lines = []
    cmap = plt.get_cmap("viridis")
    mN = minus_inverse_N
    A_lo, A_hi = float(A.min()), float(A.max())
    for i, a in enumerate(A):
        label = "−1/N(A, ω) over ω, fixed A" if i == 0 else None
        shade = (a - A_lo) / (A_hi - A_lo) if A_hi > A_lo else 0.5
        lines += ax.plot(mN[i].real, mN[i].imag, color=cmap(shade), lw=1.0, label=label)
    if len(A) > 1:
        scalar = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(A_lo, A_hi))
        ax.figure.colorbar(scalar, ax=ax, shrink=0.8, pad=0.02, label="amplitude A [rad]")
    return lines


def _draw_fixed_frequency_loci(ax, G, element, A, fixed_omega):
    """-1/N(A, omega_i) over A, each with a marker at its own G(j omega_i) in the same colour.

    Where a locus meets its own marker, the frequencies match: a harmonic-balance solution.
    """
    import matplotlib.pyplot as plt

    lines = []
    fixed_omega = np.atleast_1d(np.asarray(fixed_omega, dtype=float))
    A_dense = np.linspace(A.min(), A.max(), 25)
    N_fixed = describing_function(element, A_dense[:, None], fixed_omega[None, :])
    colours = plt.get_cmap("autumn")(np.linspace(0.0, 0.8, len(fixed_omega)))
    for j, w in enumerate(fixed_omega):
        locus = -1.0 / N_fixed[:, j]
        lines += ax.plot(
            locus.real, locus.imag, "--", color=colours[j], lw=1.6, marker=".", ms=4,
            label=f"−1/N(A, ω={w:.3g}) over A",
        )  # fmt: skip
        g = complex(_frequency_response(G, w))
        ax.plot(g.real, g.imag, "s", color=colours[j], ms=6, mec="k")
    return lines


def _draw_solutions(ax, G, solutions):
    """A star at G(j omega0) of each solution, filled if stable; returns lines and points."""
    lines, points = [], []
    for s in solutions:
        g = complex(_frequency_response(G, s.omega_rad_s))
        points.append(np.array([g]))
        tag = "stable" if s.stable else "unstable"
        lines += ax.plot(
            g.real, g.imag, "*", ms=16, color="red" if s.stable else "none", mec="red",
            label=f"A = {s.amplitude_rad:.3g}, ω = {s.omega_rad_s:.3g} rad/s ({tag})",
        )  # fmt: skip
    return lines, points


def _frame(ax, points, title):
    """Limits with a margin around ``points``, the axes through 0, labels and title."""
    allpts = np.concatenate(points)
    allpts = allpts[np.isfinite(allpts)]
    span_re = np.ptp(allpts.real) or 1.0
    span_im = np.ptp(allpts.imag) or 1.0
    ax.set_xlim(allpts.real.min() - 0.4 * span_re, allpts.real.max() + 0.4 * span_re)
    ax.set_ylim(allpts.imag.min() - 0.4 * span_im, allpts.imag.max() + 0.4 * span_im)
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.axvline(0.0, color="0.7", lw=0.6)
    # G maps the feedback (rad/s^2 for the pendulum) to theta (rad)
    ax.set_xlabel("Re G(jω), Re(−1/N)  [s²]")
    ax.set_ylabel("Im G(jω), Im(−1/N)  [s²]")
    ax.set_title(title)
    ax.grid(True, lw=0.3)


def describing_function_response(
    H,
    F,
    A,
    omega=None,
    *,
    A_range=None,
    omega_range=None,
    seed_grid=(24, 24),
    num_points=None,
    residual_tol=1e-9,
    dedup_rtol=1e-6,
    loeb_step=1e-4,
    analytic=None,
    try_method=True,
    **settle,
):
    """Describing-function analysis of H with the element F in its negative feedback path.

    Solves 1 + H(j omega) N(A, omega) = 0 as two real equations in (log A, log omega) with
    ``scipy.optimize.root`` (hybr, central-difference Jacobian) from every local minimum of
    |1 + H N| on a ``seed_grid`` over the search box; keeps converged roots with
    |1 + H N| <= ``residual_tol`` inside the box, merges duplicates (relative
    ``dedup_rtol``) and grades each with Loeb's criterion and its harmonic content.

    Parameters
    ----------
    H : control.LTI
        SISO linear part (callable at s = j omega).
    F : element or callable
        Anything :func:`as_element` accepts.
    A : array_like
        Amplitudes of the -1/N loci kept for plotting.
    omega : array_like, optional
        Frequencies (rad/s) for the plot; default python-control's range for H.
    A_range, omega_range : (float, float), optional
        Search box; default the extent of ``A`` and ``omega``.
    seed_grid : (int, int)
        Seed grid size in A and omega (log-spaced).
    num_points : int, optional
        Phase samples per period of the DF (default: adaptive, see
        :func:`~pendctl.analysis.describing.describing_function`).
    residual_tol, dedup_rtol, loeb_step : float
        Acceptance of a root, duplicate merging, relative step of the Loeb differences.
    analytic : list of (A, omega), optional
        Closed-form solutions to grade and keep alongside (used by the parachute analysis).
    try_method : bool
        Use the nonlinearity's own ``describing_function`` method for N if it has one.
    **settle
        ``rtol`` of the adaptive quadrature; ``settle_periods``, ``max_periods``,
        ``settle_rtol`` for elements with memory.

    Returns
    -------
    DescribingFunctionResponse

    Examples
    --------
    >>> import control as ct
    >>> H = ct.tf([8], [1, 2, 2, 1])
    >>> resp = describing_function_response(
    ...     H, ct.saturation_nonlinearity(1), np.linspace(1, 4, 10), np.linspace(0.5, 3, 50))
    >>> [(round(a, 6), round(w, 9)) for a, w in resp]   # N(A) = 3/8 at omega = sqrt(2)
    [(3.343999, 1.414213562)]
    >>> resp.stable
    True
    """
    import control as ct

    _check_siso(H)
    element = as_element(F)
    A = np.atleast_1d(np.asarray(A, dtype=float))
    if A.ndim != 1 or A.size < 1 or np.any(~np.isfinite(A)) or np.any(A <= 0):
        raise ValueError("A: need a 1-D array of positive amplitudes")
    if omega is None:
        omega = ct.frequency_response(H).omega
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega: need a 1-D array of positive frequencies")
    A_range = _check_range("A_range", A_range if A_range is not None else (A.min(), A.max()))
    omega_range = _check_range(
        "omega_range", omega_range if omega_range is not None else (omega.min(), omega.max())
    )
    settle["try_method"] = bool(try_method)
    seed_grid = tuple(int(n) for n in seed_grid)
    if len(seed_grid) != 2 or min(seed_grid) < 2:
        raise ValueError("seed_grid: need two sizes >= 2")

    roots = _find_roots(
        _loop_residual(H, element, num_points, settle),
        A_range,
        omega_range,
        seed_grid,
        residual_tol,
        dedup_rtol,
    )
    solutions = _grade(H, element, roots, num_points, settle, loeb_step)
    graded = _grade(H, element, analytic or [], num_points, settle, loeb_step)
    N_grid = describing_function(
        element, A[:, None], omega[None, :], num_points=num_points, **settle
    )
    return DescribingFunctionResponse(
        G=H,
        element=element,
        A=A,
        omega=omega,
        N=np.asarray(N_grid).reshape(A.size, omega.size),
        G_vals=_frequency_response(H, omega),
        solutions=solutions,
        A_range=A_range,
        omega_range=omega_range,
        analytic=graded,
    )
