"""The candidates' bounds: each one documented with its reason, sign-free where the physics
is, and each sign-free candidate recovering both signs of its effect.

The records come from the independent truth simulator (pendctl.gapbench) or, for the
pendulum, from an exact integration written here. The fits keep the baseline parameters
the records were made with and free the candidate's extras and each record's initial
state (plus, where a candidate changes a baseline coefficient's meaning, that
coefficient): a small least-squares problem, so that the parameterisation and its bounds
are what is tested, not the growing-horizon search of the engine.
"""

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from pendctl.diagnosis import ParachuteFamily
from pendctl.diagnosis.parachute.candidates import EXTRA_PARAMETERS, PARACHUTE_CANDIDATES
from pendctl.diagnosis.pendulum import PendulumFamily
from pendctl.flightdata import FlightData
from pendctl.gapbench.truth import simulate_truth
from pendctl.params import preset

DOCS = Path(__file__).resolve().parents[1] / "docs" / "effects.md"
TRUTH = preset("cdt311")


def _fit(prob, free, start=None):
    """Least squares over the parameters whose names match ``free`` (regular expression),
    the others held at the problem's start values; returns the estimates by name."""
    p = prob.p0.copy()
    for k, v in (start or {}).items():
        p[prob.names.index(k)] = v
    idx = [i for i, n in enumerate(prob.names) if re.fullmatch(free, n)]
    scale = prob.z.std(axis=0)
    lo, hi = prob.lower[idx], prob.upper[idx]

    def rows(x):
        q = np.tile(p, (len(idx) + 1, 1))
        q[:, idx] = x
        h = 1e-6 * np.maximum(np.abs(x), 1e-2)
        # Forward steps away from the nearer bound; every row in one batch of the kernel.
        step = np.where(x + h <= hi, h, -h)
        q[1 + np.arange(len(idx)), idx] += step
        return ((prob.z[None] - prob.model_batch(q)) / scale).reshape(len(idx) + 1, -1), step

    def residual(x):
        return rows(x)[0][0]

    def jacobian(x):
        r, step = rows(x)
        return ((r[1:] - r[0]) / step[:, None]).T

    sol = least_squares(residual, np.clip(p[idx], lo, hi), jac=jacobian, bounds=(lo, hi),
                        x_scale="jac")  # fmt: skip
    p[idx] = sol.x
    return dict(zip(prob.names, p, strict=True))


_IC = r"(theta0_rad|theta_dot0_rad_s|u_air0_fps|w_air0_fps)@\d+"
DT, DURATION, PAD = 0.1, 40.0, 1.0


@pytest.fixture(scope="module")
def calm_run():
    """One truth flight without any effect, longer than the records cut from it."""
    return simulate_truth(TRUTH, None, duration_s=DURATION + 2 * PAD, dt_s=DT, seed=4,
                          noise=True)  # fmt: skip


def _record(run, lag_s=0.0, bias_rad=0.0, rho_slug_ft3=TRUTH.rho_slug_ft3, name="calm"):
    """A record cut from ``run``: theta ``lag_s`` behind the velocities (ahead if < 0) and
    offset by ``bias_rad``, with the sidecar density ``rho_slug_ft3``."""
    k, shift, n = int(round(PAD / DT)), int(round(lag_s / DT)), int(round(DURATION / DT)) + 1
    rows = slice(k, k + n)
    return FlightData(
        time_s=run.time_s[:n].copy(),
        theta_rad=run.theta_rad[k - shift : k - shift + n] + bias_rad,
        v_down_air_fps=run.v_down_air_fps[rows].copy(),
        v_lat_air_fps=run.v_lat_air_fps[rows].copy(),
        wind_plane_fps=run.wind_plane_fps[rows].copy(),
        altitude_ft=run.altitude_ft[rows].copy(),
        name=name,
        n_chutes=TRUTH.n_chutes,
        rho_slug_ft3=rho_slug_ft3,
    )


# --------------------------------------------------------------------------- documentation
def _documented_bounds():
    """``name -> (lower, upper)`` from the bounds table of docs/effects.md."""
    text = DOCS.read_text()
    section = text.split("### Bounds and their reasons", 1)[1].split("\n## ", 1)[0]
    out = {}
    for row in re.findall(r"^\| `([^`]+)` \| ([^|]+) \| ([^|]+) \|", section, re.M):
        name, lo, hi = row
        out[name] = (lo.strip(), hi.strip())
    return out


