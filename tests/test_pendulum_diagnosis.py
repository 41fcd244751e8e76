"""The laboratory-pendulum diagnosis: simulator, decay envelope, engine verdicts.

References used as expected values (none is produced by the code under test):

- scipy's DOP853 at rtol 1e-12 and small-amplitude damping laws (viscous
  ``(1 - exp(-c T / 2)) A``, Coulomb ``4 mu / omega0^2``, quadratic ``(8/3) q A^2`` per
  cycle);
- synthetic records from an independent truth integrator (DOP853 with the exact
  ``sign(theta_dot)`` friction, switched at each rest by an event, and the delay taken
  from the dense output), with known effects;
- the MultiArm-Pendulum README (tests/data/multiarm-single-pendulum), whose
  figures were measured with other code: per-piece rms of the published model, turning
  points, the band table, the period-law omega0, per-piece envelope fits.
"""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pendctl.diagnosis import diagnose
from pendctl.diagnosis.pendulum import (
    PendulumFamily,
    decay_envelope,
    join_consecutive,
    loss_per_cycle_from_rest,
    simulate_pendulum,
    turning_points,
)
from pendctl.flightdata import FlightData, read_flight

DATA = "multiarm-single-pendulum"  # under tests/data (conftest.data_path)
PIECES = [f"identification_{i}" for i in range(1, 5)] + ["validation_1", "validation_2"]


# --------------------------------------------------------------------------- simulator
@pytest.mark.slow
def test_simulation_matches_dop853_with_every_term():
    """Fixed-step DP5 against DOP853 (rtol 1e-12) of the same smoothed equation."""
    w0, c, mu, q, k3, eps = 8.0, 0.05, 0.2, 0.005, 1.5, 0.06
    t = np.arange(0.0, 9.0, 0.01)
    theta, rate = simulate_pendulum(
        t, 1.2, 0.0, w0, c, mu_rad_s2=mu, q_per_rad=q, k3_per_rad2_s2=k3,
        coulomb_eps_rad_s=eps, steps_per_sample=4,
    )  # fmt: skip

    def rhs(_, s):
        th, w = s
        return [w, -(w0**2 * math.sin(th) + k3 * th**3) - c * w - mu * math.tanh(w / eps)
                - q * w * abs(w)]  # fmt: skip

    ref = solve_ivp(rhs, (0, t[-1]), [1.2, 0.0], t_eval=t, method="DOP853", rtol=1e-12,
                    atol=1e-12)  # fmt: skip
    # 1e-6 rad: the accuracy the step rule is set for (module notes); noise is 3e-5.
    assert np.max(np.abs(theta - ref.y[0])) < 1e-6
    assert np.max(np.abs(rate - ref.y[1])) < 1e-5


def test_loss_per_cycle_small_amplitude_laws():
    w0, A = 8.0, 0.05
    T = 2 * math.pi / w0
    loss, _, period = loss_per_cycle_from_rest([A], {"omega0_rad_s": w0, "c_per_s": 0.04})
    wd = math.sqrt(w0**2 - 0.04**2 / 4)
    assert loss[0] == pytest.approx((1 - math.exp(-0.04 * math.pi / wd)) * A, rel=2e-3)
    # sin(A) stretches the period by A^2/16 = 1.6e-4 relative.
    assert period[0] == pytest.approx(T, rel=3e-4)
    loss, _, _ = loss_per_cycle_from_rest([A], {"omega0_rad_s": w0, "mu_rad_s2": 0.02})
    assert loss[0] == pytest.approx(4 * 0.02 / w0**2, rel=5e-3)  # smoothing: 4e-5 relative
    loss, _, _ = loss_per_cycle_from_rest([A], {"omega0_rad_s": w0, "q_per_rad": 0.05})
    assert loss[0] == pytest.approx(8 / 3 * 0.05 * A**2, rel=1e-2)


# --------------------------------------------------------------------------- MultiArm data
@pytest.fixture(scope="module")
def pieces(data_path):
    return [read_flight(data_path(DATA, f"{name}.csv"), kind="pendulum") for name in PIECES]


@pytest.fixture(scope="module")
def published(data_path):
    derived = json.loads(data_path(DATA, "published_parameters.json").read_text())["derived"]
    return {"omega0_rad_s": derived["omega0_rad_per_s"], "c_per_s": derived["c_viscous_per_s"]}


