"""Tests of the flight CSV reader/writer, unit conversion, wind resolution and atomic output."""

from __future__ import annotations

import math
import os
import stat

import matplotlib
import numpy as np
import pytest

from pendctl import flightdata
from pendctl.core import atomicio as _io
from pendctl.flightdata import (
    M_PER_FT,
    FlightData,
    FlightDataError,
    oscillation_periods,
    plane_wind_to_north_east,
    read_flight,
    read_sidecar,
    resolve_wind_to_plane,
    write_flight,
)
from pendctl.params import preset

matplotlib.use("Agg")

PERIOD_S = 20.0
DURATION_S = 300.0
DT_S = 0.1
N_SAMPLES = int(round(DURATION_S / DT_S)) + 1  # 3001 rows, data rows on lines 2..3002


# ----------------------------------------------------------------- test fixtures
def sine_columns(duration_s=DURATION_S, dt_s=DT_S, period_s=PERIOD_S):
    """A plausible swinging flight: theta a sine, velocities and winds smooth functions."""
    t = dt_s * np.arange(int(round(duration_s / dt_s)) + 1)
    w = 2.0 * np.pi / period_s
    return {
        "time_s": t,
        "theta_rad": 0.3 * np.sin(w * t),
        "v_down_air_fps": 25.0 + 0.5 * np.cos(2.0 * w * t),
        "v_lat_air_fps": np.abs(30.0 * np.cos(w * t)),
        "wind_plane_fps": 5.0 + 0.01 * t,
    }


