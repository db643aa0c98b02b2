"""Which datagrams on the X-Plane socket are X-Plane's, and where every other one went.

Sans-IO: :class:`Intake` gets each datagram with its sender and returns the packet to use,
or None. Every datagram the socket hands over ends in exactly one counter of
:class:`XPlaneLinkStats`:

- ``foreign``: not from the X-Plane in use (its address, and its port once locked);
- ``codec`` drops: truncated, oversized, unknown, inconsistent;
- ``unexpected``: a kind this mode does not read (DATA or DREF+ in RREF mode, RREF in
  DATA mode, a beacon on the data socket);
- ``unsubscribed``: an RREF reply without a single index this daemon subscribed;
- ``accepted``: handed on.

The kernel's overflow count covers what never reached the socket, so that
``sent = accepted + foreign + codec.dropped + unexpected + unsubscribed + kernel_dropped``.

Source lock: X-Plane sends from a port of its own (49001 in a real capture, not the 49000
it listens on), so the port is learnt from the first valid reply to this daemon's own
subscription (in DATA mode: the first valid DATA packet), unless ``source_port`` fixes it,
and from then on only that address and port are X-Plane. The lock is re-learnt only while
the caller says the stream went silent and X-Plane may be back (``relearn``: a
re-subscription went out during the silence), or when X-Plane's address changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from operator import itemgetter

import structlog

from tactile_hil.sim.xplane.codec import DecodeStats, FromXPlane, RrefReply, decode_from_xplane

log = structlog.get_logger(__name__)

Address = tuple[str, int]
_INDEX = itemgetter(0)  # of an RREF (index, value) pair


@dataclass(slots=True)
class XPlaneLinkStats:
    """Counters of one link, for ``tactile-hil status``."""

    codec: DecodeStats = field(default_factory=DecodeStats)
    accepted: int = 0  # datagrams handed to the consumer
    foreign: int = 0  # from an address or port that is not the X-Plane in use
    unexpected: int = 0  # decoded, but a kind the current mode does not read
    unsubscribed: int = 0  # RREF replies with no index of this daemon's subscriptions
    unsubscribed_values: int = 0  # pairs of other indices inside accepted replies
    kernel_dropped: int = 0  # receive-queue overflows the kernel reports (SO_RXQ_OVFL)
    rejected_values: int = 0  # values not plausible (NaN, inf, impossible): field marked BAD
    relearned: int = 0  # times the locked source port changed after a silence
    beacons: int = 0
    beacon_codec: DecodeStats = field(default_factory=DecodeStats)  # the beacon socket's
    beacons_ignored: int = 0  # remote, not a master, or another X-Plane than the one in use
    subscribe_rounds: int = 0
    silences: int = 0  # times the data stopped for silence_s
    send_errors: int = 0  # includes ICMP "port unreachable" while X-Plane is down
    receive_buffer_bytes: int = 0  # what the kernel granted for SO_RCVBUF
    xplane: str | None = None  # "host:port" X-Plane listens on
    source: str | None = None  # "host:port" X-Plane sends from (locked), None while learning
    xplane_version: int | None = None  # e.g. 121400, from the beacon or the version dataref

    @property
    def sent(self) -> int:
        """Every datagram sent to the socket, as far as the counters know."""
        return (
            self.accepted
            + self.foreign
            + self.codec.dropped
            + self.unexpected
            + self.unsubscribed
            + self.kernel_dropped
        )


class Intake:
    """The source check and the accounting of one socket (see the module docstring).

    ``expects``: the packet classes this mode reads. ``source_port``: X-Plane's send port
    if configured (0: learn it).
    """

    def __init__(
        self, stats: XPlaneLinkStats, expects: tuple[type, ...], source_port: int = 0
    ) -> None:
        self.stats = stats
        self.expects = expects
        self.source_port = source_port
        self.target_ip: str | None = None
        self.source: Address | None = None

    def point_at(self, ip: str | None) -> None:
        """X-Plane is (now) at ``ip``: a lock on another address is forgotten."""
        if ip == self.target_ip:
            return
        self.target_ip = ip
        self.source = (ip, self.source_port) if ip is not None and self.source_port else None
        self.stats.source = None if self.source is None else f"{ip}:{self.source_port}"

    def admit(
        self, data: bytes, sender: Address, subscribed: frozenset[int], relearn: bool
    ) -> FromXPlane | None:
        """The packet in ``data`` if it is X-Plane's and of use, else None (counted).

        ``subscribed``: the RREF indices this daemon has asked for (empty before its first
        subscription went out). ``relearn``: a new source port may be locked now.
        """
        stats, locked = self.stats, self.source
        if sender[0] != self.target_ip or (
            sender != locked and locked is not None and not (relearn and not self.source_port)
        ):
            stats.foreign += 1
            return None
        pkt = decode_from_xplane(data, stats.codec)
        if pkt is None:
            return None
        if not isinstance(pkt, self.expects):
            stats.unexpected += 1
            return None
        if isinstance(pkt, RrefReply) and not subscribed.issuperset(map(_INDEX, pkt.values)):
            owned = tuple(pair for pair in pkt.values if pair[0] in subscribed)
            if not owned:
                stats.unsubscribed += 1
                return None
            if len(owned) != len(pkt.values):
                stats.unsubscribed_values += len(pkt.values) - len(owned)
                pkt = RrefReply(owned)
        if sender != locked:
            self._lock(sender)
        stats.accepted += 1
        return pkt

    def admit_direct(self) -> None:
        """The consumer took a datagram from the locked source straight from its bytes: a
        decoded RREF reply of subscribed indices only (what :meth:`admit` accepts whole)."""
        self.stats.codec.decoded += 1
        self.stats.accepted += 1

    def _lock(self, sender: Address) -> None:
        if self.source is not None:
            self.stats.relearned += 1
        log.info("xplane_source", source=f"{sender[0]}:{sender[1]}", was=self.stats.source)
        self.source = sender
        self.stats.source = f"{sender[0]}:{sender[1]}"
