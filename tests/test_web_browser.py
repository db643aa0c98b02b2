"""The web view in a real browser (headless Debian chromium) on a real daemon that flies the
paper's manoeuvre with the fake-TCU process; then ``tactile-hil view`` on its recording.

What the page shows is checked against what the fake TCU says it applied (its log), not
against the daemon's own view of itself.
"""

from __future__ import annotations

import json
import math
import os
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from io import BytesIO
from pathlib import Path
from typing import Any

import aiohttp
import matplotlib.image
import numpy as np
import pytest
from selenium.webdriver.remote.webdriver import WebDriver

from tactile_hil.record.reader import RunReader
from tactile_hil.web.browser import active_set, headless_chromium, read_url, torso, wait_for
from tactile_hil.web.server import WebConfig

TOKEN = "browser-test-token-0123456789"
ARTIFACTS = Path(__file__).resolve().parents[1] / "build" / "test-artifacts"
MATCH_WINDOW_S = 0.2
SILENT = 3  # browsers that stop reading
# The first seconds of the flight are left out of the comparison with and without the
# silent browsers: chromium and the page tests start beside them, and on a machine loaded
# beyond its cores that start-up alone lapses the display (with a CPU hog on one core: tick
# gaps of 108-164 ms and 3 lapses, all 2-5 s after arming). The silent browsers hang on
# for about 40 s; their sends get stuck only once the kernel's send buffer is full.
SETTLE_S = 10.0
# A send stuck this long closes its client (the daemon runs with the default).
STALL_S = WebConfig("127.0.0.1", 0).stall_s
# Of the page's samples, this many may miss MATCH_WINDOW_S: at load averages of 20-37 on
# the 2-core test machine up to 7 % did in the runs inspected (the device behind the page).
LATE_FRACTION = 0.10


