"""Touchdown Monte Carlo: dispersions, engines, resume, touchdown physics and statistics."""

import json
import math

import numpy as np
import pytest
from scipy import stats

import pendctl
from pendctl.cli import main as cli_main
from pendctl.montecarlo import (
    AeroDispersion,
    Constant,
    DispersionError,
    Dispersions,
    Normal,
    Uniform,
    capsule_velocity,
    clopper_pearson_interval,
    draw_runs,
    load_dispersions,
    logistic_sensitivity,
    run_montecarlo,
    save_dispersions,
    wilson_interval,
)
from pendctl.montecarlo import runner as mc_runner
from pendctl.params import AERO_NAMES

P = pendctl.preset("cdt311")
EXAMPLE = __import__("pathlib").Path(__file__).parents[1] / "examples" / "dispersions.toml"

#: Short descents keep the engine tests fast; limits near the medians give both outcomes
#: in a few dozen runs. Everything else is the default study.
SHORT = Dispersions.default().replace(
    inputs={"release.altitude_ft": Uniform(1500.0, 2500.0)},
    limits={"swing_angle_deg": 20.0, "horizontal_speed_fps": 30.0, "vertical_speed_fps": 36.0},
)
RUNS, CHUNK, SEED = 200, 50, 11


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def sequential(tmp_path_factory):
    out = tmp_path_factory.mktemp("seq")
    return run_montecarlo(
        RUNS, SHORT, seed=SEED, engine="sequential", out_dir=out, chunk_size=CHUNK
    )


@pytest.fixture(scope="module")
def loopback_scheduler():
    """A dask.distributed scheduler on 127.0.0.1 with two (threaded) workers."""
    import logging

    from distributed import LocalCluster

    cluster = LocalCluster(
        host="127.0.0.1", protocol="tcp", n_workers=2, threads_per_worker=1, processes=False,
        dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
    )  # fmt: skip
    yield cluster.scheduler_address
    cluster.close()


# --------------------------------------------------------------------------- physics
def test_capsule_velocity_hand_computation():
    # theta = 30 deg, theta_dot = 0.1 rad/s, R_L = 114 ft, CM velocity (5, 33) ft/s:
    # v_L = v_CM - R_L theta_dot b3, b3 = (-cos 30, sin 30)
    # -> (5 + 11.4 * 0.8660254, 33 - 11.4 * 0.5) = (14.8726896, 27.3)
    vx, vz = capsule_velocity(5.0, 33.0, math.radians(30.0), 0.1, 114.0)
    assert vx == pytest.approx(14.87268956, abs=1e-7)
    assert vz == pytest.approx(27.3, abs=1e-12)


def test_capsule_velocity_is_derivative_of_capsule_position():
    """Against central differences of r_L = r_CM + R_L b1 along a swinging, drifting run."""
    wind = pendctl.Wind(np.arange(61.0), 8.0 + 3.0 * np.sin(np.arange(61.0) / 7.0))
    run = pendctl.simulate(P, duration_s=60.0, dt_s=0.01, theta0_rad=0.4, wind=wind)
    x_L = run.x_ft + P.R_L_ft * np.sin(run.theta_rad)
    z_L = run.z_ft + P.R_L_ft * np.cos(run.theta_rad)
    vx, vz = capsule_velocity(run.u_fps, run.w_fps, run.theta_rad, run.theta_dot_rad_s, P.R_L_ft)
    fd_x = (x_L[2:] - x_L[:-2]) / 0.02
    fd_z = (z_L[2:] - z_L[:-2]) / 0.02
    # Central-difference truncation error ~ h^2/6 |x'''| < 1e-3 ft/s here.
    assert np.max(np.abs(fd_x - vx[1:-1])) < 2e-3
    assert np.max(np.abs(fd_z - vz[1:-1])) < 2e-3
    assert np.ptp(vx) > 20.0  # the swing term matters: not a trivial check


