"""The model-generic sim-to-real gap diagnosis: where the gap lies, which effect, how far.

A *family* (:class:`~.family.ModelFamily`) supplies a baseline model for a list of records (each
with its own initial state) and a library of candidate effects, each an augmentation of
the baseline with a few parameters. The engine does the rest, the same way for every
family (the parachute of docs/effects.md, the laboratory pendulum, ...):

1. **Baseline**: the baseline is re-identified on the training records by output error
   (:class:`~pendctl.identification.OutputErrorEstimator`) and scored on the holdout records
   with the training parameters and each holdout's own initial state estimated.
2. **Where** (:func:`~.evidence.localise`): the training residual broken down by channel, time
   window, frequency (the fundamental of the oscillation and its harmonics) and
   oscillation phase/amplitude band, each share tested against a noise null made by
   circular block bootstrap of the residual itself, so only structure that a stationary
   noise of the same spectrum would rarely produce is flagged; and narrow spectral lines
   at any frequency (a periodic forcing the model lacks), against the smooth spectrum
   around them.
3. **Which**: each candidate is fitted jointly with the baseline parameters and initial
   states on the training records. Evidence: Delta BIC on the training fit, with the
   sample size replaced by the effective number of independent residuals of the
   candidate's own residual (:func:`~.evidence.delta_bic`; the residuals are colored, and counting
   every sample would call any wiggle significant), and on the holdout records (training
   parameters carried, initial states and per-record extras re-fitted) both the gap after
   the candidate is added and the same Delta BIC, which charges the re-fitted extras.
4. **How far**: gap before and after on training and holdout, per channel and overall.
5. **What to expect on new data**: the verdict's holdout shrinkage predicted from the
   training records alone, by time-split folds scored as the holdout is
   (:mod:`pendctl.diagnosis.prediction`), beside the realised one.

The gap measure is defined once, in :mod:`pendctl.diagnosis.evidence.measures`; the
family protocol in :mod:`pendctl.diagnosis.family`. With three or more records the
attribution is also cross-validated, each record held out in turn
(:mod:`pendctl.diagnosis.crossval`), and the training envelope (amplitude, altitude,
density) is tested for holdout structure outside it
(:mod:`pendctl.diagnosis.evidence.envelope`).

Verdict rules
-------------
A candidate is *supported* when its training Delta BIC is below ``-bic_threshold``, its
holdout shrinkage exceeds ``min_shrink_pct`` and its holdout Delta BIC is negative (a
vertical wind re-fitted on the holdout flight shrinks any gap a little; it has to earn its
knots there as well). Supported candidates are ranked by their holdout gap, inflated by
sqrt(n / (n - k)) for the k extras re-fitted on the holdout (n the effective number of
independent residuals per channel); the best is the verdict. Supported candidates whose
inflated holdout gap is within ``tie_tolerance`` (relative) of the lowest are ties the
holdout cannot order: of these the verdict is the one with the lowest training Delta BIC,
and the others form the indistinguishable set reported beside it. With no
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

Pairs (families with ``combinations = True`` only; both families here): a pair ``a+b``
is fitted jointly (the extras of both members, with the baseline parameters and initial
states) and scored by the same rules. Pairs are tried

- when no single candidate is supported: the pairs in which at least one member alone is
  backed by the training data (Delta BIC below ``-bic_threshold``), best summed Delta BIC
  first, at most ``max_pairs``. Two effects present at once can each be compensated by
  the baseline's own parameters when added alone (a viscous coefficient that is a
  compromise between a constant and a quadratic loss); only the pair then closes the gap;
- when the best supported single candidate leaves structure that another candidate's
  output change takes up (a linearised score test of that change in its residual,
  :func:`~.evidence.discrimination.partner_score`, above ``bic_threshold``), or that the
  localisation flags as significant: that candidate with at most ``max_partners`` others.

A pair must also earn its second member: against each member supported alone, its
training Delta BIC (with the member as the baseline) is below ``-bic_threshold``, its
holdout gap more than ``min_shrink_pct`` below the member's and its holdout Delta BIC
against the member negative. A supported pair is ranked with the single candidates; as
the verdict, ``effect`` is the member that does better alone on the holdout,
``combined_with`` names the other, and the confidence is at most ``medium``. A pair can
also be named (``effects=["a+b"]``): exactly that pair is fitted.

Candidates sharing channels
---------------------------
Between the verdict's candidate and every other supported one not nested in it, the
result's ``discrimination`` holds what differs (the collinearity and channel shares of
their output changes, the per-channel residual reduction each achieves, the harmonic
amplitude ratio and phase of their changes, the reduction over the lower and upper swing
amplitudes) and whether the training or the holdout records separate them
(:mod:`~.evidence.discrimination`). When neither does, the verdict's ``indistinguishable``
lists the set, ``indistinguishable_reason`` says why, the confidence is ``low``, and the
lead is named by the ranking rule only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..core.oscillation import dominant_frequency_fft
from ..core.progress import AUTO, Progress, check_progress
from ..core.validation import is_finite_number
from ..identification.output_error import OutputErrorResult
from .crossval import cross_validation_note, leave_one_record_out
from .evidence import (
    channel_effective_sizes,
    channel_gaps,
    compare_candidates,
    delta_bic,
    gap,
    holdout_score,
    level_against_noise,
    local_amplitude,
    localise,
    log_mse,
    outside_axes,
    outside_axes_notes,
    outside_structure,
    records_envelope,
    spectral_lines,
    swing_share,
)
from .family import FitProblem, ModelFamily
from .pairs import indistinguishable, mark_pair, pair_verdict, pairs_to_try
from .prediction import from_training, predict_shrinkage
from .results import CandidateResult, DiagnosisResult

__all__ = ["GapDiagnosis"]


@dataclass
class _Baseline:
    """The re-identified baseline of one run: training fit and holdout score."""

    prob: FitProblem
    res: OutputErrorResult
    shared: dict
    prior_z: dict
    gap_train: float
    hold_prob: FitProblem
    hold_res: OutputErrorResult
    gap_holdout: float
    n_eff: np.ndarray

    @property
    def warm_train(self) -> dict:
        """The training optimum by name: every candidate's start."""
        return dict(zip(self.prob.names, self.res.parameters, strict=True))

    @property
    def warm_holdout(self) -> dict:
        return dict(zip(self.hold_prob.names, self.hold_res.parameters, strict=True))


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
        Supported candidates whose holdout score lies within this fraction of the lowest
        are ties: the verdict is the one with the lowest training Delta BIC, the others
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
    max_pairs : int
        At most this many pairs are tried when no single candidate is supported (those
        whose members have the best training Delta BIC alone).
    max_partners : int
        When the best supported candidate leaves structure in its residual, it is paired
        with at most this many others (those whose output change takes up most of it).
    indistinguishable_margin : float
        Separation margin of the evidence between two supported candidates
        (:mod:`~.evidence.discrimination`): below it on both sides they are reported as an
        indistinguishable set.
    prior : mapping, optional
        ``{name: (mean, sd)}``: Gaussian prior knowledge of shared baseline parameters
        (an aerodynamic database), used in every training fit (maximum a posteriori)
        and in the evidence (module notes, "Prior knowledge").
    progress : "auto", bool, None or callable
        A tqdm bar over the candidates on stderr: ``"auto"`` (default) when stderr is a
        terminal, True always, False or None never; or ``progress(message)``, called with
        one line per step instead (:mod:`pendctl.core.progress`).
    estimator_settings : dict, optional
        Passed to the output-error estimator.
    cross_validation : bool
        With three or more records, hold each out in turn and score the verdict's
        candidate on it (:mod:`~pendctl.diagnosis.crossval`).
    predict : {"verdict", "supported", None}
        Whose holdout shrinkage is predicted from the training records alone
        (:mod:`~pendctl.diagnosis.prediction`): the verdict's candidate (default), every
        supported candidate, or none.
    sensor_noise : mapping, optional
        ``{channel: noise standard deviation}`` in the channels' units, for some or all
        fitted channels: the sensors' noise figures. With them the baseline residual's
        level is tested too (:mod:`~.evidence.noise_level`): a channel whose residual is
        significantly above its figure is structure, so nothing supported then means
        ``unexplained``, not ``none``. Default: the level is not tested.
    noise_margin : float
        A channel's residual counts as above its noise figure only beyond this factor.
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
        max_pairs: int = 10,
        max_partners: int = 3,
        indistinguishable_margin: float = 2.0,
        prior=None,
        progress=AUTO,
        estimator_settings=None,
        cross_validation=True,
        predict="verdict",
        sensor_noise=None,
        noise_margin: float = 1.5,
    ):
        self.family = family
        self.effects = list(family.candidates) if effects is None else list(effects)
        for e in self.effects:
            _check_effect_name(e, family)
        self.bic_threshold = float(bic_threshold)
        self.min_shrink_pct = float(min_shrink_pct)
        self.tie_tolerance = float(tie_tolerance)
        self.alpha = float(alpha)
        self.warmup_periods = float(warmup_periods)
        self.dominant_line_share = float(dominant_line_share)
        self.candidate_max_iterations = int(candidate_max_iterations)
        self.max_pairs = int(max_pairs)
        self.max_partners = int(max_partners)
        self.indistinguishable_margin = float(indistinguishable_margin)
        self.prior = dict(prior or {})
        self.progress = check_progress(progress)
        self.estimator_settings = dict(estimator_settings or {})
        self.cross_validation = bool(cross_validation)
        if predict not in ("verdict", "supported", None):
            raise ValueError(f"predict: expected 'verdict', 'supported' or None, got {predict!r}")
        self.predict = predict
        self.sensor_noise = _check_sensor_noise(sensor_noise)
        self.noise_margin = float(noise_margin)
        if not (math.isfinite(self.noise_margin) and self.noise_margin >= 1.0):
            raise ValueError(f"noise_margin: expected a number >= 1, got {noise_margin!r}")
        self.result_: DiagnosisResult | None = None

    # ---------------------------------------------------------------- run
    def fit(self, train: Sequence, holdout: Sequence) -> DiagnosisResult:
        """Diagnose ``train`` records, scoring on ``holdout`` records."""
        train, holdout = list(train), list(holdout)
        if not train or not holdout:
            raise ValueError("diagnose: needs at least one training and one holdout record")
        train, holdout, prepared = self.family.prepare_records(train, holdout)
        self.family.check_records(train, holdout)
        n = len(self.effects)
        with Progress(n, desc="diagnose", unit="candidate", progress=self.progress) as bar:
            self.result_ = self._diagnose(train, holdout, bar, prepared)
        return self.result_

    def _diagnose(self, train, holdout, bar, prepared) -> DiagnosisResult:
        """:meth:`fit` once the records are checked; ``bar`` a :class:`Progress`,
        ``prepared`` the notes of the records' preparation."""
        # Every problem of the run shares the numerical settings of all its records.
        context = train + holdout
        self._check_prior(train, context)
        self._check_noise_channels(getattr(self.family, "output_names", ()))
        bar.status("baseline", "fitting the baseline")
        base = self._fit_baseline(train, holdout, context)
        bar.status("localisation", "localising the residual")
        loc = self._localise(train, base.prob, base.res.residuals)
        if self.sensor_noise:
            loc.update(self._noise_level(base.prob, base.res.residuals))
        loc.update(
            self.family.localisation_extras(
                {"train": (train, base.prob, base.res),
                 "holdout": (holdout, base.hold_prob, base.hold_res)}
            )
        )  # fmt: skip
        ranking = self._rank(train, holdout, base, context, bar)
        bar.status("verdict")
        verdict, notes = self._verdict(ranking, base, loc, train)
        discrimination = self._discriminate(ranking, verdict, train, base)
        notes.extend(indistinguishable(verdict, discrimination))
        env = self._envelope(train, holdout, base, ranking, verdict)
        axes = [k for k in ("", "_altitude_ft", "_rho_slug_ft3")
                if env.get(f"holdout_outside{k}", {}).get("significant")]  # fmt: skip
        verdict["outside_training_envelope"] = bool(axes)
        verdict["outside_training_envelope_axes"] = [k[1:] or "amplitude_rad" for k in axes]
        notes.extend(self._envelope_notes(env))
        bar.status("prediction", "predicting the holdout shrinkage")
        self._predict(ranking, verdict, train, base)
        if self.cross_validation:
            cv = leave_one_record_out(self, train, holdout, base, verdict, ranking, context, bar)
            if cv is not None:
                verdict["cross_validation"] = cv
                notes.append(cross_validation_note(cv))
        result = DiagnosisResult(
            family=self.family.name,
            baseline=self._baseline_summary(base),
            localisation=loc,
            ranking=ranking,
            verdict=verdict,
            holdout_overlay=self._overlay(holdout, base, ranking, verdict),
            notes=prepared + notes,
            envelope=env,
            discrimination=discrimination,
        )
        return result

    def _check_prior(self, train, context):
        """Every name of the prior must be a shared parameter of the baseline."""
        if not self.prior:
            return
        fam = self.family
        shared_names = [n for n in fam.problem(train, context=context).names if "@" not in n]
        for name in self.prior:
            if name not in shared_names:
                raise ValueError(
                    f"prior: {name!r} is not a shared parameter of the {fam.name} "
                    f"baseline ({', '.join(shared_names)})"
                )

    def _fit_baseline(self, train, holdout, context, start=None, hold_start=None) -> _Baseline:
        """Re-identify the baseline on the training records and score it on the holdout
        (from ``start`` / ``hold_start`` when given, else along growing horizons)."""
        if start is None:
            start = self._warm_start(train, context)
        bprob, bres = self._fit_from(train, start, context)
        base_shared = bprob.decode(bres.parameters)
        base_shared["__effect__"] = None
        if hold_start is None:
            hold_start = self._warm_start(holdout, context, fixed=base_shared)
        try:
            hprob0, hres0, gap_hold0 = self._score_holdout(
                holdout, base_shared, context, start=hold_start
            )
        except (ValueError, FloatingPointError):
            hprob0, hres0, gap_hold0 = self._score_holdout(holdout, base_shared, context)
        return _Baseline(
            prob=bprob,
            res=bres,
            shared=base_shared,
            prior_z=self._prior_z(base_shared),
            gap_train=gap(bprob.z, bres.y_fit, bprob.slices),
            hold_prob=hprob0,
            hold_res=hres0,
            gap_holdout=gap_hold0,
            n_eff=channel_effective_sizes(bres.residuals),
        )

    def _baseline_summary(self, base: _Baseline) -> dict:
        """The ``baseline`` entry of the result."""
        bprob, bres, hprob0, hres0 = base.prob, base.res, base.hold_prob, base.hold_res
        return {
            "gap_train": base.gap_train,
            "gap_holdout": base.gap_holdout,
            "channel_gaps_train": list(channel_gaps(bprob.z, bres.y_fit, bprob.slices)),
            "channel_gaps_holdout": list(channel_gaps(hprob0.z, hres0.y_fit, hprob0.slices)),
            "parameters": {k: v for k, v in base.shared.items() if k != "__effect__"},
            "converged": bool(bres.converged),
            "prior_chi2": float(bres.prior_chi2),
            "prior_z": base.prior_z,
            "n_effective": [float(x) for x in base.n_eff],
        }

    # ---------------------------------------------------------------- fits
    def _fit(self, records, context, effect=None, fixed=None, start=None):
        prob = self.family.problem(records, effect=effect, fixed=fixed, context=context)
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

    def _fit_from(self, records, start, context):
        """Fit from ``start``; from the family's own start values if that one fails."""
        try:
            return self._fit(records, context, start=start)
        except (ValueError, FloatingPointError):
            if start is None:
                raise
            return self._fit(records, context)

    def _score_holdout(self, holdout, shared, context, start=None):
        prob, res = self._fit(
            holdout, context, effect=shared["__effect__"], fixed=shared, start=start
        )
        return prob, res, gap(prob.z, res.y_fit, prob.slices)

    def _warm_start(
        self, records, context, fixed=None, effect=None, start=None, with_score=False,
        max_periods=None,
    ):  # fmt: skip
        """Fit a growing horizon first: a self-excited oscillation fitted over a long record
        from a guessed phase and frequency can lock onto the wrong cycle (phase slip).

        The first horizon is ``warmup_periods`` of each record's own periods
        (``family.swing_period_s``) at its start (short enough that a 15 % frequency
        error costs less than half a cycle of phase); each next horizon doubles it,
        warm-started from the last, until it covers two thirds of the longest record
        (or exceeds ``max_periods`` periods). Returns the last start
        values (``start`` for short records), with ``with_score`` also the last fit's
        concentrated likelihood sum_k ln(mse_k).
        """
        # Horizons count each record's own periods (records of one rig swing at
        # different periods: a large swing's period is twice a small one's).
        periods = np.array([self.family.swing_period_s(r) for r in records])
        score = math.inf
        if not np.all(np.isfinite(periods) & (periods > 0)):
            return (start, score) if with_score else start
        if fixed:
            effect = fixed["__effect__"]
        longest = max(r.duration_s / p for r, p in zip(records, periods, strict=True))
        horizon = self.warmup_periods
        if max_periods is not None:
            longest = min(longest, 1.5 * max_periods)
        while 1.5 * horizon < longest:
            short = [
                r.window(r.time_s[0], r.time_s[0] + horizon * p, min_periods=0)
                if r.duration_s > 1.5 * horizon * p
                else r
                for r, p in zip(records, periods, strict=True)
            ]
            try:
                prob, res = self._fit(short, context, effect=effect, fixed=fixed, start=start)
            except (ValueError, FloatingPointError):
                # A start that a longer horizon cannot integrate: keep the last good one
                # (its score, from a shorter horizon, does not compare with the others').
                score = math.inf
                break
            start = dict(zip(prob.names, res.parameters, strict=True))
            score = log_mse(res.residuals)
            horizon *= 2.0
        return (start, score) if with_score else start

    # ---------------------------------------------------------------- candidates
    def _rank(self, train, holdout, base, context, bar) -> list:
        """Every candidate (and the pairs of the module notes) fitted, scored, marked and
        sorted: supported first, then by holdout score."""
        ranking = []
        for i, effect in enumerate(self.effects):
            bar.status(effect, f"candidate {i + 1}/{len(self.effects)}: {effect}")
            ranking.append(self._evaluate(effect, train, holdout, base, context))
            bar.advance()
        self._mark(ranking)
        _sort(ranking, self.tie_tolerance)
        pairs = pairs_to_try(self, ranking, train, base, bar) if self.family.combinations else []
        bar.extend(len(pairs))
        for i, effect in enumerate(pairs):
            bar.status(effect, f"pair {i + 1}/{len(pairs)}: {effect}")
            ranking.append(self._evaluate(effect, train, holdout, base, context))
            bar.advance()
        if pairs:
            self._mark(ranking)
            _sort(ranking, self.tie_tolerance)
        return ranking

    def _candidate_fit(self, effect, members, train, base, context):
        """A candidate's training fit, from the baseline optimum and the family's starts."""
        fam = self.family
        # Candidates start from the baseline optimum (their extras at the "off" value), so
        # each fit is a short refinement and cannot fall into a far local minimum.
        start = base.warm_train
        for member in members:
            start.update(fam.candidate_start(member, train, base.prob, base.res))
        grids = [fam.candidates[m].start_grid for m in members if fam.candidates[m].start_grid]
        if grids:
            # Extras that move the swing frequency (a lag) cannot be reached from the
            # baseline by a fit over the whole record: each alternative start is
            # carried along the first horizons (6 periods), and the best one grows on.
            trials = [start] + [{**start, **g} for grid in grids for g in grid]
            best, best_score = start, math.inf
            for trial in trials:
                grown, score = self._warm_start(
                    train, context, effect=effect, start=trial, with_score=True,
                    max_periods=4 * self.warmup_periods,
                )  # fmt: skip
                if grown is not None and np.isfinite(score) and score < best_score:
                    best, best_score = grown, score
            start = self._warm_start(train, context, effect=effect, start=best)
        return self._fit(train, context, effect=effect, start=start)

    def _candidate_holdout(self, effect, members, shared, holdout, base, context):
        """A candidate's holdout score with the training parameters carried."""
        fam = self.family
        hstart = base.warm_holdout
        for member in members:
            hstart.update(fam.candidate_start(member, holdout, base.hold_prob, base.hold_res))
        if any(fam.candidates[m].start_grid for m in members):
            # A candidate that moves the swing frequency slips a cycle on the
            # holdout from the baseline's initial state: grow the horizon there too.
            hstart = self._warm_start(holdout, context, fixed=shared, start=hstart)
        return self._score_holdout(holdout, shared, context, start=hstart)

    def _evaluate(self, effect, train, holdout, base: _Baseline, context) -> CandidateResult:
        """Fit one candidate (or pair ``a+b``) and score it against the baseline."""
        members = effect.split("+")
        try:
            cprob, cres = self._candidate_fit(effect, members, train, base, context)
            shared = cprob.decode(cres.parameters)
            shared["__effect__"] = effect
            hprob, hres, gap_hold = self._candidate_holdout(
                effect, members, shared, holdout, base, context
            )
        except (ValueError, FloatingPointError) as exc:
            return CandidateResult(
                effect, {}, math.inf, math.nan, math.nan, math.nan, math.nan, [], False,
                message=str(exc),
            )  # fmt: skip
        bprob, bres = base.prob, base.res
        gap_tr = gap(cprob.z, cres.y_fit, cprob.slices)
        k_hold = len(hprob.names) - len(base.hold_prob.names)
        n_hold = channel_effective_sizes(hres.residuals)
        names = {k for m in members for k in self.family.candidates[m].shared}
        extra = {k: v for k, v in shared.items() if k in names}
        d_chi2 = cres.prior_chi2 - bres.prior_chi2
        return CandidateResult(
            effect=effect,
            parameters=extra,
            delta_bic=d_chi2
            + delta_bic(cres.residuals, bres.residuals, len(cprob.names) - len(bprob.names)),
            gap_train=gap_tr,
            gap_holdout=gap_hold,
            shrink_train_pct=100.0 * (1.0 - gap_tr / base.gap_train),
            shrink_holdout_pct=100.0 * (1.0 - gap_hold / base.gap_holdout),
            channel_gaps_holdout=list(channel_gaps(hprob.z, hres.y_fit, hprob.slices)),
            converged=bool(cres.converged),
            message=cres.message,
            holdout_fit=hres.y_fit[hprob.slices[0], 0],
            delta_bic_holdout=delta_bic(hres.residuals, base.hold_res.residuals, k_hold, n_hold),
            train_residuals=cres.residuals,
            holdout_residuals=hres.residuals,
            holdout_score=holdout_score(gap_hold, n_hold, k_hold, d_chi2),
            delta_chi2_prior=d_chi2,
            prior_z=self._prior_z(shared),
            n_extra=(len(cprob.names) - len(bprob.names), k_hold),
        )

    def _mark(self, results) -> None:
        """Set ``supported`` by the verdict rules (module notes)."""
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
        singles = {c.effect: c for c in results if "+" not in c.effect}
        for c in results:
            if "+" in c.effect and c.supported:
                mark_pair(c, singles, self.bic_threshold, self.min_shrink_pct)

    def _prior_z(self, shared) -> dict:
        """Shared parameters against the prior, in prior standard deviations."""
        return {k: (shared[k] - m) / sd for k, (m, sd) in self.prior.items() if k in shared}

    def _predict(self, ranking, verdict, train, base: _Baseline) -> None:
        """The predicted holdout shrinkage (:mod:`~.prediction`) on the candidates asked
        for (``predict``) and in the verdict; the other candidates say why they have none."""
        best = _verdict_candidate(ranking, verdict)
        want = [best] if best is not None and self.predict is not None else []
        if self.predict == "supported":
            want += [c for c in ranking if c.supported and c is not best]
        why = {"verdict": "only the verdict's candidate is predicted",
               "supported": "only supported candidates are predicted",
               None: "no prediction asked for (predict=None)"}[self.predict]  # fmt: skip
        for c in ranking:
            members = [self.family.candidates[m] for m in c.effect.split("+")]
            if not (any(c is w for w in want) and math.isfinite(c.gap_holdout)):
                found = CandidateResult.no_prediction(why)
            elif any(m.at_record_start for m in members):
                found = from_training(c.shrink_train_pct)
            else:
                # The training records alone set the folds' numerics: no holdout enters.
                found = predict_shrinkage(self, c.effect, train, base, train)
            c.set_prediction(found)
        if best is not None:
            verdict.update(best.prediction_dict())
        else:
            verdict.update(
                CandidateResult.no_prediction(f"no candidate named (verdict {verdict['effect']})")
            )

    # ---------------------------------------------------------------- where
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
            for ln in spectral_lines(v, dt, f0, bprob.output_names, self.alpha):
                # The swing holds >= 10 % of its peak power there: the swing's own line.
                if ln["significant"] and swing_share(angle, dt, ln["f_hz"]) < 0.1:
                    found.append(ln)
        return found

    def _noise_level(self, bprob, residuals) -> dict:
        """The localisation's ``noise_level`` entries: per training record, the residual
        of each channel with a noise figure against it (:mod:`~.evidence.noise_level`)."""
        names = list(bprob.output_names)
        self._check_noise_channels(names)
        per_record = [
            level_against_noise(residuals[sl], names, self.sensor_noise, alpha=self.alpha,
                        margin=self.noise_margin)
            for sl in bprob.slices
        ]  # fmt: skip
        exceeded = any(ch["significant"] for rec in per_record for ch in rec.values())
        return {"noise_level": per_record, "noise_level_exceeded": exceeded}

    def _check_noise_channels(self, names) -> None:
        """``sensor_noise`` names fitted channels only (checked before any fit when the
        family knows its channels already)."""
        unknown = sorted(set(self.sensor_noise) - set(names)) if names else []
        if unknown:
            raise ValueError(
                f"sensor_noise: no fitted channel {unknown[0]!r}; the channels are "
                + ", ".join(names)
            )

    def _localise(self, train, bprob, residuals):
        """The localisation of a training residual (all records)."""
        locs = []
        for i, sl, t, angle, rate, f0, scale in self._records(train, bprob):
            locs.append(
                localise(
                    t, residuals[sl], bprob.output_names, scale,
                    angle=angle, rate=rate, fundamental_hz=f0, alpha=self.alpha,
                    extra_bands=self.family.extra_bands(train[i]),
                )
            )  # fmt: skip
        loc = locs[0] if len(locs) == 1 else {"records": locs, **locs[0]}
        loc["significant"] = any(lc["significant"] for lc in locs)
        return loc

    # ---------------------------------------------------------------- envelope
    def _envelope(self, train, holdout, base: _Baseline, ranking, verdict) -> dict:
        """What each side covers, and whether the holdout residual of the verdict's model
        (the baseline's if no candidate is named) is significantly larger outside the
        training amplitudes (:func:`~.evidence.envelope.outside_structure`)."""
        osc = self.family.oscillation
        env = {"train": records_envelope(train, osc), "holdout": records_envelope(holdout, osc)}
        best = _verdict_candidate(ranking, verdict)
        res, res_train = base.hold_res.residuals, base.res.residuals
        if best is not None and best.holdout_residuals is not None:
            res, res_train = best.holdout_residuals, best.train_residuals
        out = outside_structure(
            holdout, osc, res, base.hold_prob.slices, res_train,
            env["train"]["amplitude_rad"], alpha=self.alpha,
        )  # fmt: skip
        env["holdout_outside"] = out or {"significant": False}
        for key, found in outside_axes(
            holdout, res, base.hold_prob.slices, res_train, env["train"], alpha=self.alpha
        ).items():
            env[f"holdout_outside_{key}"] = found
        return env

    @staticmethod
    def _envelope_notes(env) -> list:
        """Notes on a holdout that leaves the training envelope."""
        notes = []
        tr, ho, out = env["train"], env["holdout"], env["holdout_outside"]
        if out.get("significant"):
            a, b = out["amplitude_rad"]
            notes.append(
                f"the holdout residual at amplitudes {a:.3g}-{b:.3g} rad, outside the "
                f"training envelope {tr['amplitude_rad'][0]:.3g}-{tr['amplitude_rad'][1]:.3g} "
                f"rad, is {out['power_ratio']:.1f} times larger than inside (p = "
                f"{out['p_value']:.3g}): structure there is an effect the training records "
                "cannot reveal; the verdict holds for the training envelope only"
            )
        elif out.get("fraction_outside", 0.0) > 0.5:
            notes.append(
                f"{100 * out['fraction_outside']:.0f} % of the holdout lies outside the "
                "training amplitudes: the holdout scores an extrapolation"
            )
        if tr["altitude_ft"] and ho["altitude_ft"]:
            (a0, a1), (b0, b1) = tr["altitude_ft"], ho["altitude_ft"]
            if b0 < a0 - 0.1 * (a1 - a0) or b1 > a1 + 0.1 * (a1 - a0):
                notes.append(
                    f"holdout altitudes {b0:.0f}-{b1:.0f} ft reach outside the training "
                    f"range {a0:.0f}-{a1:.0f} ft"
                )
        return notes + outside_axes_notes(env)

    # ---------------------------------------------------------------- verdict
    def _verdict(self, ranking, base: _Baseline, loc, train):
        """The verdict entry and its notes (module notes, "Verdict rules")."""
        notes = []
        supported = [c for c in ranking if c.supported]
        partial = False
        if supported and supported[0].train_residuals is not None:
            line_note = self._dominant_line(supported[0], train, base.prob)
            if line_note:
                notes.append(line_note)
                supported, partial = [], True
        if supported:
            verdict, more = self._supported_verdict(supported, ranking, base)
            return verdict, notes + more
        if partial or loc.get("significant") or loc.get("noise_level_exceeded"):
            effect = "unexplained"
            notes.extend(self._unexplained_notes(loc, train, base.res))
        else:
            effect = "none"
            notes.append("baseline residual within the noise null; no candidate supported")
            notes.append(self._noise_assumption_note(loc))
        notes.extend(self._immaterial_notes(ranking))
        return (
            {
                "effect": effect,
                "confidence": "medium",
                "indistinguishable_from": [],
                "gap_before": base.gap_holdout,
                "gap_after": base.gap_holdout,
                "shrink_holdout_pct": 0.0,
                "delta_bic": 0.0,
                "delta_chi2_prior": 0.0,
                "indistinguishable": [],
                "indistinguishable_reason": "",
            },
            notes,
        )

    def _dominant_line(self, best, train, bprob) -> str | None:
        """A note when a narrow line dominates a channel of the best candidate's residual.

        Such a line is a forcing the candidate does not model: it explains part of the
        gap, not its cause. (The right candidate leaves noise plus its own form error,
        spread over the swing harmonics: lines, when left, hold a minority of the
        residual.)
        """
        left = self._remaining_lines(train, bprob, best.train_residuals)
        left = [ln for ln in left if ln["share"] > self.dominant_line_share]
        if not left:
            return None
        ln = max(left, key=lambda x: x["share"])
        return (
            f"{best.effect} closes {best.shrink_holdout_pct:.1f} % of "
            f"the holdout gap but leaves a line at {ln['f_hz']:.3f} Hz in "
            f"{ln['channel']} ({100 * ln['share']:.0f} % of its residual power)"
        )

    def _supported_verdict(self, supported, ranking, base: _Baseline):
        """Verdict of the best supported candidate, its ties and confidence, with notes."""
        notes = []
        best = supported[0]
        ties = [c.effect for c in _tie_group(supported, self.tie_tolerance) if c is not best]
        margin = (
            (supported[1].holdout_score - best.holdout_score) / best.holdout_score
            if len(supported) > 1
            else math.inf
        )
        confidence = "high" if not ties and margin > 0.1 else ("medium" if not ties else "low")
        if best.delta_chi2_prior < -self.bic_threshold:
            notes.append(self._prior_note(best, base.prior_z))
            if best.shrink_holdout_pct <= self.min_shrink_pct and confidence == "high":
                confidence = "medium"  # the holdout does not confirm it, only allows it
        verdict = {
            "effect": best.effect,
            "confidence": confidence,
            "indistinguishable_from": ties,
            "gap_before": base.gap_holdout,
            "gap_after": best.gap_holdout,
            "shrink_holdout_pct": best.shrink_holdout_pct,
            "delta_bic": best.delta_bic,
            "delta_chi2_prior": best.delta_chi2_prior,
            "indistinguishable": [],
            "indistinguishable_reason": "",
        }
        if "+" in best.effect:
            notes.append(pair_verdict(verdict, best, ranking, confidence, base.gap_holdout))
        return verdict, notes

    def _prior_note(self, best, base_prior_z) -> str:
        """How a prior-carried candidate moves the parameters against the prior."""
        moved = ", ".join(
            f"{k} {base_z:+.1f} -> {best.prior_z[k]:+.1f} sd"
            for k, base_z in (base_prior_z or {}).items()
            if k in best.prior_z and abs(base_z - best.prior_z[k]) >= 1.0
        )
        return (
            f"{best.effect} reconciles the identified parameters with the prior "
            f"(chi-square {best.delta_chi2_prior:+.1f}: {moved or 'small moves'})"
            + (
                f"; the holdout gap barely changes ({best.shrink_holdout_pct:.1f} %): "
                "on these records the baseline's own parameters absorb the effect"
                if best.shrink_holdout_pct <= self.min_shrink_pct
                else ""
            )
        )

    def _discriminate(self, ranking, verdict, train, base: _Baseline) -> list:
        """The evidence between the verdict's candidate and every other supported one
        that is not nested in it (a pair and its own member): what each changes, and
        whether the records can tell them apart (:mod:`~.evidence.discrimination`)."""
        best = _verdict_candidate(ranking, verdict)
        if best is None or best.train_residuals is None:
            return []
        _, sl, t, angle, _, f0, _ = next(self._records(train, base.prob))
        record = (sl, t, f0, local_amplitude(t, angle))
        own = set(best.effect.split("+"))
        out = []
        for c in ranking:
            nested = own <= set(c.effect.split("+")) or set(c.effect.split("+")) <= own
            if not c.supported or nested or c.train_residuals is None:
                continue
            out.append(
                compare_candidates(
                    best, c, base.res.residuals, base.hold_res.residuals,
                    base.prob.output_names, record, self.indistinguishable_margin,
                )
            )  # fmt: skip
        return out

    def _immaterial_notes(self, ranking) -> list:
        """Candidates the evidence backs on both sides that close too little of the gap
        to be named (below ``min_shrink_pct``): a small effect may be among them."""
        backed = [
            c for c in ranking
            if not c.supported and c.delta_bic < -self.bic_threshold
            and c.delta_bic_holdout < 0.0 and 0.0 < c.shrink_holdout_pct <= self.min_shrink_pct
        ]  # fmt: skip
        if not backed:
            return []
        listed = "; ".join(
            f"{c.effect} (training Delta BIC {c.delta_bic:.1f}, holdout {c.delta_bic_holdout:.1f},"
            f" {c.shrink_holdout_pct:.2f} % of the gap)"
            for c in sorted(backed, key=lambda c: c.delta_bic)
        )
        return [
            f"backed by the evidence on both sides but closing no more than "
            f"{self.min_shrink_pct:g} % of the holdout gap, so not named: {listed}"
        ]

    @staticmethod
    def _noise_assumption_note(loc) -> str:
        """What a ``none`` verdict takes for noise: the channel the baseline explains least.

        The localisation tests where a residual concentrates (time, frequency, swing
        phase), not how large it is: a residual spread evenly is taken for sensor noise
        whatever its level, which only the sensor's own noise figure can confirm.
        """
        worst = max(
            ((name, ch["nrms"]) for lc in loc.get("records", [loc])
             for name, ch in lc.get("channels", {}).items()),
            key=lambda item: item[1], default=None,
        )  # fmt: skip
        if worst is None:
            return "no residual channels to report"
        name, ratio = worst
        stated = [ch for rec in loc.get("noise_level", []) for k, ch in rec.items() if k == name]
        if stated:
            return (
                f"the largest baseline residual is in {name}: its rms is {100 * ratio:.0f} % "
                f"of the channel's standard deviation and {max(c['ratio'] for c in stated):.2f} "
                "times the stated sensor noise"
            )
        return (
            f"the largest baseline residual is in {name}: its rms is {100 * ratio:.0f} % of "
            "the channel's standard deviation; the verdict takes it for sensor noise, which "
            "holds only if the sensor's noise is that large (sensor_noise= tests it)"
        )

    def _unexplained_notes(self, loc, train, bres) -> list:
        """What the residual shows when no candidate closes it."""
        notes = ["significant residual structure that no candidate closes"]
        notes.extend(_noise_level_notes(loc))
        recs = loc.get("records", [loc])
        lines = [ln for lc in recs for ln in lc.get("lines", []) if ln["significant"]]
        if lines:
            ln = max(lines, key=lambda x: x["share"])
            notes.append(
                f"narrow line at {ln['f_hz']:.3f} Hz in {ln['channel']} "
                f"({100 * ln['share']:.0f} % of its residual power)"
            )
        try:
            notes.extend(self.family.suggest_terms(train, bres, loc))
        except (ValueError, np.linalg.LinAlgError) as exc:
            notes.append(f"no term suggestion ({exc})")
        return notes

    def _overlay(self, holdout, base: _Baseline, ranking, verdict):
        """First output of the first holdout record: data, baseline, and with the verdict."""
        hprob0, hres0 = base.hold_prob, base.hold_res
        sl = hprob0.slices[0]
        t, _, _ = self.family.oscillation(holdout[0])
        best = _verdict_candidate(ranking, verdict)
        after = best.holdout_fit if best is not None else None
        return {
            "time_s": t,
            "measured": hprob0.z[sl, 0],
            "baseline": hres0.y_fit[sl, 0],
            "after": after,
            "label": hprob0.output_names[0],
        }