class DeviceLog:
    """Follows the fake TCU's JSON-lines log; stamps each line with when it was read."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.lines: list[tuple[float, dict[str, Any]]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._follow, daemon=True)
        self._thread.start()

    def _follow(self) -> None:
        while not self.path.exists() and not self._stop.is_set():
            time.sleep(0.01)
        with self.path.open() as f:
            buf = ""
            while not self._stop.is_set():
                chunk = f.readline()
                if not chunk:
                    time.sleep(0.003)
                    continue
                buf += chunk
                if buf.endswith("\n"):
                    self.lines.append((time.monotonic(), json.loads(buf)))
                    buf = ""

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5)

    def applied(self) -> list[tuple[float, frozenset[int]]]:
        """(when, tactors on) for every command the device applied (armed or not: a trip
        under load must not hide what it was sent). When is on the device's clock, moved
        onto this process's by the smallest offset seen: a line read late (this process
        busy) does not count as applied late."""
        lines = list(self.lines)
        offset = min(t - e["device_ms"] / 1000.0 for t, e in lines)
        return [
            (e["device_ms"] / 1000.0 + offset,
             frozenset(i + 1 for i in range(16) if e["freq_hz"][i] > 0 and e["on_ms"][i] > 0))
            for _, e in lines
            if e["event"] == "cmd"
        ]  # fmt: skip


class Flight:
    def __init__(self, tmp: Path) -> None:
        # Kept: each test gets other private folders, and status must find this daemon.
        self.env = env = dict(os.environ, TACTILE_HIL_FAKE_TCU_LOG=str(tmp / "tcu.jsonl"))
        self.runs = tmp / "runs"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tactile_hil.cli", "run", "--speed", "1", "--live", "off",
             "--web", "127.0.0.1:0", "--web-token", TOKEN, "--record-dir", str(self.runs)],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        assert self.proc.stdout is not None
        self.url = read_url(iter(self.proc.stdout.readline, ""))
        self.port = int(self.url.split(":")[2].split("/")[0])
        self.log = DeviceLog(tmp / "tcu.jsonl")

    def status(self) -> dict[str, Any]:
        out = subprocess.run(
            [sys.executable, "-m", "tactile_hil.cli", "status", "--json"],
            capture_output=True, text=True, timeout=30, env=self.env,
        )  # fmt: skip
        result: dict[str, Any] = json.loads(out.stdout)
        return result

    def finish(self) -> str:
        out, err = self.proc.communicate(timeout=300)
        assert self.proc.returncode == 0, err[-2000:]
        self.log.stop()
        return out


@pytest.fixture(scope="module")
def browser() -> Iterator[WebDriver]:
    with headless_chromium() as driver:
        yield driver


@pytest.fixture(scope="module")
def flight(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Flight]:
    f = Flight(tmp_path_factory.mktemp("web-flight"))
    yield f
    if f.proc.poll() is None:
        f.proc.kill()
        f.proc.wait()
    f.log.stop()


@pytest.fixture(scope="module")
def silent(flight: Flight) -> Iterator[float]:
    """Browsers that open the socket and then never read, from the start of the flight;
    gives the time they connected."""
    socks = []
    for _ in range(SILENT):
        sock = socket.socket()
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 2048)
        sock.connect(("127.0.0.1", flight.port))
        sock.sendall(
            f"GET /ws?token={TOKEN} HTTP/1.1\r\nHost: 127.0.0.1:{flight.port}\r\n"
            "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n".encode()
        )
        socks.append(sock)
    yield time.monotonic()
    for sock in socks:
        sock.close()


def test_the_page_loads_with_the_16_tactors_of_the_layout(
    flight: Flight, silent: float, browser: WebDriver
) -> None:
    browser.get(flight.url)
    wait_for(browser, "return window.thv.tick !== null")
    shown = torso(browser)
    assert [t.number for t in shown] == list(range(1, 17))
    names = {t.number: t.name for t in shown}
    assert names[1] == "VAT1" and names[9] == "LST1" and names[16] == "RST8"

    # Unrolled around the body: left side, abdomen, right side, back; row 4 above row 1.
    def x(n: int) -> float:
        return shown[n - 1].x_px

    assert x(9) < x(1) < x(13) < x(5)
    assert shown[3].y_px < shown[0].y_px  # VAT4 above VAT1
    assert "tactile-hil" in browser.title


async def _abuse(port: int) -> dict[str, int]:
    """Wrong tokens, malformed messages, a flood of sockets and requests; what was refused."""
    base = f"http://127.0.0.1:{port}"
    counts = {"wrong_token": 0, "bad": 0, "full": 0}
    async with aiohttp.ClientSession() as http:
        for token in ("", "wrong", TOKEN[:-1]):
            resp = await http.get(f"{base}/?token={token}")
            counts["wrong_token"] += resp.status == 401
        for send in ("not json", '{"k":"seek","t":5}', b"\x00\x01", "x" * 10_000):
            async with http.ws_connect(f"{base}/ws?token={TOKEN}") as ws:
                await (ws.send_bytes(send) if isinstance(send, bytes) else ws.send_str(send))
                async for _ in ws:
                    pass
                counts["bad"] += ws.close_code in (1008, 1009)
        held = []
        for _ in range(40):
            try:
                held.append(await http.ws_connect(f"{base}/ws?token={TOKEN}"))
            except aiohttp.WSServerHandshakeError as exc:
                counts["full"] += exc.status == 503
        for _ in range(200):  # page requests beside them
            await (await http.get(f"{base}/static/app.js")).read()
        for ws in held:
            await ws.close()
    return counts


def test_bad_input_a_flood_and_wrong_tokens_are_refused_counted_and_harmless(
    flight: Flight, browser: WebDriver
) -> None:
    import asyncio

    before = flight.status()
    counts = asyncio.run(_abuse(flight.port))
    assert counts["wrong_token"] == 3 and counts["bad"] == 4
    status = flight.status()
    web = status["web"]["stats"]
    assert web["refused_token"] >= 3 and web["bad_messages"] == 4
    # 8 at most: the browser, the silent one (until it is closed) and the flood's first
    assert counts["full"] >= 40 - 8 and web["refused_full"] == counts["full"]
    assert status["logic"]["ticks"] > before["logic"]["ticks"]
    # the link stayed connected (a loaded machine may make telemetry late: "stale"); the
    # device's own log says whether the display ever lapsed (the next test)
    reconnects = status["link"]["stats"]["reconnects"]
    assert status["link"]["state"] != "down" and reconnects == before["link"]["stats"]["reconnects"]
    v = browser.execute_script("return window.thv.tick.v")
    wait_for(browser, f"return window.thv.tick.v > {v}", 5.0)  # the page is still fed


def test_the_tactors_lit_on_the_page_match_what_the_tcu_applied_within_200_ms(
    flight: Flight, browser: WebDriver
) -> None:
    samples: list[tuple[float, float, frozenset[int]]] = []
    wait_for(browser, "return window.thv.tick.c[0] > 28", 60.0)  # the pull-up at 33 s
    end = time.monotonic() + 14.0
    while time.monotonic() < end:
        before = time.monotonic()
        shown = active_set(browser)
        samples.append((before, time.monotonic(), shown))
        time.sleep(0.05)
    time.sleep(MATCH_WINDOW_S + 0.1)  # the device's lines for the last samples
    applied = flight.log.applied()
    assert len(applied) > 100
    late = [(round(t0, 2), sorted(shown), lag) for t0, t1, shown in samples
            if (lag := _lag(applied, t0, t1, shown)) > MATCH_WINDOW_S]  # fmt: skip
    # Nearly every state the page showed, the device had within 200 ms. On a machine loaded
    # far beyond its cores (the shared one runs 8 suites on 2 cores) the fake TCU itself
    # falls behind at times (its telemetry then goes stale too), and the link, which always
    # sends the newest frame, may skip one that lived a tick: no page can match those.
    assert len(late) <= LATE_FRACTION * len(samples), late
    assert len({s for _, _, s in samples}) >= 3  # the display changed while we watched


def _lag(
    applied: list[tuple[float, frozenset[int]]], t0: float, t1: float, shown: frozenset[int]
) -> float:
    """How far (s) the page's state, sampled in [t0, t1], is from a moment the device had it."""
    lags = []
    for i, (t, state) in enumerate(applied):
        if state != shown:
            continue
        until = applied[i + 1][0] if i + 1 < len(applied) else math.inf  # held till then
        lags.append(max(t - t1, t0 - until, 0.0))
    return min(lags, default=math.inf)


