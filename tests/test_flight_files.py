"""Real-world flight files: clocks, plausibility, unit alternatives, scale and fuzz classes.

The rules are those of docs/flight-data.md ("Time base", "Plausibility", "High-rate
records"); expected values come from the construction of each file (analytic signals,
exact interpolation of linear signals, known offsets), never from the reader.
"""

from __future__ import annotations

import importlib.util
import math
import sys
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest

from pendctl.cli import main
from pendctl.flightdata import (
    FlightData,
    FlightDataError,
    FlightDataWarning,
    check_against_parameters,
    read_flight,
)
from pendctl.flightdata import reader as flight_reader
from pendctl.flightdata.decimation import decimation_factor, for_model
from pendctl.params import preset
from pendctl.simulation import Wind

PERIOD_S = 8.0
W = 2.0 * math.pi / PERIOD_S
ROOT = Path(__file__).resolve().parents[1]


def flight_columns(t):
    """A plausible swinging flight on stamps ``t``: every channel as physics has it.

    theta a sine; the descent near the cdt311 steady descent (32.9 ft/s) with its second
    harmonic; the lateral air speed the magnitude of the swing's horizontal speed (it
    follows |dtheta/dt|); a slowly varying wind; the altitude falling at the descent
    speed.
    """
    t = np.asarray(t, dtype=float)
    return {
        "time_s": t,
        "theta_rad": 0.3 * np.sin(W * t),
        "v_down_air_fps": 32.0 + 0.4 * np.cos(2.0 * W * t),
        "v_lat_air_fps": np.abs(8.0 * np.cos(W * t)),
        "wind_plane_fps": 6.0 + 2.0 * np.sin(2.0 * math.pi * t / 97.0),
        "altitude_ft": 9000.0 - 32.0 * t,
    }


def uniform_columns(dt_s=0.1, duration_s=60.0):
    return flight_columns(dt_s * np.arange(int(round(duration_s / dt_s)) + 1))


def write_csv(path, columns, fmt=repr, time_fmt=None, newline="\n", bom=False):
    names = list(columns)
    lines = [",".join(names)]
    for row in zip(*(columns[c] for c in names), strict=True):
        cells = [fmt(float(v)) for v in row]
        if time_fmt is not None:
            cells[0] = time_fmt(float(row[0]))
        lines.append(",".join(cells))
    text = newline.join(lines) + newline
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    return path


