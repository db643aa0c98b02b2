"""The web server in this loop over real sockets: what it serves, whom it refuses, and that
no browser (slow, silent, hostile or too many) delays the loop or gets a backlog."""

from __future__ import annotations

import asyncio
import contextlib
import json
import re
import socket
from collections.abc import AsyncIterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import aiohttp
import pytest
from webticks import flight, record

from tactile_hil.config.aircraft import AircraftConfig, load_aircraft
from tactile_hil.logic.layout import load_layout
from tactile_hil.model import Telemetry, TickRecord
from tactile_hil.web.live import LiveSession
from tactile_hil.web.playback import RecordingSession
from tactile_hil.web.recording import load_recording
from tactile_hil.web.server import WebConfig, WebServer, WebStats

TICKS = flight(seconds=12.0)
TOKEN = "t0k3n-for-the-tests-only"
CLOSED = (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED)


class Feed:
    """Stands where the daemon's slots stand: the newest tick, put at 50 Hz by ``fly``."""

    def __init__(self, period_s: float) -> None:
        self.version = 0
        self.rec: TickRecord | None = None
        self.period_s = period_s

    def newest(self) -> tuple[int, TickRecord | None, Telemetry | None]:
        return self.version, self.rec, None

    def status(self) -> dict[str, Any]:
        return {"sim": {"source": "jsbsim", "states": self.version, "fresh": True}}

    async def fly(self) -> None:
        for rec in TICKS * 100:
            self.version += 1
            self.rec = rec
            await asyncio.sleep(self.period_s)


@contextlib.asynccontextmanager
async def live(
    rate_hz: float = 50.0, flown: list[AircraftConfig] | None = None, **config: Any
) -> AsyncIterator[tuple[WebServer, Feed]]:
    """A live view at ``rate_hz`` of a feed with a new tick as often (50 Hz: the daemon's);
    the profile flown is the last of ``flown`` (c172p)."""
    loop = asyncio.get_running_loop()
    feed, stats = Feed(1.0 / rate_hz), WebStats()
    profiles = flown or [load_aircraft("c172p")]
    session = LiveSession(
        feed, load_layout(), lambda: profiles[-1], rate_hz, "test", loop.time, lambda: asdict(stats)
    )
    server = WebServer(WebConfig("127.0.0.1", 0, rate_hz, **config), session, stats)
    tasks = [asyncio.create_task(feed.fly()), asyncio.create_task(session.run())]
    try:
        async with server:
            yield server, feed
    finally:
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)


def _base(server: WebServer) -> str:
    return f"http://127.0.0.1:{server.port}"


async def _messages(ws: aiohttp.ClientWebSocketResponse, n: int) -> list[dict[str, Any]]:
    out = []
    async with asyncio.timeout(5.0):
        while len(out) < n:
            out.append(json.loads(await ws.receive_str()))
    return out


async def test_the_page_and_its_code_come_from_the_package_and_nothing_from_elsewhere() -> None:
    async with live() as (server, _), aiohttp.ClientSession() as http:
        page = await (await http.get(_base(server) + "/")).text()
        links = re.findall(r'(?:src|href)="([^"]+)"', page)
        assert links and all(x.startswith(("static/", "data:")) for x in links)
        for name in ("app.js", "style.css"):
            resp = await http.get(f"{_base(server)}/static/{name}")
            body = await resp.text()
            assert resp.status == 200 and len(body) > 500
            # the SVG namespace is a name, not a fetch; nothing else names a host
            assert re.findall(r"https?://", body.replace("http://www.w3.org/2000/svg", "")) == []
        assert (await http.get(_base(server) + "/static/../server.py")).status == 404
        assert (await http.post(_base(server) + "/", data=b"x")).status == 405


