"""The X-Plane source and visual link over real loopback UDP, against the fake X-Plane
running as its own process (python -m tactile_hil.sim.xplane.fake, flying JSBSim)."""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
import sys
from collections.abc import AsyncIterator, Awaitable, Callable
from pathlib import Path

import pytest
from waiting import until

from tactile_hil.model import AircraftState, Quality
from tactile_hil.sim.xplane.codec import encode_dref, encode_rref_reply
from tactile_hil.sim.xplane.flight import XPlaneFlight
from tactile_hil.sim.xplane.link import XPlaneConfig
from tactile_hil.sim.xplane.visual import XPlaneVisual

TTL_S = 0.3  # the daemon's default sim_stale_s
WAIT_S = 10.0  # upper bound for anything to happen; a bound to fail on, not a timing
CORE = ("lat_deg", "lon_deg", "alt_msl_m", "ias_kt", "pitch_deg", "roll_deg", "nz_g")


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Fake:
    """One fake X-Plane process."""

    def __init__(
        self, proc: asyncio.subprocess.Process, port: int, send_port: int, log: Path
    ) -> None:
        self.proc = proc
        self.port = port
        self.send_port = send_port  # where its replies and DATA come from
        self.log = log

    def entries(self, kind: str | None = None) -> list[dict[str, object]]:
        if not self.log.exists():
            return []
        rows = [json.loads(line) for line in self.log.read_text().splitlines() if line]
        return [r for r in rows if kind is None or r["kind"] == kind]

    async def stop(self, kill: bool = False) -> None:
        if self.proc.returncode is None:
            self.proc.kill() if kill else self.proc.terminate()
        await self.proc.wait()


StartFake = Callable[..., Awaitable[Fake]]


@pytest.fixture
async def start_fake(tmp_path: Path) -> AsyncIterator[StartFake]:
    fakes: list[Fake] = []

    async def start(*args: str, port: int = 0, beacon_port: int | None = None) -> Fake:
        log = tmp_path / f"fake{len(fakes)}.jsonl"
        beacon = ["--no-beacon"]
        if beacon_port:
            beacon = ["--beacon-port", str(beacon_port), "--beacon-interval", "0.2"]
        proc = await asyncio.create_subprocess_exec(
            sys.executable,
            "-m",
            "tactile_hil.sim.xplane.fake",
            "--port",
            str(port),
            "--log",
            str(log),
            *beacon,
            *args,
            stdout=asyncio.subprocess.PIPE,
        )
        assert proc.stdout is not None
        ready = json.loads(await asyncio.wait_for(proc.stdout.readline(), WAIT_S))
        fake = Fake(proc, int(ready["port"]), int(ready["send_port"]), log)
        fakes.append(fake)
        return fake

    yield start
    for fake in fakes:
        await fake.stop()


@contextlib.asynccontextmanager
async def running(coro: Awaitable[None]) -> AsyncIterator[None]:
    task = asyncio.ensure_future(coro)
    try:
        yield
    finally:
        task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await task


def assert_sane_c172_cruise(s: AircraftState) -> None:
    """The fake flies JSBSim's c172p from 47 N 122 W, 1500 m, 100 kt (config/aircraft)."""
    assert s.lat_deg == pytest.approx(47.0, abs=0.05)
    assert s.lon_deg == pytest.approx(-122.0, abs=0.05)
    assert s.alt_msl_m == pytest.approx(1500, abs=30)
    assert s.ias_kt == pytest.approx(100, abs=5)
    assert s.tas_kt > s.ias_kt  # thinner air at 1500 m
    assert s.nz_g == pytest.approx(1.0, abs=0.1)  # nz = +1 in level flight
    assert abs(s.pitch_deg) < 5 and abs(s.roll_deg) < 5
    assert s.v_north_mps == pytest.approx(55, abs=5)  # heading north at ~107 kt TAS
    assert abs(s.v_down_mps) < 2


