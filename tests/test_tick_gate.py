"""The tick-rate cap as pure logic: spacing, waits, and the count of coalesced states."""

from __future__ import annotations

import itertools

from hypothesis import given
from hypothesis import strategies as st

from tactile_hil.logic.gate import TickGate


def test_ticks_are_spaced_by_the_period_and_the_wait_says_how_long() -> None:
    gate = TickGate.at_most(100.0)
    assert gate.wait_s(5.0) == 0.0  # the first tick runs at once
    gate.tick(5.0, version=1)
    # Half a period early is allowed (jitter), not more.
    assert abs(gate.wait_s(5.002) - 0.003) < 1e-12
    assert gate.wait_s(5.005) == 0.0
    gate.tick(5.005, version=2)  # early: the schedule still moves a whole period on
    assert abs(gate.wait_s(5.01) - 0.005) < 1e-12


def test_input_at_the_cap_rate_with_jitter_is_never_held_back() -> None:
    # X-Plane at 100 Hz against the 100 Hz cap: arrivals on a 10 ms grid, each up to 2 ms
    # off it (a strict spacing would hold back every one that comes early).
    gate = TickGate.at_most(100.0)
    jitter = [0.002, -0.002, 0.0015, -0.001, 0.0, -0.002, 0.002, -0.0015] * 50
    for k, dt in enumerate(jitter):
        now = 1.0 + 0.01 * k + dt
        assert gate.wait_s(now) == 0.0, k
        gate.tick(now, version=k + 1)
    assert gate.coalesced == 0


def test_states_replaced_before_a_tick_are_coalesced() -> None:
    gate = TickGate.at_most(100.0)
    gate.tick(0.0, version=1)
    gate.tick(0.01, version=5)  # 2, 3, 4 never ticked
    gate.tick(0.02, version=5)  # the same state again (idle re-evaluation): nothing lost
    gate.tick(0.03, version=6)
    assert gate.coalesced == 3 and gate.taken == 6


def test_a_new_rate_keeps_the_history() -> None:
    old = TickGate.at_most(100.0)
    old.tick(1.0, version=3)
    new = TickGate.at_most(50.0, like=old)
    assert new.period_s == 0.02 and new.coalesced == 2 and new.taken == 3
    assert new.next_s == old.next_s and new.wait_s(0.999) > 0.0


@given(
    arrivals=st.lists(st.floats(0.0, 0.002), min_size=1, max_size=400),
    rate_hz=st.floats(10.0, 1000.0),
)
def test_a_flood_is_capped_and_every_state_is_ticked_or_counted(
    arrivals: list[float], rate_hz: float
) -> None:
    # A reader that waits as the gate says, then takes the newest state (the daemon's loop).
    gate = TickGate.at_most(rate_hz)
    times, t = [], 0.0
    for gap in arrivals:
        t += gap
        times.append(t)
    now, ticks, version = 0.0, [], 0
    while version < len(times):
        now = max(now, times[version])  # wake on the next state
        now += gate.wait_s(now)
        version = sum(1 for x in times if x <= now)  # the slot holds the newest
        gate.tick(now, version)
        ticks.append(now)
    # Over any stretch of N ticks at least N - 1.5 periods pass: the rate is capped.
    for i, j in itertools.combinations(range(len(ticks)), 2):
        assert j - i <= (ticks[j] - ticks[i]) / gate.period_s + 1.5 + 1e-6
    assert len(ticks) + gate.coalesced == len(times)


def test_an_idle_pass_waits_for_the_stream_to_go_stale_then_repeats_at_the_idle_step() -> None:
    from tactile_hil.daemon import HEALTHY_TICK_AGE_S, LOGIC_IDLE_S, idle_wait_s

    # After a state: one idle step short of its fields' time-to-live, so that the no-data
    # cue still comes one step after they went stale (0.3 s: at 0.25, 0.30, 0.35 s).
    assert idle_wait_s(after_idle_pass=False, stale_s=0.3) == 0.3 - LOGIC_IDLE_S
    assert idle_wait_s(after_idle_pass=True, stale_s=0.3) == LOGIC_IDLE_S
    # A time-to-live shorter than a step: never sooner than a step.
    assert idle_wait_s(after_idle_pass=False, stale_s=0.02) == LOGIC_IDLE_S
    # A long one: the watchdog (fed while the logic ticked within HEALTHY_TICK_AGE_S)
    # still sees a pass in time.
    assert idle_wait_s(after_idle_pass=False, stale_s=5.0) == HEALTHY_TICK_AGE_S / 2