def test_published_model_from_first_row_reproduces_readme_rms(pieces, published):
    """README "Size of the gap per piece", row "published" (4 decimals: +-5e-5 rad)."""
    readme = [0.2231, 0.1462, 0.0818, 0.0423, 0.0147, 0.0205]
    for rec, expected in zip(pieces, readme, strict=True):
        theta, _ = simulate_pendulum(
            rec.time_s, rec.theta_rad[0], rec.extras["theta_dot_rad_s"][0],
            published["omega0_rad_s"], published["c_per_s"],
        )  # fmt: skip
        assert math.sqrt(np.mean((theta - rec.theta_rad) ** 2)) == pytest.approx(expected, abs=6e-5)


def test_join_and_turning_points_match_readme_file(pieces, data_path):
    joined = join_consecutive(pieces[::-1])
    assert len(joined) == 1 and joined[0].n_samples == sum(p.n_samples for p in pieces)
    assert len(join_consecutive([pieces[0], pieces[2]])) == 2
    path = data_path(DATA, "turning_points.csv")
    ref = np.genfromtxt(path, delimiter=",", names=True, dtype=None)
    t, x = turning_points(joined[0].time_s, joined[0].theta_rad)
    assert t.size == ref.size == 133
    # Same method (quadratic through 7 samples), other code: agreement to rounding.
    np.testing.assert_allclose(t, ref["time_s"], atol=1e-3)
    np.testing.assert_allclose(x, ref["theta_rad"], atol=2e-5)


@pytest.mark.slow
def test_decay_envelope_reproduces_readme_band_table(pieces, published):
    env = decay_envelope(pieces, published)
    # README: omega0 = 8.00454 from the period law, rms residual 0.25 ms.
    assert env.omega0_rad_s == pytest.approx(8.00454, rel=1e-4)
    assert env.period_law_rms_s < 0.5e-3
    assert env.equilibrium_rad == pytest.approx(0.00091, abs=5e-5)
    # README band table: cycles, mean A, period, loss, sd, log-dec, published loss/log-dec
    # (printed to 4 decimals; tolerance 6e-5, the rounding plus a hair).
    readme = [
        (9, 1.502, 0.9129, 0.0458, 0.0037, 0.0305, 0.0513, 0.0347),
        (12, 1.294, 0.8764, 0.0349, 0.0030, 0.0269, 0.0410, 0.0322),
        (15, 1.091, 0.8481, 0.0263, 0.0019, 0.0241, 0.0326, 0.0303),
        (19, 0.894, 0.8265, 0.0208, 0.0014, 0.0233, 0.0255, 0.0289),
        (25, 0.694, 0.8096, 0.0161, 0.0012, 0.0232, 0.0191, 0.0278),
        (22, 0.521, 0.7985, 0.0136, 0.0005, 0.0263, 0.0140, 0.0272),
        (14, 0.399, 0.7926, 0.0141, 0.0003, 0.0355, 0.0106, 0.0268),
        (15, 0.297, 0.7888, 0.0133, 0.0011, 0.0450, 0.0078, 0.0266),
    ]
    for band, row in zip(env.bands, readme, strict=True):
        n, a, T, loss, sd, ld, pub_loss, pub_ld = row
        assert band["cycles"] == n
        assert band["mean_amplitude_rad"] == pytest.approx(a, abs=6e-4)
        assert band["period_s"] == pytest.approx(T, abs=6e-5)
        assert band["loss_per_cycle_rad"] == pytest.approx(loss, abs=6e-5)
        assert band["loss_sd_rad"] == pytest.approx(sd, abs=6e-5)
        assert band["log_decrement"] == pytest.approx(ld, abs=6e-5)
        assert band["model_loss_per_cycle_rad"] == pytest.approx(pub_loss, abs=6e-5)
        assert band["model_log_decrement"] == pytest.approx(pub_ld, abs=6e-5)
    # README per-piece reference exponents p (V / C / Q), e.g. identification_1
    # 1.56 / 0.78 / 2.35 and validation_1 1.05 / 0.08 / 2.03: same simulation, other
    # amplitude sampling, so within 0.05.
    ref_p = {"identification_1": (1.56, 0.78, 2.35), "validation_1": (1.05, 0.08, 2.03)}
    for piece in env.pieces:
        if piece["record"] in ref_p:
            v, c, q = ref_p[piece["record"]]
            got = piece["p_reference"]
            assert got["viscous"] == pytest.approx(v, abs=0.05)
            assert got["coulomb"] == pytest.approx(c, abs=0.05)
            assert got["quadratic"] == pytest.approx(q, abs=0.05)


@pytest.fixture(scope="module")
def multiarm(pieces):
    return diagnose(pieces[:4], pieces[4:], model="pendulum", cross_validation=False)


