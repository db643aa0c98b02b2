"""The whole daemon flown by SDL's virtual joystick, in this process (only this process sees
the virtual device): the real fake TCU child, the recording, the control socket's status.
The stick banks the aircraft; unplugged, status warns and the controls hold; plugged back,
the stick flies again without a restart. The web view: the health it sends, and the cue a
real browser (headless chromium) shows while the stick is unplugged."""

from __future__ import annotations

import asyncio
import itertools
from pathlib import Path
from typing import Any

from faultlib import query

from tactile_hil.lifecycle import serve
from tactile_hil.service.cli import joystick_line
from tactile_hil.service.control import control_request
from tactile_hil.service.runtime import RuntimePaths
from tactile_hil.settings import resolve_settings
from tactile_hil.sim.joystick.virtual import VirtualStick
from tactile_hil.web.browser import headless_chromium, wait_for
from tactile_hil.web.health import LiveHealth

BADGE_JS = "const b = document.getElementById('stick'); return !b.hidden && b.textContent;"


async def _status() -> dict[str, Any] | None:
    try:
        return await control_request(RuntimePaths.resolve().control_socket, "status")
    except Exception:  # not answering yet
        return None


async def _until(what: str, probe: Any, timeout_s: float = 60.0) -> dict[str, Any]:
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout_s
    while loop.time() < end:
        status = await _status()
        if status is not None and probe(status):
            return status
        await asyncio.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}: {await _status()}")


def _stick(status: dict[str, Any]) -> dict[str, Any]:
    stick: dict[str, Any] = status["sim"]["stats"]["joystick"]
    return stick


def _t(status: dict[str, Any]) -> float:
    return float(status["sim"]["t_s"] or 0.0)


async def test_the_daemon_flies_the_stick_holds_trim_unplugged_and_resumes(
    tmp_path: Path,
) -> None:
    cli = {"pilot": "joystick", "record_dir": tmp_path, "web": "off", "live": "off",
           "speed": 2.0}  # fmt: skip
    with VirtualStick() as stick:
        stick.set(a0=12000, a3=-32768)  # stick right, full throttle
        flying = asyncio.create_task(serve(lambda: resolve_settings(cli, environ={}), None))
        try:
            s = await _until("the stick flying", lambda s: _stick(s)["connected"] and _t(s) > 3)
            assert _stick(s)["warning"] is None
            stick.unplug()
            s = await _until("the unplug", lambda s: not _stick(s)["connected"])
            t_out = _t(s)
            assert "unplugged: controls held at neutral trim" in _stick(s)["warning"]
            assert "unplugged: controls held" in str(joystick_line(s["sim"]))
            await _until("flight on without it", lambda s: _t(s) > t_out + 3)
            stick.plug()
            stick.set(a0=-32768, a3=-32768)  # full left
            s = await _until("the replug", lambda s: _stick(s)["plugs"] == 2)
            t_back = _t(s)
            assert _stick(s)["warning"] is None and _stick(s)["unplugs"] == 1
            await _until("flight after it", lambda s: _t(s) > t_back + 3)
            health = LiveHealth().build(s, None, None, 0.0)
            assert health["sim"]["joystick"]["connected"] is True
            await control_request(RuntimePaths.resolve().control_socket, "stop")
            summary = await flying
        finally:
            flying.cancel()
            await asyncio.gather(flying, return_exceptions=True)
    assert summary.exit_reason == "stop requested"  # a joystick flight has no scripted end
    run = next(tmp_path.glob("*.sqlite"))
    rolls = query(run, "SELECT t_s, state_roll_deg FROM tick ORDER BY t_s")

    def rolled(t0_s: float, t1_s: float) -> float:
        """Degrees rolled right between the two times (unwrapped through +-180)."""
        inside = [r for t, r in rolls if t0_s <= t <= t1_s]
        return sum((b - a + 180.0) % 360.0 - 180.0 for a, b in itertools.pairwise(inside))

    # Stick right: rolling right. Unplugged: the trimmed controls, the roll nearly still.
    # Plugged back at full left: rolling left at once.
    right = rolled(0.5, t_out)
    held, left = rolled(t_out + 1, t_out + 3), rolled(t_back, t_back + 3)
    assert right > 10.0 and abs(held) < 0.5 * right and left < -2 * right, (right, held, left)


async def test_the_page_shows_the_unplugged_cue_and_clears_it_on_replug(tmp_path: Path) -> None:
    cli = {"pilot": "joystick", "record_dir": tmp_path, "web": "127.0.0.1:0", "live": "off"}
    with VirtualStick() as stick, headless_chromium() as page:
        flying = asyncio.create_task(serve(lambda: resolve_settings(cli, environ={}), None))
        try:
            s = await _until("the web view", lambda s: s["web"] and _stick(s)["connected"])
            await asyncio.to_thread(page.get, s["web"]["url"])
            row = "return document.getElementById('health-table').textContent"
            health = await asyncio.to_thread(wait_for, page, row + ".includes('joystick')")
            assert health and not await asyncio.to_thread(page.execute_script, BADGE_JS)
            stick.unplug()
            text = await asyncio.to_thread(wait_for, page, BADGE_JS)
            assert "unplugged: controls held at neutral trim" in text
            stick.plug()
            gone = "return document.getElementById('stick').hidden"
            assert await asyncio.to_thread(wait_for, page, gone)
            await control_request(RuntimePaths.resolve().control_socket, "stop")
            await flying
        finally:
            flying.cancel()
            await asyncio.gather(flying, return_exceptions=True)


def test_the_web_health_carries_the_unplugged_warning() -> None:
    warning = "joystick 'X' unplugged: controls held at neutral trim"
    status = {
        "sim": {"source": "jsbsim", "states": 3, "stats": {"joystick": {
            "connected": False, "device": None, "unplugs": 1, "warning": warning}}},
    }  # fmt: skip
    health = LiveHealth().build(status, None, None, 1.0)
    assert health["sim"]["joystick"] == {
        "connected": False, "device": None, "unplugs": 1, "warning": warning
    }  # fmt: skip
    assert LiveHealth().build({"sim": {"stats": {}}}, None, None, 1.0)["sim"]["joystick"] is None
