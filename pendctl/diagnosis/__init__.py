"""Sim-to-real gap diagnosis: where the model-vs-data gap lies, which unmodelled effect
causes it, and how far it shrinks once that effect is added.

- :mod:`.engine`: the model-generic diagnosis (:class:`GapDiagnosis`), results in
  :mod:`.results`, the entry point :func:`diagnose` in :mod:`.api`; the holdout shrinkage
  predicted from the training records alone in :mod:`.prediction`; many flights at once,
  in this process or on dask.distributed and resumable, with :func:`diagnose_many`
  (:mod:`.batch`);
- :mod:`.evidence`: gap measures, effective sizes, Delta BIC, localisation, spectral lines;
- :mod:`.family`: the protocol every model family implements (:class:`ModelFamily`);
- :mod:`.parachute` (the effects of ``docs/effects.md``) and :mod:`.pendulum`: the families
  with their candidate libraries; :mod:`.sparse`: a sparse-regression term suggestion.

The sealed test flights and the blind benchmark live in :mod:`pendctl.gapbench`.
"""

from .api import diagnose
from .batch import DiagnosisBatch, diagnose_many
from .engine import GapDiagnosis
from .evidence import gap, localise
from .family import Candidate, FitProblem, ModelFamily
from .parachute import PARACHUTE_CANDIDATES, ParachuteFamily, aerodynamic_prior
from .pendulum import PENDULUM_CANDIDATES, PendulumFamily
from .results import CandidateResult, DiagnosisResult

__all__ = [
    "diagnose",
    "diagnose_many",
    "Candidate",
    "CandidateResult",
    "DiagnosisBatch",
    "DiagnosisResult",
    "FitProblem",
    "GapDiagnosis",
    "ModelFamily",
    "ParachuteFamily",
    "PARACHUTE_CANDIDATES",
    "PendulumFamily",
    "PENDULUM_CANDIDATES",
    "aerodynamic_prior",
    "gap",
    "localise",
]
