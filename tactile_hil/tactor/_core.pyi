# The compiled core (tactile_hil/tactor/_core.c); tactile_hil/tactor/core.py wraps it.
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

_Array = npt.NDArray[np.float64]
_Law = tuple[float, float, float, float, float, float]
_State = tuple[float, float, float, float, float]

class Core:
    def __init__(
        self,
        n: int,
        rows: int,
        lin: _Array,
        gravity: _Array,
        trap: _Array,
        plant: tuple[float, float, float, float, float, float, float, float],
        encoder: tuple[int, float, float, float],
        state: tuple[_Array, ...],
        /,
    ) -> None: ...
    def run(self, targets: Sequence[float], first_tick: int, count: int, /) -> None: ...
    def set_law(
        self, controller: int, kp: float, ki: float, constants: _Law, age_margin: float, /
    ) -> None: ...

def law_step(
    controller: int,
    kp: float,
    ki: float,
    constants: _Law,
    age_margin: float,
    target: float,
    measured: float,
    age: float,
    state: _State,
    /,
) -> _State: ...
