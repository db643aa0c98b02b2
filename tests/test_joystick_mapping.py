"""The joystick's mapping maths, its file's validation and calibration from samples (pure)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from tactile_hil.cli import EXIT_CONFIG
from tactile_hil.config.controllers import (
    RAW_MAX,
    RAW_MIN,
    ControllerMapping,
    LeverAxis,
    StickAxis,
    load_controller,
)
from tactile_hil.config.loader import CONFIG_ROOT, validate_mapping
from tactile_hil.errors import ConfigError
from tactile_hil.sim.joystick.calibration import (
    STEPS,
    CalibrationError,
    calibrate,
    mapping_yaml,
)
from tactile_hil.sim.joystick.mapping import lever_value, pilot_input, stick_value
from tactile_hil.sim.joystick.pilot import choose_device
from tactile_hil.sim.joystick.sdl import DeviceInfo

GENERIC = CONFIG_ROOT / "controllers" / "generic.yaml"
raw = st.integers(RAW_MIN, RAW_MAX)


def test_the_generic_mapping_flies_the_pilots_convention() -> None:
    m = load_controller()
    assert m.name == "generic"
    # Stick right and back (positive counts on SDL), twist right, lever at its forward stop.
    full = pilot_input((RAW_MAX, RAW_MAX, RAW_MAX, RAW_MIN), m)
    assert (full.aileron, full.elevator, full.rudder, full.throttle) == (1.0, 1.0, 1.0, 1.0)
    rest = pilot_input((0, 0, 0, RAW_MAX), m)
    assert (rest.aileron, rest.elevator, rest.rudder, rest.throttle) == (0.0, 0.0, 0.0, 0.0)


def test_dead_zone_expo_and_inversion() -> None:
    ax = StickAxis(axis=0, dead_zone=0.1, expo=0.0)
    assert stick_value(int(0.1 * RAW_MAX), ax) == 0.0  # inside the dead zone
    assert stick_value(int(0.55 * RAW_MAX), ax) == pytest.approx(0.5, abs=1e-3)  # stretched
    assert stick_value(RAW_MIN, ax) == -1.0
    cubic = StickAxis(axis=0, dead_zone=0.0, expo=1.0)
    assert stick_value(RAW_MAX // 2, cubic) == pytest.approx(0.125, abs=1e-3)
    inverted = StickAxis(axis=0, dead_zone=0.0, invert=True)
    assert stick_value(RAW_MAX, inverted) == -1.0


def test_an_off_centre_stick_reaches_both_ends() -> None:
    ax = StickAxis(axis=0, dead_zone=0.0, min=-20000, centre=3000, max=30000)
    assert stick_value(3000, ax) == 0.0
    assert stick_value(-20000, ax) == -1.0 and stick_value(30000, ax) == 1.0
    assert stick_value(RAW_MIN, ax) == -1.0  # beyond the calibrated end: clipped
    assert stick_value(-8500, ax) == pytest.approx(-0.5)


def test_the_lever_spans_the_throttle_range() -> None:
    lever = LeverAxis(axis=3, invert=False, dead_zone=0.0, idle=0.2, full=0.9)
    assert lever_value(RAW_MIN, lever) == pytest.approx(0.2)
    assert lever_value(RAW_MAX, lever) == pytest.approx(0.9)
    assert lever_value(0, lever) == pytest.approx(0.55, abs=1e-4)


@given(a=raw, b=raw, dz=st.floats(0.0, 0.49), expo=st.floats(0.0, 1.0), invert=st.booleans())
def test_a_stick_axis_is_bounded_monotone_and_zero_at_the_centre(
    a: int, b: int, dz: float, expo: float, invert: bool
) -> None:
    ax = StickAxis(axis=0, dead_zone=dz, expo=expo, invert=invert)
    lo, hi = sorted((a, b))
    y_lo, y_hi = stick_value(lo, ax), stick_value(hi, ax)
    assert -1.0 <= y_lo <= 1.0 and -1.0 <= y_hi <= 1.0
    assert (y_lo >= y_hi) if invert else (y_lo <= y_hi)
    assert stick_value(ax.centre, ax) == 0.0


@given(a=raw, b=raw, dz=st.floats(0.0, 0.49), invert=st.booleans())
def test_the_lever_is_bounded_and_monotone(a: int, b: int, dz: float, invert: bool) -> None:
    lever = LeverAxis(axis=0, dead_zone=dz, invert=invert, idle=0.1, full=0.8)
    lo, hi = sorted((a, b))
    t_lo, t_hi = lever_value(lo, lever), lever_value(hi, lever)
    assert min(t_lo, t_hi) >= 0.1 and max(t_lo, t_hi) <= 0.8 + 1e-12
    assert (t_lo >= t_hi) if invert else (t_lo <= t_hi)


@pytest.mark.parametrize(
    ("old", "new", "key", "reason"),
    [
        ("dead_zone: 0.05  # fraction", "dead_zone: 0.7  #", "controls.aileron.dead_zone", "0.5"),
        ("    axis: 1", "    axis: 0", "controls", "share an axis"),
        ("    centre: 0\n    max: 32767\n  elevator", "    centre: 40000\n    max: 32767\n"
         "  elevator", "controls.aileron.centre", "32767"),
        ("    expo: 0.3", "    exspo: 0.3", "controls.rudder.exspo", "unknown key"),
        ("  guid: null", "  guid: not-a-guid", "device.guid", "pattern"),
    ],
)  # fmt: skip
def test_a_bad_mapping_file_names_file_key_and_reason(
    tmp_path: Path, old: str, new: str, key: str, reason: str
) -> None:
    text = GENERIC.read_text()
    assert old in text
    bad = tmp_path / "bad-stick.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError) as err:
        load_controller(str(bad))
    assert err.value.path == str(bad) and err.value.key == key, str(err.value)
    assert reason in err.value.reason


def test_the_cli_gives_the_one_line_config_error_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad-stick.yaml"
    bad.write_text(GENERIC.read_text().replace("expo: 0.2", "expo: 2", 1))
    for args, where in (
        (["--joystick-map", str(bad)], f"{bad}: controls.aileron.expo"),
        (["--source", "xplane"], "command line: pilot: a joystick pilot flies JSBSim only"),
    ):
        proc = subprocess.run(
            [sys.executable, "-m", "tactile_hil.cli", "run", "--pilot", "joystick", *args,
             "--live", "off", "--web", "off", "--record-dir", str(tmp_path)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert proc.returncode == EXIT_CONFIG, proc.stderr
        lines = [x for x in proc.stderr.splitlines() if x.strip()]
        assert len(lines) == 1 and where in lines[0], proc.stderr


def _info(name: str, guid: str = "0" * 32, axes: int = 4, index: int = 0) -> DeviceInfo:
    return DeviceInfo(index=index, name=name, guid=guid, axes=axes, buttons=0)


def test_the_device_is_chosen_by_guid_then_name_and_needs_the_axes() -> None:
    base = load_controller()
    pad, stick = _info("Pad", "a" * 32, index=0), _info("Big Stick", "b" * 32, index=1)
    by_guid = base.model_copy(update={"device": base.device.model_copy(update={"guid": "b" * 32})})
    assert choose_device([pad, stick], by_guid)[0] == stick
    by_name = base.model_copy(update={"device": base.device.model_copy(update={"name": "big"})})
    assert choose_device([pad, stick], by_name)[0] == stick
    assert choose_device([pad, stick], base)[0] == pad  # none asked for: the first
    info, why = choose_device([_info("Tiny", axes=2)], base)
    assert info is None and "'Tiny' has 2 axes, the mapping needs 4" in why
    assert choose_device([], by_name) == (None, "no joystick matching name 'big'")


def _sweep(axis: int, first: int, then: int, rest: tuple[int, ...]) -> list[tuple[int, ...]]:
    """Samples of one control's step: ``axis`` from rest to ``first``, to ``then``, back."""
    out = []
    for value in (*range(rest[axis], first, (first - rest[axis]) // 10 or 1), first, then,
                  rest[axis]):  # fmt: skip
        s = list(rest)
        s[axis] = value
        out.append(tuple(s))
    return out


def test_calibration_finds_each_axis_its_range_and_sense() -> None:
    # A device unlike the generic one: rudder on axis 3 reversed, the lever on 2 counting up,
    # an off-centre stick that does not reach SDL's ends.
    rest = (500, -300, -32000, 0)
    steps = {
        "centre": [rest] * 20,
        "aileron": _sweep(0, 30000, -29000, rest),
        "elevator": _sweep(1, 31000, -30500, rest),
        "rudder": _sweep(3, -32768, 32767, rest),
        "throttle": _sweep(2, 32000, -32000, rest),
    }
    assert [s for s, _ in STEPS] == list(steps)
    m = calibrate(load_controller(), steps, "mine", "c" * 32, "My Stick")
    c = m.controls
    assert (c.aileron.axis, c.elevator.axis, c.rudder.axis, c.throttle.axis) == (0, 1, 3, 2)
    assert (c.aileron.invert, c.rudder.invert, c.throttle.invert) == (False, True, False)
    assert (c.aileron.min, c.aileron.centre, c.aileron.max) == (-29000, 500, 30000)
    assert c.rudder.dead_zone == load_controller().controls.rudder.dead_zone  # kept
    assert m.device.guid == "c" * 32 and m.device.name == "My Stick"
    # The written file loads back as the same mapping.
    again = validate_mapping(
        Path("x"), yaml.safe_load(mapping_yaml(m, "x.yaml")), ControllerMapping
    )
    assert again == m
    assert pilot_input((30000, 0, 32767, 32000), m).aileron == 1.0


def test_a_control_that_did_not_move_fails_the_calibration() -> None:
    rest = (0, 0, 0, 0)
    steps = {name: [rest] * 10 for name, _ in STEPS}
    with pytest.raises(CalibrationError, match="aileron: no axis moved"):
        calibrate(load_controller(), steps, "x", "c" * 32, "Still")
