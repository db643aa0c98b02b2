"""The TCU link over an XBee 802.15.4 module in API mode, the module on a serial port.

Outgoing protocol frames go out as TX16 API frames (≤ 100 B of rf_data each) with non-zero
frame ids; at most ``window`` of them may wait for their TX status, and a write that finds
the window full is dropped: the link always sends the newest command, so a stale one must
not pile up in the module's buffer (tcu-link.md §0). Incoming RX16/RX64 rf_data is handed
on as a byte stream: one radio frame is not one message, and the link's COBS decoder
reassembles frames split across radio frames.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass, field

from tactile_hil.tcu import xbee
from tactile_hil.tcu.transport import DataCallback, Port, serial_connector

DEFAULT_DEST16 = 0x0002  # MY of the remote (TCU-side) module
TX_WINDOW = 3
TX_STATUS_TIMEOUT_S = 0.5  # a status that never came (module reset) frees its slot


class TxWindow:
    """Frame ids 1..255 in flight, with the time they were sent (pure: time passed in)."""

    def __init__(self, limit: int = TX_WINDOW, timeout_s: float = TX_STATUS_TIMEOUT_S) -> None:
        self.limit = limit
        self.timeout_s = timeout_s
        self._sent: dict[int, tuple[float, int]] = {}  # frame id -> (sent at, rf bytes)
        self._next = 1
        self.expired = 0

    def __len__(self) -> int:
        return len(self._sent)

    @property
    def outstanding_bytes(self) -> int:
        return sum(n for _, n in self._sent.values())

    def acquire(self, now_s: float, nbytes: int = 0) -> int | None:
        """A frame id for a new TX of ``nbytes``, or None while ``limit`` are outstanding."""
        for fid, (sent_s, _) in list(self._sent.items()):
            if now_s - sent_s > self.timeout_s:
                del self._sent[fid]
                self.expired += 1
        if len(self._sent) >= self.limit:
            return None
        fid = self._next
        while fid in self._sent:
            fid = fid % 255 + 1
        self._next = fid % 255 + 1  # 0 would mean "no TX status": never used
        self._sent[fid] = (now_s, nbytes)
        return fid

    def complete(self, frame_id: int) -> bool:
        return self._sent.pop(frame_id, None) is not None


@dataclass(slots=True)
class XBeeStats:
    tx_frames: int = 0
    tx_ok: int = 0
    tx_no_ack: int = 0  # the link-quality figure: the remote never acknowledged
    tx_failed: int = 0  # other non-zero statuses (CCA failure, purged, too large)
    tx_window_full: int = 0  # writes dropped because `window` TX were outstanding
    tx_status_timeouts: int = 0
    rx_frames: int = 0
    rx_bytes: int = 0
    last_rssi_dbm: int | None = None
    api: xbee.ApiStats = field(default_factory=xbee.ApiStats)


class XBeePort:
    """A Port speaking API frames to the local module; ``attach`` the serial port under it."""

    def __init__(
        self,
        on_data: DataCallback,
        stats: XBeeStats,
        *,
        dest16: int = DEFAULT_DEST16,
        escaped: bool = True,
        window: int = TX_WINDOW,
    ) -> None:
        self._on_data = on_data
        self._stats = stats
        self._dest16 = dest16
        self._escaped = escaped
        self._parser = xbee.ApiParser(escaped)
        self._window = TxWindow(window)
        self._inner: Port | None = None
        self._api_base = stats.api

    def attach(self, inner: Port) -> None:
        self._inner = inner

    @property
    def lost(self) -> asyncio.Future[BaseException | None]:
        assert self._inner is not None
        return self._inner.lost

    def pending_bytes(self) -> int:
        """Bytes not yet taken by the OS plus rf_data the remote has not acknowledged: the
        link holds its next command while this is high, and drains it before closing."""
        if self._inner is None:
            return 0
        return self._inner.pending_bytes() + self._window.outstanding_bytes

    def close(self) -> None:
        if self._inner is not None:
            self._inner.close()

    def write(self, data: bytes) -> None:
        if self._inner is None:
            return
        now = asyncio.get_running_loop().time()
        chunks = [data[i : i + xbee.MAX_RF_DATA] for i in range(0, len(data), xbee.MAX_RF_DATA)]
        for chunk in chunks:
            fid = self._window.acquire(now, len(chunk))
            if fid is None:
                self._stats.tx_window_full += 1
                return
            self._inner.write(xbee.encode(xbee.Tx16(fid, self._dest16, chunk), self._escaped))
            self._stats.tx_frames += 1
        self._stats.tx_status_timeouts = self._window.expired

    def feed(self, data: bytes) -> None:
        """Bytes from the local module."""
        s = self._stats
        for frame in self._parser.feed(data):
            if isinstance(frame, xbee.Rx16 | xbee.Rx64):
                s.rx_frames += 1
                s.rx_bytes += len(frame.data)
                s.last_rssi_dbm = frame.rssi_dbm
                self._on_data(frame.data)
            elif isinstance(frame, xbee.TxStatus):
                self._window.complete(frame.frame_id)
                if frame.status == xbee.TX_SUCCESS:
                    s.tx_ok += 1
                elif frame.status == xbee.TX_NO_ACK:
                    s.tx_no_ack += 1
                else:
                    s.tx_failed += 1
        s.api = _add(self._api_base, self._parser.stats)


def _add(a: xbee.ApiStats, b: xbee.ApiStats) -> xbee.ApiStats:
    return xbee.ApiStats(*(getattr(a, k) + getattr(b, k) for k in xbee.ApiStats.__slots__))


class XBeeConnector:
    """TcuLink connector for a module at the pyserial ``url``; ``stats`` add up across
    reconnections. Raises TransportUnavailable (from the serial open) like serial_connector."""

    def __init__(
        self,
        url: str,
        baudrate: int = 115200,
        *,
        dest16: int = DEFAULT_DEST16,
        escaped: bool = True,
        window: int = TX_WINDOW,
    ) -> None:
        self.stats = XBeeStats()
        self._serial = serial_connector(url, baudrate)
        self._options = (dest16, escaped, window)

    async def __call__(self, on_data: DataCallback) -> Port:
        dest16, escaped, window = self._options
        port = XBeePort(on_data, self.stats, dest16=dest16, escaped=escaped, window=window)
        port.attach(await self._serial(port.feed))
        return port