@pytest.mark.slow
def test_multiarm_baseline_gap_published_and_refitted(pieces, published, multiarm):
    fam = PendulumFamily()
    fam.check_records(pieces[:4], pieces[4:])
    gap_pub_train, _, _ = fam.score_fixed(pieces[:4], published)
    base = multiarm.baseline
    # The refit is the training optimum: the published values (omega0 0.11 % high,
    # README) must leave a gap several times larger on the training pieces.
    assert gap_pub_train > 3.0 * base["gap_train"]
    # README: the period law gives omega0 = 8.00454; the output-error refit agrees to
    # 0.05 % (phase over ~40 cycles pins omega0, the damping law barely moves it).
    assert base["parameters"]["omega0_rad_s"] == pytest.approx(8.00454, rel=5e-4)
    # README per-piece viscous envelope fits on the identification pieces: 0.0533-0.0579.
    assert 0.0533 <= base["parameters"]["c_per_s"] <= 0.0579


@pytest.mark.slow
def test_multiarm_verdict_is_physical_and_closes_the_holdout_gap(multiarm):
    v = multiarm.verdict
    physical = {"coulomb_friction", "quadratic_drag"}
    assert v["effect"] in physical
    assert set(v.get("combined_with", [])) <= physical - {v["effect"]}
    assert set(v["indistinguishable_from"]) <= physical | {"coulomb_friction+quadratic_drag"}
    assert v["delta_bic"] < -10.0
    # "Substantial": a quarter of the holdout gap at least (the README's envelope fits
    # cut the envelope rms by 4-10x; a time-domain gap dominated by phase shrinks less).
    assert v["shrink_holdout_pct"] > 25.0
    best = multiarm.ranking[0]
    assert best.supported and best.gap_holdout == pytest.approx(v["gap_after"])
    if "combined_with" in v:
        # README per-piece Coulomb + quadratic envelope fits of the identification
        # pieces: mu 0.135-0.163 rad/s^2, q 0.0037-0.0051 rad^-1.
        assert 0.12 <= best.parameters["mu_rad_s2"] <= 0.18
        assert 0.0033 <= best.parameters["q_per_rad"] <= 0.0055


@pytest.mark.slow
def test_multiarm_localisation_agrees_with_readme(multiarm):
    env = multiarm.localisation["decay_envelope"]
    bands = {tuple(b["band_rad"]): b for b in env["bands"]}
    # README: 0.0133 +- 0.0011 and 0.0141 +- 0.0003 rad per cycle.
    assert abs(bands[(0.24, 0.35)]["loss_per_cycle_rad"] - 0.0133) < 0.0011
    assert abs(bands[(0.35, 0.45)]["loss_per_cycle_rad"] - 0.0141) < 0.0003
    # The refit viscous baseline under-damps there (README: its law predicts a loss
    # falling with amplitude), and the gap lies in those bands on the holdout.
    for key in ((0.24, 0.35), (0.35, 0.45)):
        assert bands[key]["model_loss_per_cycle_rad"] < 0.8 * bands[key]["loss_per_cycle_rad"]
    hold = {k: b["theta_residual_rms_rad_holdout"] for k, b in bands.items()}
    assert hold[(0.24, 0.35)] > 2.0 * hold[(0.45, 0.60)]
    # README: below ~0.55 rad Coulomb-like, 0.55-1.0 rad viscous-looking.
    assert env["regimes"]["small"]["law"] == "coulomb-like"
    assert env["regimes"]["middle"]["law"] == "viscous"
    assert env["regimes"]["small"]["amplitude_range_rad"][1] == pytest.approx(0.56, abs=0.01)
    # The docs/cli.md diagnose keys.
    d = multiarm.to_dict()
    assert {"gap_train", "gap_holdout"} <= set(d["baseline"])
    assert {"channels", "time_windows", "frequency", "phase_plane"} <= set(d["localisation"])
    for c in d["ranking"]:
        assert {"effect", "delta_bic", "shrink_train_pct", "shrink_holdout_pct",
                "parameters"} <= set(c)  # fmt: skip
    assert {"effect", "confidence", "gap_before", "gap_after", "shrink_holdout_pct"} <= set(
        d["verdict"]
    )
    json.dumps(d)


# --------------------------------------------------------------------------- synthetic
OMEGA0, C_VISCOUS, DT = 7.0, 0.04, 0.01


