"""The model-family protocol of the gap diagnosis: what a family hands the engine.

A *family* (:class:`ModelFamily`) supplies a baseline model for a list of records (each
with its own initial state) and a library of :class:`Candidate` effects, each an
augmentation of the baseline with a few parameters. It turns records into
:class:`FitProblem` objects, "parameters -> outputs" maps ready for output error, for the
baseline or one candidate, with the shared parameters either free (training) or fixed
(holdout). Every method the engine calls is declared here, and a family implements all of
them; none depends on another having been called first.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..core.oscillation import dominant_frequency_fft
from ..identification.output_error import OutputErrorEstimator, OutputErrorResult

__all__ = ["FitProblem", "Candidate", "ModelFamily"]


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
    output_names : tuple of str
        Names of the output channels (columns of ``z``).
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
        Identifier (``docs/effects.md`` for the parachute).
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
    model : str
        The family's model that simulates the candidate (``""``: the family's augmented
        baseline model); a family with several models (the parachute's planar and 3-D
        dumbbells) dispatches on it.
    at_record_start : bool
        The effect acts only over the first part of each record (a canopy still
        inflating when the record begins). The later half of a record does not carry it,
        so a time split of the training records cannot score it
        (:mod:`~pendctl.diagnosis.prediction`); every new record does, from its own start.
    """

    name: str
    description: str
    shared: tuple = ()
    per_record: tuple = ()
    requires: tuple = ()
    start_grid: tuple = ()
    model: str = ""
    at_record_start: bool = False


class ModelFamily(abc.ABC):
    """A model family for :class:`~pendctl.diagnosis.engine.GapDiagnosis`.

    Subclasses set the class attributes and implement every method. The records of one
    diagnosis are its training and holdout records; methods that must treat both sides
    alike (the numerical settings of a simulation) are given them all (``context``).
    """

    #: Family name (``"parachute"``, ``"pendulum"``).
    name: str = "family"
    #: The candidate library, ``name -> Candidate``.
    candidates: dict = {}
    #: Output-error settings suited to the family's models.
    estimator_settings: dict = {}
    #: Whether :meth:`problem` accepts a pair ``"a+b"`` of candidates (engine notes).
    combinations: bool = False

    def combinable(self, a: str, b: str) -> bool:
        """Whether the candidates ``a`` and ``b`` can be fitted as the pair ``"a+b"``
        (default: whenever the family fits pairs; a family whose candidates run on
        different models says which do not combine)."""
        return self.combinations

    def prepare_records(self, train: Sequence, holdout: Sequence):
        """The part of each record the family's model describes, with notes on any cut.

        Returns ``(train, holdout, notes)``. The default keeps every record whole; a
        family whose records may begin before the modelled motion does (a pendulum held,
        then released) returns the records from where the model holds.
        """
        return list(train), list(holdout), []

    def swing_period_s(self, record) -> float:
        """The record's own oscillation period at its start, s: the unit of the growing
        fit horizons (default: the spectral peak of :meth:`oscillation`)."""
        t, angle, _ = self.oscillation(record)
        f0 = dominant_frequency_fft(t, angle, zero_pad=8)
        return 1.0 / f0 if np.isfinite(f0) and f0 > 0 else math.nan

    @abc.abstractmethod
    def check_records(self, train: Sequence, holdout: Sequence) -> None:
        """Raise a one-line ValueError for records the family cannot diagnose."""

    @abc.abstractmethod
    def require_columns(self, effects, records, explicit: bool) -> list:
        """``(effect, column)`` of the effects whose required columns ``records`` lack.

        With ``explicit`` (the effects were asked for by name) a missing column raises a
        one-line ValueError instead.
        """

    @abc.abstractmethod
    def problem(
        self,
        records: Sequence,
        effect: str | None = None,
        fixed: dict | None = None,
        *,
        context: Sequence | None = None,
    ) -> FitProblem:
        """The fit problem of the baseline (``effect`` None) or a candidate on ``records``.

        ``fixed`` holds the shared parameters (the holdout: only the per-record ones are
        free). ``context`` are the records that set the numerical settings shared by
        every problem of one diagnosis (the training and holdout records together, so
        that both sides are simulated by the same model); default ``records``.
        """

    @abc.abstractmethod
    def oscillation(self, record):
        """(time_s, angle, rate) of the oscillating channel, for the localisation."""

    @abc.abstractmethod
    def candidate_start(self, effect, records, problem, result) -> dict:
        """Data-driven start values ``name -> value`` for a candidate's extras.

        ``problem`` and ``result`` are the baseline's fit on ``records``; a family can read
        an effect's signature off the baseline residual (a bounce frequency, a slow drift)
        instead of starting a frequency-like parameter blind. ``{}`` for none.
        """

    @abc.abstractmethod
    def extra_bands(self, record) -> dict | None:
        """Further localisation bins ``name -> boolean mask`` for a record (None: none)."""

    @abc.abstractmethod
    def localisation_extras(self, sides: dict) -> dict:
        """Family-specific localisation entries, merged into ``localisation``.

        ``sides`` maps ``"train"`` and ``"holdout"`` to ``(records, problem, fit)`` of the
        re-identified baseline (the holdout fit has the training parameters fixed).
        """

    @abc.abstractmethod
    def suggest_terms(self, records, result, localisation: dict) -> list:
        """Notes on what the baseline residual looks like (e.g. a sparse-regression term
        suggestion), for an ``unexplained`` verdict.

        ``result`` is the baseline fit on the training ``records``; ``localisation`` the
        engine's localisation, including this family's :meth:`localisation_extras`.
        """
