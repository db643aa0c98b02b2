"""The compiled cores; everything else about the package is in pyproject.toml.

``pip install -e .`` (``make .venv/.installed``) builds them in place, next to their sources.
-ffp-contract=off: no fused multiply-add, so that the compiled arithmetic rounds as Python
does (tactile_hil/tactor/_core.c, tactile_hil/logic/flc/_core.c,
tactile_hil/logic/_envelope.c).
"""

from setuptools import Extension, setup

FLAGS = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off"]

setup(
    ext_modules=[
        Extension(
            "tactile_hil.tactor._core", ["tactile_hil/tactor/_core.c"], extra_compile_args=FLAGS
        ),
        Extension(
            "tactile_hil.logic.flc._core",
            ["tactile_hil/logic/flc/_core.c"],
            extra_compile_args=FLAGS,
        ),
        Extension(
            "tactile_hil.logic._envelope",
            ["tactile_hil/logic/_envelope.c"],
            extra_compile_args=FLAGS,
        ),
    ]
)