async def test_rref_mode_xp12_with_a_dropped_dataref(start_fake: StartFake) -> None:
    fake = await start_fake("--version", "12", "--drop-dataref", "sim/flightmodel/position/y_agl")
    loop = asyncio.get_running_loop()
    states: list[AircraftState] = []
    source = XPlaneFlight(XPlaneConfig(host="127.0.0.1", port=fake.port), clock=loop.time)
    async with running(source.run(states.append)):
        await until(lambda: len(states) >= 20)
        s = states[-1]
        now = loop.time()
    assert_sane_c172_cruise(s)
    assert source.stats.xplane_version == 121400 and source.vmap.xplane_major == 12
    assert all(s.quality(name, now, TTL_S) is Quality.FRESH for name in CORE)
    assert s.quality("alt_agl_m", now, TTL_S) is Quality.BAD  # never answered
    assert source.stats.codec.dropped == 0 and source.stats.foreign == 0
    await asyncio.sleep(0.2)  # let the fake log the unsubscribes
    requests = fake.entries("RREF")
    subscribed = {r["index"] for r in requests if r["freq_hz"] == 50}
    cancelled = {r["index"] for r in requests if r["freq_hz"] == 0}
    assert len(subscribed) == 17 and subscribed <= cancelled  # unsubscribed on exit


async def test_data_mode_xp11(start_fake: StartFake) -> None:
    data_port = free_udp_port()
    y_agl = "sim/flightmodel/position/y_agl"
    data_to = ["--data-to", f"127.0.0.1:{data_port}", "--dref-plus", y_agl]
    fake = await start_fake("--version", "11", "--send-port", "0", *data_to)
    loop = asyncio.get_running_loop()
    states: list[AircraftState] = []
    cfg = XPlaneConfig(  # a name, resolved once to the address the filter compares
        host="localhost", port=fake.port, mode="data", bind_port=data_port, version="11"
    )
    source = XPlaneFlight(cfg, clock=loop.time)
    async with running(source.run(states.append)):
        await until(lambda: len(states) >= 5)
        s = states[-1]
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as other:
            # A "Dataref Read/Write" row (DREF+, as in capture C) is read in DATA mode too,
            # from X-Plane's send port only: a row from any other port is foreign.
            other.sendto(encode_dref(f"{y_agl}[0]", 456.0, marker=b"+"), ("127.0.0.1", data_port))
            other.sendto(encode_dref(y_agl, 123.0), ("127.0.0.1", fake.port))  # set it
            await until(lambda: any(st.alt_agl_m == 123.0 for st in states))
    assert source.stats.foreign == 1 and not any(st.alt_agl_m == 456.0 for st in states)
    assert source.stats.source == f"127.0.0.1:{fake.send_port}" != source.stats.xplane
    assert_sane_c172_cruise(s)  # altitude arrived in feet, speeds in knots
    assert s.alt_agl_m == pytest.approx(s.alt_msl_m, abs=30)  # the fake's terrain is at 0 m
    assert source.vmap.xplane_major == 11 and source.stats.xplane == f"127.0.0.1:{fake.port}"
    assert fake.entries("RREF") == []  # DATA mode asks X-Plane for nothing


async def test_discovery_by_beacon_picks_the_xp11_map(start_fake: StartFake) -> None:
    beacon_port = free_udp_port()
    fake = await start_fake("--version", "11", beacon_port=beacon_port)
    loop = asyncio.get_running_loop()
    states: list[AircraftState] = []
    source = XPlaneFlight(XPlaneConfig(host=None, beacon_port=beacon_port), clock=loop.time)
    async with running(source.run(states.append)):
        await until(lambda: len(states) >= 5)
    assert source.stats.xplane == f"127.0.0.1:{fake.port}"
    assert source.stats.beacons >= 1 and source.stats.xplane_version == 115501
    assert source.vmap.xplane_major == 11
    assert_sane_c172_cruise(states[-1])


async def test_restart_mid_flight_resumes_by_itself(start_fake: StartFake) -> None:
    port = free_udp_port()
    first = await start_fake("--version", "12", port=port)
    loop = asyncio.get_running_loop()
    states: list[AircraftState] = []
    cfg = XPlaneConfig(host="127.0.0.1", port=port, version="12", silence_s=0.3)
    source = XPlaneFlight(cfg, clock=loop.time)
    async with running(source.run(states.append)):
        await until(lambda: len(states) >= 10)
        await first.stop(kill=True)  # no unsubscribe, no goodbye
        await asyncio.sleep(0.5)
        down_at = loop.time()
        rounds = source.stats.subscribe_rounds
        await start_fake("--version", "12", port=port)
        await until(lambda: states[-1].t_s > down_at)
    assert source.stats.silences >= 1 and source.stats.subscribe_rounds > rounds
    assert_sane_c172_cruise(states[-1])


