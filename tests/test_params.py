"""Parameter sets: presets, derived quantities, validation and TOML round trip."""

import math

import pytest

import pendctl
from pendctl.params import G_FTPS2, PARAM_NAMES, ParameterError, load_toml, save_toml


def test_cdt311_derived_quantities_from_table1():
    p = pendctl.preset("cdt311")
    assert p.m_L_slug == pytest.approx(21906.0 / 32.174, rel=1e-15)
    assert p.R_C_ft == pytest.approx(121.0, rel=1e-15)
    # Steady descent: W_C + W_L = n q S C_A(0), C_A(0) = 0.8 + 0.2*0.3/2 = 0.83.
    q = (656.0 + 21906.0) / (2 * 10563.0 * 0.83)
    assert p.q_ss_psf == pytest.approx(q, rel=1e-14)
    assert p.V_ss_fps == pytest.approx(math.sqrt(2 * q / 0.0023769), rel=1e-14)
    # Erratum E1: Table 1's R_L is not m_C L / (m_C + m_L).
    assert p.R_L_from_masses_ft == pytest.approx(614 * 235 / (614 + 21906 / G_FTPS2), rel=1e-14)
    assert abs(p.R_L_from_masses_ft - p.R_L_ft) > 2.0


def test_presets_follow_conventions():
    base = pendctl.preset("cdt311")
    stable = pendctl.preset("stable")
    three = pendctl.preset("three_chute")
    assert stable.alpha_o == 0.1
    assert stable.replace(alpha_o=0.3) == base
    assert three.n_chutes == 3
    assert three.W_C_lbf == pytest.approx(1.5 * base.W_C_lbf, rel=1e-15)
    assert three.m_C_slug == pytest.approx(1.5 * base.m_C_slug, rel=1e-15)
    # Same q S C_A per canopy share: three canopies descend slower (q scales 2/3 with weight).
    assert three.q_ss_psf < base.q_ss_psf


@pytest.mark.parametrize(
    "key, value",
    [
        ("m_C_slug", -1.0),
        ("L_ft", 0.0),
        ("S_ref_ft2", -5.0),
        ("W_L_lbf", 0.0),
        ("R_L_ft", 235.0),
        ("alpha_o", 0.0),
        ("alpha_o", -0.1),
        ("n_chutes", 0),
        ("CN_alpha", float("nan")),
        ("rho_slug_ft3", float("inf")),
    ],
)
def test_invalid_values_name_the_parameter(key, value):
    with pytest.raises(ParameterError, match=key):
        pendctl.preset("cdt311").replace(**{key: value})


def test_unknown_preset_and_parameter():
    with pytest.raises(ParameterError, match="unknown preset 'nope'"):
        pendctl.preset("nope")
    with pytest.raises(ParameterError, match="CN_alfa"):
        pendctl.preset("cdt311").replace(CN_alfa=1.0)


def test_toml_round_trip(tmp_path):
    p = pendctl.preset("three_chute").replace(CN_alphadot=1.234567890123, alpha_o=0.2875)
    path = tmp_path / "set.toml"
    save_toml(p, path)
    q = load_toml(path)
    assert q == p
    assert q.name == "three_chute"
    assert set(q.to_dict()) == set(PARAM_NAMES)


def test_toml_errors_name_file_and_parameter(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('preset = "stable"\n[params]\nL_ft = -3.0\n')
    with pytest.raises(ParameterError, match=r"bad\.toml.*L_ft"):
        load_toml(path)
    path.write_text("not toml = = =")
    with pytest.raises(ParameterError, match=r"bad\.toml"):
        load_toml(path)


def test_aero_vector_round_trip():
    p = pendctl.preset("cdt311")
    theta = p.aero_vector()
    assert list(theta) == [0.8, -0.2, 0.3, 0.4, 1.5]
    assert p.with_aero_vector(theta * 1.1).CN_alphadot == pytest.approx(1.65, rel=1e-15)


def test_console_entry_points_of_the_contract():
    """docs/cli.md's Python entry points are top-level names of the package."""
    for name in ("preset", "simulate", "read_flight", "identify", "analyze", "diagnose"):
        assert callable(getattr(pendctl, name)), name
