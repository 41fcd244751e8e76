"""The optional out-of-plane channels of a flight file (docs/flight-data.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pendctl.flightdata import FlightData, FlightDataError, read_flight, write_flight


def _planar_columns(n=601, dt=0.1):
    t = dt * np.arange(n)
    swing = 0.3 * np.sin(2 * np.pi * t / 13.8)
    return {
        "time_s": t,
        "theta_rad": swing,
        "v_down_air_fps": 31.0 + 0.5 * np.cos(4 * np.pi * t / 13.8),
        "v_lat_air_fps": np.abs(12.0 * np.cos(2 * np.pi * t / 13.8)),
        "wind_plane_fps": np.full_like(t, 3.0),
    }


def _write_csv(path, columns):
    names = list(columns)
    rows = np.column_stack([columns[c] for c in names])
    lines = [",".join(names)] + [",".join(map(repr, r)) for r in rows.tolist()]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_round_trip_keeps_both_channels_exactly(tmp_path):
    cols = _planar_columns()
    t = cols["time_s"]
    phi = 0.2 * np.cos(2 * np.pi * t / 13.8)
    v_out = -6.0 * np.sin(2 * np.pi * t / 13.8)
    flight = FlightData(**cols, phi_rad=phi, v_out_air_fps=v_out, name="oop")
    back = read_flight(write_flight(flight, tmp_path / "oop.csv"))
    assert back.out_of_plane
    assert np.array_equal(back.phi_rad, phi) and np.array_equal(back.v_out_air_fps, v_out)
    assert back.extras == {}
    # SI: the velocity converts with 0.3048 m/ft, the angle keeps its name
    si = read_flight(write_flight(flight, tmp_path / "si.csv", si=True))
    header = (tmp_path / "si.csv").read_text().splitlines()[0].split(",")
    assert "v_out_air_mps" in header and "phi_rad" in header
    np.testing.assert_allclose(si.v_out_air_fps, v_out, rtol=1e-15, atol=1e-14)


def test_planar_file_is_unchanged(tmp_path):
    """Without the channels a record writes the same bytes and reads as before."""
    cols = _planar_columns()
    path = write_flight(FlightData(**cols, name="p"), tmp_path / "p.csv")
    assert path.read_text().splitlines()[0] == (
        "time_s,theta_rad,v_down_air_fps,v_lat_air_fps,wind_plane_fps"
    )
    back = read_flight(path)
    assert back.phi_rad is None and back.v_out_air_fps is None and not back.out_of_plane


def test_degrees_alternative_is_converted(tmp_path):
    cols = _planar_columns()
    phi_deg = 10.0 * np.cos(cols["time_s"])
    flight = read_flight(_write_csv(tmp_path / "d.csv", {**cols, "phi_deg": phi_deg}))
    np.testing.assert_allclose(flight.phi_rad, phi_deg * math.pi / 180.0, rtol=1e-15)
    assert any("'phi_deg' read as 'phi_rad'" in n for n in flight.notes)
    both = {**cols, "phi_deg": phi_deg, "phi_rad": np.radians(phi_deg)}
    with pytest.raises(FlightDataError, match="'phi_deg' and 'phi_rad': both give 'phi_rad'"):
        read_flight(_write_csv(tmp_path / "both.csv", both))


def test_implausible_out_of_plane_channels_are_refused(tmp_path):
    cols = _planar_columns()
    degrees = {**cols, "phi_rad": 12.0 * np.sin(cols["time_s"])}  # degrees under _rad
    with pytest.raises(FlightDataError, match=r"column 'phi_rad': swing angle up to 12 rad .*"
                       "'phi_deg'"):  # fmt: skip
        read_flight(_write_csv(tmp_path / "deg.csv", degrees))
    fast = {**cols, "v_out_air_fps": np.full_like(cols["time_s"], 2500.0)}
    with pytest.raises(FlightDataError, match="column 'v_out_air_fps': value 2500 ft/s beyond"):
        read_flight(_write_csv(tmp_path / "fast.csv", fast))
    bad = _write_csv(tmp_path / "nan.csv", {**cols, "phi_rad": np.zeros_like(cols["time_s"])})
    text = bad.read_text().splitlines()
    text[5] = text[5].rsplit(",", 1)[0] + ",nan"
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(FlightDataError, match="line 6, column 'phi_rad': non-finite value"):
        read_flight(bad)
    # an angle at the edge of the domain is a valid (if extreme) record
    edge = {**cols, "phi_rad": np.full_like(cols["time_s"], 0.5 * math.pi)}
    assert read_flight(_write_csv(tmp_path / "edge.csv", edge)).phi_rad.max() == 0.5 * math.pi


def test_window_resample_and_decimate_carry_the_channels():
    cols = _planar_columns(n=1201, dt=0.05)
    phi = 0.1 * np.sin(cols["time_s"])
    flight = FlightData(**cols, phi_rad=phi, v_out_air_fps=2.0 * phi)
    sub = flight.window(10.0, 50.0, min_periods=0)
    assert np.array_equal(sub.phi_rad, phi[200:1001])
    half = flight.resample(0.1)
    np.testing.assert_allclose(half.v_out_air_fps, 0.2 * np.sin(half.time_s), atol=3e-5)
    dec = flight.decimate(2)
    # the anti-aliasing gain is within 3e-5 of 1 at the swing (docs/flight-data.md)
    np.testing.assert_allclose(dec.phi_rad, 0.1 * np.sin(dec.time_s), atol=0.1 * 3e-5)
