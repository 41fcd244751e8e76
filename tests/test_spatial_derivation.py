"""Kane's equations of the 3-D dumbbell (pendctl.derivation.spatial) against the planar
derivation and the hand derivation of docs/spatial.md."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from pendctl.derivation import full_rhs_function
from pendctl.derivation.spatial import SPATIAL_SYM, spatial_kane_model, spatial_rhs_function
from pendctl.derivation.symbols import SYM
from pendctl.params import preset


@pytest.mark.slow
def test_planar_subspace_is_the_planar_derivation():
    """At phi = phi_dot = v = W_y = 0 the 3-D equations are the planar Kane model's."""
    params = preset("cdt311")
    f3, f2 = spatial_rhs_function(params), full_rhs_function(params)
    rng = np.random.default_rng(5)
    for _ in range(10):
        x, z, u, th, thd = rng.normal(size=5) * [100, 100, 5, 0.3, 0.1]
        w = 80 + rng.normal(0, 5)
        wx, wz = rng.normal(0, 5, 2)
        got = f3(0.0, [x, 0, z, u, 0, w, th, 0, thd, 0], (wx, 0.0, wz))
        want = f2(0.0, [x, z, u, w, th, thd], wx, wz)
        np.testing.assert_allclose(got[[0, 2, 3, 5, 6, 8]], want, rtol=1e-13, atol=1e-13)
        assert np.all(got[[1, 4, 7, 9]] == 0.0)


def test_link_equations_are_the_torque_balance_about_the_mass_centre():
    """b1 x (d2b1/dt2 - G) = 0 with G = ((m_C g - W_C) n3 - F) / (m_C L) (docs/spatial.md)."""
    km = spatial_kane_model()
    th, ph, thd, phd = SYM.theta, SPATIAL_SYM.phi, SYM.theta_dot, SPATIAL_SYM.phi_dot
    b1 = sp.Matrix(km.link_direction)
    b1_dot = sp.Matrix(km.link_rate)
    thdd, phdd = km.accelerations[3], km.accelerations[4]
    # d2b1/dt2 by the chain rule from the derived angular accelerations.
    q, qd, qdd = (th, ph), (thd, phd), (thdd, phdd)
    b1_ddot = sum((b1_dot.diff(q[i]) * qd[i] + b1_dot.diff(qd[i]) * qdd[i] for i in range(2)),
                  sp.zeros(3, 1))  # fmt: skip
    F = sp.Matrix(SPATIAL_SYM.F)
    G = ((SYM.m_C * SYM.g - SYM.W_C) * sp.Matrix([0, 0, 1]) - F) / (SYM.m_C * SYM.L)
    residual = b1.cross(b1_ddot - G)
    values = {
        th: 0.4,
        ph: -0.7,
        thd: 0.3,
        phd: -0.2,
        SYM.m_C: 614.0,
        SYM.g: 32.174,
        SYM.W_C: 656.0,
        SYM.W_L: 21906.0,
        SYM.L: 235.0,
        F[0]: 1e3,
        F[1]: -2e3,
        F[2]: 5e2,
    }
    assert max(abs(float(r.subs(values))) for r in residual) < 1e-12
    # The CM: m dV/dt = F + (W_C + W_L) n3.
    m = SYM.m_C + SYM.W_L / SYM.g
    for k in range(3):
        want = (F[k] + (SYM.W_C + SYM.W_L if k == 2 else 0)) / m
        assert sp.simplify(km.accelerations[k] - want) == 0
