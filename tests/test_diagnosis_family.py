"""The family protocol: complete, and every method usable on its own."""

import numpy as np
import pytest

from pendctl.diagnosis import ModelFamily, ParachuteFamily, PendulumFamily
from pendctl.diagnosis.pendulum import simulate_pendulum
from pendctl.flightdata import FlightData

PROTOCOL = {
    "check_records",
    "require_columns",
    "problem",
    "oscillation",
    "candidate_start",
    "extra_bands",
    "localisation_extras",
    "suggest_terms",
}


def test_every_family_implements_the_whole_protocol():
    assert set(ModelFamily.__abstractmethods__) == PROTOCOL
    for family in (ParachuteFamily(), PendulumFamily()):
        assert isinstance(family, ModelFamily)

    class Partial(ModelFamily):
        def problem(self, records, effect=None, fixed=None, *, context=None):
            raise NotImplementedError

    with pytest.raises(TypeError):
        Partial()


def _swing(theta0, seed):
    t = np.arange(0.0, 6.0, 0.01)
    # A fine reference run (16 steps per sample) of the same equation.
    theta, rate = simulate_pendulum(t, theta0, 0.0, 7.0, 0.05, steps_per_sample=16)
    return FlightData(time_s=t, theta_rad=theta, extras={"theta_dot_rad_s": rate},
                      name=f"swing{seed}")  # fmt: skip


def test_pendulum_problem_needs_no_earlier_call():
    train, holdout = [_swing(0.8, 0)], [_swing(0.5, 1)]
    family = PendulumFamily()
    prob = family.problem(train, context=train + holdout)
    assert prob.output_names == ("theta_rad", "theta_dot_rad_s")
    p = dict(zip(prob.names, prob.p0, strict=True))
    p.update({"omega0_rad_s": 7.0, "c_per_s": 0.05, "theta0_rad@0": 0.8, "theta_dot0_rad_s@0": 0.0})
    y = prob.model_batch(np.array([[p[n] for n in prob.names]]))[0]
    # The step rule keeps theta within 1e-6 rad of the fine run (pendulum module notes).
    assert np.max(np.abs(y[:, 0] - train[0].theta_rad)) < 1e-6
    # The holdout problem with the shared parameters fixed: same settings, same model.
    hold = family.problem(
        holdout, fixed={"omega0_rad_s": 7.0, "c_per_s": 0.05}, context=train + holdout
    )
    assert hold.names == ("theta0_rad@0", "theta_dot0_rad_s@0")
    y = hold.model_batch(np.array([[0.5, 0.0]]))[0]
    assert np.max(np.abs(y[:, 0] - holdout[0].theta_rad)) < 1e-6
    assert family.numerics(train + holdout) == family.numerics(train + holdout)