def no_warning_read(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("error", FlightDataWarning)
        return read_flight(path, **options)


# ------------------------------------------------------------------------ time base
def test_jittered_logger_clock_is_resampled_onto_its_median_step_with_a_warning(tmp_path):
    rng = np.random.default_rng(1)
    t = np.concatenate(([0.0], np.cumsum(rng.uniform(0.050, 0.052, 1200))))
    cols = flight_columns(t)
    cols["v_down_air_fps"] = 32.0 + 0.01 * t  # linear: resampling is exact
    path = write_csv(tmp_path / "arduino.csv", cols, time_fmt=lambda v: f"{v:.3f}")
    with pytest.warns(FlightDataWarning) as caught:
        flight = read_flight(path)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert "\n" not in message and "arduino.csv" in message and "clock jitter" in message
    stamps = np.round(t, 3)
    median = float(np.median(np.diff(stamps)))
    assert f"{median:.6g} s" in message and "%" in message
    np.testing.assert_allclose(np.diff(flight.time_s), median, rtol=1e-9)
    np.testing.assert_allclose(flight.v_down_air_fps, 32.0 + 0.01 * flight.time_s, atol=2e-5)
    # linear interpolation of a sine: error at most A (w h)^2 / 8 plus the stamp rounding
    bound = 0.3 * (W * 0.052) ** 2 / 8 + 0.3 * W * 5e-4
    np.testing.assert_allclose(flight.theta_rad, 0.3 * np.sin(W * flight.time_s), atol=bound)
    assert any("clock jitter" in note for note in flight.notes)


def test_cli_prints_the_jitter_warning_as_one_line(tmp_path, capsys):
    t = np.concatenate(([0.0], np.cumsum(np.random.default_rng(4).uniform(0.05, 0.052, 2400))))
    cols = flight_columns(t)
    del cols["altitude_ft"]
    cols["v_down_air_fps"] = 0.3048 * cols["v_down_air_fps"]  # refused after the warning
    path = write_csv(tmp_path / "arduino.csv", cols)
    assert main(["identify", str(path), "--json", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("pendctl: warning: ") and "clock jitter" in err[0]
    assert err[-1].startswith("pendctl: error: ") and "steady descent" in err[-1]
    assert sum("warning" in line for line in err) == 1


@pytest.mark.parametrize("jitter", [1e-6, 5e-5])
def test_clock_jitter_within_tolerance_is_uniform_without_warning(tmp_path, jitter):
    t = 0.1 * np.arange(601)
    t = t + jitter * 0.1 * np.random.default_rng(2).uniform(-1, 1, t.size)
    flight = no_warning_read(write_csv(tmp_path / "tiny.csv", flight_columns(t)))
    steps = np.diff(flight.time_s)
    assert np.ptp(steps) < 1e-12 * 0.1
    assert steps[0] == pytest.approx(0.1, rel=2 * jitter)
    Wind(flight.time_s, flight.wind_plane_fps)  # the simulator takes it (uniform grid)


def test_30_hz_clock_printed_to_6_decimals_is_uniform_and_simulable(tmp_path):
    cols = uniform_columns(dt_s=1.0 / 30.0)
    path = write_csv(tmp_path / "30hz.csv", cols, time_fmt=lambda v: f"{v:.6f}")
    flight = no_warning_read(path)
    np.testing.assert_allclose(np.diff(flight.time_s), 1.0 / 30.0, rtol=1e-7)
    np.testing.assert_allclose(flight.time_s, cols["time_s"], atol=5e-7)
    Wind(flight.time_s, flight.wind_plane_fps)
    assert any("regularised" in note for note in flight.notes)


@pytest.mark.parametrize(
    ("offset", "time_fmt"),
    [(1_734_450_000.0, lambda v: f"{v:.6f}"), (1_734_450_000.0, repr), (5e6, lambda v: f"{v:.3f}")],
)
def test_epoch_clock_is_made_relative_and_the_offset_recorded(tmp_path, offset, time_fmt):
    cols = uniform_columns(dt_s=1.0 / 30.0)
    cols["time_s"] = offset + cols["time_s"]
    flight = no_warning_read(write_csv(tmp_path / "epoch.csv", cols, time_fmt=time_fmt))
    assert flight.time_offset_s == float(time_fmt(offset))
    assert flight.time_s[0] == 0.0
    np.testing.assert_allclose(flight.time_s, uniform_columns(1.0 / 30.0)["time_s"], atol=1e-6)
    Wind(flight.time_s, flight.wind_plane_fps)
    assert any("relative" in note for note in flight.notes)


def test_clock_near_zero_keeps_its_times(tmp_path):
    cols = uniform_columns()
    cols["time_s"] = cols["time_s"] + 100.0
    flight = no_warning_read(write_csv(tmp_path / "late.csv", cols))
    assert flight.time_offset_s == 0.0
    np.testing.assert_array_equal(flight.time_s, cols["time_s"])


def two_second_gap(tmp_path):
    cols = uniform_columns(duration_s=80.0)
    t = cols["time_s"].copy()
    t[300:] += 2.0  # data row 301 -> line 302
    cols = flight_columns(t)
    return write_csv(tmp_path / "gap.csv", cols), t


def test_two_second_gap_is_refused_with_its_line_unless_resampling(tmp_path):
    path, t = two_second_gap(tmp_path)
    with pytest.raises(FlightDataError) as info:
        read_flight(path)
    message = str(info.value)
    for piece in ("gap.csv", "line", "302", "time_s", "a gap", "2.1 s", "--resample"):
        assert piece in message, (piece, message)
    flight = read_flight(path, resample_dt_s=0.1)
    np.testing.assert_allclose(np.diff(flight.time_s), 0.1, rtol=1e-9)
    expected = np.interp(flight.time_s, t, flight_columns(t)["altitude_ft"])
    np.testing.assert_allclose(flight.altitude_ft, expected, rtol=1e-12)
    assert any("resampled" in note for note in flight.notes)


def test_cli_refuses_a_gap_with_exit_2_and_writes_nothing(tmp_path, capsys):
    path, _ = two_second_gap(tmp_path)
    out = tmp_path / "est.json"
    assert main(["identify", str(path), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "302" in err and "--resample" in err
    assert not out.exists()


def test_cli_resample_option_reaches_the_reader(tmp_path):
    from pendctl.cli import _build_parser, _flight_from_args

    path, _ = two_second_gap(tmp_path)
    args = _build_parser().parse_args(["identify", str(path), "--resample", "0.2"])
    flight = _flight_from_args(args)
    np.testing.assert_allclose(np.diff(flight.time_s), 0.2, rtol=1e-9)
    args = _build_parser().parse_args(["diagnose", str(path), "--holdout", str(path),
                                       "--resample", "0.2"])  # fmt: skip
    assert args.resample == 0.2


@pytest.mark.parametrize(("kind", "line"), [("duplicated", 52), ("reversed", 52)])
def test_duplicated_or_reversed_stamp_named_then_merged_or_sorted(tmp_path, kind, line):
    cols = uniform_columns()
    t = cols["time_s"].copy()
    if kind == "duplicated":
        t[50] = t[49]
    else:
        t[49], t[50] = t[50], t[49]
    cols = flight_columns(np.round(t, 12))
    cols["time_s"] = t
    cols["v_down_air_fps"] = 30.0 + 0.1 * t  # linear in the stamp
    path = write_csv(tmp_path / "stamps.csv", cols)
    with pytest.raises(FlightDataError) as info:
        read_flight(path)
    message = str(info.value)
    assert f"line {line}" in message and f"{kind} stamp" in message and "time_s" in message
    flight = read_flight(path, resample_dt_s=0.1)
    np.testing.assert_allclose(flight.v_down_air_fps, 30.0 + 0.1 * flight.time_s, rtol=1e-12)
    assert any(kind in note for note in flight.notes)


def test_bom_and_crlf_copy_of_a_built_in_flight_reads_the_same(tmp_path):
    from pendctl.flightdata import write_flight
    from pendctl.synthetic import synthetic_flight

    original = synthetic_flight("cdt311", duration_s=60.0)
    path = write_flight(original, tmp_path / "plain.csv")
    copy = tmp_path / "bomcrlf.csv"
    copy.write_bytes(b"\xef\xbb\xbf" + path.read_bytes().replace(b"\n", b"\r\n"))
    (tmp_path / "bomcrlf.toml").write_bytes(path.with_suffix(".toml").read_bytes())
    flight = no_warning_read(copy)
    for column, values in original.columns.items():
        np.testing.assert_array_equal(flight.columns[column], values)


# ------------------------------------------------------------------ unit alternatives
def test_theta_deg_and_time_ms_are_converted_and_recorded(tmp_path):
    cols = uniform_columns()
    alt = {"time_ms": 1000.0 * cols["time_s"], "theta_deg": np.degrees(cols["theta_rad"])}
    alt.update({c: v for c, v in cols.items() if c not in ("time_s", "theta_rad")})
    flight = no_warning_read(write_csv(tmp_path / "deg.csv", alt))
    np.testing.assert_allclose(flight.theta_rad, cols["theta_rad"], rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(flight.time_s, cols["time_s"], rtol=1e-14, atol=1e-13)
    assert any("'theta_deg'" in n and "pi/180" in n for n in flight.notes)
    assert any("'time_ms'" in n and "0.001" in n for n in flight.notes)


def test_missing_column_lists_the_accepted_alternatives(tmp_path):
    cols = uniform_columns()
    del cols["theta_rad"]
    expected = r"'theta_rad': missing required column \(accepted alternatives: 'theta_deg'\)"
    with pytest.raises(FlightDataError, match=expected):
        read_flight(write_csv(tmp_path / "x.csv", cols))


def test_a_column_and_its_alternative_together_are_refused(tmp_path):
    cols = uniform_columns()
    cols["theta_deg"] = np.degrees(cols["theta_rad"])
    with pytest.raises(FlightDataError, match="'theta_rad' and 'theta_deg': both give"):
        read_flight(write_csv(tmp_path / "x.csv", cols))


# ----------------------------------------------------------------------- plausibility
def swap(cols, a, b):
    cols = dict(cols)
    cols[a], cols[b] = cols[b], cols[a]
    return cols


def scaled(cols, column, factor):
    return dict(cols, **{column: cols[column] * factor})


IMPLAUSIBLE = [
    ("v_down<->v_lat", lambda c: swap(c, "v_down_air_fps", "v_lat_air_fps"), ["v_down_air_fps"]),
    ("v_down<->wind", lambda c: swap(c, "v_down_air_fps", "wind_plane_fps"),
     ["v_down_air_fps"]),
    ("v_lat<->wind", lambda c: swap(c, "v_lat_air_fps", "wind_plane_fps"),
     ["wind_plane_fps", "swapped"]),
    ("theta in degrees", lambda c: scaled(c, "theta_rad", 180.0 / math.pi),
     ["theta_rad", "degrees", "theta_deg"]),
    ("time in ms", lambda c: scaled(c, "time_s", 1000.0), ["time_s", "milliseconds", "time_ms"]),
    ("altitude in m", lambda c: scaled(c, "altitude_ft", 0.3048),
     ["altitude_ft", "v_down_air_fps", "metres"]),
    ("huge descent", lambda c: dict(c, v_down_air_fps=np.where(np.arange(c["time_s"].size) == 7,
                                                                1e308, c["v_down_air_fps"])),
     ["v_down_air_fps", "1e+308"]),
    ("theta_dot in deg/s", lambda c: dict(c, theta_dot_rad_s=np.degrees(0.3 * W * np.cos(W * c[
        "time_s"]))), ["theta_dot_rad_s", "degrees per second"]),
    ("upward positive", lambda c: scaled(c, "v_down_air_fps", -1.0), ["v_down_air_fps"]),
    ("2-s sampling", lambda c: {k: v[::20] for k, v in c.items()}, ["time_s", "sample step 2 s"]),
]  # fmt: skip


@pytest.mark.parametrize(("mutate", "expected"), [c[1:] for c in IMPLAUSIBLE],
                         ids=[c[0] for c in IMPLAUSIBLE])  # fmt: skip
def test_implausible_channels_are_refused_with_the_reason(tmp_path, mutate, expected):
    path = write_csv(tmp_path / "odd.csv", mutate(uniform_columns(dt_s=0.1, duration_s=120.0)))
    with pytest.raises(FlightDataError) as info:
        read_flight(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path))
    for piece in expected:
        assert piece in message, (piece, message)


def test_plausible_flight_with_a_consistent_swing_rate_is_accepted(tmp_path):
    cols = uniform_columns(duration_s=120.0)
    cols["theta_dot_rad_s"] = 0.3 * W * np.cos(W * cols["time_s"]) + 0.01  # with a bias
    flight = no_warning_read(write_csv(tmp_path / "ok.csv", cols))
    check_against_parameters(flight, preset("cdt311"))  # 32 vs V_ss 32.9 ft/s


def test_descent_speed_in_metres_per_second_is_refused_against_the_parameters(tmp_path):
    cols = uniform_columns(duration_s=120.0)
    del cols["altitude_ft"]  # nothing else in the file contradicts it
    flight = read_flight(write_csv(tmp_path / "mps.csv", scaled(cols, "v_down_air_fps", 0.3048)))
    with pytest.raises(FlightDataError) as info:
        check_against_parameters(flight, preset("cdt311"))
    message = str(info.value)
    assert "mps.csv" in message and "v_down_air_fps" in message and "m/s under '_fps'" in message
    ratio = 0.3048 * 32.0 / preset("cdt311").V_ss_fps
    assert f"{ratio:.3g} times" in message


def test_identify_refuses_metres_per_second_before_fitting(tmp_path):
    from pendctl.identification.parachute import identify

    cols = uniform_columns(duration_s=120.0)
    del cols["altitude_ft"]
    path = write_csv(tmp_path / "mps.csv", scaled(cols, "v_down_air_fps", 0.3048))
    with pytest.raises(FlightDataError, match="steady descent"):
        identify(path, "cdt311")


def test_multiarm_pendulum_records_are_accepted_unchanged(data_path):
    folder = data_path("multiarm-single-pendulum")
    for path in sorted(folder.glob("*_[0-9].csv")):
        record = no_warning_read(path, kind="pendulum")
        raw = np.loadtxt(path, delimiter=",", skiprows=1)
        np.testing.assert_array_equal(record.time_s, raw[:, 0])
        assert record.notes == ()


# ------------------------------------------------------------------ high-rate records
def test_decimation_keeps_the_swing_and_removes_noise_above_the_new_nyquist_rate():
    t = np.arange(0.0, 120.0, 0.01)
    noise = np.random.default_rng(3).standard_normal(t.size)
    swing = 0.2 * np.sin(W * t) + 0.05 * np.sin(3 * W * t)
    flight = FlightData(time_s=t, theta_rad=swing, v_down_air_fps=32.0 + 0.01 * noise)
    assert decimation_factor(flight) == 10
    slow = for_model(flight)
    expected = 0.2 * np.sin(W * slow.time_s) + 0.05 * np.sin(3 * W * slow.time_s)
    # Kaiser-window FIR: passband gain within 3e-5 of 1 below 0.5 Hz, ends reflected
    np.testing.assert_allclose(slow.theta_rad, expected, atol=2e-5)
    assert np.mean(slow.v_down_air_fps) == pytest.approx(32.0, abs=1e-3)
    # white noise through a low-pass at 0.8 of the new Nyquist rate: variance x 0.08
    ratio = np.std(slow.v_down_air_fps) / 0.01
    assert ratio == pytest.approx(math.sqrt(0.08), rel=0.1)
    assert any("decimated by 10" in note for note in slow.notes)


def test_records_near_the_model_rate_are_not_decimated():
    t = np.arange(0.0, 120.0, 0.05)
    flight = FlightData(time_s=t, theta_rad=0.2 * np.sin(W * t))
    assert decimation_factor(flight) == 1 and for_model(flight) is flight


# ---------------------------------------------------------------- reading at scale
@pytest.fixture
def small_head(monkeypatch):
    """Make the bulk path serve files of a few kB, as it serves files above 1 MB."""
    monkeypatch.setattr(flight_reader, "HEAD_BYTES", 4096)


def test_bulk_parse_reads_exactly_what_the_strict_parse_reads(tmp_path, small_head):
    cols = uniform_columns(duration_s=120.0)
    path = write_csv(tmp_path / "big.csv", cols)
    assert path.stat().st_size > 10 * flight_reader.HEAD_BYTES
    flight = no_warning_read(path)
    for column, values in cols.items():
        np.testing.assert_array_equal(getattr(flight, column), values)


def test_error_on_line_2_is_found_without_the_bulk_parse(tmp_path, small_head, monkeypatch):
    lines = write_csv(tmp_path / "x.csv", uniform_columns(duration_s=120.0)).read_text()
    lines = lines.splitlines()
    cells = lines[1].split(",")
    cells[1] = "oops"
    lines[1] = ",".join(cells)
    path = tmp_path / "early.csv"
    path.write_text("\n".join(lines) + "\n")

    def never(*args):
        raise AssertionError("the bulk parse ran")

    monkeypatch.setattr(flight_reader, "_bulk_table", never)
    with pytest.raises(FlightDataError, match=r"early.csv: line 2, column 'theta_rad': non-"):
        read_flight(path)


@pytest.mark.parametrize("bad", ["nan", "1e999", "x", ""])
def test_late_errors_are_named_by_the_strict_fallback(tmp_path, small_head, bad):
    lines = write_csv(tmp_path / "x.csv", uniform_columns(duration_s=120.0)).read_text()
    lines = lines.splitlines()
    cells = lines[1000].split(",")
    cells[2] = bad
    lines[1000] = ",".join(cells)
    path = tmp_path / "late.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(FlightDataError, match=r"late.csv: line 1001, column 'v_down_air_fps'"):
        read_flight(path)


@pytest.mark.slow
def test_reader_memory_stays_within_a_few_times_the_file_size(tmp_path):
    cols = uniform_columns(dt_s=0.01, duration_s=300.0)
    path = write_csv(tmp_path / "rate.csv", cols)
    size = path.stat().st_size
    assert size > 2 * flight_reader.HEAD_BYTES
    tracemalloc.start()
    try:
        read_flight(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # the numbers take 0.5 x the text; allow two copies of the text plus a fixed 24 MB for
    # the strict parse of the head and numpy's read buffers (the row-by-row parse of the
    # whole file took 32 x the file size)
    assert peak < 2 * size + 24e6, (peak, size)


# ---------------------------------------------------------------------- fuzz classes
def _fuzz_module():
    spec = importlib.util.spec_from_file_location("fuzz", ROOT / "scripts/fuzz_flight_files.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_fuzz_classes_no_valid_refused_no_wrong_accepted_every_refusal_named(tmp_path):
    fuzz = _fuzz_module()
    cases = fuzz.all_cases(seed=0)
    # every class, a few cases each (the script runs them all); the sidecar range
    # checks of Table 1 values (absurd-mass, huge-riser) belong to parameter validation
    picked, seen = [], {}
    for case in cases:
        if case.name in ("absurd-mass", "huge-riser"):
            continue
        if seen.get(case.klass, 0) < 4:
            seen[case.klass] = seen.get(case.klass, 0) + 1
            picked.append(case)
    assert len(seen) >= 12
    counts, undetectable, problems = fuzz.run(picked, tmp_path)
    assert not problems, problems
    assert counts["clean refusals"] > 0 and counts["correct acceptances"] > 0


def test_sidecar_with_a_bom_is_read_and_a_non_utf8_one_is_named_by_line(tmp_path):
    path = write_csv(tmp_path / "flt.csv", uniform_columns(duration_s=120.0))
    sidecar = path.with_suffix(".toml")
    sidecar.write_bytes(b"\xef\xbb\xbfn_chutes = 3\nname = 'drop'\n")
    flight = read_flight(path)
    assert flight.n_chutes == 3 and flight.name == "drop"
    sidecar.write_bytes(b"n_chutes = 3\nname = 'dr\xffop'\n")
    expected = r"flt.toml: line 2: .*not UTF-8 text \(byte 23: 0xff\)"
    with pytest.raises(FlightDataError, match=expected):
        read_flight(path)
