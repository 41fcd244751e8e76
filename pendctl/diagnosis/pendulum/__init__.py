"""The laboratory-pendulum family of the gap diagnosis: a rigid pendulum in free decay
(:mod:`.family`), its candidates (:mod:`.candidates`), dynamics (:mod:`.dynamics`), record
tools (:mod:`.records`), where a free swing begins (:mod:`.release`) and the decay
envelope (:mod:`.decay`)."""

from .candidates import AMPLITUDE_BANDS_RAD, PENDULUM_CANDIDATES
from .decay import DecayEnvelope, classify_decay, decay_envelope
from .dynamics import loss_per_cycle_from_rest, period_law, simulate_pendulum
from .family import PendulumFamily, PendulumNumerics
from .records import join_consecutive, turning_points
from .release import MIN_TURNING_POINTS, FreeStart, free_swing_start, swing_period_s

__all__ = [
    "PendulumFamily",
    "PendulumNumerics",
    "PENDULUM_CANDIDATES",
    "AMPLITUDE_BANDS_RAD",
    "classify_decay",
    "DecayEnvelope",
    "decay_envelope",
    "join_consecutive",
    "loss_per_cycle_from_rest",
    "period_law",
    "simulate_pendulum",
    "turning_points",
    "MIN_TURNING_POINTS",
    "FreeStart",
    "free_swing_start",
    "swing_period_s",
]
