# The compiled single evaluation (tactile_hil/logic/flc/_core.c); compiled.py builds its tables.
from typing import Any

import numpy.typing as npt

from tactile_hil.logic.flc.compiled import FlcStats
from tactile_hil.model import FlcInputs, FlcOutput

class Flc:
    def __init__(
        self,
        names: tuple[str, ...],
        counters: tuple[str, ...],
        output_type: type[FlcOutput],
        output_fields: tuple[str, ...],
        safe: FlcOutput,
        tables: tuple[npt.NDArray[Any], ...],
        /,
    ) -> None: ...
    def evaluate(self, inputs: FlcInputs, stats: FlcStats, /) -> FlcOutput: ...
