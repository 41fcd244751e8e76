"""Records made in memory on a jittered or gapped clock (flightdata.timebase.common_clock):
both families put them on one uniform step as the file reader does, or refuse the gap."""

import dataclasses

import numpy as np
import pytest

from pendctl.diagnosis import ParachuteFamily, diagnose
from pendctl.flightdata import FlightData
from pendctl.gapbench.cases import make_case


def _jittered(record, rng, fraction):
    """The record on a free-running clock: each step off the nominal by up to
    ``fraction``, the samples those of the true motion at the new stamps."""
    t0 = np.asarray(record.time_s)
    steps = np.diff(t0) * (1.0 + rng.uniform(-fraction, fraction, t0.size - 1))
    t = np.concatenate([[t0[0]], t0[0] + np.cumsum(steps)])
    t = t[t <= t0[-1]]
    moved = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if isinstance(value, np.ndarray) and value.shape == t0.shape and f.name != "time_s":
            moved[f.name] = np.interp(t, t0, value)
    return dataclasses.replace(record, time_s=t, **moved)


@pytest.fixture(scope="module")
def capsule():
    return make_case("capsule_drag", 0.8, seed=11, duration_s=90.0, holdout_duration_s=90.0)


@pytest.mark.slow
def test_jittered_parachute_records_are_diagnosed_as_their_uniform_originals(capsule):
    rng = np.random.default_rng(4)
    train, holdout = _jittered(capsule.train, rng, 0.08), _jittered(capsule.holdout, rng, 0.08)
    runs = [diagnose(tr, ho, effects=["capsule_drag", "sensor_bias"], progress=False)
            for tr, ho in ((capsule.train, capsule.holdout), (train, holdout))]  # fmt: skip
    uniform, logged = runs
    assert uniform.verdict["effect"] == logged.verdict["effect"] == "capsule_drag"
    jitter = [n for n in logged.notes if "clock jitter" in n]
    assert len(jitter) == 2 and "resampled (linearly) onto the median step" in jitter[0]
    # Interpolated twice (onto the jittered stamps here, back onto the median step in the
    # diagnosis), the white part of the noise is averaged down by up to a third in power,
    # so the shrinkage moves by a few points (63 % uniform, 69 % jittered), no more.
    assert logged.verdict["shrink_holdout_pct"] == pytest.approx(
        uniform.verdict["shrink_holdout_pct"], abs=10.0
    )


def test_a_gap_in_a_record_made_in_memory_is_refused_naming_the_sample(capsule):
    t = capsule.train.time_s.copy()
    t[400:] += 2.0  # a two-second drop-out before sample 400
    gapped = dataclasses.replace(capsule.train, time_s=t)
    message = r"case_train: non-uniform time step at sample 400 \(2\.1 s against the median"
    with pytest.raises(ValueError, match=message + r" 0\.1 s\), a gap"):
        ParachuteFamily().prepare_records([gapped], [capsule.holdout])


def test_a_jittered_pendulum_record_in_memory_is_resampled_onto_its_median_step():
    from pendctl.diagnosis.pendulum import PendulumFamily

    rng = np.random.default_rng(1)
    t = np.cumsum(np.full(120, 0.051) * (1.0 + rng.uniform(-0.02, 0.02, 120)))  # 50-52 ms
    record = FlightData(time_s=t - t[0], theta_rad=np.cos(4.0 * (t - t[0])), name="cart")
    train, _, notes = PendulumFamily().prepare_records([record], [record])
    steps = np.diff(train[0].time_s)
    assert np.ptp(steps) < 1e-12 and steps[0] == pytest.approx(np.median(np.diff(t)), rel=1e-12)
    assert notes[0].startswith("cart: clock jitter (steps 0.0")
    assert f"onto the median step {np.median(np.diff(t)):.6g} s" in notes[0]
