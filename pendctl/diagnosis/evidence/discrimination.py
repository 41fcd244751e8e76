"""What tells two candidates apart: the evidence that separates effects sharing channels.

Two candidates fitted to the same records change the model's outputs by
d_c = y_c - y_0 = r_0 - r_c (r_0 the baseline's residual, r_c the candidate's). Effects
that move the same channels (an elastic riser and a capsule drag both change the velocity
channels at the swing frequency and its harmonics) differ, if at all, in how: the channels
their change lands in, the phase of the change at each swing harmonic, and where in
amplitude it closes the gap. :func:`compare_candidates` measures all three and the one
number that decides whether the records can tell the two apart at all:

- the *separation* chi-square S = sum_k (n_k / N) sum_t (r_a - r_b)_k^2 / sigma_k^2 of their
  fitted predictions, sigma_k^2 the better fit's residual variance and n_k / N the share of
  effectively independent residuals of channel k (coloured noise counts less). For Gaussian
  noise, S is the expected 2 ln of the likelihood ratio of the two fitted models when one
  of them is true: with S below the margin even the right one could not be preferred;
- the *collinearity* of their output changes, the cosine of d_a and d_b with every channel
  weighted by 1 / sigma_k^2 (the Fisher metric of the output error): near 1 the two are one
  direction in output space, which is why S is small;
- the difference of their Delta BIC against the baseline, which is 2 ln of the Bayes
  factor between them (up to the BIC's approximation).

A side (training or holdout) *separates* the two when S >= ``margin`` and their Delta BIC
differ by at least ``margin``; they are *indistinguishable* when neither side separates
them. The margin 2 is the edge of Kass and Raftery's "not worth more than a bare mention"
(2 ln B < 2, a Bayes factor below e): below it neither the predictions differ nor the data
prefer one enough to name it over the other.

Whether a supported candidate a leaves structure that another candidate b would take up is
asked by :func:`partner_score`, a linearised score (Lagrange-multiplier) test: the part of
b's output change d_b orthogonal to a's change d_a is a direction in output space, and the
squared projection of a's residual onto it, in noise units with effective sizes,
<r_a, d_perp>^2 / <d_perp, d_perp> (weights (n_k / N) / sigma_k^2), follows chi-square(1)
when r_a is noise. A large score says that adding b to a would reduce the residual by about
that much of 2 ln L: the pair is worth fitting jointly.

Reference: R. E. Kass and A. E. Raftery, "Bayes factors", J. Am. Stat. Assoc. 90 (1995),
Sec. 3.2.
"""

from __future__ import annotations

import math

import numpy as np

from .measures import channel_effective_sizes

__all__ = [
    "INDISTINGUISHABLE_MARGIN",
    "output_changes",
    "separation",
    "partner_score",
    "compare_candidates",
]

#: 2 ln B below which evidence is "not worth more than a bare mention" (Kass and Raftery).
INDISTINGUISHABLE_MARGIN = 2.0


def _noise_var(res_a, res_b):
    """Per-channel noise variance: the better fit's residual mean square."""
    return np.maximum(np.minimum(np.mean(res_a**2, 0), np.mean(res_b**2, 0)), 1e-300)


def output_changes(base_residuals, res_a, res_b):
    """Collinearity and channel shares of two candidates' output changes.

    Parameters
    ----------
    base_residuals, res_a, res_b : ndarray (N, n_y)
        Residuals of the baseline and of the two candidates on the same records.

    Returns
    -------
    cosine : float
        Noise-weighted cosine of d_a = r_0 - r_a and d_b = r_0 - r_b (module notes).
    shares_a, shares_b : ndarray (n_y,)
        Share of each channel in the noise-weighted power of d_a and d_b.
    """
    w = 1.0 / _noise_var(res_a, res_b)
    da, db = base_residuals - res_a, base_residuals - res_b
    pa, pb = np.sum(da**2, 0) * w, np.sum(db**2, 0) * w
    cross = float(np.sum(np.sum(da * db, 0) * w))
    norm = math.sqrt(float(np.sum(pa)) * float(np.sum(pb)))
    cosine = cross / norm if norm > 0 else math.nan
    return cosine, pa / max(float(np.sum(pa)), 1e-300), pb / max(float(np.sum(pb)), 1e-300)


def separation(res_a, res_b) -> float:
    """Separation chi-square S of two fits' predictions (module notes)."""
    sigma2 = _noise_var(res_a, res_b)
    better = (
        res_a
        if np.sum(np.mean(res_a**2, 0) / sigma2) <= np.sum(np.mean(res_b**2, 0) / sigma2)
        else res_b
    )
    share = channel_effective_sizes(better) / better.shape[0]
    return float(np.sum(share * np.sum((res_a - res_b) ** 2, 0) / sigma2))


def partner_score(base_residuals, res_lead, res_partner) -> float:
    """Linearised score test of adding ``res_partner``'s candidate to the lead's (module
    notes): about chi-square(1) when the lead's residual is noise."""
    sigma2 = np.maximum(np.mean(res_lead**2, 0), 1e-300)
    w = channel_effective_sizes(res_lead) / res_lead.shape[0] / sigma2
    da, db = base_residuals - res_lead, base_residuals - res_partner

    def dot(x, y):
        return float(np.sum(w * np.sum(x * y, 0)))

    aa = dot(da, da)
    perp = db - (dot(db, da) / aa) * da if aa > 0 else db
    pp = dot(perp, perp)
    return dot(res_lead, perp) ** 2 / pp if pp > 0 else 0.0


