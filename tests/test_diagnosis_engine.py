"""The generic diagnosis machinery: gap measure, effective sample size, localisation, STLSQ."""

import math

import numpy as np
import pytest

from pendctl.diagnosis.evidence import (
    channel_gaps,
    delta_bic,
    effective_sample_size,
    gap,
    localise,
)
from pendctl.diagnosis.evidence import spectral_lines as _spectral_lines
from pendctl.diagnosis.evidence import swing_share as _swing_share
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


@pytest.mark.slow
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


def test_delta_bic_counts_the_models_own_residual():
    """The effective size comes from the model's residual: slow structure it explains
    must not shrink the sample that judges it."""
    rng = np.random.default_rng(5)
    n = 4000
    t = np.arange(n) * 0.1
    white = 0.3 * rng.standard_normal((n, 1))
    slow = white + 1.0 * np.sin(2 * np.pi * t / 60.0)[:, None]
    k = 20
    expected = effective_sample_size(white[:, 0]) * math.log(
        np.mean(white**2) / np.mean(slow**2)
    ) + k * math.log(effective_sample_size(white[:, 0]))
    assert delta_bic(white, slow, k) == pytest.approx(expected, rel=1e-12)
    # White residual: n_eff ~ N, so the evidence is ~ N ln(0.3^2 / (0.3^2 + 0.5)).
    assert delta_bic(white, slow, k) == pytest.approx(n * math.log(0.09 / 0.59), rel=0.1)
    # The baseline's n_eff (dominated by the 60-s wave) would have discounted it >10x.
    assert effective_sample_size(slow[:, 0]) < 0.1 * n
    # A model that does nothing but spend parameters is penalised by k ln(n_eff).
    assert delta_bic(white, white, k) == pytest.approx(
        k * math.log(effective_sample_size(white[:, 0])), rel=1e-12
    )


def _ar1(rng, n, phi, gain):
    """Two channels of stationary AR(1) noise x_i = phi x_(i-1) + gain e_i."""
    e = rng.standard_normal((n, 2))
    x = np.empty_like(e)
    x[0] = gain * e[0] / np.sqrt(1.0 - phi**2)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + gain * e[i]
    return x


@pytest.mark.slow
def test_spectral_lines_find_a_line_but_not_colored_noise():
    rng = np.random.default_rng(6)
    dt, n, f0 = 0.1, 3000, 1 / 14
    false_lines = 0
    for _ in range(20):  # AR(1), correlation time ~1 s, plus white noise
        v = _ar1(rng, n, 0.9, 0.44) + rng.standard_normal((n, 2))
        false_lines += any(ln["significant"] for ln in _spectral_lines(v, dt, f0, "ab", 0.01))
    assert false_lines <= 1
    t = np.arange(n) * dt
    v = rng.standard_normal((n, 2))
    v[:, 1] += np.sqrt(2) * np.sin(2 * np.pi * 3.5 * f0 * t + 0.3)  # rms 1, the noise's
    lines = _spectral_lines(v, dt, f0, "ab", 0.01)
    assert not lines[0]["significant"]
    assert lines[1]["significant"]
    assert lines[1]["f_hz"] == pytest.approx(3.5 * f0, abs=1.0 / (n * dt))
    # Half the channel's power is the line; the Hann window keeps ~all of it in +/- 2 bins.
    assert lines[1]["share"] == pytest.approx(0.5, abs=0.05)


@pytest.mark.slow
def test_spectral_lines_ignore_the_red_edge_of_a_short_record():
    # A 120-s record of slow AR(1) noise (correlation time 10 s) plus white noise: the
    # spectrum falls steeply at the low end, where a one-sided neighbourhood would see
    # lines. Family-wise level 0.01 per record: at most one false line in 20 records.
    rng = np.random.default_rng(8)
    dt, n, f0 = 0.1, 1200, 1 / 12
    false_lines = 0
    for _ in range(20):
        v = _ar1(rng, n, 0.99, 1.0) + 2.0 * rng.standard_normal((n, 2))
        false_lines += any(ln["significant"] for ln in _spectral_lines(v, dt, f0, "ab", 0.01))
    assert false_lines <= 1


def test_swing_share_marks_the_swing_and_its_harmonics_only():
    dt, n, f0 = 0.1, 2000, 0.075  # f0 on a bin: 15 bins of 0.005 Hz
    angle = 0.4 * np.sin(2 * np.pi * f0 * np.arange(n) * dt)
    assert _swing_share(angle, dt, f0) == pytest.approx(1.0, abs=1e-9)
    assert _swing_share(angle, dt, 3 * f0) == pytest.approx(1.0, abs=1e-9)  # f / 3 = f0
    # Two bins off the peak is the Hann window's first zero; 0.06 Hz (three bins off) is
    # a different motion (an out-of-plane swing), not the swing's own line.
    assert _swing_share(angle, dt, 0.06) < 1e-3
