"""The truth simulator: baseline agreement, effect physics, sealed cases."""

import math

import numpy as np
import pytest
from ambiance import Atmosphere
from scipy.signal import lsim, lti

import pendctl
from pendctl.flightdata import read_flight, resolve_wind_to_plane, write_flight
from pendctl.gapbench.cases import make_case
from pendctl.gapbench.effects import ALL_EFFECTS, EFFECTS, OUT_OF_LIBRARY_EFFECTS, resolve_effects
from pendctl.gapbench.truth import FLIGHT_COLUMNS, simulate_truth
from pendctl.gapbench.truth_model import _TruthModel
from pendctl.identification.metrics import oscillation_amplitude, oscillation_period
from pendctl.params import G_FTPS2, RHO0_SLUG_FT3
from pendctl.simulation import Wind, simulate
from pendctl.synthetic import RECIPES, wind_north_east

P = pendctl.preset("cdt311")


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.fixture(scope="module")
def gusty():
    """The cdt311 recipe's winds (1 Hz, gusts) and a swinging start."""
    t = np.arange(0.0, 301.0)
    north, east = wind_north_east(RECIPES["cdt311"], np.random.default_rng(7), t)
    plane, perp = resolve_wind_to_plane(north, east, RECIPES["cdt311"].plane_azimuth_deg)
    wind = Wind(t, plane, np.zeros_like(plane))
    start = np.array([0.0, 0.0, plane[0] + 2.0, P.V_ss_fps, math.radians(15.0), 0.02])
    return wind, perp, start


def _still(theta_deg=20.0, w_factor=1.0):
    return np.array([0.0, 0.0, 0.0, w_factor * P.V_ss_fps, math.radians(theta_deg), 0.0])


# ------------------------------------------------------------------------ baseline
def test_no_effect_reproduces_the_baseline_simulator(gusty):
    wind, perp, start = gusty
    ref = simulate(P, "full", 300.0, dt_s=0.1, wind=wind, initial_state=start)
    run = simulate_truth(P, None, wind, start, 300.0, 0.1, wind_perp_fps=perp)
    assert np.max(np.abs(run.theta_rad - ref.theta_rad)) < 1e-6
    assert np.max(np.abs(run.v_down_air_fps - ref.outputs["v_down_air_fps"])) < 1e-4
    assert np.max(np.abs(run.v_lat_air_fps - ref.outputs["v_lat_air_fps"])) < 1e-4
    assert np.max(np.abs(run.truth["alpha_rad"] - ref.outputs["alpha_rad"])) < 1e-6
    np.testing.assert_allclose(run.wind_plane_fps, ref.wind_plane_fps, atol=1e-12)
    assert run.altitude_ft[0] - run.altitude_ft[-1] == pytest.approx(-ref.z_ft[0] + ref.z_ft[-1])


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL_EFFECTS)
def test_magnitude_zero_is_no_effect_and_the_scale_is_continuous(gusty, name):
    wind, perp, start = gusty
    kw = dict(wind=wind, initial_state=start, duration_s=60.0, wind_perp_fps=perp, seed=4)
    base = simulate_truth(P, None, **kw)
    zero = simulate_truth(P, {name: 0.0}, **kw)
    assert zero.settings == {}
    for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
        np.testing.assert_array_equal(getattr(zero, key), getattr(base, key))

    def change(m):
        run = simulate_truth(P, {name: m}, **kw)
        return max(
            _rms(getattr(run, k) - getattr(base, k)) / scale
            for k, scale in (("theta_rad", 0.01), ("v_down_air_fps", 1.0), ("v_lat_air_fps", 1.0))
        )

    if name == "out_of_plane":
        # The pendulum plane of the 3-D model is transversely unstable (6.9-fold per period):
        # any out-of-plane start grows into the cone; the magnitude sets how soon.
        assert change(0.5) > 0.0
        return
    small, mid = change(0.01), change(0.5)
    assert mid > 0.0
    # Linear scales give 0.02; the riser (1.5 Hz at m -> 0) and the delay (0.05-s filter)
    # have a documented floor.
    limit = 0.35 if name in ("riser_elasticity", "sensor_delay") else 0.1
    assert small < limit * mid


