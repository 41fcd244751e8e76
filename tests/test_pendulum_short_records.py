"""Short free swings of a laboratory pendulum: a few periods released at large angles,
angle only, the first half swing possibly held or guided by the hand.

The records are made for the purpose with the laboratory-pendulum model
(``pendctl.model.pendulum`` through the one integrator); expected values are the
parameters put in and, for the release, the rigid pendulum's half period
``2 K(sin^2(A/2)) / omega0`` (scipy's elliptic integral), not the code under test.
"""

import math

import numpy as np
import pytest
from scipy.special import ellipk

from pendctl.diagnosis import diagnose
from pendctl.diagnosis.pendulum import PendulumFamily, simulate_pendulum
from pendctl.diagnosis.pendulum.release import free_swing_start, swing_period_s
from pendctl.flightdata import FlightData

OMEGA0, C_VISCOUS, DT, NOISE_RAD = 7.0, 0.05, 0.01, 1e-3


def _swing(theta0_deg, duration_s, seed, *, mu=0.0, bias=0.0, hand_per_s=0.0, hold_s=0.0):
    """A free swing released from rest at ``theta0_deg``, angle only, white noise.

    ``hand_per_s``: the hand brakes the first half swing (extra viscous damping until the
    first rest); ``hold_s``: the pendulum is held at the release angle that long first.
    """
    t = np.arange(0.0, duration_s + 1e-9, DT)
    th0 = math.radians(theta0_deg)
    th, w = simulate_pendulum(t, th0, 0.0, OMEGA0, C_VISCOUS + hand_per_s, mu_rad_s2=mu)
    if hand_per_s:
        k = int(np.flatnonzero((w[:-1] < 0) & (w[1:] >= 0))[0]) + 1
        free, _ = simulate_pendulum(t[k:], th[k], w[k], OMEGA0, C_VISCOUS, mu_rad_s2=mu)
        th = np.concatenate([th[:k], free])
    if hold_s:
        k = int(round(hold_s / DT))
        th = np.concatenate([np.full(k, th0), th[: t.size - k]])
    noise = np.random.default_rng(seed).normal(0.0, NOISE_RAD, t.size)
    return FlightData(time_s=t, theta_rad=th + bias + noise, name=f"swing{theta0_deg}")


def _half_period_s(amplitude_rad):
    return 2.0 * ellipk(math.sin(amplitude_rad / 2.0) ** 2) / OMEGA0


def test_free_start_of_a_held_and_of_a_free_release():
    """Held 0.4 s at 150 deg: the free swing starts at the turning point half a period
    after the release; released at the first sample, the record is free throughout."""
    a = math.radians(150.0)
    free = free_swing_start(_swing(150, 4.0, 1))
    assert free.index == 0 and free.deviation_rad < 0.5 * free.tolerance_rad
    # Held: the free swing starts at the release, a turning point at rest (to a sample).
    held = free_swing_start(_swing(150, 4.0, 1, hold_s=0.4))
    assert held.index == round(0.4 / DT) and held.turning_point_s == pytest.approx(0.4, abs=DT)
    assert held.deviation_rad > 3.0 * held.tolerance_rad
    # Braked by the hand: free from the first turning point after the release, half a
    # period T(A)/2 later; the viscous loss over that half swing with the hand's extra
    # 1.5 / s (c T / 4 = 0.4) keeps the amplitude between 0.6 A and A there.
    a70 = math.radians(70.0)
    braked = free_swing_start(_swing(70, 4.0, 2, hand_per_s=1.5))
    assert _half_period_s(0.6 * a70) < braked.turning_point_s < _half_period_s(a70)
    assert braked.index == int(np.ceil(braked.turning_point_s / DT))
    # The period at the start: the first whole cycle inside the record, between the
    # first and third rests after the release, from the noise-free rate's sign changes
    # (T/T0 = 1.6 there, against 1.76 at 150 deg).
    t = np.arange(0.0, 4.0, DT)
    _, w = simulate_pendulum(t, a, 0.0, OMEGA0, C_VISCOUS)
    i = np.flatnonzero(np.signbit(w[1:-1]) != np.signbit(w[2:])) + 1
    rests = t[i] - w[i] * DT / (w[i + 1] - w[i])
    assert swing_period_s(_swing(150, 4.0, 1)) == pytest.approx(rests[2] - rests[0], rel=3e-3)