# --------------------------------------------------------------------------- dispersions
def test_sampling_statistics():
    n = 4000
    runs = draw_runs(Dispersions.default(), P, seed=3, run_indices=np.arange(n)).inputs
    tol = 4.0 / math.sqrt(n)  # 4 standard errors, in units of the standard deviation
    # Truncated normal release altitude against scipy's truncnorm moments.
    a, b = (5000 - 8000) / 1500, (12000 - 8000) / 1500
    tn = stats.truncnorm(a, b, loc=8000, scale=1500)
    h = runs["release_altitude_ft"]
    assert h.min() >= 5000 and h.max() <= 12000
    assert abs(h.mean() - tn.mean()) < tol * tn.std()
    assert h.std() == pytest.approx(tn.std(), rel=3 * tol)
    # Uniform swing amplitude: mean 7.5, std 15 / sqrt(12).
    amp = runs["swing_amplitude_deg"]
    assert abs(amp.mean() - 7.5) < tol * 15 / math.sqrt(12)
    assert amp.std() == pytest.approx(15 / math.sqrt(12), rel=3 * tol)
    # Aerodynamics: Table 2 means and standard errors (truncation removes ~0.3 %).
    for name, mean, std in zip(
        AERO_NAMES, P.aero_vector(), (0.05, 0.1, 0.1, 0.1, 0.3), strict=True
    ):
        assert abs(runs[name].mean() - mean) < tol * std, name
        assert runs[name].std() == pytest.approx(std, rel=3 * tol), name
    # Redraws: P(alpha_o < 0.02) + P(CN_alpha < 0.005) = Phi(-2.8) + Phi(-3.95) = 0.0026.
    redrawn = int(np.count_nonzero(runs["aero_redraws"]))
    expected = n * (stats.norm.cdf(-2.8) + stats.norm.cdf(-3.95))
    assert abs(redrawn - expected) < 4 * math.sqrt(expected) + 1
    assert runs["alpha_o"].min() >= 0.02


def test_gusts_are_gauss_markov_with_the_given_std_and_time():
    d = Dispersions.default().replace(
        inputs={"wind.surface_fps": 0.0, "wind.shear_fps_per_kft": 0.0, "wind.gust_std_fps": 3.0}
    )
    runs = draw_runs(d, P, seed=5, run_indices=np.arange(300))
    g = np.concatenate([w[:200] for w in runs.wind_plane_fps])
    # Lag-1 autocorrelation about the known zero mean, pooled over the runs.
    num = sum(np.dot(w[:-1], w[1:]) for w in runs.wind_plane_fps)
    lag1 = num / sum(np.dot(w[:-1], w[:-1]) for w in runs.wind_plane_fps)
    assert g.std() == pytest.approx(3.0, rel=0.03)
    assert lag1 == pytest.approx(math.exp(-1.0 / 15.0), abs=0.005)


def test_runs_depend_only_on_seed_and_index():
    a = draw_runs(SHORT, P, seed=7, run_indices=np.arange(12))
    b = draw_runs(SHORT, P, seed=7, run_indices=[9, 2, 5])
    np.testing.assert_array_equal(b.inputs.to_numpy(), a.inputs.iloc[[9, 2, 5]].to_numpy())
    np.testing.assert_array_equal(b.wind_plane_fps[0], a.wind_plane_fps[9])
    c = draw_runs(SHORT, P, seed=8, run_indices=[9])
    assert c.inputs["CA0"].iloc[0] != a.inputs["CA0"].iloc[9]
    # Changing one input leaves the others' draws alone.
    d = SHORT.replace(inputs={"wind.gust_std_fps": Constant(2.0)})
    e = draw_runs(d, P, seed=7, run_indices=np.arange(12)).inputs
    for col in ("CA0", "release_altitude_ft", "swing_phase_deg", "wind_surface_fps"):
        np.testing.assert_array_equal(e[col], a.inputs[col])


def test_example_file_is_the_documented_default():
    assert load_dispersions(EXAMPLE) == Dispersions.default()