# ----------------------------------------------------------------- limit cycles
@pytest.fixture(scope="module")
def cycles():
    """200-s flights of a varied vehicle for every effect at magnitudes 0, 0.5 and 1."""
    t = np.arange(0.0, 201.0)
    recipe = RECIPES["cdt312"]
    north, east = wind_north_east(recipe, np.random.default_rng(11), t)
    plane, perp = resolve_wind_to_plane(north, east, recipe.plane_azimuth_deg)
    wind = Wind(t, plane, np.zeros_like(plane))
    params = P.with_aero_vector(P.aero_vector() * [1.06, 0.93, 1.08, 0.95, 1.07])
    start = [0.0, 0.0, plane[0], params.V_ss_fps, math.radians(8.0), -0.03]
    kw = dict(wind=wind, initial_state=start, duration_s=200.0, wind_perp_fps=perp, seed=2)
    runs = {("none", 0.0): simulate_truth(params, None, altitude0_ft=22000.0, **kw)}
    for name in ALL_EFFECTS:
        for m in (0.5, 1.0):
            runs[name, m] = simulate_truth(params, {name: m}, altitude0_ft=22000.0, **kw)
    return runs


def _amplitude_deg(run):
    return math.degrees(oscillation_amplitude(run.time_s, run.truth["theta_true_rad"], 120.0))


def _period_s(run):
    return oscillation_period(run.time_s, run.truth["theta_true_rad"], 100.0)


@pytest.mark.slow
@pytest.mark.parametrize("magnitude", [0.5, 1.0])
@pytest.mark.parametrize("name", ("none",) + ALL_EFFECTS)
def test_the_pendulum_limit_cycle_survives(cycles, name, magnitude):
    run = cycles["none", 0.0] if name == "none" else cycles[name, magnitude]
    for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
        assert np.all(np.isfinite(getattr(run, key)))
    assert 15.0 < _amplitude_deg(run) < 45.0  # no blow-up, no glide onto +/- alpha_o
    assert 9.0 < _period_s(run) < 18.0
    late = run.v_down_air_fps[run.time_s > 100.0]
    assert 20.0 < late.mean() < 60.0 and np.all(np.diff(run.altitude_ft) < 0.0)


@pytest.mark.slow
def test_mid_magnitudes_change_the_record_visibly(cycles):
    base = cycles["none", 0.0]
    for name in ALL_EFFECTS:
        run = cycles[name, 0.5]
        d_theta = _rms(run.theta_rad - base.theta_rad)
        d_down = _rms(run.v_down_air_fps - base.v_down_air_fps)
        d_lat = _rms(run.v_lat_air_fps - base.v_lat_air_fps)
        # visible against the sensor noise (about 0.3 deg and 0.3 ft/s) ...
        assert max(d_theta / math.radians(0.3), d_down / 0.3, d_lat / 0.3) > 0.7, name
        # ... and not absurd (the swing itself is about 25 deg, 35 deg peak to rms)
        assert d_theta < math.radians(35.0) and d_down < 10.0, name


@pytest.mark.slow
def test_capsule_drag_lowers_the_amplitude(cycles):
    amplitudes = [_amplitude_deg(cycles[k]) for k in (("none", 0.0), ("capsule_drag", 0.5))]
    assert amplitudes[1] < amplitudes[0] - 0.5
    assert _amplitude_deg(cycles["capsule_drag", 1.0]) < amplitudes[1]


@pytest.mark.slow
def test_apparent_mass_slows_the_swing(cycles):
    periods = [_period_s(cycles[k]) for k in (("none", 0.0), ("apparent_mass", 0.5))]
    periods.append(_period_s(cycles["apparent_mass", 1.0]))
    assert periods[0] < periods[1] < periods[2]


@pytest.mark.slow
def test_a_weaker_database_cn_swings_wider(cycles):
    # Fig. 11: less restoring force at large alpha, larger limit cycle.
    assert _amplitude_deg(cycles["cn_shape", 0.5]) > _amplitude_deg(cycles["none", 0.0]) + 2.0


