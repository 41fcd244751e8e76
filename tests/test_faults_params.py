"""Parameter validation by physical range and every shape of a parameter TOML.

Each case is a careless input: a fractional canopy count, a digit-group underscore, a
1e308 ft riser, a 1e-308 atmosphere, a TOML with a list where a name belongs. All are
refused in one line naming the file, key or parameter, with exit status 2 and nothing
written (docs/cli.md, Parameter options).
"""

from __future__ import annotations

import re

import pytest

from pendctl.cli import main
from pendctl.params import (
    DEFAULT_BOUNDS,
    PARAM_NAMES,
    PHYSICAL_RANGES,
    ParameterError,
    load_toml,
    preset,
)


def test_every_parameter_has_a_range_that_holds_the_presets_and_the_bounds():
    assert set(PHYSICAL_RANGES) == set(PARAM_NAMES)
    for name in ("cdt311", "stable", "three_chute"):
        p = preset(name)
        for key, (low, high) in PHYSICAL_RANGES.items():
            assert low <= getattr(p, key) <= high, (name, key)
    for key, (low, high) in DEFAULT_BOUNDS.items():
        if key in PHYSICAL_RANGES:
            assert PHYSICAL_RANGES[key][0] <= low and high <= PHYSICAL_RANGES[key][1], key


@pytest.mark.parametrize(
    "key, value",
    [
        ("L_ft", 1e308),
        ("W_L_lbf", 1e308),
        ("CA0", 1e308),
        ("rho_slug_ft3", 1e-308),
        ("m_C_slug", 1e300),
        ("n_chutes", 10**18),
        ("S_ref_ft2", 1e-9),
        ("alpha_o", 1.6),  # beyond 90 deg
    ],
)
def test_values_far_outside_any_parachute_are_refused(key, value):
    low, high = PHYSICAL_RANGES[key]
    with pytest.raises(ParameterError, match=rf"parameter {key}: .* accepted range .{low:g}, "):
        preset("cdt311").replace(**{key: value})


def test_integer_parameter_must_be_integral():
    with pytest.raises(ParameterError, match="n_chutes: expected a whole number.*2.5"):
        preset("cdt311").replace(n_chutes=2.5)
    assert preset("cdt311").replace(n_chutes=3.0).n_chutes == 3


NUMBER_CASES = [
    (["--param", "n_chutes=2.5"], "n_chutes: expected a whole number"),
    (["--param", "L_ft=2_35"], "L_ft: expected a number \\(plain decimal\\), got '2_35'"),
    (["--param", "CA0=0x10"], "CA0: expected a number \\(plain decimal\\)"),
    (["--param", "L_ft=1e308"], "L_ft: 1e[+]308 ft is outside any parachute system"),
    (["--param", "W_L_lbf=1e308"], "W_L_lbf: 1e[+]308 lbf is outside"),
    (["--param", "CA0=1e308"], "CA0: 1e[+]308 is outside"),
    (["--param", "rho_slug_ft3=1e-308"], "rho_slug_ft3: 1e-308 slug/ft"),
]


@pytest.mark.parametrize(
    "command, argv, expected",
    [("simulate", a, e) for a, e in NUMBER_CASES]
    + [("analyze", a, e) for a, e in NUMBER_CASES]
    + [("simulate", ["--duration", "1_0"], "expected a number, got '1_0'")],
)
def test_cli_refuses_bad_numbers_up_front(tmp_path, capsys, command, argv, expected):
    out = tmp_path / "run.csv"
    extra = ["--out", str(out)] if command == "simulate" else []
    code = main([command, *argv, *extra, "--json", str(tmp_path / "r.json")])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.startswith("pendctl: error")]
    assert len(lines) == 1 and re.search(expected, lines[0]), err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


TOML_CASES = [
    ("both.toml", b"CA0 = 0.7\n[params]\nCA0 = 0.9\n", "key 'CA0' is given both at top level"),
    ("plist.toml", b"preset = ['cdt311']\n", "key 'preset': expected a preset name"),
    ("p5.toml", b"params = 5\n", r"key 'params': expected a table \(\[params\]\), got int"),
    ("px.toml", b"params = 'x'\n", "key 'params': expected a table .*got str"),
    ("latin1.toml", b"name = 'a'\nCA0 = 0.\xff\n", r"line 2: not UTF-8 text \(byte 0xff\)"),
    ("frac.toml", b"n_chutes = 2.5\n", "parameter n_chutes: expected a whole number"),
    ("huge.toml", b"[params]\nL_ft = 1e308\n", "parameter L_ft: .* accepted range"),
    ("str.toml", b"CA0 = '0.8'\n", "parameter CA0: expected a number"),
    ("table.toml", b"[aero]\nCA0 = 0.8\n", "key 'aero': unknown table"),
    ("badname.toml", b"name = 3\n", "key 'name': expected a non-empty string"),
    ("syntax.toml", b"CA0 = = 1\n", "not valid TOML"),
    ("unknown.toml", b"CN_alfa = 0.3\n", "parameter CN_alfa: unknown name"),
]


@pytest.mark.parametrize("name, content, expected", TOML_CASES, ids=[c[0] for c in TOML_CASES])
def test_every_toml_shape_is_checked_with_file_and_key(tmp_path, name, content, expected):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ParameterError, match=rf"{name}: .*{expected}") as info:
        load_toml(path)
    assert "\n" not in str(info.value)


def test_toml_with_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbfCA0 = 0.7\n[params]\nCN_alpha = 0.35\n")
    p = load_toml(path)
    assert (p.CA0, p.CN_alpha) == (0.7, 0.35)


def test_cli_names_the_toml_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "p5.toml").write_text("params = 5\n")
    out = tmp_path / "run.csv"
    argv = ["simulate", "--params-file", str(tmp_path / "p5.toml"), "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"pendctl: error: {tmp_path / 'p5.toml'}: key 'params': expected a table " \
        "([params]), got int"  # fmt: skip
    assert not out.exists()
