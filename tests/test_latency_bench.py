"""Sim-to-skin bench: step matching on known stamps, and a short real run through the
daemon and the probe TCU process (stage order and motor physics, no timing thresholds)."""

from __future__ import annotations

import pytest

from tactile_hil.bench import latency as lb
from tactile_hil.bench.probe import REACHED
from tactile_hil.model import OFF, Cue, TactileFrame, TactorCommand
from tactile_hil.tactor.params import load_tactor_params
from tactile_hil.tcu.values import encode_command

SHOWN = TactorCommand(112.3, 50, 200)


def _frame(*lit: int) -> TactileFrame:
    return TactileFrame(0.0, tuple(SHOWN if i in lit else OFF for i in range(16)), Cue.DISPLAY)


def test_analyse_follows_each_step_to_its_newly_lit_motor() -> None:
    back, front = _frame(5, 8, 12), _frame(0, 8, 12)
    steps = [(1.0, -4.0), (2.0, 4.0), (3.0, -4.0)]
    submits = [(0.5, back), (1.0004, back), (2.0005, front), (2.02, front), (3.0006, back)]
    wire = encode_command(front, 1)
    writes = [(1.01, encode_command(back, 0)), (2.011, wire), (3.02, encode_command(back, 2))]
    t0 = 0.25  # device ms 0 on the monotonic clock
    events = [
        {"kind": "t0", "t": t0},
        {"kind": "rx", "t": 2.0112, "ms": 1761, "on": [0, 8, 12]},
        {
            "kind": "reached",
            "motor": 0,
            "on_ms": 1761,
            "ms": 1776,
            "target_rad_s": 705.6,
            "from_rad_s": 0.0,
        },
        {"kind": "rx", "t": 3.0201, "ms": 2770, "on": [5, 8, 12]},
        {
            "kind": "reached",
            "motor": 5,
            "on_ms": 2770,
            "ms": 2786,
            "target_rad_s": 705.6,
            "from_rad_s": 312.5,
        },
    ]
    samples = lb.analyse(steps, submits, writes, events)
    assert len(samples) == 2  # the first step has no previous frame to compare with
    first = samples[0]
    assert first.submit_s == pytest.approx(0.0005)
    assert first.write_s == pytest.approx(0.011)
    assert first.arrive_s == pytest.approx(0.0112)
    assert first.motor_on_s == pytest.approx(t0 + 1.761 - 2.0)
    assert first.reached_s == pytest.approx(t0 + 1.776 - 2.0)
    assert first.wire_bytes == len(wire)
    assert (first.from_rad_s, samples[1].from_rad_s) == (0.0, 312.5)
    assert first.target_rad_s == 705.6
    assert first.uart_s() == pytest.approx(len(wire) * 10 / 115200)
    figures = lb.summarise(samples, "x", uart=True)
    assert figures["x_samples"] == 2
    assert figures["x_link_p50_ms"] == pytest.approx((0.0002 + 0.0001) / 2 * 1e3 + 6.25, abs=0.1)


@pytest.mark.parametrize("xbee", [False, True])
async def test_real_run_through_the_daemon_and_the_probe_tcu(xbee: bool) -> None:
    samples = await lb.measure(50.0, xbee=xbee, count=5, interval_s=0.25)
    assert len(samples) >= 3
    params = load_tactor_params()
    for s in samples:
        assert 0.0 < s.submit_s <= s.write_s < s.arrive_s
        # The device applies a command at its next 1 ms step (device time is whole ms).
        assert s.motor_on_s >= s.arrive_s - 1.5e-3
        # Spin-up is emulated physics in device time: no faster than 5 V allows, to the
        # target the device had and from the speed it had (at rest, unless a pulse restarted
        # while the motor spun down).
        bound_s = params.time_to_speed_s(REACHED * s.target_rad_s, from_rad_s=s.from_rad_s)
        assert s.reached_s - s.motor_on_s >= bound_s - 1e-3, s
