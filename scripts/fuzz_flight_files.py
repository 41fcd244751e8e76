"""Corrupted and unusual flight files and parameter files through pendctl's reader.

Each case is a flight CSV (with its sidecar TOML) derived from one built-in stand-in
flight by one change of a known class: swapped columns, unit mistakes, clock jitter,
epoch clocks, printed precision, gaps, duplicated and reversed stamps, NaN/inf tokens,
junk, huge values, BOM/CRLF, a time column in milliseconds, sidecar parameter mistakes.
Every case states what a correct reader does with it: accept it (and then the data read
must equal the intended data) or refuse it with a message that names the file and the
cause. A case is read as ``pendctl identify`` reads it, up to the fit:
``read_flight(path)`` and the steady-descent check against the flight's parameter set
(``check_against_parameters(flight, flight.parameters())``), each under a time bound.

The table counts: clean refusals, correct acceptances, valid files refused, wrong files
accepted (a bad file accepted, or a valid one read with wrong data), messages without a
cause (no file or no line/column/key named, or not the expected column), crashes (any
exception other than FlightDataError/ParameterError), hangs (over the time bound).
Files a reader cannot tell from valid ones are listed apart, each with the reason.

Usage::

    python scripts/fuzz_flight_files.py [--list] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import shutil
import signal
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pendctl.flightdata import (
    FlightDataError,
    check_against_parameters,
    read_flight,
    write_flight,
)
from pendctl.params import ParameterError
from pendctl.synthetic import synthetic_flight

#: Seconds a case may take before it counts as a hang.
TIME_BOUND_S = 30.0
OUTCOMES = (
    "clean refusals",
    "correct acceptances",
    "valid files refused",
    "wrong files accepted",
    "messages without a cause",
    "crashes",
    "hangs",
)
COLUMNS = (
    "time_s",
    "theta_rad",
    "v_down_air_fps",
    "v_lat_air_fps",
    "wind_plane_fps",
    "altitude_ft",
)


@dataclass
class Case:
    """One fuzz file: its class, what a correct reader does, how to build and check it.

    ``expect`` is ``"accept"``, ``"refuse"`` or ``"undetectable"`` (a wrong file that no
    reader can tell from a valid one; ``reason`` says why). ``cause`` holds substrings
    the refusal must contain; ``check(flight)`` is True when an accepted file's data are
    the intended ones.
    """

    klass: str
    name: str
    expect: str
    lines: list | object = None
    raw: bytes | None = None
    sidecar: str | None = None
    cause: tuple = ()
    check: object = None
    reason: str = ""
    warn: bool = False
    columns: dict = field(default_factory=dict)


# ------------------------------------------------------------------- the base flight
def base_columns(seed: int = 3) -> tuple[dict, str]:
    """Columns of a 150-s stand-in flight and its sidecar text."""
    flight = synthetic_flight("cdt311", seed=seed, duration_s=150.0)
    folder = Path(tempfile.mkdtemp())
    write_flight(flight, folder / "base.csv")
    sidecar = (folder / "base.toml").read_text()
    shutil.rmtree(folder)
    return {c: getattr(flight, c) for c in COLUMNS}, sidecar


_LINES = {}


def to_lines(columns: dict, fmt=repr) -> list:
    """CSV lines of ``columns`` (a fresh list; the text of a column set is cached)."""
    key = (tuple((c, id(v)) for c, v in columns.items()), fmt)
    if key in _LINES:
        return list(_LINES[key][1])
    names = list(columns)
    rows = zip(*(columns[c] for c in names), strict=True)
    lines = [",".join(names)] + [",".join(fmt(float(v)) for v in row) for row in rows]
    _LINES[key] = (columns, lines)  # the columns are kept so that their ids stay unique
    return list(lines)


def lazy_lines(columns: dict):
    """``to_lines(columns)`` when the case is written (most runs need a few cases only)."""
    return lambda: to_lines(columns)


def time_formatted(columns: dict, fmt, rename=None):
    """Lazy lines of ``columns`` with the time cells printed by ``fmt`` (and renamed)."""

    def build():
        lines = to_lines(columns)
        if rename:
            lines[0] = lines[0].replace("time_s", rename, 1)
        rows = zip(columns["time_s"], lines[1:], strict=True)
        return [lines[0]] + [fmt(float(t)) + "," + r.split(",", 1)[1] for t, r in rows]

    return build


def _si_name(column: str) -> str:
    return column.replace("_fps", "_mps").replace("_ft", "_m")


def same(a, b, rtol=1e-12, atol=1e-12) -> bool:
    return a is not None and a.shape == b.shape and bool(np.allclose(a, b, rtol=rtol, atol=atol))


def matches(base: dict, **tol):
    """A check that every base column was read back unchanged (to ``tol``)."""

    def check(flight):
        return all(same(getattr(flight, c), base[c], **tol) for c in COLUMNS)

    return check


# ------------------------------------------------------------------------ the cases
def valid_cases(base: dict, sidecar: str, rng) -> list:
    cases = []
    add = cases.append
    lines = to_lines(base)
    add(Case("valid", "clean", "accept", lines, sidecar=sidecar, check=matches(base)))
    text = "\n".join(lines) + "\n"
    for name, raw in (
        ("bom", b"\xef\xbb\xbf" + text.encode()),
        ("crlf", text.replace("\n", "\r\n").encode()),
        ("bom-crlf", b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode()),
        ("no-final-newline", text.rstrip("\n").encode()),
        ("trailing-blank-lines", (text + "\n\n").encode()),
        ("spaced-header", text.replace(",", " , ", len(COLUMNS) - 1).encode()),
        (
            "quoted-header",
            ",".join(f'"{c}"' for c in COLUMNS).encode()
            + b"\n"
            + "\n".join(lines[1:]).encode()
            + b"\n",
        ),
    ):
        add(Case("BOM/CRLF/layout", name, "accept", raw=raw, sidecar=sidecar, check=matches(base)))
    order = list(rng.permutation(COLUMNS))
    add(
        Case(
            "BOM/CRLF/layout",
            "column-order",
            "accept",
            to_lines({c: base[c] for c in order}),
            sidecar=sidecar,
            check=matches(base),
        )
    )
    # printed precision: 10 Hz at 1-9 decimals, 30 Hz at 6 decimals
    for decimals in range(1, 10):
        cols = dict(base)
        lines = to_lines(cols)
        times = [f"{t:.{decimals}f}" for t in base["time_s"]]
        lines = [lines[0]] + [
            f"{t},{r.split(',', 1)[1]}" for t, r in zip(times, lines[1:], strict=True)
        ]
        add(
            Case(
                "precision",
                f"10Hz-{decimals}-decimals",
                "accept",
                lines,
                sidecar=sidecar,
                check=matches(base, rtol=0, atol=1e-9),
            )
        )
    for rate, decimals in ((30, 6), (30, 4), (30, 3), (50, 3), (25, 2), (100, 2), (60, 5)):
        dt = 1.0 / rate
        t = dt * np.arange(int(150.0 / dt) + 1)
        cols = {c: np.interp(t, base["time_s"], v) for c, v in base.items()}
        cols["time_s"] = t
        lines = time_formatted(cols, lambda v, d=decimals: f"{v:.{d}f}")
        add(
            Case(
                "precision",
                f"{rate}Hz-{decimals}-decimals",
                "accept",
                lines,
                sidecar=sidecar,
                check=_time_check(t, 1e-6),
            )
        )
    # %g with few significant digits
    for digits in (6, 7, 8):
        lines = to_lines(base, fmt=lambda v, d=digits: f"{v:.{d}g}")
        add(
            Case(
                "precision",
                f"g{digits}",
                "accept",
                lines,
                sidecar=sidecar,
                check=matches(base, rtol=10.0 ** (1 - digits), atol=1e-6),
            )
        )
    # clock jitter within the printed precision and logger jitter
    dt = float(base["time_s"][1] - base["time_s"][0])
    for rel in (1e-8, 1e-7, 1e-6, 1e-5, 4e-5):  # +-0.0001 % is 1e-6
        t = base["time_s"] + rel * dt * rng.uniform(-1, 1, base["time_s"].size)
        cols = dict(base, time_s=t)
        add(
            Case(
                "jitter",
                f"stamp-jitter-{rel:g}",
                "accept",
                lazy_lines(cols),
                sidecar=sidecar,
                check=_time_check(base["time_s"], 1e-5),
            )
        )
    for drift in (1e-6, 1e-4, -1e-3):  # a clock running fast or slow is still uniform
        cols = dict(base, time_s=base["time_s"] * (1.0 + drift))
        add(
            Case(
                "jitter",
                f"clock-drift-{drift:g}",
                "accept",
                lazy_lines(cols),
                sidecar=sidecar,
                check=_time_check(base["time_s"] * (1.0 + drift), 1e-9),
            )
        )
    for low, high in (
        (0.050, 0.052),
        (0.095, 0.105),
        (0.09, 0.11),
        (0.048, 0.053),
        (0.099, 0.101),
        (0.0333, 0.0334),
    ):
        for seed in range(3):
            r = np.random.default_rng(seed)
            steps = r.uniform(low, high, int(150.0 / low) + 1)
            t = np.concatenate(([0.0], np.cumsum(steps)))
            t = t[t <= 150.0]
            cols = {c: np.interp(t, base["time_s"], v) for c, v in base.items()}
            cols["time_s"] = t
            add(
                Case(
                    "jitter",
                    f"logger-{low:g}-{high:g}-s{seed}",
                    "accept",
                    lazy_lines(cols),
                    sidecar=sidecar,
                    warn=True,
                    check=_resampled_check(base, float(np.median(np.diff(t)))),
                )
            )
    # epoch and offset clocks
    for offset, fmt in (
        (1.7e9, "{:.6f}"),
        (1.7e9, "{:.3f}"),
        (1.7e9, "{!r}"),
        (1.734e12, "{:.0f}"),
        (5e6, "{:.6f}"),
        (3.5e5, "{:.2f}"),
        (100.0, "{!r}"),
        (12345.678, "{:.4f}"),
    ):
        if offset > 1e11:  # epoch milliseconds: as time_ms
            cols = dict(base, time_s=offset + 1000.0 * base["time_s"])
            lines = time_formatted(cols, fmt.format, rename="time_ms")
        else:
            lines = time_formatted(dict(base, time_s=offset + base["time_s"]), fmt.format)
        relative = offset > 1e5
        add(
            Case(
                "epoch clock",
                f"offset-{offset:g}-{fmt}",
                "accept",
                lines,
                sidecar=sidecar,
                check=_time_check(base["time_s"] + (0.0 if relative else offset), 2e-6),
            )
        )
    # unit-suffixed alternatives and SI files
    deg = dict(base)
    deg["theta_deg"] = np.degrees(deg.pop("theta_rad"))
    add(
        Case(
            "units",
            "theta_deg",
            "accept",
            to_lines(deg),
            sidecar=sidecar,
            check=matches(base, rtol=1e-12),
        )
    )
    ms = dict(base)
    ms["time_ms"] = 1000.0 * ms.pop("time_s")
    add(
        Case(
            "units",
            "time_ms",
            "accept",
            to_lines(ms),
            sidecar=sidecar,
            check=matches(base, rtol=1e-12),
        )
    )
    si = {
        c.replace("_fps", "_mps").replace("_ft", "_m"): (
            v * 0.3048 if c.endswith(("_fps", "_ft")) else v
        )
        for c, v in base.items()
    }
    add(
        Case(
            "units",
            "si-file",
            "accept",
            to_lines(si),
            sidecar=sidecar,
            check=matches(base, rtol=1e-12),
        )
    )
    return cases


def _time_check(expected_time, atol):
    def check(flight):
        return flight.n_samples == expected_time.size and bool(
            np.allclose(flight.time_s, expected_time, rtol=0.0, atol=atol)
        )

    return check


def _resampled_check(base, step):
    def check(flight):
        if abs(flight.dt_s - step) > 1e-9 * step:
            return False
        theta = np.interp(flight.time_s, base["time_s"], base["theta_rad"])
        # interpolation of an interpolation: within a fraction of the noise-free signal
        return bool(np.abs(flight.theta_rad - theta).max() < 0.02)

    return check


def bad_cases(base: dict, sidecar: str, rng) -> list:
    cases = []
    add = cases.append
    names = list(base)

    def renamed(old, new):
        lines = to_lines(base)
        lines[0] = ",".join(new if c == old else old if c == new else c for c in names)
        return lines

    # swapped columns (header names exchanged)
    for a, b in (
        ("v_down_air_fps", "v_lat_air_fps"),
        ("v_down_air_fps", "wind_plane_fps"),
        ("v_lat_air_fps", "wind_plane_fps"),
        ("theta_rad", "v_lat_air_fps"),
        ("theta_rad", "wind_plane_fps"),
        ("theta_rad", "v_down_air_fps"),
        ("v_down_air_fps", "altitude_ft"),
        ("time_s", "theta_rad"),
        ("time_s", "altitude_ft"),
        ("v_lat_air_fps", "altitude_ft"),
    ):
        add(
            Case(
                "swapped columns",
                f"{a}<->{b}",
                "refuse",
                renamed(a, b),
                sidecar=sidecar,
                cause=(),
            )
        )
    # swapped with a vertical wind column
    with_down = dict(base, wind_down_fps=0.3 * rng.standard_normal(base["time_s"].size))
    for a in ("v_down_air_fps", "v_lat_air_fps"):
        cols = dict(with_down)
        cols[a], cols["wind_down_fps"] = cols["wind_down_fps"], cols[a]
        add(
            Case(
                "swapped columns", f"{a}<->wind_down_fps", "refuse", to_lines(cols), sidecar=sidecar
            )
        )
    # swaps in an SI file and in a CRLF file
    si = {_si_name(c): (v * 0.3048 if c.endswith(("_fps", "_ft")) else v) for c, v in base.items()}
    for a, b in (("v_down_air_mps", "v_lat_air_mps"), ("v_lat_air_mps", "wind_plane_mps")):
        lines = to_lines(si)
        lines[0] = ",".join(b if c == a else a if c == b else c for c in lines[0].split(","))
        add(Case("swapped columns", f"SI {a}<->{b}", "refuse", lines, sidecar=sidecar))
    for a, b in (("v_down_air_fps", "v_lat_air_fps"), ("v_down_air_fps", "wind_plane_fps")):
        text = "\r\n".join(renamed(a, b)) + "\r\n"
        add(
            Case("swapped columns", f"CRLF {a}<->{b}", "refuse", raw=text.encode(), sidecar=sidecar)
        )
    # unit mistakes
    for column, factor, label in (
        ("v_down_air_fps", 0.3048, "m/s under _fps"),
        ("theta_rad", 180.0 / math.pi, "degrees under _rad"),
        ("time_s", 1000.0, "ms under time_s"),
        ("time_s", 1.0 / 60.0, "minutes under time_s"),
        ("time_s", 1e6, "microseconds under time_s"),
        ("altitude_ft", 0.3048, "m under _ft"),
        ("altitude_ft", 12.0, "inches under _ft"),
    ):
        cols = dict(base)
        cols[column] = cols[column] * factor
        add(
            Case(
                "unit mistakes",
                label + f" ({column})",
                "refuse",
                to_lines(cols),
                sidecar=sidecar,
                cause=(column,),
            )
        )
    every = dict(base)
    for c in ("v_down_air_fps", "v_lat_air_fps", "wind_plane_fps"):
        every[c] = every[c] * 0.3048
    add(
        Case(
            "unit mistakes",
            "m/s under every _fps",
            "refuse",
            to_lines(every),
            sidecar=sidecar,
            cause=("v_down_air_fps",),
        )
    )
    for column, why in (
        ("v_lat_air_fps", "a lateral speed of 1.5 instead of 5 ft/s is a plausible smaller swing"),
        ("wind_plane_fps", "winds of any size are plausible"),
    ):
        cols = dict(base)
        cols[column] = cols[column] * 0.3048
        add(
            Case(
                "unit mistakes",
                f"m/s under {column} only",
                "undetectable",
                to_lines(cols),
                sidecar=sidecar,
                reason=why,
            )
        )
    for factor, label, why in (
        (
            1.0 / 1.68781,
            "knots",
            "0.59 of the steady descent: within the density and drag "
            "margin (0.5-2) that a real flight needs",
        ),
        (1.0 / 0.911344, "km/h", "1.10 of the steady descent"),
    ):
        cols = dict(base)
        cols["v_down_air_fps"] = cols["v_down_air_fps"] * factor
        add(
            Case(
                "unit mistakes",
                f"{label} under v_down_air_fps",
                "undetectable",
                to_lines(cols),
                sidecar=sidecar,
                reason=why,
            )
        )
    # gaps, misplaced, duplicated and reversed stamps
    n = base["time_s"].size
    for gap_s, at in ((2.0, 700), (0.5, 300), (10.0, 1000), (0.1, 500), (0.2, 900), (30.0, 400)):
        cols = dict(base)
        t = base["time_s"].copy()
        t[at:] += gap_s
        cols["time_s"] = t
        add(
            Case(
                "gaps",
                f"gap-{gap_s:g}s-line-{at + 2}",
                "refuse",
                to_lines(cols),
                sidecar=sidecar,
                cause=(f"line {at + 2}", "time_s"),
            )
        )
    for at, shift in ((50, 0.04), (800, -0.05), (1200, 0.09)):
        cols = dict(base)
        t = base["time_s"].copy()
        t[at] += shift
        cols["time_s"] = t
        add(
            Case(
                "gaps",
                f"misplaced-line-{at + 2}",
                "refuse",
                to_lines(cols),
                sidecar=sidecar,
                cause=(f"{at + 2}", "time_s"),
            )
        )
    for at in (10, 600, n - 1):
        lines = to_lines(base)
        cells = lines[at + 1].split(",")
        cells[0] = lines[at].split(",")[0]
        lines[at + 1] = ",".join(cells)
        add(
            Case(
                "gaps",
                f"duplicated-line-{at + 2}",
                "refuse",
                lines,
                sidecar=sidecar,
                cause=(f"line {at + 2}", "time_s"),
            )
        )
        lines = to_lines(base)
        lines[at], lines[at + 1] = lines[at + 1], lines[at]
        add(
            Case(
                "gaps",
                f"reversed-line-{at + 1}",
                "refuse",
                lines,
                sidecar=sidecar,
                cause=(f"line {at + 1}", "time_s"),
            )
        )
    # NaN/inf tokens, junk cells, huge values
    tokens = (
        "nan",
        "NaN",
        "inf",
        "-inf",
        "Infinity",
        "1e999",
        "-1e400",
        "",
        " ",
        "abc",
        "1,5",
        "0x10",
        "1_000",
        "--1",
        "1.2.3",
        "e5",
        "null",
        "None",
        "#",
        "١٢",
    )
    for k, (token, shift) in enumerate((t, s) for t in tokens for s in range(3)):
        column = names[(k + 2 * shift) % len(names)]
        line = 2 + int(rng.integers(0, n))
        lines = to_lines(base)
        cells = lines[line - 1].split(",")
        cells[names.index(column)] = f'"{token}"' if "," in token else token
        lines[line - 1] = ",".join(cells)
        add(
            Case(
                "NaN/inf/junk cells",
                f"{token!r}-in-{column}-line-{line}",
                "refuse",
                lines,
                sidecar=sidecar,
                cause=(f"line {line}", column),
            )
        )
    for column in names:
        for value in ("1e308", "-1e308", "1e300", "1e30", "1.7976931348623157e308", "-1e30"):
            if column == "time_s" and value.startswith("-"):
                continue
            line = 2 + int(rng.integers(1, n - 1))
            lines = to_lines(base)
            cells = lines[line - 1].split(",")
            cells[names.index(column)] = value
            lines[line - 1] = ",".join(cells)
            add(
                Case(
                    "huge values",
                    f"{value}-in-{column}",
                    "refuse",
                    lines,
                    sidecar=sidecar,
                    cause=(column,),
                )
            )
    # whole-column huge values
    for column in ("v_down_air_fps", "v_lat_air_fps", "wind_plane_fps", "altitude_ft"):
        cols = dict(base)
        cols[column] = cols[column] * 1e300
        add(
            Case(
                "huge values",
                f"{column}-times-1e300",
                "refuse",
                to_lines(cols),
                sidecar=sidecar,
                cause=(column,),
            )
        )
    # file structure junk
    text = "\n".join(to_lines(base)) + "\n"
    junk = (
        ("empty", b"", ("line 1",)),
        ("blank", b"\n\n  \n", ("line 1",)),
        ("header-only", text.splitlines()[0].encode() + b"\n", ("line 1",)),
        ("semicolons", text.replace(",", ";").encode(), ("line 1",)),
        ("tabs", text.replace(",", "\t").encode(), ("line 1",)),
        ("decimal-commas", text.replace(".", ",").encode(), ("line",)),
        ("binary", bytes(rng.integers(0, 256, 5000, dtype=np.uint8)), ("",)),
        ("latin1", text.encode()[:2000] + b"\xe9\xff" + text.encode()[2000:], ("byte",)),
        ("html", b"<html><body>404 Not Found</body></html>\n", ("line",)),
        ("json", b'{"time_s": [0, 0.1], "theta_rad": [0, 0.1]}\n', ("line",)),
        ("truncated-row", text[: len(text) // 2].rsplit(",", 2)[0].encode() + b"\n", ("line",)),
        ("extra-cell", text.replace("\n", ",0\n", 40).encode(), ("line",)),
        (
            "missing-theta",
            "\n".join(to_lines({c: v for c, v in base.items() if c != "theta_rad"})).encode(),
            ("theta_rad", "theta_deg"),
        ),
        (
            "missing-time",
            "\n".join(to_lines({c: v for c, v in base.items() if c != "time_s"})).encode(),
            ("time_s", "time_ms"),
        ),
        (
            "both-theta",
            "\n".join(to_lines(dict(base, theta_deg=np.degrees(base["theta_rad"])))).encode(),
            ("theta_deg",),
        ),
        (
            "duplicate-header",
            text.replace("wind_plane_fps", "theta_rad", 1).encode(),
            ("theta_rad",),
        ),
        ("one-row", "\n".join(text.splitlines()[:2]).encode(), ("line 2",)),
        ("short-record", "\n".join(text.splitlines()[:120]).encode(), ("theta_rad",)),
        (
            "constant-theta",
            "\n".join(to_lines(dict(base, theta_rad=np.zeros(n)))).encode(),
            ("theta_rad",),
        ),
        (
            "sample-step-2s",
            "\n".join(to_lines({c: v[::20] for c, v in base.items()})).encode(),
            ("time_s",),
        ),
    )
    for name, raw, cause in junk:
        add(Case("junk files", name, "refuse", raw=raw, sidecar=sidecar, cause=cause))
    # parameter (sidecar) files
    params = (
        ("absurd-mass", sidecar.replace("m_C_slug = 614.0", "m_C_slug = 1e300"), ("m_C_slug",)),
        (
            "tiny-density",
            sidecar.replace("rho_slug_ft3 = 0.0023769\n\n", "rho_slug_ft3 = 1e-308\n\n"),
            ("rho_slug_ft3",),
        ),
        ("negative-length", sidecar.replace("L_ft = 235.0", "L_ft = -235.0"), ("L_ft",)),
        ("huge-riser", sidecar.replace("L_ft = 235.0", "L_ft = 1e308"), ("L_ft",)),
        (
            "fractional-chutes",
            sidecar.replace("n_chutes = 2\n", "n_chutes = 2.5\n", 1),
            ("n_chutes",),
        ),
        ("unknown-key", sidecar + "colour = 'red'\n", ("colour",)),
        ("unknown-param", sidecar + "L_m = 71.6\n", ("L_m",)),
        ("string-value", sidecar.replace("L_ft = 235.0", "L_ft = '235'"), ("L_ft",)),
        ("nan-value", sidecar.replace("L_ft = 235.0", "L_ft = nan"), ("L_ft",)),
        ("inf-value", sidecar.replace("CA0 = 0.8", "CA0 = inf"), ("CA0",)),
        ("not-toml", "this is [not toml", ("toml",)),
        ("duplicate-key", sidecar + "n_chutes = 3\n", ("line",)),
        (
            "contradicting-chutes",
            sidecar.replace("n_chutes = 2\n", "n_chutes = 3\n", 1),
            ("n_chutes",),
        ),
        (
            "azimuth-string",
            sidecar.replace("plane_azimuth_deg = 100.0", "plane_azimuth_deg = 'east'"),
            ("plane_azimuth_deg",),
        ),
        (
            "wrong-preset-mass",
            sidecar.replace("W_C_lbf = 656.0", "W_C_lbf = 65600.0"),
            ("steady descent",),
        ),
        ("non-utf8-toml", sidecar.replace("cdt311", "cdt\xff311").encode("latin-1"), ("toml",)),
        ("zero-chutes", sidecar.replace("n_chutes = 2\n", "n_chutes = 0\n"), ("n_chutes",)),
        ("negative-chutes", sidecar.replace("n_chutes = 2\n", "n_chutes = -1\n"), ("n_chutes",)),
        (
            "zero-density",
            sidecar.replace("rho_slug_ft3 = 0.0023769", "rho_slug_ft3 = 0.0"),
            ("rho_slug_ft3",),
        ),
        (
            "nan-azimuth",
            sidecar.replace("plane_azimuth_deg = 100.0", "plane_azimuth_deg = nan"),
            ("plane_azimuth_deg",),
        ),
        ("string-aero", sidecar.replace("CA0 = 0.8", "CA0 = 'x'"), ("CA0",)),
        ("empty-name", sidecar.replace('name = "cdt311"', 'name = ""'), ("name",)),
        ("params-not-table", sidecar.split("[params]")[0] + "params = 5\n", ("params",)),
        ("preset-list", "preset = ['cdt311']\n" + sidecar, ("preset",)),
    )
    lines = to_lines(base)
    for name, text, cause in params:
        add(Case("parameter files", name, "refuse", lines, sidecar=text, cause=cause))
    add(
        Case(
            "parameter files",
            "bom-toml",
            "accept",
            lines,
            sidecar="\ufeff" + sidecar,
            check=matches(base),
        )
    )
    add(Case("parameter files", "no-sidecar", "accept", lines, sidecar=None, check=matches(base)))
    add(
        Case(
            "swapped columns",
            "wind_plane<->wind_down",
            "undetectable",
            to_lines(
                {
                    **with_down,
                    "wind_plane_fps": with_down["wind_down_fps"],
                    "wind_down_fps": with_down["wind_plane_fps"],
                }
            ),
            sidecar=sidecar,
            reason="both are winds; either can be large or small",
        )
    )
    return cases


def all_cases(seed: int = 0) -> list:
    """Every fuzz case (deterministic for a seed)."""
    rng = np.random.default_rng(seed)
    base, sidecar = base_columns()
    return valid_cases(base, sidecar, rng) + bad_cases(base, sidecar, rng)


# ------------------------------------------------------------------------ running
class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang


def write_case(case: Case, folder: Path) -> Path:
    path = folder / "flight.csv"
    lines = case.lines() if callable(case.lines) else case.lines
    raw = case.raw if case.raw is not None else ("\n".join(lines) + "\n").encode()
    path.write_bytes(raw)
    if isinstance(case.sidecar, bytes):
        path.with_suffix(".toml").write_bytes(case.sidecar)
    elif case.sidecar is not None:
        path.with_suffix(".toml").write_text(case.sidecar, encoding="utf-8")
    return path


def read_as_identify(path: Path):
    """The flight as ``pendctl identify`` takes it, up to the fit; warnings caught."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        flight = read_flight(path)
        check_against_parameters(flight, flight.parameters())
    return flight, [str(w.message) for w in caught]


