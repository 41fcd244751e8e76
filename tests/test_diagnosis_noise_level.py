"""The baseline residual against the sensors' stated noise (diagnosis.evidence.noise_level,
``sensor_noise=``; docs/diagnosis.md, "Steps")."""

import json

import numpy as np
import pytest

from pendctl.diagnosis import diagnose
from pendctl.diagnosis.evidence import level_against_noise
from pendctl.gapbench.bench import BenchCase, case_options
from pendctl.gapbench.cases import make_case
from pendctl.synthetic import colored_noise

NAMES = ["theta_rad", "v_lat_air_fps"]


@pytest.fixture(scope="module")
def quiet_case():
    return make_case("none", 0.0, seed=3, duration_s=60.0, holdout_duration_s=60.0)


@pytest.mark.slow
@pytest.mark.parametrize("spectrum, tau_s", [("white", 0.0), ("gauss_markov", 3.0)])
def test_the_level_test_holds_its_false_alarm_rate_for_coloured_noise(spectrum, tau_s):
    # 400 records of 300 s at 10 Hz whose residual is exactly noise of the stated level:
    # at alpha = 0.05 and no margin, the family-wise rate stays at or below 5 % (+ 2.5
    # binomial sd), white or correlated over 3 s (the longest the benchmark draws).
    rng = np.random.default_rng(1)
    if spectrum == "white":
        noise = rng.normal(0.0, [0.004, 0.3], (400 * 3000, 2))
    else:  # one long stationary draw per channel, cut into records
        noise = np.column_stack([colored_noise(rng, 400 * 3000, 0.1, sd, tau_s, spectrum)
                                 for sd in (0.004, 0.3)])  # fmt: skip
    flagged = 0
    for r in noise.reshape(400, 3000, 2):
        out = level_against_noise(r, NAMES, {"theta_rad": 0.004, "v_lat_air_fps": 0.3}, alpha=0.05,
                          margin=1.0)  # fmt: skip
        flagged += any(ch["significant"] for ch in out.values())
    assert flagged / 400 <= 0.05 + 2.5 * np.sqrt(0.05 * 0.95 / 400)


def test_a_residual_twice_the_stated_noise_is_flagged_and_the_margin_holds_it_back():
    rng = np.random.default_rng(2)
    r = np.column_stack([colored_noise(rng, 3000, 0.1, 0.6, 2.0, "gauss_markov"),
                         rng.normal(0.0, 0.3, 3000)])  # fmt: skip
    stated = {"theta_rad": 0.3, "v_lat_air_fps": 0.3}
    out = level_against_noise(r, NAMES, stated)
    assert out["theta_rad"]["significant"] and not out["v_lat_air_fps"]["significant"]
    assert out["theta_rad"]["ratio"] == pytest.approx(2.0, rel=0.15)
    assert not level_against_noise(r, NAMES, stated, margin=2.5)["theta_rad"]["significant"]


@pytest.mark.parametrize(
    "noise, message",
    [({"theta_rad": -1.0}, "sensor_noise['theta_rad']: expected a positive number"),
     ({"theta_rad": float("nan")}, "sensor_noise['theta_rad']"),
     ([0.1], "sensor_noise: expected {channel: std}"),
     ({"no_such": 0.1}, "sensor_noise: no fitted channel 'no_such'")],
)  # fmt: skip
def test_bad_noise_figures_are_refused_in_one_line(quiet_case, noise, message):
    case = quiet_case
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("{", r"\{")):
        diagnose(case.train, case.holdout, effects=["capsule_drag"], sensor_noise=noise,
                 progress=False)  # fmt: skip


@pytest.mark.slow
def test_noise_figures_turn_an_unseen_transverse_swing_into_unexplained():
    # A transverse swing leaves |V_hor,air| with a residual several times the lateral
    # sensor's noise, spread evenly over time, frequency and swing phase; the no-effect
    # twin (same flights without it) leaves exactly the noise. With the figures the
    # first is unexplained and the second stays none; without them both are none.
    case = BenchCase("transverse_swing", 0.9, 41)
    verdicts = {}
    runs = (("transverse_swing", "told"), ("transverse_swing", "alone"), (None, "told"))
    for effect, label in runs:
        sealed = make_case(effect, case.magnitude if effect else 0.0, case.seed, 90.0, 90.0)
        told = case_options(case, sealed, {"sensor_noise": True})
        assert told["sensor_noise"] == sealed.sensor_noise
        options = told if label == "told" else {"progress": False}
        verdicts[effect, label] = diagnose(sealed.train, sealed.holdout,
                                           effects=["capsule_drag"], **options)  # fmt: skip
    assert verdicts["transverse_swing", "alone"].verdict["effect"] == "none"
    told = verdicts["transverse_swing", "told"]
    assert told.verdict["effect"] == "unexplained"
    lateral = told.localisation["noise_level"][0]["v_lat_air_fps"]
    assert lateral["significant"] and lateral["ratio"] > 2.0
    assert any("times the stated sensor noise" in n for n in told.notes)
    text = json.dumps(told.to_dict(), allow_nan=False)  # strict JSON, no NaN token
    assert json.loads(text)["localisation"]["noise_level_exceeded"] is True
    twin = verdicts[None, "told"]
    assert twin.verdict["effect"] == "none"
    for ch in twin.localisation["noise_level"][0].values():  # the residual is the noise
        assert ch["ratio"] == pytest.approx(1.0, abs=0.1)
