"""What `tactile-hil joystick list|calibrate` run (joystick/cli.py registers them).

``calibrate`` asks for each control in turn (calibration.STEPS) and samples every axis at
100 Hz; a step ends on Enter or after ``--seconds``, so it also runs with no terminal (a
test, a script). Nothing is written unless every control was found.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

from tactile_hil.config.controllers import load_controller
from tactile_hil.errors import TransportUnavailable
from tactile_hil.sim.joystick import sdl
from tactile_hil.sim.joystick.calibration import (
    STEPS,
    CalibrationError,
    Samples,
    calibrate,
    mapping_yaml,
)

POLL_S = 0.01
# step_done(step name, samples so far) -> True once the step has enough.
StepDone = Callable[[str, int], bool]


def list_command(args: argparse.Namespace) -> int:
    with sdl.joystick_subsystem():
        devices = sdl.list_devices()
    if args.json:
        print(json.dumps({"sdl": sdl.version(), "devices": [asdict(d) for d in devices]}))
        return 0
    print(f"SDL {sdl.version()}: {len(devices)} controller(s)")
    for d in devices:
        print(f"{d.index:>3}  {d.name}  guid {d.guid}  {d.axes} axes, {d.buttons} buttons")
    return 0


def record_steps(
    device: sdl.Device, say: Callable[[str], None], step_done: StepDone
) -> dict[str, Samples]:
    """Every axis sampled through each step of STEPS, until ``step_done`` says enough.
    Raises CalibrationError if the device is unplugged meanwhile."""
    out: dict[str, Samples] = {}
    for name, prompt in STEPS:
        say(f"{name}: {prompt}")
        samples: list[tuple[int, ...]] = []
        while not step_done(name, len(samples)):
            time.sleep(POLL_S)
            if device.instance_id in sdl.pump().removed:
                raise CalibrationError(f"{device.info.name!r} was unplugged during {name}")
            samples.append(device.axes())
        out[name] = samples
    return out


def _enter_or_timeout(seconds: float) -> StepDone:
    """A step ends on Enter (a line on stdin) or after ``seconds``; stdin at its end (no
    terminal) leaves the timeout alone."""
    lines = threading.Semaphore(0)

    def read() -> None:
        try:
            while sys.stdin.readline():
                lines.release()
        except (OSError, ValueError, AttributeError):  # stdin closed, unreadable or absent
            return

    threading.Thread(target=read, daemon=True, name="calibrate-stdin").start()
    started: dict[str, float] = {}

    def done(step: str, _: int) -> bool:
        t0 = started.setdefault(step, time.monotonic())
        return lines.acquire(blocking=False) or time.monotonic() - t0 >= seconds

    return done


def calibrate_command(args: argparse.Namespace) -> int:
    base = load_controller(args.base)
    out = Path(args.out)
    with sdl.joystick_subsystem():
        sdl.pump()
        try:
            device = sdl.Device(args.device)
        except TransportUnavailable as exc:
            raise CalibrationError(f"{exc} (see `tactile-hil joystick list`)") from exc
        try:
            info = device.info
            print(f"calibrating {info.name} (guid {info.guid}, {info.axes} axes); each step "
                  f"ends on Enter or after {args.seconds:g} s")  # fmt: skip
            steps = record_steps(device, print, _enter_or_timeout(args.seconds))
        finally:
            device.close()
    mapping = calibrate(base, steps, args.name or out.stem, info.guid, info.name)
    out.write_text(mapping_yaml(mapping, str(out)), encoding="utf-8")
    print(f"wrote {out}: fly with `tactile-hil run --pilot joystick --joystick-map {out}`")
    return 0