# ------------------------------------------------------------------ effect physics
@pytest.mark.slow
def test_stiff_riser_converges_to_the_rigid_model():
    start = np.array([0.0, 0.0, 3.0, P.V_ss_fps, math.radians(15.0), 0.02])
    rigid = simulate_truth(P, None, None, start, 60.0)

    def error(hz):
        run = simulate_truth(
            P, {"riser_elasticity": {"bounce_hz": hz, "damping_ratio": 0.2}}, None, start, 60.0
        )
        return np.max(np.abs(run.theta_rad - rigid.theta_rad))

    e3, e6 = error(3.0), error(6.0)
    assert e6 < 1e-3
    assert e3 / e6 == pytest.approx(4.0, rel=0.15)  # compliance ~ 1/f^2


def test_riser_bounces_at_its_frequency_and_carries_the_capsule():
    run = simulate_truth(
        P,
        {"riser_elasticity": {"bounce_hz": 1.0, "damping_ratio": 0.02}},
        None,
        _still(0.0, w_factor=1.2),
        30.0,
        0.02,
    )
    stretch = run.truth["riser_stretch_ft"]
    n = 16 * stretch.size
    spectrum = np.abs(np.fft.rfft((stretch - stretch.mean()) * np.hanning(stretch.size), n))
    freq = np.fft.rfftfreq(n, 0.02)
    band = (freq > 0.3) & (freq < 3.0)
    assert freq[band][np.argmax(spectrum[band])] == pytest.approx(1.0, rel=0.05)
    # steady vertical descent: the riser holds the capsule's weight at length L
    assert run.truth["riser_tension_lbf"][-1] == pytest.approx(P.W_L_lbf, rel=1e-6)
    assert abs(stretch[-1]) < 1e-4


def test_capsule_drag_sets_the_terminal_speed():
    cds = 300.0
    run = simulate_truth(P, {"capsule_drag": {"CDS_capsule_ft2": cds}}, None, _still(0.0), 120.0)
    # W = q (n S C_A(0) + (C_D S)_L) in a vertical descent
    drag_area = P.n_chutes * P.S_ref_ft2 * P.CA_at_zero + cds
    v_terminal = math.sqrt(2.0 * P.weight_lbf / (P.rho_slug_ft3 * drag_area))
    assert run.v_down_air_fps[-1] == pytest.approx(v_terminal, rel=1e-7)
    assert v_terminal < P.V_ss_fps


def test_density_altitude_descent_rate_goes_as_sqrt_rho0_over_rho():
    run = simulate_truth(P, {"density_altitude": 1.0}, None, _still(0.0), 300.0,
                         altitude0_ft=20000.0)  # fmt: skip
    t, v = run.time_s, run.v_down_air_fps
    canopy_ft = run.altitude_ft + P.R_C_ft
    ratio = Atmosphere(canopy_ft * 0.3048).density / Atmosphere(0.0).density
    # quasi-steady balance W - m dV/dt = q n S C_A(0), q at the canopy's density
    decel = np.gradient(v, t)
    v_pred = P.V_ss_fps * np.sqrt((1.0 - P.mass_slug * decel / P.weight_lbf) / ratio)
    late = t > 20.0
    np.testing.assert_allclose(v[late], v_pred[late], rtol=3e-4)
    assert v[late][0] / v[-1] == pytest.approx(math.sqrt(ratio[-1] / ratio[late][0]), rel=1e-3)
    np.testing.assert_allclose(run.truth["rho_slug_ft3"], RHO0_SLUG_FT3 * ratio, rtol=1e-5)


def test_density_factor_scales_the_altitude():
    # f = 0.5 at 20,000 ft is the standard atmosphere at 10,000 ft
    run = simulate_truth(P, {"density_altitude": 0.5}, None, _still(0.0), 1.0,
                         altitude0_ft=20000.0 - P.R_C_ft)  # fmt: skip
    rho_10k = Atmosphere(10000.0 * 0.3048).density[0] / Atmosphere(0.0).density[0]
    assert run.truth["rho_slug_ft3"][0] == pytest.approx(RHO0_SLUG_FT3 * rho_10k, rel=1e-5)


