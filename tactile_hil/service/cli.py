"""``tactile-hil start | stop | status | reload``: the background daemon and its control socket.

``start`` runs ``tactile-hil run --live off`` (same options) in a new session with its log
in the state folder, and returns once the control socket answers, or fails with the
reason and the end of the log. Under systemd, use the unit instead (docs/service.md).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from tactile_hil.errors import TransportUnavailable
from tactile_hil.private_files import append_private
from tactile_hil.service.control import ControlError, control_request_sync
from tactile_hil.service.runtime import (
    RuntimePaths,
    default_state_dir,
    process_alive,
    running_pid,
)
from tactile_hil.settings import add_run_options, loader_from_args, run_argv

START_TIMEOUT_S = 60.0  # JSBSim trim, the FLC build and the TCU link come up first
STOP_TIMEOUT_S = 15.0
EXIT_NOT_RUNNING = 3  # as LSB init scripts and systemctl status say "not running"


def _log_path() -> Path:
    return default_state_dir() / "daemon.log"


def _tail(path: Path, n: int = 15) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-n:])
    except OSError:
        return "(no log)"


def start(argv: list[str]) -> int:
    """Start the daemon with ``run`` options ``argv``; 0 once it answers, 1 if it failed."""
    paths = RuntimePaths.resolve().ensure()
    pid = running_pid(paths)
    if pid is not None:
        print(f"tactile-hil is already running (pid {pid}); stop it first", file=sys.stderr)
        return 1
    log_path = _log_path()
    with append_private(log_path) as log_file:
        proc = subprocess.Popen(
            [sys.executable, "-m", "tactile_hil.cli", "run", *argv, "--live", "off"],
            stdin=subprocess.DEVNULL,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # survives the terminal that started it
        )
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        code = proc.poll()
        if code is not None:
            print(f"tactile-hil failed to start (exit {code}):\n{_tail(log_path)}", file=sys.stderr)
            return 1
        try:
            status = control_request_sync(paths.control_socket, "status", timeout_s=1.0)
        except (TransportUnavailable, ControlError):
            time.sleep(0.1)
            continue
        if status.get("pid") == proc.pid:
            rec = status.get("recording", {})
            print(f"tactile-hil started (pid {proc.pid}); recording {rec.get('path', '-')}")
            print(f"web view: {(status.get('web') or {}).get('url', 'off')}")
            print(f"log: {log_path}")
            return 0
        time.sleep(0.1)
    proc.terminate()
    print(f"tactile-hil did not come up within {START_TIMEOUT_S:.0f} s:\n{_tail(log_path)}",
          file=sys.stderr)  # fmt: skip
    return 1


def stop() -> int:
    """Stop the daemon gracefully (motors off first) and wait for it to exit."""
    paths = RuntimePaths.resolve().checked()
    pid = running_pid(paths)
    if pid is None:
        print("tactile-hil is not running")
        return 0
    try:
        control_request_sync(paths.control_socket, "stop")
    except (TransportUnavailable, ControlError):
        os.kill(pid, signal.SIGTERM)  # the socket is gone or wedged: the signal path
    deadline = time.monotonic() + STOP_TIMEOUT_S
    while process_alive(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    if process_alive(pid):
        print(
            f"tactile-hil (pid {pid}) did not stop within {STOP_TIMEOUT_S:.0f} s", file=sys.stderr
        )
        return 1
    print(f"tactile-hil stopped (pid {pid})")
    return 0


def _request(command: str) -> dict[str, Any] | None:
    paths = RuntimePaths.resolve().checked()
    if running_pid(paths) is None:
        return None
    try:
        return control_request_sync(paths.control_socket, command)
    except TransportUnavailable:
        return None


def joystick_line(sim: dict[str, Any]) -> str | None:
    """The status line of a joystick pilot (None for the scripted one)."""
    stick = sim.get("stats", {}).get("joystick")
    if not stick:
        return None
    if stick["connected"]:
        return f"  joystick: {stick['device']} (unplugged {stick['unplugs']}x so far)"
    return f"  joystick: {stick['warning']}"


def status(as_json: bool) -> int:
    result = _request("status")
    if result is None:
        print(json.dumps({"running": False}) if as_json else "tactile-hil is not running")
        return EXIT_NOT_RUNNING
    if as_json:
        print(json.dumps({"running": True, **result}, indent=2))
        return 0
    sim, logic = result["sim"], result["logic"]
    link = result.get("link", {})
    rec = result.get("recording", {})
    print(f"tactile-hil running (pid {result['pid']}), up {result['uptime_s']:.0f} s")
    print(f"  sim:   {sim['source']} x{sim['rate']}  t={sim['t_s']} s  fresh={sim['fresh']}")
    stick = joystick_line(sim)
    if stick:
        print(stick)
    print(f"  logic: {logic['ticks']} ticks, cue {logic['cue']}, binding {logic['binding_limit']}")
    flown = result.get("aircraft") or {}
    named = ", ".join(x for x in (flown.get("icao"), flown.get("acf_file")) if x)
    print(f"  aircraft: {flown.get('name')} ({flown.get('how')}{': ' + named if named else ''})")
    for warning in flown.get("warnings", []):
        print(f"    warning: {warning}")
    for alert in flown.get("alerts", []):
        print(f"    ALERT: {alert}")
    if link:
        stats = link["stats"]
        print(f"  link:  {link['state']} {link['url']}  sent {stats['frames_sent']}, "
              f"acked {stats['frames_acked']}, reconnects {stats['reconnects']}")  # fmt: skip
    if rec:
        print(f"  recording: {rec['path']}")
    web = result.get("web")
    print(f"  web:   {web['url']} ({web['stats']['clients']} viewers)" if web else "  web:   off")
    if result.get("reload_error"):
        print(f"  last reload refused: {result['reload_error']}")
    return 0


def reload() -> int:
    result = _request("reload")
    if result is None:
        print("tactile-hil is not running", file=sys.stderr)
        return EXIT_NOT_RUNNING
    if not result.get("reloaded"):
        print(f"reload refused, old configuration kept: {result.get('error')}", file=sys.stderr)
        return 1
    pending = result.get("needs_restart") or []
    print("reloaded" + (f"; needs a restart to change: {', '.join(pending)}" if pending else ""))
    return 0


def _cmd_start(args: argparse.Namespace) -> int:
    loader_from_args(args)()  # a config error exits 2 here, before anything is spawned
    return start(run_argv(args))


def add_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("start", help="start the daemon in the background (same options as run)")
    add_run_options(p)
    p.set_defaults(func=_cmd_start)
    p = sub.add_parser("stop", help="stop the background daemon (motors off first)")
    p.set_defaults(func=lambda a: stop())
    p = sub.add_parser("status", help="state of the daemon's sides, link and recording")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=lambda a: status(a.json))
    p = sub.add_parser("reload", help="re-read the configuration (as SIGHUP does)")
    p.set_defaults(func=lambda a: reload())
