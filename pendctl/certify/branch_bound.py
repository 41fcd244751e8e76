"""Branch and bound over boxes: bisect until interval tests discharge every box.

A :class:`BoxTest` says when a box is done (outside the region, goal proved on it, some
function bounded away from zero on it, or inside a box handled by another argument);
:func:`branch_and_bound` bisects breadth-first along the relatively widest side with the
vectorised float intervals, then re-checks every box of the final cover with ``mpmath.iv``
(above ``mpmath_cover_limit`` boxes the re-check is skipped and the outcome says so).

Examples
--------
>>> import sympy as sp
>>> from pendctl.certify.intervals import Enclosure
>>> x, y = sp.symbols("x y", real=True)
>>> test = BoxTest(goal=(Enclosure(x**2 + y**2 + x*y + 1, (x, y)), ">"))
>>> branch_and_bound(test, [-2.0, -2.0], [2.0, 2.0]).proved
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BoxTest", "BranchAndBoundOutcome", "branch_and_bound"]


def _satisfies(interval, sense):
    """Does the claim ``value sense 0`` hold for every value in the interval?"""
    lo, hi = interval
    return {"<=": hi <= 0, "<": hi < 0, ">=": lo >= 0, ">": lo > 0}[sense]


def _violates(interval, sense):
    """Does the claim ``value sense 0`` fail for every value in the interval?"""
    lo, hi = interval
    return {"<=": lo > 0, "<": lo >= 0, ">=": hi < 0, ">": hi <= 0}[sense]


class BoxTest:
    """Decides whether a box is discharged.

    A box is discharged if it lies outside the region (some constraint definitely violated),
    if the goal definitely holds on it, if one of ``nonzero_any`` definitely excludes 0 on it,
    or if it lies inside one of ``inside`` (boxes handled by a separate argument).
    """

    def __init__(self, region=(), goal=None, nonzero_any=(), inside=()):
        self.region = list(region)
        self.goal = goal
        self.nonzero_any = list(nonzero_any)
        self.inside = [(np.asarray(a, float), np.asarray(b, float)) for a, b in inside]

    def numpy(self, lo, hi):
        done = np.zeros(lo.shape[0], dtype=bool)
        for a, b in self.inside:
            done |= np.all(lo >= a, axis=1) & np.all(hi <= b, axis=1)
        for enc, sense in self.region:
            idx = np.flatnonzero(~done)
            if idx.size == 0:
                return done
            done[idx] |= _violates(enc.enclose_np(lo[idx], hi[idx]), sense)
        if self.goal is not None:
            idx = np.flatnonzero(~done)
            if idx.size:
                enc, sense = self.goal
                done[idx] |= _satisfies(enc.enclose_np(lo[idx], hi[idx]), sense)
        for enc in self.nonzero_any:
            idx = np.flatnonzero(~done)
            if idx.size == 0:
                break
            r_lo, r_hi = enc.enclose_np(lo[idx], hi[idx])
            done[idx] |= (r_lo > 0) | (r_hi < 0)
        return done

    def mpmath(self, lo, hi):
        for a, b in self.inside:
            if np.all(lo >= a) and np.all(hi <= b):
                return True
        for enc, sense in self.region:
            if _violates(enc.enclose_iv(lo, hi), sense):
                return True
        if self.goal is not None and _satisfies(self.goal[0].enclose_iv(lo, hi), self.goal[1]):
            return True
        for enc in self.nonzero_any:
            r_lo, r_hi = enc.enclose_iv(lo, hi)
            if r_lo > 0 or r_hi < 0:
                return True
        return False


@dataclass
class BranchAndBoundOutcome:
    """Result of :func:`branch_and_bound`.

    Attributes
    ----------
    proved : bool
        Every box of the initial box was discharged (and the cover re-checked).
    boxes : int
        Boxes examined.
    cover : int
        Boxes of the final cover (0 when not proved by the float pass).
    candidates : ndarray (k, n)
        Centres of undecided boxes, the widest first: where a counterexample may lie.
    note : str
        The outcome in words.
    """

    proved: bool
    boxes: int
    cover: int
    candidates: np.ndarray
    note: str


def branch_and_bound(
    test: BoxTest,
    lo0,
    hi0,
    *,
    max_boxes: int = 400_000,
    min_rel_width: float = 1e-9,
    mpmath_cover_limit: int = 60_000,
) -> BranchAndBoundOutcome:
    """Breadth-first bisection until every box is discharged by ``test``.

    The cover (discharged boxes) is re-checked box by box with mpmath.iv; a box that fails
    the re-check is split up to four more times in mpmath before the proof is abandoned.
    """
    lo0 = np.asarray(lo0, float)
    hi0 = np.asarray(hi0, float)
    span = np.where(hi0 > lo0, hi0 - lo0, 1.0)
    lo, hi = lo0[None, :].copy(), hi0[None, :].copy()
    cover_lo, cover_hi = [], []
    boxes = 0
    while lo.shape[0]:
        boxes += lo.shape[0]
        ok = test.numpy(lo, hi)
        cover_lo.append(lo[ok])
        cover_hi.append(hi[ok])
        lo, hi = lo[~ok], hi[~ok]
        if lo.shape[0] == 0:
            break
        rel = (hi - lo) / span
        if boxes > max_boxes or rel.max(axis=1).min() < min_rel_width:
            order = np.argsort(-rel.max(axis=1))
            centres = 0.5 * (lo + hi)[order[:200]]
            why = "box budget exhausted" if boxes > max_boxes else "boxes too thin to decide"
            return BranchAndBoundOutcome(False, boxes, 0, centres, why)
        dim = np.argmax(rel, axis=1)
        rows = np.arange(lo.shape[0])
        mid = 0.5 * (lo[rows, dim] + hi[rows, dim])
        hi_left = hi.copy()
        hi_left[rows, dim] = mid
        lo_right = lo.copy()
        lo_right[rows, dim] = mid
        lo = np.concatenate([lo, lo_right])
        hi = np.concatenate([hi_left, hi])
    cover_lo = np.concatenate(cover_lo)
    cover_hi = np.concatenate(cover_hi)
    n_cover = cover_lo.shape[0]
    if n_cover > mpmath_cover_limit:
        return BranchAndBoundOutcome(
            True,
            boxes,
            n_cover,
            np.empty((0, lo0.size)),
            f"{n_cover} boxes, outward-rounded float intervals (mpmath re-check skipped)",
        )
    for a, b in zip(cover_lo, cover_hi, strict=True):
        if not _mpmath_recheck(test, a, b, depth=4):
            return BranchAndBoundOutcome(
                False, boxes, n_cover, (0.5 * (a + b))[None, :], "mpmath re-check failed"
            )
    return BranchAndBoundOutcome(True, boxes, n_cover, np.empty((0, lo0.size)), f"{n_cover} boxes")


def _mpmath_recheck(test, lo, hi, depth):
    """Discharge one box with mpmath.iv, bisecting it at most ``depth`` more times."""
    if test.mpmath(lo, hi):
        return True
    if depth == 0:
        return False
    d = int(np.argmax(hi - lo))
    mid = 0.5 * (lo[d] + hi[d])
    h1 = hi.copy()
    h1[d] = mid
    l2 = lo.copy()
    l2[d] = mid
    return _mpmath_recheck(test, lo, h1, depth - 1) and _mpmath_recheck(test, l2, hi, depth - 1)
