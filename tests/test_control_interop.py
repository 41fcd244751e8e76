"""One convention across the API, python-control's: parameter sets, plots, responses, tables.

- a preset name (or a TOML file) stands for a parameter set at every public entry point;
- every ``.plot()`` takes ``ax=`` and returns a :class:`control.ControlPlot`;
- ``SimulationResult.to_control()`` is a :class:`control.TimeResponseData` labelled as
  :func:`pendctl.models.full_iosys` (a batch: one trace per run);
- every tabular result has ``to_pandas()``.
"""

import dataclasses
import importlib
import inspect
import pkgutil

import control as ct
import matplotlib
import numpy as np
import pandas as pd
import pytest

import pendctl
from pendctl.models import (
    full_iosys,
    natural_frequency_rad_s,
    pack_params,
    rotational_coefficients,
    rotational_iosys,
    steady_descent_state,
)
from pendctl.simulation import BatchResult, Wind

matplotlib.use("Agg")


def _modules():
    yield pendctl
    for info in pkgutil.walk_packages(pendctl.__path__, "pendctl."):
        if info.name.startswith(("pendctl.cli", "pendctl.report", "pendctl.montecarlo.runner")):
            continue
        yield importlib.import_module(info.name)


# ------------------------------------------------------------------ parameter sets
# Public entry points whose parameter set is resolved inside (as_parameters directly, or
# also taking the Eq. 14 coefficients), not by the decorator.
RESOLVED_INSIDE = {
    "Simulator",
    "identify",
    "predict",
    "parachute_nonlinearity",
    "transfer_function",
    "parachute_linear_part",
    "describing_function_loop",
    "analytic_limit_cycle",
    "parachute_describing_function",
    "as_parameters",
    "save_toml",
}
PARAMETER_NAMES = ("params", "parameters", "base")


# Packages left out of the check (none: every entry point takes a preset name).
NOT_CHECKED = ()


def _public_callables_with_a_parameter_set():
    seen = {}
    for module in _modules():
        if module.__name__.startswith(NOT_CHECKED):
            continue
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if not callable(obj) or name in RESOLVED_INSIDE or id(obj) in seen:
                continue
            if dataclasses.is_dataclass(obj) or getattr(obj, "__module__", "").startswith(
                NOT_CHECKED
            ):
                continue  # results and records hold a parameter set, they do not take one
            target = obj.__init__ if inspect.isclass(obj) else obj
            try:
                arguments = inspect.signature(target).parameters
            except (TypeError, ValueError):
                continue
            # only arguments that take a whole parameter set
            for arg in PARAMETER_NAMES:
                annotation = str(arguments[arg].annotation) if arg in arguments else ""
                if arg in arguments and ("Parameters" in annotation or arg == "params"):
                    seen[id(obj)] = (f"{module.__name__}.{name}", target, arg)
                    break
    return list(seen.values())


def test_every_entry_point_with_a_parameter_set_takes_a_preset_name():
    found = _public_callables_with_a_parameter_set()
    assert len(found) >= 20  # the walk sees the API (models, analysis, simulation, ...)
    missing = [name for name, target, arg in found if getattr(target, "parameter_set_argument",
               None) != arg]  # fmt: skip
    assert missing == []


