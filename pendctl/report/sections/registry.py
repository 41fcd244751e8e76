"""The registry of report sections: :class:`Section` and :data:`SECTIONS`, in build order.

Each entry names the modules its numbers come from; with what they import they enter the
section's cache key (:mod:`pendctl.report.cache`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .describing_function import describing_function_section
from .diagnosis import diagnosis_section
from .errata import errata_section
from .identification import identification_section
from .linearisation import linearisation_section
from .lyapunov import lyapunov_section
from .model import model_section
from .phase_plane import phase_plane_section
from .spatial import spatial_section

__all__ = ["Section", "SECTIONS"]


@dataclass(frozen=True)
class Section:
    """One report section: its writer and the API modules its numbers come from.

    Attributes
    ----------
    name : str
        Identifier (cache entries, progress lines).
    title : str
        What the progress line says.
    write : callable
        ``write(report, context) -> numbers``.
    modules : tuple of str
        pendctl modules behind the section's results (with what they import, they enter
        the cache key; the report's own source always does).
    """

    name: str
    title: str
    write: object
    modules: tuple


#: The sections in the order the build writes them (the paper's, then the extras).
SECTIONS = (
    Section(
        "model", "planar model, Table 1, Fig. 1", model_section, ("pendctl.aero", "pendctl.params")
    ),
    Section(
        "identification",
        "output-error identification, Table 2, Figs. 3-9",
        identification_section,
        (
            "pendctl.identification.parachute",
            "pendctl.synthetic",
            "pendctl.aero",
            "pendctl.montecarlo.dispersions",
        ),
    ),
    Section(
        "phase_plane",
        "phase plane, Figs. 10-12",
        phase_plane_section,
        ("pendctl.analysis.phase_plane",),
    ),
    Section(
        "describing_function",
        "describing function, Figs. 14-15, cycles, Hopf",
        describing_function_section,
        ("pendctl.analysis.overview", "pendctl.analysis.continuation", "pendctl.derivation"),
    ),
    Section(
        "lyapunov",
        "Lyapunov analysis and certificate",
        lyapunov_section,
        ("pendctl.analysis.overview", "pendctl.derivation"),
    ),
    Section(
        "linearisation",
        "linearisation, equilibria",
        linearisation_section,
        ("pendctl.analysis.overview", "pendctl.analysis.linearization"),
    ),
    Section(
        "spatial",
        "beyond the plane: 3-D modes, regime map, triggers",
        spatial_section,
        ("pendctl.report.spatial_study",),
    ),
    Section("errata", "derivation errata", errata_section, ("pendctl.derivation",)),
    Section(
        "diagnosis",
        "sim-to-real gap diagnosis",
        diagnosis_section,
        (
            "pendctl.diagnosis",
            "pendctl.diagnosis.engine",
            "pendctl.gapbench.cases",
            "pendctl.synthetic",
        ),
    ),
)
