"""Adaptive phase quadrature of the Fourier integrals of a piecewise-smooth element output.

For the input x = A sin(phi) the coefficients are b_k + j a_k = (j/pi) int q(phi) e^{-j k phi}
dphi over one period. A uniform rectangle rule is spectrally accurate when q is smooth, but a
kink in q (saturation, backlash) costs O(M^-2) and a jump (a relay) O(M^-1). Here each cell
of a partition of [0, 2 pi) is integrated with the nested Clenshaw-Curtis rules of 9 and 17
nodes (the cell edges among them); a cell whose two values differ by more than its share of
the tolerance is split. The cells that hold a switching point of the element are halved until
the point is pinned to a tiny cell, so the integration ends up split at the switching
points; the smooth cells are accepted after one or two rounds.

:func:`adaptive_coefficients` works on many rows (amplitude-frequency pairs) at once, given
``sample(rows, phase)``: the element output at the phases ``phase`` (shape (cells, nodes))
of the rows ``rows`` (shape (cells,)). For an element with memory ``sample`` runs the
element along the sorted phases from the settled state (see :mod:`.fourier`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

__all__ = ["adaptive_coefficients", "is_smooth"]


def _clenshaw_curtis(n):
    """Nodes (as fractions of the cell, increasing) and weights (summing to 1) of CC-n."""
    k = np.arange(n + 1)
    j = np.arange(1, n // 2 + 1)
    b = np.where(j == n // 2, 1.0, 2.0)
    c = np.where((k == 0) | (k == n), 1.0, 2.0)
    weights = c / n * (1.0 - (b / (4.0 * j**2 - 1.0)) @ np.cos(2.0 * np.outer(j, k) * np.pi / n))
    return (1.0 - np.cos(k * np.pi / n)) / 2.0, weights / 2.0


# Nested Clenshaw-Curtis rules with the cell edges among their nodes, so that no switching
# point hides between the outermost node and an edge: 17 nodes, the 9 of CC-8 every other.
_FRACTIONS, _WEIGHTS_FINE = _clenshaw_curtis(16)
_WEIGHTS_COARSE = _clenshaw_curtis(8)[1]
# Cells at the start: a multiple of 4, so the turning points pi/2 and 3 pi/2 are cell edges.
_START_CELLS = 16
# A cell whose error meets this fraction of the tolerance is accepted whatever its width:
# the few cells that pin a switching point share it, the smooth cells the rest.
_FLOOR = 2.0**-8
# Cells narrower than this many rounding units of 2 pi cannot be split further.
_MIN_WIDTH = 2.0 * math.pi * 64 * np.finfo(float).eps
_MAX_ROUNDS = 64
_MAX_CELLS_PER_ROW = 4096


def is_smooth(spectrum, coefficients, rtol):
    """Rows whose uniform-grid samples are resolved: the upper harmonics are below ``rtol``.

    ``spectrum`` is ``np.fft.rfft`` of M samples of one period (last axis); the rectangle
    rule's error on a low harmonic is the sum of the aliased harmonics near M, which are
    smaller than those between M/4 and M/2 for any decaying spectrum.
    """
    n = 2 * (spectrum.shape[-1] - 1)
    tail = 2.0 * np.max(np.abs(spectrum[..., n // 4 :]), axis=-1) / n
    scale = np.max(np.abs(coefficients), axis=-1) + 1e-6 * np.abs(spectrum[..., 0]) / n
    return tail <= rtol * scale


def _cell_integrals(q, start, width, orders):
    """CC-8 and CC-16 values of (j/pi) int q e^{-j k phi} over each cell, and of |q|/pi."""
    phase = start[:, None] + width[:, None] * _FRACTIONS
    weighted = q[:, :, None] * np.exp(-1j * np.multiply.outer(phase, orders))
    scale = 1j * width[:, None] / math.pi
    coarse = np.einsum("cnk,n->ck", weighted[:, ::2], _WEIGHTS_COARSE) * scale
    fine = np.einsum("cnk,n->ck", weighted, _WEIGHTS_FINE) * scale
    return coarse, fine, (np.abs(q) @ _WEIGHTS_FINE) * width / math.pi


def adaptive_coefficients(sample, n_rows, orders, rtol, where="the element"):
    """Coefficients b_k + j a_k of ``n_rows`` rows to relative accuracy ``rtol``.

    Parameters
    ----------
    sample : callable
        ``sample(rows, phase) -> q`` with ``rows`` of shape (cells,) and ``phase`` and ``q``
        of shape (cells, nodes).
    n_rows : int
        Number of rows.
    orders : sequence of int
        Harmonic orders k.
    rtol : float
        Target error relative to the largest requested coefficient of each row.
    where : str
        Named in the warning if a row does not reach ``rtol``.

    Returns
    -------
    ndarray of complex, shape (n_rows, len(orders))
    """
    orders = np.asarray(orders, dtype=float)
    total = np.zeros((n_rows, orders.size), dtype=complex)
    rows = np.repeat(np.arange(n_rows), _START_CELLS)
    width = np.full(rows.size, 2.0 * math.pi / _START_CELLS)
    start = np.tile(np.arange(_START_CELLS) * width[0], n_rows)
    tol = None
    for _ in range(_MAX_ROUNDS):
        phase = start[:, None] + width[:, None] * _FRACTIONS
        q = np.asarray(sample(rows, phase), dtype=float).reshape(phase.shape)
        coarse, fine, magnitude = _cell_integrals(q, start, width, orders)
        if tol is None:
            # the tolerance of each row from its first estimates: relative to its largest
            # coefficient, but not below 1e-6 of the size of its output
            estimate = np.zeros_like(total)
            np.add.at(estimate, rows, fine)
            size = np.bincount(rows, magnitude, minlength=n_rows)
            tol = rtol * (np.max(np.abs(estimate), axis=1) + 1e-6 * size)
        error = np.max(np.abs(fine - coarse), axis=1)
        share = np.maximum(width / (2.0 * math.pi), _FLOOR)
        done = (error <= tol[rows] * share) | (width <= _MIN_WIDTH)
        np.add.at(total, rows[done], fine[done])
        rows, start, width = rows[~done], start[~done], width[~done]
        if rows.size == 0:
            return total
        if np.max(np.bincount(rows)) > _MAX_CELLS_PER_ROW // 2:
            break
        # split the others in two
        rows = np.repeat(rows, 2)
        width = np.repeat(width / 2.0, 2)
        start = np.repeat(start, 2) + np.tile([0.0, 1.0], start.size) * width
    warnings.warn(
        f"describing_function: the quadrature of {where} did not reach rtol={rtol:g}"
        " (output not piecewise smooth?)",
        RuntimeWarning,
        stacklevel=4,
    )
    np.add.at(total, rows, fine[~done])
    return total
