"""The UDP link to one X-Plane: discovery, RREF subscriptions, source filtering.

Shared by the state source (mode ``xplane``) and the visual link (``jsbsim+xplane``).
One socket on an ephemeral port sends requests and receives the replies, because X-Plane
answers RREF to the request's source address. It binds 127.0.0.1 unless
configured otherwise; a remote X-Plane must be named in ``host`` (discovery accepts only
beacons sent from this machine). Which datagrams are X-Plane's (address and locked send
port) and the count of every other one are :mod:`tactile_hil.sim.xplane.intake`'s job; the
socket and the kernel's overflow count, :mod:`tactile_hil.sim.xplane.datasocket`'s.
"""

from __future__ import annotations

import asyncio
import math
import socket
import time
from collections.abc import Callable, Sequence
from typing import Annotated, Literal

import asyncio_dgram
import structlog
from pydantic import Field, model_validator

from tactile_hil.config.loader import StrictModel
from tactile_hil.errors import TransportUnavailable
from tactile_hil.sim.xplane import datasocket
from tactile_hil.sim.xplane.codec import (
    Beacon,
    DataPacket,
    DrefValue,
    FromXPlane,
    RrefReply,
    decode_from_xplane,
    encode_rref_request,
)
from tactile_hil.sim.xplane.discovery import (
    beacon_socket,
    is_local_address,
    is_loopback,
    sender_ip,
)
from tactile_hil.sim.xplane.intake import Intake, XPlaneLinkStats

log = structlog.get_logger(__name__)

UdpPort = Annotated[int, Field(ge=1, le=65535)]
RREF_BATCH = 100  # spec: at most ~148 requests at one go; batches of 100 ...
RREF_BATCH_PAUSE_S = 0.1  # ... with 100 ms between batches
NO_DATA_HINT_ROUNDS = 10  # subscription rounds without an answer before saying why
READ_BUDGET_S = 0.004  # reading per readiness callback: a flood cannot hold the loop


class XPlaneConfig(StrictModel):
    """How to reach X-Plane. Times in seconds, rates in Hz."""

    host: str | None = None  # None: find X-Plane on this machine by its BECN beacon
    port: UdpPort = 49000  # X-Plane's receive port when host is given (the beacon tells it)
    bind_host: str = "127.0.0.1"  # use 0.0.0.0 (or an interface address) for a remote host
    bind_port: Annotated[int, Field(ge=0, le=65535)] = 0  # DATA mode: the Data Output port
    source_port: Annotated[int, Field(ge=0, le=65535)] = 0  # X-Plane's send port; 0: learn it
    # SO_RCVBUF asked for: room for a burst of ~8,000 small datagrams (the kernel charges
    # ~1 kB of buffer each) while the loop is busy; the kernel caps it at net.core.rmem_max.
    receive_buffer_bytes: Annotated[int, Field(ge=4096)] = 8 << 20
    mode: Literal["rref", "data"] = "rref"
    version: Literal["auto", "11", "12"] = "auto"  # auto: from the beacon or the version dataref
    rate_hz: Annotated[int, Field(ge=1, le=200)] = 50  # RREF rate; X-Plane caps it at its fps
    resubscribe_s: Annotated[float, Field(gt=0.0)] = 5.0  # subscriptions die with X-Plane
    silence_s: Annotated[float, Field(gt=0.0)] = 0.5  # no data this long: re-subscribe now
    beacon_group: str = "239.255.1.1"
    beacon_port: UdpPort = 49707
    beacon_lost_s: Annotated[float, Field(gt=0.0)] = 3.0  # beacons come about once a second

    @model_validator(mode="after")
    def _reachable(self) -> XPlaneConfig:
        if self.host is not None and not is_loopback(self.host) and is_loopback(self.bind_host):
            raise ValueError(
                f"host {self.host} is remote but bind_host is {self.bind_host}: its replies "
                "cannot arrive; set bind_host to 0.0.0.0 or this machine's address on that network"
            )
        if self.mode == "data" and self.bind_port == 0:
            raise ValueError("mode data needs bind_port: the port set in X-Plane's Data Output")
        return self