def test_toml_round_trip(tmp_path):
    C = np.eye(5)
    C[2, 3] = C[3, 2] = -0.6
    d = Dispersions(
        aero=AeroDispersion(
            std={"CA0": 0.02, "alpha_o": 0.05, "CN_alpha": 0.05},
            correlation=C,
            mean={"CA0": 0.8, "CA_alpha": -0.2, "alpha_o": 0.25, "CN_alpha": 0.4, "CN_alphadot": 1},
            bounds={"alpha_o": (0.1, 0.5)},
        ),
        inputs={
            "release.altitude_ft": Normal(9000.0, 500.0, low=6000.0, high=11000.0),
            "wind.surface_fps": Uniform(-5.0, 5.0),
            "atmosphere.density_scale": Normal(1.0, 0.03, 0.9, 1.1),
        },
        density="constant",
        limits={"swing_rate_deg_s": 12.0},
    )
    path = tmp_path / "d.toml"
    save_dispersions(d, path)
    back = load_dispersions(path)
    assert back == d
    np.testing.assert_array_equal(back.aero.covariance, d.aero.covariance)


@pytest.mark.parametrize(
    "text, key",
    [
        ("[release]\naltitude_fft = 8000.0\n", "release.altitude_fft"),
        ('[wind]\nsurface_fps = { distribution = "gauss", mean = 1.0 }\n', "wind.surface_fps"),
        ('[wind]\nsurface_fps = { distribution = "normal", mean = 1.0, std = -2.0 }\n', ".std"),
        ('[wind]\nshear_fps_per_kft = { distribution = "normal", std = 1.0 }\n', ".mean"),
        ('[release]\naltitude_ft = { distribution = "uniform", low = 9, high = 3 }\n', ".low"),
        ("[release]\naltitude_ft = 100.0\n", "release.altitude_ft"),
        ("[limits]\nswing_angle = 20.0\n", "limits.swing_angle"),
        ("[aero]\nstd = { CA_0 = 0.1 }\n", "aero.std.CA_0"),
        ("[aero.bounds]\nalpha_o = [0.5, 0.1]\n", "aero.bounds.alpha_o"),
        ('[aero]\ncovariance_from = "identify:x.json"\nstd = { CA0 = 0.1 }\n', "aero.std"),
        ("[atmosphere]\ndensity_scale = 1.1\n", "atmosphere.density_scale"),
        ('[atmosphere]\ndensity = "isa"\n', "atmosphere.density"),
        ("[weather]\nx = 1\n", "weather"),
    ],
)
def test_validation_errors_name_the_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(DispersionError) as err:
        load_dispersions(path)
    message = str(err.value)
    assert "\n" not in message and str(path) in message and key in message


def test_covariance_from_identify_json(tmp_path):
    values = {"CA0": (0.81, 0.02), "CA_alpha": (-0.18, 0.05), "alpha_o": (0.31, 0.04)}
    values |= {"CN_alpha": (0.42, 0.03), "CN_alphadot": (1.4, 0.2)}
    est = {
        "parameters": {
            k: {"estimate": e, "stderr": s / 3, "stderr_colored": s} for k, (e, s) in values.items()
        }
    }
    (tmp_path / "est.json").write_text(json.dumps(est))
    (tmp_path / "d.toml").write_text('[aero]\ncovariance_from = "identify:est.json"\n')
    d = load_dispersions(tmp_path / "d.toml")
    assert d.aero.mean == {k: e for k, (e, _) in values.items()}
    assert d.aero.std == {k: s for k, (_, s) in values.items()}


