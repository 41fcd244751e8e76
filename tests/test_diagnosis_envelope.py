"""The training envelope: what each side covers, and a holdout whose residual holds
structure outside the training amplitudes (dry friction that large swings hide)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pendctl.diagnosis import diagnose
from pendctl.diagnosis.evidence import (
    local_amplitude,
    outside_axes,
    outside_axes_notes,
    outside_structure,
)
from pendctl.diagnosis.pendulum import simulate_pendulum
from pendctl.flightdata import FlightData, FlightDataWarning, read_flight

OMEGA0, C_VISCOUS, DT = 7.0, 0.04, 0.01


def _decay(theta0, duration_s, seed, mu=0.0, noise_rad=3e-3, noise_rad_s=0.03):
    """Free decay with viscous damping and dry friction mu sign(theta_dot), released from
    rest 0.1 s before the record (exact integration, half swing by half swing)."""

    def rhs(_, s, sgn):
        return [s[1], -(OMEGA0**2) * math.sin(s[0]) - C_VISCOUS * s[1] - mu * sgn]

    def at_rest(_, s, sgn):
        return s[1]

    at_rest.terminal = True
    t, s, sgn, pieces = -0.1, np.array([theta0, 0.0]), -math.copysign(1.0, theta0), []
    while True:
        at_rest.direction = -sgn
        sol = solve_ivp(rhs, (t, duration_s + 0.1), s, args=(sgn,), method="DOP853",
                        rtol=1e-10, atol=1e-12, dense_output=True, events=at_rest)  # fmt: skip
        pieces.append((t, sol.t[-1], sol.sol))
        if sol.status == 0:
            break
        t, s, sgn = sol.t[-1], sol.y[:, -1], -sgn
    grid = np.arange(0.0, duration_s + 1e-9, DT)
    state = np.empty((2, grid.size))
    for a, b, f in pieces:
        m = (grid >= a) & (grid <= b)
        if np.any(m):
            state[:, m] = f(grid[m])
    rng = np.random.default_rng(seed)
    return FlightData(
        time_s=grid,
        theta_rad=state[0] + rng.normal(0.0, noise_rad, grid.size),
        extras={"theta_dot_rad_s": state[1] + rng.normal(0.0, noise_rad_s, grid.size)},
        name=f"decay{seed}",
    )


def test_local_amplitude_of_a_known_decay():
    t = np.arange(0.0, 20.0, 0.01)
    x = 0.8 * np.exp(-0.05 * t) * np.cos(2 * np.pi * t) + 0.1  # a bias does not matter
    a = local_amplitude(t, x)
    inner = (t > 2.0) & (t < 18.0)
    np.testing.assert_allclose(a[inner], 0.8 * np.exp(-0.05 * t[inner]), rtol=0.02)


@pytest.mark.slow
def test_holdout_below_the_training_amplitudes_with_dry_friction_is_flagged():
    """Dry friction of 0.01 rad/s^2 costs 4e-4 rad per half swing: next to the viscous
    loss of a 1.3-rad swing over 5 s (0.13 rad) it is below what the noise lets the
    training fit see, while it stops a 0.04-rad swing within the 12-s holdout."""
    mu = 0.01
    train = [_decay(1.3, 5.0, 0, mu)]
    holdout = [_decay(0.04, 12.0, 10, mu)]
    result = diagnose(
        train, holdout, model="pendulum", effects=["coulomb_friction", "quadratic_drag"]
    )
    assert not any(c.supported for c in result.ranking if c.effect == "coulomb_friction")
    env = result.envelope
    lo, hi = env["train"]["amplitude_rad"]
    # Viscous decay over 5 s (exp(-c t / 2) = 0.90) from the release amplitude.
    assert hi == pytest.approx(1.3, rel=0.03) and lo == pytest.approx(1.3 * 0.90, rel=0.03)
    assert env["holdout"]["amplitude_rad"][1] == pytest.approx(0.04, rel=0.05)
    assert env["train"]["time_s"] == [0.0, 5.0] and env["train"]["duration_s"] == 5.0
    out = env["holdout_outside"]
    assert out["fraction_outside"] == 1.0 and out["reference"] == "training"
    assert out["significant"] and out["p_value"] < 0.01
    assert result.verdict["outside_training_envelope"]
    assert any("outside the training envelope" in n for n in result.notes)
    assert "envelope" in result.to_dict()


def _swing_record(amplitudes, dt=0.01, f_hz=1.0):
    """A swing whose amplitude follows ``amplitudes`` (one value per sample)."""
    t = np.arange(amplitudes.size) * dt
    return FlightData(time_s=t, theta_rad=amplitudes * np.cos(2 * np.pi * f_hz * t), name="s")


def _oscillation(record):
    return record.time_s, record.theta_rad, None


@pytest.mark.parametrize(("outside_gain", "flagged"), [(1.0, False), (1.6, True)])
def test_outside_structure_against_the_inside_residual(outside_gain, flagged):
    """Half a holdout at 1 rad (inside a 0.8-1.2 rad training range), half at 0.2 rad;
    white residual of the same level on both halves, or 1.6 times larger outside."""
    n = 4000
    amps = np.where(np.arange(n) < n // 2, 1.0, 0.2)
    rng = np.random.default_rng(3)
    res = rng.standard_normal((n, 2))
    res[n // 2 :] *= outside_gain
    out = outside_structure(
        [_swing_record(amps)], _oscillation, res, [slice(0, n)], res[: n // 2], [0.8, 1.2]
    )
    # The local amplitude switches over one swing at the middle: ~half the samples out.
    assert out["fraction_outside"] == pytest.approx(0.5, abs=0.01)
    assert out["reference"] == "holdout_inside"
    # Outside: from 0.2 rad up to the lower edge of the range less its 10 % margin.
    assert out["amplitude_rad"][0] == pytest.approx(0.2, abs=0.02)
    assert out["amplitude_rad"][1] <= 0.8 * 0.9
    assert out["significant"] is flagged
    if flagged:
        assert out["power_ratio"] == pytest.approx(1.6**2, rel=0.1)


def test_rows_not_matching_the_record_never_count_as_outside():
    n = 1000
    rec = _swing_record(np.full(n, 0.2))
    res = np.random.default_rng(1).standard_normal((n - 100, 1))
    out = outside_structure([rec], _oscillation, res, [slice(0, n - 100)], res, [0.8, 1.2])
    assert out["fraction_outside"] == 0.0 and not out["significant"]


def _jittered_csv(path, theta0, duration_s, seed, mu):
    """A cart-pendulum style free decay: cubic stiffening, viscous and dry friction,
    logged at 50-52 ms steps (angle only, noise 1e-3 rad), written as a flight-data CSV.
    Made with the laboratory-pendulum model (the one integrator) on a 1-ms grid and
    interpolated to the stamps (error 2e-6 rad)."""
    fine = np.arange(0.0, duration_s + 0.2, 0.001)
    theta, _ = simulate_pendulum(fine, theta0, 0.0, 4.0, 0.03, mu_rad_s2=mu,
                                 k3_per_rad2_s2=0.3, coulomb_eps_rad_s=1e-3)  # fmt: skip
    rng = np.random.default_rng(seed)
    steps = rng.uniform(0.050, 0.052, int(duration_s / 0.051))
    stamps = np.concatenate([[0.0], np.cumsum(steps)])
    values = np.interp(stamps, fine, theta) + rng.normal(0.0, 1e-3, stamps.size)
    path.write_text("time_s,theta_rad\n" + "".join(f"{a:.4f},{float(b)!r}\n"
                    for a, b in zip(stamps, values, strict=True)))  # fmt: skip
    with pytest.warns(FlightDataWarning, match="clock jitter: steps 0.05-0.052 s"):
        return read_flight(path, kind="pendulum")


@pytest.mark.slow
def test_jittered_cart_pendulum_holdout_below_the_training_amplitudes(tmp_path):
    """Training swing released at 1.2 rad, holdout at 0.1 rad, both on jittered clocks
    (resampled with a warning). The stiffening k3 = 0.3 rad^-2 s^-2 (3.5 % of the
    restoring torque at 1.2 rad) is named from the training swing. Dry friction of
    0.005 rad/s^2 costs 4 mu / omega0^2 = 1.2e-3 rad per cycle: 4 % of the viscous loss at
    1.2 rad, hidden there, but 40 % of it at 0.1 rad, where the holdout then decays faster
    than the model trained on large swings. (Without the friction the same records give
    a power ratio of 1.1, p = 0.23: not flagged.)"""
    train = _jittered_csv(tmp_path / "train.csv", 1.2, 10.0, 1, 0.005)
    holdout = _jittered_csv(tmp_path / "holdout.csv", 0.1, 10.0, 2, 0.005)
    result = diagnose(train, holdout, model="pendulum", effects=["cubic_stiffness"])
    assert result.verdict["effect"] == "cubic_stiffness"
    # 5 %: noise, and the linear resampling of the jittered clock.
    assert result.ranking[0].parameters["k3_per_rad2_s2"] == pytest.approx(0.3, rel=0.05)
    out = result.envelope["holdout_outside"]
    assert out["fraction_outside"] == 1.0 and out["reference"] == "training"
    assert out["significant"] and out["p_value"] < 1e-6 and out["power_ratio"] > 2.0
    assert result.verdict["outside_training_envelope"]
    assert result.verdict["outside_training_envelope_axes"] == ["amplitude_rad"]
    assert any("outside the training envelope" in n for n in result.notes)
    # Both swings are free from their first sample: neither is cut.
    assert not any("no free swing" in n for n in result.notes)


@pytest.mark.parametrize(("outside_gain", "flagged"), [(1.0, False), (1.6, True)])
def test_outside_axes_altitude_and_density(outside_gain, flagged):
    """Training at 8000-10000 ft and densities 0.0018-0.0020 slug/ft^3; a holdout record
    inside both (9000 ft, 0.0019) and one outside both (2900-3000 ft, 0.0022), whose white
    residual is the same or 1.6 times larger."""
    n = 2000
    t = np.arange(n) * 0.1
    inside = FlightData(time_s=t, theta_rad=np.sin(t), altitude_ft=np.full(n, 9000.0),
                        rho_slug_ft3=0.0019, name="in")  # fmt: skip
    outside = FlightData(time_s=t, theta_rad=np.sin(t), altitude_ft=3000.0 - 0.5 * t,
                         rho_slug_ft3=0.0022, name="out")  # fmt: skip
    res = np.random.default_rng(5).standard_normal((2 * n, 2))
    res[n:] *= outside_gain
    train_env = {"altitude_ft": [8000.0, 10000.0], "rho_slug_ft3": [0.0018, 0.0020]}
    found = outside_axes([inside, outside], res, [slice(0, n), slice(n, 2 * n)], res[:n],
                         train_env)  # fmt: skip
    alt, rho = found["altitude_ft"], found["rho_slug_ft3"]
    for out in (alt, rho):
        assert out["fraction_outside"] == 0.5 and out["reference"] == "holdout_inside"
        assert out["significant"] is flagged
        if flagged:
            assert out["power_ratio"] == pytest.approx(1.6**2, rel=0.1)
    assert alt["altitude_ft"] == pytest.approx([3000.0 - 0.05 * (n - 1), 3000.0])
    assert rho["rho_slug_ft3"] == pytest.approx([0.0022, 0.0022])
    notes = outside_axes_notes({"train": train_env, "holdout_outside_altitude_ft": alt,
                                "holdout_outside_rho_slug_ft3": rho})  # fmt: skip
    assert len(notes) == (2 if flagged else 0)
    # Without the column or sidecar value on the holdout, the axis is not tested.
    bare = FlightData(time_s=t, theta_rad=np.sin(t), name="bare")
    assert outside_axes([bare], res[:n], [slice(0, n)], res[:n], train_env) == {}