def write_csv(path, columns, fmt="%.17g"):
    """Write a CSV by hand (independently of write_flight); columns: name -> values."""
    names = list(columns)
    rows = zip(*(columns[c] for c in names), strict=True)
    lines = [",".join(names)]
    lines += [",".join(v if isinstance(v, str) else fmt % v for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def csv_lines(columns, fmt="%.17g"):
    names = list(columns)
    rows = zip(*(columns[c] for c in names), strict=True)
    return [",".join(names)] + [",".join(fmt % v for v in row) for row in rows]


def set_cell(lines, line_number, column, text):
    """Replace the cell of ``column`` on 1-based ``line_number`` of a CSV line list."""
    names = lines[0].split(",")
    cells = lines[line_number - 1].split(",")
    cells[names.index(column)] = text
    lines[line_number - 1] = ",".join(cells)


def rename_column(lines, old, new):
    lines[0] = ",".join(new if c == old else c for c in lines[0].split(","))


def drop_column(lines, column):
    j = lines[0].split(",").index(column)
    for i, line in enumerate(lines):
        cells = line.split(",")
        del cells[j]
        lines[i] = ",".join(cells)


def full_flight(n=N_SAMPLES):
    """A FlightData with every channel, extras, metadata and non-round values."""
    rng = np.random.default_rng(7)
    cols = sine_columns()
    t = cols["time_s"][:n]
    return FlightData(
        time_s=t,
        theta_rad=cols["theta_rad"][:n] + 1e-3 * rng.standard_normal(n),
        v_down_air_fps=cols["v_down_air_fps"][:n] * (1 + 1e-9 * rng.standard_normal(n)),
        v_lat_air_fps=cols["v_lat_air_fps"][:n],
        wind_plane_fps=cols["wind_plane_fps"][:n] / 3.0,
        wind_down_fps=rng.standard_normal(n) * 1e-7,
        altitude_ft=8000.0 - 25.0 * t + math.pi,
        extras={"gps_quality": rng.uniform(0, 1, n), "load_lbf": 2.2e4 + rng.standard_normal(n)},
        name="drop-3-11",
        n_chutes=2,
        plane_azimuth_deg=37.5,
        rho_slug_ft3=0.0021,
        params={"CN_alpha": 0.41, "L_ft": 236.5},
    )


def assert_same_flight(a: FlightData, b: FlightData):
    assert list(a.columns) == list(b.columns)
    for column, values in a.columns.items():
        np.testing.assert_array_equal(b.columns[column], values, err_msg=column)
    for key in ("name", "n_chutes", "plane_azimuth_deg", "rho_slug_ft3", "params"):
        assert getattr(a, key) == getattr(b, key), key


# ------------------------------------------------------------------- round trip
def test_round_trip_is_exact(tmp_path):
    flight = full_flight()
    path = write_flight(flight, tmp_path / "run.csv")
    assert (tmp_path / "run.toml").is_file()
    back = read_flight(path)
    assert_same_flight(flight, back)
    assert back.source == path
    assert back.n_samples == N_SAMPLES
    assert back.dt_s == pytest.approx(DT_S, rel=1e-12)
    assert back.duration_s == pytest.approx(DURATION_S, rel=1e-12)


def test_round_trip_without_metadata_writes_no_sidecar(tmp_path):
    cols = sine_columns()
    flight = FlightData(**cols, name="plain")
    write_flight(flight, tmp_path / "plain.csv")
    assert sorted(os.listdir(tmp_path)) == ["plain.csv"]
    back = read_flight(tmp_path / "plain.csv")
    assert back.name == "plain" and back.params == {} and back.n_chutes is None
    assert back.wind_down_fps is None and back.altitude_ft is None and back.extras == {}
    for column, values in cols.items():
        np.testing.assert_array_equal(getattr(back, column), values)


def test_unnamed_flight_takes_the_file_stem(tmp_path):
    flight = FlightData(**sine_columns())
    assert flight.name is None
    write_flight(flight, tmp_path / "stem.csv")
    assert sorted(os.listdir(tmp_path)) == ["stem.csv"]
    assert read_flight(tmp_path / "stem.csv").name == "stem"


def test_rewrite_without_metadata_removes_stale_sidecar(tmp_path):
    write_flight(full_flight(), tmp_path / "a.csv")
    assert (tmp_path / "a.toml").is_file()
    write_flight(FlightData(**sine_columns(), name="a"), tmp_path / "a.csv")
    assert not (tmp_path / "a.toml").exists()
    assert read_flight(tmp_path / "a.csv").n_chutes is None


def test_si_write_scales_by_0_3048_and_reads_back(tmp_path):
    flight = full_flight()
    path = write_flight(flight, tmp_path / "si.csv", si=True)
    header = path.read_text().splitlines()[0].split(",")
    assert header == [
        "time_s",
        "theta_rad",
        "v_down_air_mps",
        "v_lat_air_mps",
        "wind_plane_mps",
        "wind_down_mps",
        "altitude_m",
        "gps_quality",
        "load_lbf",
    ]
    first = [float(v) for v in path.read_text().splitlines()[1].split(",")]
    assert first[0] == flight.time_s[0] and first[1] == flight.theta_rad[0]
    assert first[2] == flight.v_down_air_fps[0] * 0.3048
    assert first[6] == flight.altitude_ft[0] * 0.3048
    assert first[8] == flight.extras["load_lbf"][0]  # no unit suffix: not converted
    back = read_flight(path)
    for column, values in flight.columns.items():
        # two roundings (x 0.3048 then / 0.3048): within a few ulp
        np.testing.assert_allclose(back.columns[column], values, rtol=5e-16, atol=0, err_msg=column)


def test_si_file_is_converted_to_ft(tmp_path):
    cols = sine_columns()
    n = cols["time_s"].size
    si = {
        "time_s": cols["time_s"],
        "theta_rad": cols["theta_rad"],
        "v_down_air_mps": np.full(n, 7.62),  # 25 ft/s
        "v_lat_air_mps": np.full(n, 3.048),  # 10 ft/s
        "wind_plane_mps": np.full(n, -0.3048),  # -1 ft/s
        "wind_down_mps": np.full(n, 1.0),  # 3.280839895... ft/s
        "altitude_m": np.full(n, 2438.4),  # 8000 ft
        "probe_m": np.full(n, 30.48),  # extra, 100 ft
    }
    flight = read_flight(write_csv(tmp_path / "si.csv", si))
    np.testing.assert_array_equal(flight.time_s, cols["time_s"])
    np.testing.assert_array_equal(flight.theta_rad, cols["theta_rad"])
    for column, expected in (
        ("v_down_air_fps", 25.0),
        ("v_lat_air_fps", 10.0),
        ("wind_plane_fps", -1.0),
        ("wind_down_fps", 1.0 / 0.3048),
        ("altitude_ft", 8000.0),
    ):
        np.testing.assert_allclose(getattr(flight, column), expected, rtol=1e-14, err_msg=column)
    assert 1.0 / M_PER_FT == pytest.approx(3.280839895013123, rel=1e-15)
    assert list(flight.extras) == ["probe_ft"]
    np.testing.assert_allclose(flight.extras["probe_ft"], 100.0, rtol=1e-14)


# ------------------------------------------------------------------------ winds
@pytest.mark.parametrize(
    ("azimuth_deg", "plane", "perp"),
    [
        (0.0, lambda n, e: n, lambda n, e: e),
        (90.0, lambda n, e: e, lambda n, e: -n),
        (45.0, lambda n, e: (n + e) / math.sqrt(2), lambda n, e: (e - n) / math.sqrt(2)),
        (180.0, lambda n, e: -n, lambda n, e: -e),
        (-90.0, lambda n, e: -e, lambda n, e: n),
    ],
)
def test_resolve_wind_to_plane_analytic(azimuth_deg, plane, perp):
    north = np.array([1.0, 0.0, 3.0, -2.5])
    east = np.array([0.0, 1.0, 4.0, 7.0])
    along, across = resolve_wind_to_plane(north, east, azimuth_deg)
    np.testing.assert_allclose(along, plane(north, east), rtol=0, atol=1e-14)
    np.testing.assert_allclose(across, perp(north, east), rtol=0, atol=1e-14)
    n_back, e_back = plane_wind_to_north_east(along, across, azimuth_deg)
    np.testing.assert_allclose(n_back, north, rtol=0, atol=1e-14)
    np.testing.assert_allclose(e_back, east, rtol=0, atol=1e-14)


def test_resolution_preserves_horizontal_speed():
    rng = np.random.default_rng(3)
    north, east = rng.normal(size=(2, 50))
    along, across = resolve_wind_to_plane(north, east, 123.4)
    np.testing.assert_allclose(np.hypot(along, across), np.hypot(north, east), rtol=1e-14)


def north_east_columns():
    cols = sine_columns()
    n = cols["time_s"].size
    del cols["wind_plane_fps"]
    cols["wind_north_fps"] = np.full(n, 3.0)
    cols["wind_east_fps"] = np.full(n, 4.0)
    return cols


def test_north_east_winds_resolved_with_argument_azimuth(tmp_path):
    path = write_csv(tmp_path / "ne.csv", north_east_columns())
    flight = read_flight(path, plane_azimuth_deg=90.0)
    np.testing.assert_allclose(flight.wind_plane_fps, 4.0, atol=1e-14)
    assert flight.plane_azimuth_deg == 90.0
    np.testing.assert_array_equal(flight.extras["wind_north_fps"], 3.0)
    np.testing.assert_array_equal(flight.extras["wind_east_fps"], 4.0)


def test_north_east_winds_azimuth_from_sidecar_and_argument_wins(tmp_path):
    path = write_csv(tmp_path / "ne.csv", north_east_columns())
    (tmp_path / "ne.toml").write_text("plane_azimuth_deg = 0.0\n")
    np.testing.assert_allclose(read_flight(path).wind_plane_fps, 3.0, atol=1e-14)
    overridden = read_flight(path, plane_azimuth_deg=45.0)
    np.testing.assert_allclose(overridden.wind_plane_fps, 7.0 / math.sqrt(2), rtol=1e-14)
    assert overridden.plane_azimuth_deg == 45.0


def test_north_east_without_azimuth_names_the_azimuth(tmp_path):
    path = write_csv(tmp_path / "ne.csv", north_east_columns())
    with pytest.raises(FlightDataError, match="plane azimuth") as info:
        read_flight(path)
    message = str(info.value)
    assert "ne.csv" in message and "wind_north_fps" in message and "plane_azimuth_deg" in message


# ------------------------------------------------------------------- bad inputs
def _case_lines(mutate):
    def build():
        lines = csv_lines(sine_columns())
        mutate(lines)
        return "\n".join(lines) + "\n"

    return build


def _text(text):
    return lambda: text


def _decrease_time(lines):
    set_cell(lines, 60, "time_s", "5.0")


def _repeat_time(lines):
    set_cell(lines, 60, "time_s", lines[58].split(",")[0])


def _jitter_time(lines):
    for line_number in (100, 2000):
        t = float(lines[line_number - 1].split(",")[0])
        set_cell(lines, line_number, "time_s", repr(t + 0.03))


def _short_record(lines):
    del lines[502:]  # 50 s of a 20-s period: 2.5 periods


BAD_INPUTS = [
    # (id, file content builder, substrings the message must contain)
    ("missing-column", _case_lines(lambda L: drop_column(L, "v_lat_air_fps")),
     ["v_lat_air_fps", "line 1", "missing required column"]),
    ("missing-theta", _case_lines(lambda L: drop_column(L, "theta_rad")),
     ["theta_rad", "line 1", "missing"]),
    ("missing-wind", _case_lines(lambda L: drop_column(L, "wind_plane_fps")),
     ["wind_plane_fps", "line 1", "wind_north_fps"]),
    ("north-without-east",
     _case_lines(lambda L: rename_column(L, "wind_plane_fps", "wind_north_fps")),
     ["wind_east_fps", "line 1"]),
    ("non-numeric", _case_lines(lambda L: set_cell(L, 11, "theta_rad", "abc")),
     ["theta_rad", "line 11", "non-numeric", "'abc'"]),
    ("decimal-comma", _case_lines(lambda L: set_cell(L, 40, "v_down_air_fps", '"25,5"')),
     ["v_down_air_fps", "line 40", "non-numeric", "'25,5'"]),
    ("digit-separator", _case_lines(lambda L: set_cell(L, 7, "v_lat_air_fps", "1_000")),
     ["v_lat_air_fps", "line 7", "non-numeric"]),
    ("empty-cell", _case_lines(lambda L: set_cell(L, 300, "wind_plane_fps", "")),
     ["wind_plane_fps", "line 300", "empty cell"]),
    ("nan", _case_lines(lambda L: set_cell(L, 1234, "theta_rad", "nan")),
     ["theta_rad", "line 1234", "NaN/inf"]),
    ("inf", _case_lines(lambda L: set_cell(L, 5, "v_down_air_fps", "-Infinity")),
     ["v_down_air_fps", "line 5", "NaN/inf"]),
    ("overflow", _case_lines(lambda L: set_cell(L, 8, "time_s", "1e999")),
     ["time_s", "line 8", "infinity"]),
    ("time-decreasing", _case_lines(_decrease_time), ["time_s", "line 60", "not increasing"]),
    ("time-repeated", _case_lines(_repeat_time), ["time_s", "line 60", "not increasing"]),
    ("non-uniform", _case_lines(_jitter_time),
     ["time_s", "lines 100, 101, 2000, 2001", "non-uniform"]),
    ("few-periods", _case_lines(_short_record),
     ["theta_rad", "lines 2-502", "2.50 oscillation periods"]),
    ("mixed-units", _case_lines(lambda L: rename_column(L, "wind_plane_fps", "wind_plane_mps")),
     ["v_down_air_fps", "wind_plane_mps", "line 1", "mixed unit"]),
    ("duplicate-column", _case_lines(lambda L: rename_column(L, "wind_plane_fps", "theta_rad")),
     ["theta_rad", "line 1", "duplicate", "positions 2 and 5"]),
    ("empty-column-name", _case_lines(lambda L: rename_column(L, "wind_plane_fps", "")),
     ["line 1", "column 5", "empty name"]),
    ("short-row", _case_lines(lambda L: L.__setitem__(20, L[20].rsplit(",", 1)[0])),
     ["line 21", "wind_plane_fps", "missing cell"]),
    ("long-row", _case_lines(lambda L: L.__setitem__(20, L[20] + ",1.0")),
     ["line 21", "6 cells", "wind_plane_fps"]),
    ("semicolons", _case_lines(lambda L: L.__setitem__(0, L[0].replace(",", ";"))),
     ["line 1", "time_s;theta_rad", "commas"]),
    ("empty-file", _text(""), ["line 1", "empty file"]),
    ("blank-file", _text("\n \n"), ["line 1", "empty file"]),
    ("header-only", _text("time_s,theta_rad,v_down_air_fps,v_lat_air_fps,wind_plane_fps\n"),
     ["line 1", "no data rows"]),
]  # fmt: skip


@pytest.mark.parametrize(("content", "expected"), [c[1:] for c in BAD_INPUTS],
                         ids=[c[0] for c in BAD_INPUTS])  # fmt: skip
def test_bad_input_gives_one_line_error_naming_file_column_row(tmp_path, content, expected):
    path = tmp_path / "bad_flight.csv"
    path.write_text(content())
    with pytest.raises(FlightDataError) as info:
        read_flight(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path))
    for piece in expected:
        assert piece in message, (piece, message)


def test_missing_file(tmp_path):
    with pytest.raises(FlightDataError, match="nowhere.csv: cannot read file"):
        read_flight(tmp_path / "nowhere.csv")


def test_si_file_missing_column_is_named_in_si(tmp_path):
    cols = sine_columns()
    si = {
        "time_s": cols["time_s"],
        "theta_rad": cols["theta_rad"],
        "v_down_air_mps": cols["v_down_air_fps"],
        "wind_plane_mps": cols["wind_plane_fps"],
    }
    with pytest.raises(FlightDataError, match="column 'v_lat_air_mps': missing required"):
        read_flight(write_csv(tmp_path / "si.csv", si))


def test_non_uniform_rejected_naming_rows_then_accepted_with_resample(tmp_path):
    cols = sine_columns()
    t = cols["time_s"].copy()
    t[1500:] += 0.05  # one long step, ending at data row 1501 (line 1502)
    cols["time_s"] = t
    w = 2.0 * np.pi / PERIOD_S
    cols["theta_rad"] = 0.3 * np.sin(w * t)
    cols["v_down_air_fps"] = 25.0 + 0.2 * t  # linear: interpolation is exact
    path = write_csv(tmp_path / "gap.csv", cols)
    with pytest.raises(FlightDataError, match=r"lines 1502, column 'time_s': non-uniform") as info:
        read_flight(path)
    assert "gap.csv" in str(info.value)
    flight = read_flight(path, resample_dt_s=0.1)
    steps = np.diff(flight.time_s)
    np.testing.assert_allclose(steps, 0.1, rtol=1e-9)
    assert flight.time_s[0] == 0.0 and flight.time_s[-1] <= t[-1]
    assert flight.n_samples == int(np.floor(t[-1] / 0.1 + 1e-9)) + 1
    np.testing.assert_allclose(flight.v_down_air_fps, 25.0 + 0.2 * flight.time_s, rtol=1e-13)
    # linear interpolation of a sine with 200 points per period errs by at most
    # A (w h)^2 / 8 = 0.3 * (pi/100)^2 / 8 ~ 3.7e-5 rad
    np.testing.assert_allclose(flight.theta_rad, 0.3 * np.sin(w * flight.time_s), atol=4e-5)


def test_times_printed_with_few_digits_count_as_uniform(tmp_path):
    cols = sine_columns(dt_s=1.0 / 30.0)
    flight = read_flight(write_csv(tmp_path / "coarse.csv", cols, fmt="%.6f"))
    assert flight.dt_s == pytest.approx(1.0 / 30.0, rel=1e-6)


def test_bom_blank_lines_and_spaces_are_tolerated(tmp_path):
    lines = csv_lines(sine_columns())
    lines[0] = " , ".join(lines[0].split(","))
    text = "\ufeff" + "\n".join(lines) + "\n\n\n"
    path = tmp_path / "bom.csv"
    path.write_text(text, encoding="utf-8")
    flight = read_flight(path)
    assert flight.n_samples == N_SAMPLES
    np.testing.assert_array_equal(flight.theta_rad, sine_columns()["theta_rad"])


def test_pendulum_kind_needs_only_time_and_theta(tmp_path):
    cols = sine_columns()
    path = write_csv(
        tmp_path / "lab.csv", {"time_s": cols["time_s"], "theta_rad": cols["theta_rad"]}
    )
    with pytest.raises(FlightDataError, match="v_down_air_fps"):
        read_flight(path)
    lab = read_flight(path, kind="pendulum")
    assert lab.kind == "pendulum" and lab.v_down_air_fps is None and lab.wind_plane_fps is None
    np.testing.assert_array_equal(lab.theta_rad, cols["theta_rad"])


# ---------------------------------------------------------------------- periods
def test_period_estimate_of_noisy_sine():
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 300.0, 0.1)
    theta = 0.05 + 0.3 * np.sin(2 * np.pi * t / 17.0 + 0.4) + 0.006 * rng.standard_normal(t.size)
    est = oscillation_periods(t, theta)
    # crossing-time noise 0.006 / (0.3 * 2 pi / 17) ~ 0.05 s; the median of ~33 spacings
    # is good to ~0.02 s, 1e-3 relative
    assert est.period_s == pytest.approx(17.0, rel=5e-3)
    assert est.n_periods == pytest.approx(t[-1] / 17.0, rel=5e-3)
    # 300 s / 17 s = 17.6 periods: 35 crossings; noise adds none thanks to the dead band
    assert est.n_crossings == 35