async def test_a_socket_gets_hello_history_then_the_newest_ticks_and_health() -> None:
    async with live() as (server, feed), aiohttp.ClientSession() as http:
        await asyncio.sleep(0.3)  # some history first
        async with http.ws_connect(_base(server) + "/ws") as ws:
            first = await _messages(ws, 2)
            assert first[0]["k"] == "hello" and len(first[0]["tactors"]) == 16
            assert first[0]["vn"]["n_max_g"] and first[0]["mode"] == "live"
            assert first[1]["k"] == "hist" and first[1]["rows"]
            more = await _messages(ws, 30)
            ticks = [m for m in more if m["k"] == "tick"]
            assert {m["k"] for m in more} == {"tick", "health"}
            versions = [m["v"] for m in ticks]
            assert versions == sorted(set(versions)) and len(ticks) > 20  # each tick once
            assert versions[-1] >= feed.version - 3  # the newest, not a backlog
            health = next(m for m in more if m["k"] == "health")
            assert health["web"]["clients"] == 1 and health["sim"]["source"] == "jsbsim"
        assert server.stats.messages_sent >= 32


async def test_a_token_is_required_when_set_and_a_wrong_one_is_refused_and_counted() -> None:
    async with live(token=TOKEN) as (server, _), aiohttp.ClientSession() as http:
        assert (await http.get(_base(server) + "/")).status == 401
        assert (await http.get(_base(server) + "/?token=wrong")).status == 401
        with pytest.raises(aiohttp.WSServerHandshakeError) as err:
            await http.ws_connect(_base(server) + "/ws?token=" + TOKEN[:-1])
        assert err.value.status == 401
        assert server.stats.refused_token == 3
        assert (await http.get(f"{_base(server)}/?token={TOKEN}")).status == 200
        async with http.ws_connect(f"{_base(server)}/ws?token={TOKEN}") as ws:
            assert (await _messages(ws, 1))[0]["k"] == "hello"
        assert server.url.endswith(f"/?token={TOKEN}")


async def test_a_foreign_host_or_origin_is_refused_and_counted() -> None:
    async with live() as (server, _), aiohttp.ClientSession() as http:
        resp = await http.get(_base(server) + "/", headers={"Host": f"evil.example:{server.port}"})
        assert resp.status == 421  # DNS rebinding: a name that points here is not loopback
        with pytest.raises(aiohttp.WSServerHandshakeError) as err:
            await http.ws_connect(_base(server) + "/ws", origin="http://evil.example")
        assert err.value.status == 403  # another site's page opening our socket
        assert server.stats.refused_host == 2
        async with http.ws_connect(_base(server) + "/ws", origin=_base(server)) as ws:
            assert (await _messages(ws, 1))[0]["k"] == "hello"


async def test_a_flood_of_sockets_is_refused_beyond_the_limit_and_the_rest_flows() -> None:
    async with live(max_clients=8) as (server, feed), aiohttp.ClientSession() as http:
        open_ = [await http.ws_connect(_base(server) + "/ws") for _ in range(8)]
        refused = 0
        for _ in range(40):
            try:
                extra = await http.ws_connect(_base(server) + "/ws")
            except aiohttp.WSServerHandshakeError as exc:
                refused += exc.status == 503
            else:
                await extra.close()
        assert refused == 40 and server.stats.refused_full == 40
        before = feed.version
        msgs = await _messages(open_[0], 25)
        assert max(m.get("v", 0) for m in msgs) > before  # still fed, with new ticks
        for ws in open_:
            await ws.close()


@pytest.mark.parametrize(
    "send",
    [
        lambda ws: ws.send_str("hello"),
        lambda ws: ws.send_str('{"k":"seek","t":1}'),  # live: read-only, nothing to seek
        lambda ws: ws.send_bytes(b"\x00\xff"),
        lambda ws: ws.send_str("x" * 10_000),  # over the size limit
    ],
)
async def test_a_message_to_the_live_view_is_refused_and_counted(send: Any) -> None:
    async with live() as (server, _), aiohttp.ClientSession() as http:
        async with http.ws_connect(_base(server) + "/ws") as ws:
            await _messages(ws, 2)
            await send(ws)
            async with asyncio.timeout(5.0):
                while (await ws.receive()).type not in (
                    aiohttp.WSMsgType.CLOSE,
                    aiohttp.WSMsgType.CLOSED,
                ):
                    pass
            assert ws.close_code in (1008, 1009)
        assert server.stats.bad_messages == 1
        async with http.ws_connect(_base(server) + "/ws") as ws:  # the server serves on
            assert (await _messages(ws, 1))[0]["k"] == "hello"


