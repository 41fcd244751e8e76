"""The model core against golden arrays pinned before the models shared one integrator.

``tests/data/golden/kernels.npz`` holds states computed by the earlier, separately
written kernels (one Dormand-Prince loop per model) on the cases rebuilt below; see
tests/data/golden/README.md. The model core must reproduce them bit for bit: the same
formulas evaluated in the same order, stepped by the same tableau.
"""

from pathlib import Path

import numpy as np
import pytest

import pendctl
from pendctl.aero import example_database
from pendctl.model import augmented as A
from pendctl.model import pendulum as PK
from pendctl.model.integrator import integrate_batch
from pendctl.model.planar import N_P
from pendctl.simulation import Simulator, Wind

GOLDEN = np.load(Path(__file__).parent / "data" / "golden" / "kernels.npz")


@pytest.fixture(scope="module")
def params():
    return pendctl.preset("cdt311")


def _same(actual, name):
    expected = GOLDEN[name]
    assert actual.shape == expected.shape
    # Bit for bit: any difference means the arithmetic changed.
    np.testing.assert_array_equal(actual, expected)


def test_full_model(params):
    sim = Simulator(params, "full", duration_s=60.0, dt_s=0.1)
    states = sim.run()
    _same(states, "full_default")
    outputs = sim.outputs(states)
    _same(np.stack([outputs[k] for k in sorted(outputs)]), "full_default_outputs")
    S0 = GOLDEN["full_batch_S0"]
    _same(sim.run(sim.pack(GOLDEN["full_batch_A"]), S0), "full_batch")


def test_full_model_with_wind_density_tables_and_eq11_sign(params):
    t = np.arange(0, 61, 0.5)
    wind = Wind(t, 3 * np.sin(0.2 * t), 0.5 * np.cos(0.1 * t))
    sim = Simulator(
        params, "full", duration_s=60.0, dt_s=0.2, wind=wind, density="standard",
        altitude0_ft=8000.0, aero=example_database(), eq11_sign=True,
    )  # fmt: skip
    states = sim.run()
    _same(states, "full_wind_std_tab_eq11")
    outputs = sim.outputs(states)
    _same(np.stack([outputs[k] for k in sorted(outputs)]), "full_wind_std_tab_eq11_outputs")


def test_rotational_model(params):
    S0 = np.column_stack([np.linspace(0.01, 0.5, 4), np.zeros(4)])
    _same(Simulator(params, "rotational", duration_s=60.0, dt_s=0.1).run(S0=S0), "rot_batch")
    sim = Simulator(
        params, "rotational", duration_s=60.0, dt_s=0.1, aero=example_database(), eq11_sign=True
    )
    _same(sim.run(S0=S0), "rot_tab_eq11")


def test_public_simulate(params):
    run = pendctl.simulate(params, model="full", duration_s=30.0, theta0_rad=0.1)
    _same(run.theta_rad, "simulate_full_theta")


def test_augmented_model_every_candidate_term():
    Q, S0 = GOLDEN["aug_Q"], GOLDEN["aug_S0"]
    assert Q.shape[1] == A.N_Q and Q.shape[0] == 10
    wt = np.arange(0, 41, 1.0)
    U = np.empty((Q.shape[0], 2, wt.size))
    U[:, 0], U[:, 1] = 2 * np.sin(0.3 * wt), 0.3 * np.cos(0.2 * wt)
    aux = (0.0, 1.0, *(np.empty(0),) * 6)
    S0 = A.start_lag_states(S0, Q, U, aux)
    Y = integrate_batch(A.aug_deriv, S0, Q, U, aux, 0.05, 800, 2, runner=A.run_augmented)
    _same(Y, "aug")


def test_augmented_model_with_no_extras_is_the_full_model(params):
    """Every candidate term off: the augmented model is the full one (independent check)."""
    sim = Simulator(params, "full", duration_s=40.0, dt_s=0.1)
    aug = sim.with_model("augmented")
    S0 = np.zeros((1, A.N_AUG))
    S0[0, :6] = sim.default_initial_state(theta0_rad=0.2)
    Q = np.zeros((1, A.N_Q))
    Q[0, :N_P] = sim.P0
    np.testing.assert_allclose(
        aug.run(Q, S0)[0, :, :6], sim.run(S0=S0[:, :6])[0], rtol=0, atol=1e-12
    )


def test_pendulum_model_forward_and_backward():
    Q, S0 = GOLDEN["pend_Q"], GOLDEN["pend_S0"]
    _same(PK.simulate_batch(S0, Q, 0.002, 5, 500, 20), "pend_serial")
    _same(PK.simulate_batch(np.tile(S0, (3, 1)), np.tile(Q, (3, 1)), 0.002, 5, 500, 20),
          "pend_parallel")  # fmt: skip


@pytest.mark.slow
def test_an_ad_hoc_right_hand_side_runs_without_an_entry_point():
    """integrate_batch compiles the generic batch for a right-hand side it is handed; the
    pendulum model that way equals its cached entry point bit for bit (the smallest model
    keeps the compilation short)."""
    Q, S0 = GOLDEN["pend_Q"], GOLDEN["pend_S0"]
    U = np.empty((S0.shape[0], 0, 0))
    generic = integrate_batch(PK.pendulum_deriv, S0, Q, U, (0.0,), 0.002, 400, 20)
    cached = integrate_batch(
        PK.pendulum_deriv, S0, Q, U, (0.0,), 0.002, 400, 20, runner=PK.run_pendulum
    )
    np.testing.assert_array_equal(generic, cached)