def test_period_estimate_of_growing_oscillation():
    t = np.arange(0.0, 400.0, 0.1)
    theta = 0.02 * np.exp(t / 200.0) * np.sin(2 * np.pi * t / 25.0)
    est = oscillation_periods(t, theta)
    assert est.period_s == pytest.approx(25.0, rel=1e-3)


@pytest.mark.parametrize(("periods", "accepted"), [(2.5, False), (2.9, False), (3.2, True)])
def test_three_period_threshold(tmp_path, periods, accepted):
    cols = sine_columns(duration_s=periods * PERIOD_S)
    path = write_csv(tmp_path / "short.csv", cols)
    if accepted:
        assert read_flight(path).duration_s == pytest.approx(periods * PERIOD_S, rel=1e-9)
    else:
        with pytest.raises(FlightDataError, match=f"only {periods:.2f} oscillation periods"):
            read_flight(path)
        assert read_flight(path, min_periods=2.0).n_samples == cols["time_s"].size


def test_constant_theta_has_zero_periods(tmp_path):
    cols = sine_columns()
    cols["theta_rad"] = np.zeros_like(cols["time_s"])
    with pytest.raises(FlightDataError, match=r"only 0\.00 oscillation periods of data \(0 zero"):
        read_flight(write_csv(tmp_path / "flat.csv", cols))


