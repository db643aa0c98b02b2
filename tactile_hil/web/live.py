"""The live web view: samples the running daemon at its own rate and fans out to browsers.

The daemon does nothing per tick for the web: its latest-value slots already hold the
newest tick and telemetry. :class:`LiveSession` reads them ``rate_hz`` times a second,
builds one message text when the tick changed and hands the same string to every client
(whose newest-only slot drops what it did not send). Health goes out twice a second.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections import deque
from collections.abc import AsyncIterator, Callable, Mapping
from dataclasses import asdict
from typing import Any, Protocol, TextIO

import structlog

from tactile_hil.config.aircraft import AircraftConfig
from tactile_hil.logic.layout import Layout
from tactile_hil.model import Telemetry, TickRecord
from tactile_hil.settings import RunSettings
from tactile_hil.web.address import parse_web, token_for
from tactile_hil.web.health import LiveHealth
from tactile_hil.web.messages import (
    HISTORY_S,
    ChartRow,
    chart_row,
    encode_health,
    encode_hello,
    encode_history,
    encode_tick,
    tick_view,
    vn_boundary,
)
from tactile_hil.web.server import Client, WebConfig, WebServer, WebStats

log = structlog.get_logger(__name__)

HEALTH_PERIOD_S = 0.5


class LiveFeed(Protocol):
    """The one seam to the daemon: what it already keeps for ``tactile-hil status``."""

    def newest(self) -> tuple[int, TickRecord | None, Telemetry | None]:
        """(tick version, newest tick, newest telemetry); version 0 before the first tick."""

    def status(self) -> Mapping[str, Any]:
        """The status JSON (``tactile-hil status --json``)."""


class LiveSession:
    """Serves the daemon behind ``feed``; :meth:`run` is its sampling task."""

    def __init__(
        self,
        feed: LiveFeed,
        layout: Layout,
        aircraft: Callable[[], AircraftConfig],
        rate_hz: float,
        title: str,
        clock: Callable[[], float],
        web_status: Callable[[], Mapping[str, Any]] = dict,
    ) -> None:
        self.feed = feed
        self.rate_hz = rate_hz
        self._clock = clock
        self._web_status = web_status
        # The profile flown can change (--aircraft auto): the page gets a new hello then,
        # with its V-n diagram.
        self._aircraft = aircraft
        self._layout, self._title = layout, title
        self._flown = aircraft()
        self._hello = self._hello_of(self._flown)
        self._clients: set[Client] = set()
        self._history: deque[ChartRow] = deque()
        self._health = LiveHealth()
        self._tick_text = ""
        self._health_text = ""
        self._seen = 0

    async def run(self) -> None:
        """Sample until cancelled: the tick at ``rate_hz``, the health every 0.5 s."""
        period = 1.0 / self.rate_hz
        due = self._clock()
        next_health = 0.0
        while True:
            # On a fixed grid, not period-after-work: the rate holds on a busy loop, and a
            # late wake-up skips to the next slot instead of bunching samples.
            now = self._clock()
            due = max(due + period, now)
            await asyncio.sleep(due - now)
            self.sample()
            now = self._clock()
            if self._clients and now >= next_health:
                next_health = now + HEALTH_PERIOD_S
                self._new_profile()
                self._health_text = self._health_message(now)
                for client in self._clients:
                    client.offer("health", self._health_text)

    def sample(self) -> None:
        """Take the newest tick, if new: into the charts' history and to every client."""
        version, rec, tel = self.feed.newest()
        if rec is None or version == self._seen:
            return
        self._seen = version
        row = chart_row(rec)
        history = self._history
        if history and row[0] < history[-1][0]:
            history.clear()  # the sim clock went back (a new flight): a new chart
        history.append(row)
        while history[0][0] < row[0] - HISTORY_S:
            history.popleft()
        if not self._clients:
            return
        self._tick_text = encode_tick(tick_view(version, rec, tel))
        for client in self._clients:
            client.offer("tick", self._tick_text)

    def _hello_of(self, aircraft: AircraftConfig) -> str:
        return encode_hello("live", self._layout, self.rate_hz, self._title, vn_boundary(aircraft))

    def _new_profile(self) -> None:
        """A new hello to every client if the profile flown changed."""
        flown = self._aircraft()
        if flown is self._flown:
            return
        self._flown, self._hello = flown, self._hello_of(flown)
        for client in self._clients:
            client.send_now(self._hello)

    def _health_message(self, now: float) -> str:
        _, rec, tel = self.feed.newest()
        health = self._health.build(
            self.feed.status(), None if rec is None else rec.state, tel, now
        )
        health["web"] = self._web_status()
        return encode_health(health)

    async def serve(self, client: Client) -> None:
        client.send_now(self._hello)
        client.send_now(encode_history(self._history))
        _, rec, tel = self.feed.newest()
        if rec is not None:
            client.offer("tick", encode_tick(tick_view(self._seen, rec, tel)))
        client.offer("health", self._health_message(self._clock()))
        self._clients.add(client)
        try:
            async for msg in client.ws:
                if client.is_bad(msg):  # the live view is read-only: nothing to ask
                    await client.refuse()
                    return
        finally:
            self._clients.discard(client)


@contextlib.asynccontextmanager
async def live_web(
    settings: RunSettings,
    feed: LiveFeed,
    layout: Layout,
    aircraft: Callable[[], AircraftConfig],
    out: TextIO,
) -> AsyncIterator[WebServer | None]:
    """The daemon's web view while inside (None when ``web: off``); ``aircraft`` gives the
    profile flown now.

    A port that cannot be bound is logged and printed, and the daemon flies without the
    view: a browser window is never a reason not to show the pilot the display.
    """
    address = parse_web(settings.web)
    if address is None:
        yield None
        return
    loop = asyncio.get_running_loop()
    token = token_for(address, settings.web_token)
    config = WebConfig(address.host, address.port, settings.web_rate_hz, token)
    title = f"{settings.aircraft} {settings.scenario if settings.source != 'xplane' else ''}"
    stats = WebStats()
    session = LiveSession(
        feed,
        layout,
        aircraft,
        settings.web_rate_hz,
        title.strip(),
        loop.time,
        lambda: asdict(stats),
    )
    server = WebServer(config, session, stats)
    try:
        await server.__aenter__()
    except OSError as exc:
        log.warning("web.unavailable", web=settings.web, error=str(exc))
        print(f"web view: not started ({exc})", file=out, flush=True)
        yield None
        return
    print(f"web view: {server.url}", file=out, flush=True)
    task = asyncio.create_task(session.run(), name="web")
    task.add_done_callback(_log_crash)
    try:
        yield server
    finally:
        task.cancel()
        await server.__aexit__()


def _log_crash(task: asyncio.Task[None]) -> None:
    if not task.cancelled() and task.exception() is not None:
        log.error("web.failed", error=repr(task.exception()))
