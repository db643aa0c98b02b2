"""The paper's Mamdani fuzzy logic controller (section 4.2): one definition, two builds.

``CompiledFlc`` is what the daemon runs; ``ReferenceFlc`` (scikit-fuzzy, imported from
``tactile_hil.logic.flc.reference`` only where needed: it costs ~0.4 s and ~40 MB) is the
reference the compiled build is checked against. See docs/flc.md.
"""

from tactile_hil.logic.flc.compiled import CompiledFlc, FlcStats
from tactile_hil.logic.flc.definition import FlcDefinition, load_flc

__all__ = ["CompiledFlc", "FlcDefinition", "FlcStats", "load_flc"]
