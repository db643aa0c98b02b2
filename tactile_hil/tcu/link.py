"""The host's TCU link: connect, supervise, stream the newest frame, re-arm, shut down.

One asyncio task (``run``) owns the port. The daemon calls ``submit`` with each new
TactileFrame; the link sends the newest one at ``command_rate_hz`` (a latest-value slot,
never a queue), and a frame that shows something new at once, in the caller's own pass when
the change gap allows (no wake-up of this task between sim and skin). The jobs live apart,
each a pure object with ``now_s`` passed in from the injected clock: tactile_hil.tcu.specs
picks the transport, tcu.writer holds, paces and writes frames, tcu.session tracks the
device (identified, armed, acks), tcu.supervision decides (link state, backoff, what to
send), tcu.stats counts. This module is the asyncio loop that drives them.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
from collections.abc import Callable

import structlog

from tactile_hil.errors import TransportUnavailable
from tactile_hil.model import TactileFrame, Telemetry
from tactile_hil.tcu import protocol as p
from tactile_hil.tcu import supervision as sv
from tactile_hil.tcu.session import DeviceSession, Phase
from tactile_hil.tcu.stats import TcuLinkStats
from tactile_hil.tcu.supervision import LinkState
from tactile_hil.tcu.transport import Endpoint, Port
from tactile_hil.tcu.writer import FrameWriter, Outbox, Pacer

log = structlog.get_logger(__name__)

# The frame budget, as the least mean time between two frames (Pacer): 72-byte CMD_ALL
# frames every 10 ms use 63 % of a 115200-baud line; an XBee S1 carries about 100 frames/s
# and its telemetry shares the channel (docs/protocol.md), so 20 ms there.
SERIAL_CHANGE_GAP_S = 0.010
XBEE_CHANGE_GAP_S = 0.020

CONNECT_LOG_EVERY_S = 10.0  # a port that keeps failing to open is logged this often
SHUTDOWN_DRAIN_S = 0.2  # how long close() waits for what is in flight to leave
SHUTDOWN_ACK_S = 1.0  # then for a TELEM saying they were applied (a telemetry period if idle)


class TcuLink:
    """Link to one TCU at ``endpoint`` (from tactile_hil.tcu.specs: a URL, ``xbee:URL``,
    or a connector of its own such as the in-process fake).

    Over a radio endpoint a silent link is not reopened (the local module is fine, the RF
    is out). ``params`` (its seq is ignored) is sent whenever the device is identified or
    resets. ``on_telemetry`` is called with every valid TELEM (e.g. to record it), on the
    loop; ``on_state(new, old)`` at every change of ``state`` (within one command period).
    ``clock`` gives monotonic seconds (the loop's ``time`` by default).
    """

    def __init__(
        self,
        endpoint: Endpoint,
        *,
        command_rate_hz: float = 50.0,
        stale_after_s: float = 0.2,
        frame_max_age_s: float = 0.25,
        reopen_after_s: float | None = 2.0,
        backoff_min_s: float = 0.05,
        backoff_max_s: float = 0.5,
        arm: bool = True,
        params: p.Params | None = None,
        on_telemetry: Callable[[Telemetry], None] | None = None,
        on_state: Callable[[LinkState, LinkState], None] | None = None,
        change_gap_s: float | None = None,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.url = endpoint.url
        self.connector = endpoint.connector
        self._clock = clock
        self._stale_after_s = stale_after_s
        self._backoff = (backoff_min_s, backoff_max_s)
        self._reopen_after_s = None if endpoint.radio else reopen_after_s
        if change_gap_s is None:
            change_gap_s = XBEE_CHANGE_GAP_S if endpoint.radio else SERIAL_CHANGE_GAP_S
        self._pacer = Pacer(1.0 / command_rate_hz, change_gap_s)
        self._on_telemetry = on_telemetry
        self._on_state = on_state
        self._reported = LinkState.DOWN
        self._params = params
        self._decoder = p.FrameDecoder()
        self._stats = TcuLinkStats()
        self._writer = FrameWriter(self._stats)
        self._outbox = Outbox(frame_max_age_s)
        self._device = DeviceSession(self._stats, arm=arm, stale_after_s=stale_after_s)
        self._port: Port | None = None
        self._opened_s = 0.0
        self._failure_logged_s: float | None = None  # the last failed open that was logged
        self._failures_logged = 0  # since the port last opened
        self._closing = asyncio.Event()
        self._retarget = asyncio.Event()  # a new endpoint waits: no backoff before opening it
        self._wake: asyncio.Event | None = None  # set when the port is lost or close() is called
        self._serving = False  # the device session is up: submit may write at once
        self._state = LinkState.DOWN  # as the latest period's supervision saw it
        self._timer: asyncio.Timeout | None = None  # the task's wait for the next period
        self._repeat_queued = False  # a repeat waits for the end of the daemon's pass
        self._running = False
        self._done = asyncio.Event()

    def _now(self) -> float:
        return self._clock() if self._clock else asyncio.get_running_loop().time()

    # --- what the daemon reads -------------------------------------------------------

    @property
    def state(self) -> LinkState:
        telem_s = self._device.telem_s
        return sv.link_state(self._port is not None, telem_s, self._now(), self._stale_after_s)

    @property
    def phase(self) -> Phase:
        """Where the device is on this port: connected, identified, armed."""
        return self._device.phase(self._port is not None)

    @property
    def latest_telemetry(self) -> Telemetry | None:
        """The newest valid telemetry (kept across reconnects; see ``state`` for freshness)."""
        return self._device.telemetry

    @property
    def latest_message(self) -> p.Telem | None:
        """The newest valid TELEM in wire units (display-lost bit, version, seq)."""
        return self._device.telem

    @property
    def stats(self) -> TcuLinkStats:
        return dataclasses.replace(self._stats, decoder=self._decoder.stats)

    # --- what the daemon calls -------------------------------------------------------

    def submit(self, frame: TactileFrame) -> None:
        """Make ``frame`` the one to send; replaces any frame not yet sent.

        A frame that shows something else than the last one sent goes out at once when
        the frame budget allows (Pacer), not at the next command period: the period alone
        would add up to 20 ms between sim and skin. An unchanged frame is repeated right
        after this pass when the command period is (nearly) due (Pacer.pass_sends), so that
        a stream of states at or above the command rate never wakes this link's task.
        """
        now = self._now()
        changed = self._outbox.submit(frame, now)
        if not (self._live() and self._pacer.pass_sends(now, changed)):
            if changed and self._wake is not None:
                self._wake.set()  # the task sends it once the budget allows
            return
        if changed:
            self._send_now(now)
        elif not self._repeat_queued:
            # A repeat shows nothing new: it goes right after this pass, in the same turn
            # of the loop (no wake-up), so that the pass itself ends sooner.
            self._repeat_queued = True
            asyncio.get_running_loop().call_soon(self._repeat)

    def _live(self) -> bool:
        port, closing = self._port, self._closing.is_set()
        return port is not None and self._serving and not (port.lost.done() or closing)

    def _repeat(self) -> None:
        self._repeat_queued = False
        if self._live():
            self._send_now(self._now())

    def _send_now(self, now_s: float) -> None:
        """A period sent from the daemon's pass, not by the task after a wake-up."""
        assert self._port is not None
        self._pacer.restart(now_s)
        self._period(self._port, now_s)
        self._stats.pass_periods += 1
        timer = self._timer
        if timer is not None and not timer.expired():  # the task's wait moves on too
            loop_now = asyncio.get_running_loop().time()
            timer.reschedule(loop_now + self._pacer.task_due_s() - now_s)

    def retarget(self, endpoint: Endpoint) -> None:
        """Reach the TCU at ``endpoint`` from now on (a restarted child's new pty or port):
        a port still open is dropped and the new one opened at once, without backoff. The
        same URL again (a new pty can get the dead one's number) leaves an open port be."""
        if endpoint.url == self.url and self._port is not None:
            return
        self.url = endpoint.url
        self.connector = endpoint.connector
        self._retarget.set()
        if self._wake is not None:
            self._wake.set()

    def set_armed(self, armed: bool) -> None:
        """Ask for the device armed (re-armed after trips) or disarmed."""
        self._device.want_armed = armed
        self._device.disarm_due = not armed

    def set_params(self, params: p.Params) -> None:
        self._params = params
        self._device.params_due = True

    async def run(self) -> None:
        """Connect and serve until ``close``; reconnects on any loss with capped backoff (it
        raises nothing on link loss); cancellation closes the port after writing all-off."""
        self._running = True
        backoff: float | None = None
        try:
            while not self._closing.is_set():
                if await self._connect_and_serve():
                    backoff = None  # it worked: retry quickly after the next loss
                if self._closing.is_set():
                    break
                if self._retarget.is_set():
                    continue  # a new endpoint: open it now
                backoff = sv.next_backoff_s(backoff, *self._backoff)
                with contextlib.suppress(TimeoutError):
                    async with asyncio.timeout(backoff):
                        await self._retarget.wait()  # close() sets it too
        finally:
            self._running = False
            self._done.set()

    async def close(self) -> None:
        """Send all-off, then ARM disarm, and close the port; returns when ``run`` ended."""
        self._closing.set()
        self._retarget.set()  # ends a backoff wait
        if self._wake is not None:
            self._wake.set()
        if self._running:
            await self._done.wait()

    # --- one connection --------------------------------------------------------------

    async def _connect_and_serve(self) -> bool:
        """One connection from open to loss; True if the device was identified on it."""
        self._retarget.clear()  # from here on the current endpoint is the one opened
        try:
            port = await self.connector(self._on_data)
        except TransportUnavailable as exc:
            self._connect_failed(str(exc))
            return False
        if self._failures_logged:
            log.info("tcu_port_open", url=self.url, after_failures=self._stats.connect_failures)
            self._failures_logged = 0
            self._failure_logged_s = None
        if self._device.ever_identified:
            self._stats.reconnects += 1
        self._port = port
        self._opened_s = self._now()
        self._device.attach()
        self._decoder.reset()
        try:
            await self._serve(port)
        finally:
            await self._detach(port)
        return self._device.identified

    def _connect_failed(self, error: str) -> None:
        """Count a failed open; log it at once, then at most every CONNECT_LOG_EVERY_S with
        the count since (a refused ``socket://`` is retried for ever: say so, not silently)."""
        self._stats.connect_failures += 1
        self._stats.last_connect_error = error
        now = self._now()
        if sv.log_due(self._failure_logged_s, now, CONNECT_LOG_EVERY_S):
            log.warning("tcu_unavailable", url=self.url, error=error,
                        failures=self._stats.connect_failures)  # fmt: skip
            self._failure_logged_s = now
            self._failures_logged += 1

    async def _detach(self, port: Port) -> None:
        # Cancelled or reopening: outputs off, best effort; never to an unidentified port (§4).
        if not port.lost.done() and not self._closing.is_set() and self._device.identified:
            self._writer.all_off(port)
        port.close()
        self._port = None
        self._device.detach()
        self._report(LinkState.DOWN)
        # Let the transport finish closing (its connection_lost runs as a task).
        with contextlib.suppress(TimeoutError):
            async with asyncio.timeout(SHUTDOWN_DRAIN_S):
                await asyncio.shield(port.lost)

    async def _serve(self, port: Port) -> None:
        pacer = self._pacer
        pacer.restart(self._now())
        self._state = LinkState.CONNECTING
        wake = self._wake = asyncio.Event()
        port.lost.add_done_callback(lambda _: wake.set())
        # Nothing but HELLO until the device answers as a TCU (docs/protocol.md §4). A device
        # drops a frame whose seq equals the previous one it took (§3): if it takes this
        # first HELLO for a repeat of a former host's last frame, the next period's goes.
        self._writer.write(port, self._device.hello(), "hellos_sent")
        if self._closing.is_set():
            wake.set()
        try:
            self._serving = True
            while not port.lost.done():
                now = self._now()
                if self._reopen_due(now):
                    log.warning("tcu_reopen", silent_s=self._reopen_after_s)
                    return
                if now >= pacer.next_s or self._closing.is_set():
                    self._period(port, now)
                if self._closing.is_set():
                    await self._drain(port)
                    return
                if self._retarget.is_set():
                    log.info("tcu_retarget", url=self.url)
                    return
                await self._wait_period(port, wake)
            log.warning("tcu_port_lost", error=str(port.lost.result()))
        finally:
            self._serving = False

    def _period(self, port: Port, now_s: float) -> None:
        """One command period: from this link's task, or in or right after a pass."""
        self._state = self._supervise(self._state, now_s)
        self._outbox.changed = False  # this period deals with the newest frame, sent or not
        self._writer.period(port, now_s, self._outbox, self._device, self._params)
        self._pacer.next_period(now_s)
        if self._wake is not None and self._reopen_due(now_s):
            self._wake.set()  # the task reopens the port

    async def _wait_period(self, port: Port, wake: asyncio.Event) -> None:
        """Until the command period is due and no pass took it (Pacer.task_due_s: a pass
        moves this wait on), a changed frame that had to wait for the change gap, the
        port lost, closing, retargeting, or the device silent for long enough to reopen."""
        pacer = self._pacer
        wake.clear()  # port loss and close() are checked by the caller, not through this
        while (remaining := pacer.task_due_s() - self._now()) > 0.0:
            with contextlib.suppress(TimeoutError):
                async with asyncio.timeout(remaining) as self._timer:
                    await wake.wait()
            self._timer = None
            wake.clear()
            if port.lost.done() or self._closing.is_set() or self._retarget.is_set():
                return
            if self._reopen_due(self._now()):
                return
            if self._outbox.changed:
                await asyncio.sleep(max(0.0, pacer.early_send_s() - self._now()))
                pacer.restart(self._now())  # the changed frame goes now; the period restarts
                return

    def _reopen_due(self, now_s: float) -> bool:
        return sv.reopen_due(self._device.telem_s, self._opened_s, now_s, self._reopen_after_s)

    def _supervise(self, state: LinkState, now_s: float) -> LinkState:
        new_state = sv.link_state(True, self._device.telem_s, now_s, self._stale_after_s)
        if state is LinkState.UP and new_state is LinkState.STALE:
            self._stats.stale_events += 1
            log.warning("tcu_stale", silent_ms=round(self._stale_after_s * 1e3))
        self._report(new_state)
        return new_state

    async def _drain(self, port: Port) -> None:
        # Wait for what is in flight (a radio's TX window) so that the last two frames are
        # not dropped for lack of room, then for the device to report them applied.
        await self._wait_for(port, lambda: not port.pending_bytes(), SHUTDOWN_DRAIN_S)
        if self._device.identified:
            seq, sent_s, dev = self._writer.all_off(port), self._now(), self._device
            if not await self._wait_for(
                port, lambda: dev.took_all_off(seq, sent_s), SHUTDOWN_ACK_S
            ):
                log.warning("tcu_all_off_unconfirmed", waited_s=SHUTDOWN_ACK_S)
        port.close()

    async def _wait_for(self, port: Port, done: Callable[[], bool], limit_s: float) -> bool:
        deadline = self._now() + limit_s
        while not done() and not port.lost.done() and self._now() < deadline:
            await asyncio.sleep(0.005)
        return done()

    # --- what arrives ----------------------------------------------------------------

    def _report(self, state: LinkState) -> None:
        old, self._reported = self._reported, state
        if state is not old and self._on_state is not None:
            try:
                self._on_state(state, old)
            except Exception:  # a consumer's bug must not stop the writer
                log.exception("tcu_state_handler_failed")

    def _on_data(self, data: bytes) -> None:
        now = self._now()
        for msg in self._decoder.feed(data):
            if isinstance(msg, p.Telem):
                telemetry = self._device.on_telem(msg, now)
                if telemetry is not None:
                    self._deliver(telemetry)
            elif isinstance(msg, p.Ident) and self._device.on_ident(msg) and self._wake:
                self._wake.set()  # identified: PARAMS and ARM need not wait a period

    def _deliver(self, telemetry: Telemetry) -> None:
        if self._on_telemetry is not None:
            try:
                self._on_telemetry(telemetry)
            except Exception:  # a consumer's bug must not stop the read path
                log.exception("tcu_telemetry_handler_failed")
