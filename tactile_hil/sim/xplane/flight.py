"""Mode ``xplane``: X-Plane flies, and its state arrives over UDP as AircraftState.

RREF subscriptions are the default (version-robust: datarefs by name); DATA output is read
instead with ``mode: data``. Each field is stamped with its receive time from the
injected clock, so AircraftState.quality marks a field that stopped arriving as OLD.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import structlog

from tactile_hil.model import Publish
from tactile_hil.sim.xplane.assemble import StateAssembler
from tactile_hil.sim.xplane.codec import (
    DataPacket,
    DrefValue,
    FromXPlane,
    RrefReply,
    encode_rref_request,
)
from tactile_hil.sim.xplane.identity import RATE_HZ, Identity, IdentityReader
from tactile_hil.sim.xplane.intake import XPlaneLinkStats
from tactile_hil.sim.xplane.link import Subscription, XPlaneConfig, XPlaneLink
from tactile_hil.sim.xplane.versions import VersionMap, load_version_map, major_of, map_name

log = structlog.get_logger(__name__)

VERSION_INDEX = 0  # RREF index of sim/version/xplane_internal_version
FIRST_FIELD_INDEX = 1
IDENTITY_INDEX = 1000  # the aircraft's identity from here on, far above the fields
PATH_MAJOR = 12  # the first X-Plane with sim/aircraft/view/acf_relative_path
DEFAULT_MAJOR = 12  # map used until the version is known (DATA mode without a beacon)
VERSIONS = (90000, 1_000_000)  # plausible xplane_internal_version values: 9.00 to 99.x


class XPlaneFlight:
    """Reads X-Plane's state; ``run(publish)`` calls ``publish`` after every read of the
    socket that carried state (each datagram at X-Plane's pace; a burst once). ``clock``
    gives the daemon's monotonic time in seconds (the loop's ``time`` by default). Raises
    ConfigError at construction for a broken map file.

    ``identify``: also read which aircraft X-Plane flies; ``on_aircraft`` gets each new
    one once it has settled (the first, then every change)."""

    def __init__(
        self,
        cfg: XPlaneConfig,
        clock: Callable[[], float] | None = None,
        identify: bool = False,
    ) -> None:
        self.cfg = cfg
        self.reader = IdentityReader(IDENTITY_INDEX) if identify else None
        self.identity: Identity | None = None
        self.on_aircraft: Callable[[Identity], None] | None = None
        self._maps: dict[str, VersionMap] = {}
        self._fixed = cfg.version != "auto"
        self._major = int(cfg.version) if self._fixed else DEFAULT_MAJOR
        self.vmap = self._map(self._major)
        self._asm = StateAssembler(self.vmap, FIRST_FIELD_INDEX)
        if self.reader is not None and self._fixed:
            self.reader.path_expected = self._major >= PATH_MAJOR
        self._publish: Publish | None = None
        # Until the version is known, ask for it once a second (XP12 is
        # sim/version/xplane_internal_version >= 120000).
        self._version_subscription = (VERSION_INDEX, self.vmap.version_dataref, 1)
        self.link = XPlaneLink(
            cfg,
            self._subscriptions,
            self._on_packet,
            clock,
            on_batch=self._on_batch,
            direct=self._direct if cfg.mode == "rref" else None,
        )
        self._taken_s: float | None = None  # receive time of data not published yet
        # The aircraft read has settled and nothing of it changed since: a reply without
        # identity pairs has nothing for the reader (see _direct).
        self._settled = self.reader is None

    @property
    def stats(self) -> XPlaneLinkStats:
        return self.link.stats

    def _map(self, major: int) -> VersionMap:
        name = map_name(major)
        if name not in self._maps:
            self._maps[name] = load_version_map(name)
        return self._maps[name]

    def _subscriptions(self) -> Sequence[Subscription]:
        rate = self.cfg.rate_hz
        subs = [(index, dataref, rate) for index, dataref in self._asm.subscriptions]
        if self.reader is not None:
            subs += [(index, dataref, RATE_HZ) for index, dataref in self.reader.subscriptions()]
        if not self._fixed and self.stats.xplane_version is None:
            subs.append(self._version_subscription)
        return subs

    async def run(self, publish: Publish) -> None:
        """Publish states until cancelled; unsubscribes from X-Plane on the way out."""
        self._publish = publish
        await self.link.run()

    def _use_version(self, version: int) -> None:
        if self.stats.xplane_version is None:
            index, dataref, _ = self._version_subscription
            self.link.send(encode_rref_request(0, index, dataref))  # known: stop asking
        self.stats.xplane_version = version
        major = major_of(version)
        if self._fixed:
            return
        if map_name(major) == map_name(self._major):
            self._major = major  # e.g. 13 read with the XP12 map: nothing to switch
            return
        log.info("xplane_version_map", version=version, map=map_name(major))
        self.link.unsubscribe()
        self._major = major
        self.vmap = self._map(major)
        self._asm = StateAssembler(self.vmap, FIRST_FIELD_INDEX)

    def _direct(
        self, datagram: memoryview, size: int, subscribed: frozenset[int], now_s: float
    ) -> int:
        """The link's common case (XPlaneLink's ``direct``): a reply of state fields only,
        taken by the assembler from its bytes; -1 (taken by :meth:`_on_packet`) whenever
        there is more to do: a version to switch to, or an aircraft read still settling
        (its settling time counts at every reply). A reply with the version's pair or the
        identity's is never one the assembler takes whole."""
        known = self.stats.xplane_version
        if not self._settled or (
            known is not None and not self._fixed and major_of(known) != self._major
        ):
            return -1
        rejected = self._asm.rejected
        taken = self._asm.read_rref(datagram, size, subscribed, now_s)
        if taken > 0:
            self.stats.rejected_values += self._asm.rejected - rejected
            self._taken_s = now_s
        return taken

    def _on_packet(self, pkt: FromXPlane, now_s: float) -> bool:
        known = self.stats.xplane_version  # the link sets it from the beacon
        if known is not None and not self._fixed and major_of(known) != self._major:
            self._use_version(known)
        rejected = self._asm.rejected
        named = False
        if isinstance(pkt, RrefReply):
            for index, value in pkt.values if known is None else ():
                if index == VERSION_INDEX and VERSIONS[0] <= value < VERSIONS[1]:
                    self._use_version(int(value))
            self._expect_path()
            taken = self._asm.apply_rref(pkt, now_s)
            named = self._identify(pkt, now_s)
        elif isinstance(pkt, DataPacket):  # the link hands over only this mode's kinds
            taken = self._asm.apply_data(pkt, now_s)
        elif isinstance(pkt, DrefValue):
            # Data Output's "Dataref Read/Write" rows, if the user ticked some.
            taken = int(self._asm.apply_dref(pkt, now_s))
        else:
            return False
        self.stats.rejected_values += self._asm.rejected - rejected
        if taken:
            self._taken_s = now_s
        return taken > 0 or named

    def _expect_path(self) -> None:
        """Once the version is known: ask for the .acf path if this X-Plane has it."""
        reader, known = self.reader, self.stats.xplane_version
        if reader is None or reader.path_expected is not None or known is None:
            return
        reader.path_expected = major_of(known) >= PATH_MAJOR
        if reader.path_expected:
            self.link.resubscribe_now()

    def _identify(self, pkt: RrefReply, now_s: float) -> bool:
        """Hand the identity's pairs to the reader; True if there were any. A newly
        settled aircraft goes to ``on_aircraft``."""
        reader = self.reader
        if reader is None:
            return False
        lo, hi = reader.index_range
        pairs = [(index, value) for index, value in pkt.values if lo <= index < hi]
        rejected = reader.rejected
        for index, value in pairs:
            reader.apply(index, value)
        self.stats.rejected_values += reader.rejected - rejected
        seen = reader.settled(now_s)
        last = self.identity
        self._settled = seen is not None
        if seen is not None and (
            last is None or (seen.icao, seen.acf_path) != (last.icao, last.acf_path)
        ):
            log.info("xplane_aircraft", icao=seen.icao, acf_path=seen.acf_path)
            self.identity = seen
            if self.on_aircraft is not None:
                self.on_aircraft(seen)
        return bool(pairs)

    def _on_batch(self) -> None:
        """One state per read of the socket: the newest picture of what came in it (a
        burst's older states would only coalesce in the daemon's slot)."""
        if self._taken_s is not None and self._publish is not None:
            self._publish(self._asm.state(self._taken_s))
        self._taken_s = None
