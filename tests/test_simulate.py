"""The simulator: limit cycles against an independent formulation, physics checks, batch mode."""

import numpy as np
import pytest

import pendctl
from pendctl.aero import TabulatedAero
from pendctl.simulation import (
    THETA_LIMIT_RAD,
    SimulationError,
    Simulator,
    Wind,
    simulate,
    simulate_batch,
    standard_density_table,
)

from . import reference_model as ref

P = pendctl.preset("cdt311")


@pytest.fixture(scope="module")
def limit_cycles():
    """Both models from theta0 = 0.05 rad, still air, sea-level density, 900 s."""
    return {
        m: simulate(P, model=m, duration_s=900.0, theta0_rad=0.05) for m in ("rotational", "full")
    }


@pytest.mark.slow
@pytest.mark.parametrize("model", ["rotational", "full"])
def test_limit_cycle_matches_independent_formulation(limit_cycles, model):
    run = limit_cycles[model]
    V, _ = ref.steady_speed(P)
    if model == "full":
        t, s = ref.integrate(ref.full_derivative, [0, 0, 0, V, 0.05, 0], 900.0, 0.1, p=P)
        theta = s[:, 4]
    else:
        t, s = ref.integrate(ref.rotational_derivative, [0.05, 0.0], 900.0, 0.1, p=P)
        theta = s[:, 0]
    amp_ref, per_ref = ref.amplitude_and_period(t, theta, 450.0)
    # 1% is the external acceptance; the formulations agree far tighter.
    assert run.amplitude_rad == pytest.approx(amp_ref, rel=1e-6)
    assert run.period_s == pytest.approx(per_ref, rel=1e-6)
    assert np.max(np.abs(run.theta_rad - theta)) < 1e-6


def test_limit_cycle_is_settled(limit_cycles):
    # Settled: the amplitude over the last 150 s equals that over 450-750 s.
    for run in limit_cycles.values():
        t, th = run.time_s, run.theta_rad
        late = 0.5 * np.ptp(th[t > 750])
        mid = 0.5 * np.ptp(th[(t > 450) & (t < 750)])
        assert late == pytest.approx(mid, rel=1e-4)
        assert 0.1 < late < 1.0


def test_printed_eq11_sign_gives_steady_glide():
    """Sec. IV.A: the printed sign makes the full model glide: theta -> 0, alpha -> +/- alpha_o."""
    run = simulate(P, model="full", duration_s=900.0, theta0_rad=0.05, eq11_sign=True)
    late = run.time_s > 800
    assert np.max(np.abs(run.theta_rad[late])) < 1e-6
    np.testing.assert_allclose(np.abs(run.alpha_rad[late]), P.alpha_o, atol=1e-6)
    assert np.all(run.v_lat_air_fps[late] > 1.0)  # a steady lateral (gliding) air speed
    pinned = simulate(P, model="full", duration_s=900.0, theta0_rad=0.05)
    assert pinned.amplitude_rad > 0.2


def test_symmetry_theta_to_minus_theta():
    a = simulate(P, model="full", duration_s=200.0, theta0_rad=0.2, theta_dot0_rad_s=0.01)
    b = simulate(P, model="full", duration_s=200.0, theta0_rad=-0.2, theta_dot0_rad_s=-0.01)
    np.testing.assert_allclose(a.theta_rad, -b.theta_rad, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.u_fps, -b.u_fps, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.w_fps, b.w_fps, rtol=1e-12)


def test_energy_balance_of_conservative_limit():
    """Aerodynamics off (zero tables): free fall of the CM and a conservative pendulum."""
    zero = TabulatedAero([-np.pi, np.pi], [0.0, 0.0], [0.0, 0.0], 0.0)
    run = simulate(P, model="full", duration_s=300.0, theta0_rad=1.0, aero=zero, dt_s=0.05)
    k = (P.m_C_slug * 32.174 - P.W_C_lbf) / (P.m_C_slug * P.L_ft)
    e_rot = 0.5 * run.theta_dot_rad_s**2 + k * (1.0 - np.cos(run.theta_rad))
    g_eff = P.weight_lbf / P.mass_slug  # entrapped air: mass without weight
    e_trans = 0.5 * (run.u_fps**2 + run.w_fps**2) - g_eff * run.z_ft
    assert np.ptp(e_rot) / e_rot[0] < 1e-10
    # Relative to the kinetic energy reached: the two terms grow large and cancel.
    assert np.ptp(e_trans) / np.max(0.5 * run.w_fps**2) < 1e-12


