"""pendctl.core: argument checks, strict JSON, atomic output and oscillation metrics."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from pendctl.core import jsonsafe, oscillation, validation
from pendctl.core.atomicio import atomic_write_text

# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("check", "value", "expected"),
    [
        (validation.require_finite, np.float64("nan"), "CA0: must be finite, got nan"),
        (validation.require_finite, np.float32("inf"), "CA0: must be finite, got inf"),
        (validation.require_positive, np.float64(-0.9), "CA0: must be > 0, got -0.9"),
        (validation.require_positive, np.int64(0), "CA0: must be > 0, got 0"),
        (validation.require_positive, math.nan, "CA0: must be > 0, got nan"),
        (validation.require_number, "0.9", "CA0: expected a number, got '0.9'"),
        (validation.require_number, True, "CA0: expected a number, got True"),
    ],
)
def test_scalar_checks_name_the_parameter_in_plain_repr(check, value, expected):
    with pytest.raises(ValueError) as info:
        check("CA0", value)
    message = str(info.value)
    assert message == expected
    assert "np." not in message and "\n" not in message


def test_scalar_checks_return_floats_and_keep_the_callers_error_type():
    class ParameterError(ValueError):
        pass

    assert validation.require_finite("x", np.float64(0.25)) == 0.25
    assert type(validation.require_positive("x", np.int64(2))) is float
    assert validation.require_positive("x", math.inf) == math.inf  # finiteness is separate
    with pytest.raises(ParameterError, match=r"^parameter L_ft: must be > 0, got -1\.0$"):
        validation.require_positive("parameter L_ft", -1.0, error=ParameterError)


def test_array_checks():
    out = validation.require_finite_array("theta_rad", [0.1, 0.2])
    assert out.dtype == float and out.tolist() == [0.1, 0.2]
    with pytest.raises(ValueError, match=r"^theta_rad: values must be finite$"):
        validation.require_finite_array("theta_rad", [0.1, np.nan])
    with pytest.raises(ValueError, match=r"^omega: frequencies must be positive and finite$"):
        validation.require_positive_array("omega", np.array([1.0, 0.0]), what="frequencies")
    with pytest.raises(ValueError, match=r"^A: values must be positive and finite$"):
        validation.require_positive_array("A", [np.inf])


def test_format_value_and_is_finite_number():
    assert validation.format_value(np.float64(0.9)) == "0.9"
    assert validation.format_value(np.bool_(True)) == "True"
    assert validation.format_value([1, 2]) == "[1, 2]"
    assert validation.is_finite_number(np.int64(4))
    assert not validation.is_finite_number(np.bool_(True))
    assert not validation.is_finite_number(False)
    assert not validation.is_finite_number(np.float64("nan"))
    assert not validation.is_finite_number(None)


def test_parameters_message_from_a_numpy_value():
    from pendctl.params import ParameterError, Parameters

    with pytest.raises(ParameterError) as info:
        Parameters(L_ft=np.float64(-235.0))
    assert str(info.value) == "parameter L_ft: must be > 0, got -235.0"
    with pytest.raises(ParameterError) as info:
        Parameters(CA0=np.float64("nan"))
    assert str(info.value) == "parameter CA0: must be finite, got nan"


# --------------------------------------------------------------------------- jsonsafe


@dataclasses.dataclass
class _Record:
    name: str
    values: np.ndarray


def test_to_json_round_trips_numpy_types():
    data = {
        "f64": np.float64(0.1),
        "f32": np.float32(0.5),
        "i64": np.int64(-7),
        "flag": np.bool_(True),
        "array": np.array([[1.0, 2.5], [3.0, 4.0]]),
        "ints": np.arange(3),
        "tuple": (1, "a", None),
        "path": Path("out") / "run.json",
        "z": 1.0 + 2.0j,
        "record": _Record("r", np.array([0.25])),
        3: "int key",
    }
    plain = jsonsafe.to_json(data)
    back = json.loads(jsonsafe.dumps(data))
    assert back == plain
    assert back == {
        "f64": 0.1,
        "f32": 0.5,
        "i64": -7,
        "flag": True,
        "array": [[1.0, 2.5], [3.0, 4.0]],
        "ints": [0, 1, 2],
        "tuple": [1, "a", None],
        "path": str(Path("out") / "run.json"),
        "z": [1.0, 2.0],
        "record": {"name": "r", "values": [0.25]},
        "3": "int key",
    }
    assert type(plain["f64"]) is float and type(plain["i64"]) is int
    assert type(plain["flag"]) is bool


def test_finite_text_matches_json_dumps():
    data = {"a": [0.1, 1 / 3, 1e-300, -2.5e17], "b": {"c": 7, "d": "x", "e": True}}
    for indent in (None, 1, 2):
        assert jsonsafe.dumps(data, indent=indent) == json.dumps(data, indent=indent)


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"fit": {"theta_rad": {"rms": np.float64("nan")}}}, "fit.theta_rad.rms"),
        ({"ranking": [{"d": 1.0}, {"d": 2.0}, {"d": -math.inf}]}, r"ranking\[2\].d"),
        ({"x": np.array([1.0, np.inf])}, r"x\[1\]"),
        ({"z": complex(0.0, math.nan)}, r"z\[1\]"),
        (math.nan, "<root>"),
    ],
)
def test_to_json_refuses_non_finite_numbers_naming_the_key_path(data, path):
    with pytest.raises(ValueError, match=rf"^{path}: non-finite number .* is not valid JSON$"):
        jsonsafe.to_json(data)


def test_non_finite_as_null_and_unknown_types():
    assert jsonsafe.to_json({"a": [np.nan, 1.0]}, nonfinite="null") == {"a": [None, 1.0]}
    with pytest.raises(TypeError, match=r"^a\.b: object is not JSON serialisable$"):
        jsonsafe.to_json({"a": {"b": object()}})
    with pytest.raises(ValueError, match="nonfinite"):
        jsonsafe.to_json({}, nonfinite="drop")


def test_dump_json_is_atomic(tmp_path):
    target = tmp_path / "result.json"
    jsonsafe.dump_json({"runs": np.int64(3)}, target)
    assert target.read_text() == '{\n  "runs": 3\n}\n'
    with pytest.raises(ValueError, match=r"^cost: non-finite"):
        jsonsafe.dump_json({"runs": 4, "cost": np.nan}, target)
    assert json.loads(target.read_text()) == {"runs": 3}  # untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_atomic_write_text(tmp_path):
    target = tmp_path / "a.txt"
    atomic_write_text(target, "one\n")
    atomic_write_text(target, "two\n")
    assert target.read_text() == "two\n"


# --------------------------------------------------------------------------- oscillation

# A sinusoid whose period is not a multiple of the sampling step.
_OMEGA = 0.83
_PERIOD = 2.0 * math.pi / _OMEGA
_AMPLITUDE = 0.3


def _sinusoid(dt=0.01, duration=150.0, offset=0.02, phase=0.4):
    t = np.arange(0.0, duration, dt)
    return t, offset + _AMPLITUDE * np.sin(_OMEGA * t + phase)


def test_sinusoid_period_and_amplitude():
    # Linear interpolation of the crossings and the parabolic peak refinement are exact
    # to O((omega dt)^3): ~1e-10 here, checked to 1e-6 relative.
    t, x = _sinusoid()
    rel = 1e-6
    assert oscillation.oscillation_period(t, x) == pytest.approx(_PERIOD, rel=rel)
    assert oscillation.oscillation_period(t, x, t_start_s=20.0) == pytest.approx(_PERIOD, rel=rel)
    assert oscillation.fundamental_frequency(t, x) == pytest.approx(1.0 / _PERIOD, rel=rel)
    assert oscillation.oscillation_amplitude(t, x) == pytest.approx(_AMPLITUDE, rel=rel)
    est = oscillation.oscillation_periods(t, x)
    assert est.period_s == pytest.approx(_PERIOD, rel=rel)
    assert est.n_periods == pytest.approx((t[-1] - t[0]) / _PERIOD, rel=rel)
    # 2 crossings per period over 150 s / 7.57 s = 19.8 periods
    assert est.n_crossings == 39


def test_sinusoid_zero_crossings():
    t, x = _sinusoid()
    crossings, mean = oscillation.upward_zero_crossings(t, x)
    # upward crossings of sin(omega t + 0.4): omega t + 0.4 = 2 pi k, k = 1, 2, ...
    k = np.arange(1, crossings.size + 1)
    assert crossings.size == 19
    np.testing.assert_allclose(crossings, (2.0 * math.pi * k - 0.4) / _OMEGA, rtol=0, atol=1e-6)
    assert mean == pytest.approx(0.02, abs=1e-6)


def test_sinusoid_dominant_frequency():
    # The Hann-window parabolic interpolation has a bias well below a bin (1/150 Hz):
    # checked to 1e-4 relative (the bias is ~4e-6 here).
    t, x = _sinusoid(dt=0.05)
    assert oscillation.dominant_frequency_fft(t, x) == pytest.approx(1.0 / _PERIOD, rel=1e-4)


def test_no_oscillation_gives_nan():
    t = np.linspace(0.0, 10.0, 200)
    assert math.isnan(oscillation.oscillation_period(t, t))
    assert math.isnan(oscillation.oscillation_amplitude(t, t))
    assert math.isnan(oscillation.oscillation_periods(t, np.zeros_like(t)).period_s)


def test_damped_sinusoid_turning_points():
    # x = exp(-s t) cos(w t): extrema where tan(w t) = -s / w, t_k = (k pi - atan(s/w)) / w.
    # The 7-sample quadratic fit is biased by the cubic term: ~1e-5 s in time at dt = 0.01 s
    # (checked to 5e-5 s) and ~3e-8 relative in value (checked to 1e-6).
    w, s = 2.0 * math.pi / 4.0, 0.05
    t = np.arange(0.0, 40.0, 0.01)
    tp_t, tp_x = oscillation.turning_points(t, np.exp(-s * t) * np.cos(w * t))
    k = np.arange(1, tp_t.size + 1)
    t_k = (k * math.pi - math.atan(s / w)) / w
    assert tp_t.size == 19  # the maximum at t = 0 is the record's edge, not a turning point
    np.testing.assert_allclose(tp_t, t_k, rtol=0, atol=5e-5)
    np.testing.assert_allclose(tp_x, np.exp(-s * t_k) * np.cos(w * t_k), rtol=1e-6)
    assert np.all(np.sign(tp_x) == (-1.0) ** k)


def test_reexports_are_the_core_functions():
    import pendctl.identification as ident
    from pendctl import flightdata
    from pendctl.identification import metrics

    for name in (
        "oscillation_period",
        "oscillation_amplitude",
        "upward_zero_crossings",
        "fundamental_frequency",
        "dominant_frequency_fft",
    ):
        assert getattr(metrics, name) is getattr(oscillation, name)
        assert getattr(ident, name) is getattr(oscillation, name)
    assert flightdata.oscillation_periods is oscillation.oscillation_periods
    assert flightdata.PeriodEstimate is oscillation.PeriodEstimate


def test_bounds_live_with_the_parameters():
    from pendctl.identification.parachute import DEFAULT_BOUNDS
    from pendctl.params import AERO_NAMES
    from pendctl.params import DEFAULT_BOUNDS as bounds

    assert DEFAULT_BOUNDS is bounds
    assert set(AERO_NAMES) <= set(bounds)
    assert all(lo < hi for lo, hi in bounds.values())
