"""The generic diagnosis machinery: gap measure, effective sample size, localisation, STLSQ."""

import math

import numpy as np
import pytest

from pendctl.diagnosis.engine import channel_gaps, effective_sample_size, gap, localise
from pendctl.diagnosis.sparse import stlsq


def test_gap_measure_analytic():
    t = np.linspace(0, 10, 1001)
    z = np.column_stack([np.sin(t), 2 * np.cos(t)])
    assert gap(z, z) == 0.0
    # The record's mean as the model: each channel's normalised error is exactly 1.
    assert gap(z, np.tile(z.mean(axis=0), (t.size, 1))) == pytest.approx(1.0, rel=1e-12)
    # Error of 10 % of the first channel's std only: sqrt((0.01 + 0) / 2).
    y = z.copy()
    y[:, 0] += 0.1 * z[:, 0].std()
    assert gap(z, y) == pytest.approx(math.sqrt(0.01 / 2), rel=1e-12)
    np.testing.assert_allclose(channel_gaps(z, y), [0.1, 0.0], atol=1e-12)


def test_gap_pools_records_by_sums():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(300, 2)), rng.normal(size=(500, 2))
    ya, yb = a + 0.1, b - 0.2
    z, y = np.vstack([a, b]), np.vstack([ya, yb])
    slices = [slice(0, 300), slice(300, 800)]
    sse = 300 * 0.01 + 500 * 0.04
    sst = np.sum((a - a.mean(0)) ** 2, 0) + np.sum((b - b.mean(0)) ** 2, 0)
    assert gap(z, y, slices) == pytest.approx(math.sqrt(np.mean(sse / sst)), rel=1e-12)


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9])
def test_effective_sample_size_of_ar1(phi):
    """AR(1): N_eff = N (1 - phi) / (1 + phi)."""
    rng = np.random.default_rng(1)
    n = 40000
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    expected = n * (1 - phi) / (1 + phi)
    assert effective_sample_size(x) == pytest.approx(expected, rel=0.15)


def test_localise_flags_a_burst_but_not_stationary_noise():
    rng = np.random.default_rng(3)
    t = np.arange(0, 300, 0.1)
    angle = 0.3 * np.sin(2 * np.pi * t / 14)
    rate = 0.3 * 2 * np.pi / 14 * np.cos(2 * np.pi * t / 14)
    false_alarms = 0
    for k in range(10):
        v = rng.standard_normal((t.size, 2)) * [0.01, 0.3]
        loc = localise(t, v, ("a", "b"), np.array([0.2, 1.0]), angle, rate, 1 / 14, seed=k)
        false_alarms += any(w["significant"] for w in loc["time_windows"])
    assert false_alarms <= 1  # alpha = 1 % per breakdown
    v = rng.standard_normal((t.size, 2)) * [0.01, 0.3]
    # The paper's first 15-30 s mismatch, large enough to be material (> 1.5x its share).
    v[t < 30, 0] += 0.1 * np.sin(2 * np.pi * t[t < 30] / 14)
    loc = localise(t, v, ("a", "b"), np.array([0.2, 1.0]), angle, rate, 1 / 14)
    assert loc["time_windows"][0]["significant"]
    assert not any(w["significant"] for w in loc["time_windows"][2:])
    assert loc["channels"]["a"]["share"] + loc["channels"]["b"]["share"] == pytest.approx(1.0)


def test_localise_finds_a_harmonic():
    rng = np.random.default_rng(4)
    t = np.arange(0, 300, 0.1)
    f0 = 1 / 14
    angle = 0.3 * np.sin(2 * np.pi * f0 * t)
    rate = np.gradient(angle, t)
    v = 0.002 * rng.standard_normal((t.size, 1)) + 0.01 * np.sin(2 * np.pi * 3 * f0 * t)[:, None]
    loc = localise(t, v, ("theta",), np.array([0.2]), angle, rate, f0)
    by_h = {f["harmonic"]: f for f in loc["frequency"]}
    assert by_h[3]["significant"] and by_h[3]["share"] > 0.5
    assert not by_h[2]["significant"]


def test_stlsq_recovers_a_sparse_law():
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, (2000, 5))
    y = 2.0 * x[:, 1] - 0.7 * x[:, 3] ** 1 + 0.01 * rng.standard_normal(2000)
    coef = stlsq(x, y, threshold=0.1)
    assert np.nonzero(coef)[0].tolist() == [1, 3]