def test_vertical_wind_is_felt_but_not_recorded():
    run = simulate_truth(P, {"vertical_wind": 0.6}, None, _still(0.0), 300.0, seed=5)  # no swing
    wz = run.truth["wind_down_true_fps"]
    periods = run.realisation["vertical_wind"]["period_s"]
    amplitudes = run.realisation["vertical_wind"]["amplitude_fps"]
    assert np.all((periods >= 20.0) & (periods <= 120.0))
    assert math.sqrt(np.sum(amplitudes**2) / 2.0) == pytest.approx(3.0, rel=1e-12)
    assert np.std(wz) > 1.0
    # The system drifts with the air: the recorded V_n3,air (formed without W_z) follows
    # V_ss + W_z through the heave lag of linearised Eq. 1 (m dw/dt = W - D, dD/dV =
    # 2 W / V_ss): w - V_ss = W_z / (tau s + 1), tau = m V_ss / (2 W).
    keep = run.time_s > 20.0
    assert np.corrcoef(run.v_down_air_fps[keep], wz[keep])[0, 1] > 0.97
    tau = P.mass_slug * P.V_ss_fps / (2.0 * P.weight_lbf)
    lag = lti([1.0], [tau, 1.0])
    # (scipy's realisation has y = x / tau)
    _, heave, _ = lsim(lag, wz, run.time_s, X0=[tau * (run.v_down_air_fps[0] - P.V_ss_fps)])
    error = run.v_down_air_fps - P.V_ss_fps - heave
    assert _rms(error[keep]) < 0.05 * _rms(run.v_down_air_fps[keep] - wz[keep] - P.V_ss_fps)


def test_sensor_bias_shifts_the_mean_and_drifts():
    effects = {"sensor_bias": {"bias_deg": -2.0, "drift_fraction": 0.05}}
    run = simulate_truth(P, effects, None, _still(), 100.0)
    offset = run.theta_rad - run.truth["theta_true_rad"]
    assert np.mean(offset) == pytest.approx(math.radians(-2.0), rel=1e-9)
    assert offset[-1] - offset[0] == pytest.approx(0.05 * math.radians(-2.0), rel=1e-9)
    base = simulate_truth(P, None, None, _still(), 100.0)
    np.testing.assert_array_equal(run.v_down_air_fps, base.v_down_air_fps)


def _anti_correlation_lag_s(a, b, dt, max_lag):
    """Lag of b behind a at the most negative normalised cross-correlation (parabolic)."""
    a, b, n = a - a.mean(), b - b.mean(), a.size
    lags = np.arange(-max_lag, max_lag + 1)
    c = -np.correlate(b, a, "full")[n - 1 - max_lag : n + max_lag] / (n - np.abs(lags))
    k = int(np.argmax(c))
    y0, y1, y2 = c[k - 1], c[k], c[k + 1]
    return (lags[k] + 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2)) * dt


@pytest.mark.slow
def test_sensor_delay_shifts_the_theta_vlat_cross_correlation():
    # V_lat,air = |u - W_x| peaks when the line passes the vertical: theta^2 and V_lat
    # are anti-correlated, and delaying theta moves that extreme by the delay.
    base = simulate_truth(P, None, None, _still(), 300.0)
    tail = base.time_s > 100.0
    lag0 = _anti_correlation_lag_s(base.v_lat_air_fps[tail], base.theta_rad[tail] ** 2, 0.1, 34)
    for delay in (0.3, 0.8):
        run = simulate_truth(P, {"sensor_delay": {"delay_s": delay}}, None, _still(), 300.0)
        lag = _anti_correlation_lag_s(run.v_lat_air_fps[tail], run.theta_rad[tail] ** 2, 0.1, 34)
        assert lag - lag0 == pytest.approx(delay + 0.05, abs=0.01)  # delay + filter lag
        np.testing.assert_allclose(run.v_lat_air_fps, base.v_lat_air_fps, rtol=0, atol=1e-9)
    # the delayed angle is the true one 0.85 s earlier, filtered
    late = run.time_s > 5.0
    earlier = np.interp(run.time_s - 0.85, run.time_s, run.truth["theta_true_rad"])
    assert np.max(np.abs(run.theta_rad - earlier)[late]) < 1e-4


