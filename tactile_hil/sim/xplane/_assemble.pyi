# StateAssembler's compiled storage (tactile_hil/sim/xplane/_assemble.c); assemble.py builds it.
from collections.abc import Sequence

from tactile_hil.model import AircraftState

class Assembler:
    def __init__(
        self,
        names: tuple[str, ...],
        bounds: tuple[tuple[float, float], ...],
        first_index: int,
        subscriptions: tuple[tuple[int, float], ...],
        state_type: type[AircraftState],
        state_fields: tuple[str, ...],
        /,
    ) -> None: ...
    @property
    def rejected(self) -> int: ...
    def rref(self, pairs: Sequence[tuple[int, float]], now_s: float, /) -> int: ...
    def read_rref(
        self, datagram: bytes | memoryview, size: int, subscribed: frozenset[int], now_s: float, /
    ) -> int: ...
    def take(self, pairs: Sequence[tuple[int, float]], now_s: float, /) -> int: ...
    def state(self, now_s: float, /) -> AircraftState: ...

PROLOGUE_LEN: int
PAIR_LEN: int
MAX_PAIRS: int
