"""Modes of the 3-D dumbbell (pendctl.analysis.spatial) for cdt311: the planar cycle's
Floquet multipliers by shooting against the planar model and a compiled flight started
slightly out of plane, and steady coning against the same flight's end.

Shooting in 3-D and the compiled flight take several seconds: the module is slow.
"""

from __future__ import annotations

import numpy as np
import pytest

from pendctl.analysis import spatial as A

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cycle(cdt311_params, cdt311_limit_cycles):
    return A.embedded_planar_cycle(cdt311_params, planar=cdt311_limit_cycles["full"])


@pytest.fixture(scope="module")
def flight(cdt311_params, cycle):
    """1200 s from the cycle's section point with phi_dot = 1e-10 rad/s."""
    return A.transverse_growth_from_simulation(
        cdt311_params, cycle, phi_dot0_rad_s=1e-10, small_rad_s=1e-5
    )


def test_in_plane_block_is_the_planar_model(cycle):
    """The 3-D field's in-plane multipliers are those of the planar model's own field
    (``find_limit_cycle(params, "full")`` of the shared fixture, which the embedded cycle
    started from)."""
    planar = cycle.planar
    assert planar.model == "full" and cycle.converged and cycle.residual < 1e-8
    np.testing.assert_allclose(cycle.period_s, planar.period_s, rtol=1e-9)
    np.testing.assert_allclose(
        np.sort(np.abs(cycle.in_plane_multipliers)),
        np.sort(np.abs(planar.floquet_multipliers)),
        rtol=1e-6, atol=1e-12,
    )  # fmt: skip
    # Reflection y -> -y: the monodromy matrix has no in-plane / out-of-plane coupling.
    M = cycle.monodromy
    assert np.abs(M[np.ix_(A.IN_PLANE, A.OUT_OF_PLANE)]).max() < 1e-12
    assert np.abs(M[np.ix_(A.OUT_OF_PLANE, A.IN_PLANE)]).max() < 1e-12
    # Rotation about the vertical maps the cycle to a cycle: an out-of-plane multiplier 1.
    assert abs(cycle.out_of_plane_multipliers[0] - 1.0) < 1e-8


def test_out_of_plane_multiplier_matches_the_flight(cycle, flight):
    """The pendulum plane is transversely unstable; the flight's spin grows at its rate."""
    mu = abs(cycle.transverse_multiplier)
    assert not cycle.transversely_stable and mu > 1.0
    assert flight.periods_fitted >= 4
    assert abs(flight.growth_per_period / mu - 1.0) < 1e-3


def test_coning_is_where_the_flight_settles(cdt311_params, flight):
    """Solved from a rough guess, the relative equilibrium is the flight's final cone, and
    the flight's approach to it decays at the coning's leading Floquet multiplier."""
    co = A.coning_solution(cdt311_params, guess=[0.3, 0.45, 0.0, 3.0, 31.0])
    assert co.residual < 1e-10 and co.stable and co.converged
    assert abs(co.cone_angle_rad - flight.final_cone_angle_rad) < 1e-7
    omega_sin2 = co.rotation_rate_rad_s * np.sin(co.cone_angle_rad) ** 2
    assert abs(omega_sin2 - flight.final_spin_rad_s) < 1e-8
    # The orbit's period is the rotation's, and its trivial multiplier is 1.
    np.testing.assert_allclose(co.period_s, 2 * np.pi / abs(co.rotation_rate_rad_s), rtol=1e-9)
    assert abs(co.floquet_multipliers[0] - 1.0) < 1e-8
    # Decay of |spin - final| per coning period, fitted where it is small but above rounding.
    t, err = flight.time_s, np.abs(flight.spin_rad_s - flight.spin_rad_s[-1])
    T = co.period_s
    k = np.arange(int(t[-1] // T))
    peaks = np.array([err[(t >= j * T) & (t < (j + 1) * T)].max() for j in k])
    start = int(np.argmax(peaks))
    use = (k > start) & (peaks < 1e-3) & (peaks > 1e-9)
    slope = np.polyfit(k[use], np.log(peaks[use]), 1)[0]
    assert np.count_nonzero(use) >= 8
    assert abs(slope / np.log(abs(co.floquet_multipliers[1])) - 1.0) < 0.05


def test_bad_input(cdt311_params, cycle):
    with pytest.raises(ValueError, match="phi_dot0_rad_s: must be > 0"):
        A.transverse_growth_from_simulation(cdt311_params, cycle, phi_dot0_rad_s=0.0)
    with pytest.raises(ValueError, match="guess: expected five"):
        A.coning_solution(cdt311_params, guess=[0.3, 0.4])
