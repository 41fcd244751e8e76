"""Effects that share channels: pairs fitted jointly, the evidence that separates two
candidates, and the indistinguishable set when it cannot (docs/diagnosis.md, "Pairs and
effects that share channels")."""

import json
import math

import numpy as np
import pytest

from pendctl.cli import main
from pendctl.diagnosis import diagnose
from pendctl.diagnosis.engine import GapDiagnosis
from pendctl.diagnosis.evidence import compare_candidates, partner_score
from pendctl.diagnosis.pairs import indistinguishable
from pendctl.diagnosis.parachute import ParachuteFamily
from pendctl.diagnosis.results import CandidateResult, DiagnosisResult
from pendctl.flightdata import write_flight
from pendctl.gapbench.cases import make_case

from .strictjson import strict_load

CHANNELS = ("theta_rad", "v_down_air_fps", "v_lat_air_fps")


def _candidate(name, train, holdout, dbic, dbic_holdout):
    return CandidateResult(
        name, {}, dbic, 0.1, 0.1, 10.0, 10.0, [], True, supported=True,
        train_residuals=train, holdout_residuals=holdout, delta_bic_holdout=dbic_holdout,
    )  # fmt: skip


def _swing_records(seed, n=3000, dt=0.1):
    """White noise of known levels, and a swing-synchronous change shape of 3 channels."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    w = 2 * math.pi / 13.0
    shape = np.column_stack([0.02 * np.sin(w * t), 0.5 * np.cos(2 * w * t), 0.3 * np.sin(w * t)])
    noise = rng.standard_normal((n, 3)) * [0.005, 0.2, 0.1]
    return t, w, shape, noise


def test_collinear_output_changes_are_indistinguishable_with_the_reason():
    # Two candidates whose output changes are the same direction (a riser stretch and a
    # capsule drag that both scale the same swing-synchronous velocity change): the
    # fits differ by 1e-3 of the change, far below the noise, on both sides.
    t, w, shape, noise = _swing_records(1)
    base = noise + shape
    a = _candidate("riser_elasticity", noise, noise, -900.0, -300.0)
    b_res = noise + 1e-3 * shape
    b = _candidate("capsule_drag", b_res, b_res, -899.5, -300.4)
    amp = np.full(t.size, 0.2)
    d = compare_candidates(
        a, b, base, base, CHANNELS, (slice(0, t.size), t, w / (2 * math.pi), amp)
    )
    assert d["indistinguishable"]
    assert d["train"]["cosine"] == pytest.approx(1.0, abs=1e-6)
    # S = sum_k (n_k / N) sum_t (1e-3 shape_k)^2 / sigma_k^2 with n_k ~ N (white noise):
    # about 1e-6 * N * sum_k mean(shape_k^2) / sigma_k^2 = 1e-6 * 3000 * (8 + 3.125 + 4.5).
    expected = 1e-6 * t.size * (0.5 * 0.02**2 / 0.005**2 + 0.5 * 0.25 / 0.04 + 0.5 * 0.09 / 0.01)
    assert d["train"]["separation_chi2"] == pytest.approx(expected, rel=0.2)
    assert "collinear" in d["reason"] and "capsule_drag" in d["reason"]
    # The same change: harmonic amplitude ratio 1 - 1e-3 at every harmonic that carries it.
    assert d["harmonics"][0]["amplitude_ratio"][0] == pytest.approx(1.0 - 1e-3, rel=1e-6)
    assert d["harmonics"][1]["phase_deg"][1] == pytest.approx(0.0, abs=1e-6)


def test_an_indistinguishable_pair_of_candidates_reaches_the_verdict_and_json():
    t, w, shape, noise = _swing_records(5, n=600)
    base = noise + shape
    a = _candidate("riser_elasticity", noise, noise, -90.0, -30.0)
    b = _candidate("capsule_drag", noise + 1e-3 * shape, noise + 1e-3 * shape, -89.0, -29.5)
    d = compare_candidates(a, b, base, base, CHANNELS)
    verdict = {"effect": "riser_elasticity", "confidence": "high"}
    notes = indistinguishable(verdict, [d])
    assert verdict["indistinguishable"] == ["riser_elasticity", "capsule_drag"]
    assert verdict["confidence"] == "low" and "collinear" in verdict["indistinguishable_reason"]
    assert len(notes) == 1 and "cannot separate" in notes[0]
    res = DiagnosisResult("parachute", {}, {}, [a, b], verdict, discrimination=[d])
    out = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert out["discrimination"][0]["indistinguishable"] is True
    assert out["verdict"]["indistinguishable_reason"] == verdict["indistinguishable_reason"]


def test_changes_in_different_channels_are_separated():
    # a explains the theta and V_lat change, b the V_n3 change only: orthogonal directions.
    t, w, shape, noise = _swing_records(2)
    base = noise + shape
    only_v = shape * [0.0, 1.0, 0.0]
    a = _candidate("a", noise + only_v, noise + only_v, -900.0, -300.0)
    b_res = noise + shape - only_v
    b = _candidate("b", b_res, b_res, -600.0, -200.0)
    d = compare_candidates(a, b, base, base, CHANNELS)
    assert not d["indistinguishable"] and d["reason"] == ""
    assert abs(d["train"]["cosine"]) < 0.05
    # The channel shares of the two changes: a none in V_n3, b all of it.
    assert d["train"]["channel_shares"][0][1] == pytest.approx(0.0, abs=1e-3)
    assert d["train"]["channel_shares"][1][1] == pytest.approx(1.0, abs=1e-3)
    # Per-channel residual reduction: a takes the theta channel's change, b does not.
    assert d["train"]["channel_reduction_pct"][0][0] > 80.0
    assert abs(d["train"]["channel_reduction_pct"][1][0]) < 1.0


def test_partner_score_is_chi_square_one_on_noise_and_large_on_structure():
    # Lead residual white noise: the score of a fixed direction is chi-square(1) (mean 1,
    # P(> 10) = 0.0016); a lead residual that holds the partner's change scores high.
    t, w, shape, _ = _swing_records(3, n=400)
    rng = np.random.default_rng(4)
    scores = []
    for _ in range(100):
        lead = rng.standard_normal((t.size, 3)) * [0.005, 0.2, 0.1]
        partner = lead - shape * [0.0, 1.0, 0.0]  # the partner's change is that direction
        scores.append(partner_score(lead + 0 * shape, lead, partner))
    # Mean of 100 chi-square(1) draws: 1 +/- 0.14 (sd sqrt(2 / 100)); about 3 sd allowed.
    assert np.mean(scores) == pytest.approx(1.0, abs=0.4)
    assert np.mean(np.array(scores) > 10.0) <= 0.02
    # The lead took up the theta and V_lat change and left 30 % of the V_n3 change, which
    # is the partner's own direction: without the effective-size discount 0.09 N
    # mean(shape_v^2) / sigma_v^2 = 88; the left sinusoid makes V_n3 look correlated
    # (n_eff / N about 0.25), still beyond chi-square(1)'s 1e-4 tail (15.1).
    shape_v = shape * [0.0, 1.0, 0.0]
    lead = rng.standard_normal((t.size, 3)) * [0.005, 0.2, 0.1] + 0.3 * shape_v
    base = lead + shape - 0.3 * shape_v
    assert 15.1 < partner_score(base, lead, base - shape_v) < 88.0


def test_pair_names_are_checked_with_the_valid_choices():
    fam = ParachuteFamily()
    assert GapDiagnosis(fam, ["riser_elasticity+capsule_drag"]).effects == [
        "riser_elasticity+capsule_drag"
    ]
    # out_of_plane runs on the 3-D model, which carries none of the planar terms.
    assert not fam.combinable("out_of_plane", "capsule_drag")
    assert fam.combinable("sensor_bias", "capsule_drag")
    for bad in ("riser_elasticity+wobble", "capsule_drag+capsule_drag", "a+b+c",
                "out_of_plane+capsule_drag"):  # fmt: skip
        with pytest.raises(ValueError, match=r"^effects: .*choose from vertical_wind, ") as e:
            GapDiagnosis(fam, [bad])
        assert "\n" not in str(e.value) and "a pair a+b" in str(e.value)


# ------------------------------------------------------------------ truth flights
# 45-s records at 5 Hz: three swing periods, the smallest the holdout check accepts.
SHORT = {"duration_s": 45.0, "holdout_duration_s": 45.0, "dt_s": 0.2}
EFFECTS = ["sensor_bias", "capsule_drag"]


@pytest.fixture(scope="module")
def pair_case():
    return make_case("sensor_bias+capsule_drag", 0.8, seed=21, **SHORT)


@pytest.mark.slow
def test_two_effects_at_once_name_both_members(pair_case):
    assert set(pair_case.settings) == {"sensor_bias", "capsule_drag"}
    res = diagnose(pair_case.train, pair_case.holdout, effects=EFFECTS)
    v = res.verdict
    assert {v["effect"], *v["combined_with"]} == set(EFFECTS)
    pair = res.ranking[0]
    assert pair.supported and "+" in pair.effect
    # The pair earns its second member against the member supported alone.
    for ev in pair.pair_evidence.values():
        assert ev["delta_bic"] < -10.0 and ev["shrink_holdout_pct"] > 5.0
    d = res.to_dict()
    assert d["verdict"]["combined_with"] and "pair_evidence" in d["ranking"][0]


@pytest.mark.slow
def test_a_single_effect_does_not_gain_a_second_member():
    case = make_case("capsule_drag", 0.8, seed=21, **SHORT)
    res = diagnose(case.train, case.holdout, effects=EFFECTS)
    assert res.verdict["effect"] == "capsule_drag"
    assert "combined_with" not in res.verdict


@pytest.mark.slow
def test_cli_fits_exactly_the_named_pair_and_rejects_bad_names(pair_case, tmp_path, capsys):
    train, holdout = tmp_path / "train.csv", tmp_path / "holdout.csv"
    write_flight(pair_case.train, train)
    write_flight(pair_case.holdout, holdout)
    args = ["diagnose", str(train), "--holdout", str(holdout), "--json"]
    bad = tmp_path / "bad.json"
    assert main([*args, str(bad), "--effects", "sensor_bias+wobble"]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if "error" in ln]
    assert len(err) == 1 and "wobble" in err[0] and "capsule_drag" in err[0]
    assert not bad.exists()
    out = tmp_path / "gap.json"
    assert main([*args, str(out), "--effects", "sensor_bias+capsule_drag"]) == 0
    d = strict_load(out)
    assert [r["effect"] for r in d["ranking"]] == ["sensor_bias+capsule_drag"]
    assert {d["verdict"]["effect"], *d["verdict"]["combined_with"]} == set(EFFECTS)