# ---------------------------------------------------------------------- sidecar
def test_sidecar_is_read(tmp_path):
    path = write_csv(tmp_path / "cdt.csv", sine_columns())
    (tmp_path / "cdt.toml").write_text(
        'name = "CDT 3-11"\nn_chutes = 3\nplane_azimuth_deg = 30.0\nrho_slug_ft3 = 0.0019\n'
        "[params]\nCN_alpha = 0.35\nalpha_o = 0.25\n"
    )
    flight = read_flight(path)
    assert flight.name == "CDT 3-11"
    assert flight.n_chutes == 3 and flight.plane_azimuth_deg == 30.0
    assert flight.rho_slug_ft3 == 0.0019
    assert flight.params == {"CN_alpha": 0.35, "alpha_o": 0.25}
    params = flight.parameters()
    assert (params.n_chutes, params.rho_slug_ft3, params.CN_alpha, params.alpha_o) == (
        3,
        0.0019,
        0.35,
        0.25,
    )
    assert params.L_ft == preset("cdt311").L_ft


@pytest.mark.parametrize(
    ("toml", "expected"),
    [
        ("nchutes = 2\n", ["key 'nchutes'", "unknown sidecar key"]),
        ("[params]\nCN_beta = 0.1\n", ["[params] key 'CN_beta'", "unknown parameter"]),
        ('n_chutes = "two"\n', ["key 'n_chutes'", "integer"]),
        ("rho_slug_ft3 = -1.0\n", ["key 'rho_slug_ft3'", "> 0"]),
        ('plane_azimuth_deg = "NE"\n', ["key 'plane_azimuth_deg'"]),
        ("n_chutes = 2\n[params]\nn_chutes = 3\n", ["[params] key 'n_chutes'", "contradicts"]),
        ("name = \n", ["invalid sidecar TOML"]),
    ],
)
def test_sidecar_errors_name_file_and_key(tmp_path, toml, expected):
    path = write_csv(tmp_path / "flt.csv", sine_columns())
    (tmp_path / "flt.toml").write_text(toml)
    with pytest.raises(FlightDataError) as info:
        read_flight(path)
    message = str(info.value)
    assert "\n" not in message and "flt.toml" in message
    for piece in expected:
        assert piece in message, (piece, message)


