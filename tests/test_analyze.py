"""pendctl.analyze: the docs/cli.md JSON, its numbers against independent computations, the printed
Eq. 11 sign, the paper's qualitative claims and the DF-versus-full gap."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

import pendctl
from pendctl import derivation
from pendctl.analysis import (
    SECTIONS,
    AnalysisResult,
    find_limit_cycle,
    linearize,
    lyapunov_analysis,
    parachute_describing_function,
    theta_spectrum,
)
from pendctl.simulation import simulate

from . import reference_model as ref

P = pendctl.preset("cdt311")
MODELS = ("rotational", "full")
EQUILIBRIA = {("origin", "rotational"), ("origin", "full"), ("glide+", "full"), ("glide-", "full")}


@pytest.fixture(scope="module")
def messages():
    return []


@pytest.fixture(scope="module")
def an(messages):
    return pendctl.analyze(P, progress=messages.append)


@pytest.fixture(scope="module")
def d(an):
    # through the JSON text, as a consumer of `pendctl analyze --json` sees it
    return json.loads(json.dumps(an.to_dict(), allow_nan=False))


@pytest.fixture(scope="module")
def printed():
    return pendctl.analyze(P, eq11_sign=True)


def _eq19(eq11_sign=False):
    """b, k1, k, K3, tau from the symbolic (Kane) derivation, not from pendctl.models."""
    return derivation.eq19_coefficients_numeric(P, eq11_sign=eq11_sign)


def _number(x):
    return isinstance(x, float) and math.isfinite(x)


def _pairs(x):
    return isinstance(x, list) and all(
        isinstance(p, list) and len(p) == 2 and all(_number(v) for v in p) for p in x
    )


# ------------------------------------------------------------------ the JSON contract
@pytest.mark.slow
def test_json_has_every_cli_key_with_the_right_type(d):
    df = d["describing_function"]
    for key in ("amplitude_rad", "omega_rad_s", "period_s"):
        assert _number(df[key]), key
        assert _number(df["analytic"][key]), key
    assert df["stable"] is True
    for model in MODELS:
        lc = d["limit_cycle"][model]
        assert _number(lc["amplitude_rad"]) and _number(lc["period_s"])
        assert _pairs(lc["floquet_multipliers"])
        assert len(lc["floquet_multipliers"]) == {"rotational": 2, "full": 4}[model]
    assert {(e["name"], e["model"]) for e in d["equilibria"]} == EQUILIBRIA
    for e in d["equilibria"]:
        assert _number(e["theta_rad"]) and _number(e["alpha_rad"])
        assert _pairs(e["eigenvalues"]) and isinstance(e["stable"], bool)
    ly = d["lyapunov"]
    assert isinstance(ly["paper_claim_holds"], bool)
    assert isinstance(ly["vdot_negative_semidefinite"], bool)
    assert isinstance(ly["counterexample"], list) and all(map(_number, ly["counterexample"]))
    assert _number(ly["trapping_level"]) and isinstance(ly["periodic_orbit_certified"], bool)
    assert all(_number(d["harmonics"][k]) for k in ("fundamental_hz", "second_hz", "third_hz"))
    assert all(_number(d["coefficients"][k]) for k in ("b", "k1", "k2", "a1", "a2", "a3"))
    assert d["notes"] == []  # nothing failed for cdt311


@pytest.mark.slow
def test_progress_reports_each_section(messages, an):
    assert len(messages) == len(SECTIONS)
    assert any("describing function" in m for m in messages)
    assert set(an.timings_s) == set(SECTIONS)


@pytest.mark.slow
def test_numbers_are_those_of_the_individual_modules(an, d):
    df = parachute_describing_function(P)
    assert d["describing_function"]["amplitude_rad"] == df.amplitude_rad
    assert d["describing_function"]["omega_rad_s"] == df.omega_rad_s
    for model in MODELS:
        lc = find_limit_cycle(P, model)
        assert d["limit_cycle"][model]["amplitude_rad"] == pytest.approx(
            lc.amplitude_rad, rel=1e-12
        )
        assert d["limit_cycle"][model]["period_s"] == pytest.approx(lc.period_s, rel=1e-12)
    for e in d["equilibria"]:
        lam = linearize(P, e["name"], e["model"]).eigenvalues
        np.testing.assert_allclose([complex(*p) for p in e["eigenvalues"]], lam, rtol=1e-12)
    ly = lyapunov_analysis(P)
    assert d["lyapunov"]["counterexample"] == ly.counterexample
    assert d["lyapunov"]["trapping_level"] == ly.trapping_level
    run = simulate(P, "full", 900.0, theta0_rad=0.05, dt_s=0.1)
    sp = theta_spectrum(run.time_s, run.theta_rad, t_start_s=450.0)
    assert d["harmonics"]["third_hz"] == pytest.approx(sp.third_hz, rel=1e-12)


# ------------------------------------------------------------------ independent checks
def _quadrature_N(A, w, co, full_sin=True):
    """N(A, w) = (b1 + j a1)/A of Eqs. 15-16 by adaptive quadrature over one period."""

    def q(phi):
        theta, theta_dot = A * math.sin(phi), A * w * math.cos(phi)
        alpha = theta + co["tau"] * theta_dot
        gravity = math.sin(theta) - theta if full_sin else -(theta**3) / 6.0
        return co["k"] * gravity + co["K3"] * alpha**3

    opts = {"epsabs": 1e-13, "epsrel": 1e-12, "limit": 200}
    b1 = quad(lambda p: q(p) * math.sin(p), 0.0, 2 * math.pi, **opts)[0] / math.pi
    a1 = quad(lambda p: q(p) * math.cos(p), 0.0, 2 * math.pi, **opts)[0] / math.pi
    return (b1 + 1j * a1) / A


def _loop_residual(A, w, co, full_sin=True):
    G = 1.0 / (co["k1"] - w**2 + 1j * co["b"] * w)
    return 1.0 + G * _quadrature_N(A, w, co, full_sin)


@pytest.mark.slow
def test_df_solution_is_a_root_of_an_independent_quadrature(d):
    co = _eq19()
    df = d["describing_function"]
    A, w = df["amplitude_rad"], df["omega_rad_s"]
    assert abs(_loop_residual(A, w, co)) < 1e-8
    assert df["period_s"] == pytest.approx(2 * math.pi / w, rel=1e-12)
    # Loeb's criterion from the same quadrature: dU/dA dV/dw - dU/dw dV/dA > 0 is stable
    h = 1e-5
    rA = (_loop_residual(A * (1 + h), w, co) - _loop_residual(A * (1 - h), w, co)) / (2 * h * A)
    rw = (_loop_residual(A, w * (1 + h), co) - _loop_residual(A, w * (1 - h), co)) / (2 * h * w)
    assert (rA.real * rw.imag - rw.real * rA.imag > 0) == df["stable"]
    # the closed form is a root of the cubic-truncated element
    an_ = df["analytic"]
    assert abs(_loop_residual(an_["amplitude_rad"], an_["omega_rad_s"], co, False)) < 1e-8


@pytest.mark.slow
def test_shooting_matches_a_long_independent_simulation(d):
    """tests/reference_model.py (frame vectors, DOP853), started near the cycle."""
    t, y = ref.integrate(ref.rotational_derivative, [0.3, 0.0], 300.0, 0.01, rtol=1e-10,
                         atol=1e-12, p=P)  # fmt: skip
    A, T = ref.amplitude_and_period(t, y[:, 0], 150.0)
    assert d["limit_cycle"]["rotational"]["amplitude_rad"] == pytest.approx(A, rel=1e-3)
    assert d["limit_cycle"]["rotational"]["period_s"] == pytest.approx(T, rel=1e-3)
    V, _ = ref.steady_speed(P)
    t, y = ref.integrate(ref.full_derivative, [0, 0, 0, V, 0.45, 0], 300.0, 0.02, rtol=1e-10,
                         atol=1e-10, p=P)  # fmt: skip
    A, T = ref.amplitude_and_period(t, y[:, 4], 150.0)
    assert d["limit_cycle"]["full"]["amplitude_rad"] == pytest.approx(A, rel=1e-3)
    assert d["limit_cycle"]["full"]["period_s"] == pytest.approx(T, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("eq11_sign", [False, True])
def test_coefficients_equal_the_symbolic_derivation(an, printed, eq11_sign):
    got = (printed if eq11_sign else an).to_dict()["coefficients"]
    sym = _eq19(eq11_sign)
    for key in ("b", "k1", "k2", "a1", "a2", "a3"):
        assert got[key] == pytest.approx(sym[key], rel=1e-12, abs=1e-15), key


@pytest.mark.slow
@pytest.mark.parametrize("eq11_sign", [False, True])
def test_rotational_origin_is_the_linear_part_of_eq14(an, printed, eq11_sign):
    """Eigenvalues of the rotational origin are the roots of s^2 + b s + k1 (derivation's b, k1)."""
    co = _eq19(eq11_sign)
    origin = next(e for e in (printed if eq11_sign else an).to_dict()["equilibria"]
                  if e["name"] == "origin" and e["model"] == "rotational")  # fmt: skip
    lam = sorted((complex(*p) for p in origin["eigenvalues"]), key=lambda z: z.imag)
    expected = sorted(np.roots([1.0, co["b"], co["k1"]]), key=lambda z: z.imag)
    np.testing.assert_allclose(lam, expected, rtol=1e-6)
    assert origin["stable"] == (co["b"] > 0)


@pytest.mark.slow
def test_harmonics_are_those_of_the_full_cycle(an, d):
    """Fig. 15 from the simulation against the Fourier series of the shooting orbit."""
    h = d["harmonics"]
    lc = an.limit_cycle["full"]
    assert h["fundamental_hz"] == pytest.approx(1.0 / lc.period_s, rel=1e-4)
    assert h["third_hz"] == pytest.approx(3.0 * h["fundamental_hz"], rel=1e-4)
    a1, a2, a3 = lc.fourier_amplitudes(3)
    assert h["fundamental_amplitude_rad"] == pytest.approx(a1, rel=1e-3)
    assert h["third_amplitude_rad"] == pytest.approx(a3, rel=1e-3)
    # odd symmetry theta(t + T/2) = -theta(t): no second harmonic in the orbit or the spectrum
    assert a2 < 1e-10 and h["second_detected"] is False


# ------------------------------------------------------------------ printed sign, failures
@pytest.mark.slow
def test_printed_sign_reports_no_cycle_and_explains(printed):
    assert _eq19(True)["b"] > 0  # the printed sign damps the origin
    d = json.loads(json.dumps(printed.to_dict(), allow_nan=False))
    assert d["eq11_sign"] is True
    df = d["describing_function"]
    assert df["amplitude_rad"] is None and df["stable"] is None and df["solutions"] == []
    assert df["analytic"]["amplitude_rad"] is None
    for model in MODELS:
        lc = d["limit_cycle"][model]
        assert lc["amplitude_rad"] is None and lc["period_s"] is None
        assert lc["floquet_multipliers"] == []
    assert d["harmonics"]["fundamental_hz"] is None
    ly = d["lyapunov"]
    assert ly["vdot_negative_semidefinite"] is True and ly["counterexample"] is None
    assert ly["paper_claim_holds"] is False and ly["periodic_orbit_certified"] is False
    assert d["df_vs_full_gap"]["amplitude_gap_pct"] is None
    assert d["errors"]["df_vs_full"]["amplitude_pct"] is None
    notes = " ".join(d["notes"])
    assert "no matched-frequency root" in notes and "no sustained oscillation" in notes
    assert "limit cycle (rotational)" in notes and "limit cycle (full)" in notes


@pytest.mark.slow
def test_a_failing_section_reports_none_and_a_note():
    # CN_alpha = 2 makes k1 < 0: no frequency box for the DF, no complex pair for the Hopf point
    p = P.replace(CN_alpha=2.0)
    res = pendctl.analyze(p, include=("describing_function", "hopf", "coefficients"))
    d = res.to_dict()
    assert d["coefficients"]["k1"] < 0
    assert d["describing_function"]["amplitude_rad"] is None
    assert any(n.startswith("describing_function: failed: omega_range") for n in d["notes"])
    assert d["hopf"] is None and any(n.startswith("hopf:") for n in d["notes"])
    assert d["limit_cycle"]["full"]["floquet_multipliers"] == []  # not requested: empty
    json.dumps(d, allow_nan=False)


def test_bad_arguments_raise_one_line_value_errors():
    with pytest.raises(ValueError, match="include: unknown section 'bode'"):
        pendctl.analyze(P, include=("bode",))
    with pytest.raises(ValueError, match="params"):
        pendctl.analyze({"CN_alpha": 0.3})
    with pytest.raises(ValueError, match="progress"):
        pendctl.analyze(P, include=(), progress="stderr")


# ------------------------------------------------------------------ the paper's claims
@pytest.mark.slow
def test_qualitative_claims_of_figs_11_and_12(d):
    lower = pendctl.analyze(P.replace(CN_alpha=0.75 * P.CN_alpha), include=("limit_cycle",))
    stable = pendctl.analyze(pendctl.preset("stable"), include=("limit_cycle",))
    for model in MODELS:
        base = d["limit_cycle"][model]["amplitude_rad"]
        ratio_lower = lower.limit_cycle[model].amplitude_rad / base
        assert 1.0 < ratio_lower < 1.25, model  # "slightly" larger
        assert stable.limit_cycle[model].amplitude_rad < 0.5 * base, model


@pytest.mark.slow
def test_df_vs_full_gap_is_the_difference_of_the_reported_numbers(d):
    A_df = d["describing_function"]["amplitude_rad"]
    A_rot = d["limit_cycle"]["rotational"]["amplitude_rad"]
    A_full = d["limit_cycle"]["full"]["amplitude_rad"]
    gap = d["df_vs_full_gap"]
    assert gap["amplitude_gap_rad"] == pytest.approx(A_df - A_full, rel=1e-12)
    assert gap["amplitude_gap_pct"] == pytest.approx(100 * (A_df - A_full) / A_full, rel=1e-12)
    assert gap["amplitude_df_approximation_pct"] == pytest.approx(100 * (A_df - A_rot) / A_full)
    assert gap["amplitude_coupling_pct"] == pytest.approx(100 * (A_rot - A_full) / A_full)
    parts = gap["amplitude_df_approximation_pct"] + gap["amplitude_coupling_pct"]
    assert parts == pytest.approx(gap["amplitude_gap_pct"], rel=1e-12)
    shares = gap["amplitude_df_approximation_share"] + gap["amplitude_coupling_share"]
    assert shares == pytest.approx(1.0, rel=1e-12)
    assert d["errors"]["df_vs_full"]["amplitude_pct"] == pytest.approx(gap["amplitude_gap_pct"])
    T_df, T_rot = d["describing_function"]["period_s"], d["limit_cycle"]["rotational"]["period_s"]
    assert d["errors"]["df_vs_rotational"]["period_pct"] == pytest.approx(100 * (T_df / T_rot - 1))
    # cdt311: the DF is within a few per cent of the rotational cycle it is derived from; the
    # translational coupling makes the rest of the gap
    assert abs(gap["amplitude_df_approximation_pct"]) < 5.0
    assert abs(gap["amplitude_coupling_pct"]) > 5 * abs(gap["amplitude_df_approximation_pct"])


@pytest.mark.slow
def test_simulation_block_agrees_with_the_cycles(d):
    for model in MODELS:
        sim = d["simulation"][model]
        assert sim["sustained"] is True and sim["duration_s"] == 900.0
        lc = d["limit_cycle"][model]
        assert sim["amplitude_rad"] == pytest.approx(lc["amplitude_rad"], rel=1e-4)
        assert sim["period_s"] == pytest.approx(lc["period_s"], rel=1e-4)
    hopf = d["hopf"]
    # rotational origin: b(CN_alphadot) = -c (CN_alphadot + CN_alpha tau / 2) = 0
    co = _eq19()
    assert hopf["value"] == pytest.approx(-P.CN_alpha * co["tau"] / 2, rel=1e-10)


# ------------------------------------------------------------------ repr and plot
@pytest.mark.slow
def test_repr_and_plot(an):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    assert isinstance(an, AnalysisResult)
    text = repr(an)
    assert text.startswith("AnalysisResult(preset='cdt311'")
    assert f"{an.limit_cycle['full'].amplitude_rad:.4f}" in text
    cp = an.plot()
    axes = cp.axes.ravel()
    assert len(axes) == 3
    for ax in axes:
        assert ax.get_xlabel() and ax.get_ylabel()
    assert "[rad]" in axes[1].get_xlabel()
    plt.close(cp.figure)