def run_case(case: Case, folder: Path) -> tuple[str, str]:
    """(outcome, detail) of one case; outcome is one of OUTCOMES or 'undetectable'."""
    for item in folder.iterdir():
        item.unlink()
    path = write_case(case, folder)
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, TIME_BOUND_S)
    try:
        flight, warned = read_as_identify(path)
    except _Hang:
        return "hangs", f"over {TIME_BOUND_S:g} s"
    except (FlightDataError, ParameterError) as exc:
        return _refusal(case, str(exc), path)
    except Exception as exc:  # noqa: BLE001 - a crash is what is being counted
        return "crashes", f"{type(exc).__name__}: {exc}"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    if case.expect == "refuse":
        return "wrong files accepted", "accepted"
    if case.expect == "undetectable":
        return "undetectable", case.reason
    if not case.check(flight):
        return "wrong files accepted", "accepted with wrong data"
    if case.warn and not warned:
        return "wrong files accepted", "resampled without a warning"
    return "correct acceptances", "; ".join(warned)


def _refusal(case: Case, message: str, path: Path) -> tuple[str, str]:
    if case.expect == "accept":
        return "valid files refused", message
    names_file = str(path) in message or str(path.with_suffix(".toml")) in message
    names_place = any(word in message for word in ("line", "column", "key", "parameter"))
    if "\n" in message or not names_file or not names_place:
        return "messages without a cause", message
    if not all(piece in message for piece in case.cause):
        return "messages without a cause", f"expected {case.cause}: {message}"
    if case.expect == "undetectable":
        return "clean refusals", message
    return "clean refusals", message


