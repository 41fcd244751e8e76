"""DFT of theta: analytic multi-harmonic signals, and the simulated cdt311 history against the
exact Fourier coefficients of the shooting cycle."""

import math

import numpy as np
import pytest

import pendctl
from pendctl.analysis.limit_cycle import find_limit_cycle
from pendctl.analysis.spectrum import theta_spectrum
from pendctl.simulation import simulate

P = pendctl.preset("cdt311")


@pytest.mark.parametrize("f0", [0.0675, 0.0722, 0.07311])
def test_analytic_three_harmonic_signal(f0):
    t = np.arange(0.0, 900.0, 0.1)
    rng = np.random.default_rng(1)
    y = (
        0.3 * np.sin(2 * np.pi * f0 * t + 0.3)
        + 0.02 * np.sin(2 * np.pi * 2 * f0 * t + 1.0)
        + 0.01 * np.sin(2 * np.pi * 3 * f0 * t - 0.4)
        + 0.05  # an offset, removed before the transform
        + 1e-4 * rng.standard_normal(t.size)
    )
    sp = theta_spectrum(t, y, t_start_s=0.0)
    assert sp.fundamental_hz == pytest.approx(f0, rel=1e-4)
    assert sp.second_hz == pytest.approx(2 * f0, rel=1e-4)
    assert sp.third_hz == pytest.approx(3 * f0, rel=1e-4)
    assert sp.fundamental_amplitude_rad == pytest.approx(0.3, rel=1e-3)
    assert sp.second_amplitude_rad == pytest.approx(0.02, rel=1e-2)
    assert sp.third_amplitude_rad == pytest.approx(0.01, rel=1e-2)
    assert sp.harmonic_ratios == pytest.approx((0.02 / 0.3, 0.01 / 0.3), rel=1e-2)
    assert sp.second_detected and sp.third_detected


@pytest.mark.parametrize("model", ["rotational", "full"])
def test_simulated_cdt311_against_the_shooting_cycle(model):
    lc = find_limit_cycle(P, model)
    run = simulate(P, model=model, duration_s=900.0, theta0_rad=0.05, dt_s=0.1)
    sp = theta_spectrum(run.time_s, run.theta_rad, t_start_s=300.0)
    assert sp.fundamental_hz == pytest.approx(1.0 / lc.period_s, rel=1e-4)  # brief: 0.5%
    assert sp.third_hz == pytest.approx(3.0 / lc.period_s, rel=1e-4)
    # Leakage-free Fourier amplitudes of the orbit (uniform samples over exactly one period).
    exact = lc.fourier_amplitudes(3)
    assert sp.fundamental_amplitude_rad == pytest.approx(exact[0], rel=2e-3)
    assert sp.third_amplitude_rad == pytest.approx(exact[2], rel=2e-2)
    # Odd symmetry: no second harmonic, only window leakage at 2 f.
    assert sp.third_detected and not sp.second_detected
    assert sp.second_hz == pytest.approx(2 * sp.fundamental_hz, rel=1e-12)
    assert sp.second_amplitude_rad < 1e-4 * sp.fundamental_amplitude_rad
    assert exact[1] < 1e-10


def test_to_dict_and_plot():
    t = np.arange(0.0, 600.0, 0.05)
    sp = theta_spectrum(t, np.sin(2 * math.pi * 0.07 * t) + 0.1 * np.sin(2 * math.pi * 0.21 * t))
    d = sp.to_dict()
    assert {"fundamental_hz", "second_hz", "third_hz"} <= set(d)
    assert d["third_detected"] and not d["second_detected"]
    assert sp.t_start_s == pytest.approx(200.0, abs=0.05)  # default: a third of the record
    import matplotlib

    matplotlib.use("Agg")
    ax = sp.plot().axes[0, 0]
    assert ax.get_xlabel() == "frequency [Hz]" and "amplitude" in ax.get_ylabel()


def test_bad_input():
    t = np.arange(0.0, 100.0, 0.1)
    with pytest.raises(ValueError, match="time_s"):
        theta_spectrum(np.r_[t[:10], t[11:]], np.sin(np.r_[t[:10], t[11:]]))
    with pytest.raises(ValueError, match="theta_rad"):
        theta_spectrum(t, np.sin(t)[:-1])
    with pytest.raises(ValueError, match="t_start_s"):
        theta_spectrum(t, np.sin(t), t_start_s=99.5)
    with pytest.raises(ValueError, match="theta_rad"):
        theta_spectrum(t, np.where(t > 50, np.nan, 0.0))
