# The compiled flight_data (tactile_hil/logic/_flightdata.c); flightdata.py builds it.
from collections.abc import Callable

from tactile_hil.logic.flightdata import TrackerMemory
from tactile_hil.model import AircraftState, FlightData

class Core:
    def __init__(
        self,
        numbers: tuple[float, ...],
        bounds: tuple[float, ...],
        state_type: type[AircraftState],
        state_fields: tuple[str, ...],
        fd_type: type[FlightData],
        fd_fields: tuple[str, ...],
        memory_type: type[TrackerMemory],
        memory_fields: tuple[str, ...],
        nan: float,
        hypot: Callable[..., float],
        /,
    ) -> None: ...
    def flight_data(
        self, state: AircraftState, now_s: float, ttl_s: float, memory: TrackerMemory, /
    ) -> tuple[FlightData, TrackerMemory]: ...