def test_preset_name_and_toml_give_the_same_numbers(tmp_path, cdt311_flight):
    p = pendctl.preset("cdt311")
    path = tmp_path / "cdt311.toml"
    pendctl.save_toml(p, path)
    for form in ("cdt311", path):
        assert np.array_equal(pack_params(form), pack_params(p))
        assert rotational_coefficients(form) == rotational_coefficients(p)
        assert natural_frequency_rad_s(form) == natural_frequency_rad_s(p)
        assert np.array_equal(steady_descent_state(form, 0.1), steady_descent_state(p, 0.1))
    sys = full_iosys("cdt311")
    x = steady_descent_state(p, 0.1)
    assert np.array_equal(
        sys.dynamics(0.0, x, [1.0, 0.0]), full_iosys(p).dynamics(0.0, x, [1.0, 0.0])
    )
    G = pendctl.transfer_function(path)
    assert np.array_equal(G.den[0][0], pendctl.transfer_function(p).den[0][0])
    lin = pendctl.analysis.linearize("cdt311", model="rotational")
    assert np.array_equal(lin.A, pendctl.analysis.linearize(p, model="rotational").A)
    from pendctl.identification.parachute import prediction_parameters

    assert prediction_parameters(cdt311_flight, "cdt311").CN_alpha == p.CN_alpha
    with pytest.raises(pendctl.ParameterError, match="unknown preset 'cdt31'"):
        rotational_coefficients("cdt31")


# ------------------------------------------------------------------ plots
def _plot_methods():
    for module in _modules():
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ != module.__name__:
                continue
            for name in ("plot", "plot_sensitivity", "plot_curves"):
                if name in cls.__dict__:
                    yield f"{cls.__name__}.{name}", getattr(cls, name)


def test_every_plot_method_takes_ax():
    methods = list(_plot_methods())
    assert len(methods) >= 17
    assert [name for name, m in methods if "ax" not in inspect.signature(m).parameters] == []


@pytest.fixture(scope="module")
def run():
    return pendctl.simulate("cdt311", duration_s=20.0, wind=Wind.constant(3.0, 0.5))