def test_read_sidecar_alone(tmp_path):
    (tmp_path / "x.toml").write_text("n_chutes = 2\n")
    meta = read_sidecar(tmp_path / "x.toml")
    assert meta == {
        "name": None,
        "n_chutes": 2,
        "plane_azimuth_deg": None,
        "rho_slug_ft3": None,
        "params": {},
    }


# ------------------------------------------------------------- FlightData methods
def test_window_selects_inclusive_time_range():
    flight = full_flight()
    sub = flight.window(50.0, 150.0)
    keep = (flight.time_s >= 50.0) & (flight.time_s <= 150.0)
    assert sub.n_samples == int(keep.sum()) == 1001
    assert sub.time_s[0] == pytest.approx(50.0) and sub.time_s[-1] == pytest.approx(150.0)
    for column, values in flight.columns.items():
        np.testing.assert_array_equal(sub.columns[column], values[keep], err_msg=column)
    assert sub.params == flight.params and sub.plane_azimuth_deg == flight.plane_azimuth_deg
    sub.theta_rad[0] = 99.0  # a copy, not a view
    assert flight.theta_rad[keep][0] != 99.0
    assert flight.window(t_start_s=200.0).n_samples == 1001
    assert flight.window(t_end_s=100.0).time_s[0] == 0.0