def test_from_identification_takes_the_aero_block_of_the_colored_covariance():
    from types import SimpleNamespace

    names = ("theta0_rad", "CN_alpha", "CA0", "alpha_o", "u_air0_fps")  # 2 aero held fixed
    A = np.arange(25.0).reshape(5, 5)
    cov = A @ A.T + np.eye(5)
    est = SimpleNamespace(
        parameters=P.replace(CA0=0.7),
        result=SimpleNamespace(names=names, covariance_colored=cov),
        flight=SimpleNamespace(name="f"),
    )
    aero = AeroDispersion.from_identification(est)
    got = aero.covariance
    pos = {"CA0": 2, "alpha_o": 3, "CN_alpha": 1}
    for a, i in pos.items():
        for b, j in pos.items():
            assert got[AERO_NAMES.index(a), AERO_NAMES.index(b)] == pytest.approx(cov[i, j])
    assert aero.std["CA_alpha"] == 0.0 and aero.std["CN_alphadot"] == 0.0
    assert aero.mean["CA0"] == 0.7


# --------------------------------------------------------------------------- statistics
@pytest.mark.parametrize(
    "k, n, wilson, exact",
    # Newcombe (1998), Stat. Med. 17:857, Table II: methods 3 (score) and 5 (exact).
    [
        (81, 263, (0.2553, 0.3662), (0.2527, 0.3676)),
        (15, 148, (0.0624, 0.1605), (0.0578, 0.1617)),
        (0, 20, (0.0, 0.1611), (0.0, 0.1684)),
        (1, 29, (0.0061, 0.1718), (0.0009, 0.1776)),
    ],
)
def test_binomial_intervals_against_published_values(k, n, wilson, exact):
    np.testing.assert_allclose(wilson_interval(k, n), wilson, atol=1e-4)
    np.testing.assert_allclose(clopper_pearson_interval(k, n), exact, atol=1e-4)


def test_logistic_sensitivity_recovers_known_coefficients():
    rng = np.random.default_rng(0)
    X = rng.standard_normal((20000, 3)) * [1.0, 2.0, 0.5] + [0.0, 5.0, -1.0]
    Z = (X - X.mean(0)) / X.std(0)
    y = rng.random(20000) < 1 / (1 + np.exp(-(0.3 + 1.5 * Z[:, 0] - 0.8 * Z[:, 1])))
    np.testing.assert_allclose(logistic_sensitivity(X, y), [1.5, -0.8, 0.0], atol=0.08)
    assert logistic_sensitivity(X, np.zeros(20000, bool)) is None


# --------------------------------------------------------------------------- engines
def test_the_threads_engine_is_bit_identical_to_sequential(sequential, tmp_path):
    # Chunks on two threads, each kernel on one thread through the plain loop, against one
    # chunk at a time with the kernel in parallel over trajectories: the same numbers.
    threaded = run_montecarlo(
        RUNS, SHORT, seed=SEED, engine="threads", workers=2, out_dir=tmp_path / "threads",
        chunk_size=CHUNK,
    )  # fmt: skip
    assert threaded.engine == {"kind": "threads", "workers": 2}
    assert threaded.table.columns.equals(sequential.table.columns)
    for col in sequential.table.columns:
        np.testing.assert_array_equal(threaded.table[col], sequential.table[col], err_msg=col)


@pytest.mark.slow
def test_dask_local_and_distributed_are_bit_identical_to_sequential(
    sequential, loopback_scheduler, tmp_path
):
    local = run_montecarlo(
        RUNS, SHORT, seed=SEED, engine="dask-local", workers=2, out_dir=tmp_path / "local",
        chunk_size=CHUNK,
    )  # fmt: skip
    remote = run_montecarlo(
        RUNS, SHORT, seed=SEED, scheduler=loopback_scheduler, out_dir=tmp_path / "remote",
        chunk_size=CHUNK,
    )  # fmt: skip
    assert local.engine == {"kind": "dask-local", "workers": 2}
    assert remote.engine == {"kind": "dask-distributed", "workers": 2}
    for other in (local, remote):
        assert other.table.columns.equals(sequential.table.columns)
        for col in sequential.table.columns:
            np.testing.assert_array_equal(other.table[col], sequential.table[col], err_msg=col)
        assert other.to_dict()["exceedance"] == sequential.to_dict()["exceedance"]
    # Every run lands but those from the tail of Table 2 (small CN_alpha with a large
    # alpha_o) that leave the model's domain (docs/montecarlo.md).
    t = sequential.table
    out = t[t["status"] != "landed"]
    assert set(out["status"]) <= {"left_validity"} and len(out) <= 0.02 * RUNS
    assert (out["CN_alpha"] < 0.3).all() and (out["alpha_o"] > 0.35).all()
    np.testing.assert_array_equal(sequential.table["run_index"], np.arange(RUNS))