def _silent_socket(port: int) -> socket.socket:
    """A WebSocket client that completes the handshake and then never reads."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
    sock.connect(("127.0.0.1", port))
    sock.sendall(
        f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
        "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
        "Sec-WebSocket-Version: 13\r\n\r\n".encode()
    )
    return sock


async def test_a_silent_browser_is_dropped_to_then_closed_and_the_loop_runs_on() -> None:
    # 200 Hz: the buffers before a send waits (kernel and aiohttp, ~100 kB) fill in a
    # second or two instead of the five 20 Hz would take.
    async with live(rate_hz=200.0, stall_s=1.0) as (server, _), aiohttp.ClientSession() as http:
        silent = [_silent_socket(server.port) for _ in range(3)]
        loop = asyncio.get_running_loop()
        worst = 0.0
        async with http.ws_connect(_base(server) + "/ws") as ws:  # a good one beside them
            deadline = loop.time() + 30.0
            while server.stats.stalled < 3 and loop.time() < deadline:
                before = loop.time()
                await asyncio.sleep(0.01)
                worst = max(worst, loop.time() - before - 0.01)
            msgs = await _messages(ws, 10)
        for sock in silent:
            sock.close()
        assert server.stats.stalled == 3, asdict(server.stats)
        assert server.stats.dropped > 0  # replaced while their sends were stuck
        assert any(m["k"] == "tick" for m in msgs)  # the good one was fed throughout
        assert worst < 0.25  # nothing waited on them (generous for a loaded machine)


async def test_a_recording_serves_seek_play_and_pause_per_browser(tmp_path: Path) -> None:
    recording = load_recording(record(tmp_path / "run.sqlite", TICKS))
    loop = asyncio.get_running_loop()
    session = RecordingSession(recording, load_layout(), 50.0, loop.time)
    server = WebServer(WebConfig("127.0.0.1", 0, 50.0), session)
    async with server, aiohttp.ClientSession() as http:
        async with http.ws_connect(_base(server) + "/ws") as ws:
            hello, hist = await _messages(ws, 2)
            assert hello["mode"] == "recording" and hello["timeline"]["t1"] == recording.t_s[-1]
            assert hist["k"] == "hist"
            await _messages(ws, 3)  # tick, health, player at the start
            await ws.send_str(json.dumps({"k": "seek", "t": 6.0}))
            msgs = await _messages(ws, 4)  # hist, then tick, health, player
            tick = next(m for m in msgs if m["k"] == "tick")
            i = recording.index_at(6.0)
            assert tick["v"] == i + 1
            assert tick["hz"] == [round(c.frequency_hz) for c in TICKS[i].frame.tactors]
            await ws.send_str(json.dumps({"k": "play", "speed": 16}))
            started = loop.time()
            position = 6.0
            while position < 9.0:  # 3 s of recording at 16x: about 0.2 s
                (msg,) = await _messages(ws, 1)
                position = msg["t"] if msg["k"] == "player" else position
            assert 0.1 < loop.time() - started < 2.0
            await ws.send_str(json.dumps({"k": "pause"}))
            await ws.send_str(json.dumps({"k": "set", "tcu": "off"}))
            async with asyncio.timeout(5.0):
                while (await ws.receive()).type not in (
                    aiohttp.WSMsgType.CLOSE,
                    aiohttp.WSMsgType.CLOSED,
                ):
                    pass
            assert ws.close_code == 1008
        assert server.stats.bad_messages == 1


async def test_a_new_profile_sends_a_new_hello_with_its_vn_diagram() -> None:
    flown = [load_aircraft("c172p")]
    async with (
        live(flown=flown) as (server, _),
        aiohttp.ClientSession() as http,
        http.ws_connect(_base(server) + "/ws") as ws,
    ):
        first = (await _messages(ws, 1))[0]
        assert first["k"] == "hello" and first["vn"]["ias_kt"][-1] == 158.0  # V_NE
        flown.append(load_aircraft("f16"))  # the pilot loaded another aircraft
        async with asyncio.timeout(5.0):
            while (msg := json.loads(await ws.receive_str()))["k"] != "hello":
                pass
    assert msg["vn"]["ias_kt"][-1] == 800.0 and max(msg["vn"]["n_max_g"]) == 9.0