def run(cases, folder: Path, *, verbose: bool = False):
    counts = {o: 0 for o in OUTCOMES}
    undetectable, problems = [], []
    for case in cases:
        start = time.perf_counter()
        outcome, detail = run_case(case, folder)
        elapsed = time.perf_counter() - start
        if outcome == "undetectable":
            undetectable.append((case, detail))
            continue
        counts[outcome] += 1
        if outcome not in OUTCOMES[:2]:
            problems.append((case, outcome, detail))
        if verbose:
            print(f"{case.klass:20s} {case.name:40s} {outcome:26s} {elapsed:6.2f}s {detail[:100]}")
    return counts, undetectable, problems


def table(cases, counts, undetectable) -> str:
    by_class = {}
    for case in cases:
        by_class[case.klass] = by_class.get(case.klass, 0) + 1
    lines = [
        f"{len(cases)} files in {len(by_class)} classes: "
        + ", ".join(f"{k} {v}" for k, v in by_class.items()),
        "",
        "| " + " | ".join(OUTCOMES) + " |",
        "|" + "---|" * len(OUTCOMES),
        "| " + " | ".join(str(counts[o]) for o in OUTCOMES) + " |",
    ]
    if undetectable:
        lines += ["", "Files a reader cannot tell from valid ones (accepted):"]
        lines += [f"- {c.klass}: {c.name} ({reason})" for c, reason in undetectable]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--list", action="store_true", help="print every case's outcome")
    args = parser.parse_args(argv)
    cases = all_cases(args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        counts, undetectable, problems = run(cases, Path(tmp), verbose=args.list)
    print(table(cases, counts, undetectable))
    for case, outcome, detail in problems:
        print(f"  {outcome}: {case.klass} / {case.name}: {detail[:160]}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
