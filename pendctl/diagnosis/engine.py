"""The model-generic sim-to-real gap diagnosis: where the gap lies, which effect, how far.

A *family* (:class:`ModelFamily`) supplies a baseline model for a list of records (each
with its own initial state) and a library of candidate effects, each an augmentation of
the baseline with a few parameters. The engine does the rest, the same way for every
family (the parachute of effects.md, the laboratory pendulum, ...):

1. **Baseline**: the baseline is re-identified on the training records by output error
   (:class:`~pendctl.identification.OutputErrorEstimator`) and scored on the holdout records
   with the training parameters and each holdout's own initial state estimated.
2. **Where** (:func:`localise`): the training residual broken down by channel, time
   window, frequency (the fundamental of the oscillation and its harmonics) and
   oscillation phase/amplitude band, each share tested against a noise null made by
   circular block bootstrap of the residual itself, so only structure that a stationary
   noise of the same spectrum would rarely produce is flagged; and narrow spectral lines
   at any frequency (a periodic forcing the model lacks), against the smooth spectrum
   around them.
3. **Which**: each candidate is fitted jointly with the baseline parameters and initial
   states on the training records. Evidence: Delta BIC on the training fit, with the
   sample size replaced by the effective number of independent residuals of the
   candidate's own residual (:func:`delta_bic`; the residuals are colored, and counting
   every sample would call any wiggle significant), and on the holdout records (training
   parameters carried, initial states and per-record extras re-fitted) both the gap after
   the candidate is added and the same Delta BIC, which charges the re-fitted extras.
4. **How far**: gap before and after on training and holdout, per channel and overall.

The gap measure (defined here only)
-----------------------------------
For one record with measured outputs z_k and model outputs y_k (k = channels),

    gap = sqrt( mean_k [ mean_t (z_k - y_k)^2 / var_t(z_k) ] ),

the root-mean normalised squared output error: 0 is a perfect model, 1 is no better than
the record's mean. Several records are pooled by summing the squared errors and
variances over the records of a side. ``shrink_pct = 100 (1 - gap_after / gap_before)``.

Verdict rules
-------------
A candidate is *supported* when its training Delta BIC is below ``-bic_threshold``, its
holdout shrinkage exceeds ``min_shrink_pct`` and its holdout Delta BIC is negative (a
vertical wind re-fitted on the holdout flight shrinks any gap a little; it has to earn its
knots there as well). Supported candidates are ranked by their holdout gap, inflated by
sqrt(n / (n - k)) for the k extras re-fitted on the holdout (n the effective number of
independent residuals per channel); the best is the verdict, and supported candidates
whose inflated holdout gap is within ``tie_tolerance`` (relative) of the best's form the
indistinguishable set reported beside it. With no
supported candidate the verdict is ``none`` when the baseline residual shows no
significant structure in the localisation, otherwise ``unexplained`` (with a description
of the residual and a sparse-regression term suggestion from the family, when it has one).
The verdict is also ``unexplained`` when the best supported candidate leaves a significant
narrow spectral line that dominates a channel of its own training residual
(``dominant_line_share``): it then closes part of the gap but not its cause.

Prior knowledge
---------------
A prior ``{name: (mean, sd)}`` on shared baseline parameters (an aerodynamic database)
enters every training fit (maximum a posteriori) and the evidence: a candidate's training
Delta BIC adds the change of the prior's chi-square, and its ranking score is the
holdout score times ``exp(delta_chi2 / (2 N))`` (N the holdout residual's effective size;
the joint evidence of the holdout and the prior, on the gap's scale). Some effects leave
no gap on a limit-cycle record because the re-identified baseline parameters absorb them
(a canopy added mass as a common reduction of C_N_alpha and C_N_alphadot); what they
leave is a baseline at odds with the database. A candidate is then also supported when
the prior alone backs it (its chi-square change below ``-bic_threshold``) and the holdout
does not object: its gap there no more than ``min_shrink_pct`` worse and its holdout Delta
BIC plus the chi-square change negative. The notes say when a verdict rests on the prior.
Without a prior every rule above is unchanged.

Pairs (families with ``combinations = True`` only): when no single candidate is
supported, the pairs ``a+b`` of tried candidates in which at least one member alone is
backed by the training data (Delta BIC below ``-bic_threshold``) are fitted and scored the
same way and held to the same rules. Two effects present at once can each be compensated by the
baseline's own parameters when added alone (a viscous coefficient that is a compromise
between a constant and a quadratic loss); only the pair then closes the gap. A supported
pair is the verdict: ``effect`` is the member that does better alone on the holdout,
``combined_with`` names the other, and the confidence is at most ``medium``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..identification.metrics import dominant_frequency_fft
from ..identification.output_error import OutputErrorEstimator, OutputErrorResult

__all__ = [
    "FitProblem",
    "Candidate",
    "ModelFamily",
    "gap",
    "effective_sample_size",
    "localise",
    "CandidateResult",
    "DiagnosisResult",
    "GapDiagnosis",
]


# --------------------------------------------------------------------------- problems
@dataclass
class FitProblem:
    """A "parameters -> outputs" problem over one or more records, ready for output error.

    Attributes
    ----------
    names : tuple of str
        Free parameter names (shared first, then per-record entries suffixed ``@i``).
    p0, lower, upper : ndarray
        Start values and bounds.
    model_batch : callable
        ``P (B, n_p) -> Y (B, N_total, n_y)``; records are stacked along time.
    z : ndarray (N_total, n_y)
        Measured outputs, stacked the same way.
    slices : list of slice
        The rows of each record in the stack.
    per_record : list of str
        Names marked as initial-state-like (reported apart by the estimator).
    decode : callable
        ``p -> dict`` of the shared (transferable) parameter values.
    """

    names: tuple
    p0: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    model_batch: Callable
    z: np.ndarray
    slices: list
    per_record: list
    decode: Callable
    output_names: tuple = ()

    def fit(self, start: dict | None = None, **settings) -> OutputErrorResult:
        """Fit by output error; ``start`` overrides start values by name (warm start)."""
        p0 = self.p0.copy()
        for i, name in enumerate(self.names):
            if start and name in start:
                p0[i] = start[name]
        est = OutputErrorEstimator(
            None,
            np.clip(p0, self.lower, self.upper),
            names=self.names,
            bounds=(self.lower, self.upper),
            model_batch=self.model_batch,
            initial_state=self.per_record,
            output_names=self.output_names or None,
            **settings,
        )
        return est.fit(self.z)


@dataclass(frozen=True)
class Candidate:
    """One candidate effect of a family's library.

    Attributes
    ----------
    name : str
        Identifier (effects.md for the parachute).
    description : str
    shared : tuple of str
        Extra parameters shared by all records (carried to the holdout).
    per_record : tuple of str
        Extra parameters re-estimated on every record (like initial states), e.g. a
        flight's own vertical wind.
    requires : tuple of str
        Data columns the effect needs; a record without them gets a clear error.
    start_grid : tuple of dict
        Alternative starts of the extras (``name -> value``) for extras whose effect is
        invisible at the "off" value (a lag's fraction at zero lag time) and that move the
        swing frequency: each is carried along the first horizons of the growing-horizon
        fit and the best one grows to the whole record; the holdout of such a candidate is
        fitted along a growing horizon too.
    """

    name: str
    description: str
    shared: tuple = ()
    per_record: tuple = ()
    requires: tuple = ()
    start_grid: tuple = ()


class ModelFamily:
    """Interface of a model family for :class:`GapDiagnosis` (subclass and fill in).

    A family turns records into :class:`FitProblem` objects for the baseline or one
    candidate, with the shared parameters either free or fixed (the holdout).
    """

    name = "family"
    output_names: tuple = ()
    candidates: dict = {}
    #: Output-error settings suited to the family's models.
    estimator_settings: dict = {}
    #: Whether :meth:`problem` accepts a pair ``"a+b"`` of candidates (module notes).
    combinations: bool = False

    def check_records(self, train: Sequence, holdout: Sequence) -> None:
        """Raise a one-line ValueError for records the family cannot diagnose."""

    def problem(self, records, effect: str | None = None, fixed: dict | None = None) -> FitProblem:
        raise NotImplementedError

    def oscillation(self, record):
        """(time_s, angle, rate) of the oscillating channel, for the localisation."""
        raise NotImplementedError

    def candidate_start(self, effect, records, problem, result) -> dict:
        """Data-driven start values ``name -> value`` for a candidate's extras (optional).

        ``problem`` and ``result`` are the baseline's fit on ``records``; a family can read
        an effect's signature off the baseline residual (a bounce frequency, a slow drift)
        instead of starting a frequency-like parameter blind.
        """
        return {}

    def extra_bands(self, record) -> dict | None:
        """Further localisation bins ``name -> boolean mask`` for a record (optional)."""
        return None

    def suggest_terms(self, records, residuals) -> list:
        """Sparse-regression suggestion of missing terms from the residual (optional)."""
        return []

    def localisation_extras(self, sides: dict) -> dict:
        """Family-specific localisation entries, merged into ``localisation`` (optional).

        ``sides`` maps ``"train"`` and ``"holdout"`` to ``(records, problem, fit)`` of the
        re-identified baseline (the holdout fit has the training parameters fixed).
        """
        return {}


# --------------------------------------------------------------------------- measures
def _sq_terms(z, y):
    v = z - y
    return np.sum(v**2, axis=0), np.sum((z - z.mean(axis=0)) ** 2, axis=0)


def gap(z, y, slices=None) -> float:
    """The documented gap measure (module notes) of outputs ``y`` against data ``z``."""
    z = np.asarray(z, dtype=float)
    y = np.asarray(y, dtype=float)
    slices = slices or [slice(0, z.shape[0])]
    sse = np.zeros(z.shape[1])
    sst = np.zeros(z.shape[1])
    for sl in slices:
        a, b = _sq_terms(z[sl], y[sl])
        sse += a
        sst += b
    return float(math.sqrt(np.mean(sse / np.maximum(sst, 1e-300))))


def channel_gaps(z, y, slices=None) -> np.ndarray:
    """Per-channel normalised rms error sqrt(sse_k / sst_k)."""
    slices = slices or [slice(0, z.shape[0])]
    sse = np.zeros(z.shape[1])
    sst = np.zeros(z.shape[1])
    for sl in slices:
        a, b = _sq_terms(z[sl], y[sl])
        sse += a
        sst += b
    return np.sqrt(sse / np.maximum(sst, 1e-300))


def effective_sample_size(v, max_lag=None) -> float:
    """N / (1 + 2 sum_k rho_k) with a Bartlett window, for one residual channel.

    The lag window runs to the first lag where the autocorrelation falls below
    2/sqrt(N) (or ``max_lag``); negative sums are clipped so n_eff <= N.
    """
    v = np.asarray(v, dtype=float) - np.mean(v)
    n = v.size
    f = np.fft.rfft(v, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n] / n
    if acf[0] <= 0:
        return float(n)
    rho = acf / acf[0]
    limit = 2.0 / math.sqrt(n)
    if max_lag is None:
        below = np.nonzero(rho[1:] < limit)[0]
        max_lag = int(below[0]) + 1 if below.size else n // 4
    max_lag = max(1, min(int(3 * max_lag), n // 4))
    k = np.arange(1, max_lag + 1)
    tau = 1.0 + 2.0 * np.sum((1.0 - k / (max_lag + 1)) * rho[1 : max_lag + 1])
    return float(n / max(tau, 1.0))


def _holdout_score(gap_holdout, n_eff, extra_params, delta_chi2) -> float:
    """The ranking key: the holdout gap times sqrt(n / (n - k)) and exp(delta_chi2 / (2 N)).

    sqrt(n / (n - k)) is the unbiased-variance inflation of a gap for k parameters fitted
    on the same residuals (n the mean of the channels' effective sizes ``n_eff``);
    exp(delta_chi2 / (2 N)), N = sum(n_eff), expresses a change of the prior's chi-square
    as a factor on a gap (gap^2 ~ mse, and N ln of an mse ratio is the data's share of a
    Delta BIC), so the key ranks by the joint evidence of the holdout and the prior.
    """
    score = gap_holdout
    if extra_params > 0:
        n = float(np.mean(n_eff))
        score *= math.sqrt(n / max(n - extra_params, 1.0))
    if delta_chi2 != 0.0:
        score *= math.exp(delta_chi2 / (2.0 * float(np.sum(n_eff))))
    return score


def _log_mse(residuals) -> float:
    """Concentrated output-error likelihood sum_k ln(mse_k): comparable across fits on the
    same data whatever noise covariance each estimated."""
    return float(np.sum(np.log(np.mean(residuals**2, axis=0))))


def channel_effective_sizes(residuals) -> np.ndarray:
    """:func:`effective_sample_size` of every column of ``residuals``."""
    return np.array([effective_sample_size(residuals[:, k]) for k in range(residuals.shape[1])])


def delta_bic(residuals, residuals0, extra_params, n_eff=None) -> float:
    """BIC of a model against the baseline, with effective sample sizes.

    ``sum_k n_k ln(mse_k / mse0_k) + extra_params ln(sum_k n_k)``, where ``n_k`` is the
    effective number of independent residuals of channel k *under the model* (its own
    residual). The baseline's residual cannot set it: where a missing effect leaves slow
    structure (a vertical wind, a drift), that structure makes the baseline residual look
    strongly correlated and would discount the very evidence that explains it.
    ``n_eff`` may pass those sizes when the caller has them already.
    """
    if n_eff is None:
        n_eff = channel_effective_sizes(residuals)
    mse = np.mean(residuals**2, axis=0)
    mse0 = np.mean(residuals0**2, axis=0)
    return float(np.sum(n_eff * np.log(mse / mse0)) + extra_params * math.log(np.sum(n_eff)))


# --------------------------------------------------------------------------- localisation
def _block_bootstrap_max(v, stat, n_boot, block, rng):
    """Distribution of ``stat`` over circular block-bootstrap resamples of rows of ``v``."""
    n = v.shape[0]
    nblocks = int(math.ceil(n / block))
    out = np.empty(n_boot)
    for i in range(n_boot):
        starts = rng.integers(0, n, nblocks)
        idx = (starts[:, None] + np.arange(block)[None, :]).ravel()[:n] % n
        out[i] = stat(v[idx])
    return out


def localise(
    time_s,
    residuals,
    channel_names,
    scale,
    angle=None,
    rate=None,
    fundamental_hz=None,
    *,
    n_windows=8,
    n_boot=200,
    alpha=0.01,
    seed=0,
    extra_bands=None,
    self_contrast=4.0,
    materiality=1.5,
) -> dict:
    """Where the residual lies, each share against a block-bootstrap noise null.

    Parameters
    ----------
    time_s : ndarray (N,)
    residuals : ndarray (N, n_y)
        Residuals of the re-identified baseline on one record.
    channel_names : sequence of str
    scale : ndarray (n_y,)
        Channel scales (std of the data) that normalise the residual.
    angle, rate : ndarray (N,), optional
        The oscillating state, for the phase-plane and amplitude breakdowns.
    fundamental_hz : float, optional
        Oscillation frequency, for the harmonic breakdown.
    n_windows : int
        Number of equal time windows.
    n_boot : int
        Bootstrap resamples of the null.
    alpha : float
        Family-wise significance level of a breakdown: a bin is flagged when its share
        exceeds the (1 - alpha) quantile of the null distribution of the largest share.
    extra_bands : dict, optional
        ``name -> boolean mask (N,)`` of further bins (e.g. amplitude bands).
    self_contrast : float
        A harmonic band is significant when its mean residual power per frequency bin
        exceeds this many times that of the bands beside it (and it holds > 10 % of the
        residual power): a narrow line, not the smooth spectrum of colored noise.
    materiality : float
        A time window, phase sector or amplitude band is flagged only when it is both
        statistically significant and holds more than this many times its expected share:
        a residual a few tens of percent larger where the swing is larger is what any
        model driven by gusts leaves, not evidence of a missing effect.

    Returns
    -------
    dict
        ``channels``, ``time_windows``, ``frequency``, ``phase_plane`` and
        ``significant`` (any flagged bin), in the cli.md layout.
    """
    rng = np.random.default_rng(seed)
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(residuals, dtype=float) / np.asarray(scale, dtype=float)[None, :]
    n, ny = v.shape
    e = np.sum(v**2, axis=1)  # normalised squared error per sample
    total = float(np.sum(e))
    # Block length: a few correlation times of the residual energy, at least 2 s of data.
    dt = float(np.median(np.diff(t)))
    tau = n / max(effective_sample_size(np.mean(v, axis=1)), 1.0)
    block = int(max(2.0 / dt, 3 * tau, 10))
    if fundamental_hz and np.isfinite(fundamental_hz) and fundamental_hz > 0:
        # Blocks of at least one swing period keep the null's phase structure honest.
        block = max(block, int(round(1.0 / (fundamental_hz * dt))))
    block = min(block, max(n // 4, 1))

    out = {"significant": False}
    # Channels: share of the normalised squared error (no null needed for a share sum).
    ch = np.sum(v**2, axis=0)
    out["channels"] = {
        name: {"share": float(ch[k] / total), "nrms": float(np.sqrt(ch[k] / n))}
        for k, name in enumerate(channel_names)
    }

    def flag(shares, boot):
        # Upper quantile of the null distribution of the largest share (max statistic).
        q = np.quantile(boot, 1.0 - alpha)
        return [bool(s > q) for s in shares], float(q)

    # Time windows: share of the squared error in each window vs a stationary null.
    edges = np.linspace(0, n, n_windows + 1).astype(int)

    def window_shares(ee):
        tot = np.sum(ee)
        return np.array([np.sum(ee[a:b]) for a, b in zip(edges[:-1], edges[1:], strict=True)]) / tot

    shares = window_shares(e)
    boot = _block_bootstrap_max(
        e[:, None], lambda x: np.max(window_shares(x[:, 0])), n_boot, block, rng
    )
    flags, q = flag(shares, boot)
    flags = [f and s > materiality / n_windows for f, s in zip(flags, shares, strict=True)]
    out["time_windows"] = [
        {
            "t_start_s": float(t[a]),
            "t_end_s": float(t[b - 1]),
            "share": float(s),
            "significant": f,
        }
        for (a, b), s, f in zip(zip(edges[:-1], edges[1:], strict=True), shares, flags, strict=True)
    ]
    out["time_windows_null_max_share"] = q
    out["significant"] |= any(flags)

    # Frequency: residual power at the fundamental and its harmonics vs the power there
    # of block-bootstrapped residuals (which keep the spectrum below ~1/block only).
    out["frequency"] = []
    if fundamental_hz and np.isfinite(fundamental_hz) and fundamental_hz > 0:
        freqs = np.fft.rfftfreq(n, dt)
        width = 0.3 * fundamental_hz
        nyq = 0.5 / dt
        harmonics = [h for h in (1, 2, 3, 4) if h * fundamental_hz + width < nyq]

        def band_shares(x):
            spec = np.sum(np.abs(np.fft.rfft(x - x.mean(axis=0), axis=0)) ** 2, axis=1)
            tot = np.sum(spec[1:])
            return np.array(
                [np.sum(spec[np.abs(freqs - h * fundamental_hz) <= width]) / tot for h in harmonics]
            )

        shares = band_shares(v)
        # Null: a smooth (noise) spectrum puts about as much power per hertz in a harmonic
        # band as in the bands beside it; periodic structure makes a narrow peak. The
        # neighbours are the two bands of the same width just outside it.
        spec = np.sum(np.abs(np.fft.rfft(v - v.mean(axis=0), axis=0)) ** 2, axis=1)
        tot = np.sum(spec[1:])
        for h, s in zip(harmonics, shares, strict=True):
            fc = h * fundamental_hz
            inner = np.abs(freqs - fc) <= width
            side = (np.abs(freqs - fc) > width) & (np.abs(freqs - fc) <= 2 * width) & (freqs > 0)
            density = np.mean(spec[inner]) if np.any(inner) else 0.0
            side_density = np.mean(spec[side]) if np.any(side) else np.inf
            s0 = float(side_density * np.sum(inner) / tot)
            sig = bool(density > self_contrast * side_density and s > 0.1)
            out["frequency"].append(
                {
                    "f_hz": float(fc),
                    "harmonic": h,
                    "share": float(s),
                    "null_share": s0,
                    "significant": sig,
                }  # fmt: skip
            )
            out["significant"] |= sig

    # Narrow lines at any frequency: a forcing the model lacks (smooth noise has none).
    if fundamental_hz and np.isfinite(fundamental_hz) and fundamental_hz > 0:
        out["lines"] = _spectral_lines(v, dt, fundamental_hz, channel_names, alpha)
        out["significant"] |= any(c["significant"] for c in out["lines"])

    # Phase plane: squared error by oscillation phase sector and amplitude band.
    out["phase_plane"] = {}
    if angle is not None and rate is not None and fundamental_hz:
        w = 2 * np.pi * fundamental_hz
        phase = np.arctan2(-np.asarray(rate) / w, np.asarray(angle))
        amp = np.hypot(angle, np.asarray(rate) / w)
        sector = np.floor((phase + np.pi) / (2 * np.pi) * 8).astype(int) % 8
        qs = np.quantile(amp, [0, 1 / 3, 2 / 3, 1])
        band = np.clip(np.searchsorted(qs[1:-1], amp, side="right"), 0, 2)

        def bin_shares(x, labels, nb):
            ee = np.sum(x**2, axis=1)
            tot = np.sum(ee)
            return np.array([np.sum(ee[labels == b]) / tot for b in range(nb)])

        for key, labels, nb in (("phase_sectors", sector, 8), ("amplitude_bands", band, 3)):
            sh = bin_shares(v, labels, nb)
            counts = np.array([np.mean(labels == b) for b in range(nb)])
            # Null: residual rows resampled in blocks, labels kept: shares follow counts.
            boot = _block_bootstrap_max(
                v, lambda x, lab=labels, m=nb, c=counts: np.max(bin_shares(x, lab, m) - c),
                n_boot, block, rng,
            )  # fmt: skip
            q = np.quantile(boot, 1.0 - alpha)
            flags = [
                bool(s - c > q and s > materiality * c) for s, c in zip(sh, counts, strict=True)
            ]
            out["phase_plane"][key] = [
                {"bin": b, "share": float(s), "expected_share": float(c), "significant": f}
                for b, (s, c, f) in enumerate(zip(sh, counts, flags, strict=True))
            ]
            out["significant"] |= any(flags)
        out["phase_plane"]["amplitude_band_edges_rad"] = [float(x) for x in qs]
    if extra_bands:
        out["bands"] = {}
        ee = e
        for name, mask in extra_bands.items():
            out["bands"][name] = {
                "share": float(np.sum(ee[mask]) / total),
                "fraction": float(np.mean(mask)),
            }
    return out


def _swing_share(angle, dt, f_hz, harmonics=4) -> float:
    """How much the swing itself holds at ``f_hz`` or the subharmonics ``f_hz / h``: the
    largest Hann periodogram ordinate of the angle there (nearest bin), over its peak."""
    x = np.asarray(angle, dtype=float)
    n = x.size
    p = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n))) ** 2
    df = 1.0 / (n * dt)
    bins = [int(round(f_hz / (h * df))) for h in range(1, harmonics + 1)]
    return float(max(p[b] for b in bins if 0 < b < p.size) / np.max(p[1:]))


def _spectral_lines(v, dt, fundamental_hz, channel_names, alpha, min_share=0.1):
    """The strongest narrow line of each channel's residual spectrum.

    A Hann-windowed periodogram ordinate over the median of its neighbours (half a swing
    frequency either side, the line's own bins left out) is about exponential with mean
    1/ln 2 for a smooth noise spectrum; the threshold ln(m / alpha) over the m ordinates
    of all channels would bound the family-wise false-line rate by alpha if the ordinates
    were independent. They are not quite (the window couples neighbours, and colored
    noise is not flat over a neighbourhood), so a line must also hold ``min_share`` of the
    channel's residual power (its bins +/- 2): a line that matters, not a ripple.
    Only ordinates with the full neighbourhood on both sides are tested: over a one-sided
    one, a sloped (red) residual spectrum biases the ratio up (on a 120-s record without
    any effect, the lowest bins had passed as "lines" in 2 flights out of 10).
    """
    n = v.shape[0]
    freqs = np.fft.rfftfreq(n, dt)
    df = freqs[1] - freqs[0]
    spec = np.abs(np.fft.rfft((v - v.mean(axis=0)) * np.hanning(n)[:, None], axis=0)) ** 2
    half = max(int(round(0.5 * fundamental_hz / df)), 8)
    lo = max(int(round(0.5 * fundamental_hz / df)), half + 3)
    idx = np.arange(lo, freqs.size - half - 3)
    threshold = math.log(idx.size * v.shape[1] / alpha)
    out = []
    for k, name in enumerate(channel_names):
        p = spec[:, k]
        ratios = np.empty(idx.size)
        for j, i in enumerate(idx):
            a, b = max(1, i - half), min(freqs.size, i + half + 1)
            neigh = np.concatenate([p[a : max(a, i - 2)], p[min(b, i + 3) : b]])
            ratios[j] = p[i] * math.log(2.0) / max(np.median(neigh), 1e-300)
        j = int(np.argmax(ratios))
        i = idx[j]
        share = float(np.sum(p[i - 2 : i + 3]) / max(np.sum(p[1:]), 1e-300))
        out.append(
            {"channel": name, "f_hz": float(freqs[i]), "ratio": float(ratios[j]),
             "threshold": threshold, "share": share,
             "significant": bool(ratios[j] > threshold and share > min_share)}
        )  # fmt: skip
    return out


# --------------------------------------------------------------------------- results
@dataclass
class CandidateResult:
    """One candidate's fit and scores."""

    effect: str
    parameters: dict
    delta_bic: float
    gap_train: float
    gap_holdout: float
    shrink_train_pct: float
    shrink_holdout_pct: float
    channel_gaps_holdout: list
    converged: bool
    supported: bool = False
    message: str = ""
    holdout_fit: np.ndarray | None = field(default=None, repr=False)
    delta_bic_holdout: float = math.nan
    train_residuals: np.ndarray | None = field(default=None, repr=False)
    #: Holdout gap with the extras re-fitted on the holdout charged, and with a prior
    #: its chi-square change folded in (ranking key; module notes).
    holdout_score: float = math.nan
    #: Change of the prior's chi-square against the baseline (0 without a prior).
    delta_chi2_prior: float = 0.0
    #: Shared parameters against the prior, in prior standard deviations.
    prior_z: dict = field(default_factory=dict)

    def to_dict(self):
        return {
            "effect": self.effect,
            "delta_bic": _num(self.delta_bic),
            "delta_bic_holdout": _num(self.delta_bic_holdout),
            "delta_chi2_prior": _num(self.delta_chi2_prior),
            "shrink_train_pct": _num(self.shrink_train_pct),
            "shrink_holdout_pct": _num(self.shrink_holdout_pct),
            "parameters": {k: _num(v) for k, v in self.parameters.items()},
            "gap_train": _num(self.gap_train),
            "gap_holdout": _num(self.gap_holdout),
            "channel_gaps_holdout": [_num(x) for x in self.channel_gaps_holdout],
            "supported": bool(self.supported),
            "converged": bool(self.converged),
        }


def _num(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


@dataclass
class DiagnosisResult:
    """Verdict, ranking, localisation and shrinkage of one diagnosis run."""

    family: str
    baseline: dict
    localisation: dict
    ranking: list
    verdict: dict
    holdout_overlay: dict = field(default_factory=dict, repr=False)
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """The cli.md ``diagnose`` JSON."""
        return {
            "family": self.family,
            "baseline": self.baseline,
            "localisation": self.localisation,
            "ranking": [c.to_dict() for c in self.ranking],
            "verdict": self.verdict,
            "notes": list(self.notes),
        }

    def __repr__(self):
        v = self.verdict
        return (
            f"DiagnosisResult(verdict={v['effect']!r}, confidence={v['confidence']}, "
            f"gap {v['gap_before']:.4f} -> {v['gap_after']:.4f} on the holdout)"
        )

    def plot(self, fig=None):
        """Residual map by time window, ranking with shrinkage bars, holdout overlay."""
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(11, 7))
        axes = fig.subplots(2, 2)
        ax = axes[0, 0]
        tw = self.localisation.get("time_windows", [])
        if tw:
            centers = [0.5 * (w["t_start_s"] + w["t_end_s"]) for w in tw]
            widths = [w["t_end_s"] - w["t_start_s"] for w in tw]
            colors = ["C3" if w["significant"] else "C0" for w in tw]
            ax.bar(centers, [w["share"] for w in tw], width=widths, color=colors, edgecolor="k")
            ax.axhline(1.0 / len(tw), color="k", ls=":", label="uniform share")
            ax.legend()
        ax.set_xlabel("time [s]")
        ax.set_ylabel("share of squared residual")
        ax.set_title("where: residual by time window (red: significant)")
        ax = axes[0, 1]
        fr = self.localisation.get("frequency", [])
        if fr:
            ax.bar([f"{f['harmonic']}f" for f in fr], [f["share"] for f in fr],
                   color=["C3" if f["significant"] else "C0" for f in fr])  # fmt: skip
            ax.plot([f"{f['harmonic']}f" for f in fr], [f["null_share"] for f in fr], "k_", ms=20,
                    label="noise null")  # fmt: skip
            ax.legend()
        ax.set_ylabel("share of residual power")
        ax.set_title("where: residual at the swing harmonics")
        ax = axes[1, 0]
        names = [c.effect for c in self.ranking]
        vals = [
            c.shrink_holdout_pct if math.isfinite(c.shrink_holdout_pct) else 0 for c in self.ranking
        ]
        ax.barh(
            names[::-1],
            vals[::-1],
            color=["C2" if c.supported else "0.6" for c in self.ranking[::-1]],
        )
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("holdout gap shrinkage [%]")
        ax.set_title(f"which: verdict {self.verdict['effect']}")
        ax = axes[1, 1]
        ov = self.holdout_overlay
        if ov:
            ax.plot(ov["time_s"], ov["measured"], color="0.5", lw=0.8, label="holdout data")
            ax.plot(ov["time_s"], ov["baseline"], color="C0", lw=1, label="baseline")
            if ov.get("after") is not None:
                ax.plot(
                    ov["time_s"],
                    ov["after"],
                    color="C3",
                    lw=1,
                    label=f"with {self.verdict['effect']}",
                )
            ax.set_ylabel(ov.get("label", "output"))
            ax.legend(loc="upper right", fontsize=8)
        ax.set_xlabel("time [s]")
        ax.set_title("how far: holdout before/after")
        fig.tight_layout()
        return fig


class GapDiagnosis:
    """Sim-to-real gap diagnosis for a model family (scikit-learn style: fit, then read).

    Parameters
    ----------
    family : ModelFamily
    effects : sequence of str, optional
        Candidates to try (default the family's whole library).
    bic_threshold : float
        Evidence needed for a candidate: Delta BIC below minus this value (10 is
        "very strong" on Kass and Raftery's scale).
    min_shrink_pct : float
        Holdout gap shrinkage a supported candidate must reach, %.
    tie_tolerance : float
        Candidates whose holdout gap after lies within this fraction of the best one's
        are reported as indistinguishable from it.
    alpha : float
        Significance level of the localisation.
    warmup_periods : float
        The baseline is first fitted on this many periods at the start of each record,
        then on horizons doubling from there, then on the whole record.
    dominant_line_share : float
        A significant spectral line holding more than this share of a channel's residual
        power after the best supported candidate turns the verdict into ``unexplained``
        (the candidate closes part of the gap, not its cause).
    candidate_max_iterations : int
        Iteration limit of every candidate fit (the baseline keeps the family's limit);
        a candidate that has not converged by then is scored where it stands.
    prior : mapping, optional
        ``{name: (mean, sd)}``: Gaussian prior knowledge of shared baseline parameters
        (an aerodynamic database), used in every training fit (maximum a posteriori)
        and in the evidence (module notes, "Prior knowledge").
    progress : callable, optional
        ``progress(message)`` for long runs.
    estimator_settings : dict, optional
        Passed to the output-error estimator.
    """

    def __init__(
        self,
        family: ModelFamily,
        effects=None,
        *,
        bic_threshold: float = 10.0,
        min_shrink_pct: float = 5.0,
        tie_tolerance: float = 0.02,
        alpha: float = 0.01,
        warmup_periods: float = 1.5,
        dominant_line_share: float = 0.5,
        candidate_max_iterations: int = 20,
        prior=None,
        progress=None,
        estimator_settings=None,
    ):
        self.family = family
        self.effects = list(family.candidates) if effects is None else list(effects)
        unknown = [e for e in self.effects if e not in family.candidates]
        if unknown:
            raise ValueError(f"effects: unknown effect {unknown[0]!r} for the {family.name} family")
        self.bic_threshold = float(bic_threshold)
        self.min_shrink_pct = float(min_shrink_pct)
        self.tie_tolerance = float(tie_tolerance)
        self.alpha = float(alpha)
        self.warmup_periods = float(warmup_periods)
        self.dominant_line_share = float(dominant_line_share)
        self.candidate_max_iterations = int(candidate_max_iterations)
        self.prior = dict(prior or {})
        self.progress = progress or (lambda message: None)
        self.estimator_settings = dict(estimator_settings or {})
        self.result_: DiagnosisResult | None = None

    # ---------------------------------------------------------------- pieces
    def _fit(self, records, effect=None, fixed=None, start=None):
        prob = self.family.problem(records, effect=effect, fixed=fixed)
        settings = {**self.family.estimator_settings, **self.estimator_settings}
        if self.prior and fixed is None:
            settings["prior"] = {k: v for k, v in self.prior.items() if k in prob.names}
        if effect is not None:
            # Screening a candidate: a fit still creeping after this many iterations has
            # shown what it can do (a vertical wind chasing another effect's drift).
            limit = settings.get("max_iterations", self.candidate_max_iterations)
            settings["max_iterations"] = min(limit, self.candidate_max_iterations)
        res = prob.fit(start=start, **settings)
        return prob, res

    def _fit_from(self, records, start):
        """Fit from ``start``; from the family's own start values if that one fails."""
        try:
            return self._fit(records, start=start)
        except (ValueError, FloatingPointError):
            if start is None:
                raise
            return self._fit(records)

    def _score_holdout(self, holdout, shared, start=None):
        prob, res = self._fit(holdout, effect=shared["__effect__"], fixed=shared, start=start)
        return prob, res, gap(prob.z, res.y_fit, prob.slices)

    def _warm_start(
        self, records, fixed=None, effect=None, start=None, with_score=False, max_periods=None
    ):
        """Fit a growing horizon first: a self-excited oscillation fitted over a long record
        from a guessed phase and frequency can lock onto the wrong cycle (phase slip).

        The first horizon is ``warmup_periods`` periods at the start of each record (short
        enough that a 15 % frequency error costs less than half a cycle of phase); each
        next horizon doubles it, warm-started from the last, until it covers two thirds
        of the longest record (or exceeds ``max_periods`` periods). Returns the last start
        values (``start`` for short records), with ``with_score`` also the last fit's
        concentrated likelihood sum_k ln(mse_k).
        """
        t, angle, _ = self.family.oscillation(records[0])
        f0 = dominant_frequency_fft(t, angle, zero_pad=8)
        score = math.inf
        if not (np.isfinite(f0) and f0 > 0):
            return (start, score) if with_score else start
        if fixed:
            effect = fixed["__effect__"]
        longest = max(r.duration_s for r in records)
        horizon = self.warmup_periods / f0
        if max_periods is not None:
            longest = min(longest, 1.5 * max_periods / f0)
        while 1.5 * horizon < longest:
            short = [
                r.window(r.time_s[0], r.time_s[0] + horizon, min_periods=1.0)
                if r.duration_s > 1.5 * horizon
                else r
                for r in records
            ]
            try:
                prob, res = self._fit(short, effect=effect, fixed=fixed, start=start)
            except (ValueError, FloatingPointError):
                # A start that a longer horizon cannot integrate: keep the last good one
                # (its score, from a shorter horizon, does not compare with the others').
                score = math.inf
                break
            start = dict(zip(prob.names, res.parameters, strict=True))
            score = _log_mse(res.residuals)
            horizon *= 2.0
        return (start, score) if with_score else start

    def fit(self, train: Sequence, holdout: Sequence) -> DiagnosisResult:
        """Diagnose ``train`` records, scoring on ``holdout`` records."""
        train, holdout = list(train), list(holdout)
        if not train or not holdout:
            raise ValueError("diagnose: needs at least one training and one holdout record")
        self.family.check_records(train, holdout)
        fam = self.family
        if self.prior:
            shared_names = [n for n in fam.problem(train).names if "@" not in n]
            for name in self.prior:
                if name not in shared_names:
                    raise ValueError(
                        f"prior: {name!r} is not a shared parameter of the {fam.name} "
                        f"baseline ({', '.join(shared_names)})"
                    )
        self.progress("fitting the baseline")
        bprob, bres = self._fit_from(train, self._warm_start(train))
        base_shared = bprob.decode(bres.parameters)
        base_shared["__effect__"] = None
        base_prior_z = self._prior_z(base_shared)
        gap_train0 = gap(bprob.z, bres.y_fit, bprob.slices)
        hold_start = self._warm_start(holdout, fixed=base_shared)
        try:
            hprob0, hres0, gap_hold0 = self._score_holdout(holdout, base_shared, start=hold_start)
        except (ValueError, FloatingPointError):
            hprob0, hres0, gap_hold0 = self._score_holdout(holdout, base_shared)
        # Candidates start from the baseline optimum (their extras at the "off" value), so
        # each fit is a short refinement and cannot fall into a far local minimum.
        warm_train = dict(zip(bprob.names, bres.parameters, strict=True))
        warm_hold = dict(zip(hprob0.names, hres0.parameters, strict=True))
        n_eff = channel_effective_sizes(bres.residuals)

        self.progress("localising the residual")
        loc = self._localise(train, bprob, bres)
        loc.update(
            fam.localisation_extras(
                {"train": (train, bprob, bres), "holdout": (holdout, hprob0, hres0)}
            )
        )

        def candidate_fit(effect, members):
            start = dict(warm_train)
            for member in members:
                start.update(fam.candidate_start(member, train, bprob, bres))
            grids = [fam.candidates[m].start_grid for m in members if fam.candidates[m].start_grid]
            if grids:
                # Extras that move the swing frequency (a lag) cannot be reached from the
                # baseline by a fit over the whole record: each alternative start is
                # carried along the first horizons (6 periods), and the best one grows on.
                trials = [start] + [{**start, **g} for grid in grids for g in grid]
                best, best_score = start, math.inf
                for trial in trials:
                    grown, score = self._warm_start(
                        train, effect=effect, start=trial, with_score=True,
                        max_periods=4 * self.warmup_periods,
                    )  # fmt: skip
                    if grown is not None and np.isfinite(score) and score < best_score:
                        best, best_score = grown, score
                start = self._warm_start(train, effect=effect, start=best)
            return self._fit(train, effect=effect, start=start)

        def evaluate(effect):
            members = effect.split("+")
            try:
                cprob, cres = candidate_fit(effect, members)
                shared = cprob.decode(cres.parameters)
                shared["__effect__"] = effect
                hstart = dict(warm_hold)
                for member in members:
                    hstart.update(fam.candidate_start(member, holdout, hprob0, hres0))
                if any(fam.candidates[m].start_grid for m in members):
                    # A candidate that moves the swing frequency slips a cycle on the
                    # holdout from the baseline's initial state: grow the horizon there too.
                    hstart = self._warm_start(holdout, fixed=shared, start=hstart)
                hprob, hres, gap_hold = self._score_holdout(holdout, shared, start=hstart)
            except (ValueError, FloatingPointError) as exc:
                return CandidateResult(
                    effect,
                    {},
                    math.inf,
                    math.nan,
                    math.nan,
                    math.nan,
                    math.nan,
                    [],
                    False,
                    message=str(exc),
                )  # fmt: skip
            gap_tr = gap(cprob.z, cres.y_fit, cprob.slices)
            k_hold = len(hprob.names) - len(hprob0.names)
            n_hold = channel_effective_sizes(hres.residuals)
            names = {k for m in members for k in fam.candidates[m].shared}
            extra = {k: v for k, v in shared.items() if k in names}
            d_chi2 = cres.prior_chi2 - bres.prior_chi2
            return CandidateResult(
                effect=effect,
                parameters=extra,
                delta_bic=d_chi2
                + delta_bic(cres.residuals, bres.residuals, len(cprob.names) - len(bprob.names)),
                gap_train=gap_tr,
                gap_holdout=gap_hold,
                shrink_train_pct=100.0 * (1.0 - gap_tr / gap_train0),
                shrink_holdout_pct=100.0 * (1.0 - gap_hold / gap_hold0),
                channel_gaps_holdout=list(channel_gaps(hprob.z, hres.y_fit, hprob.slices)),
                converged=bool(cres.converged),
                message=cres.message,
                holdout_fit=hres.y_fit[hprob.slices[0], 0],
                delta_bic_holdout=delta_bic(hres.residuals, hres0.residuals, k_hold, n_hold),
                train_residuals=cres.residuals,
                holdout_score=_holdout_score(gap_hold, n_hold, k_hold, d_chi2),
                delta_chi2_prior=d_chi2,
                prior_z=self._prior_z(shared),
            )

        def mark(results):
            # Training evidence, holdout shrinkage, and the holdout's own information
            # criterion: per-record extras are re-fitted on the holdout, so its free-run
            # error alone would favour the most flexible candidate. With a prior, a
            # candidate may instead be carried by the prior alone (it reconciles the
            # parameters with it) if the holdout does not object.
            for c in results:
                by_data = c.shrink_holdout_pct > self.min_shrink_pct and c.delta_bic_holdout < 0
                by_prior = (
                    c.delta_chi2_prior < -self.bic_threshold
                    and c.shrink_holdout_pct > -self.min_shrink_pct
                    and c.delta_bic_holdout + c.delta_chi2_prior < 0.0
                )
                c.supported = bool(c.delta_bic < -self.bic_threshold and (by_data or by_prior))

        ranking = []
        for i, effect in enumerate(self.effects):
            self.progress(f"candidate {i + 1}/{len(self.effects)}: {effect}")
            ranking.append(evaluate(effect))
        mark(ranking)
        if fam.combinations and not any(c.supported for c in ranking):
            backed = {c.effect for c in ranking if c.delta_bic < -self.bic_threshold}
            pairs = [(a, b) for a, b in itertools.combinations(self.effects, 2) if {a, b} & backed]
            for i, (a, b) in enumerate(pairs):
                self.progress(f"pair {i + 1}/{len(pairs)}: {a}+{b}")
                ranking.append(evaluate(f"{a}+{b}"))
            mark(ranking)
        ranking.sort(key=lambda c: (not c.supported, np.nan_to_num(c.holdout_score, nan=math.inf)))

        verdict, notes = self._verdict(ranking, gap_hold0, loc, train, bprob, bres, base_prior_z)
        overlay = self._overlay(holdout, hprob0, hres0, ranking, verdict)
        result = DiagnosisResult(
            family=fam.name,
            baseline={
                "gap_train": gap_train0,
                "gap_holdout": gap_hold0,
                "channel_gaps_train": list(channel_gaps(bprob.z, bres.y_fit, bprob.slices)),
                "channel_gaps_holdout": list(channel_gaps(hprob0.z, hres0.y_fit, hprob0.slices)),
                "parameters": {k: v for k, v in base_shared.items() if k != "__effect__"},
                "converged": bool(bres.converged),
                "prior_chi2": float(bres.prior_chi2),
                "prior_z": base_prior_z,
                "n_effective": [float(x) for x in n_eff],
            },
            localisation=loc,
            ranking=ranking,
            verdict=verdict,
            holdout_overlay=overlay,
            notes=notes,
        )
        self.result_ = result
        return result

    def _prior_z(self, shared) -> dict:
        """Shared parameters against the prior, in prior standard deviations."""
        return {k: (shared[k] - m) / sd for k, (m, sd) in self.prior.items() if k in shared}

    def _records(self, train, bprob):
        """Per training record: rows, time, oscillation, its frequency and channel scales."""
        for i, sl in enumerate(bprob.slices):
            t, angle, rate = self.family.oscillation(train[i])
            f0 = dominant_frequency_fft(t, angle, zero_pad=8)
            yield i, sl, t, angle, rate, f0, bprob.z[sl].std(axis=0) + 1e-300

    def _remaining_lines(self, train, bprob, residuals):
        """Significant spectral lines left in a fit's training residual (all records),
        away from the swing's own frequencies (a fit's error at the swing frequency and
        its harmonics is a form error of the candidate, not a forcing it lacks)."""
        found = []
        for _, sl, t, angle, _, f0, scale in self._records(train, bprob):
            if not (np.isfinite(f0) and f0 > 0):
                continue
            dt = float(np.median(np.diff(t)))
            v = residuals[sl] / scale[None, :]
            for ln in _spectral_lines(v, dt, f0, self.family.output_names, self.alpha):
                # The swing holds >= 10 % of its peak power there: the swing's own line.
                if ln["significant"] and _swing_share(angle, dt, ln["f_hz"]) < 0.1:
                    found.append(ln)
        return found

    def _localise(self, train, bprob, bres):
        locs = []
        for i, sl, t, angle, rate, f0, scale in self._records(train, bprob):
            locs.append(
                localise(
                    t, bres.residuals[sl], self.family.output_names, scale,
                    angle=angle, rate=rate, fundamental_hz=f0, alpha=self.alpha,
                    extra_bands=self.family.extra_bands(train[i]),
                )
            )  # fmt: skip
        loc = locs[0] if len(locs) == 1 else {"records": locs, **locs[0]}
        loc["significant"] = any(lc["significant"] for lc in locs)
        return loc

    def _verdict(self, ranking, gap_hold0, loc, train, bprob, bres, base_prior_z=None):
        notes = []
        supported = [c for c in ranking if c.supported]
        partial = False
        if supported and supported[0].train_residuals is not None:
            # A narrow line that dominates a channel of the best candidate's residual is a
            # forcing it does not model: the candidate explains part of the gap, not its
            # cause. (The right candidate leaves noise plus its own form error, spread over
            # the swing harmonics: lines, when left, hold a minority of the residual.)
            left = self._remaining_lines(train, bprob, supported[0].train_residuals)
            left = [ln for ln in left if ln["share"] > self.dominant_line_share]
            if left:
                ln = max(left, key=lambda x: x["share"])
                notes.append(
                    f"{supported[0].effect} closes {supported[0].shrink_holdout_pct:.1f} % of "
                    f"the holdout gap but leaves a line at {ln['f_hz']:.3f} Hz in "
                    f"{ln['channel']} ({100 * ln['share']:.0f} % of its residual power)"
                )
                supported, partial = [], True
        if supported:
            best = supported[0]
            ties = [
                c.effect
                for c in supported[1:]
                if c.holdout_score <= best.holdout_score * (1.0 + self.tie_tolerance)
            ]
            margin = (
                (supported[1].holdout_score - best.holdout_score) / best.holdout_score
                if len(supported) > 1
                else math.inf
            )
            confidence = "high" if not ties and margin > 0.1 else ("medium" if not ties else "low")
            if best.delta_chi2_prior < -self.bic_threshold:
                moved = ", ".join(
                    f"{k} {base_z:+.1f} -> {best.prior_z[k]:+.1f} sd"
                    for k, base_z in (base_prior_z or {}).items()
                    if k in best.prior_z and abs(base_z - best.prior_z[k]) >= 1.0
                )
                notes.append(
                    f"{best.effect} reconciles the identified parameters with the prior "
                    f"(chi-square {best.delta_chi2_prior:+.1f}: {moved or 'small moves'})"
                    + (
                        f"; the holdout gap barely changes ({best.shrink_holdout_pct:.1f} %): "
                        "on these records the baseline's own parameters absorb the effect"
                        if best.shrink_holdout_pct <= self.min_shrink_pct
                        else ""
                    )
                )
                if best.shrink_holdout_pct <= self.min_shrink_pct and confidence == "high":
                    confidence = "medium"  # the holdout does not confirm it, only allows it
            verdict = {
                "effect": best.effect,
                "confidence": confidence,
                "indistinguishable_from": ties,
                "gap_before": gap_hold0,
                "gap_after": best.gap_holdout,
                "shrink_holdout_pct": best.shrink_holdout_pct,
                "delta_bic": best.delta_bic,
                "delta_chi2_prior": best.delta_chi2_prior,
            }
            if "+" in best.effect:
                # Lead with the member that does better alone on the holdout.
                alone = {c.effect: c for c in ranking if "+" not in c.effect}
                members = sorted(
                    best.effect.split("+"),
                    key=lambda m: np.nan_to_num(alone[m].gap_holdout, nan=math.inf),
                )
                verdict["effect"] = members[0]
                verdict["combined_with"] = members[1:]
                verdict["confidence"] = "low" if confidence == "low" else "medium"
                notes.append(
                    f"no single candidate closes the gap; {members[0]} together with "
                    f"{' and '.join(members[1:])} does (holdout gap {gap_hold0:.4g} -> "
                    f"{best.gap_holdout:.4g}); alone: "
                    + ", ".join(f"{m} {alone[m].gap_holdout:.4g}" for m in members)
                )
            return verdict, notes
        if partial or loc.get("significant"):
            effect = "unexplained"
            notes.append("significant residual structure that no candidate closes")
            recs = loc.get("records", [loc])
            lines = [ln for lc in recs for ln in lc.get("lines", []) if ln["significant"]]
            if lines:
                ln = max(lines, key=lambda x: x["share"])
                notes.append(
                    f"narrow line at {ln['f_hz']:.3f} Hz in {ln['channel']} "
                    f"({100 * ln['share']:.0f} % of its residual power)"
                )
            try:
                notes.extend(self.family.suggest_terms(train, bres))
            except (ValueError, np.linalg.LinAlgError) as exc:
                notes.append(f"no term suggestion ({exc})")
        else:
            effect = "none"
            notes.append("baseline residual within the noise null; no candidate supported")
        return (
            {
                "effect": effect,
                "confidence": "medium",
                "indistinguishable_from": [],
                "gap_before": gap_hold0,
                "gap_after": gap_hold0,
                "shrink_holdout_pct": 0.0,
                "delta_bic": 0.0,
                "delta_chi2_prior": 0.0,
            },
            notes,
        )

    def _overlay(self, holdout, hprob0, hres0, ranking, verdict):
        """First output of the first holdout record: data, baseline, and with the verdict."""
        sl = hprob0.slices[0]
        t, _, _ = self.family.oscillation(holdout[0])
        after = next((c.holdout_fit for c in ranking if c.effect == verdict["effect"]), None)
        return {
            "time_s": t,
            "measured": hprob0.z[sl, 0],
            "baseline": hres0.y_fit[sl, 0],
            "after": after,
            "label": self.family.output_names[0],
        }
