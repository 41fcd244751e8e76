"""What an effect leaves once the baseline is re-identified: a sealed case against its twin.

A case's *twin* is the same flight without the effect: the same vehicle, winds, initial
states and noise (the truth simulator draws each effect's realisation from a stream of
its own, :mod:`.truth`), made by ``make_case("none", 0, seed, design=...)``. The
diagnosis' baseline is fitted on both, with the options the benchmark gives the
diagnosis. On a no-effect flight the baseline leaves the sensor noise, so whatever the
case's training residual holds beyond its twin's is the part of the effect that the
re-identified parameters do not absorb.

Its size is stated as a signal-to-noise ratio: the excess residual power of channel k,
``e_k = rms_k^2 / rms_twin_k^2 - 1``, times the twin residual's effective number of
independent samples ``n_k`` is the squared ratio of the left-over signal's energy to the
noise's, the detection SNR of a filter matched to it (exact for white noise; ``n_k``
makes coloured noise white-equivalent). ``footprint_snr = sqrt(sum_k n_k max(e_k, 0))``
is then what the best test knowing the effect's exact form could reach: below a few, no
test on the residual can name the effect (docs/diagnosis.md, "What one flight cannot
tell apart"). With a prior, the change of the baseline's prior chi-square is the other
trace an absorbed effect leaves.

``scripts/twin_gaps.py`` runs it over the cases of a benchmark's results folder.
"""

from __future__ import annotations

import math

import numpy as np

from ..diagnosis import diagnose
from .bench import case_options
from .cases import make_case

__all__ = ["twin_gaps"]


def twin_gaps(case, duration_s: float = 300.0, prior="population") -> dict:
    """The baseline's residual on a sealed case and on its no-effect twin.

    Parameters
    ----------
    case : BenchCase
        A case of :func:`~.bench.sealed_cases`.
    duration_s : float
        Length of each flight when the case's design does not set it, s.
    prior : {"population", None} or mapping
        As for :func:`~.bench.run_gapbench`.

    Returns
    -------
    dict
        For the case and (prefixed ``twin_``) its twin: ``gap_holdout`` (the baseline's
        holdout gap), ``channel_gaps_train`` (the training residual's rms over the
        channel's standard deviation), ``residual_rms_train`` (the same in the channel's
        units) and ``prior_chi2`` (0 without a prior); and ``n_effective_train`` (the
        twin residual's effective sample sizes), ``excess_power_train`` (``e_k`` of the
        module notes), ``footprint_snr`` and ``gap_ratio`` (the holdout gaps' ratio).

    Examples
    --------
    >>> from pendctl.gapbench.bench import BenchCase
    >>> found = twin_gaps(BenchCase("none", 0.0, 7), duration_s=60.0, prior=None)
    >>> found["gap_ratio"], found["footprint_snr"]  # a no-effect case is its own twin
    (1.0, 0.0)
    """
    out = {}
    for label, effect, magnitude in (("", case.effect, case.magnitude), ("twin_", None, 0.0)):
        sealed = make_case(effect, magnitude, case.seed, duration_s, duration_s,
                           design=case.design)  # fmt: skip
        options = case_options(case, sealed, {"prior": prior})
        result = diagnose(sealed.train, sealed.holdout, effects=[], **options)
        base, channels = result.baseline, list(result.localisation["channels"])
        gaps = np.asarray(base["channel_gaps_train"], dtype=float)
        data_sd = np.array([np.std(getattr(sealed.train, name)) for name in channels])
        out[f"{label}gap_holdout"] = float(base["gap_holdout"])
        out[f"{label}channel_gaps_train"] = gaps.tolist()
        out[f"{label}residual_rms_train"] = (gaps * data_sd).tolist()
        out[f"{label}prior_chi2"] = float(base["prior_chi2"])
        out[f"{label}n_effective"] = [float(n) for n in base["n_effective"]]
    rms, twin_rms = np.array(out["residual_rms_train"]), np.array(out["twin_residual_rms_train"])
    n_eff = np.array(out.pop("twin_n_effective"))
    out.pop("n_effective")
    excess = (rms / twin_rms) ** 2 - 1.0
    out["n_effective_train"] = n_eff.tolist()
    out["excess_power_train"] = excess.tolist()
    out["footprint_snr"] = math.sqrt(float(np.sum(n_eff * np.maximum(excess, 0.0))))
    out["gap_ratio"] = out["gap_holdout"] / out["twin_gap_holdout"]
    return out
