"""Aerodynamic coefficients (Eqs. 5, 6), the unsteady-term sign, and the tabulated model."""

import numpy as np
import pytest

import pendctl
from pendctl.aero import CA_cubic, CN_cubic, CubicAero, TabulatedAero, unsteady_sign


def test_cn_cubic_trims_and_slopes():
    p = pendctl.preset("cdt311")
    a0 = p.alpha_o
    np.testing.assert_allclose(CN_cubic([-a0, 0.0, a0], p.CN_alpha, a0), 0.0, atol=1e-15)
    h = 1e-6
    slope = lambda a: (CN_cubic(a + h, p.CN_alpha, a0) - CN_cubic(a - h, p.CN_alpha, a0)) / (2 * h)  # noqa: E731
    # Fig. 1: negative slope at 0 (unstable trim), CN_alpha at the stable trims.
    assert slope(0.0) == pytest.approx(-p.CN_alpha / 2, rel=1e-8)
    assert slope(a0) == pytest.approx(p.CN_alpha, rel=1e-8)
    assert slope(-a0) == pytest.approx(p.CN_alpha, rel=1e-8)


def test_ca_cubic_values():
    # C_A(0) = CA0 - CA_alpha alpha_o / 2 and C_A(+/- alpha_o) = CA0.
    assert CA_cubic(0.0, 0.8, -0.2, 0.3) == pytest.approx(0.83, rel=1e-15)
    assert CA_cubic(0.3, 0.8, -0.2, 0.3) == pytest.approx(0.8, rel=1e-15)


def test_unsteady_sign_switch():
    aero = CubicAero.from_params(pendctl.preset("cdt311"))
    assert unsteady_sign() == 1.0 and unsteady_sign(eq11_sign=True) == -1.0
    # Pinned: C_N,total = C_N - C_Nadot theta_dot; printed Eq. 11: + C_Nadot theta_dot.
    assert aero.CN_total(0.0, 0.1) == pytest.approx(-0.15, rel=1e-15)
    assert aero.CN_total(0.0, 0.1, eq11_sign=True) == pytest.approx(0.15, rel=1e-15)


def test_tabulated_reproduces_cubic_between_nodes():
    p = pendctl.preset("cdt311")
    tab = TabulatedAero.from_cubic(p, alpha_max_rad=1.0, n=2001)
    cubic = CubicAero.from_params(p)
    a = np.linspace(-0.9, 0.9, 777)
    # Linear interpolation error <= h^2/8 max|f''|; h = 1e-3, |CN''| <= 3 CN_alpha/alpha_o^2.
    bound = (1e-3) ** 2 / 8 * 3 * p.CN_alpha / p.alpha_o**2 * 1.0
    assert np.max(np.abs(tab.CN(a) - cubic.CN(a))) <= bound
    np.testing.assert_allclose(tab.CNadot(a), p.CN_alphadot, rtol=1e-15)


def test_tabulated_rejects_bad_grid():
    with pytest.raises(ValueError, match="alpha_rad"):
        TabulatedAero([0.0, 0.0, 1.0], [0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="CN"):
        TabulatedAero([0.0, 1.0], [0, np.nan], [1, 1])