def _saturation(png: bytes, x: float, y: float) -> float:
    """max - min of the mean colour of a 5x5 patch at (x, y), 0..255."""
    img = matplotlib.image.imread(BytesIO(png), format="png")[..., :3] * 255.0
    patch = img[int(y) - 2 : int(y) + 3, int(x) - 2 : int(x) + 3].reshape(-1, 3).mean(axis=0)
    return float(patch.max() - patch.min())


def test_a_screenshot_of_the_torso_shows_the_lit_tactors(
    flight: Flight, browser: WebDriver
) -> None:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    element = browser.find_element("id", "torso")
    for _ in range(30):  # the display may change between the screenshot and the DOM read
        before = torso(browser)
        png = element.screenshot_as_png
        if [t.active for t in torso(browser)] == [t.active for t in before]:
            break
    else:
        pytest.fail("the torso never held still for one screenshot")
    (ARTIFACTS / "web-torso.png").write_bytes(png)
    browser.save_screenshot(str(ARTIFACTS / "web-view.png"))
    origin = element.rect
    on = [t for t in before if t.active]
    off = [t for t in before if not t.active]
    assert on and off
    for t in before:
        sat = _saturation(png, t.x_px - origin["x"], t.y_px - origin["y"])
        # lit or in its off-period, an active tactor has its frequency's colour; off is grey
        assert (sat > 40) if t.active else (sat < 20), (t.name, t.active, sat)