def _check_effect_name(effect, family) -> None:
    """A one-line ValueError naming the valid choices for an effect name that the family
    does not know (a single candidate, or a pair ``a+b`` when the family fits pairs)."""
    members = effect.split("+") if isinstance(effect, str) else [effect]
    bad = next((m for m in members if m not in family.candidates), None)
    pair_ok = len(members) == 1 or (
        bad is None and len(members) == 2 and family.combinable(*members)
    )
    if bad is None and pair_ok and len(set(members)) == len(members) <= 2:
        return
    choices = ", ".join(family.candidates)
    pairs = " or a pair a+b of two of them" if family.combinations else ""
    what = f"unknown effect {bad!r}" if bad is not None else f"cannot fit {effect!r}"
    raise ValueError(f"effects: {what} for the {family.name} family; choose from {choices}{pairs}")


def _check_sensor_noise(sensor_noise) -> dict:
    """``{channel: positive finite std}``, or {} for None."""
    if sensor_noise is None:
        return {}
    if not isinstance(sensor_noise, Mapping):
        raise ValueError(f"sensor_noise: expected {{channel: std}}, got {sensor_noise!r}")
    out = {}
    for name, sd in sensor_noise.items():
        if not (is_finite_number(sd) and sd > 0):
            raise ValueError(f"sensor_noise[{name!r}]: expected a positive number, got {sd!r}")
        out[str(name)] = float(sd)
    return out


