"""The randomised sealed cases: noise and gust spectra, case designs, groups and scores."""

import math

import numpy as np
import pytest

from pendctl.gapbench.bench import BenchCase, GapBenchResult, sealed_cases
from pendctl.gapbench.cases import make_case
from pendctl.gapbench.design import (
    RANDOM_SPREAD,
    SAMPLE_RATES_HZ,
    VEHICLES,
    CaseDesign,
    random_design,
)
from pendctl.params import AERO_NAMES, preset
from pendctl.synthetic import colored_noise


def _autocorrelation(x, lags):
    x = x - x.mean()
    return np.array([np.dot(x[: x.size - k], x[k:]) / (x.size - k) for k in lags]) / x.var()


@pytest.mark.parametrize(
    ("spectrum", "expected"),
    [
        # 1/(1 + tau s)^2: R(t) = (1 + t/tau) exp(-t/tau)
        ("second_order", lambda r: (1.0 + r) * np.exp(-r)),
        # Dryden lateral form: R(t) = (1 - t/(2 tau)) exp(-t/tau)
        ("dryden", lambda r: (1.0 - 0.5 * r) * np.exp(-r)),
        ("gauss_markov", lambda r: np.exp(-r)),
    ],
)
def test_colored_noise_has_the_analytic_autocorrelation(spectrum, expected):
    dt, tau, std = 0.1, 1.0, 2.5
    x = colored_noise(np.random.default_rng(7), 100_000, dt, std, tau, spectrum)
    assert np.std(x) == pytest.approx(std, rel=0.03)
    lags = np.array([5, 10, 20, 30])
    np.testing.assert_allclose(_autocorrelation(x, lags), expected(lags * dt / tau), atol=0.03)


def test_colored_noise_refuses_an_unknown_spectrum():
    with pytest.raises(ValueError, match="spectrum: expected one of"):
        colored_noise(np.random.default_rng(0), 10, 0.1, 1.0, 1.0, "pink")


def test_random_designs_span_the_documented_ranges():
    designs = [random_design(np.random.default_rng(s)) for s in range(200)]
    assert {d.vehicle for d in designs} == set(VEHICLES)
    assert {round(1 / d.dt_s, 6) for d in designs} == set(SAMPLE_RATES_HZ)
    lengths = [d.train_duration_s for d in designs] + [d.holdout_duration_s for d in designs]
    assert 120.0 <= min(lengths) < 160.0 and 700.0 < max(lengths) <= 900.0
    times = [d.noise_time_s for d in designs]
    assert 0.2 <= min(times) < 0.3 and 2.0 < max(times) <= 3.0
    scales = np.array([d.white_scale + d.colored_scale for d in designs])
    assert scales.min() >= 0.5 and scales.max() <= 2.0
    assert {d.noise_spectrum for d in designs} == {"white", "gauss_markov", "second_order"}
    assert {d.gust_spectrum for d in designs} == {"gauss_markov", "dryden"}


def test_a_designed_case_follows_its_design_and_tells_only_the_masses_and_lengths():
    design = CaseDesign(
        vehicle="three_chute", aero_spread=RANDOM_SPREAD, table1_spread=RANDOM_SPREAD,
        dt_s=0.04, train_duration_s=30.0, holdout_duration_s=20.0, noise_spectrum="white",
    )  # fmt: skip
    case = make_case("capsule_drag", 0.5, seed=5, design=design)
    base = preset("three_chute")
    assert case.train.dt_s == pytest.approx(0.04, rel=1e-12)
    assert case.train.duration_s == pytest.approx(30.0) and case.holdout.duration_s == 20.0
    assert case.params.n_chutes == 3 and case.known_params.n_chutes == 3
    for name in ("S_ref_ft2", "L_ft", "R_L_ft", "W_L_lbf", "W_C_lbf", "m_C_slug"):
        truth = getattr(case.params, name)
        assert getattr(case.known_params, name) == truth  # told: weighed and measured
        assert abs(truth / getattr(base, name) - 1.0) <= RANDOM_SPREAD
    # one factor for the canopy's weight and mass
    assert case.params.W_C_lbf / base.W_C_lbf == pytest.approx(
        case.params.m_C_slug / base.m_C_slug, rel=1e-12
    )
    for name in AERO_NAMES:
        assert getattr(case.known_params, name) == getattr(base, name)  # not told
        assert abs(getattr(case.params, name) / getattr(base, name) - 1.0) <= RANDOM_SPREAD
    assert case.design is design and case.design.summary()["sample_rate_hz"] == 25.0


def test_randomised_case_lists_have_the_groups_and_a_design_each():
    cases = sealed_cases(30, seed=9, randomised=True)
    groups = [c.group for c in cases]
    assert groups.count("pair") == 5 and groups.count("none") == 5
    assert groups.count("out_of_library") == 3 and groups.count("out_of_plane") == 3
    assert groups.count("single") == 30 - 5 - 3
    assert all(c.design is not None for c in cases)
    for c in cases:
        if c.group == "pair":
            a, b = c.effect.split("+")
            assert a != b and len(c.magnitude) == 2
    assert sealed_cases(30, seed=9, randomised=True) == cases  # seed-determined
    # without randomising, the default list is unchanged: no designs and no pairs
    plain = sealed_cases(30, seed=9)
    assert all(c.design is None for c in plain) and "pair" not in [c.group for c in plain]
    assert [(c.effect, c.seed) for c in plain] == [(c.effect, c.seed) for c in cases[:33]]