@pytest.mark.slow
def test_a_client_and_a_scheduler_file_give_the_sequential_numbers(
    sequential, loopback_scheduler, tmp_path
):
    from distributed import Client

    n = 2 * CHUNK  # runs depend on (seed, index) only: the first chunks of the study
    scheduler_file = tmp_path / "scheduler.json"
    scheduler_file.write_text(json.dumps({"address": loopback_scheduler}))
    with Client(loopback_scheduler) as client:
        given = run_montecarlo(n, SHORT, seed=SEED, client=client, out_dir=tmp_path / "c",
                               chunk_size=CHUNK)  # fmt: skip
        assert client.status == "running"  # the caller's client is left open
    by_file = run_montecarlo(n, SHORT, seed=SEED, scheduler_file=scheduler_file,
                             out_dir=tmp_path / "f", chunk_size=CHUNK)  # fmt: skip
    expected = sequential.table.iloc[:n]
    for other in (given, by_file):
        assert other.engine["kind"] == "dask-distributed"
        for col in expected.columns:
            np.testing.assert_array_equal(other.table[col], expected[col], err_msg=col)


@pytest.mark.slow
def test_exceedance_agrees_with_a_plain_loop_over_single_runs(sequential):
    """One pendctl.simulate call per run (same seeds) and a linear-interpolation touchdown."""
    n = 40
    table = sequential.table.iloc[:n]
    runs = draw_runs(SHORT, P, SEED, np.arange(n), duration_factor=4.0)  # long enough for all
    td = {k: [] for k in ("time", "angle", "vx", "vz")}
    for i in range(n):
        h0 = runs.inputs["release_altitude_ft"].iloc[i]
        run = pendctl.simulate(
            runs.params(i, P), duration_s=runs.inputs["duration_bound_s"].iloc[i], dt_s=0.01,
            wind=runs.wind(i), density="standard", altitude0_ft=h0,
            initial_state=runs.initial_states[i], max_step_s=0.01,
        )  # fmt: skip
        alt = h0 - run.z_ft - P.R_L_ft * np.cos(run.theta_rad)
        k = int(np.argmax(alt <= 0))
        f = alt[k - 1] / (alt[k - 1] - alt[k])

        def at(x, k=k, f=f):
            return x[k - 1] + f * (x[k] - x[k - 1])

        th, thd = at(run.theta_rad), at(run.theta_dot_rad_s)
        td["time"].append(at(run.time_s))
        td["angle"].append(abs(math.degrees(th)))
        td["vx"].append(abs(at(run.u_fps) + P.R_L_ft * thd * math.cos(th)))
        td["vz"].append(at(run.w_fps) - P.R_L_ft * thd * math.sin(th))
    # Linear interpolation over 0.01 s (error < 1e-3 deg at swing rates up to 30 deg/s)
    # against the cubic Hermite touchdown on the 0.5-s output grid.
    err = {
        "time": np.max(np.abs(np.subtract(td["time"], table["touchdown_time_s"]))),
        "angle": np.max(np.abs(np.subtract(td["angle"], table["swing_angle_deg"]))),
        "vx": np.max(np.abs(np.subtract(td["vx"], table["horizontal_speed_fps"]))),
        "vz": np.max(np.abs(np.subtract(td["vz"], table["vertical_speed_fps"]))),
    }
    assert err["time"] < 1e-3 and err["angle"] < 0.01 and err["vx"] < 0.02 and err["vz"] < 0.02
    for name, key in (
        ("swing_angle_deg", "angle"),
        ("horizontal_speed_fps", "vx"),
        ("vertical_speed_fps", "vz"),
    ):
        limit = SHORT.limits[name]
        loop = np.asarray(td[key]) > limit
        assert np.min(np.abs(np.asarray(td[key]) - limit)) > 0.05  # no run on the edge
        np.testing.assert_array_equal(loop, table[name].to_numpy() > limit)
        assert 0 < loop.sum() < n  # both outcomes present: the comparison can fail