@pytest.mark.slow
def test_a_negative_sensor_delay_makes_the_velocity_channels_lag():
    # delay_s < 0: the velocity chain is the slower one. The theta^2 - V_lat extreme moves
    # the other way by |D| + 0.05 s; the angle is the true one, the velocities those of
    # the truth |D| + 0.05 s earlier.
    base = simulate_truth(P, None, None, _still(), 300.0)
    tail = base.time_s > 100.0
    lag0 = _anti_correlation_lag_s(base.v_lat_air_fps[tail], base.theta_rad[tail] ** 2, 0.1, 34)
    run = simulate_truth(P, {"sensor_delay": {"delay_s": -0.6}}, None, _still(), 300.0)
    lag = _anti_correlation_lag_s(run.v_lat_air_fps[tail], run.theta_rad[tail] ** 2, 0.1, 34)
    # (0.02 s: V_lat = |u| has a cusp at u = 0; its harmonics are lagged by the filter
    # unlike the smooth low-frequency part, which moves the extreme by a few ms more)
    assert lag - lag0 == pytest.approx(-0.65, abs=0.02)
    np.testing.assert_allclose(run.theta_rad, base.theta_rad, rtol=0, atol=1e-9)
    late = run.time_s > 5.0
    earlier = np.interp(run.time_s - 0.65, base.time_s, base.v_down_air_fps)
    assert np.max(np.abs(run.v_down_air_fps - earlier)[late]) < 2e-3


def test_aero_lag_has_the_wagner_like_phase():
    tau = 2.0
    run = simulate_truth(P, {"aero_lag": {"time_constant_s": tau}}, None, _still(), 300.0)
    keep = run.time_s >= 100.0
    x, y = run.truth["cn_static"][keep], run.truth["cn_effective"][keep]
    window = np.hanning(x.size)
    X, Y = np.fft.rfft(x * window), np.fft.rfft(y * window)
    k = int(np.argmax(np.abs(X)))
    s = 2j * math.pi * np.fft.rfftfreq(x.size, 0.1)[k]
    expected = 0.5 + 0.5 / (1.0 + 0.5 * tau * s) ** 2  # half at once, half two-pole lagged
    measured = Y[k] / X[k]
    assert math.degrees(np.angle(measured)) == pytest.approx(
        math.degrees(np.angle(expected)), abs=1.5
    )
    assert abs(measured) == pytest.approx(abs(expected), rel=0.02)
    assert np.angle(expected) < -math.radians(15.0)


def _model(effects):
    settings = resolve_effects(effects)
    return _TruthModel(P, settings, {}, Wind.constant(), None, 10000.0, 100.0)


def test_database_cn_curve_has_the_fig5_features():
    ratio_a, ratio_slope = 1.15, 0.75
    model = _model({"cn_shape": {"alpha_o_ratio": ratio_a, "slope_ratio": ratio_slope}})
    a, h = P.alpha_o * ratio_a, 1e-6

    def slope(x):
        return (model.static_cn(x + h) - model.static_cn(x - h)) / (2 * h)

    assert model.static_cn(a) == pytest.approx(0.0, abs=1e-15)
    assert slope(0.0) == pytest.approx(-P.CN_alpha / 2.0, rel=1e-7)  # as the cubic
    assert slope(a) == pytest.approx(ratio_slope * P.CN_alpha, rel=1e-7)
    # still restoring at large alpha, but less than the cubic of Eq. 6
    cubic = P.CN_alpha / (2 * P.alpha_o**2) * (1.0**3 - P.alpha_o**2 * 1.0)
    assert 0.0 < model.static_cn(1.0) < cubic


def test_damping_dips_near_zero_alpha():
    model = _model({"damping_alpha": {"dip_depth": 0.4}})
    assert model.cnadot(0.0) == pytest.approx(0.6 * P.CN_alphadot, rel=1e-12)
    assert model.cnadot(P.alpha_o) == pytest.approx(
        P.CN_alphadot * (1 - 0.4 * math.exp(-1.0)), rel=1e-12
    )
    assert model.cnadot(1.0) == pytest.approx(P.CN_alphadot, rel=1e-4)