def _harmonics(d, time_s, fundamental_hz, n_harmonics=3):
    """Complex amplitude of each column of ``d`` at the swing harmonics (least squares)."""
    w = 2 * math.pi * fundamental_hz * np.arange(1, n_harmonics + 1)
    basis = np.hstack(
        [np.cos(np.outer(time_s, w)), np.sin(np.outer(time_s, w)), np.ones((time_s.size, 1))]
    )
    coef = np.linalg.lstsq(basis, d - d.mean(0), rcond=None)[0]
    return coef[:n_harmonics] - 1j * coef[n_harmonics : 2 * n_harmonics]  # (h, n_y)


def _reduction(r0, rc, mask=None):
    """Per-channel reduction 1 - sum rc^2 / sum r0^2 (over ``mask``), %."""
    if mask is not None:
        r0, rc = r0[mask], rc[mask]
    return 100.0 * (1.0 - np.sum(rc**2, 0) / np.maximum(np.sum(r0**2, 0), 1e-300))


def _side(base, res_a, res_b, dbic_a, dbic_b, margin):
    s = separation(res_a, res_b)
    cosine, sh_a, sh_b = output_changes(base, res_a, res_b)
    d_bic = float(dbic_b - dbic_a)
    return {
        "separation_chi2": s,
        "cosine": cosine,
        "channel_shares": [[float(x) for x in sh_a], [float(x) for x in sh_b]],
        "channel_reduction_pct": [[float(x) for x in _reduction(base, r)] for r in (res_a, res_b)],
        "delta_bic_difference": d_bic,
        "separates": bool(s >= margin and abs(d_bic) >= margin) if math.isfinite(d_bic) else False,
    }


def compare_candidates(
    a, b, base_train, base_holdout, channel_names, record=None, margin=INDISTINGUISHABLE_MARGIN,
) -> dict:  # fmt: skip
    """The evidence that separates candidate ``a`` (the better ranked) from ``b``.

    Parameters
    ----------
    a, b : CandidateResult
        With ``train_residuals``, ``holdout_residuals``, ``delta_bic`` and
        ``delta_bic_holdout``.
    base_train, base_holdout : ndarray (N, n_y)
        The baseline's residuals on the same training and holdout stacks.
    channel_names : sequence of str
    record : tuple, optional
        ``(rows, time_s, fundamental_hz, amplitude)`` of the first training record: the
        harmonic phase and the amplitude dependence are read there.
    margin : float
        The separation margin (module notes).

    Returns
    -------
    dict
        ``effects`` [a, b]; per side (``train``, ``holdout``): ``separation_chi2``,
        ``cosine``, ``channel_shares`` and ``channel_reduction_pct`` (per candidate, per
        channel), ``delta_bic_difference`` (b minus a) and ``separates``; on the first
        training record ``harmonics`` (per harmonic and channel: amplitude ratio |D_b / D_a|
        and phase of D_b against D_a, degrees) and ``amplitude_reduction_pct`` (per
        candidate: the squared-residual reduction over the lower and the upper half of the
        swing amplitudes, all channels); ``indistinguishable`` and ``reason``.
    """
    out = {"effects": [a.effect, b.effect], "channels": list(channel_names)}
    out["train"] = _side(base_train, a.train_residuals, b.train_residuals, a.delta_bic, b.delta_bic,
                         margin)  # fmt: skip
    out["holdout"] = _side(base_holdout, a.holdout_residuals, b.holdout_residuals,
                           a.delta_bic_holdout, b.delta_bic_holdout, margin)  # fmt: skip
    if record is not None:
        rows, t, f0, amp = record
        r0, ra, rb = base_train[rows], a.train_residuals[rows], b.train_residuals[rows]
        if np.isfinite(f0) and f0 > 0:
            ha, hb = _harmonics(r0 - ra, t, f0), _harmonics(r0 - rb, t, f0)
            ratio = np.abs(hb) / np.maximum(np.abs(ha), 1e-300)
            phase = np.degrees(np.angle(hb * np.conj(ha)))
            out["harmonics"] = [
                {"harmonic": h + 1, "amplitude_ratio": [float(x) for x in ratio[h]],
                 "phase_deg": [float(x) for x in phase[h]]}
                for h in range(ha.shape[0])
            ]  # fmt: skip
        if np.any(np.isfinite(amp)):
            low = amp <= np.nanmedian(amp)
            out["amplitude_reduction_pct"] = [
                [float(np.mean(_reduction(r0, rc, m))) for m in (low, ~low)] for rc in (ra, rb)
            ]
    out["indistinguishable"] = not (out["train"]["separates"] or out["holdout"]["separates"])
    out["reason"] = _reason(out, margin) if out["indistinguishable"] else ""
    return out


def _reason(out, margin) -> str:
    """Why neither side separates the two candidates, in one sentence."""
    a, b = out["effects"]
    parts = []
    for side in ("train", "holdout"):
        e = out[side]
        if e["separation_chi2"] < margin:
            parts.append(
                f"on the {side} records their output changes are collinear (cosine "
                f"{e['cosine']:.3f}) and their predictions differ by a chi-square of "
                f"{e['separation_chi2']:.3g} < {margin:g}"
            )
        else:
            parts.append(
                f"on the {side} records they change the outputs differently (cosine "
                f"{e['cosine']:.3f}, chi-square {e['separation_chi2']:.3g}) but their Delta BIC "
                f"differ by only {abs(e['delta_bic_difference']):.3g} < {margin:g}"
            )
    return f"{a} and {b} cannot be told apart: " + "; ".join(parts)
