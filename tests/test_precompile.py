"""pendctl.model.precompile compiles the very specialisations the simulators use."""

import numpy as np
import pytest

from pendctl.model import pendulum as PK
from pendctl.model.planar import run_full, run_rotational
from pendctl.model.precompile import KERNELS, precompile
from pendctl.simulation import Simulator, Wind


def test_unknown_kernel_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="unknown 'fulll'; expected one of full, rotational"):
        precompile(["fulll"])


def test_precompiled_signatures_are_the_ones_the_simulators_use(cdt311_params):
    seconds = precompile(["full", "rotational", "pendulum"])
    assert set(seconds) == {"full", "rotational", "pendulum"} and set(seconds) <= set(KERNELS)
    t = np.arange(0.0, 31.0)
    wind = Wind(t, np.sin(0.2 * t), np.zeros_like(t))
    Simulator(cdt311_params, "full", duration_s=30.0, dt_s=0.1, wind=wind).run()
    Simulator(cdt311_params, "rotational", duration_s=30.0, dt_s=0.1).run()
    PK.simulate_batch(np.array([[0.2, 0.0]]), np.array([[6.0, 0.01, 0.0, 0.0, 0.0, 0.01]]),
                      0.002, 5, 50, 2)  # fmt: skip
    # One specialisation each: a use with other argument types would have added one.
    for kernel in (run_full, run_rotational, PK.run_pendulum):
        assert len(kernel.signatures) == 1, kernel.__name__
