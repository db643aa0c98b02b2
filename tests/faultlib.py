"""Shared helpers of the fault-injection suite (tests/test_faults_*.py).

Everything here drives real processes: the daemon (``tactile-hil run``), the fake TCU
(``python -m tactile_hil.fake_tcu``), the fake X-Plane, and a TCP proxy that damages the
serial stream. Assertions read what the fake TCU *applied* (its ``--log``), the daemon's
control socket (what ``status --json`` prints) and the recording it leaves behind.

Every wait has a deadline, so a broken system fails a test instead of hanging the suite.
"""

from __future__ import annotations

import contextlib
import json
import os
import random
import selectors
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from tactile_hil.errors import TransportUnavailable
from tactile_hil.service.control import ControlError, control_request_sync
from tactile_hil.service.runtime import RuntimePaths, process_alive

T = TypeVar("T")
Event = dict[str, Any]

# The daemon builds JSBSim, the FLC and the link before its control socket answers; on a
# loaded 2-core CI runner that has taken up to ~10 s.
READY_TIMEOUT_S = 40.0
STOP_TIMEOUT_S = 20.0
# The device's watchdog (docs/protocol.md §5): it trips after exactly this much silence,
# measured on the device's own clock, neither sooner nor later.
WATCHDOG_MS = 250