@pytest.mark.parametrize(
    ("bounds", "expected"),
    [
        ((400.0, 500.0), "holds no samples"),
        ((100.0, 100.05), "holds one sample"),
        ((100.0, 130.0), "oscillation periods"),
        ((150.0, 50.0), "t_start_s must be < t_end_s"),
        ((float("nan"), 50.0), "t_start_s"),
    ],
)
def test_window_errors(bounds, expected):
    with pytest.raises(FlightDataError, match=expected) as info:
        full_flight().window(*bounds)
    assert "drop-3-11" in str(info.value)


def test_resample_linear_and_uniform():
    t = np.array([0.0, 0.3, 1.0, 1.7, 2.0, 3.1])
    flight = FlightData(time_s=t, theta_rad=1.0 - 2.0 * t, extras={"ramp": 5.0 * t})
    out = flight.resample(0.25)
    np.testing.assert_allclose(out.time_s, 0.25 * np.arange(13), rtol=0, atol=1e-15)
    np.testing.assert_allclose(out.theta_rad, 1.0 - 2.0 * out.time_s, atol=1e-14)
    np.testing.assert_allclose(out.extras["ramp"], 5.0 * out.time_s, atol=1e-14)
    with pytest.raises(FlightDataError, match="dt_s"):
        flight.resample(0.0)
    with pytest.raises(FlightDataError, match="exceeds the record span"):
        flight.resample(10.0)


