# The compiled evaluate_envelope (tactile_hil/logic/_envelope.c); envelope.py builds it.
from tactile_hil.model import EnvelopeStatus, FlightData, LimitStatus

class Envelope:
    def __init__(
        self,
        numbers: tuple[float, ...],
        names: tuple[str, ...],
        units: tuple[str, ...],
        none: str,
        fd_type: type[FlightData],
        read: tuple[str, ...],
        limit_type: type[LimitStatus],
        limit_fields: tuple[str, ...],
        status_type: type[EnvelopeStatus],
        status_fields: tuple[str, ...],
        /,
    ) -> None: ...
    def evaluate(self, fd: FlightData, /) -> EnvelopeStatus: ...