def test_a_browser_that_stops_reading_does_not_change_the_tick_timing(
    flight: Flight, silent: float
) -> None:
    deadline = time.monotonic() + 90
    while flight.status()["web"]["stats"]["stalled"] < SILENT:
        assert time.monotonic() < deadline, "the silent browsers were never closed"
        time.sleep(0.5)
    closed = time.monotonic()
    out = flight.finish()
    assert "run ended (scenario finished)" in out
    end = time.monotonic()
    armed = next(t for t, e in flight.log.lines if e["event"] == "armed")
    lost = [t for t, e in flight.log.lines if e["event"] == "display_lost" and t > armed]
    # While they hung on (A, after the flight's start-up: SETTLE_S) the display lapsed no
    # more often than after they were gone (B): on a quiet machine both are 0; a machine
    # loaded beyond its cores lapses without any browser (the fake TCU starves), so B is the
    # measure of that, give or take the one lapse such a machine can add by chance.
    start = max(silent, armed) + SETTLE_S
    assert closed - start > STALL_S, ("A must hold a stuck send", closed - start)
    with_them = sum(start <= t < closed for t in lost)
    rate_without = sum(t >= closed for t in lost) / (end - closed)
    assert with_them <= 2 * rate_without * (closed - start) + 1, (
        with_them,
        rate_without,
        closed - start,
    )
    # And the daemon's ticks (its recording, wall clock) never waited on them: a send awaited
    # in the loop would hold it for the 5 s stall limit; a loaded machine delays ticks by
    # well under a second, with or without browsers.
    (run,) = flight.runs.glob("*.sqlite")
    with RunReader.open(run) as reader:
        wall_s = reader.columns("tick", ["wall_s"])["wall_s"] - (time.time() - time.monotonic())
    gap_s, at_s = np.diff(wall_s), wall_s[1:]
    gaps_with = gap_s[(at_s >= start) & (at_s < closed)]
    gaps_without = gap_s[at_s >= closed]
    assert gaps_with.max() <= max(2 * gaps_without.max(), 1.0), (
        gaps_with.max(),
        gaps_without.max(),
    )


@pytest.fixture(scope="module")
def viewer(flight: Flight) -> Iterator[tuple[str, Path]]:
    if flight.proc.poll() is None:
        flight.finish()
    (run,) = flight.runs.glob("*.sqlite")
    proc = subprocess.Popen(
        [sys.executable, "-m", "tactile_hil.cli", "view", str(run), "--web", "127.0.0.1:0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    try:
        yield read_url(iter(proc.stdout.readline, "")), run
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def _scrub(browser: WebDriver, t_s: float) -> None:
    browser.execute_script(
        "const s = document.getElementById('scrub'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input'));",
        t_s,
    )


def test_view_scrubs_to_a_time_and_shows_that_ticks_tactors(
    viewer: tuple[str, Path], browser: WebDriver
) -> None:
    url, run = viewer
    browser.get(url)
    wait_for(browser, "return window.thv.tick !== null && window.thv.hello.mode === 'recording'")
    with RunReader.open(run) as reader:
        t_s = reader.columns("tick", ["t_s"])["t_s"]
        tactor = reader.columns("tactor")
        marks = len(reader.events()) > 0
    assert marks
    for target in (40.0, 75.0, 12.5):  # the climb, the turn, level flight
        _scrub(browser, target)
        i = int(np.searchsorted(t_s, target, side="right")) - 1
        wait_for(browser, f"return window.thv.tick.v === {i + 1}", 10.0)
        expected = [round(float(tactor[f"t{k}_hz"][i])) for k in range(1, 17)]
        shown = {t.number: t.hz for t in torso(browser)}
        assert [shown[k] for k in range(1, 17)] == expected, target
        on = {k for k in range(1, 17) if expected[k - 1] > 0 and tactor[f"t{k}_on_ms"][i] > 0}
        assert active_set(browser) == on
    assert browser.execute_script("return window.thv.hello.timeline.marks.length") > 0


def test_view_plays_at_16x_and_pauses(viewer: tuple[str, Path], browser: WebDriver) -> None:
    url, _ = viewer
    browser.get(url)
    wait_for(browser, "return window.thv.player !== null")
    _scrub(browser, 10.0)
    wait_for(browser, "return Math.abs(window.thv.player.t - 10) < 0.01", 10.0)
    browser.find_element("css selector", "#speeds button[data-speed='16']").click()
    browser.find_element("id", "play").click()
    wait_for(browser, "return window.thv.player.playing && window.thv.player.t > 20", 10.0)
    browser.find_element("id", "play").click()
    wait_for(browser, "return !window.thv.player.playing", 5.0)
    t = browser.execute_script("return window.thv.player.t")
    time.sleep(0.5)
    assert browser.execute_script("return window.thv.player.t") == t  # paused: it stays