def test_a_record_too_short_says_what_it_needs():
    """1 s at 70 deg holds one turning point (at T/2 = 0.49 s)."""
    short = _swing(70, 1.0, 4)
    long = [_swing(150, 4.0, 1), _swing(110, 4.0, 3)]
    with pytest.raises(ValueError) as err:
        PendulumFamily().check_records(long, [short])
    msg = str(err.value)
    assert msg.startswith("swing70: needs at least 3 turning points")
    assert "this one has 1 in 1 s" in msg
    # Two periods of the 70-deg swing, T = 0.98 s: the three turning points at 1.5 T.
    period = 2 * _half_period_s(math.radians(70.0))
    need = float(msg.rsplit("reaches them after ", 1)[1].split(" s")[0])
    assert need == pytest.approx(2 * period, rel=0.05)
    with pytest.raises(ValueError, match="needs at least 3 turning points"):
        diagnose(long, [short], model="pendulum")


@pytest.mark.slow
def test_short_large_swings_name_the_added_effect_in_every_fold():
    """4-s swings at 70 and 150 deg (4 and 2.5 periods), the 70-deg one braked by the
    hand over its first half swing, the 150-deg one held for 0.3 s before its release;
    holdout at 110 deg; viscous + Coulomb damping (mu 0.3 rad/s^2: 0.024 rad per cycle,
    next to the viscous 0.05 / s). With three records each is held out in turn."""
    mu = 0.3
    train = [_swing(70, 4.0, 2, mu=mu, hand_per_s=1.5), _swing(150, 4.0, 1, mu=mu, hold_s=0.3)]
    holdout = [_swing(110, 4.0, 3, mu=mu)]
    result = diagnose(
        train, holdout, model="pendulum", effects=["coulomb_friction", "quadratic_drag"]
    )
    assert result.verdict["effect"] == "coulomb_friction"
    assert result.verdict["confidence"] == "high"
    assert result.verdict["shrink_holdout_pct"] > 50.0
    # Within 1 % (the tanh smoothing of the candidate and the data differ: <= 0.1 %).
    assert result.ranking[0].parameters["mu_rad_s2"] == pytest.approx(mu, rel=0.01)
    assert result.baseline["parameters"]["omega0_rad_s"] == pytest.approx(OMEGA0, rel=1e-3)
    cut = [n for n in result.notes if "no free swing" in n]
    assert [n.split(":")[0] for n in cut] == ["swing70", "swing150"]
    # Fitted from the release at 0.3 s (to the sample after the fitted turning point).
    start_s = float(cut[1].rsplit("fitted from ", 1)[1].rstrip(" s"))
    assert 0.3 <= start_s <= 0.3 + 1.5 * DT
    cv = result.verdict["cross_validation"]
    assert cv["effect"] == "coulomb_friction" and cv["folds"] == 3 and cv["agree"] == 3
    assert cv["held_out"] == ["swing70", "swing150", "swing110"]
    # The last fold is the run's own split.
    assert cv["shrink_holdout_pct"][2] == pytest.approx(result.verdict["shrink_holdout_pct"], abs=1)
    assert min(cv["shrink_holdout_pct"]) > 50.0
    assert any("3 of 3 folds agree on coulomb_friction" in n for n in result.notes)


def test_records_on_nearly_equal_steps_share_one_grid():
    """Two jittered clocks resampled by the reader onto their own median steps (0.051
    and 0.0509 s): both are simulated on the smaller step, the other resampled, noted."""
    a = _swing(110, 4.0, 5).resample(0.051)
    b = _swing(70, 4.0, 6).resample(0.0509)
    train, holdout, notes = PendulumFamily().prepare_records([a], [b])
    assert train[0].dt_s == pytest.approx(0.0509, rel=1e-9) and holdout[0] is b
    assert notes == [
        "swing110: resampled (linearly) from its step 0.051 s onto the common step "
        "0.0509 s of the records"
    ]
    # A real difference (here 2 to 1) is left for check_records to refuse.
    c = _swing(70, 4.0, 6).resample(0.02)
    assert PendulumFamily().prepare_records([a], [c])[1][0] is c