def wait_until(what: str, probe: Callable[[], T | None], timeout_s: float) -> T:
    """Poll ``probe`` every 20 ms until it returns something truthy; AssertionError after."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = probe()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s:.0f} s waiting for {what}")
        time.sleep(0.02)


def read_jsonl(path: Path) -> list[Event]:
    """The complete JSON lines of ``path`` (a line still being written is skipped)."""
    if not path.exists():
        return []
    out: list[Event] = []
    for line in path.read_text().splitlines():
        with contextlib.suppress(json.JSONDecodeError):
            out.append(json.loads(line))
    return out


def kinds(events: list[Event], kind: str) -> list[Event]:
    return [e for e in events if e["event"] == kind]


def _stop_process(proc: subprocess.Popen[str], sig: int = signal.SIGTERM) -> None:
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.kill(proc.pid, signal.SIGCONT)  # a stopped process never handles SIGTERM
            proc.send_signal(sig)
        try:
            proc.wait(STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _end_pid(pid: int) -> None:
    """SIGTERM ``pid`` and wait for it to go; SIGKILL after STOP_TIMEOUT_S."""
    for sig in (signal.SIGCONT, signal.SIGTERM):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, sig)
    deadline = time.monotonic() + STOP_TIMEOUT_S
    while process_alive(pid):
        if time.monotonic() > deadline:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            return
        time.sleep(0.05)


@dataclass
class FakeTcu:
    """One fake-TCU process; ``url`` is what the daemon's ``--tcu`` takes."""

    proc: subprocess.Popen[str]
    url: str
    log: Path
    # time.monotonic() when its address line arrived. Its clock (device_ms) starts a few
    # ms before that line is written, so device_ms_at() reads late by that much.
    ready_s: float
    link: Path | None = None  # the symlink to its pty (``--link``), a /dev/serial/by-id stand-in

    @classmethod
    def start(cls, log: Path, *args: str, link: Path | None = None, tcp: bool = False) -> FakeTcu:
        """Spawn it (``--pty``, or ``--tcp 127.0.0.1:0``) and wait for its address line."""
        wire = ["--tcp", "127.0.0.1:0"] if tcp else ["--pty"]
        if link is not None:
            wire += ["--link", str(link)]
        proc = subprocess.Popen(
            [sys.executable, "-m", "tactile_hil.fake_tcu", *wire, "--log", str(log), *args],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout is not None
        line = proc.stdout.readline().strip()  # the fake prints it within ~1 s of imports
        ready = time.monotonic()
        kind, _, where = line.partition(" ")
        if kind not in ("PTY", "TCP"):
            _stop_process(proc)
            raise AssertionError(f"fake TCU did not start: {line!r}")
        url = str(link) if link is not None else where
        return cls(proc, url if kind == "PTY" else f"socket://{where}", log, ready, link)

    @property
    def port(self) -> int:
        return int(self.url.rpartition(":")[2])

    def device_ms_at(self, monotonic_s: float) -> int:
        """The device's clock at ``time.monotonic()`` value ``monotonic_s`` (within ~ms)."""
        return int((monotonic_s - self.ready_s) * 1000.0)

    def events(self) -> list[Event]:
        return read_jsonl(self.log)

    def kill(self) -> None:
        """``kill -9``: no cleanup, the pty vanishes under the daemon. Its link goes too, as
        udev removes a by-id link with its device: left dangling, it would name a pty number
        that any process on the machine may get next (another checkout's fake TCU has
        answered the daemon on it)."""
        self.proc.kill()
        self.proc.wait()
        if self.link is not None:
            self.link.unlink(missing_ok=True)

    def stop(self) -> None:
        _stop_process(self.proc)


@dataclass
class FakeXPlane:
    """The test-harness X-Plane on loopback (``python -m tactile_hil.sim.xplane.fake``)."""

    proc: subprocess.Popen[str]
    port: int
    started_s: float  # time.monotonic() of its "ready" line: its clock's zero, within ms
    send_port: int  # where its replies come from (its port, or --send-port)

    @classmethod
    def start(cls, *args: str, port: int = 0) -> FakeXPlane:
        """Spawn it on UDP ``port`` (0: any free one) and wait for its "ready" line."""
        cmd = [sys.executable, "-m", "tactile_hil.sim.xplane.fake", "--port", str(port)]
        proc = subprocess.Popen(
            [*cmd, "--no-beacon", *args],
            stdout=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout is not None
        line = proc.stdout.readline()
        started = time.monotonic()
        try:
            ready = json.loads(line)
        except json.JSONDecodeError:
            ready = {}
        if ready.get("event") != "ready":
            _stop_process(proc)
            raise AssertionError(f"fake X-Plane did not start: {line!r}")
        return cls(proc, int(ready["port"]), started, int(ready["send_port"]))

    def stop(self) -> None:
        _stop_process(self.proc)


def free_udp_port() -> int:
    """A UDP port on loopback that nobody had bound a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def cli(
    *args: str, timeout_s: float = 60.0, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """``tactile-hil ARGS`` as a user runs it (start, status, stop); ``env`` is added."""
    return subprocess.run(
        [sys.executable, "-m", "tactile_hil.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        env=None if env is None else {**os.environ, **env},
    )


@dataclass
class Daemon:
    """``tactile-hil run`` in the foreground, as its own process (so it can be signalled)."""

    proc: subprocess.Popen[str]
    record_dir: Path
    stderr: Path
    stdout: Path  # the end-of-run summary

    @classmethod
    def start(cls, tmp: Path, tcu_url: str, *args: str, record_dir: Path | None = None) -> Daemon:
        """Start it against ``tcu_url`` and wait until its control socket answers."""
        record_dir = record_dir or tmp / "runs"
        stderr, stdout = tmp / "daemon.err", tmp / "daemon.out"
        cmd = [sys.executable, "-m", "tactile_hil.cli", "run", "--live", "off"]
        cmd += ["--tcu", tcu_url, "--record-dir", str(record_dir), *args]
        with open(stderr, "w") as err, open(stdout, "w") as out:
            proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        daemon = cls(proc, record_dir, stderr, stdout)
        wait_until("the daemon's control socket", daemon._answers, READY_TIMEOUT_S)
        return daemon

    def _answers(self) -> bool:
        if self.proc.poll() is not None:
            raise AssertionError(f"daemon exited {self.proc.returncode}:\n{self.log_tail()}")
        return self.status() is not None

    def status(self) -> dict[str, Any] | None:
        """What ``tactile-hil status --json`` shows, from the control socket (None: no answer)."""
        try:
            return control_request_sync(
                RuntimePaths.resolve().control_socket, "status", timeout_s=2.0
            )
        except (TransportUnavailable, ControlError):
            return None

    def alive(self) -> bool:
        return self.proc.poll() is None

    def log_tail(self, n: int = 20) -> str:
        return "\n".join(self.stderr.read_text(errors="replace").splitlines()[-n:])

    def stop(self) -> int:
        """SIGTERM (motors off first), wait; returns the exit status."""
        _stop_process(self.proc)
        return self.proc.returncode

    def recording(self) -> Path:
        files = sorted(self.record_dir.glob("*.sqlite"))
        assert len(files) == 1, f"expected one recording in {self.record_dir}: {files}"
        return files[0]


def query(path: Path, sql: str) -> list[tuple[Any, ...]]:
    """Rows of ``sql`` on a recording, opened read-only (as a crash survivor is read)."""
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return conn.execute(sql).fetchall()
    finally:
        conn.close()


def first_after(events: list[Event], kind: str, device_ms: int) -> Event | None:
    """The first ``kind`` event at or after ``device_ms`` (device clock)."""
    return next((e for e in kinds(events, kind) if e["device_ms"] >= device_ms), None)


def armed_after(events: list[Event], device_ms: int) -> Event | None:
    return first_after(events, "armed", device_ms)


def rearmed_after_every_trip(events: list[Event]) -> list[str]:
    """Problems with re-arming: each ``tripped`` must be followed by an ``armed`` whose token
    is the new trip count (docs/protocol.md §5); an empty list means all is well.

    Only trips before the last command that showed something count: one after it is the
    daemon stopping (starved past the watchdog on its way to the all-off) or gone (its
    all-off and disarm garbled, or not read yet on a loaded machine), the fail-safe with
    nothing left to show. A daemon still flying sends its frames to a tripped device too
    (not armed), so a trip it never re-arms stays counted."""
    shown = [e for e in kinds(events, "cmd") if any(e["freq_hz"])]
    last_shown_ms = shown[-1]["device_ms"] if shown else -1
    problems = []
    for trip in (e for e in kinds(events, "tripped") if e["device_ms"] <= last_shown_ms):
        arm = armed_after(events, trip["device_ms"])
        if arm is None:
            problems.append(f"trip at {trip['device_ms']} ms never re-armed")
        elif arm["token"] != trip["trip_count"]:
            problems.append(f"re-armed with token {arm['token']}, trip count {trip['trip_count']}")
    return problems


@dataclass
class ProxyStats:
    garbage_bytes: dict[str, int] = field(default_factory=lambda: {"up": 0, "down": 0})
    forwarded_bytes: dict[str, int] = field(default_factory=lambda: {"up": 0, "down": 0})
    connections: int = 0


class GarbageProxy:
    """A TCP proxy between the daemon (``socket://127.0.0.1:<port>``) and a fake TCU on
    ``--tcp``, that splices random bytes into both directions.

    Each chunk passing through gets, with probability ``p_chunk``, 1-``max_burst`` random
    bytes (0x00 delimiters included) spliced in at a random offset, so a frame caught by
    it is damaged and the decoder has to resync. ``up`` is daemon -> TCU. A thread with
    plain sockets: it does not share the test's event loop.
    """

    def __init__(
        self, upstream_port: int, *, p_chunk: float = 0.3, max_burst: int = 24, seed: int = 7
    ) -> None:
        self.stats = ProxyStats()
        self._upstream = upstream_port
        self._p = p_chunk
        self._max_burst = max_burst
        self._rng = random.Random(seed)
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.port: int = self._listener.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="garbage-proxy", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        return f"socket://127.0.0.1:{self.port}"

    def close(self) -> None:
        self._stop.set()
        self._thread.join(5.0)
        self._listener.close()

    def _spliced(self, data: bytes, direction: str) -> bytes:
        if self._rng.random() >= self._p:
            return data
        burst = self._rng.randbytes(self._rng.randint(1, self._max_burst))
        self.stats.garbage_bytes[direction] += len(burst)
        at = self._rng.randrange(len(data) + 1)
        return data[:at] + burst + data[at:]

    def _serve(self) -> None:
        sel = selectors.DefaultSelector()
        self._listener.setblocking(False)
        sel.register(self._listener, selectors.EVENT_READ, None)
        peers: dict[socket.socket, tuple[socket.socket, str]] = {}
        try:
            while not self._stop.is_set():
                for key, _ in sel.select(0.05):
                    sock = key.fileobj
                    assert isinstance(sock, socket.socket)
                    if sock is self._listener:
                        self._accept(sel, peers)
                        continue
                    if sock not in peers:  # its pair closed it earlier in this batch
                        continue
                    try:
                        data = sock.recv(65536)
                    except OSError:
                        data = b""
                    other, direction = peers[sock]
                    if not data:  # one side closed: close the pair (a replug reconnects)
                        for s in (sock, other):
                            sel.unregister(s)
                            peers.pop(s)
                            s.close()
                        continue
                    self.stats.forwarded_bytes[direction] += len(data)
                    with contextlib.suppress(OSError):
                        other.sendall(self._spliced(data, direction))
        finally:
            for s in peers:
                s.close()
            sel.close()

    def _accept(
        self, sel: selectors.BaseSelector, peers: dict[socket.socket, tuple[socket.socket, str]]
    ) -> None:
        client, _ = self._listener.accept()
        try:
            upstream = socket.create_connection(("127.0.0.1", self._upstream), timeout=2.0)
        except OSError:
            client.close()
            return
        self.stats.connections += 1
        peers[client] = (upstream, "up")
        peers[upstream] = (client, "down")
        for s in (client, upstream):
            s.setblocking(True)  # sendall of small chunks; recv only when readable
            sel.register(s, selectors.EVENT_READ, None)


class Rig:
    """Owns every process and proxy a test starts, and ends them in teardown."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self._tcus: list[FakeTcu] = []
        self._daemons: list[Daemon] = []
        self._proxies: list[GarbageProxy] = []
        self._xplanes: list[FakeXPlane] = []
        self._adopted: list[int] = []

    def tcu(self, name: str, *args: str, link: Path | None = None, tcp: bool = False) -> FakeTcu:
        tcu = FakeTcu.start(self.tmp / f"{name}.jsonl", *args, link=link, tcp=tcp)
        self._tcus.append(tcu)
        return tcu

    def daemon(self, tcu_url: str, *args: str, record_dir: Path | None = None) -> Daemon:
        daemon = Daemon.start(self.tmp, tcu_url, *args, record_dir=record_dir)
        self._daemons.append(daemon)
        return daemon

    def proxy(self, upstream_port: int, **kwargs: Any) -> GarbageProxy:
        proxy = GarbageProxy(upstream_port, **kwargs)
        self._proxies.append(proxy)
        return proxy

    def xplane(self, *args: str, port: int = 0) -> FakeXPlane:
        xplane = FakeXPlane.start(*args, port=port)
        self._xplanes.append(xplane)
        return xplane

    def adopt(self, pid: int) -> None:
        """End process ``pid`` (not our child: a ``tactile-hil start`` daemon) in teardown."""
        self._adopted.append(pid)

    def close(self) -> None:
        for pid in self._adopted:
            _end_pid(pid)
        for daemon in self._daemons:
            _stop_process(daemon.proc)
        for proc in [t.proc for t in self._tcus] + [x.proc for x in self._xplanes]:
            _stop_process(proc)
        for proxy in self._proxies:
            proxy.close()


@contextlib.contextmanager
def rig(tmp: Path) -> Iterator[Rig]:
    r = Rig(tmp)
    try:
        yield r
    finally:
        r.close()