def test_galilean_invariance_in_uniform_wind():
    """A constant wind only adds a drift: theta is the same when the CM starts with the air."""
    still = simulate(P, model="full", duration_s=300.0, theta0_rad=0.1)
    wind = Wind.constant(wind_plane_fps=25.0)
    windy = simulate(P, model="full", duration_s=300.0, theta0_rad=0.1, wind=wind)
    np.testing.assert_allclose(windy.theta_rad, still.theta_rad, atol=1e-11)
    np.testing.assert_allclose(windy.u_fps - 25.0, still.u_fps, atol=1e-9)
    np.testing.assert_allclose(windy.v_lat_air_fps, still.v_lat_air_fps, atol=1e-9)


@pytest.mark.slow
def test_time_varying_wind_against_reference():
    t_w = np.arange(0, 201.0, 1.0)
    wx = 10 * np.sin(2 * np.pi * t_w / 60)
    wz = 2 * np.cos(2 * np.pi * t_w / 45)
    wind = Wind(t_w, wx, wz)
    run = simulate(P, model="full", duration_s=200.0, theta0_rad=0.1, wind=wind, max_step_s=0.01)
    V, _ = ref.steady_speed(P)
    t, s = ref.integrate(
        ref.full_derivative, [0, 0, 0, V, 0.1, 0], 200.0, 0.1, p=P, wind=lambda tt: wind.at(tt)
    )
    # Linear interpolation has kinks each second; the fixed step lands on them.
    assert np.max(np.abs(run.theta_rad - s[:, 4])) < 1e-6
    np.testing.assert_allclose(run.v_down_air_fps, s[:, 3] - wind.at(t)[1], atol=1e-6)


def test_batch_equals_single_runs():
    S0 = np.column_stack([np.linspace(0.02, 0.6, 5), np.linspace(-0.05, 0.05, 5)])
    batch = simulate_batch(P, S0, model="rotational", duration_s=120.0)
    for i, (th0, thd0) in enumerate(S0):
        one = simulate(
            P, model="rotational", duration_s=120.0, theta0_rad=th0, theta_dot0_rad_s=thd0
        )
        np.testing.assert_array_equal(batch.theta_rad[i], one.theta_rad)


def test_batch_aero_rows_equal_replaced_parameters():
    sim = Simulator(P, "full", duration_s=100.0)
    A = np.array([P.aero_vector(), P.aero_vector() * [1.1, 0.9, 1.05, 0.8, 1.2]])
    states = sim.run(sim.pack(A), np.tile(sim.default_initial_state(0.1), (2, 1)))
    other = P.with_aero_vector(A[1])
    one = simulate(
        other, "full", 100.0, theta0_rad=0.1, initial_state=sim.default_initial_state(0.1)
    )
    np.testing.assert_allclose(states[1, :, 4], one.theta_rad, atol=1e-13)


def test_tabulated_cubic_matches_cubic():
    tab = TabulatedAero.from_cubic(P, alpha_max_rad=1.5, n=30001)
    a = simulate(P, "rotational", 200.0, theta0_rad=0.2)
    b = simulate(P, "rotational", 200.0, theta0_rad=0.2, aero=tab)
    assert np.max(np.abs(a.theta_rad - b.theta_rad)) < 1e-5


def test_standard_density_table_against_isa_troposphere():
    h, rho = standard_density_table()
    tropo = (h >= 0) & (h <= 36000)
    # ICAO troposphere in geopotential altitude H = r0 h / (r0 + h), lapse 6.5 K/km.
    h_m = h[tropo] * 0.3048
    H_m = 6356766.0 * h_m / (6356766.0 + h_m)
    closed = 0.0023769 * (1 - 2.25577e-5 * H_m) ** 4.25588
    np.testing.assert_allclose(rho[tropo], closed, rtol=2e-5)


