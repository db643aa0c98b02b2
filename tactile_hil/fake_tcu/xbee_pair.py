"""Two emulated XBee 802.15.4 modules and the air between them, sans-IO, time passed in.

The host-side module speaks API frames (AP=1 or AP=2) on the host's port; the remote one is
in transparent mode, wired to the TCU's UART. Modelled: TX16/TX64 from the host with a TX
status for non-zero frame ids (0 delivered, 1 No ACK after the MAC retries, 0x74 for data
over 100 B); per-attempt loss of the data and of its ACK (a lost ACK makes a retry, so the
TCU sees a duplicate, as 802.15.4 does); a fixed one-way delay; the remote's packetization
of the UART stream into RF packets of at most ``packet_bytes`` (so a TELEM can arrive split
across RX frames); AT queries of a few registers. See docs/fake-tcu.md for what is not.
"""

from __future__ import annotations

import heapq
import random
from dataclasses import dataclass

from tactile_hil.tcu import xbee

HOST_MY = 0x0001
REMOTE_MY = 0x0002
RSSI_DBM = -40
TX_TOO_LARGE = 0x74
_AT_VALUES = {
    b"MY": HOST_MY.to_bytes(2, "big"),
    b"CH": b"\x0c",
    b"ID": b"\x33\x32",
    b"HV": b"\x17\x44",  # XB24 Series 1
    b"VR": b"\x10\xef",
    b"SH": b"\x00\x13\xa2\x00",
    b"SL": b"\x40\x00\x00\x01",
    b"CE": b"\x01",
}


@dataclass(slots=True)
class PairStats:
    host_tx: int = 0
    air_attempts: int = 0
    air_lost: int = 0  # data or ACK lost on an attempt
    no_ack: int = 0  # TX given up after all retries
    duplicates_delivered: int = 0
    remote_packets: int = 0
    remote_lost: int = 0


class XBeePair:
    def __init__(
        self,
        *,
        escaped: bool = True,
        loss: float = 0.0,
        delay_s: float = 0.01,
        retries: int = 3,
        packet_bytes: int = xbee.MAX_RF_DATA,
        seed: int | None = None,
    ) -> None:
        self.stats = PairStats()
        self._escaped = escaped
        self._loss = loss
        self._delay_s = delay_s
        self._retries = retries
        self._packet_bytes = max(1, min(packet_bytes, xbee.MAX_RF_DATA))
        self._rng = random.Random(seed)
        self._parser = xbee.ApiParser(escaped)
        self._uart = bytearray()  # device bytes waiting in the remote module
        self._queue: list[tuple[float, int, bool, bytes]] = []  # (due, order, to_host, bytes)
        self._order = 0
        self._air_free_s = 0.0  # the host module sends one frame (and its retries) at a time

    @property
    def api_stats(self) -> xbee.ApiStats:
        return self._parser.stats

    def from_host(self, data: bytes, now_s: float) -> None:
        """API-frame bytes the host wrote to its module."""
        for frame in self._parser.feed(data):
            if isinstance(frame, xbee.Tx16 | xbee.Tx64):
                self._transmit(frame, now_s)
            elif isinstance(frame, xbee.AtCommand):
                self._at(frame, now_s)

    def from_device(self, data: bytes, now_s: float) -> None:
        """Bytes the TCU wrote to the remote module's UART (one burst)."""
        self._uart += data
        self._packetize(now_s)

    def poll(self, now_s: float) -> tuple[bytes, bytes]:
        """(API bytes for the host, UART bytes for the TCU) due by ``now_s``."""
        to_host = bytearray()
        to_device = bytearray()
        while self._queue and self._queue[0][0] <= now_s:
            _, _, host, data = heapq.heappop(self._queue)
            (to_host if host else to_device).extend(data)
        return bytes(to_host), bytes(to_device)

    def _schedule(self, due_s: float, to_host: bool, data: bytes) -> None:
        heapq.heappush(self._queue, (due_s, self._order, to_host, data))
        self._order += 1

    def _to_host(self, frame: xbee.ApiFrame, due_s: float) -> None:
        self._schedule(due_s, True, xbee.encode(frame, self._escaped))

    def _transmit(self, frame: xbee.Tx16 | xbee.Tx64, now_s: float) -> None:
        self.stats.host_tx += 1
        if len(frame.data) > xbee.MAX_RF_DATA:
            if frame.frame_id:
                self._to_host(xbee.TxStatus(frame.frame_id, TX_TOO_LARGE), now_s)
            return
        acked = frame.options & xbee.OPTION_DISABLE_ACK
        t = max(now_s, self._air_free_s)
        delivered = False
        status = xbee.TX_NO_ACK
        for _ in range(1 + self._retries):
            self.stats.air_attempts += 1
            t += self._delay_s
            if self._rng.random() < self._loss:
                self.stats.air_lost += 1
                continue
            if delivered:
                self.stats.duplicates_delivered += 1
            self._schedule(t, False, frame.data)
            delivered = True
            if acked or self._rng.random() >= self._loss:
                status = xbee.TX_SUCCESS
                break
            self.stats.air_lost += 1  # the ACK was lost: the sender retries
        self._air_free_s = t
        if status != xbee.TX_SUCCESS:
            self.stats.no_ack += 1
        if frame.frame_id:
            self._to_host(xbee.TxStatus(frame.frame_id, status), t)

    def _packetize(self, now_s: float) -> None:
        # Transparent mode sends what its UART buffer holds once the line goes quiet
        # (RO, a few character times): each burst the TCU writes, in packets of ≤ 100 B.
        while self._uart:
            chunk = bytes(self._uart[: self._packet_bytes])
            del self._uart[: self._packet_bytes]
            self.stats.remote_packets += 1
            if self._rng.random() < self._loss ** (1 + self._retries):
                self.stats.remote_lost += 1
                continue
            self._to_host(xbee.Rx16(REMOTE_MY, RSSI_DBM, chunk), now_s + self._delay_s)

    def _at(self, frame: xbee.AtCommand, now_s: float) -> None:
        if frame.command == b"AP":
            value, status = bytes((2 if self._escaped else 1,)), 0
        elif frame.command in _AT_VALUES:
            value, status = _AT_VALUES[frame.command], 0
        else:
            value, status = b"", 2
        if frame.frame_id:
            self._to_host(xbee.AtResponse(frame.frame_id, frame.command, status, value), now_s)