def _check_plot(make, shape):
    """make(ax) draws into the given axes; the ControlPlot holds them and their lines."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(*shape, squeeze=False)
    cplt = make(axes if axes.size > 1 else axes[0, 0])
    assert isinstance(cplt, ct.ControlPlot)
    assert cplt.figure is fig and cplt.axes.shape == shape
    assert all(a is b for a, b in zip(cplt.axes.flat, axes.flat, strict=True))
    assert all(
        list(lines) == list(ax.get_lines())
        for lines, ax in zip(cplt.lines.flat, axes.flat, strict=True)
    )
    plt.close(fig)
    fresh = make(None)  # and without ax, a new figure
    assert isinstance(fresh, ct.ControlPlot) and fresh.figure is not fig
    plt.close(fresh.figure)
    return cplt


def test_simulation_plot_draws_into_ax(run):
    cplt = _check_plot(lambda ax: run.plot(ax=ax), (1, 1))
    assert np.array_equal(cplt.lines[0, 0][0].get_ydata(), np.degrees(run.theta_rad))
    assert cplt.axes[0, 0].get_xlabel() == "time [s]"


@pytest.mark.slow
def test_plots_return_control_plots(run, cdt311_flight, cdt311_describing_function,
                                    cdt311_limit_cycles):  # fmt: skip
    from pendctl.analysis import theta_spectrum
    from pendctl.diagnosis.results import DiagnosisResult
    from pendctl.gapbench.truth import simulate_truth
    from pendctl.identification.parachute_plots import plot_aero_curves, plot_overlay

    cplt = _check_plot(lambda ax: cdt311_flight.plot(ax=ax), (3, 1))
    _check_plot(lambda ax: cdt311_describing_function.plot(ax=ax), (1, 1))
    lc = next(iter(cdt311_limit_cycles.values()))
    _check_plot(lambda ax: lc.plot(ax=ax), (1, 1))
    t = np.arange(0.0, 300.0, 0.1)
    _check_plot(lambda ax: theta_spectrum(t, 0.3 * np.sin(0.45 * t)).plot(ax=ax), (1, 1))
    simulated = {k: getattr(cdt311_flight, k) for k in ("theta_rad", "v_down_air_fps",
                                                        "v_lat_air_fps")}  # fmt: skip
    _check_plot(lambda ax: plot_overlay(cdt311_flight, simulated, ax=ax), (3, 1))
    _check_plot(lambda ax: plot_aero_curves("cdt311", ax=ax), (1, 3))
    truth = simulate_truth("cdt311", None, None, None, 10.0)
    _check_plot(lambda ax: truth.plot(ax=ax), (2, 1))
    # a batch's multi-trace response in python-control's own time_response_plot
    p = pendctl.preset("cdt311")
    S0 = np.array([steady_descent_state(p, 0.05), steady_descent_state(p, 0.2)])
    batch = pendctl.simulate_batch(p, S0, duration_s=5.0).to_control()
    shown = batch.plot()
    assert isinstance(shown, ct.ControlPlot) and shown.axes.shape == (3 + 2, 2)  # signals, runs
    matplotlib.pyplot.close(shown.figure)
    empty = DiagnosisResult("parachute", {}, {}, [], {"effect": "none"})
    _check_plot(lambda ax: empty.plot(ax=ax), (2, 2))
    with pytest.raises(ValueError, match="ax: this plot has 3 panel"):
        cdt311_flight.plot(ax=cplt.axes[0, 0])
    with pytest.raises(ValueError, match="ax and fig"):
        empty.plot(ax=cplt.axes, fig=cplt.figure)


# ------------------------------------------------------------------ time responses
def test_simulation_to_control_is_labelled_as_full_iosys(run):
    p = pendctl.preset("cdt311")
    resp = run.to_control()
    sys = full_iosys(p)
    assert isinstance(resp, ct.TimeResponseData) and resp.ntraces == 0
    assert resp.input_labels == sys.input_labels == ["wind_x_fps", "wind_z_fps"]
    assert resp.output_labels == sys.output_labels
    assert resp.state_labels == sys.state_labels
    assert np.array_equal(resp.time, run.time_s)
    assert np.array_equal(resp.states, run.states.T)  # (n_states, N), python-control's order
    assert np.array_equal(resp.inputs, np.vstack([run.wind_plane_fps, run.wind_down_fps]))
    for i, name in enumerate(resp.output_labels):
        assert np.array_equal(resp.outputs[i], run.outputs[name])
    # the outputs are those the iosys itself gives at the states and inputs
    for k in (0, 57, run.time_s.size - 1):
        y = sys.output(run.time_s[k], resp.states[:, k], resp.inputs[:, k])
        np.testing.assert_allclose(resp.outputs[:, k], y, rtol=1e-13, atol=1e-13)
    table = resp.to_pandas()
    assert np.array_equal(table["wind_x_fps"].to_numpy(), run.wind_plane_fps)
    assert np.array_equal(table["theta_rad"].to_numpy(), run.theta_rad)


def test_rotational_run_is_labelled_as_rotational_iosys():
    run = pendctl.simulate("cdt311", model="rotational", duration_s=10.0, theta0_rad=0.1)
    resp = run.to_control()
    sys = rotational_iosys(pendctl.preset("cdt311"))
    assert resp.input_labels == sys.input_labels and resp.output_labels == sys.output_labels
    assert resp.state_labels == sys.state_labels
    assert np.array_equal(resp.inputs, np.zeros((1, run.time_s.size)))
    assert np.array_equal(resp.outputs[0], run.theta_rad)


def test_batch_is_a_multi_trace_response():
    p = pendctl.preset("cdt311")
    S0 = np.array([steady_descent_state(p, 0.05), steady_descent_state(p, 0.2)])
    wind = Wind.constant(2.0, 0.0)
    batch = pendctl.simulate_batch("cdt311", S0, duration_s=5.0, wind=wind)
    assert isinstance(batch, BatchResult)
    resp = batch.to_control()
    n = batch.time_s.size
    assert resp.ntraces == 2 and resp.trace_labels == ["run 0", "run 1"]
    assert resp.states.shape == (6, 2, n) and resp.outputs.shape == (3, 2, n)
    assert resp.input_labels == full_iosys(p).input_labels
    for i in range(2):
        assert np.array_equal(resp.states[:, i, :], batch.states[i].T)
        single = pendctl.simulate(p, duration_s=5.0, wind=wind, initial_state=S0[i]).to_control()
        np.testing.assert_allclose(resp.outputs[:, i, :], single.outputs, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(resp.inputs[:, i, :], single.inputs, rtol=0, atol=0)
    table = batch.to_pandas()
    assert len(table) == 2 * n and list(table["trace"].unique()) == ["run 0", "run 1"]
    np.testing.assert_array_equal(table["theta_dot_rad_s"].to_numpy(),
                                  batch.states[:, :, 5].ravel())  # fmt: skip


# ------------------------------------------------------------------ tables
def test_every_result_with_a_table_has_to_pandas():
    expected = {
        "SimulationResult", "BatchResult", "FlightData", "TruthRun", "OutputErrorResult",
        "IdentificationResult", "PredictionResult", "MonteCarloResult", "DiagnosisResult",
        "GapBenchResult", "DescribingFunctionResponse", "ContinuationResult",
        "ConfigurationComparison", "PhasePortrait", "LimitCycle", "ThetaSpectrum",
        "DecayEnvelope",
    }  # fmt: skip
    have = {
        cls.__name__
        for module in _modules()
        for _, cls in inspect.getmembers(module, inspect.isclass)
        if cls.__module__ == module.__name__ and callable(cls.__dict__.get("to_pandas"))
    }
    assert expected <= have


def test_tables_hold_the_result_arrays(run, cdt311_flight, cdt311_describing_function,
                                       cdt311_limit_cycles):  # fmt: skip
    from pendctl.analysis import theta_spectrum

    table = run.to_pandas()
    assert isinstance(table, pd.DataFrame)
    for i, name in enumerate(run.state_names):
        assert np.array_equal(table[name].to_numpy(), run.states[:, i])
    assert np.array_equal(cdt311_flight.to_pandas()["theta_rad"].to_numpy(),
                          cdt311_flight.theta_rad)  # fmt: skip
    df = cdt311_describing_function.to_pandas()
    assert list(df["amplitude_rad"]) == [
        s.amplitude_rad for s in cdt311_describing_function.solutions
    ]
    assert list(df["stable"]) == [True]
    lc = next(iter(cdt311_limit_cycles.values()))
    assert np.array_equal(lc.to_pandas()["theta_rad"].to_numpy(), lc.theta_rad)
    t = np.arange(0.0, 300.0, 0.1)
    sp = theta_spectrum(t, 0.3 * np.sin(0.45 * t))
    assert np.array_equal(sp.to_pandas()["amplitude_rad"].to_numpy(), sp.amplitude)


def test_output_error_parameter_table_is_least_squares():
    # a linear-in-parameters model: the output-error estimate is the least-squares solution
    from pendctl.identification import OutputErrorEstimator

    t = np.linspace(0.0, 10.0, 201)
    basis = np.column_stack([np.sin(t), t / 10.0])
    rng = np.random.default_rng(3)
    z = basis @ np.array([1.3, -0.4]) + 0.01 * rng.standard_normal(t.size)
    fit = OutputErrorEstimator(lambda p: basis @ p, [1.0, 0.0], names=["a", "b"]).fit(z, time_s=t)
    table = fit.to_pandas()
    assert list(table.index) == ["a", "b"]
    assert np.array_equal(table["estimate"].to_numpy(), fit.parameters)
    assert np.array_equal(table["stderr"].to_numpy(), fit.stderr)
    np.testing.assert_allclose(table["estimate"], np.linalg.lstsq(basis, z, rcond=None)[0],
                               rtol=1e-7)  # fmt: skip
    cplt = fit.plot()
    assert isinstance(cplt, ct.ControlPlot) and cplt.axes.shape == (1, 2)
    matplotlib.pyplot.close(cplt.figure)
