"""Symbolic derivation of the planar dumbbell model and the paper's errata (sympy).

Kane's method (``sympy.physics.mechanics``, as in the paper's Ref. 9) applied to the
two-particle rigid body of Fig. 2 gives Eq. 1 and Eq. 2; the aerodynamics of
docs/conventions.md close them; substituting Eqs. 4, 6 and 13 with the airspeed held at
steady descent gives Eq. 11, the Eq. 14 split and the Eq. 19 coefficients. Nothing of
Eqs. 1-25 is typed in here except where it is labelled *printed*: those are the paper's
expressions, kept to be compared with the derived ones in :func:`errata_table`.

Modules
-------
symbols
    :data:`SYM` and :data:`PARAM_SYMBOLS`.
kane
    Kane's equations of the two-particle body (:func:`kane_model`).
closure
    The aerodynamics closing them: full and rotational model right-hand sides.
equations
    Eq. 11, Eq. 14 (linear and nonlinear parts) and Eq. 19's coefficients.
stability
    The Lyapunov rate (Sec. IV.C) and the describing function (Sec. IV.B).
latex
    LaTeX of the derived equations in the paper's layout.
errata
    The errata table, printed against derived (``docs/errata.md``).
spatial
    Kane's equations of the dumbbell free in 3-D (``docs/spatial.md``).

Two lever arms (deliberately different)
---------------------------------------
* In the inertia the particles sit at ``P_C = B* - Rbar_C b1`` and ``P_L = B* + Rbar_L b1``
  about the mass centre ``B*``: ``m_C Rbar_C = m_L Rbar_L``, ``Rbar_C + Rbar_L = L``. With
  that condition (and ``W_L = m_L g``) Eq. 2 no longer contains either lever arm.
* In the kinematics of the aerodynamics (the canopy's air-relative velocity and Eq. 13)
  ``R_C = L - R_L`` with Table 1's ``R_L = 114 ft``, as pinned by the conventions. Table 1's
  ``R_L`` is not ``m_C L / (m_C + m_L) = 111.43 ft``; this is erratum E1.

Unsteady-term sign: ``C_N,total = C_N(alpha) - s C_Nadot theta_dot`` with the symbol ``s``
(+1 pinned, -1 the sign printed in Eq. 11). Functions taking ``eq11_sign`` keep ``s``
symbolic for ``None``, use +1 for ``False`` and -1 for ``True``.

``python -m pendctl.derivation > docs/errata.md`` regenerates the errata page.

Examples
--------
>>> from pendctl import derivation as d
>>> from pendctl.params import preset
>>> co = d.eq19_coefficients_numeric(preset("cdt311"))
>>> co["b"] < 0 < co["k1"]
True
>>> d.SYM.s in d.eq14().damping.free_symbols
True
"""

from .closure import (
    CA_eq5,
    CN_eq6,
    aerodynamic_loads,
    canopy_air_velocity,
    full_model_rhs,
    full_rhs_function,
    rotational_model_rhs,
    rotational_rhs_function,
    steady_descent,
)
from .equations import Eq14, eq11, eq14, eq19_coefficients, eq19_coefficients_numeric
from .errata import ErratumRow, errata_table, render_errata_markdown
from .kane import KaneModel, kane_model
from .latex import LATEX_NAMES, eq11_latex, eq14_latex, eq19_coefficients_latex
from .stability import describing_function, lyapunov_rate
from .symbols import PARAM_SYMBOLS, SYM

__all__ = [
    "SYM",
    "PARAM_SYMBOLS",
    "LATEX_NAMES",
    "KaneModel",
    "kane_model",
    "canopy_air_velocity",
    "CA_eq5",
    "CN_eq6",
    "aerodynamic_loads",
    "steady_descent",
    "full_model_rhs",
    "rotational_model_rhs",
    "eq11",
    "Eq14",
    "eq14",
    "eq19_coefficients",
    "eq19_coefficients_numeric",
    "full_rhs_function",
    "rotational_rhs_function",
    "lyapunov_rate",
    "describing_function",
    "ErratumRow",
    "errata_table",
    "render_errata_markdown",
    "eq11_latex",
    "eq14_latex",
    "eq19_coefficients_latex",
]