def test_inflation_grows_the_drag_area_from_a_faster_start():
    effects = {"initial_conditions": {"fill_time_s": 10.0, "initial_area_fraction": 0.64}}
    run = simulate_truth(P, effects, None, _still(), 30.0, seed=3)
    area = run.truth["area_factor"]
    t = run.time_s
    assert area[0] == pytest.approx(0.64, rel=1e-12)
    np.testing.assert_allclose(area[t >= 10.0], 1.0, rtol=0, atol=1e-15)
    x = t[t < 10.0] / 10.0
    np.testing.assert_allclose(area[t < 10.0], 0.64 + 0.36 * (10 * x**3 - 15 * x**4 + 6 * x**5))
    r = run.realisation["initial_conditions"]
    assert run.v_down_air_fps[0] == pytest.approx(P.V_ss_fps / 0.8, rel=1e-12)
    assert run.states[0, 5] == pytest.approx(r["extra_rate_rad_s"], abs=1e-15)
    assert abs(r["extra_rate_rad_s"]) > 0.0 and abs(r["extra_lateral_fps"]) > 0.0


def test_canopy_breathing_is_a_line_off_the_swing_harmonics():
    run = simulate_truth(P, {"canopy_breathing": 1.0}, None, _still(), 300.0, seed=9)
    f_b = run.realisation["canopy_breathing"]["frequency_hz"]
    f_swing = 1.0 / _period_s(run)
    assert 0.2 < (f_b / f_swing) % 1.0 < 0.8  # not a harmonic of the swing
    area = run.truth["area_factor"]
    assert np.ptp(area) == pytest.approx(0.16, rel=0.01)
    v = run.v_down_air_fps[run.time_s > 100.0]
    n = 8 * v.size
    spectrum = np.abs(np.fft.rfft((v - v.mean()) * np.hanning(v.size), n))
    freq = np.fft.rfftfreq(n, 0.1)
    # the nearest swing harmonic is >= 0.2 f_swing (about 0.014 Hz) away
    band = (freq > f_b - 0.007) & (freq < f_b + 0.007)
    assert freq[band][np.argmax(spectrum[band])] == pytest.approx(f_b, abs=0.002)
    assert spectrum[band].max() > 3.0 * np.median(spectrum[(freq > 0.1) & (freq < 0.5)])


@pytest.mark.slow
def test_transverse_swing_mode_and_yawing_plane():
    swing = simulate_truth(
        P,
        {"transverse_swing": {"transverse_swing_deg": 5.0, "yaw_deg": 0.0}},
        None,
        _still(),
        300.0,
    )
    # without yaw the record is the in-plane angle; the transverse swing adds to V_lat,air
    np.testing.assert_allclose(swing.theta_rad, swing.states[:, 4], rtol=0, atol=1e-15)
    assert np.all(swing.v_lat_air_fps >= np.abs(swing.states[:, 2]) - 1e-12)
    # transverse pendulum: gravity plus the stable transverse C_N slope (0.02/rad)
    mL = P.m_C_slug * P.L_ft
    k = (P.m_C_slug * G_FTPS2 - P.W_C_lbf) / mL + P.n_chutes * P.q_ss_psf * P.S_ref_ft2 / mL * 0.02
    period = oscillation_period(swing.time_s, swing.truth["phi_rad"])
    assert period == pytest.approx(2 * math.pi / math.sqrt(k), rel=0.01)

    yawed = simulate_truth(
        P,
        {"transverse_swing": {"transverse_swing_deg": 0.0, "yaw_deg": 30.0}},
        None,
        _still(),
        300.0,
    )
    psi = math.radians(30.0) * yawed.time_s / 300.0
    projected = np.arctan(np.tan(yawed.states[:, 4]) * np.cos(psi))
    assert np.max(np.abs(yawed.theta_rad - projected)) < 1e-3
    assert oscillation_amplitude(yawed.time_s, yawed.theta_rad, 250.0) < 0.95 * (
        oscillation_amplitude(yawed.time_s, yawed.states[:, 4], 250.0)
    )