async def test_silent_stream_goes_old_then_recovers(start_fake: StartFake) -> None:
    fake = await start_fake("--version", "12", "--stall-after", "0.6", "--stall-for", "1.2")
    loop = asyncio.get_running_loop()
    states: list[AircraftState] = []
    source = XPlaneFlight(XPlaneConfig(host="127.0.0.1", port=fake.port), clock=loop.time)
    async with running(source.run(states.append)):
        await until(lambda: len(states) >= 5)
        assert all(states[-1].quality(n, loop.time(), TTL_S) is Quality.FRESH for n in CORE)
        # Wait for the gap, then look 0.5 s further: every field of the newest state is OLD.
        await until(lambda: loop.time() - states[-1].t_s > 0.25)  # 12 missed packets
        stalled_from = states[-1].t_s
        await asyncio.sleep(0.5)
        latest = states[-1]
        now = loop.time()
        assert latest.t_s == stalled_from  # nothing published from stale data
        assert all(latest.quality(n, now, TTL_S) is Quality.OLD for n in CORE)
        await until(lambda: states[-1].t_s > stalled_from + 0.5)
        assert all(states[-1].quality(n, loop.time(), TTL_S) is Quality.FRESH for n in CORE)
    assert source.stats.silences >= 1


async def test_foreign_packets_are_dropped_and_subscriptions_refreshed(
    start_fake: StartFake,
) -> None:
    fake = await start_fake("--version", "12")
    loop = asyncio.get_running_loop()
    states: list[AircraftState] = []
    cfg = XPlaneConfig(host="127.0.0.1", port=fake.port, resubscribe_s=0.2)
    source = XPlaneFlight(cfg, clock=loop.time)
    async with running(source.run(states.append)):
        await until(lambda: len(states) >= 3)
        local = source.link.local_address
        assert local is not None
        lat_index = 1  # the first state field of the map: latitude
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as rogue:
            rogue.bind(("127.0.0.2", 0))  # still this machine, but not the X-Plane in use
            for _ in range(5):
                rogue.sendto(encode_rref_reply([(lat_index, 0.0)]), local)
        await until(lambda: source.stats.foreign >= 5)
        # Subscriptions are sent again every resubscribe_s even while data flows.
        await until(lambda: source.stats.subscribe_rounds >= 3)
    assert all(s.lat_deg == pytest.approx(47.0, abs=0.05) for s in states)
    assert source.stats.silences == 0
    lat_requests = [r for r in fake.entries("RREF") if r["index"] == 1 and r["freq_hz"] == 50]
    assert len(lat_requests) >= 3


async def test_visual_pushes_vehx_with_the_override_and_reads_the_stick(
    start_fake: StartFake,
) -> None:
    fake = await start_fake("--version", "12")
    loop = asyncio.get_running_loop()
    visual = XPlaneVisual(XPlaneConfig(host="127.0.0.1", port=fake.port), clock=loop.time)
    pushed = AircraftState(
        t_s=0.0, lat_deg=47.45, lon_deg=-122.31, alt_msl_m=1234.5, alt_agl_m=1100.0,
        v_north_mps=50.0, v_east_mps=0.0, v_down_mps=0.0, ias_kt=100.0, tas_kt=105.0,
        pitch_deg=4.5, roll_deg=-12.0, heading_true_deg=-90.0,
    )  # fmt: skip
    async with running(visual.run()):
        visual.push(pushed)
        await until(lambda: len(fake.entries("VEHX")) >= 10)
        await until(lambda: visual.latest_pilot_input is not None)
        scripted = visual.latest_pilot_input
        assert scripted is not None and scripted.throttle == pytest.approx(0.74, abs=0.1)
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as cockpit:
            cockpit.sendto(
                encode_dref("sim/joystick/yoke_pitch_ratio", 0.25), ("127.0.0.1", fake.port)
            )
        await until(lambda: getattr(visual.latest_pilot_input, "elevator", 0) == 0.25)
    await asyncio.sleep(0.2)
    vehx = fake.entries("VEHX")
    drefs = [r for r in fake.entries("DREF") if "override" in str(r["dataref"])]
    assert drefs[0]["value"] == 1.0 and drefs[-1]["value"] == 0.0  # set first, cleared on exit
    assert drefs[0]["dataref"] == "sim/operation/override/override_planepath[0]"
    last = vehx[-1]
    assert last["override"] == 1.0 and last["aircraft"] == 0
    assert (last["lat_deg"], last["lon_deg"], last["ele_msl_m"]) == (47.45, -122.31, 1234.5)
    assert last["heading_true_deg"] == 270.0  # sent as 0..360
    assert (last["pitch_deg"], last["roll_deg"]) == (4.5, -12.0)
    assert visual.stats.vehx_sent >= len(vehx) and visual.stats.vehx_skipped == 0