@pytest.mark.slow
def test_interrupted_and_resumed_run_loses_and_duplicates_nothing(
    sequential, tmp_path, monkeypatch
):
    out = tmp_path / "mc"
    real = mc_runner.simulate_chunk

    def failing(study, k, runs, numba_threads=None):
        if k == 2:
            raise RuntimeError("node lost")
        return real(study, k, runs, numba_threads)

    monkeypatch.setattr(mc_runner, "simulate_chunk", failing)
    with pytest.raises(RuntimeError, match="node lost"):
        run_montecarlo(RUNS, SHORT, seed=SEED, engine="sequential", out_dir=out, chunk_size=CHUNK)
    monkeypatch.setattr(mc_runner, "simulate_chunk", real)
    assert sorted(p.name for p in out.glob("chunk-*")) == [
        "chunk-00000.parquet",
        "chunk-00001.parquet",
    ]
    # A writer killed mid-write leaves only a temporary file, which resume ignores.
    (out / ".chunk-00002.parquet.abc.tmp").write_bytes(b"PAR1 partial")
    partial = run_montecarlo(
        RUNS, SHORT, seed=SEED, engine="sequential", out_dir=out, chunk_size=CHUNK, max_chunks=1
    )
    assert not partial.complete and partial.results_path is None and len(partial.table) == 150
    resumed = run_montecarlo(
        RUNS, SHORT, seed=SEED, engine="sequential", out_dir=out, chunk_size=CHUNK
    )
    assert resumed.chunks == {"computed": 1, "reused": 3, "total": 4}
    np.testing.assert_array_equal(resumed.table["run_index"], np.arange(RUNS))
    for col in sequential.table.columns:
        np.testing.assert_array_equal(resumed.table[col], sequential.table[col], err_msg=col)
    assert not list(out.glob(".*.tmp"))
    # A damaged chunk file is computed again.
    (out / "chunk-00001.parquet").write_bytes(b"not parquet")
    again = run_montecarlo(
        RUNS, SHORT, seed=SEED, engine="sequential", out_dir=out, chunk_size=CHUNK
    )
    assert again.chunks["computed"] == 1
    np.testing.assert_array_equal(again.table["CA0"], sequential.table["CA0"])


def test_runs_that_do_not_land_are_retried_and_reported(tmp_path):
    base = {"release.altitude_ft": 2000.0, "release.swing_amplitude_deg": 14.0}
    # Stiff: alpha_o = 0.027 rad makes K3 = c CN_alpha / (2 alpha_o^2) ~ 50 1/s^2, beyond
    # the explicit step's stability at 0.1 s; a finer step lands.
    stiff = {"CA0": 0.74, "CA_alpha": -0.165, "alpha_o": 0.027, "CN_alpha": 0.37}
    d = Dispersions(aero=AeroDispersion(std={}, mean=stiff | {"CN_alphadot": 1.77}), inputs=base)
    mc = run_montecarlo(4, d, seed=2, engine="sequential", out_dir=tmp_path / "a")
    t = mc.table
    assert (t["status"] == "landed").all()
    assert (t["max_step_s"] < 0.1).any() and set(t["max_step_s"]) <= {0.1, 0.025, 0.00625}
    assert (t.loc[t["max_step_s"] < 0.1, "attempts"] > 1).all()
    # Runaway: C_A(alpha) turns negative and the cubic C_N grows as alpha^3; the run
    # leaves the model's domain within 30 s whatever the step. Reported, and counted
    # conservatively.
    runaway = {"CA0": 0.72, "CA_alpha": -0.45, "alpha_o": 0.456, "CN_alpha": 0.23}
    d = Dispersions(aero=AeroDispersion(std={}, mean=runaway | {"CN_alphadot": 1.85}), inputs=base)
    mc = run_montecarlo(2, d, seed=2, engine="sequential", out_dir=tmp_path / "b")
    assert (mc.table["status"] == "left_validity").all() and (mc.table["diverged_at_s"] < 30).all()
    assert set(mc.table["validity_limit"]) <= {"angle_of_attack", "axial_force"}
    out = mc.to_dict()
    assert out["runs_diverged"] == 2 and out["runs_landed"] == 0
    block = out["exceedance"]["swing_angle_deg"]
    assert block["trials"] == 0 and block["probability"] is None
    assert block["counting_not_landed"]["probability"] == 1.0


