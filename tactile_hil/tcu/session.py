"""What the host knows of the device on the other end: telemetry, identity, arming, acks.

Pure bookkeeping with ``now_s`` passed in (the link's injected clock); the link's asyncio
loop (tactile_hil.tcu.link) feeds it and writes what it asks for. The device goes through
``Phase`` CONNECTED -> IDENTIFIED -> ARMED on every port; ``on_ident`` is the one place
that decides when a device counts as identified (an IDENT answering this port's HELLO,
docs/protocol.md §4), and ``arm_message`` the one place that decides when to arm it.
Until then the link sends nothing but ``hello()``.
"""

from __future__ import annotations

import enum
import secrets

import structlog

from tactile_hil.model import Telemetry
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu import supervision as sv
from tactile_hil.tcu.stats import TcuLinkStats
from tactile_hil.tcu.values import implausible, telemetry_from_message

log = structlog.get_logger("tactile_hil.tcu.link")

ARM_RETRY_S = 0.1  # a lost ARM is resent after this, once newer telemetry has arrived
DISARM = p.Arm(0, arm=False, token=0)


class Phase(enum.Enum):
    DOWN = "down"  # no port
    CONNECTED = "connected"  # port open, no IDENT answering its HELLO yet: only HELLO goes
    IDENTIFIED = "identified"  # an IDENT with this port's nonce and our protocol version
    ARMED = "armed"  # identified, and its newest telemetry says armed


class AckBook:
    """When each CMD_ALL seq was written, until a TELEM acknowledges it (``ack_seq``)."""

    def __init__(self) -> None:
        self._sent_s: dict[int, float] = {}

    def clear(self) -> None:
        self._sent_s.clear()

    def sent(self, seq: int, now_s: float) -> None:
        self._sent_s[seq] = now_s

    def acked(self, ack_seq: int, now_s: float) -> float | None:
        """The latency of ``ack_seq`` if it is one still waiting; older seqs are dropped."""
        sent_s = self._sent_s.pop(ack_seq, None)
        if sent_s is None:
            return None
        # Older seqs can no longer be acknowledged.
        self._sent_s = {k: v for k, v in self._sent_s.items() if v > sent_s}
        return now_s - sent_s


class DeviceSession:
    """The device seen through the link: its newest telemetry (kept across reconnects),
    whether it is identified and armed on the current port, and what is due to it."""

    def __init__(self, stats: TcuLinkStats, *, arm: bool, stale_after_s: float) -> None:
        self._stats = stats
        self._stale_after_s = stale_after_s
        self.want_armed = arm
        self.telem: p.Telem | None = None
        self.telemetry: Telemetry | None = None  # telem in SI units, converted once
        self.telem_s: float | None = None  # when the last valid TELEM arrived (this port)
        self.identified = False  # on the current port
        self.ever_identified = False  # on any port: later connects are reconnects
        self.nonce = 0  # of this port's HELLO frames
        self.ident: p.Ident | None = None  # the newest accepted IDENT (kept across ports)
        self.params_due = False
        self.disarm_due = False
        self._last_arm_s: float | None = None
        self.acks = AckBook()

    # --- per port ---------------------------------------------------------------------

    def attach(self) -> None:
        """A new port: nothing is known of the device on it yet; a new HELLO nonce."""
        self.telem_s = None
        self.identified = False
        self.nonce = secrets.randbits(32)
        self._last_arm_s = None
        self.acks.clear()

    def detach(self) -> None:
        self.telem_s = None

    def phase(self, port_open: bool) -> Phase:
        if not port_open:
            return Phase.DOWN
        if not self.identified:
            return Phase.CONNECTED
        return Phase.ARMED if self.device_armed else Phase.IDENTIFIED

    @property
    def device_armed(self) -> bool:
        up = self.telem_s is not None
        return up and self.telem is not None and bool(self.telem.state & p.STATE_ARMED)

    # --- what arrives -----------------------------------------------------------------

    def hello(self) -> p.Hello:
        """The frame to send while the port is not identified (its seq is the writer's)."""
        return p.Hello(0, self.nonce)

    def on_ident(self, msg: p.Ident) -> bool:
        """Take an IDENT; True if it identifies a TCU answering this port's HELLO."""
        problem = sv.ident_problem(msg, self.nonce)
        if problem is not None:
            if self._stats.idents_refused == 0:
                log.error("tcu_ident_refused", reason=problem, proto_version=msg.proto_version,
                          tactors=msg.tactors, board=msg.board)  # fmt: skip
            self._stats.idents_refused += 1
            return False
        if not self.identified:
            log.info("tcu_identified", board=msg.board, device_id=msg.device_id)
        self.ident = msg
        self._stats.device_board = msg.board
        self._stats.device_id = msg.device_id
        self.identify()
        return True

    def on_telem(self, msg: p.Telem, now_s: float) -> Telemetry | None:
        """Take a TELEM; its telemetry in SI units (converted once, kept as ``telemetry``),
        or None (and counted) if it is of another protocol version, came before the port
        was identified (it may not be a TCU's), or carries a value no motor can have
        (implausible)."""
        if not self.identified:
            self._stats.telemetry_unidentified += 1
            return None
        if implausible(msg) is not None:
            self._stats.telemetry_implausible += 1
            return None
        if msg.proto_version != p.PROTO_VERSION:
            if self._stats.bad_version == 0:
                log.error("tcu_unknown_version", proto_version=msg.proto_version, arming=False)
            self._stats.bad_version += 1
            return None
        if sv.device_reset(self.telem, msg):
            self._stats.device_resets += 1
            self.params_due = True
        latency_s = self.acks.acked(msg.ack_seq, now_s)
        if latency_s is not None:
            self._stats.ack_latency_s = latency_s
            self._stats.frames_acked += 1
        self.telem = msg
        self.telemetry = telemetry = telemetry_from_message(msg)
        self.telem_s = now_s
        self._stats.telemetry_received += 1
        return telemetry

    def took_all_off(self, seq: int, sent_s: float) -> bool:
        """A TELEM received since ``sent_s`` acknowledges the all-off command ``seq`` and
        says disarmed: the device applied both frames of a shutdown (it takes them in order)."""
        telem, rx_s = self.telem, self.telem_s
        if telem is None or rx_s is None or rx_s < sent_s:
            return False
        return telem.ack_seq == seq and not telem.state & p.STATE_ARMED

    def identify(self) -> None:
        """The device on this port is known: it answered this port's HELLO (``on_ident``)."""
        if not self.identified:
            self.identified = True
            self.ever_identified = True
            self.params_due = True

    # --- what is due ------------------------------------------------------------------

    def arm_message(self, now_s: float, fresh: bool) -> p.Arm | None:
        """The ARM (or disarm) to send now, if any; ``fresh``: frames are flowing."""
        if self.disarm_due:
            self.disarm_due = False
            return DISARM
        up = self.telem_s is not None
        if not sv.arm_due(
            now_s=now_s,
            want_armed=self.want_armed,
            fresh=fresh,
            telem=self.telem if up else None,
            telem_rx_s=self.telem_s,
            stale_after_s=self._stale_after_s,
            last_arm_s=self._last_arm_s,
            retry_s=ARM_RETRY_S,
        ):
            return None
        assert self.telem is not None
        self._last_arm_s = now_s
        return p.Arm(0, arm=True, token=self.telem.trip_count)