def test_descent_through_standard_atmosphere_speeds_up_aloft():
    run = simulate(P, "full", 120.0, theta0_rad=0.0, density="standard", altitude0_ft=20000.0)
    # Thinner air aloft: the settled descent speed exceeds the sea-level V_ss.
    assert run.w_fps[-1] > 1.2 * P.V_ss_fps


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"duration_s": -1.0}, "duration_s"),
        ({"dt_s": 0.0}, "dt_s"),
        ({"model": "planar"}, "model"),
        ({"theta0_rad": float("nan")}, "theta0_rad"),
        ({"density": "isa"}, "density"),
        ({"initial_state": [0.0, 1.0]}, "initial_state"),
    ],
)
def test_bad_arguments_raise_named_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(P, **{"model": "full", "duration_s": 10.0, **kwargs})


def test_noise_is_seeded_and_leaves_truth():
    a = simulate(P, "full", 50.0, noise_seed=3)
    b = simulate(P, "full", 50.0, noise_seed=3)
    np.testing.assert_array_equal(a.flight_columns()["theta_rad"], b.flight_columns()["theta_rad"])
    resid = a.flight_columns()["theta_rad"] - a.theta_rad
    assert 0.003 < np.std(resid) < 0.007


def test_angles_in_degrees_or_outside_the_domain_are_refused():
    with pytest.raises(ValueError, match="degrees by mistake.*15 deg = 0.261799 rad"):
        simulate(P, "full", 10.0, theta0_rad=15.0)
    with pytest.raises(ValueError, match=r"outside the model's domain \|theta\| < pi/2"):
        simulate(P, "full", 10.0, theta0_rad=3.0)


def test_a_diverging_run_raises_naming_the_time_and_the_state():
    """A huge axial coefficient blows the state up in the first step; nothing is returned.

    Parameter validation refuses such values (docs/cli.md); they are planted past it
    here to check the simulator's own guard."""
    with pytest.raises(SimulationError, match=r"diverged: .*theta_rad.* non-finite at t = 0\.1 s"):
        simulate(_unchecked(P, CA0=1e308), "full", 20.0)
    with pytest.raises(SimulationError, match=r"initial state is not finite \(w_fps\)"):
        simulate(_unchecked(P, rho_slug_ft3=1e-308), "full", 20.0)


def _unchecked(params, **values):
    """A copy of ``params`` with ``values`` set past the validation of Parameters."""
    out = params.replace()
    for key, value in values.items():
        object.__setattr__(out, key, value)
    return out


def test_a_tumbling_run_raises_at_the_quarter_turn():
    """A strongly destabilising C_Nadot with a weak C_N slope grows the swing past pi/2
    within seconds (at C_Nadot = 12 the cycle still closes at 1.567 rad, just inside);
    the error gives the first sample beyond the limit."""
    weak = P.replace(CN_alphadot=15.0, CN_alpha=0.05)
    with pytest.raises(SimulationError, match=r"left its domain at t = 4 s: theta = -1\.586 rad"):
        simulate(weak, "rotational", 300.0, theta0_rad=0.3)
    inside = simulate(
        P.replace(CN_alphadot=12.0, CN_alpha=0.05), "rotational", 300.0, theta0_rad=0.3
    )
    assert 1.5 < inside.amplitude_rad < THETA_LIMIT_RAD


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--theta0", "15"], "degrees by mistake"),
        (["--param", "CN_alpha=-0.25", "--duration", "50"], "the full model diverged"),
    ],
)
def test_cli_simulate_refuses_and_writes_nothing(tmp_path, capsys, argv, message):
    from pendctl.cli import main

    out = tmp_path / "run.csv"
    assert main(["simulate", *argv, "--out", str(out), "--json", str(tmp_path / "r.json")]) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