def test_to_dataframe_and_repr():
    flight = full_flight(n=50)
    frame = flight.to_dataframe()
    assert list(frame.columns) == list(flight.columns)
    np.testing.assert_array_equal(frame["altitude_ft"].to_numpy(), flight.altitude_ft)
    text = repr(flight)
    assert "drop-3-11" in text and "n_samples=50" in text and "plane_azimuth_deg=37.5" in text
    assert len(text) < 600


def test_plot_has_labelled_axes():
    axes = full_flight(n=200).plot().axes[:, 0]
    assert len(axes) == 3
    assert axes[0].get_ylabel() == "swing angle (deg)"
    assert axes[-1].get_xlabel() == "time (s)"
    matplotlib.pyplot.close("all")


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({"v_lat_air_fps": np.zeros(10)}, "column 'v_lat_air_fps': 10 samples"),
        ({"extras": {"x": np.zeros((3, 3))}}, "column 'x': expected 1-D"),
        ({"extras": {"theta_rad": np.zeros(3001)}}, "reserved name"),
        ({"params": {"foo": 1.0}}, "[params] key 'foo'"),
        ({"time_s": np.zeros(3001)}, "row 2, column 'time_s': time not increasing"),
    ],
)
def test_flightdata_validation(changes, expected):
    fields = dict(sine_columns(), name="mem")
    fields.update(changes)
    with pytest.raises(FlightDataError) as info:
        FlightData(**fields)
    assert expected in str(info.value) and "flight 'mem'" in str(info.value)


