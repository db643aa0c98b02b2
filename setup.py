"""The compiled cores; everything else about the package is in pyproject.toml.

``pip install -e .`` (``make .venv/.installed``) builds them in place, next to their sources.
-ffp-contract=off: no fused multiply-add, so that the compiled arithmetic rounds as Python
does (tactile_hil/tactor/_core.c, tactile_hil/logic/flc/_core.c,
tactile_hil/logic/_envelope.c, tactile_hil/logic/_flightdata.c,
tactile_hil/sim/xplane/_assemble.c). tactile_hil/ is on the include path for the header they
share, tactile_hil/_slots.h (slotted dataclasses built and read at their slots' offsets).
"""

from setuptools import Extension, setup

FLAGS = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off"]
HEADER = "tactile_hil/_slots.h"


def core(name: str) -> Extension:
    """The extension ``name`` built from ``name``'s path + .c."""
    source = name.replace(".", "/") + ".c"
    return Extension(
        name, [source], extra_compile_args=FLAGS, include_dirs=["tactile_hil"], depends=[HEADER]
    )


setup(
    ext_modules=[
        core("tactile_hil.tactor._core"),
        core("tactile_hil.logic.flc._core"),
        core("tactile_hil.logic._envelope"),
        core("tactile_hil.logic._flightdata"),
        core("tactile_hil.sim.xplane._assemble"),
    ]
)