@pytest.mark.slow
def test_out_of_plane_swing_in_a_turned_plane_projects_onto_the_record():
    """Started in a plane turned by chi from the recorded one, without tilt, ellipse or
    cross wind, the 3-D flight stays in its plane: it is the planar truth flight (DOP853,
    an independent model) turned by chi, and the record holds atan(tan(a) cos(chi)) and
    the in-plane air speed."""
    start = _still(15.0)
    planar = simulate_truth(P, None, None, start, 30.0)
    settings = {"start_tilt_deg": 0.0, "ellipse_ratio": 0.0, "azimuth_max_deg": 40.0,
                "cross_wind_share": 0.0}  # fmt: skip
    run = simulate_truth(P, {"out_of_plane": settings}, None, start, 30.0, seed=4)
    chi = run.realisation["out_of_plane"]["azimuth_rad"]
    assert 0.5 < abs(chi) < math.radians(40.0)
    a = planar.states[:, 4]
    assert np.max(np.abs(run.theta_rad - np.arctan(np.tan(a) * math.cos(chi)))) < 1e-6
    swinging = np.abs(a) > 0.05
    opposite = chi - math.copysign(math.pi, chi)
    azimuth = np.where(a[swinging] > 0, chi, opposite)
    assert np.max(np.abs(run.truth["swing_azimuth_rad"][swinging] - azimuth)) < 1e-6
    np.testing.assert_allclose(run.v_lat_air_fps, planar.v_lat_air_fps, atol=1e-6)
    np.testing.assert_allclose(run.v_down_air_fps, planar.v_down_air_fps, atol=1e-6)


def test_out_of_plane_ellipse_opens_into_the_steady_cone():
    """A thin elliptic swing (axis ratio 0.05) in still air opens into the steady cone: by
    150-200 s the tilt is constant at the coning solution's cone angle (0.33457 rad,
    docs/spatial.md, solved as a relative equilibrium by pendctl.analysis.spatial) and
    V_lat,air, which a planar swing takes through zero twice a period, stays at the CM's
    speed on its circle (4.086 ft/s)."""
    settings = {"start_tilt_deg": 0.0, "ellipse_ratio": 0.05, "azimuth_max_deg": 0.0,
                "cross_wind_share": 0.0}  # fmt: skip
    run = simulate_truth(P, {"out_of_plane": settings}, None, _still(15.0), 200.0)
    late = run.time_s > 150.0
    assert run.truth["phi_rad"][0] == 0.0
    assert np.mean(run.truth["tilt_rad"][late]) == pytest.approx(0.33457, abs=2e-3)
    assert np.ptp(run.truth["tilt_rad"][late]) < 0.005
    assert run.v_lat_air_fps[late].min() == pytest.approx(4.086, abs=0.05)


# ------------------------------------------------------------------------ the table
def test_effect_table_is_complete_and_documented():
    assert set(EFFECTS) == set(ALL_EFFECTS) and len(ALL_EFFECTS) == 14
    for name, spec in EFFECTS.items():
        assert spec.in_library == (name not in OUT_OF_LIBRARY_EFFECTS)
        assert spec.quantity in spec.setting_names and spec.mapping and spec.candidate
        lo, hi = spec.range
        assert lo != hi and spec.value(1.0) == pytest.approx(hi, rel=1e-12)
    assert EFFECTS["capsule_drag"].range == (0.0, 400.0)
    assert EFFECTS["riser_elasticity"].range == (1.5, pytest.approx(0.3))
    assert EFFECTS["sensor_delay"].value(0.5) == 0.5


def test_bad_effect_input_is_a_one_line_value_error():
    for bad, match in (
        ({"wobble": 0.5}, "unknown effect 'wobble'"),
        ({"capsule_drag": 1.5}, r"magnitude must be in \[0, 1\]"),
        ({"capsule_drag": "big"}, "magnitude must be a number"),
        ({"aero_lag": {"tau": 1.0}}, "unknown setting 'tau'"),
        ({"riser_elasticity": {"bounce_hz": -1.0}}, "bounce_hz"),
    ):
        with pytest.raises(ValueError, match=match):
            simulate_truth(P, bad, duration_s=1.0)
    with pytest.raises(ValueError, match="initial_state"):
        simulate_truth(P, None, initial_state=[0.0, 1.0], duration_s=1.0)
    with pytest.raises(ValueError, match="effect: unknown"):
        make_case("wobble", 0.5, seed=1)


