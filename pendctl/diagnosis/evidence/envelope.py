"""The training envelope: the range of swing amplitude, altitude, density and time that
each side of a diagnosis covers, and whether the holdout's residual holds structure
where the training records never went.

A model identified on large swings says nothing about small ones (dry friction shows
only near rest, a stiffening spring only at large angles); a verdict scored on a
holdout outside the training envelope tests an extrapolation. :func:`records_envelope`
states the ranges; :func:`outside_structure` flags a holdout residual that is
significantly larger in the part of the holdout that lies outside the training
amplitudes than where the model was trained, and :func:`outside_axes` does the same
for the training altitudes and densities (a density error shows only at the densities
flown).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import f as f_dist

from ...core.oscillation import turning_points
from .measures import effective_sample_size

__all__ = [
    "local_amplitude",
    "records_envelope",
    "outside_structure",
    "outside_axes",
    "outside_axes_notes",
]


def local_amplitude(time_s, angle) -> np.ndarray:
    """Swing amplitude at every sample: half the rise between consecutive turning points,
    placed midway between them and interpolated (held beyond the first and last).

    Half peak-to-peak does not depend on the swing's centre (a sensor bias, a trim).
    Returns NaN everywhere when the record holds fewer than two turning points.
    """
    t = np.asarray(time_s, dtype=float)
    tp_t, tp_x = turning_points(t, np.asarray(angle, dtype=float))
    if tp_t.size < 2:
        return np.full(t.size, np.nan)
    mid = 0.5 * (tp_t[1:] + tp_t[:-1])
    amp = 0.5 * np.abs(np.diff(tp_x))
    return np.interp(t, mid, amp)


def _range(values) -> list | None:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    return [float(v.min()), float(v.max())] if v.size else None


def records_envelope(records, oscillation) -> dict:
    """What one side's records cover.

    Parameters
    ----------
    records : sequence of FlightData
    oscillation : callable
        ``oscillation(record) -> (time_s, angle, rate)`` of the family.

    Returns
    -------
    dict
        ``amplitude_rad`` [min, max] of the local swing amplitude, ``time_s`` [start,
        end] of the records' own clocks, ``duration_s`` their total length,
        ``altitude_ft`` [min, max] and ``rho_slug_ft3`` [min, max] of the sidecar
        densities (None where the records have no such column or sidecar entry).
    """
    amps, starts, ends, alts, rhos, total = [], [], [], [], [], 0.0
    for r in records:
        t, angle, _ = oscillation(r)
        a = local_amplitude(t, angle)
        amps.extend([float(np.nanmin(a)), float(np.nanmax(a))] if np.any(np.isfinite(a)) else [])
        starts.append(float(r.time_s[0]))
        ends.append(float(r.time_s[-1]))
        total += float(r.time_s[-1] - r.time_s[0])
        alt = getattr(r, "altitude_ft", None)
        if alt is not None:
            alts.extend([float(np.min(alt)), float(np.max(alt))])
        rhos.append(getattr(r, "rho_slug_ft3", None))
    return {
        "amplitude_rad": _range(amps),
        "time_s": [min(starts), max(ends)],
        "duration_s": total,
        "altitude_ft": _range(alts),
        "rho_slug_ft3": _range(rhos),
    }


def outside_structure(
    holdout,
    oscillation,
    residuals,
    slices,
    train_residuals,
    train_amplitude,
    *,
    alpha=0.01,
    materiality=1.25,
    margin=0.1,
) -> dict | None:
    """Whether the holdout residual is larger outside the training amplitudes.

    The residual's mean square on the holdout samples outside the training amplitude
    range is compared, channel by channel, with a reference: the holdout's own samples
    inside the range when they are at least a tenth of it, else the training residual
    of the same model (same sensors, same units). Under "the model holds there as well"
    the ratio of mean squares is about F-distributed with the effective numbers of
    independent residuals (:func:`~.measures.effective_sample_size`) as degrees of
    freedom, so correlated (coloured) residuals are charged; the channels are combined
    by Sidak.

    Parameters
    ----------
    holdout : sequence of FlightData
    oscillation : callable
        As in :func:`records_envelope`.
    residuals : ndarray (N_total, n_y)
        Holdout residual of the model that the verdict names (the baseline if none).
    slices : sequence of slice
        Each holdout record's rows of ``residuals``.
    train_residuals : ndarray (M, n_y)
        The same model's training residual.
    train_amplitude : [float, float] or None
        The training envelope's amplitude range, rad.
    alpha : float
        Level of the test.
    materiality : float
        The mean square outside must also exceed this many times the reference's (1.25:
        the holdout gap there at least 12 % larger than where the model was trained).
    margin : float
        Relative margin around the training range before a sample counts as outside.

    Returns
    -------
    dict or None
        None without a training amplitude range; else ``fraction_outside`` (of the holdout
        samples), ``amplitude_rad`` [min, max] of the holdout outside the training range,
        ``reference`` (``"holdout_inside"`` or ``"training"``), ``power_ratio`` (largest
        over the channels), ``p_value`` and ``significant``.
    """
    if train_amplitude is None:
        return None
    lo, hi = train_amplitude[0] * (1.0 - margin), train_amplitude[1] * (1.0 + margin)
    masks, amps = [], []
    for rec, sl in zip(holdout, slices, strict=True):
        t, angle, _ = oscillation(rec)
        a = local_amplitude(t, angle)
        mask = np.isfinite(a) & ((a < lo) | (a > hi))
        if mask.size != sl.stop - sl.start:
            # A family that fits part of a record only: its rows are not placed in
            # amplitude, so none of them counts as outside.
            mask, a = np.zeros(sl.stop - sl.start, dtype=bool), np.zeros(sl.stop - sl.start)
        masks.append(mask)
        amps.append(a[mask])
    return _outside_test(masks, amps, residuals, train_residuals, "amplitude_rad", alpha,
                         materiality)  # fmt: skip


def _outside_test(masks, values, residuals, train_residuals, key, alpha, materiality):
    """The F test of :func:`outside_structure` on given outside masks (one per record)
    and the coordinate values of the outside samples."""
    out = np.concatenate(masks)
    r = np.asarray(residuals, dtype=float)
    n_out = int(np.sum(out))
    result = {"fraction_outside": float(n_out / out.size), key: None,
              "reference": None, "power_ratio": None, "p_value": None,
              "significant": False}  # fmt: skip
    if n_out < 10:
        return result
    result[key] = _range(np.concatenate(values))
    inside = out.size - n_out
    if inside >= max(0.1 * out.size, 50):
        ref, result["reference"] = r[~out], "holdout_inside"
    else:
        ref, result["reference"] = np.asarray(train_residuals, dtype=float), "training"
    ratios, p_min = [], 1.0
    for k in range(r.shape[1]):
        a, b = r[out, k], ref[:, k]
        ratio = float(np.mean(a**2) / max(np.mean(b**2), 1e-300))
        ratios.append(ratio)
        d1, d2 = effective_sample_size(a), effective_sample_size(b)
        p_min = min(p_min, float(f_dist.sf(ratio, d1, d2)))
    p = -math.expm1(r.shape[1] * math.log1p(-min(p_min, 1.0 - 1e-16)))
    result["power_ratio"] = max(ratios)
    result["p_value"] = p
    result["significant"] = bool(p < alpha and max(ratios) > materiality)
    return result


#: The axes besides the amplitude that :func:`outside_axes` tests: envelope key, the
#: record attribute (a column, or a sidecar constant) and the result's range key.
AXES = (("altitude_ft", "altitude_ft"), ("rho_slug_ft3", "rho_slug_ft3"))


def outside_axes(
    holdout, residuals, slices, train_residuals, train_envelope, *, alpha=0.01,
    materiality=1.25, margin=0.1,
) -> dict:  # fmt: skip
    """Whether the holdout residual is larger where the holdout leaves the training
    altitudes or densities: :func:`outside_structure` on these axes.

    A holdout sample counts as outside when its altitude (the ``altitude_ft`` column) or
    its record's density (sidecar ``rho_slug_ft3``) lies beyond the training range by
    more than ``margin`` of the range's width, or of 1 % of its middle when the training
    records share one value (a density error shows only at the densities flown).

    Parameters
    ----------
    holdout : sequence of FlightData
    residuals, slices, train_residuals, alpha, materiality :
        As in :func:`outside_structure`.
    train_envelope : dict
        :func:`records_envelope` of the training records.
    margin : float

    Returns
    -------
    dict
        ``{"altitude_ft": ..., "rho_slug_ft3": ...}``, each the result of
        :func:`outside_structure` (its range key named after the axis), for the axes
        that both sides have.
    """
    found = {}
    for key, attr in AXES:
        rng = train_envelope.get(key)
        per_record = [getattr(r, attr, None) for r in holdout]
        if rng is None or any(v is None for v in per_record):
            continue
        lo, hi = rng
        pad = margin * (hi - lo) if hi > lo else 0.01 * abs(0.5 * (lo + hi))
        masks, values = [], []
        for v, sl in zip(per_record, slices, strict=True):
            n = sl.stop - sl.start
            v = np.broadcast_to(np.asarray(v, dtype=float), np.shape(v) or (n,))
            if v.size != n:  # rows not placed on the record's samples: none outside
                v = np.full(n, 0.5 * (lo + hi))
            mask = (v < lo - pad) | (v > hi + pad)
            masks.append(mask)
            values.append(v[mask])
        found[key] = _outside_test(masks, values, residuals, train_residuals, key, alpha,
                                   materiality)  # fmt: skip
    return found


def outside_axes_notes(envelope: dict) -> list:
    """Notes on the axes of :func:`outside_axes` where the holdout residual is larger
    outside the training range (``envelope`` as the diagnosis result states it)."""
    units = {
        "altitude_ft": ("altitudes", "ft", ".0f"),
        "rho_slug_ft3": ("densities", "slug/ft^3", ".4g"),
    }
    notes = []
    for key, (what, unit, fmt) in units.items():
        out = envelope.get(f"holdout_outside_{key}") or {}
        if not out.get("significant"):
            continue
        (a, b), (lo, hi) = out[key], envelope["train"][key]
        notes.append(
            f"the holdout residual at {what} {a:{fmt}}-{b:{fmt}} {unit}, outside the "
            f"training range {lo:{fmt}}-{hi:{fmt}} {unit}, is {out['power_ratio']:.1f} "
            f"times larger than the reference (p = {out['p_value']:.3g}): the verdict holds "
            f"for the training {what} only"
        )
    return notes
