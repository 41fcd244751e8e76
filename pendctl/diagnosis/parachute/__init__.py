"""The parachute family of the gap diagnosis: the full planar model of
:mod:`pendctl.models` as baseline and the effects of ``docs/effects.md`` as candidates
(:mod:`.candidates`), with an aerodynamic prior (:mod:`.prior`)."""

from .candidates import PARACHUTE_CANDIDATES
from .family import ParachuteFamily
from .prior import aerodynamic_prior

__all__ = ["ParachuteFamily", "PARACHUTE_CANDIDATES", "aerodynamic_prior"]
