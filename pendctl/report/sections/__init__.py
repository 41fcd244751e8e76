"""The sections of the engineering report, in the paper's order, then the extras.

Each section function takes the :class:`~pendctl.report.document.Report` being written and
the :class:`~pendctl.report.context.BuildContext` that hands out the results, adds its
text, equations, figures and tables, and returns the numbers it shows (JSON-ready), which
the build collects into ``pendulum_report.json``. Every number comes from a public result
object (``identify``, ``predict``, ``analyze``, the analysis modules, ``diagnose``,
:mod:`pendctl.derivation`); the sections only choose, format and explain. :data:`SECTIONS`
lists them with the modules each depends on (for the cache key).

One module per section or closely related group:

- :mod:`.model`: Sec. II, Table 1, Fig. 1;
- :mod:`.identification`: Sec. III, Table 2, Figs. 3-9;
- :mod:`.phase_plane`: Sec. IV.A, Figs. 10-12;
- :mod:`.describing_function`: Sec. IV.B, Eqs. 11 and 14, Figs. 14 and 15, followed by
  :mod:`.limit_cycle` (the cycle three ways) and :mod:`.continuation` (the Hopf point);
- :mod:`.lyapunov`: Sec. IV.C, Eq. 19 and the certificate;
- :mod:`.linearisation`: equilibria and eigenvalues;
- :mod:`.spatial`: beyond the plane, the cluster in 3-D (modes, regime map, triggers);
- :mod:`.errata`: the errata table;
- :mod:`.diagnosis`: the sim-to-real gap diagnosis;
- :mod:`.formatting`: the number, eigenvalue, formula and figure helpers they share;
- :mod:`.registry`: :class:`Section` and :data:`SECTIONS`.
"""

from .describing_function import describing_function_section
from .diagnosis import diagnosis_section
from .errata import errata_section
from .formatting import json_safe
from .identification import TABLE2_FORMATS, identification_section
from .linearisation import linearisation_section
from .lyapunov import lyapunov_section
from .model import model_section
from .phase_plane import phase_plane_section
from .registry import SECTIONS, Section
from .spatial import spatial_section

__all__ = [
    "Section",
    "SECTIONS",
    "json_safe",
    "TABLE2_FORMATS",
    "model_section",
    "identification_section",
    "phase_plane_section",
    "describing_function_section",
    "lyapunov_section",
    "linearisation_section",
    "spatial_section",
    "errata_section",
    "diagnosis_section",
]
