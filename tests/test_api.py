"""The public API's shape: no function shadows a module, unit-suffixed arguments, checked kwargs."""

import importlib
import importlib.util
import inspect
import pkgutil
import warnings

import numpy as np
import pytest

import pendctl
from pendctl.simulation import Simulator, simulate, simulate_batch


def _packages():
    yield pendctl
    for info in pkgutil.walk_packages(pendctl.__path__, "pendctl."):
        if info.ispkg:
            yield importlib.import_module(info.name)


def test_no_public_name_shadows_a_module():
    """``pendctl.simulate`` is the function and ``pendctl.simulation`` the module, etc."""
    for package in _packages():
        for name in getattr(package, "__all__", ()):
            spec = importlib.util.find_spec(f"{package.__name__}.{name}")
            obj = getattr(package, name)
            assert spec is None or inspect.ismodule(obj), f"{package.__name__}.{name}"
    assert inspect.ismodule(pendctl.simulation) and callable(pendctl.simulate)
    assert pendctl.simulation.Simulator is Simulator
    assert inspect.ismodule(pendctl.identification) and callable(pendctl.identify)


def test_old_argument_names_still_work_with_a_deprecation_warning():
    p = pendctl.preset("cdt311")
    new = simulate(p, model="rotational", duration_s=20.0, theta0_rad=0.1, dt_s=0.1)
    with pytest.warns(DeprecationWarning, match="'duration' is deprecated, use 'duration_s'"):
        old = simulate(p, model="rotational", duration=20.0, theta0_rad=0.1, dt_s=0.1)
    np.testing.assert_array_equal(old.theta_rad, new.theta_rad)
    with pytest.warns(DeprecationWarning, match="'theta0' is deprecated, use 'theta0_rad'"):
        simulate(p, model="rotational", duration_s=20.0, theta0=0.1)
    with pytest.warns(DeprecationWarning, match=r"Simulator\(\): 'dt' is deprecated"):
        Simulator(p, "rotational", duration_s=10.0, dt=0.1)


def test_both_spellings_or_an_unknown_keyword_is_a_type_error():
    p = pendctl.preset("cdt311")
    with pytest.raises(TypeError, match="both 'duration' and its new name 'duration_s'"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            simulate(p, duration=1.0, duration_s=1.0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'densty'"):
        simulate_batch(p, np.zeros((1, 2)), model="rotational", duration_s=1.0, densty="x")
    with pytest.raises(TypeError, match="unexpected keyword argument 'theta_0'"):
        simulate(p, theta_0=0.1)


def test_a_preset_name_or_toml_file_stands_for_a_parameter_set(tmp_path):
    by_name = simulate("cdt311", model="rotational", duration_s=30.0)
    by_object = simulate(pendctl.preset("cdt311"), model="rotational", duration_s=30.0)
    np.testing.assert_array_equal(by_name.theta_rad, by_object.theta_rad)
    path = tmp_path / "stable.toml"
    pendctl.save_toml(pendctl.preset("stable"), path)
    assert Simulator(path, "rotational", duration_s=1.0).params == pendctl.preset("stable")
    with pytest.raises(pendctl.ParameterError, match="params: expected a Parameters object"):
        simulate(5)
    with pytest.raises(pendctl.ParameterError, match="unknown preset 'cdt31'"):
        simulate("cdt31")


@pytest.mark.slow
def test_identify_reads_a_flight_file_given_by_path(tmp_path):
    flight = pendctl.synthetic_flight("cdt311", duration_s=60.0)
    path = tmp_path / "flight.csv"
    pendctl.write_flight(flight, path)
    from_path = pendctl.identify(path, "cdt311", horizon_periods=None, max_iterations=2)
    from_object = pendctl.identify(
        pendctl.read_flight(path), "cdt311", horizon_periods=None, max_iterations=2
    )
    assert from_path.estimates == from_object.estimates
