"""X-Plane link configuration, discovery rules, the daemon's sim sides, the fake's CLI."""

from __future__ import annotations

import asyncio
import json
import socket
import subprocess
import sys
from collections.abc import Callable

import pytest
from pydantic import ValidationError
from test_xplane_loopback import (
    WAIT_S,
    StartFake,
    free_udp_port,
    running,
    start_fake,
)
from waiting import until

from tactile_hil.errors import TransportUnavailable
from tactile_hil.model import AircraftState
from tactile_hil.settings import RunSettings
from tactile_hil.sim.sides import JsbsimXPlaneSide, XPlaneSide, build_sim_side
from tactile_hil.sim.xplane.codec import Beacon, encode_beacon, encode_dref
from tactile_hil.sim.xplane.discovery import is_local_address
from tactile_hil.sim.xplane.link import XPlaneConfig, XPlaneLink

__all__ = ["start_fake"]  # the fixture, shared with the loopback tests


def test_settings_map_to_a_link_config() -> None:
    auto = build_sim_side(RunSettings(source="xplane", xplane_host="auto"))
    assert isinstance(auto, XPlaneSide) and auto.flight.cfg.host is None
    local = build_sim_side(RunSettings(source="xplane", xplane_version="11"))
    assert isinstance(local, XPlaneSide)
    assert (local.flight.cfg.host, local.flight.cfg.bind_host) == ("127.0.0.1", "127.0.0.1")
    assert local.flight.vmap.xplane_major == 11
    remote = build_sim_side(RunSettings(source="xplane", xplane_host="192.0.2.10"))
    assert isinstance(remote, XPlaneSide) and remote.flight.cfg.bind_host == "0.0.0.0"
    assert remote.stats()["foreign"] == 0 and remote.stats()["xplane"] is None


def test_a_remote_host_needs_a_reachable_bind_address() -> None:
    with pytest.raises(ValidationError, match="bind_host"):
        XPlaneConfig(host="192.0.2.10")
    assert XPlaneConfig(host="192.0.2.10", bind_host="0.0.0.0").host == "192.0.2.10"
    with pytest.raises(ValidationError, match="bind_port"):
        XPlaneConfig(host="127.0.0.1", mode="data")


async def send_until(
    sock: socket.socket, pkt: bytes, addr: tuple[str, int], done: Callable[[], bool]
) -> None:
    async with asyncio.timeout(WAIT_S):
        while not done():
            sock.sendto(pkt, addr)
            await asyncio.sleep(0.05)


async def test_a_taken_data_port_is_transport_unavailable() -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind(("127.0.0.1", 0))
        cfg = XPlaneConfig(host="127.0.0.1", mode="data", bind_port=taken.getsockname()[1])
        link = XPlaneLink(cfg, lambda: [], lambda pkt, now: False)
        with pytest.raises(TransportUnavailable, match="cannot bind"):
            await link.run()


def test_local_addresses() -> None:
    assert is_local_address("127.0.0.1") and is_local_address("127.0.0.2")
    assert not is_local_address("203.0.113.7")  # TEST-NET-3: never this machine's


async def test_discovery_ignores_visuals_and_the_xpc_plugin_beacon() -> None:
    beacon_port = free_udp_port()
    link = XPlaneLink(XPlaneConfig(beacon_port=beacon_port), lambda: [], lambda pkt, now: False)
    visual_role = Beacon(1, 2, 1, 121400, 2, 49000, "visual", 49010)
    xpc = bytes.fromhex("4245434E0071BFFC2B0000312E332D72632E310000000000000000")
    async with running(link.run()):
        await link.wait_ready()
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
            s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
            group = ("239.255.1.1", beacon_port)
            # Sent until counted: the beacon socket joins the group just after the link opens.
            await send_until(s, xpc, group, lambda: link.stats.beacon_codec.inconsistent >= 1)
            await send_until(
                s, encode_beacon(visual_role), group, lambda: link.stats.beacons_ignored >= 1
            )
    assert link.target is None  # neither was taken as X-Plane


async def test_jsbsim_xplane_side_flies_with_the_cockpit_controls(start_fake: StartFake) -> None:
    fake = await start_fake("--version", "12")
    settings = RunSettings(
        source="jsbsim+xplane", xplane_host="127.0.0.1", xplane_port=fake.port, speed=1.0
    )
    side = build_sim_side(settings)
    assert isinstance(side, JsbsimXPlaneSide)
    states: list[AircraftState] = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as cockpit:
        # The pilot in X-Plane: idle power, stick slightly forward, wings level.
        for dataref, value in (
            ("sim/cockpit2/engine/actuators/throttle_ratio_all", 0.0),
            ("sim/joystick/yoke_pitch_ratio", -0.125),
            ("sim/joystick/yoke_roll_ratio", 0.0),
            ("sim/joystick/yoke_heading_ratio", 0.0),
        ):
            cockpit.sendto(encode_dref(dataref, value), ("127.0.0.1", fake.port))
        async with running(side.run(states.append)):
            flight = side.jsbsim.flight
            await until(lambda: flight.controls.throttle == 0.0)
            assert flight.controls.elevator == -0.125
            await until(lambda: len(fake.entries("VEHX")) >= 5)
    assert len(states) > 0
    last = fake.entries("VEHX")[-1]
    assert last["override"] == 1.0
    assert last["lat_deg"] == pytest.approx(47.0, abs=0.05)
    assert last["ele_msl_m"] == pytest.approx(1500, abs=50)
    assert side.rate() > 0
    stats = side.stats()
    assert isinstance(stats["vehx_sent"], int) and stats["vehx_sent"] >= 5
    assert stats["link"]["codec"]["decoded"] > 0  # type: ignore[index]


def test_fake_cli_rejects_a_missing_aircraft() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "tactile_hil.sim.xplane.fake", "--port", "0", "--no-beacon",
         "--aircraft", "no-such-aircraft"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2 and "no-such-aircraft" in proc.stderr


async def test_fake_counts_what_it_cannot_decode(start_fake: StartFake) -> None:
    fake = await start_fake("--version", "11")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for pkt in (b"JUNK\0", b"RREF\0short", b"CMND\0sim/operation/pause_toggle"):
            s.sendto(pkt, ("127.0.0.1", fake.port))
    await until(lambda: len(fake.entries("CMND")) == 1)
    await asyncio.sleep(0.05)
    await fake.stop()
    assert fake.proc.stdout is not None
    stopped = json.loads((await fake.proc.stdout.readline()).decode())
    assert stopped == {"event": "stopped", "received": 3, "decoded": 1, "dropped": 2}
    assert fake.entries("CMND")[0]["name"] == "sim/operation/pause_toggle"
