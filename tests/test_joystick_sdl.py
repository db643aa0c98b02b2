"""The joystick pilot on SDL's virtual joystick: axes move JSBSim's surfaces through the
mapping, an unplug holds the trimmed controls, a replug resumes; `joystick list` and
`joystick calibrate` on the same device (in-process: only this process sees it)."""

from __future__ import annotations

from pathlib import Path

import pytest
import structlog

from tactile_hil.cli import main
from tactile_hil.config.aircraft import load_aircraft
from tactile_hil.config.controllers import load_controller
from tactile_hil.sim.joystick import sdl
from tactile_hil.sim.joystick.calibration import calibrate
from tactile_hil.sim.joystick.commands import record_steps
from tactile_hil.sim.joystick.mapping import pilot_input
from tactile_hil.sim.joystick.pilot import JoystickPilot
from tactile_hil.sim.joystick.virtual import NAME, VirtualStick
from tactile_hil.sim.jsbsim_flight import JsbsimFlight
from tactile_hil.sim.scenario import load_scenario


def _fly(flight: JsbsimFlight, pilot: JoystickPilot, steps: int = 3) -> None:
    """As JsbsimSide does: one poll, then JSBSim steps with those controls."""
    flight.set_pilot_input(pilot.controls(flight.trim))
    for _ in range(steps):
        flight.step()


def _surfaces(flight: JsbsimFlight) -> tuple[float, float, float, float]:
    f = flight._fdm  # JSBSim's own properties, not what the pilot object says it set
    return (
        f["fcs/aileron-cmd-norm"],
        f["fcs/elevator-cmd-norm"],
        f["fcs/rudder-cmd-norm"],
        f["fcs/throttle-cmd-norm"],
    )


@pytest.fixture
def flight() -> JsbsimFlight:
    return JsbsimFlight(load_aircraft("c172p"), load_scenario("paper"))


def test_axes_fly_the_surfaces_unplug_holds_trim_replug_resumes(flight: JsbsimFlight) -> None:
    mapping = load_controller()
    with VirtualStick() as stick, structlog.testing.capture_logs() as logs:
        pilot = JoystickPilot(mapping)
        pilot.start()
        try:
            assert pilot.stats.connected and pilot.stats.device == NAME.decode()
            stick.set(a0=16000, a1=-24000, a2=-9000, a3=-20000)
            _fly(flight, pilot)
            want = pilot_input((16000, -24000, -9000, -20000), mapping)
            assert 0.3 < want.aileron < 0.5 and want.elevator < -0.5  # right, pushed forward
            # JSBSim's elevator and rudder run the other way (jsbsim_flight._apply).
            assert _surfaces(flight) == pytest.approx(
                (want.aileron, -want.elevator, -want.rudder, want.throttle)
            )

            stick.unplug()
            _fly(flight, pilot)
            trim = flight.trim
            assert _surfaces(flight) == pytest.approx(
                (trim.aileron, -trim.elevator, -trim.rudder, trim.throttle)
            )
            status = pilot.status()
            assert status["connected"] is False and status["unplugs"] == 1
            assert "unplugged: controls held at neutral trim" in str(status["warning"])
            assert any(e["log_level"] == "warning" for e in logs)

            stick.plug()
            stick.set(a0=-32768, a3=32767)  # stick full left, lever at idle
            _fly(flight, pilot)
            aileron, _, _, throttle = _surfaces(flight)
            assert aileron == -1.0 and throttle == 0.0
            assert pilot.stats.connected and pilot.stats.plugs == 2
            assert pilot.stats.warning is None
        finally:
            pilot.close()


def test_a_device_the_mapping_does_not_name_is_not_flown(flight: JsbsimFlight) -> None:
    base = load_controller()
    other = base.model_copy(update={"device": base.device.model_copy(update={"name": "hotas"})})
    with VirtualStick() as stick:
        pilot = JoystickPilot(other)
        pilot.start()
        try:
            stick.set(a0=32767)
            _fly(flight, pilot)
            assert _surfaces(flight)[0] == pytest.approx(flight.trim.aileron)
            assert "no joystick matching name 'hotas'" in str(pilot.stats.warning)
        finally:
            pilot.close()


def test_joystick_list_shows_the_device(capsys: pytest.CaptureFixture[str]) -> None:
    with VirtualStick(axes=5):
        assert main(["joystick", "list"]) == 0
    out = capsys.readouterr().out
    assert f"{NAME.decode()}  guid " in out and "5 axes, 2 buttons" in out


def test_calibration_on_the_virtual_stick(capsys: pytest.CaptureFixture[str]) -> None:
    # The hand: in each step it moves that control's axis to its first end, the other end,
    # and back, as the prompt asks; this device has the rudder on 3 reversed, the lever on 2.
    plan = {"aileron": (0, 30000, -30000), "elevator": (1, 32767, -32768),
            "rudder": (3, -32768, 32767), "throttle": (2, 32767, -32768)}  # fmt: skip
    prompts: list[str] = []
    with VirtualStick() as stick:
        stick.set(a2=-32768)  # the lever at idle for the centre step

        def step_done(step: str, n: int) -> bool:
            if step in plan:
                axis, first, then = plan[step]
                stick.set(**{f"a{axis}": (0, first, then, -32768 if axis == 2 else 0)[n % 4]})
            return n >= 8

        sdl.pump()
        device = sdl.Device(0)
        try:
            steps = record_steps(device, prompts.append, step_done)
        finally:
            device.close()
    assert [p.split(":")[0] for p in prompts] == list(steps)
    m = calibrate(load_controller(), steps, "virtual", device.info.guid, device.info.name)
    c = m.controls
    assert (c.aileron.axis, c.elevator.axis, c.rudder.axis, c.throttle.axis) == (0, 1, 3, 2)
    assert (c.rudder.invert, c.throttle.invert) == (True, False)
    assert (c.aileron.min, c.aileron.max) == (-30000, 30000)


def test_calibrate_without_movement_times_out_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "mine.yaml"
    with VirtualStick():
        code = main(["joystick", "calibrate", "--out", str(out), "--seconds", "0.2"])
    assert code == 1
    assert "aileron: no axis moved far enough" in capsys.readouterr().err
    assert not out.exists()


def test_calibrate_without_a_device_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["joystick", "calibrate", "--out", "x.yaml", "--device", "7"]) == 1
    assert "cannot open joystick 7" in capsys.readouterr().err


def test_a_run_started_without_a_controller_holds_trim_then_takes_it(
    flight: JsbsimFlight,
) -> None:
    with VirtualStick() as stick:
        stick.unplug()  # SDL running, no device
        pilot = JoystickPilot(load_controller())
        pilot.start()
        try:
            _fly(flight, pilot)
            assert _surfaces(flight)[3] == pytest.approx(flight.trim.throttle)
            assert pilot.stats.warning == "no joystick matching any: controls held at neutral trim"
            stick.plug()
            stick.set(a3=-32768)
            _fly(flight, pilot)
            assert pilot.stats.connected and _surfaces(flight)[3] == 1.0
        finally:
            pilot.close()
