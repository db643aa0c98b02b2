"""The compiled core of the tactor bank; everything else about the package is in pyproject.toml.

``pip install -e .`` (``make .venv/.installed``) builds it in place, next to its source.
-ffp-contract=off: no fused multiply-add, so that the compiled laws round as Python does
(tactile_hil/tactor/_core.c).
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "tactile_hil.tactor._core",
            ["tactile_hil/tactor/_core.c"],
            extra_compile_args=["-std=c11", "-Wall", "-Wextra", "-ffp-contract=off"],
        )
    ]
)