def test_landed_runs_are_inside_the_domain_and_finite(sequential):
    t = sequential.table
    landed = t[t["status"] == "landed"]
    cols = ["touchdown_time_s", "swing_angle_deg", "swing_rate_deg_s",
            "horizontal_speed_fps", "vertical_speed_fps", "max_swing_angle_deg"]  # fmt: skip
    assert np.isfinite(landed[cols].to_numpy()).all()
    assert (landed["swing_angle_deg"] < 90.0).all() and (landed["max_swing_angle_deg"] < 90.0).all()
    assert (
        landed["reached_ground"].all()
        and not t.loc[t["status"] != "landed", "reached_ground"].any()
    )
    assert t.loc[t["status"] != "landed", "swing_angle_deg"].isna().all()
    classes = sequential.run_classes()
    assert sum(v["count"] for v in classes.values()) == RUNS
    assert classes["landed"]["count"] == len(landed)


def test_resume_refuses_a_different_study(sequential):
    with pytest.raises(ValueError, match="different seed"):
        run_montecarlo(RUNS, SHORT, seed=SEED + 1, engine="sequential", out_dir=sequential.out_dir,
                       chunk_size=CHUNK)  # fmt: skip


def test_swing_at_touchdown_grows_with_alpha_o(sequential):
    # The limit-cycle amplitude scales with alpha_o (the describing function's
    # amplitude is proportional to it), so it must lead the sensitivity of the angle.
    sens = sequential.sensitivity()["swing_angle_deg"]
    rho = {k: v["rank_correlation_metric"] for k, v in sens.items()}
    assert max(rho, key=lambda k: abs(rho[k])) == "alpha_o"
    assert rho["alpha_o"] > 0.4
    assert "swing_phase_deg" not in sens  # circular: left out


# --------------------------------------------------------------------------- CLI
def test_cli_writes_the_contract_json(tmp_path, capsys):
    toml = tmp_path / "d.toml"
    save_dispersions(SHORT, toml)
    out = tmp_path / "mc.json"
    code = cli_main([
        "montecarlo", "--runs", "60", "--dispersions", str(toml), "--seed", "4",
        "--engine", "sequential", "--chunk-size", "25", "--out-dir", str(tmp_path / "r"),
        "--json", str(out),
    ])  # fmt: skip
    assert code == 0
    data = json.loads(out.read_text())
    assert data["runs"] == 60 and data["seed"] == 4
    assert data["engine"] == {"kind": "sequential", "workers": 1}
    for metric in ("swing_angle_deg", "horizontal_speed_fps", "vertical_speed_fps"):
        block = data["touchdown"][metric]
        assert block["p50"] <= block["p99"] <= block["max"]
    for name, limit in SHORT.limits.items():
        e = data["exceedance"][name]
        assert e["limit"] == limit and e["ci95"][0] <= e["probability"] <= e["ci95"][1]
    assert __import__("pandas").read_parquet(data["results_path"]).shape[0] == 60
    (tmp_path / "bad.toml").write_text("[wind]\nsurface = 3.0\n")
    code = cli_main(["montecarlo", "--runs", "5", "--dispersions", str(tmp_path / "bad.toml")])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and "wind.surface" in err