def _row(truth, verdict, design=None, **extra):
    return {"truth": truth, "verdict": verdict, "top2": [verdict], "magnitude": 0.5,
            "shrink_train_pct": 0.0, "shrink_holdout_pct": 0.0, "seconds": 1.0,
            "design": design, **extra}  # fmt: skip


def test_scores_per_group_and_per_design_choice():
    d10 = {"vehicle": "cdt311", "sample_rate_hz": 10.0, "noise_spectrum": "white",
           "gust_spectrum": "dryden"}  # fmt: skip
    d50 = {**d10, "sample_rate_hz": 50.0}
    rows = [
        _row("capsule_drag", "capsule_drag", d10),
        _row("sensor_bias", "capsule_drag", d50),
        _row("aero_lag", "aero_lag", d50),
        _row("none", "none", d10),
        _row("none", "unexplained", d50),
        _row("canopy_breathing", "unexplained", d10),
        _row("capsule_drag+sensor_bias", "capsule_drag", d10, combined_with=["sensor_bias"]),
        _row("aero_lag+cn_shape", "aero_lag", d10),
    ]
    res = GapBenchResult(cases=[], verdicts=[], rows=rows)
    s = res.scores()
    assert s["n_per_group"] == {"single": 3, "pair": 2, "none": 2, "out_of_library": 1,
                                "out_of_plane": 0}  # fmt: skip
    assert s["top1_in_library"] == pytest.approx(2 / 3)
    assert s["false_alarm_rate"] == 0.5 and s["pairs_both_named"] == 0.5
    by_rate = s["by_design"]["sample_rate_hz"]
    assert by_rate["10.0"] == {"n_single": 1, "top1": 1.0, "n_none": 1, "false_alarm_rate": 0.0}
    assert by_rate["50.0"] == {"n_single": 2, "top1": 0.5, "n_none": 1, "false_alarm_rate": 1.0}
    text = res.markdown()
    assert "pairs, both members named (2 cases): 50.0 % (target >= 70 %)" in text
    assert "by sample_rate_hz: 10.0: top-1 100.0 % of 1" in text
    assert not math.isnan(s["top2_in_library"])


def test_a_bench_case_names_its_group():
    assert BenchCase(None, 0.0, 1).group == "none"
    assert BenchCase("transverse_swing", 0.5, 1).group == "out_of_library"
    assert BenchCase("out_of_plane", 0.5, 1).group == "out_of_plane"
    assert BenchCase("aero_lag+cn_shape", (0.5, 0.5), 1).group == "pair"
    assert BenchCase("aero_lag", 0.5, 1).group == "single"


def test_high_rate_records_are_diagnosed_at_the_rate_the_model_needs():
    from pendctl.diagnosis.parachute import ParachuteFamily

    design = CaseDesign(dt_s=0.02, train_duration_s=45.0, holdout_duration_s=30.0)
    case = make_case("capsule_drag", 0.5, seed=2, design=design)
    train, holdout, notes = ParachuteFamily().prepare_records([case.train], [case.holdout])
    assert train[0].dt_s == pytest.approx(0.1, rel=1e-9)
    assert holdout[0].dt_s == pytest.approx(0.1, rel=1e-9)
    assert train[0].n_samples == 451 and "decimated by 5" in notes[0]
    # the swing survives the anti-aliasing filter: against the clean truth angle
    truth = np.interp(train[0].time_s, case.train.time_s, case.train_run.truth["theta_true_rad"])
    noise_only = np.std(train[0].theta_rad - truth)
    assert noise_only < np.std(case.train.theta_rad - case.train_run.truth["theta_true_rad"])
    # 20 Hz is within MIN_FACTOR of the need: used as it is
    slow = make_case("none", 0.0, seed=2, design=CaseDesign(dt_s=0.05, train_duration_s=45.0,
                                                           holdout_duration_s=30.0))  # fmt: skip
    same = ParachuteFamily().prepare_records([slow.train], [slow.holdout])
    assert same[0][0] is slow.train and same[2] == []


def test_the_cases_run_with_the_groups_interleaved():
    from pendctl.gapbench.bench import _spread_over_groups

    cases = sealed_cases(30, seed=9, randomised=True)
    order = _spread_over_groups(list(range(len(cases))), cases)
    assert sorted(order) == list(range(len(cases)))
    # the first quarter of the run (38 cases, the smallest group 3) holds every group
    first = {cases[i].group for i in order[: len(cases) // 4]}
    assert first == {"single", "pair", "none", "out_of_library", "out_of_plane"}
    singles = [i for i in order if cases[i].group == "single"]
    assert singles == sorted(singles)  # within a group, the list's order
