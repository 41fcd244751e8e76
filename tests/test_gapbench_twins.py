"""A sealed case against its no-effect twin (pendctl.gapbench.twins)."""

import math

import numpy as np
import pytest

from pendctl.gapbench.bench import BenchCase
from pendctl.gapbench.cases import make_case
from pendctl.gapbench.twins import twin_gaps


@pytest.mark.slow
def test_a_sensor_bias_adds_its_offset_to_the_twins_angle_residual():
    # The baseline has no angle offset to fit, so the bias b (1 + d (t/T - 1/2)) stays in
    # the angle residual: its normalised rms is sqrt(g_twin^2 + b^2 (1 + d^2/12) / var)
    # with var the recorded angle's variance, the twin's residual and the offset being
    # uncorrelated. The velocity channels do not see a bias.
    found = twin_gaps(BenchCase("sensor_bias", 1.0, 7), duration_s=60.0, prior=None)
    case = make_case("sensor_bias", 1.0, 7, 60.0, 60.0)
    b = math.radians(case.settings["sensor_bias"]["bias_deg"])
    d = case.settings["sensor_bias"]["drift_fraction"]
    expected = math.hypot(
        found["twin_channel_gaps_train"][0],
        b * math.sqrt(1 + d * d / 12) / np.std(case.train.theta_rad),
    )
    assert found["channel_gaps_train"][0] == pytest.approx(expected, rel=0.05)
    np.testing.assert_allclose(
        found["channel_gaps_train"][1:], found["twin_channel_gaps_train"][1:], rtol=0.05
    )
    assert found["gap_ratio"] > 1.2
    assert found["prior_chi2"] == found["twin_prior_chi2"] == 0.0
