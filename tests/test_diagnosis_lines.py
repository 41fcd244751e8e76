"""The spectral-line test: its null law, its family-wise level on coloured noise of any
correlation time, and its power and line-power estimate on a known sinusoid."""

import math

import numpy as np
import pytest
from scipy.signal import lfilter
from scipy.stats import binomtest, f, kstest

from pendctl.diagnosis.evidence import spectral_lines
from pendctl.diagnosis.evidence.lines import harmonic_f_test


def _gauss_markov(rng, n, dt, tau_s, channels=3):
    """Stationary first-order Gauss-Markov noise of correlation time ``tau_s``, unit
    variance (exact discretisation), plus a white floor of 0.1."""
    phi = math.exp(-dt / tau_s)
    e = rng.standard_normal((n, channels)) * math.sqrt(1.0 - phi**2)
    e[0] /= math.sqrt(1.0 - phi**2)
    return lfilter([1.0], [1.0, -phi], e, axis=0) + 0.1 * rng.standard_normal((n, channels))


def test_f_statistic_follows_f_2_12_on_white_noise():
    """Seven Slepian tapers: F(2, 12) at every frequency away from 0 and Nyquist."""
    rng = np.random.default_rng(3)
    F, _, k = harmonic_f_test(rng.standard_normal((1024, 40)))
    assert k == 7
    sample = F[100:400:20].ravel()  # bins 20 apart: well beyond the 8-bin bandwidth
    assert kstest(sample, f(2, 2 * k - 2).cdf).pvalue > 0.01


def test_f_statistic_cancels_a_red_spectrum():
    """Noise with a 1-s correlation time (the spectrum falls 30-fold over the band): the
    F law is the same as on white noise, unlike the periodogram's."""
    rng = np.random.default_rng(4)
    F, _, k = harmonic_f_test(_gauss_markov(rng, 2048, 0.1, 1.0, channels=40))
    sample = F[60:900:40].ravel()
    assert kstest(sample, f(2, 2 * k - 2).cdf).pvalue > 0.01


@pytest.mark.slow
@pytest.mark.parametrize(("tau_s", "dt", "duration_s"), [(0.2, 0.05, 60.0), (3.0, 0.1, 120.0)])
def test_family_wise_level_holds_for_coloured_noise(tau_s, dt, duration_s):
    """200 records without a line, three channels, level 0.05 over the whole band: the
    rejection rate is within the 99 % binomial range of 5 %."""
    rng = np.random.default_rng(int(10 * tau_s))
    n = int(round(duration_s / dt))
    rejected = 0
    for _ in range(200):
        lines = spectral_lines(_gauss_markov(rng, n, dt, tau_s), dt, 1 / 14, "abc", 0.05)
        rejected += any(ln["p_value"] < 0.05 for ln in lines)
    assert binomtest(rejected, 200, 0.05).pvalue > 0.01


def test_a_line_in_red_noise_is_found_with_its_power():
    rng = np.random.default_rng(7)
    dt, n, f0 = 0.1, 3000, 1 / 14
    v = _gauss_markov(rng, n, dt, 3.0, channels=2)
    t = np.arange(n) * dt
    amplitude = 1.5  # power 1.1 against the unit-variance noise
    v[:, 1] += amplitude * np.sin(2 * np.pi * 0.2371 * t + 0.4)
    lines = spectral_lines(v, dt, f0, "ab", 0.01)
    assert not lines[0]["significant"] and lines[0]["p_value"] > 0.01
    assert lines[1]["significant"] and lines[1]["p_value"] < 1e-3
    assert lines[1]["f_hz"] == pytest.approx(0.2371, abs=1.0 / (n * dt))
    # Share: the sinusoid's power A^2 / 2 over the channel's variance, within the ~10 %
    # the line's offset from the Fourier grid (0.13 bin) costs the tapers' gain.
    expected = amplitude**2 / 2 / np.var(v[:, 1])
    assert lines[1]["share"] == pytest.approx(expected, rel=0.15)


@pytest.mark.slow
def test_band_maximum_of_white_noise_is_at_the_nominal_level():
    """Gaussian white noise, 1000 records of one channel: the family-wise rejection rate
    at 0.05 over ~500 Fourier frequencies is within the 99 % binomial range of 5 %."""
    rng = np.random.default_rng(12)
    x = rng.standard_normal((1024, 1000))
    rejected = sum(
        spectral_lines(x[:, [j]], 0.1, 0.05, "a", 0.05)[0]["p_value"] < 0.05 for j in range(1000)
    )
    assert binomtest(rejected, 1000, 0.05).pvalue > 0.01
