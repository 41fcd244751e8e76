"""What an effect leaves once the baseline is re-identified: a sealed case against its twin.

A case's *twin* is the same flight without the effect: the same vehicle, winds, initial
states and noise (the truth simulator draws each effect's realisation from a stream of
its own, :mod:`.truth`), made by ``make_case("none", 0, seed, design=...)``. The
diagnosis' baseline is fitted on both, with the same options the benchmark gives the
diagnosis. The ratio of the two holdout gaps is the effect's footprint in the residual:
near 1 the re-identified parameters absorb the effect, and no test on that residual can
see it (docs/diagnosis.md, "What one flight cannot tell apart"); with a prior, the
change of the baseline's prior chi-square is what remains of it.

``scripts/twin_gaps.py`` runs it over the cases of a benchmark's results folder.
"""

from __future__ import annotations

from ..diagnosis import diagnose
from .bench import case_options
from .cases import make_case

__all__ = ["twin_gaps"]


def twin_gaps(case, duration_s: float = 300.0, prior="population") -> dict:
    """The baseline's gaps on a sealed case and on its no-effect twin.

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
        ``gap_holdout`` and ``twin_gap_holdout`` (the baseline's holdout gaps),
        ``gap_ratio`` (their ratio), ``channel_gaps_train`` and
        ``twin_channel_gaps_train`` (per channel, the training residual's rms over the
        channel's standard deviation), ``prior_chi2`` and ``twin_prior_chi2`` (the
        baseline's parameters against the prior; 0 without one).

    Examples
    --------
    >>> from pendctl.gapbench.bench import BenchCase
    >>> found = twin_gaps(BenchCase("none", 0.0, 7), duration_s=60.0, prior=None)
    >>> found["gap_ratio"]  # a no-effect case is its own twin
    1.0
    """
    out = {}
    for label, effect, magnitude in (("", case.effect, case.magnitude), ("twin_", None, 0.0)):
        sealed = make_case(effect, magnitude, case.seed, duration_s, duration_s,
                           design=case.design)  # fmt: skip
        options = case_options(case, sealed, {"prior": prior})
        base = diagnose(sealed.train, sealed.holdout, effects=[], **options)
        out[f"{label}gap_holdout"] = float(base.verdict["gap_before"])
        out[f"{label}channel_gaps_train"] = [float(g) for g in base.baseline["channel_gaps_train"]]
        z = base.baseline.get("prior_z") or {}
        out[f"{label}prior_chi2"] = float(sum(v * v for v in z.values()))
    out["gap_ratio"] = out["gap_holdout"] / out["twin_gap_holdout"]
    return out