# ------------------------------------------------------------------ atomic output
def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    # small chunks, so that rows 1-2500 are already in the temporary file when it fails
    monkeypatch.setattr(flightdata.writer, "_WRITE_CHUNK_ROWS", 500)
    flight = full_flight()
    bad = np.full(flight.n_samples, 1.0, dtype=object)
    bad[2500] = "not a number"  # set after validation, as a caller could
    flight.extras["bad"] = bad
    target = tmp_path / "out.csv"
    with pytest.raises(FlightDataError, match="column 'bad', rows 2501-3000: not numeric"):
        write_flight(flight, target)
    assert os.listdir(tmp_path) == []


def test_failed_write_keeps_previous_files(tmp_path):
    target = write_flight(full_flight(), tmp_path / "out.csv")
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    flight = full_flight()
    flight.theta_rad[-1] = np.nan  # mutated after validation: caught while writing
    with pytest.raises(FlightDataError, match=rf"row {N_SAMPLES}, column 'theta_rad'"):
        write_flight(flight, target)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_atomic_write_text_and_permissions(tmp_path):
    target = tmp_path / "result.json"
    _io.atomic_write_text(target, '{"a": 1}\n')
    assert target.read_text() == '{"a": 1}\n'
    umask = os.umask(0o022)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    os.chmod(target, 0o640)
    _io.atomic_write_text(target, "second")
    assert target.read_text() == "second"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert os.listdir(tmp_path) == ["result.json"]


def test_atomic_open_cleans_up_on_error(tmp_path):
    target = tmp_path / "x.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with _io.atomic_open(target) as handle:
            handle.write("new, partial")
            handle.flush()
            assert len(os.listdir(tmp_path)) == 2  # the temporary file exists meanwhile
            raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["x.txt"]
    with pytest.raises(ValueError, match="mode"):
        with _io.atomic_open(target, "a"):
            pass
