"""The evidence of the gap diagnosis: gap measures, effective sizes and Delta BIC
(:mod:`.measures`), the localisation of a residual (:mod:`.localisation`), narrow
spectral lines (:mod:`.lines`), the residual against the sensors' stated noise
(:mod:`.noise_level`), the training envelope (:mod:`.envelope`) and what tells two
candidates apart (:mod:`.discrimination`)."""

from .discrimination import compare_candidates, partner_score
from .envelope import (
    local_amplitude,
    outside_axes,
    outside_axes_notes,
    outside_structure,
    records_envelope,
)
from .lines import spectral_lines, swing_share
from .localisation import localise
from .measures import (
    channel_effective_sizes,
    channel_gaps,
    delta_bic,
    effective_sample_size,
    gap,
    holdout_score,
    log_mse,
)
from .noise_level import level_against_noise

__all__ = [
    "gap",
    "channel_gaps",
    "effective_sample_size",
    "channel_effective_sizes",
    "delta_bic",
    "holdout_score",
    "log_mse",
    "localise",
    "level_against_noise",
    "spectral_lines",
    "swing_share",
    "records_envelope",
    "local_amplitude",
    "outside_structure",
    "compare_candidates",
    "partner_score",
    "outside_axes",
    "outside_axes_notes",
]
