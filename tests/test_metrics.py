"""Fit metrics on analytic signals: sinusoids with offsets, a damped sine, degenerate
records."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pendctl.identification import (
    dominant_frequency_fft,
    fit_metrics,
    fundamental_frequency,
    oscillation_amplitude,
    oscillation_period,
    rms,
    upward_zero_crossings,
)

PERIOD_S = 7.3
AMPLITUDE_RAD = 0.3


@pytest.mark.parametrize("dt_s", [0.01, 0.05])
@pytest.mark.parametrize("offset_rad", [0.0, 0.02])
def test_sinusoid_amplitude_and_period(dt_s, offset_rad):
    t = np.arange(0.0, 80.0, dt_s)
    theta = offset_rad + AMPLITUDE_RAD * np.sin(2 * np.pi * t / PERIOD_S + 0.4)
    # Parabolic peak refinement: error ~ A (w dt)^4; linear crossing interpolation at the
    # inflection point is nearly exact. Measured: amplitude 1.7e-8 (dt 0.05 s) and
    # 4.9e-13 (dt 0.01 s), period 1e-16, with or without the offset.
    assert oscillation_amplitude(t, theta) == pytest.approx(AMPLITUDE_RAD, rel=1e-6)
    assert oscillation_period(t, theta) == pytest.approx(PERIOD_S, rel=1e-6)
    assert fundamental_frequency(t, theta) == pytest.approx(1.0 / PERIOD_S, rel=1e-6)
    crossings, mean = upward_zero_crossings(t, theta)
    assert mean == pytest.approx(offset_rad, abs=1e-4)
    np.testing.assert_allclose(np.diff(crossings), PERIOD_S, rtol=1e-5)


def test_transient_excluded_by_t_start():
    t = np.arange(0.0, 100.0, 0.02)
    theta = AMPLITUDE_RAD * np.sin(2 * np.pi * t / PERIOD_S)
    theta = theta + np.where(t < 20.0, 1.5 * np.sin(2 * np.pi * t / 3.0), 0.0)
    assert oscillation_amplitude(t, theta) > 1.0
    assert oscillation_amplitude(t, theta, t_start_s=25.0) == pytest.approx(AMPLITUDE_RAD, rel=1e-6)
    assert oscillation_period(t, theta, t_start_s=25.0) == pytest.approx(PERIOD_S, rel=1e-6)


def test_damped_sine():
    sigma_1_s, omega_rad_s = 0.02, 2 * np.pi / 5.0
    t = np.arange(0.0, 40.0, 0.01)
    theta = np.exp(-sigma_1_s * t) * np.sin(omega_rad_s * t)
    # Window = whole periods: the largest peak (first) and deepest trough (first) are
    # inside it, at tan(w t) = w / sigma and half a period later.
    t_peak = math.atan(omega_rad_s / sigma_1_s) / omega_rad_s
    t_trough = t_peak + math.pi / omega_rad_s

    def value(tk):
        return math.exp(-sigma_1_s * tk) * math.sin(omega_rad_s * tk)

    expected = 0.5 * (value(t_peak) - value(t_trough))
    assert oscillation_amplitude(t, theta) == pytest.approx(expected, rel=1e-6)
    # The true crossings are exactly 2 pi / w apart; removing the window mean m (0.011
    # here) shifts each by about m / slope, which grows as the amplitude decays.
    # Measured 2.6e-4 relative over 8 periods (amplitude: 2.8e-9).
    assert oscillation_period(t, theta) == pytest.approx(2 * np.pi / omega_rad_s, rel=2e-3)


def test_degenerate_records_give_nan_without_raising():
    t = np.linspace(0.0, 10.0, 1001)
    for theta in (t.copy(), np.zeros_like(t), np.sin(2 * np.pi * t / 15.0)):
        # monotone; constant; less than one whole period (a single upward crossing)
        assert math.isnan(oscillation_amplitude(t, theta))
        assert math.isnan(oscillation_period(t, theta))
        assert math.isnan(fundamental_frequency(t, theta))
    assert math.isnan(oscillation_period(t[:1], t[:1]))
    with pytest.raises(ValueError, match="theta"):
        oscillation_period(t, t[:-1])


def test_fft_frequency_with_harmonics():
    t = np.arange(0.0, 146.0, 0.05)  # 20 periods
    f0 = 1.0 / PERIOD_S
    theta = 0.3 * np.sin(2 * np.pi * f0 * t) + 0.05 * np.sin(2 * np.pi * 3 * f0 * t + 1.0)
    # Hann window plus log-parabolic interpolation: bias far below one bin (1/146 Hz).
    assert dominant_frequency_fft(t, theta) == pytest.approx(f0, rel=1e-3)
    assert oscillation_period(t, theta) == pytest.approx(PERIOD_S, rel=1e-5)


def test_fit_metrics_layout_and_values():
    t = np.arange(0.0, 146.0, 0.01)
    measured = {
        "theta_rad": 0.30 * np.sin(2 * np.pi * t / PERIOD_S),
        "v_down_air_fps": np.full_like(t, 30.0),
    }
    simulated = {
        "theta_rad": 0.33 * np.sin(2 * np.pi * 1.02 * t / PERIOD_S),
        "v_down_air_fps": np.full_like(t, 30.5),
    }
    out = fit_metrics(t, measured, simulated, t_start_s=10.0)
    assert set(out) == {"theta_rad", "v_down_air_fps"}
    assert set(out["theta_rad"]) == {"rms", "amplitude_error_pct", "frequency_error_pct"}
    assert set(out["v_down_air_fps"]) == {"rms"}
    assert out["theta_rad"]["amplitude_error_pct"] == pytest.approx(10.0, abs=1e-4)
    assert out["theta_rad"]["frequency_error_pct"] == pytest.approx(2.0, abs=1e-4)
    assert out["v_down_air_fps"]["rms"] == pytest.approx(0.5, rel=1e-12)
    # Array input with names gives the same numbers.
    z = np.stack([measured["theta_rad"], measured["v_down_air_fps"]], axis=1)
    y = np.stack([simulated["theta_rad"], simulated["v_down_air_fps"]], axis=1)
    out2 = fit_metrics(t, z, y, names=["theta_rad", "v_down_air_fps"], t_start_s=10.0)
    assert out2 == out
    # Same frequency, amplitude difference 0.03 over whole periods: rms = 0.03 / sqrt 2.
    t_whole = np.arange(0.0, 20 * PERIOD_S, PERIOD_S / 1000)
    diff = fit_metrics(
        t_whole,
        {"theta_rad": 0.30 * np.sin(2 * np.pi * t_whole / PERIOD_S)},
        {"theta_rad": 0.33 * np.sin(2 * np.pi * t_whole / PERIOD_S)},
    )
    assert diff["theta_rad"]["rms"] == pytest.approx(0.03 / math.sqrt(2.0), rel=1e-9)
    np.testing.assert_allclose(rms(np.array([[3.0, 1.0], [-3.0, 1.0]])), [3.0, 1.0])
    with pytest.raises(ValueError, match="names"):
        fit_metrics(t, z, y)