def _noise_level_notes(loc) -> list:
    """One note per channel whose residual is significantly above its noise figure."""
    return [
        f"the baseline residual in {name} is {ch['ratio']:.2f} times the stated sensor noise "
        f"(p = {ch['p_value']:.2g}, training record {i + 1})"
        for i, rec in enumerate(loc.get("noise_level", []))
        for name, ch in rec.items()
        if ch["significant"]
    ]


def _sort(ranking, tie_tolerance: float) -> None:
    """Supported first, then by holdout score (in place); the best's ties, whose holdout
    scores the holdout cannot order (:func:`_tie_group`), by their training Delta BIC."""
    ranking.sort(key=lambda c: (not c.supported, np.nan_to_num(c.holdout_score, nan=math.inf)))
    group = _tie_group(ranking, tie_tolerance)
    # A difference of a few tenths of a percent in the holdout gap says nothing, while the
    # training Delta BIC weighs fit against extras (a wind spline's knots against two
    # inflation parameters) on every training residual.
    ranking[: len(group)] = sorted(group, key=lambda c: c.delta_bic)


def _tie_group(ranking, tie_tolerance: float) -> list:
    """The supported candidates whose holdout score is within ``tie_tolerance``
    (relative) of the lowest: the verdict and its indistinguishable set."""
    supported = [c for c in ranking if c.supported]
    if not supported:
        return []
    lowest = min(c.holdout_score for c in supported)
    return [c for c in supported if c.holdout_score <= lowest * (1.0 + tie_tolerance)]


def _verdict_candidate(ranking, verdict):
    """The ranking entry behind the verdict (a pair when it has ``combined_with``)."""
    members = {verdict["effect"], *verdict.get("combined_with", [])}
    return next((c for c in ranking if set(c.effect.split("+")) == members), None)