def _truth(theta0, duration, seed, *, mu=0.0, q=0.0, k3=0.0, bias=0.0, delay=0.0):
    """Free swing released from rest 0.1 s before the record, exact dry friction."""

    def rhs(_, s, sgn):
        th, w = s
        return [w, -OMEGA0**2 * math.sin(th) - k3 * th**3 - C_VISCOUS * w - mu * sgn
                - q * w * abs(w)]  # fmt: skip

    def at_rest(_, s, sgn):
        return s[1]

    at_rest.terminal = True
    t, s, t_end = -0.1, np.array([theta0, 0.0]), duration + 0.1
    sgn = -math.copysign(1.0, theta0)
    segments = []
    while True:
        # Each segment keeps the sign of the friction until the swing comes to rest.
        at_rest.direction = -sgn
        sol = solve_ivp(rhs, (t, t_end), s, args=(sgn,), method="DOP853", rtol=1e-11,
                        atol=1e-12, dense_output=True, events=at_rest if mu else None)  # fmt: skip
        segments.append((t, sol.t[-1], sol.sol))
        if sol.status == 0:
            break
        t, s, sgn = sol.t[-1], sol.y[:, -1], -sgn

    def state(tq):
        out = np.empty((2, tq.size))
        for a, b, f in segments:
            m = (tq >= a) & (tq <= b)
            if np.any(m):
                out[:, m] = f(tq[m])
        return out

    grid = np.arange(0.0, duration + 1e-9, DT)
    rng = np.random.default_rng(seed)
    theta = state(grid - delay)[0] + bias + rng.normal(0.0, 3e-5, grid.size)
    rate = state(grid)[1] + rng.normal(0.0, 3e-3, grid.size)
    return FlightData(time_s=grid, theta_rad=theta, extras={"theta_dot_rad_s": rate},
                      name=f"swing{seed}")  # fmt: skip


# effect -> (truth keyword, value, fitted parameter, relative tolerance). Tolerances: a
# few standard errors at noise 3e-5 rad (the estimates land within 0.1 %), plus the
# tanh smoothing of the Coulomb candidate (<= 0.1 %, module notes).
CASES = {
    "coulomb_friction": ("mu", 0.2, "mu_rad_s2", 0.01),
    "quadratic_drag": ("q", 0.01, "q_per_rad", 0.01),
    "sensor_bias": ("bias", 0.003, "theta_bias_rad", 0.01),
    "sensor_delay": ("delay", 0.005, "theta_delay_s", 0.02),
    "cubic_stiffness": ("k3", 2.0, "k3_per_rad2_s2", 0.02),
    "none": (None, None, None, None),
}


@pytest.mark.slow
@pytest.mark.parametrize("effect", list(CASES))
def test_synthetic_records_name_the_added_effect(effect):
    key, value, param, rtol = CASES[effect]
    kw = {key: value} if key else {}
    train = [_truth(a, 8.0, i, **kw) for i, a in enumerate((1.3, 0.9, 0.5))]
    holdout = [_truth(a, 8.0, 10 + i, **kw) for i, a in enumerate((1.1, 0.4))]
    result = diagnose(train, holdout, model="pendulum", cross_validation=False)
    assert result.verdict["effect"] == effect
    if effect == "none":
        assert not any(c.supported for c in result.ranking)
        return
    assert result.verdict["confidence"] == "high"
    assert "combined_with" not in result.verdict
    assert result.verdict["shrink_holdout_pct"] > 50.0
    best = result.ranking[0]
    assert best.parameters[param] == pytest.approx(value, rel=rtol)
    assert result.baseline["parameters"]["omega0_rad_s"] > 0


# --------------------------------------------------------------------------- bad input
def test_bad_records_give_one_line_errors():
    good = [_truth(1.0, 4.0, 1), _truth(0.8, 4.0, 2)]
    # 0.8 s: one turning point (the swing of 1 rad at omega0 = 7 has T = 0.98 s).
    short = FlightData(time_s=good[0].time_s[:80], theta_rad=good[0].theta_rad[:80],
                       name="short")  # fmt: skip
    fam = PendulumFamily()
    with pytest.raises(ValueError, match=r"short: needs at least 3 turning points .* has 1"):
        fam.check_records(good, [short])
    coarse = good[1].resample(0.02)
    with pytest.raises(ValueError, match="different sampling intervals"):
        fam.check_records(good[:1], [coarse])
    no_rate = FlightData(time_s=good[1].time_s, theta_rad=good[1].theta_rad, name="bare")
    with pytest.raises(ValueError, match="bare: effect sensor_delay needs column theta_dot"):
        diagnose(good[:1], [no_rate], model="pendulum", effects=["sensor_delay"])
    # Not asked for by name: dropped, with the reason.
    assert fam.require_columns(["sensor_delay", "sensor_bias"], [no_rate], explicit=False) == [
        ("sensor_delay", "theta_dot_rad_s")
    ]
