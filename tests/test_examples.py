"""examples/*.py: each console script runs (with --quick) and prints numbers that agree with
independent computations (shooting, the closed-form Eq. 19 damping, the sealed answer)."""

import re
import runpy
from pathlib import Path

import pytest

import pendctl
from pendctl.analysis import find_limit_cycle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
P = pendctl.preset("cdt311")


def run_example(name, capsys, *args):
    """Run ``examples/<name>.py`` as a script would (its main with argv) and parse its output."""
    module = runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name="example")
    module["main"](["--quick", *args])
    out = capsys.readouterr().out
    values = {}
    for key, value in re.findall(r"(\w+) = ([^,\s]+)", out):
        values.setdefault(key, value)
    return out, values


def test_every_example_is_tested():
    scripts = {p.stem for p in EXAMPLES.glob("*.py")}
    assert scripts == {"simulate", "identify", "analyze", "diagnose"}


@pytest.mark.slow
def test_simulate_settles_on_the_limit_cycle(capsys, tmp_path):
    png = tmp_path / "run.png"
    _, v = run_example("simulate", capsys, "--plot", str(png))
    for model, prefix in (("full", ""), ("rotational", "rotational_")):
        lc = find_limit_cycle(P, model)  # shooting: an independent route to the same cycle
        assert float(v[f"{prefix}amplitude_rad"]) == pytest.approx(lc.amplitude_rad, rel=1e-4)
        assert float(v[f"{prefix}period_s"]) == pytest.approx(lc.period_s, rel=1e-4)
    assert png.stat().st_size > 10_000


@pytest.mark.slow
def test_identify_recovers_table2(capsys):
    out, v = run_example("identify", capsys)
    assert v["converged"] == "True"
    for name in pendctl.params.AERO_NAMES:
        m = re.search(rf"^{name} = (\S+) \+/- (\S+)", out, flags=re.M)
        estimate, stderr_colored = float(m.group(1)), float(m.group(2))
        # the synthetic flight's truth is Table 2; 4 colored standard errors is generous
        assert abs(estimate - getattr(P, name)) < 4.0 * stderr_colored, name
    assert abs(float(v["frequency_error_pct"])) < 1.0
    assert abs(float(v["prediction_amplitude_error_pct"])) < 5.0


@pytest.mark.slow
def test_analyze_reports_the_cycle_and_eq19(capsys):
    _, v = run_example("analyze", capsys)
    rot = find_limit_cycle(P, "rotational")
    # the describing function approximates the rotational cycle within a few per cent
    assert float(v["df_amplitude_rad"]) == pytest.approx(rot.amplitude_rad, rel=0.05)
    assert float(v["rotational_amplitude_rad"]) == pytest.approx(rot.amplitude_rad, rel=1e-6)
    # b of Eq. 19 from its closed form (Eq. 14's linear damping with the pinned sign)
    c = P.n_chutes * P.q_ss_psf * P.S_ref_ft2 / (P.m_C_slug * P.L_ft)
    tau = P.R_C_ft / P.V_ss_fps
    assert float(v["b"]) == pytest.approx(-c * (P.CN_alphadot + 0.5 * P.CN_alpha * tau), rel=1e-5)


@pytest.mark.slow
def test_diagnose_finds_the_sealed_effect(capsys):
    _, v = run_example("diagnose", capsys)
    assert v["verdict"] == v["answer"] == "capsule_drag"
    assert float(v["gap_after"]) < 0.8 * float(v["gap_before"])
