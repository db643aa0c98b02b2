"""Calibration from recorded samples: which axis each control is, its range and sense; sans-IO.

``tactile-hil joystick calibrate`` records every axis through the steps of STEPS and
hands the samples here. The rest position comes from the first step (hands off); in each
control's step the axis not yet taken that swept the widest range is that control, its
least and greatest counts its ``min``/``max``, and the way it went first (the prompt asks
for the positive direction first: right, back, right, full) gives ``invert``. Dead zones,
expo and the throttle range are kept from the mapping calibration starts from.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from statistics import median
from typing import Any

import yaml
from pydantic import ValidationError

from tactile_hil.config.controllers import RAW_MAX, RAW_MIN, ControllerMapping
from tactile_hil.config.loader import describe_validation_error
from tactile_hil.errors import TactileHilError

Samples = Sequence[Sequence[int]]  # one tuple of every axis's raw count per poll

# (step, what the user is asked to do): the controls' steps name the positive side first.
STEPS: tuple[tuple[str, str], ...] = (
    ("centre", "let go of the stick, centre the rudder, throttle lever to idle"),
    ("aileron", "stick full RIGHT, then full left, then let go"),
    ("elevator", "stick full BACK (towards you), then full forward, then let go"),
    ("rudder", "full RIGHT rudder, then full left, then centre"),
    ("throttle", "throttle lever to FULL (its forward stop), then back to idle"),
)
# An axis counts as moved when it swept at least this fraction of SDL's whole range.
MOVED_FRACTION = 0.3


class CalibrationError(TactileHilError):
    """The samples do not show a control moving as asked: nothing is written."""


@dataclass(frozen=True, slots=True)
class Sweep:
    axis: int
    low: int
    high: int
    positive_first: bool  # its first large excursion from rest was towards higher counts


def rest_position(samples: Samples) -> tuple[int, ...]:
    """Each axis's median count while nothing is touched."""
    if not samples:
        raise CalibrationError("centre: no samples (is the controller still plugged?)")
    return tuple(int(median(s[i] for s in samples)) for i in range(len(samples[0])))


def detect(control: str, samples: Samples, rest: Sequence[int], taken: set[int]) -> Sweep:
    """The axis that ``control``'s step moved most, among those not ``taken``."""
    spans = {
        i: (min(s[i] for s in samples), max(s[i] for s in samples))
        for i in range(len(rest))
        if i not in taken and samples
    }
    if not spans:
        raise CalibrationError(f"{control}: no samples, or no axis left for it")
    axis = max(spans, key=lambda i: spans[i][1] - spans[i][0])
    low, high = spans[axis]
    if high - low < MOVED_FRACTION * (RAW_MAX - RAW_MIN):
        raise CalibrationError(f"{control}: no axis moved far enough (move it end to end)")
    half = (high - low) / 2
    first = next(s[axis] for s in samples if abs(s[axis] - rest[axis]) >= half)
    return Sweep(axis, low, high, positive_first=first > rest[axis])


def calibrate(
    base: ControllerMapping, steps: Mapping[str, Samples], name: str, guid: str, device: str
) -> ControllerMapping:
    """A mapping for the device ``device`` (SDL name, GUID) from the samples of every step."""
    rest = rest_position(steps.get("centre", ()))
    taken: set[int] = set()
    controls: dict[str, Any] = base.controls.model_dump()
    for control, _ in STEPS[1:]:
        sweep = detect(control, steps.get(control, ()), rest, taken)
        taken.add(sweep.axis)
        entry = {**controls[control], "axis": sweep.axis, "min": sweep.low, "max": sweep.high}
        entry["invert"] = not sweep.positive_first
        if control != "throttle":
            entry["centre"] = rest[sweep.axis]
        controls[control] = entry
    data = {
        "name": name,
        "description": f"calibrated on {device}",
        "device": {"guid": guid, "name": device},
        "controls": controls,
    }
    try:
        return ControllerMapping.model_validate(data)
    except ValidationError as exc:  # e.g. a stick that moved only one way from its rest
        key, reason = describe_validation_error(exc)
        raise CalibrationError(f"{key}: {reason}") from exc


def mapping_yaml(mapping: ControllerMapping, path: str) -> str:
    """The file ``calibrate`` writes to ``path``: the mapping, with a header saying what it is."""
    header = (
        "# Written by `tactile-hil joystick calibrate`; fly with\n"
        f"#   tactile-hil run --pilot joystick --joystick-map {path}\n"
        "# (docs/joystick.md describes every key).\n"
    )
    return header + yaml.safe_dump(mapping.model_dump(), sort_keys=False)