# ----------------------------------------------------------------------- the cases
@pytest.fixture(scope="module")
def cases():
    return {
        name: make_case(name, 0.7, seed=21, duration_s=60.0, holdout_duration_s=45.0)
        for name in ("none",) + ALL_EFFECTS
    }


@pytest.mark.slow
def test_cases_hide_the_answer_behind_identical_columns(cases):
    for name, case in cases.items():
        assert case.answer == (name, 0.0 if name == "none" else 0.7)
        for flight in (case.train, case.holdout):
            assert tuple(flight.columns) == FLIGHT_COLUMNS, name
            assert flight.extras == {} and flight.params == {}
            assert set(flight.metadata) == {"name", "n_chutes", "rho_slug_ft3"}
            assert flight.rho_slug_ft3 == RHO0_SLUG_FT3 and flight.n_chutes == 2
            assert flight.wind_down_fps is None
            assert name not in repr(flight) or name == "none"
        assert case.train.n_samples == 601 and case.holdout.n_samples == 451
        assert case.train.dt_s == pytest.approx(0.1)


@pytest.mark.slow
def test_cases_share_the_vehicle_and_effect_but_not_the_flight(cases):
    case = cases["sensor_bias"]
    ratio = case.params.aero_vector() / P.aero_vector()
    assert np.all(np.abs(ratio - 1.0) <= 0.1) and np.ptp(ratio) > 0.01
    assert case.train_run.settings == case.holdout_run.settings == case.settings
    assert abs(case.settings["sensor_bias"]["bias_deg"]) == pytest.approx(2.1)
    train, hold = case.train, case.holdout
    n = hold.n_samples
    assert np.max(np.abs(train.wind_plane_fps[:n] - hold.wind_plane_fps)) > 1.0
    assert train.theta_rad[0] != hold.theta_rad[0]
    assert train.altitude_ft[0] != hold.altitude_ft[0]
    for flight in (train, hold):
        assert 12000.0 <= flight.altitude_ft[0] <= 25000.0


@pytest.mark.slow
def test_cases_are_reproducible_by_seed(cases):
    again = make_case("vertical_wind", 0.7, seed=21, duration_s=60.0, holdout_duration_s=45.0)
    ref = cases["vertical_wind"]
    for a, b in ((again.train, ref.train), (again.holdout, ref.holdout)):
        for column in FLIGHT_COLUMNS:
            np.testing.assert_array_equal(a.columns[column], b.columns[column])
    other = make_case("vertical_wind", 0.7, seed=22, duration_s=60.0, holdout_duration_s=45.0)
    assert np.max(np.abs(other.train.theta_rad - ref.train.theta_rad)) > 0.01
    # magnitude 0 of any effect is the no-effect case of the same seed
    zero = make_case("aero_lag", 0.0, seed=21, duration_s=60.0, holdout_duration_s=45.0)
    np.testing.assert_array_equal(zero.train.theta_rad, cases["none"].train.theta_rad)
    assert zero.answer == ("aero_lag", 0.0) and zero.settings == {}


@pytest.mark.slow
def test_case_flights_pass_the_strict_reader(cases, tmp_path):
    flight = cases["riser_elasticity"].train
    back = read_flight(write_flight(flight, tmp_path / "sealed.csv"))
    np.testing.assert_array_equal(back.theta_rad, flight.theta_rad)
    assert back.rho_slug_ft3 == RHO0_SLUG_FT3 and back.kind == "parachute"


def test_run_plot_labels_its_axes():
    import matplotlib

    matplotlib.use("Agg")
    run = simulate_truth(P, {"sensor_bias": 0.5}, None, _still(), 20.0)
    ax_theta, ax_v = run.plot().axes.flat
    assert ax_theta.get_ylabel() == "swing angle [deg]" and ax_v.get_xlabel() == "time [s]"
    assert len(ax_theta.get_lines()) == 2 and "sensor_bias" in ax_theta.get_title()
    assert "sensor_bias" in repr(run)