def test_every_extra_bound_is_documented_with_its_value():
    documented = _documented_bounds()
    for name, (_, lo, hi, _, _) in EXTRA_PARAMETERS.items():
        assert name in documented, name
        assert float(documented[name][0]) == lo and float(documented[name][1]) == hi, name
    for name in ("wz_<j>_fps@<i>", "theta_bias_rad@<i>"):
        assert name in documented
    for cand in PARACHUTE_CANDIDATES.values():
        for name in cand.shared:
            assert name in documented


# --------------------------------------------------------------------------- parachute
@pytest.mark.slow
def test_parachute_sensor_bias_both_signs(calm_run):
    up, down = math.radians(2.0), math.radians(-1.5)
    records = [_record(calm_run, bias_rad=up, name="up"), _record(calm_run, bias_rad=down)]
    prob = ParachuteFamily().problem(records, effect="sensor_bias")
    est = _fit(prob, _IC + "|theta_bias_rad@\\d")
    # Noise 0.2 deg white + colored over 400 samples: the offsets within 0.15 deg.
    assert est["theta_bias_rad@0"] == pytest.approx(up, abs=math.radians(0.15))
    assert est["theta_bias_rad@1"] == pytest.approx(down, abs=math.radians(0.15))


@pytest.mark.slow
@pytest.mark.parametrize("lag_s", [0.8, -0.8])
def test_parachute_sensor_delay_either_channel_lags(calm_run, lag_s):
    prob = ParachuteFamily().problem([_record(calm_run, lag_s=lag_s)], effect="sensor_delay")
    est = _fit(prob, _IC + "|theta_delay_s")
    # A shift by whole samples; with a ~14-s swing the delay is resolved to a few 0.01 s.
    assert est["theta_delay_s"] == pytest.approx(lag_s, abs=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("density_ratio", [1.12, 0.88])
def test_parachute_density_error_both_signs(calm_run, density_ratio):
    """A flight in air denser (or thinner) than its sidecar says: rho_0 exp(-K h0) =
    ratio rho_0 at the record's altitude h0, so K = -ln(ratio) / h0, of either sign."""
    sidecar = TRUTH.rho_slug_ft3 / density_ratio
    prob = ParachuteFamily().problem(
        [_record(calm_run, rho_slug_ft3=sidecar)], effect="density_altitude"
    )
    est = _fit(prob, _IC + "|rho_lapse_per_kft")
    h0_kft = calm_run.altitude_ft[int(round(PAD / DT))] / 1000.0
    # The descent over the record (~1 kft) changes exp(-K h) by under 1 %: the constant
    # factor dominates, and K lands within 15 % of -ln(ratio) / h0.
    assert est["rho_lapse_per_kft"] == pytest.approx(-math.log(density_ratio) / h0_kft, rel=0.15)


@pytest.mark.slow
def test_parachute_vertical_wind_up_and_down():
    """An unmeasured vertical wind with gusts up and down: the fitted knots follow it."""
    run = simulate_truth(TRUTH, {"vertical_wind": {"rms_fps": 3.0}}, duration_s=DURATION,
                         dt_s=DT, seed=7, noise=True)  # fmt: skip
    flight = run.to_flight("gusty")
    prob = ParachuteFamily().problem([flight], effect="vertical_wind")
    est = _fit(prob, _IC + r"|wz_\d+_fps@0")
    knots = np.array([v for k, v in est.items() if k.startswith("wz_")])
    t_knots = np.linspace(0.0, DURATION, knots.size)
    truth = np.interp(t_knots, run.time_s, run.truth["wind_down_true_fps"])
    assert truth.min() < -1.0 and truth.max() > 1.0  # the record holds both signs
    # Knots every 7.5 s resolve gusts of 20-120 s periods: the interior knots within
    # 0.5 ft/s of a 3-ft/s wind (the end knots trade with the initial air velocity).
    np.testing.assert_allclose(knots[1:-1], truth[1:-1], atol=0.5)
    assert np.corrcoef(knots, truth)[0, 1] > 0.9


# --------------------------------------------------------------------------- pendulum
OMEGA0, C_VISCOUS, PDT = 7.0, 0.05, 0.01


def _swing(theta0, duration_s, seed, *, k3=0.0, bias=0.0, delay=0.0):
    """Free decay released from rest before the record (exact DOP853 integration here),
    theta measured ``delay`` late (early if < 0) and offset by ``bias``."""

    def rhs(_, s):
        return [s[1], -(OMEGA0**2) * math.sin(s[0]) - k3 * s[0] ** 3 - C_VISCOUS * s[1]]

    sol = solve_ivp(rhs, (-0.5, duration_s + 0.5), [theta0, 0.0], method="DOP853", rtol=1e-11,
                    atol=1e-12, dense_output=True)  # fmt: skip
    grid = np.arange(0.0, duration_s + 1e-9, PDT)
    rng = np.random.default_rng(seed)
    theta = sol.sol(grid - delay)[0] + bias + rng.normal(0.0, 1e-4, grid.size)
    rate = sol.sol(grid)[1] + rng.normal(0.0, 3e-3, grid.size)
    return FlightData(time_s=grid, theta_rad=theta, extras={"theta_dot_rad_s": rate},
                      name=f"swing{seed}")  # fmt: skip


_PIC = r"omega0_rad_s|c_per_s|theta0_rad@\d+|theta_dot0_rad_s@\d+"


# effect -> (truth keyword, value, fitted parameter, absolute tolerance): a few standard
# errors at the noise levels above (bias, delay) or 2 % (k3, resolved at 1.2 rad).
PENDULUM_SIGNED = {
    "sensor_bias": ("bias", 0.01, "theta_bias_rad", 5e-4),
    "sensor_delay": ("delay", 0.02, "theta_delay_s", 2e-3),
    "cubic_stiffness": ("k3", 3.0, "k3_per_rad2_s2", 0.06),
}


@pytest.mark.slow
@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("effect", list(PENDULUM_SIGNED))
def test_pendulum_signed_effects_both_signs(effect, sign):
    key, value, param, atol = PENDULUM_SIGNED[effect]
    records = [_swing(1.2, 3.0, 0, **{key: sign * value})]
    prob = PendulumFamily().problem(records, effect=effect)
    est = _fit(prob, _PIC + "|" + param)
    assert est[param] == pytest.approx(sign * value, abs=atol)


@pytest.mark.slow
@pytest.mark.parametrize("area_fraction", [0.6, 1.4])
def test_parachute_inflation_and_over_inflation(area_fraction):
    """The drag area starts at f0 S and settles to S over 10 s (the truth's smootherstep):
    the candidate's S (1 - r exp(-t / tau)) starts at (1 - r) S, so r ~ 1 - f0 of the
    same sign: a canopy still filling (f0 < 1) or over-inflated (f0 > 1)."""
    settings = {"fill_time_s": 10.0, "initial_area_fraction": area_fraction,
                "rate_std_rad_s": 0.0, "lateral_std_fps": 0.0}  # fmt: skip
    run = simulate_truth(TRUTH, {"initial_conditions": settings}, duration_s=DURATION,
                         dt_s=DT, seed=5, noise=True)  # fmt: skip
    prob = ParachuteFamily().problem([run.to_flight("opening")], effect="initial_conditions")
    est = _fit(prob, _IC + "|inflation_ratio|inflation_tau_s")
    r = est["inflation_ratio"]
    # Different forms (exponential against smootherstep): the sign and the size within
    # a factor of two.
    assert math.copysign(1.0, r) == math.copysign(1.0, 1.0 - area_fraction)
    assert 0.5 * abs(1.0 - area_fraction) < abs(r) < 2.0 * abs(1.0 - area_fraction)


@pytest.mark.slow
@pytest.mark.parametrize("dip_depth", [0.5, -0.5])
def test_parachute_unsteady_term_dip_and_bump(dip_depth):
    """The truth's C_Nadot (1 - d exp(-(alpha / alpha_o)^2)) dips (d > 0) or bumps (d < 0)
    at alpha = 0; the candidate C_Nadot (1 + c2 alpha^2) must bend the same way: c2 of
    the sign of d, and its value at alpha = 0 on the same side of the baseline's."""
    effect = {"damping_alpha": {"dip_depth": dip_depth, "dip_width_ratio": 1.0}}
    run = simulate_truth(TRUTH, effect, duration_s=DURATION, dt_s=DT, seed=6, noise=True)
    prob = ParachuteFamily().problem([run.to_flight("dip")], effect="damping_alpha")
    est = _fit(prob, _IC + "|CN_alphadot|CNadot_alpha2_per_rad2")
    assert math.copysign(1.0, est["CNadot_alpha2_per_rad2"]) == math.copysign(1.0, dip_depth)
    at_zero = est["CN_alphadot"] - TRUTH.CN_alphadot
    assert math.copysign(1.0, at_zero) == -math.copysign(1.0, dip_depth)