async def _resolve(host: str, port: int) -> str:
    """The IPv4 address of ``host``; raises TransportUnavailable."""
    loop = asyncio.get_running_loop()
    try:
        infos = await loop.getaddrinfo(host, port, family=socket.AF_INET, type=socket.SOCK_DGRAM)
    except OSError as exc:
        raise TransportUnavailable(f"cannot resolve X-Plane host {host!r}: {exc}") from exc
    return str(infos[0][4][0])


OnPacket = Callable[[FromXPlane, float], bool]
# (datagram, size, subscribed indices, now_s) -> pairs taken, or -1: decode it (see XPlaneLink).
Direct = Callable[[memoryview, int, frozenset[int], float], int]
Subscription = tuple[int, str, int]  # RREF sender index, dataref, rate in Hz


class XPlaneLink:
    """Owns the socket to one X-Plane and keeps its RREF subscriptions alive.

    ``subscriptions()`` gives the (index, dataref, rate_hz) to keep subscribed;
    ``on_packet(packet, now_s)`` gets every packet the intake accepts (only X-Plane's, of
    the kinds this mode reads, RREF pairs of subscribed indices only) and returns True
    if it carried data (silence detection); ``on_batch()`` runs after each read of the
    socket in which one did (once per datagram at X-Plane's pace, once per burst in a
    flood). ``on_found`` runs when X-Plane is found or changes address, ``on_close`` just
    before the socket closes (it may still send).

    ``direct``, if given, is offered each datagram from the locked X-Plane first, as it
    arrived: it takes an RREF reply of subscribed indices straight from the bytes and
    returns how many pairs it took, or -1 to leave the datagram to the intake and
    ``on_packet``. It is the daemon's common case in one compiled call: replayed after the
    10 ms wait for it, admitting a reply in Python (its decode inside) took 89-100 µs of
    the 315-350 µs from datagram to frame (docs/performance.md).
    """

    def __init__(
        self,
        cfg: XPlaneConfig,
        subscriptions: Callable[[], Sequence[Subscription]],
        on_packet: OnPacket,
        clock: Callable[[], float] | None = None,
        on_found: Callable[[], None] | None = None,
        on_close: Callable[[], None] | None = None,
        on_batch: Callable[[], None] | None = None,
        direct: Direct | None = None,
    ) -> None:
        self.cfg = cfg
        self.stats = XPlaneLinkStats()
        expects = (RrefReply,) if cfg.mode == "rref" else (DataPacket, DrefValue)
        self.intake = Intake(self.stats, expects, cfg.source_port)
        self._subscriptions = subscriptions
        self._on_packet = on_packet
        self._on_found = on_found
        self._on_close = on_close
        self._on_batch = on_batch
        self._direct = direct
        self._clock = clock
        self._raw: socket.socket | None = None
        self._buffer = bytearray(datasocket.MAX_DATAGRAM)
        self._resting: asyncio.TimerHandle | None = None  # reading paused in a flood
        self.target: tuple[str, int] | None = None  # (IP, port) of the X-Plane in use
        self._beacon_name: str | None = None
        self._last_beacon_s = -math.inf
        self._last_data_s = -math.inf
        self._last_sub_s = -math.inf
        self._silent = False
        self._asked_in_silence = False  # a subscription round went out during this silence
        self._subscribed: frozenset[int] = frozenset()  # indices asked for so far
        self._ready = asyncio.Event()

    @property
    def _never_heard(self) -> bool:
        return self._last_data_s == -math.inf

    def now(self) -> float:
        return self._clock() if self._clock else asyncio.get_running_loop().time()

    @property
    def local_address(self) -> tuple[str, int] | None:
        """The bound (host, port), once :meth:`open` has run."""
        return self._raw.getsockname()[:2] if self._raw else None

    async def wait_ready(self) -> None:
        """Return once the socket is open."""
        await self._ready.wait()

    def send(self, pkt: bytes) -> bool:
        """Send ``pkt`` to X-Plane now; False (not sent) while X-Plane is unknown."""
        if self.target is None or self._raw is None:
            return False
        try:
            self._raw.sendto(pkt, self.target)
        except OSError:  # buffer full, or ICMP unreachable reported on the socket
            self.stats.send_errors += 1
            return False
        return True

    def _aim(self, target: tuple[str, int]) -> None:
        self.target = target
        self.stats.xplane = f"{target[0]}:{target[1]}"
        self.intake.point_at(target[0])

    async def open(self) -> None:
        """:meth:`resolve`, then :meth:`bind` (:meth:`run` calls it too)."""
        await self.resolve()
        self.bind()

    async def resolve(self) -> None:
        """Resolve the configured host (once). Raises TransportUnavailable naming it."""
        cfg = self.cfg
        if cfg.host is not None and self.target is None:
            # Resolved once: the source check compares addresses, and sendto must not
            # block on DNS in the loop.
            self._aim((await _resolve(cfg.host, cfg.port), cfg.port))

    def bind(self) -> None:
        """Bind the socket (once). Raises TransportUnavailable naming the address."""
        if self._raw is not None:
            return
        cfg = self.cfg
        self._raw, self.stats.receive_buffer_bytes = datasocket.bind(
            cfg.bind_host, cfg.bind_port, cfg.receive_buffer_bytes
        )
        self._ready.set()

    def close(self) -> None:
        """Close a socket that :meth:`open` bound but :meth:`run` never took over."""
        if self._raw is not None:
            self._raw.close()
            self._raw = None

    def kernel_drops(self) -> int:
        """The kernel's count of datagrams this socket dropped (its queue was full), read
        now: the ancillary count only arrives with the next datagram after a drop."""
        dropped = None if self._raw is None else datasocket.kernel_drops(self._raw)
        if dropped is not None:
            self.stats.kernel_dropped = max(self.stats.kernel_dropped, dropped)
        return self.stats.kernel_dropped

    async def run(self) -> None:
        """Run until cancelled; unsubscribes (rate 0) on the way out.

        Raises TransportUnavailable if the host name does not resolve or the bind
        address cannot be bound (e.g. the DATA port is taken), unless :meth:`open` ran.
        """
        await self.open()
        raw = self._raw
        assert raw is not None
        loop = asyncio.get_running_loop()
        loop.add_reader(raw.fileno(), self._readable)
        try:
            async with asyncio.TaskGroup() as tasks:
                tasks.create_task(self._keep_subscribed())
                if self.cfg.host is None:
                    tasks.create_task(self._discover())
        finally:
            if self._resting is not None:
                self._resting.cancel()
            loop.remove_reader(raw.fileno())
            if self._on_close:
                self._on_close()  # last words, e.g. clear the path override
            self.unsubscribe()
            raw.close()
            self._raw = None

    def _readable(self) -> None:
        """Read what the socket holds, for at most READ_BUDGET_S, then (if more is queued:
        a flood) rest as long: the loop must still turn (ticks, the TCU link) and the
        daemon stay off the scheduler's list of CPU hogs; what the kernel's queue cannot
        hold meanwhile it drops and counts (kernel_dropped)."""
        raw, view = self._raw, memoryview(self._buffer)
        assert raw is not None
        started = time.perf_counter()
        carried = drained = False
        while time.perf_counter() - started < READ_BUDGET_S:
            try:
                size, sender, dropped = datasocket.receive(raw, view)
            except (BlockingIOError, InterruptedError):
                drained = True
                break
            except OSError:  # an earlier send's ICMP error, surfaced on the socket
                self.stats.send_errors += 1
                continue
            if dropped is not None:
                self.stats.kernel_dropped = dropped
            carried |= self._datagram(view, size, sender)
        if carried and self._on_batch is not None:
            try:
                self._on_batch()
            except Exception:  # a consumer's bug must not stop the read path
                log.exception("xplane_batch_handler_failed")
        if not drained:  # a flood: rest as long as this read took; the kernel counts drops
            loop = asyncio.get_running_loop()
            loop.remove_reader(raw.fileno())
            self._resting = loop.call_later(READ_BUDGET_S, self._rested)

    def _rested(self) -> None:
        self._resting = None
        if self._raw is not None:
            asyncio.get_running_loop().add_reader(self._raw.fileno(), self._readable)

    def _datagram(self, view: memoryview, size: int, sender: tuple[str, int]) -> bool:
        """Take the datagram in ``view[:size]``; True if it carried data."""
        now = self.now()
        try:
            if self._direct is not None and sender == self.intake.source:
                taken = self._direct(view, size, self._subscribed, now)
                if taken >= 0:
                    self.intake.admit_direct()
                    return self._carried(taken > 0, now)
            relearn = self._silent and (self._asked_in_silence or self.cfg.mode == "data")
            value = self.intake.admit(bytes(view[:size]), sender, self._subscribed, relearn)
            if value is None:
                return False
            return self._carried(self._on_packet(value, now), now)
        except Exception:  # a consumer's bug must not stop the read path
            log.exception("xplane_packet_handler_failed")
            return False

    def _carried(self, carried: bool, now_s: float) -> bool:
        if carried:
            self._last_data_s = now_s
            self._silent = self._asked_in_silence = False
        return carried

    async def _keep_subscribed(self) -> None:
        period = min(0.1, self.cfg.silence_s / 2)
        while True:
            now = self.now()
            silent = now - self._last_data_s > self.cfg.silence_s
            if silent and not self._silent:
                self._silent = True
                if not self._never_heard:  # data had been arriving
                    self.stats.silences += 1
            due = now - self._last_sub_s >= self.cfg.resubscribe_s
            if silent and now - self._last_sub_s >= self.cfg.silence_s:
                due = True
            if due and self.target is not None and self.cfg.mode == "rref":
                self._last_sub_s = now  # first: a resubscribe_now() during the round holds
                for start in range(0, len(self._subscriptions()), RREF_BATCH):
                    self._subscribe(start)
                    await asyncio.sleep(RREF_BATCH_PAUSE_S)
                self._subscribed = frozenset(index for index, _, _ in self._subscriptions())
                self._asked_in_silence = self._silent
                self.stats.subscribe_rounds += 1
                if self.stats.subscribe_rounds == NO_DATA_HINT_ROUNDS and self._never_heard:
                    log.warning(
                        "xplane_no_data",
                        xplane=self.stats.xplane,
                        hint="X-Plane 12: Settings > Network > Accept incoming connections; "
                        "a remote X-Plane needs inbound UDP on its port",
                    )
            await asyncio.sleep(period)

    def _subscribe(self, start: int | None = None, cancel: bool = False) -> None:
        subs = self._subscriptions()
        batch = subs if start is None else subs[start : start + RREF_BATCH]
        for index, dataref, rate_hz in batch:
            self.send(encode_rref_request(0 if cancel else rate_hz, index, dataref))
        asked = {index for index, _, _ in batch}
        self._subscribed = self._subscribed - asked if cancel else self._subscribed | asked

    async def _discover(self) -> None:
        raw = beacon_socket(self.cfg.beacon_group, self.cfg.beacon_port)
        stream = await asyncio_dgram.from_socket(raw)
        stats = self.stats
        try:
            while True:
                try:
                    pkt, addr = await stream.recv()
                except OSError:
                    continue
                beacon = decode_from_xplane(pkt, stats.beacon_codec)
                if not isinstance(beacon, Beacon):
                    continue
                stats.beacons += 1
                self._take_beacon(beacon, sender_ip(addr))
        finally:
            stream.close()

    def _take_beacon(self, beacon: Beacon, sender: str) -> None:
        now = self.now()
        usable = beacon.host_id == 1 and beacon.role == 1 and is_local_address(sender)
        current = self._beacon_name is None or beacon.computer_name == self._beacon_name
        lost = now - self._last_beacon_s > self.cfg.beacon_lost_s
        if not usable or not (current or lost):
            self.stats.beacons_ignored += 1
            return
        self._last_beacon_s = now
        self._beacon_name = beacon.computer_name
        # A beacon from one of this machine's addresses: talk over loopback, where the
        # default bind address can reach it.
        target = ("127.0.0.1", beacon.port)
        self.stats.xplane_version = beacon.version
        if target != self.target:
            log.info("xplane_found", port=beacon.port, version=beacon.version, by="beacon")
            self._aim(target)
            self._last_sub_s = -math.inf  # subscribe at once
            if self._on_found:
                self._on_found()

    def resubscribe_now(self) -> None:  # the subscriptions changed: send them at once
        self._last_sub_s = -math.inf

    def unsubscribe(self) -> None:
        """Cancel the current subscriptions now (rate 0), e.g. before they change."""
        if self.cfg.mode == "rref":
            self._subscribe(cancel=True)
