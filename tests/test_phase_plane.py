"""Phase portraits (Figs. 10-12): convergence onto the cycle, equilibria, alpha and its rate,
and the paper's two qualitative claims in numbers."""

import math

import numpy as np
import pytest

import pendctl
from pendctl.analysis.phase_plane import (
    alpha_and_rate,
    configuration_comparison,
    phase_portrait,
)
from pendctl.models import air_relative
from pendctl.simulation import simulate

P = pendctl.preset("cdt311")


@pytest.fixture(scope="module")
def rotational():
    return phase_portrait(P, "rotational", duration_s=120.0)


@pytest.fixture(scope="module")
def comparison():
    return configuration_comparison(models=("rotational", "full"))


def test_all_trajectories_converge_to_the_cycle(rotational):
    pp = rotational
    assert pp.labels == ["inside", "inside", "near", "outside"]
    assert pp.theta_rad.shape == (4, pp.time_s.size) == pp.alpha_dot_rad_s.shape
    np.testing.assert_allclose(pp.final_amplitude_rad, pp.cycle.amplitude_rad, rtol=1e-3)
    # Inside starts grow, the outside start shrinks onto the same orbit.
    assert pp.initial_conditions[0, 0] < pp.cycle.amplitude_rad < pp.initial_conditions[3, 0]


def test_rotational_equilibria(rotational):
    """The origin is the only equilibrium: an unstable focus (b < 0, b^2 < 4 k1)."""
    eqs = rotational.equilibria
    assert [e["name"] for e in eqs] == ["origin"]
    assert eqs[0]["kind"] == "unstable focus" and not eqs[0]["stable"]
    assert all(re > 0 for re, _ in eqs[0]["eigenvalues"])


def test_rotational_alpha_is_eq13(rotational):
    pp = rotational
    V = math.sqrt(2 * P.q_ss_psf / P.rho_slug_ft3)
    tau = (P.L_ft - P.R_L_ft) / V
    np.testing.assert_allclose(pp.alpha_rad, pp.theta_rad + tau * pp.theta_dot_rad_s, atol=1e-12)
    dt = pp.time_s[1] - pp.time_s[0]
    fd = np.gradient(pp.alpha_rad[3], dt)[5:-5]
    np.testing.assert_allclose(pp.alpha_dot_rad_s[3][5:-5], fd, atol=2e-3)


def test_full_model_alpha_and_rate():
    run = simulate(P, "full", duration_s=60.0, dt_s=0.01, theta0_rad=0.3)
    alpha, alpha_dot = alpha_and_rate(P, run.states, "full")
    np.testing.assert_allclose(alpha, air_relative(run.states, P)["alpha_rad"], atol=1e-12)
    fd = np.gradient(alpha, 0.01)[2:-2]
    np.testing.assert_allclose(alpha_dot[2:-2], fd, atol=1e-3 * np.max(np.abs(fd)))


def test_full_portrait_and_glide_settling():
    """Pinned sign: the full model reaches its cycle and the glide trims are unstable. Printed
    Eq. 11 sign: a small disturbance settles onto a glide trim, theta -> 0, alpha -> alpha_o."""
    pp = phase_portrait(P, "full", initial_conditions=[[0.05, 0.0], [0.9, 0.0]], duration_s=500.0)
    np.testing.assert_allclose(pp.final_amplitude_rad, pp.cycle.amplitude_rad, rtol=1e-3)
    names = {e["name"]: e for e in pp.equilibria}
    assert set(names) == {"origin", "glide+", "glide-"}
    assert not any(e["stable"] for e in pp.equilibria)
    assert names["glide+"]["alpha_rad"] == pytest.approx(P.alpha_o, abs=1e-9)
    printed = phase_portrait(
        P, "full", initial_conditions=[[0.05, 0.0]], duration_s=500.0, eq11_sign=True
    )
    assert printed.cycle is None and printed.labels == ["start"]
    assert abs(printed.theta_rad[0, -1]) < 1e-6
    assert abs(printed.alpha_rad[0, -1]) == pytest.approx(P.alpha_o, abs=1e-6)
    assert {e["name"] for e in printed.equilibria if e["stable"]} == {"glide+", "glide-"}


@pytest.mark.slow
def test_cn_alpha_reduction_slightly_increases_the_amplitude(comparison):
    """Fig. 11: 25% lower C_N_alpha -> slightly larger cycle (measured +10.5% rotational,
    +10.6% full)."""
    for model in ("rotational", "full"):
        increase = comparison.ratio("CN_alpha -25%", model) - 1.0
        assert 0.0 < increase < 0.30


@pytest.mark.slow
def test_stable_configuration_reduces_the_amplitude_by_more_than_two(comparison):
    """Fig. 12: alpha_o = 0.1 rad -> amplitude reduced by a factor > 2 (measured ~3.0)."""
    for model in ("rotational", "full"):
        assert comparison.ratio("stable", model) < 0.5
    assert comparison.amplitude("cdt311", "rotational") == pytest.approx(0.2999, abs=2e-4)
    assert len(comparison.to_dict()["rows"]) == 6


@pytest.mark.slow
def test_bad_input_and_plot(rotational, comparison):
    with pytest.raises(ValueError, match="initial_conditions"):
        phase_portrait(P, initial_conditions=[[0.1, 0.0, 0.0]])
    with pytest.raises(ValueError, match="model"):
        phase_portrait(P, "pitch")
    import matplotlib

    matplotlib.use("Agg")
    ax_theta, ax_alpha = rotational.plot().axes.flat
    assert ax_theta.get_xlabel() == "theta [rad]" and ax_alpha.get_ylabel() == "alpha_dot [rad/s]"
    assert comparison.plot().axes[0, 0].get_ylabel().startswith("limit-cycle amplitude")
    assert "CN_alpha -25%" in repr(comparison)
