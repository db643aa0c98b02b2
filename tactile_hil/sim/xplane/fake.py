"""A test-harness X-Plane on loopback, speaking the real UDP protocol (``tactile-hil fake-xplane``).

It flies a JSBSim flight (aircraft and scenario as in mode ``jsbsim``) and shows it the
way X-Plane would: a BECN beacon once a second (``--beacon-interval``), RREF replies at
each subscription's rate (capped at its frame rate, like X-Plane's fps cap), DATA rows to
``--data-to`` (with DREF+ rows for ``--dref-plus``). It answers from its receive port,
or from ``--send-port`` as X-Plane does (49001). It accepts DREF, VEHX/VEHS and CMND and
logs everything it receives as JSON lines (``--log``).

What it does not model: X-Plane's own flight model (VEHX is logged, not flown, and
no RREF answer reflects it), RPOS/RADR and X-Plane's other UDP messages,
network faults other than a silent stream (``--stall-after``/``--stall-for``), string
datarefs other than the aircraft's identity (``--identity``, changed every
``--change-after`` seconds from the first subscription), and multiple aircraft.
Datarefs it does not know get no answer at all.
The joystick datarefs answer the scripted pilot's controls unless a DREF set them.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import signal
import socket
import sys
from dataclasses import dataclass
from typing import IO, Any, Protocol

from tactile_hil.model import AircraftState, PilotInput
from tactile_hil.sim.xplane.codec import (
    RREF_MAX_PAIRS,
    Beacon,
    Command,
    DataPacket,
    DecodeStats,
    DrefValue,
    RrefRequest,
    VehicleSet,
    decode_to_xplane,
    encode_beacon,
    encode_data,
    encode_dref,
    encode_rref_reply,
)
from tactile_hil.sim.xplane.identity import DEFAULT_IDENTITY, identity_values
from tactile_hil.sim.xplane.versions import VersionMap, conversions, load_version_map

VERSIONS = {11: 115501, 12: 121400}  # version numbers the beacon and dataref report
NAME = "tactile-hil fake X-Plane"


class Flight(Protocol):
    """What the fake needs of a flight (tactile_hil.sim.jsbsim_flight.JsbsimFlight)."""

    @property
    def sim_time_s(self) -> float: ...
    @property
    def done(self) -> bool: ...
    @property
    def controls(self) -> PilotInput: ...
    def step(self) -> None: ...
    def state(self, now_s: float) -> AircraftState: ...


@dataclass(slots=True)
class _Sub:
    dataref: str
    period_s: float
    next_s: float


class FakeXPlane:
    """One fake X-Plane; times are loop seconds, ``start_s`` when it began serving."""

    def __init__(self, args: argparse.Namespace, flight: Flight, log: IO[str] | None) -> None:
        self.args = args
        self.flight = flight
        self.log = log
        self.vmap: VersionMap = load_version_map(f"xp{args.version}")
        self.version_number = VERSIONS[args.version]
        convs = conversions(self.vmap)
        self._by_dataref = {c.dataref: (c.state_field, c.rref_scale) for c in convs}
        self._data_rows: dict[int, list[tuple[int, str, float]]] = {}
        for c in convs:
            if c.data_group is not None and c.data_slot is not None:
                self._data_rows.setdefault(c.data_group, []).append(
                    (c.data_slot, c.state_field, c.data_scale)
                )
        pilot = self.vmap.pilot_input
        self._pilot = {
            pilot.elevator.dataref: "elevator",
            pilot.aileron.dataref: "aileron",
            pilot.rudder.dataref: "rudder",
            pilot.throttle.dataref: "throttle",
        }
        self.drefs: dict[str, float] = {}  # values clients wrote with DREF
        # The aircraft it names, in turn every --change-after seconds.
        self.identities = [identity_values(spec) for spec in args.identity or [DEFAULT_IDENTITY]]
        self._identity = self.identities[0]
        self._first_sub_s: float | None = None  # the pilot changes aircraft from then on
        self.subs: dict[tuple[tuple[str, int], int], _Sub] = {}
        self.stats = DecodeStats()
        self.received = 0
        self.start_s = 0.0
        self._state: AircraftState | None = None

    # --- receiving ---

    def handle(self, pkt: bytes, addr: tuple[str, int], now_s: float) -> None:
        self.received += 1
        value = decode_to_xplane(pkt, self.stats)
        if value is None:
            return
        entry: dict[str, Any] = {"t_s": round(now_s - self.start_s, 4), "from": list(addr)}
        if isinstance(value, RrefRequest):
            key = (addr, value.index)
            if value.freq_hz == 0:
                self.subs.pop(key, None)
            else:
                self.subs[key] = _Sub(value.dataref, 1.0 / value.freq_hz, now_s)
                self._first_sub_s = now_s if self._first_sub_s is None else self._first_sub_s
            entry |= {"kind": "RREF", "freq_hz": value.freq_hz, "index": value.index}
            entry["dataref"] = value.dataref
        elif isinstance(value, DrefValue):
            self.drefs[value.dataref] = value.value
            entry |= {"kind": "DREF", "dataref": value.dataref, "value": value.value}
        elif isinstance(value, VehicleSet):
            entry |= {"kind": "VEHX" if value.stop_physics else "VEHS", "aircraft": value.aircraft}
            entry |= {"lat_deg": value.lat_deg, "lon_deg": value.lon_deg}
            entry |= {"ele_msl_m": value.ele_msl_m, "heading_true_deg": value.heading_true_deg}
            entry |= {"pitch_deg": value.pitch_deg, "roll_deg": value.roll_deg}
            entry["override"] = self.drefs.get(self.vmap.override_dataref, 0.0)
        elif isinstance(value, Command):
            entry |= {"kind": "CMND", "name": value.name}
        elif isinstance(value, DataPacket):
            entry |= {"kind": "DATA", "rows": {r.index: list(r.values) for r in value.rows}}
        if self.log is not None:
            self.log.write(json.dumps(entry) + "\n")
            self.log.flush()

    # --- sending ---

    def value_of(self, dataref: str) -> float | None:
        """What X-Plane would answer for ``dataref`` now, or None if it is not modelled."""
        if dataref in self.args.drop_dataref:
            return None
        if dataref in self.drefs:
            return self.drefs[dataref]
        if dataref == self.vmap.version_dataref:
            return float(self.version_number)
        if dataref in self._identity:
            return self._identity[dataref]
        state = self._state
        field = self._by_dataref.get(dataref)
        if field is not None and state is not None:
            name, scale = field
            return float(getattr(state, name)) / scale
        axis = self._pilot.get(dataref)
        if axis is not None:
            return float(getattr(self.flight.controls, axis))
        return None

    def rref_replies(self, now_s: float) -> dict[tuple[str, int], list[tuple[int, float]]]:
        """Pairs due now, per client address (X-Plane packs them per client)."""
        out: dict[tuple[str, int], list[tuple[int, float]]] = {}
        for (addr, index), sub in self.subs.items():
            if now_s + 1e-6 < sub.next_s:
                continue
            # Keep the phase, but never burst to catch up after a stall.
            sub.next_s = max(sub.next_s + sub.period_s, now_s)
            value = self.value_of(sub.dataref)
            if value is not None:
                out.setdefault(addr, []).append((index, value))
        return out

    def data_output(self) -> list[bytes]:
        """What Data Output sends now: one DATA packet, then a DREF+ row per dataref
        named by ``--dref-plus`` (none before the first state)."""
        state = self._state
        if state is None:
            return []
        rows = []
        for group, slots in sorted(self._data_rows.items()):
            values: list[float | None] = [None] * 8
            for slot, name, scale in slots:
                values[slot] = float(getattr(state, name)) / scale
            rows.append((group, values))
        out = [encode_data(rows, marker=b"*")]  # X-Plane 11/12 send "DATA*"
        for dataref in self.args.dref_plus:
            value = self.value_of(dataref)
            if value is not None:
                out.append(encode_dref(f"{dataref}[0]", value, marker=b"+"))
        return out

    def beacon(self, port: int) -> bytes:
        return encode_beacon(Beacon(1, 2, 1, self.version_number, 1, port, NAME, 49010))

    def advance(self, now_s: float) -> None:
        """Fly the flight up to wall time ``now_s`` at ``--speed`` (holds once done)."""
        target = (now_s - self.start_s) * self.args.speed
        while not self.flight.done and self.flight.sim_time_s < target:
            self.flight.step()
        self._state = self.flight.state(now_s)
        if self.args.change_after and self._first_sub_s is not None:
            turn = int((now_s - self._first_sub_s) / self.args.change_after)
            self._identity = self.identities[min(turn, len(self.identities) - 1)]

    def stalled(self, now_s: float) -> bool:
        after: float | None = self.args.stall_after
        if after is None:
            return False
        t = now_s - self.start_s
        return after <= t < after + float(self.args.stall_for)


def _identity(spec: str) -> str:
    try:
        identity_values(spec)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc
    return spec


def _address(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    return (host or "127.0.0.1", int(port))


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tactile-hil fake-xplane", description=__doc__.split("\n")[0])
    p.add_argument("--port", type=int, default=49000, help="receive port (0: any free port)")
    p.add_argument("--bind", default="127.0.0.1", help="receive address")
    p.add_argument("--version", type=int, choices=(11, 12), default=12)
    p.add_argument("--aircraft", default="c172p")
    p.add_argument("--scenario", default="paper")
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per second")
    p.add_argument("--frame-rate", type=float, default=100.0, help="frames/s; caps RREF rates")
    p.add_argument("--stall-after", type=float, default=None, help="go silent after S seconds")
    p.add_argument("--stall-for", type=float, default=1.0, help="... for S seconds")
    p.add_argument("--data-to", type=_address, default=None, help="send DATA to HOST:PORT")
    p.add_argument("--data-rate", type=float, default=20.0, help="DATA packets/s (X-Plane: 20)")
    p.add_argument("--beacon-group", default="239.255.1.1")
    p.add_argument("--beacon-port", type=int, default=49707)
    p.add_argument("--beacon-interval", type=float, default=1.0, help="seconds between beacons")
    p.add_argument("--no-beacon", action="store_true")
    p.add_argument("--drop-dataref", action="append", default=[], help="never answer it")
    p.add_argument(
        "--send-port", type=int, default=None,
        help="send replies and DATA from this port (X-Plane: 49001; 0: any; default: --port)",
    )  # fmt: skip
    p.add_argument(
        "--dref-plus", action="append", default=[], metavar="DATAREF",
        help="with --data-to, also send this dataref as a DREF+ row (Dataref Read/Write)",
    )  # fmt: skip
    p.add_argument(
        "--identity", action="append", default=None, type=_identity,
        metavar="ICAO|PATH[|VNE,VS,VSO,VFE,GPOS,GNEG]",
        help="the aircraft it names (acf_ICAO, acf_relative_path, V-speeds); repeat with "
        f"--change-after (default {DEFAULT_IDENTITY})",
    )  # fmt: skip
    p.add_argument(
        "--change-after",
        type=float,
        default=None,
        help="next --identity every S s from the first subscription",
    )
    p.add_argument("--log", default=None, help="append what it receives here, JSON lines")
    return p


def _beacon_sender() -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    # Loopback only, and never beyond this host: a test harness must not announce itself
    # to the network.
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    sock.setblocking(False)
    return sock


class _Protocol(asyncio.DatagramProtocol):
    def __init__(self, fake: FakeXPlane) -> None:
        self.fake = fake

    def datagram_received(self, data: bytes, addr: tuple[str, int]) -> None:
        self.fake.handle(data, addr, asyncio.get_running_loop().time())

    def error_received(self, exc: Exception) -> None:  # a client went away: not ours to fix
        pass


async def serve(args: argparse.Namespace, flight: Flight, log: IO[str] | None) -> None:
    """Serve until cancelled; prints a "ready" JSON line first and a "stopped" one last."""
    loop = asyncio.get_running_loop()
    fake = FakeXPlane(args, flight, log)
    transport, _ = await loop.create_datagram_endpoint(
        lambda: _Protocol(fake), local_addr=(args.bind, args.port)
    )
    port = transport.get_extra_info("sockname")[1]
    sender = transport
    if args.send_port is not None:  # X-Plane sends from a port of its own
        sender, _ = await loop.create_datagram_endpoint(
            asyncio.DatagramProtocol, local_addr=(args.bind, args.send_port)
        )
    send_port = sender.get_extra_info("sockname")[1]
    beacon_sock = None if args.no_beacon else _beacon_sender()
    fake.start_s = loop.time()
    ready = {"event": "ready", "port": port, "send_port": send_port}
    ready["version"] = fake.version_number
    print(json.dumps(ready), flush=True)
    frame_s = 1.0 / args.frame_rate
    next_beacon = next_data = fake.start_s
    try:
        while True:
            now = loop.time()
            fake.advance(now)
            if beacon_sock is not None and now >= next_beacon:
                next_beacon = now + args.beacon_interval
                # No multicast route: discovery then needs a configured host.
                with contextlib.suppress(OSError):
                    beacon_sock.sendto(fake.beacon(port), (args.beacon_group, args.beacon_port))
            if not fake.stalled(now):
                for addr, pairs in fake.rref_replies(now).items():
                    for i in range(0, len(pairs), RREF_MAX_PAIRS):
                        sender.sendto(encode_rref_reply(pairs[i : i + RREF_MAX_PAIRS]), addr)
                if args.data_to is not None and now >= next_data:
                    next_data = now + 1.0 / args.data_rate
                    for pkt in fake.data_output():
                        sender.sendto(pkt, args.data_to)
            await asyncio.sleep(max(0.0, now + frame_s - loop.time()))
    finally:
        transport.close()
        sender.close()
        if beacon_sock is not None:
            beacon_sock.close()
        counts = {"received": fake.received, "decoded": fake.stats.decoded}
        print(json.dumps({"event": "stopped", **counts, "dropped": fake.stats.dropped}), flush=True)


def _flight(args: argparse.Namespace) -> Flight:
    from tactile_hil.config.aircraft import load_aircraft
    from tactile_hil.sim.jsbsim_flight import JsbsimFlight
    from tactile_hil.sim.scenario import load_scenario

    return JsbsimFlight(load_aircraft(args.aircraft), load_scenario(args.scenario))


async def _main(args: argparse.Namespace, log: IO[str] | None) -> None:
    task = asyncio.current_task()
    assert task is not None
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, task.cancel)
    with contextlib.suppress(asyncio.CancelledError):
        await serve(args, _flight(args), log)


def main(argv: list[str] | None = None) -> int:
    """Run the fake X-Plane until SIGTERM/SIGINT. Exit 2 for bad arguments or config."""
    from tactile_hil.errors import ConfigError

    args = parser().parse_args(argv)
    log = open(args.log, "a", encoding="utf-8") if args.log else None  # noqa: SIM115
    try:
        asyncio.run(_main(args, log))
    except ConfigError as exc:
        print(f"fake-xplane: {exc}", file=sys.stderr)
        return 2
    finally:
        if log is not None:
            log.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
